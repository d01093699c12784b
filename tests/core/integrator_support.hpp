#pragma once
/// @file integrator_support.hpp
/// Helpers of the integrator tests only (integrator_*_test.cpp): the lists of methods, holds and
/// frames, the closed form of a constant twist, pose error measures, SE(3) defects, and bitwise
/// comparison of integrator states. General helpers (random poses, near()) are in test_support.hpp.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <string>

#include "dualpose/exponential.hpp"
#include "dualpose/integrator.hpp"
#include "test_support.hpp"

namespace dualpose::test {

inline constexpr std::array<Method, 3> kMethods{Method::CayleyRk4, Method::CayleyExact, Method::RodriguesRk4};
inline constexpr std::array<Hold, 4> kHolds{Hold::Forward, Hold::Backward, Hold::Linear, Hold::Cubic};
inline constexpr std::array<Frame, 2> kFrames{Frame::Space, Frame::Body};
inline constexpr int kMaxIntegratorOrder = 6;   ///< n = 1..6 in the accuracy tests
inline constexpr std::int64_t kMs = 1'000'000;  ///< one millisecond in stamp units (ns)

/// A configuration that differs from the default in method, hold, order and step only.
inline IntegratorConfig config_with(Method m, Hold h, int n = 2, double max_step_s = IntegratorConfig{}.max_step_s) {
  IntegratorConfig c;
  c.method = m;
  c.hold = h;
  c.order = n;
  c.max_step_s = max_step_s;
  return c;
}

inline std::string describe(Method m, Hold h, int n, Frame f) {
  return std::string(to_string(m)) + " hold=" + to_string(h) + " n=" + std::to_string(n) + " frame=" + to_string(f);
}

inline TwistSample make_sample(std::int64_t stamp_ns, std::uint64_t seq, const DualVector& twist,
                               Frame frame = Frame::Space) {
  TwistSample s;
  s.stamp_ns = stamp_ns;
  s.seq = seq;
  s.frame = frame;
  s.twist = twist;
  return s;
}

/// The exact pose after a twist held constant for t seconds from `initial`:
/// exp(t w_hat) initial (space frame) or initial exp(t wB_hat) (body frame).
inline Pose constant_twist_pose(const Pose& initial, const DualVector& twist, Frame frame, double t) {
  const Pose step = exp(t * twist);
  return frame == Frame::Space ? step * initial : initial * step;
}

/// The rotation angle (rad) of R_got^T R_expected.
inline double attitude_error(const Pose& got, const Pose& expected) {
  const Eigen::Quaterniond d = got.raw().real.conjugate() * expected.raw().real;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

/// One number for how far a pose is from the expected one: the larger of the attitude error (rad)
/// and the position error relative to max(1, |rho_expected|).
inline double pose_error(const Pose& got, const Pose& expected) {
  const double scale = std::max(1.0, expected.position().norm());
  return std::max(attitude_error(got, expected), (got.position() - expected.position()).norm() / scale);
}

/// Asserts pose_error <= tol, printing both poses otherwise.
inline ::testing::AssertionResult pose_near(const Pose& got, const Pose& expected, double tol) {
  const double err = pose_error(got, expected);
  if (std::isfinite(err) && err <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "pose error " << fmt(err) << " > " << fmt(tol) << "\n  got      "
                                       << fmt(got.dual_quaternion()) << "\n  expected "
                                       << fmt(expected.dual_quaternion());
}

/// How far a pose is off SE(3).
struct Se3Defect {
  double orthogonality = 0.0;       ///< max |(Rh^T Rh - I).primal|
  double orthogonality_dual = 0.0;  ///< max |(Rh^T Rh).dual| / max(1, |rho|)
  double unit = 0.0;                ///< | |q_r| - 1 |
  double real_dot_dual = 0.0;       ///< |q_r . q_d| / max(1, |q_d|)
  double max() const { return std::max({orthogonality, orthogonality_dual, unit, real_dot_dual}); }
};

inline Se3Defect se3_defect(const Pose& pose) {
  const DualTensor rh = pose.dual_tensor();
  const DualTensor rtr = rh.transpose() * rh;
  const DualQuaternion& q = pose.raw();
  Se3Defect d;
  d.orthogonality = (rtr.primal - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  d.orthogonality_dual = rtr.dual.cwiseAbs().maxCoeff() / std::max(1.0, pose.position().norm());
  d.unit = std::abs(q.real.norm() - 1.0);
  d.real_dot_dual = std::abs(q.real.coeffs().dot(q.dual.coeffs())) / std::max(1.0, q.dual.norm());
  return d;
}

/// Bitwise equality of two objects' representations (doubles compared as bits: -0 != +0, NaN == same NaN).
template <typename T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(static_cast<const void*>(&a), static_cast<const void*>(&b), sizeof(T)) == 0;
}

/// Two integrator states are bit-for-bit the same, field by field (padding excluded).
inline ::testing::AssertionResult same_state(const BodyState& a, const BodyState& b) {
  auto fail = [](const char* field) { return ::testing::AssertionFailure() << "BodyState." << field << " differs"; };
  if (!same_bits(a.pose.raw(), b.pose.raw()))
    return fail("pose") << ": " << fmt(a.pose.raw()) << " vs " << fmt(b.pose.raw());
  if (!same_bits(a.chart_origin.raw(), b.chart_origin.raw())) return fail("chart_origin");
  if (!same_bits(a.rodrigues.primal, b.rodrigues.primal) || !same_bits(a.rodrigues.dual, b.rodrigues.dual))
    return fail("rodrigues");
  for (int k = 0; k < BodyState::kHistory; ++k) {
    if (!same_bits(a.twist[k].primal, b.twist[k].primal) || !same_bits(a.twist[k].dual, b.twist[k].dual))
      return fail("twist") << "[" << k << "]";
    if (a.stamp_ns[k] != b.stamp_ns[k]) return fail("stamp_ns") << "[" << k << "]";
  }
  if (a.seq != b.seq) return fail("seq");
  if (a.history != b.history) return fail("history");
  if (a.frame != b.frame) return fail("frame");
  return ::testing::AssertionSuccess();
}

/// Pushes a sample that must be accepted.
inline ::testing::AssertionResult push_accepted(BodyIntegrator& body, const TwistSample& s) {
  const SampleStatus status = body.push(s);
  if (accepted(status)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "sample stamp_ns=" << s.stamp_ns << " seq=" << s.seq << " twist "
                                       << fmt(s.twist) << " rejected: " << to_string(status);
}

/// Quotable figures: printed and recorded as test properties (they land in the XML report).
inline void report(const std::string& key, double value) {
  std::cout << "[ figure   ] " << key << " = " << fmt(value) << std::endl;
  ::testing::Test::RecordProperty(key, fmt(value));
}

}  // namespace dualpose::test
