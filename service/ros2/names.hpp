#pragma once
// Topic names and frame ids of the ROS 2 profile, with ROS 2's own rules for them.
//
// A DDS topic "rt/<name>" is the ROS 2 topic "/<name>" (rmw_cyclonedds and rmw_fastrtps both map
// topics so). ROS 2 (Humble, rmw_validate_full_topic_name) accepts a topic name made of tokens
// [A-Za-z0-9_]+ separated by single '/', no token starting with a digit, at most 247 characters.
// A tf frame id may be any string that does not start with '/' (tf2 strips or rejects that).
#include <cstddef>
#include <string>
#include <string_view>

namespace dualpose::service::ros2 {

inline constexpr std::string_view kDefaultNamespace = "dualpose";
inline constexpr std::string_view kDefaultWorldFrame = "world";
/// The longest ROS 2 topic name (RMW_TOPIC_MAX_NAME_LENGTH, leading '/' included).
inline constexpr std::size_t kMaxTopicName = 255 - 8;

/// Why `path` cannot be written between slashes of a ROS 2 topic name (one or more tokens joined
/// by single '/'), or nullptr when it can.
const char* topic_path_error(std::string_view path) noexcept;
/// Why `frame` cannot be a tf frame id (empty, or a leading '/'), or nullptr when it can.
const char* frame_id_error(std::string_view frame) noexcept;

/// The DDS topic names of one namespace (a valid topic path: check with topic_path_error first).
class TopicNames {
 public:
  explicit TopicNames(std::string ns) : ns_(std::move(ns)) {}
  const std::string& ns() const noexcept { return ns_; }
  /// rt/<ns>/twist: geometry_msgs/msg/TwistStamped in.
  std::string twist() const { return "rt/" + ns_ + "/twist"; }
  /// rt/tf: tf2_msgs/msg/TFMessage out (not namespaced, as tf2 listens there).
  static std::string tf() { return "rt/tf"; }
  /// rt/<ns>/<body>/odom, or "" when the body's name cannot be part of a ROS 2 topic name.
  std::string odom(std::string_view body) const;

 private:
  std::string ns_;
};

/// The ROS 2 name of a DDS topic name: "rt/x/y" is "/x/y".
std::string ros_topic(std::string_view dds_topic);

}  // namespace dualpose::service::ros2
