#include "dds/convert.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace dualpose::dds {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

dualpose_msg_Vector3 nan_vector() noexcept { return {kNaN, kNaN, kNaN}; }
dualpose_msg_DualVector3 nan_dual_vector() noexcept { return {nan_vector(), nan_vector()}; }
// A wire field carries a JSON null as NaN; one NaN component marks the whole field as absent.
bool is_null(const dualpose_msg_Vector3& v) noexcept { return std::isnan(v.x); }

void copy_rows(double (&dst)[9], const Eigen::Matrix3d& m) noexcept {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) dst[3 * r + c] = m(r, c);
}
Eigen::Matrix3d rows(const double (&src)[9]) noexcept {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = src[3 * r + c];
  return m;
}

}  // namespace

std::string_view key_view(const char (&key)[kKeyBytes]) noexcept { return {key, ::strnlen(key, sizeof(key))}; }

bool set_key(char (&dst)[kKeyBytes], std::string_view key) noexcept {
  if (key.size() > wire::kMaxNameBytes) return false;
  std::memcpy(dst, key.data(), key.size());
  dst[key.size()] = '\0';
  return true;
}

dualpose_msg_Vector3 to_wire(const Eigen::Vector3d& v) noexcept { return {v.x(), v.y(), v.z()}; }
dualpose_msg_Quaternion to_wire(const Eigen::Quaterniond& q) noexcept { return {q.w(), q.x(), q.y(), q.z()}; }
dualpose_msg_DualVector3 to_wire(const DualVector& v) noexcept { return {to_wire(v.primal), to_wire(v.dual)}; }
dualpose_msg_DualQuaternion to_wire(const DualQuaternion& q) noexcept { return {to_wire(q.real), to_wire(q.dual)}; }
Eigen::Vector3d to_core(const dualpose_msg_Vector3& v) noexcept { return {v.x, v.y, v.z}; }
Eigen::Quaterniond to_core(const dualpose_msg_Quaternion& q) noexcept { return {q.w, q.x, q.y, q.z}; }
DualVector to_core(const dualpose_msg_DualVector3& v) noexcept { return {to_core(v.primal), to_core(v.dual)}; }
DualQuaternion to_core(const dualpose_msg_DualQuaternion& q) noexcept { return {to_core(q.real), to_core(q.dual)}; }

void to_wire(const TwistSample& s, dualpose_msg_Twist& msg) noexcept {
  msg.stamp_ns = s.stamp_ns;
  msg.seq = s.seq;
  msg.frame = s.frame == Frame::Space ? dualpose_msg_SPACE : dualpose_msg_BODY;
  msg.velocity = to_wire(s.twist);
}

bool to_core(const dualpose_msg_Twist& msg, TwistSample& out) noexcept {
  // The enum arrives as a 32-bit integer from any writer; only the two enumerators are a frame.
  switch (static_cast<int>(msg.frame)) {
    case dualpose_msg_SPACE: out.frame = Frame::Space; break;
    case dualpose_msg_BODY: out.frame = Frame::Body; break;
    default: return false;
  }
  out.stamp_ns = msg.stamp_ns;
  out.seq = msg.seq;
  out.twist = to_core(msg.velocity);
  return true;
}

void fill(dualpose_msg_DualQuaternionPose& msg, const Pose& pose) noexcept {
  msg.pose = to_wire(pose.dual_quaternion());
}

void fill(dualpose_msg_DualTensorPose& msg, const Pose& pose) noexcept {
  const DualTensor t = pose.dual_tensor();
  copy_rows(msg.primal, t.primal);
  copy_rows(msg.dual, t.dual);
}

void fill(dualpose_msg_PositionQuaternionPose& msg, const Pose& pose) noexcept {
  msg.position = to_wire(pose.position());
  msg.orientation = to_wire(pose.rotation());
}

void fill(dualpose_msg_RodriguesPose& msg, const RodriguesVector& v) noexcept {
  msg.order = static_cast<std::uint8_t>(v.order);
  msg.branch = static_cast<std::uint8_t>(v.branch);
  msg.singular = !v.vector.has_value();
  msg.vector = v.vector ? to_wire(*v.vector) : nan_dual_vector();
}

void fill(dualpose_msg_ScrewPose& msg, const Screw& s) noexcept {
  msg.angle = s.angle;
  msg.displacement = s.displacement;
  msg.axis = s.axis ? to_wire(*s.axis) : nan_dual_vector();
  msg.point = s.point ? to_wire(*s.point) : nan_vector();
  msg.pitch = s.pitch ? *s.pitch : kNaN;
  msg.pure_translation = s.pure_translation;
  msg.identity = s.identity;
}

Pose to_pose(const dualpose_msg_DualQuaternionPose& msg) noexcept {
  return Pose::from_dual_quaternion(to_core(msg.pose));
}

Pose to_pose(const dualpose_msg_DualTensorPose& msg) noexcept {
  return Pose::from_dual_tensor(DualTensor{rows(msg.primal), rows(msg.dual)});
}

Pose to_pose(const dualpose_msg_PositionQuaternionPose& msg) noexcept {
  return Pose::from_rotation_position(to_core(msg.orientation), to_core(msg.position));
}

RodriguesVector to_core(const dualpose_msg_RodriguesPose& msg) noexcept {
  RodriguesVector v{msg.order, msg.branch, std::nullopt};
  if (!msg.singular) v.vector = to_core(msg.vector);
  return v;
}

Screw to_core(const dualpose_msg_ScrewPose& msg) noexcept {
  Screw s{msg.angle, msg.displacement, std::nullopt, std::nullopt, std::nullopt, msg.pure_translation, msg.identity};
  if (!is_null(msg.axis.primal)) s.axis = to_core(msg.axis);
  if (!is_null(msg.point)) s.point = to_core(msg.point);
  if (!std::isnan(msg.pitch)) s.pitch = msg.pitch;
  return s;
}

}  // namespace dualpose::dds
