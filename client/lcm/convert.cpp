#include "lcm/convert.hpp"

#include <limits>

namespace dualpose::lcm {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

vector3_t wire(const Eigen::Vector3d& v) noexcept {
  vector3_t w;
  w.x = v.x();
  w.y = v.y();
  w.z = v.z();
  return w;
}
vector3_t wire_nan() noexcept { return wire(Eigen::Vector3d::Constant(kNaN)); }
dual_vector3_t wire(const DualVector& v) noexcept {
  dual_vector3_t w;
  w.primal = wire(v.primal);
  w.dual = wire(v.dual);
  return w;
}
dual_vector3_t wire_nan_dual() noexcept {
  dual_vector3_t w;
  w.primal = wire_nan();
  w.dual = wire_nan();
  return w;
}
quaternion_t wire(const Eigen::Quaterniond& q) noexcept {
  quaternion_t w;
  w.w = q.w();
  w.x = q.x();
  w.y = q.y();
  w.z = q.z();
  return w;
}

// Unsigned counters travel bit for bit in LCM's signed integers (see convert.hpp).
std::int64_t wire_u64(std::uint64_t v) noexcept { return static_cast<std::int64_t>(v); }

template <class Msg>
void set_header(const PoseHeader& h, Msg& out) {
  out.body.assign(h.body.data(), h.body.size());
  out.stamp_ns = h.stamp_ns;
  out.seq = wire_u64(h.seq);
}

void row_major(const Eigen::Matrix3d& m, double (&out)[9]) noexcept {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[3 * r + c] = m(r, c);
}
Eigen::Matrix3d row_major(const double (&in)[9]) noexcept {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = in[3 * r + c];
  return m;
}

}  // namespace

Eigen::Vector3d to_core(const vector3_t& v) noexcept { return {v.x, v.y, v.z}; }
DualVector to_core(const dual_vector3_t& v) noexcept { return {to_core(v.primal), to_core(v.dual)}; }
Eigen::Quaterniond to_core(const quaternion_t& q) noexcept { return {q.w, q.x, q.y, q.z}; }

void to_wire(std::string_view body, const TwistSample& s, twist_t& out) {
  out.body.assign(body.data(), body.size());
  out.stamp_ns = s.stamp_ns;
  out.seq = wire_u64(s.seq);
  out.frame = static_cast<std::int8_t>(s.frame == Frame::Body ? 1 : 0);
  out.velocity = wire(s.twist);
}

TwistSample to_core(const twist_t& m) noexcept {
  TwistSample s;
  s.stamp_ns = m.stamp_ns;
  s.seq = static_cast<std::uint64_t>(m.seq);
  s.frame = m.frame == 1 ? Frame::Body : Frame::Space;
  s.twist = to_core(m.velocity);
  return s;
}

void to_wire(const PoseHeader& h, const Pose& p, dual_quaternion_pose_t& out) {
  set_header(h, out);
  const DualQuaternion dq = p.dual_quaternion();  // canonical: real w >= 0
  out.pose.real = wire(dq.real);
  out.pose.dual = wire(dq.dual);
}

void to_wire(const PoseHeader& h, const Pose& p, dual_tensor_pose_t& out) {
  set_header(h, out);
  const DualTensor t = p.dual_tensor();
  row_major(t.primal, out.primal);
  row_major(t.dual, out.dual);
}

void to_wire(const PoseHeader& h, const Pose& p, position_quaternion_pose_t& out) {
  set_header(h, out);
  out.position = wire(p.position());
  out.orientation = wire(p.rotation());
}

void to_wire(const PoseHeader& h, const RodriguesVector& v, rodrigues_pose_t& out) {
  set_header(h, out);
  out.order = static_cast<std::int8_t>(v.order);  // CayleyOrder bounds it (<= 16)
  out.branch = static_cast<std::int8_t>(v.branch);
  out.singular = !v.vector.has_value();
  out.vector = v.vector ? wire(*v.vector) : wire_nan_dual();
}

void to_wire(const PoseHeader& h, const Pose& p, const CayleyOrder& order, rodrigues_pose_t& out, int branch) {
  to_wire(h, rodrigues(p, order, branch), out);
}

void to_wire(const PoseHeader& h, const Screw& s, screw_pose_t& out) {
  set_header(h, out);
  out.angle = s.angle;
  out.displacement = s.displacement;
  out.axis = s.axis ? wire(*s.axis) : wire_nan_dual();
  out.point = s.point ? wire(*s.point) : wire_nan();
  out.pitch = s.pitch ? *s.pitch : kNaN;
  out.pure_translation = s.pure_translation;
  out.identity = s.identity;
}

void to_wire(const PoseHeader& h, const Pose& p, screw_pose_t& out) { to_wire(h, screw(p), out); }

void to_wire(const StatusSample& s, service_status_t& out) {
  out.instance.assign(s.instance.data(), s.instance.size());
  out.stamp_ns = s.stamp_ns;
  out.bodies = static_cast<std::int32_t>(s.bodies);
  out.twists_received = wire_u64(s.twists_received);
  out.twists_rejected = wire_u64(s.twists_rejected);
  out.poses_published = wire_u64(s.poses_published);
  out.latency_p50_us = s.latency_p50_us;
  out.latency_p99_us = s.latency_p99_us;
}

DualQuaternion to_core(const dual_quaternion_t& q) noexcept { return {to_core(q.real), to_core(q.dual)}; }

Pose to_pose(const dual_quaternion_pose_t& m) noexcept { return Pose::from_dual_quaternion(to_core(m.pose)); }

Pose to_pose(const position_quaternion_pose_t& m) noexcept {
  return Pose::from_rotation_position(to_core(m.orientation), to_core(m.position));
}

DualTensor to_core(const dual_tensor_pose_t& m) noexcept { return {row_major(m.primal), row_major(m.dual)}; }

RodriguesVector to_core(const rodrigues_pose_t& m) noexcept {
  RodriguesVector v{m.order, m.branch, std::nullopt};
  if (!m.singular) v.vector = to_core(m.vector);
  return v;
}

Screw to_core(const screw_pose_t& m) noexcept {
  Screw s{};
  s.angle = m.angle;
  s.displacement = m.displacement;
  s.identity = m.identity;
  s.pure_translation = m.pure_translation;
  if (!s.identity) {
    s.axis = to_core(m.axis);
    s.point = to_core(m.point);
    if (!s.pure_translation) s.pitch = m.pitch;
  }
  return s;
}

}  // namespace dualpose::lcm
