#pragma once
/// @file recording/inputs.hpp
/// A recording's inputs as the JSON lines `dualpose integrate` reads (`integrate --input
/// FILE.mcap`): each twist and set pose, in log-time order, as the very objects the JSONL path
/// parses, so that both paths run the same code from there on and print the same lines.
///   - dualpose::msg::Twist -> {"body","stamp_ns","seq","frame","twist":{"primal","dual"}}
///   - set_pose (DualQuaternionPose) -> {"body","stamp_ns","set_pose":{"dual_quaternion":..}}
///   - ROS 2 geometry_msgs/msg/TwistStamped -> a body-frame twist of body header.frame_id, angular
///     then linear, its seq the stamp in ns as dualposed --ros2 reads it (service/ros2/convert.hpp).
#include <cstdint>
#include <functional>
#include <string>

#include "json/json_fwd.hpp"
#include "mcap/reader.hpp"

namespace dualpose::recording {

/// The consumer of one input line (`where`: its channel and log time, for a message).
using InputVisitor = std::function<void(const json::Json& line, const std::string& where)>;

/// Calls `visit` for each input message of `reader`. A message that does not decode is passed
/// as {"error": ...} (with `where` naming its channel and log time) and the file goes on.
/// Throws std::invalid_argument when the file has no twist channel at all.
void for_each_input(mcap::Reader& reader, const InputVisitor& visit);

}  // namespace dualpose::recording
