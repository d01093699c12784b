#include "ros2/names.hpp"

namespace dualpose::service::ros2 {
namespace {

bool token_char(char c) noexcept {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

}  // namespace

const char* topic_path_error(std::string_view path) noexcept {
  if (path.empty()) return "is empty";
  if (path.front() == '/') return "starts with '/'";
  if (path.back() == '/') return "ends with '/'";
  for (std::size_t i = 0; i < path.size(); ++i) {
    const char c = path[i];
    if (c == '/') {
      if (path[i + 1] == '/') return "has a repeated '/'";  // i + 1 < size: path does not end with '/'
      continue;
    }
    if (!token_char(c)) return "has a character other than A-Z, a-z, 0-9, '_' and '/'";
    if ((i == 0 || path[i - 1] == '/') && c >= '0' && c <= '9') return "has a name token that starts with a digit";
  }
  return nullptr;
}

const char* frame_id_error(std::string_view frame) noexcept {
  if (frame.empty()) return "is empty";
  if (frame.front() == '/') return "starts with '/'";
  return nullptr;
}

std::string TopicNames::odom(std::string_view body) const {
  if (topic_path_error(body) != nullptr) return {};
  std::string name = "rt/" + ns_ + "/";
  name.append(body);
  name += "/odom";
  if (name.size() - 2 > kMaxTopicName) return {};  // "rt/" is "/" in ROS
  return name;
}

std::string ros_topic(std::string_view dds_topic) {
  if (dds_topic.substr(0, 3) != "rt/") return std::string(dds_topic);
  std::string name(dds_topic.substr(2));  // from the '/' after "rt"
  return name;
}

}  // namespace dualpose::service::ros2
