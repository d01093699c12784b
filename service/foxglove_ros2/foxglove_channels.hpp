#pragma once
// The ROS 2 profile's Foxglove channels (docs/foxglove.md §ROS 2 CDR channels): with --ros2 and
// --foxglove, the server offers the profile's messages as ROS 2 CDR, as a ROS 2 Foxglove bridge
// would, encoding "cdr", schemaEncoding "ros2msg":
//   /tf                 tf2_msgs/msg/TFMessage, world_frame -> every body (the transforms of rt/tf),
//                       one message per batch of updates;
//   /<ns>/<body>/odom   nav_msgs/msg/Odometry of one body (rt/<ns>/<body>/odom's messages), one
//                       channel per body, advertised with the body's first pose (up to
//                       foxglove.max_body_channels bodies) and unadvertised when it leaves.
// The bytes are those of the DDS writers (ros2/cdr.hpp); the schema is the type's .msg definition
// followed by those of the types it uses (idl/ros2/msg), in rosbag2's concatenated form.
#include "ros2/tf_odom_sink.hpp"

#include "foxglove/channel.hpp"

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace dualpose::service::ros2 {

/// The concatenated ros2msg definition of `type` ("tf2_msgs/msg/TFMessage"): its .msg text, then
/// for each type it uses (depth first, once each) a line of 80 '=', "MSG: pkg/Name" and that
/// .msg text. builtin_interfaces/Time and Duration are left out, as readers know them.
/// Throws std::logic_error for a type whose .msg is not compiled in.
std::string ros2msg_definition(std::string_view type);

std::vector<std::unique_ptr<foxglove::Channel>> foxglove_channels(const SinkOptions& options);
std::unique_ptr<foxglove::BodyChannels> foxglove_body_channels(const SinkOptions& options);

}  // namespace dualpose::service::ros2
