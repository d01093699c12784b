#pragma once
/// @file recording/schemas.hpp
/// The schemas a recording carries (docs/mcap.md §Layout), built from the repository's own
/// definitions compiled into the library:
///   - omgidl (dualpose's DDS types): self-contained IDL text, the definitions of
///     idl/dualpose.idl that the type needs, in the file's order, inside its modules;
///   - ros2msg (the ROS 2 profile): the type's .msg file followed by every .msg it uses, each
///     after a line of 80 '=' and "MSG: pkg/Name", exactly as rosbag2 writes them
///     (rosbag2_cpp's LocalMessageDefinitionSource: dependencies in sorted order, depth first);
///   - jsonschema: foxglove.FrameTransforms, unchanged from foxglove/schemas.
#include <string>
#include <string_view>

namespace dualpose::recording {

/// `type` is a full IDL name, e.g. "dualpose::msg::Twist"; throws std::invalid_argument for a
/// type idl/dualpose.idl does not define.
std::string omgidl_schema(std::string_view type);
/// `type` is a ROS 2 name, e.g. "geometry_msgs/msg/TwistStamped"; throws std::invalid_argument
/// for one idl/ros2/msg does not hold.
std::string ros2msg_schema(std::string_view type);
/// The JSON Schema of foxglove.FrameTransforms.
const std::string& frame_transforms_schema();

}  // namespace dualpose::recording
