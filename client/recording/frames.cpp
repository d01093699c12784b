#include "recording/frames.hpp"

#include "dds/convert.hpp"
#include "json/json_fwd.hpp"
#include "json/pose_schema.hpp"
#include "recording/cdr.hpp"

#include <nlohmann/json.hpp>

namespace dualpose::recording {

std::string frame_transforms_json(std::string_view world, std::string_view body, std::int64_t stamp_ns,
                                  const double (&translation)[3], const double (&rotation_wxyz)[4]) {
  const json::Json transform{
      {"timestamp", json::time_to_json(stamp_ns)},
      {"parent_frame_id", world},
      {"child_frame_id", body},
      {"translation", {{"x", translation[0]}, {"y", translation[1]}, {"z", translation[2]}}},
      {"rotation",
       {{"x", rotation_wxyz[1]}, {"y", rotation_wxyz[2]}, {"z", rotation_wxyz[3]}, {"w", rotation_wxyz[0]}}}};
  return json::Json{{"transforms", json::Json::array({transform})}}.dump();
}

std::string frame_transforms_json(std::string_view world, std::string_view body, std::int64_t stamp_ns,
                                  const Pose& pose) {
  const Eigen::Vector3d p = pose.position();
  const Eigen::Quaterniond q = pose.rotation();
  const double translation[3] = {p.x(), p.y(), p.z()};
  const double rotation[4] = {q.w(), q.x(), q.y(), q.z()};
  return frame_transforms_json(world, body, stamp_ns, translation, rotation);
}

template <>
std::string frames_of<dualpose_msg_PositionQuaternionPose>(std::string_view world, std::span<const std::uint8_t> cdr) {
  const auto m = decode<dualpose_msg_PositionQuaternionPose>(cdr);
  const double translation[3] = {m.position.x, m.position.y, m.position.z};
  const double rotation[4] = {m.orientation.w, m.orientation.x, m.orientation.y, m.orientation.z};
  return frame_transforms_json(world, dds::key_view(m.body), m.stamp_ns, translation, rotation);
}

template <>
std::string frames_of<dualpose_msg_DualQuaternionPose>(std::string_view world, std::span<const std::uint8_t> cdr) {
  const auto m = decode<dualpose_msg_DualQuaternionPose>(cdr);
  return frame_transforms_json(world, dds::key_view(m.body), m.stamp_ns, dds::to_pose(m));
}

template <>
std::string frames_of<dualpose_msg_DualTensorPose>(std::string_view world, std::span<const std::uint8_t> cdr) {
  const auto m = decode<dualpose_msg_DualTensorPose>(cdr);
  return frame_transforms_json(world, dds::key_view(m.body), m.stamp_ns, dds::to_pose(m));
}

}  // namespace dualpose::recording
