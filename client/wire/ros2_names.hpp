#pragma once
// Topic names and frame ids of dualposed's ROS 2 profile, with ROS 2's own rules for them: what the
// configuration checks and the ROS 2 transport uses (header-only, like the rest of wire/).
//
// A DDS topic "rt/<name>" is the ROS 2 topic "/<name>" (rmw_cyclonedds and rmw_fastrtps both map
// topics so). ROS 2 (Humble, rmw_validate_full_topic_name) accepts a topic name made of tokens
// [A-Za-z0-9_]+ separated by single '/', no token starting with a digit, at most 247 characters.
// A tf frame id may be any string that does not start with '/' (tf2 strips or rejects that).
#include <cstddef>
#include <string>
#include <string_view>

namespace dualpose::wire::ros2 {

namespace detail {

inline bool token_char(char c) noexcept {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

}  // namespace detail

inline constexpr std::string_view kDefaultNamespace = "dualpose";
inline constexpr std::string_view kDefaultWorldFrame = "world";
/// The longest ROS 2 topic name (RMW_TOPIC_MAX_NAME_LENGTH, leading '/' included).
inline constexpr std::size_t kMaxTopicName = 255 - 8;

/// Why `path` cannot be written between slashes of a ROS 2 topic name (one or more tokens joined
/// by single '/'), or nullptr when it can.
inline const char* topic_path_error(std::string_view path) noexcept {
  if (path.empty()) return "is empty";
  if (path.front() == '/') return "starts with '/'";
  if (path.back() == '/') return "ends with '/'";
  for (std::size_t i = 0; i < path.size(); ++i) {
    const char c = path[i];
    if (c == '/') {
      if (path[i + 1] == '/') return "has a repeated '/'";  // i + 1 < size: path does not end with '/'
      continue;
    }
    if (!detail::token_char(c)) return "has a character other than A-Z, a-z, 0-9, '_' and '/'";
    if ((i == 0 || path[i - 1] == '/') && c >= '0' && c <= '9') return "has a name token that starts with a digit";
  }
  return nullptr;
}
/// Why `frame` cannot be a tf frame id (empty, or a leading '/'), or nullptr when it can.
inline const char* frame_id_error(std::string_view frame) noexcept {
  if (frame.empty()) return "is empty";
  if (frame.front() == '/') return "starts with '/'";
  return nullptr;
}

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
  std::string odom(std::string_view body) const {
    if (topic_path_error(body) != nullptr) return {};
    std::string name = "rt/" + ns_ + "/";
    name.append(body);
    name += "/odom";
    if (name.size() - 2 > kMaxTopicName) return {};  // "rt/" is "/" in ROS
    return name;
  }

 private:
  std::string ns_;
};

/// The ROS 2 name of a DDS topic name: "rt/x/y" is "/x/y".
inline std::string ros_topic(std::string_view dds_topic) {
  if (dds_topic.substr(0, 3) != "rt/") return std::string(dds_topic);
  std::string name(dds_topic.substr(2));  // from the '/' after "rt"
  return name;
}

}  // namespace dualpose::wire::ros2
