#pragma once
/// @file convert.hpp
/// Wire <-> core conversions. Transports are thin: these functions only copy numbers between the
/// lcm-gen types and include/dualpose; they know nothing of Cayley maps beyond calling the core.
///
/// Unsigned DDS fields (seq, counters) travel in LCM's signed integers bit for bit (two's
/// complement), so a round trip is exact; a seq >= 2^63 reads as negative in other LCM languages.
/// A null of the JSON form (docs/protocol.md §JSON forms) is NaN on the wire, with the flag that says why.
///
/// The to_wire() overloads fill an existing message so that its name string's capacity is reused
/// (no allocation per message on the hot path).

#include <cstdint>
#include <string_view>

#include <dualpose/cayley.hpp>
#include <dualpose/dual_quaternion.hpp>
#include <dualpose/dual_tensor.hpp>
#include <dualpose/integrator.hpp>
#include <dualpose/pose.hpp>
#include <dualpose/screw.hpp>

#include "lcm/channels.hpp"

namespace dualpose::lcm {

/// What every pose message carries besides the pose.
struct PoseHeader {
  std::string_view body;
  std::int64_t stamp_ns = 0;
  std::uint64_t seq = 0;  ///< of the last twist sample integrated
};

/// The service's counters (docs/protocol.md §DDS, ServiceStatus).
struct StatusSample {
  std::string_view instance;
  std::int64_t stamp_ns = 0;
  std::uint32_t bodies = 0;
  std::uint64_t twists_received = 0;
  std::uint64_t twists_rejected = 0;
  std::uint64_t poses_published = 0;
  double latency_p50_us = 0.0;  ///< NaN until measured
  double latency_p99_us = 0.0;
};

// ---- twists ----
void to_wire(std::string_view body, const TwistSample& s, twist_t& out);
/// Precondition: validate(m) == WireError::kNone (decode() guarantees it).
TwistSample to_core(const twist_t& m) noexcept;

// ---- poses, from the core ----
void to_wire(const PoseHeader& h, const Pose& p, dual_quaternion_pose_t& out);
/// primal(r,c) at index 3r+c (row-major, docs/protocol.md §JSON forms).
void to_wire(const PoseHeader& h, const Pose& p, dual_tensor_pose_t& out);
void to_wire(const PoseHeader& h, const Pose& p, position_quaternion_pose_t& out);
void to_wire(const PoseHeader& h, const RodriguesVector& v, rodrigues_pose_t& out);
void to_wire(const PoseHeader& h, const Screw& s, screw_pose_t& out);
/// Computes the screw of `p` (core) and fills `out`.
void to_wire(const PoseHeader& h, const Pose& p, screw_pose_t& out);
/// Computes the branch-`branch` Rodrigues vector of order `order` and fills `out`.
void to_wire(const PoseHeader& h, const Pose& p, const CayleyOrder& order, rodrigues_pose_t& out, int branch = 0);
void to_wire(const StatusSample& s, service_status_t& out);

// ---- poses, back to the core (for clients such as `dualpose echo`) ----
Eigen::Vector3d to_core(const vector3_t& v) noexcept;
DualVector to_core(const dual_vector3_t& v) noexcept;
/// (w, x, y, z) as sent; not normalised.
Eigen::Quaterniond to_core(const quaternion_t& q) noexcept;
DualQuaternion to_core(const dual_quaternion_t& q) noexcept;
Pose to_pose(const dual_quaternion_pose_t& m) noexcept;
Pose to_pose(const position_quaternion_pose_t& m) noexcept;
DualTensor to_core(const dual_tensor_pose_t& m) noexcept;
RodriguesVector to_core(const rodrigues_pose_t& m) noexcept;
Screw to_core(const screw_pose_t& m) noexcept;

/// Wire header fields -> PoseHeader (the body view refers into `m`).
template <class Msg>
PoseHeader header_of(const Msg& m) noexcept {
  return {m.body, m.stamp_ns, static_cast<std::uint64_t>(m.seq)};
}

}  // namespace dualpose::lcm
