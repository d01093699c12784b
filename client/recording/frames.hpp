#pragma once
/// @file recording/frames.hpp
/// The derived `/dualpose/frames` channel of a recording (docs/mcap.md): one
/// foxglove.FrameTransforms message (json) per pose update, parent the world frame, child the
/// body, so that Foxglove's 3D panel places every body of the file. The transform's numbers are
/// the recorded pose's own: a position_quaternion pose is copied as it is; a dual quaternion or a
/// dual tensor goes through the core's Pose once.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "dds/topics.hpp"
#include "dualpose/pose.hpp"

namespace dualpose::recording {

inline constexpr std::string_view kFramesTopic = "/dualpose/frames";
inline constexpr std::string_view kFramesSchemaName = "foxglove.FrameTransforms";
inline constexpr std::string_view kDefaultWorldFrame = "world";

/// {"transforms":[{"timestamp":{"sec":..,"nsec":..},"parent_frame_id":world,"child_frame_id":body,
/// "translation":{"x":..,"y":..,"z":..},"rotation":{"x":..,"y":..,"z":..,"w":..}}]}
std::string frame_transforms_json(std::string_view world, std::string_view body, std::int64_t stamp_ns,
                                  const double (&translation)[3], const double (&rotation_wxyz)[4]);
/// The same from a core pose.
std::string frame_transforms_json(std::string_view world, std::string_view body, std::int64_t stamp_ns,
                                  const Pose& pose);

/// The frames message of one recorded pose sample of wire type Msg (PositionQuaternionPose,
/// DualQuaternionPose, DualTensorPose); throws CdrError for bytes that do not decode.
template <class Msg>
std::string frames_of(std::string_view world, std::span<const std::uint8_t> cdr);

}  // namespace dualpose::recording
