#pragma once
// Wire <-> core conversions. Transports are thin adapters: these functions only copy and rename
// (the math is in include/dualpose). Everything here is noexcept and allocation-free so that the
// service can call it on Cyclone's receive thread.
#include "dds/topics.hpp"

#include <dualpose/cayley.hpp>
#include <dualpose/dual_vector.hpp>
#include <dualpose/integrator.hpp>
#include <dualpose/pose.hpp>
#include <dualpose/screw.hpp>

#include <Eigen/Geometry>

#include <cstdint>
#include <cstring>
#include <string_view>

namespace dualpose::dds {

// ---- keys ---------------------------------------------------------------------------------------
/// The key string of a wire message (up to its NUL, at most wire::kMaxNameBytes).
std::string_view key_view(const char (&key)[kKeyBytes]) noexcept;
/// Copies `key` with its NUL; false (and `dst` untouched) if it is longer than wire::kMaxNameBytes.
[[nodiscard]] bool set_key(char (&dst)[kKeyBytes], std::string_view key) noexcept;

/// Sets the header every pose message carries (docs/protocol.md §DDS): body, stamp_ns, seq.
template <class Msg>
void set_header(Msg& msg, const char (&body)[kKeyBytes], std::int64_t stamp_ns, std::uint64_t seq) noexcept {
  static_assert(sizeof(msg.body) == sizeof(body));
  std::memcpy(msg.body, body, sizeof(body));
  msg.stamp_ns = stamp_ns;
  msg.seq = seq;
}

// ---- small types --------------------------------------------------------------------------------
dualpose_msg_Vector3 to_wire(const Eigen::Vector3d&) noexcept;
dualpose_msg_Quaternion to_wire(const Eigen::Quaterniond&) noexcept;
dualpose_msg_DualVector3 to_wire(const DualVector&) noexcept;
dualpose_msg_DualQuaternion to_wire(const DualQuaternion&) noexcept;
Eigen::Vector3d to_core(const dualpose_msg_Vector3&) noexcept;
Eigen::Quaterniond to_core(const dualpose_msg_Quaternion&) noexcept;
DualVector to_core(const dualpose_msg_DualVector3&) noexcept;
DualQuaternion to_core(const dualpose_msg_DualQuaternion&) noexcept;

// ---- twist --------------------------------------------------------------------------------------
/// Fills everything but the body.
void to_wire(const TwistSample&, dualpose_msg_Twist&) noexcept;
/// False if the frame is not a valid enumerator (then `out` is unspecified).
[[nodiscard]] bool to_core(const dualpose_msg_Twist&, TwistSample& out) noexcept;

// ---- pose payloads (header set separately with set_header) --------------------------------------
void fill(dualpose_msg_DualQuaternionPose&, const Pose&) noexcept;
void fill(dualpose_msg_DualTensorPose&, const Pose&) noexcept;  // primal(r,c) at 3r+c
void fill(dualpose_msg_PositionQuaternionPose&, const Pose&) noexcept;
/// order, branch, singular and vector (NaN where singular).
void fill(dualpose_msg_RodriguesPose&, const RodriguesVector&) noexcept;
/// NaN where the JSON form has null (axis and point for the identity, pitch for a pure
/// translation); the flags say why.
void fill(dualpose_msg_ScrewPose&, const Screw&) noexcept;

// ---- back to core (clients, tests) --------------------------------------------------------------
Pose to_pose(const dualpose_msg_DualQuaternionPose&) noexcept;
Pose to_pose(const dualpose_msg_DualTensorPose&) noexcept;
Pose to_pose(const dualpose_msg_PositionQuaternionPose&) noexcept;
RodriguesVector to_core(const dualpose_msg_RodriguesPose&) noexcept;
Screw to_core(const dualpose_msg_ScrewPose&) noexcept;

}  // namespace dualpose::dds
