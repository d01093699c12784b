#pragma once
// ROS 2 messages <-> core, the profile's thin adapters (like client/dds/convert.hpp): copies and
// renames only; noexcept and allocation-free, for Cyclone's receive thread.
//
// Conventions (docs/ros2.md): a TwistStamped is a body-frame twist (ROS's child-frame twist):
// twist.angular is w_B (the primal part), twist.linear the body origin's velocity in body axes
// (the dual part). geometry_msgs Quaternion is (x, y, z, w); the orientation sent is the pose's
// rotation with w >= 0, as on every dualpose topic.
#include "ros2/types.hpp"

#include <dualpose/integrator.hpp>
#include <dualpose/pose.hpp>

#include <cstdint>

namespace dualpose::service::ros2 {

/// builtin_interfaces/Time (sec, nanosec in [0, 1e9)) of a stamp in nanoseconds; false (and `out`
/// untouched) when the seconds do not fit int32 (before 1901 or after 2038 on the Unix epoch).
[[nodiscard]] bool to_ros_time(std::int64_t stamp_ns, Time& out) noexcept;
/// The stamp in nanoseconds of a Time; false when nanosec is not below 1e9. Every int32 second
/// fits: the result is exact.
[[nodiscard]] bool to_stamp_ns(const Time& time, std::int64_t& out) noexcept;

/// The sample of a TwistStamped: stamp from header.stamp, frame body, twist angular + eps linear;
/// seq the stamp in nanoseconds (ROS has none): a body's seqs then increase exactly as its stamps
/// do, so a late sample inside the reorder window has a seq between its neighbours' and is put in
/// its place, as one with its own seq on the dualpose topic. A stamp before 1970 gets seq 0 (the
/// source refuses it). False for a stamp whose nanosec is out of range.
[[nodiscard]] bool to_core(const TwistStamped& msg, TwistSample& out) noexcept;

/// The twist of a body in its own axes (ROS's child-frame twist) from a twist in `frame`:
/// a body-frame twist as it is, a space-frame one as Rh^T w_hat (docs/math.md §Conventions).
DualVector body_twist(const Pose& pose, const DualVector& twist, Frame frame) noexcept;

/// world_frame -> body at `stamp`: translation = the body origin's world position, rotation = R.
/// The strings are referenced, not copied: they must live until the message is written.
void fill(TransformStamped& msg, const Time& stamp, const char* world_frame, const char* body,
          const Pose& pose) noexcept;
/// The pose in world_frame and `twist_in_body` in the body frame; covariances are all zero (the
/// pose is the integral of the twists received, with no noise model: docs/ros2.md).
void fill(Odometry& msg, const Time& stamp, const char* world_frame, const char* body, const Pose& pose,
          const DualVector& twist_in_body) noexcept;

}  // namespace dualpose::service::ros2
