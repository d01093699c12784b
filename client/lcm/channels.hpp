#pragma once
/// @file channels.hpp
/// LCM channel names (docs/protocol.md §LCM), and which wire type each carries.

#include <cstddef>
#include <string_view>
#include <tuple>
#include <type_traits>

#include <dualpose/dual_quaternion_pose_t.hpp>
#include <dualpose/dual_tensor_pose_t.hpp>
#include <dualpose/position_quaternion_pose_t.hpp>
#include <dualpose/rodrigues_pose_t.hpp>
#include <dualpose/screw_pose_t.hpp>
#include <dualpose/service_counters_t.hpp>
#include <dualpose/service_status2_t.hpp>
#include <dualpose/service_status_t.hpp>
#include <dualpose/twist_t.hpp>

#include "wire/limits.hpp"
#include "wire/pose_kinds.hpp"

namespace dualpose::lcm {

inline constexpr std::string_view kTwistChannel = "DUALPOSE_TWIST";
inline constexpr std::string_view kDualQuaternionChannel = "DUALPOSE_POSE_DUAL_QUATERNION";
inline constexpr std::string_view kDualTensorChannel = "DUALPOSE_POSE_DUAL_TENSOR";
inline constexpr std::string_view kPositionQuaternionChannel = "DUALPOSE_POSE_POSITION_QUATERNION";
inline constexpr std::string_view kRodriguesChannel = "DUALPOSE_POSE_RODRIGUES";
inline constexpr std::string_view kScrewChannel = "DUALPOSE_POSE_SCREW";
inline constexpr std::string_view kStatusChannel = "DUALPOSE_STATUS";
/// service_status2_t: the status with the counters of sessions, late data and set poses.
inline constexpr std::string_view kStatus2Channel = "DUALPOSE_STATUS2";
/// service_counters_t: every counter of the service by name (docs/protocol.md §Counters).
inline constexpr std::string_view kCountersChannel = "DUALPOSE_COUNTERS";
/// In: dual_quaternion_pose_t, seq ignored (docs/state-and-recovery.md).
inline constexpr std::string_view kSetPoseChannel = "DUALPOSE_SET_POSE";

/// The message of each pose kind, in wire::PoseKind order.
using PoseMessageTypes =
    std::tuple<dual_quaternion_pose_t, dual_tensor_pose_t, position_quaternion_pose_t, rodrigues_pose_t, screw_pose_t>;
static_assert(std::tuple_size_v<PoseMessageTypes> == wire::kAllPoseKinds.size());
/// Pose kind -> the message that carries it.
template <wire::PoseKind K>
using PoseMessage = std::tuple_element_t<static_cast<std::size_t>(K), PoseMessageTypes>;

/// The messages that travel on a channel of their own (the nested structs never do).
template <class Msg>
inline constexpr bool kIsTopLevel = false;
template <>
inline constexpr bool kIsTopLevel<twist_t> = true;
template <>
inline constexpr bool kIsTopLevel<dual_quaternion_pose_t> = true;
template <>
inline constexpr bool kIsTopLevel<dual_tensor_pose_t> = true;
template <>
inline constexpr bool kIsTopLevel<position_quaternion_pose_t> = true;
template <>
inline constexpr bool kIsTopLevel<rodrigues_pose_t> = true;
template <>
inline constexpr bool kIsTopLevel<screw_pose_t> = true;
template <>
inline constexpr bool kIsTopLevel<service_status_t> = true;
template <>
inline constexpr bool kIsTopLevel<service_status2_t> = true;

template <class Msg>
concept TopLevelMessage = kIsTopLevel<Msg>;

/// The contract's channel for a message type.
template <TopLevelMessage Msg>
constexpr std::string_view default_channel() noexcept {
  if constexpr (std::is_same_v<Msg, twist_t>)
    return kTwistChannel;
  else if constexpr (std::is_same_v<Msg, dual_quaternion_pose_t>)
    return kDualQuaternionChannel;
  else if constexpr (std::is_same_v<Msg, dual_tensor_pose_t>)
    return kDualTensorChannel;
  else if constexpr (std::is_same_v<Msg, position_quaternion_pose_t>)
    return kPositionQuaternionChannel;
  else if constexpr (std::is_same_v<Msg, rodrigues_pose_t>)
    return kRodriguesChannel;
  else if constexpr (std::is_same_v<Msg, screw_pose_t>)
    return kScrewChannel;
  else if constexpr (std::is_same_v<Msg, service_status2_t>)
    return kStatus2Channel;
  else
    return kStatusChannel;
}

}  // namespace dualpose::lcm
