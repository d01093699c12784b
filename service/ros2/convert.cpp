#include "ros2/convert.hpp"

#include <limits>

namespace dualpose::service::ros2 {
namespace {

constexpr std::int64_t kNsPerSecond = 1'000'000'000;

geometry_msgs_msg_dds__Vector3_ vector3(const Eigen::Vector3d& v) noexcept { return {v.x(), v.y(), v.z()}; }
geometry_msgs_msg_dds__Point_ point(const Eigen::Vector3d& v) noexcept { return {v.x(), v.y(), v.z()}; }
geometry_msgs_msg_dds__Quaternion_ quaternion(const Eigen::Quaterniond& q) noexcept {
  return {q.x(), q.y(), q.z(), q.w()};
}
Eigen::Vector3d to_core(const geometry_msgs_msg_dds__Vector3_& v) noexcept { return {v.x, v.y, v.z}; }

void set_header(std_msgs_msg_dds__Header_& header, const Time& stamp, const char* frame_id) noexcept {
  header.stamp = stamp;
  header.frame_id = const_cast<char*>(frame_id);  // only read: dds_write serializes it
}

}  // namespace

bool to_ros_time(std::int64_t stamp_ns, Time& out) noexcept {
  // Floor division: nanosec is in [0, 1e9) for negative stamps too (ROS's convention).
  std::int64_t sec = stamp_ns / kNsPerSecond;
  std::int64_t nanosec = stamp_ns % kNsPerSecond;
  if (nanosec < 0) {
    nanosec += kNsPerSecond;
    --sec;
  }
  if (sec < std::numeric_limits<std::int32_t>::min() || sec > std::numeric_limits<std::int32_t>::max()) return false;
  out.sec = static_cast<std::int32_t>(sec);
  out.nanosec = static_cast<std::uint32_t>(nanosec);
  return true;
}

bool to_stamp_ns(const Time& time, std::int64_t& out) noexcept {
  if (time.nanosec >= kNsPerSecond) return false;
  out = static_cast<std::int64_t>(time.sec) * kNsPerSecond + static_cast<std::int64_t>(time.nanosec);
  return true;
}

bool to_core(const TwistStamped& msg, TwistSample& out) noexcept {
  if (!to_stamp_ns(msg.header.stamp, out.stamp_ns)) return false;
  out.seq = out.stamp_ns >= 0 ? static_cast<std::uint64_t>(out.stamp_ns) : 0;
  out.frame = Frame::Body;
  out.twist = DualVector{to_core(msg.twist.angular), to_core(msg.twist.linear)};
  return true;
}

DualVector body_twist(const Pose& pose, const DualVector& twist, Frame frame) noexcept {
  return frame == Frame::Body ? twist : pose.inverse().transform_line(twist);
}

void fill(TransformStamped& msg, const Time& stamp, const char* world_frame, const char* body,
          const Pose& pose) noexcept {
  set_header(msg.header, stamp, world_frame);
  msg.child_frame_id = const_cast<char*>(body);
  msg.transform.translation = vector3(pose.position());
  msg.transform.rotation = quaternion(pose.rotation());
}

void fill(Odometry& msg, const Time& stamp, const char* world_frame, const char* body, const Pose& pose,
          const DualVector& twist_in_body) noexcept {
  set_header(msg.header, stamp, world_frame);
  msg.child_frame_id = const_cast<char*>(body);
  msg.pose.pose.position = point(pose.position());
  msg.pose.pose.orientation = quaternion(pose.rotation());
  msg.twist.twist.linear = vector3(twist_in_body.dual);
  msg.twist.twist.angular = vector3(twist_in_body.primal);
  for (double& c : msg.pose.covariance) c = 0.0;
  for (double& c : msg.twist.covariance) c = 0.0;
}

}  // namespace dualpose::service::ros2
