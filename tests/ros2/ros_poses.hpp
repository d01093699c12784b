#pragma once
/// @file ros2/ros_poses.hpp
/// The harness's twist samples as ROS 2 TwistStamped fields, and the poses a ROS 2 node received
/// on /tf compared with `dualpose integrate`'s (tests/ros2, and tests/security's ROS 2 profile
/// under DDS Security).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "harness.hpp"
#include "ros_node.hpp"

#include <nlohmann/json.hpp>

namespace dualpose::it {

inline constexpr std::int64_t kNsPerSecond = 1'000'000'000;

/// One sample of the harness's stream as the TwistStamped fields.
struct RosTwist {
  std::string body;
  std::int32_t sec;
  std::uint32_t nanosec;
  double linear[3], angular[3];
};
inline RosTwist ros_twist(const Json& sample) {
  EXPECT_EQ(sample.at("frame"), "body");
  const std::int64_t ns = sample.at("stamp_ns").get<std::int64_t>();
  RosTwist t{sample.at("body").get<std::string>(),
             static_cast<std::int32_t>(ns / kNsPerSecond),
             static_cast<std::uint32_t>(ns % kNsPerSecond),
             {},
             {}};
  for (int i = 0; i < 3; ++i) {
    t.linear[i] = sample.at("twist").at("dual").at(i).get<double>();
    t.angular[i] = sample.at("twist").at("primal").at(i).get<double>();
  }
  return t;
}

inline std::int64_t stamp_of(const std_msgs_msg_dds__Header_& h) {
  return static_cast<std::int64_t>(h.stamp.sec) * kNsPerSecond + h.stamp.nanosec;
}

/// The position_quaternion JSON form (docs/protocol.md §JSON forms) of a ROS pose.
/// (A position is a Vector3 in a Transform, a Point in a Pose.)
template <class Position>
Json position_quaternion(const Position& p, const geometry_msgs_msg_dds__Quaternion_& q) {
  return {{"position", {p.x, p.y, p.z}}, {"orientation", {q.w, q.x, q.y, q.z}}};
}

/// Bodies by name from the transforms.
inline std::map<std::string, std::vector<const geometry_msgs_msg_dds__TransformStamped_*>> transforms_by_body(
    const std::vector<ros2_node::Received<tf2_msgs_msg_dds__TFMessage_>>& messages) {
  std::map<std::string, std::vector<const geometry_msgs_msg_dds__TransformStamped_*>> out;
  for (const auto& m : messages)
    for (std::uint32_t i = 0; i < m.msg->transforms._length; ++i)
      out[m.msg->transforms._buffer[i].child_frame_id].push_back(&m.msg->transforms._buffer[i]);
  return out;
}

/// Lines by their body.
inline std::map<std::string, std::vector<Json>> by_body(const std::vector<Json>& lines) {
  std::map<std::string, std::vector<Json>> out;
  for (const Json& line : lines) out[line.at("body").get<std::string>()].push_back(line);
  return out;
}

/// The transforms of one body equal its offline integration (stamp and pose, bitwise).
inline void expect_tf_equals(const std::vector<const geometry_msgs_msg_dds__TransformStamped_*>& got,
                             const std::vector<Json>& expected, const std::string& world) {
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    const auto& t = *got[i];
    EXPECT_STREQ(t.header.frame_id, world.c_str());
    EXPECT_EQ(stamp_of(t.header), expected[i].at("stamp_ns").get<std::int64_t>());
    expect_bitwise_equal(position_quaternion(t.transform.translation, t.transform.rotation),
                         expected[i].at("position_quaternion"),
                         "tf " + std::string(t.child_frame_id) + " #" + std::to_string(i));
  }
}

}  // namespace dualpose::it
