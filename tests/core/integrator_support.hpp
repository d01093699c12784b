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

inline constexpr std::array<Method, kEnumCount<Method>> kMethods = enum_values<Method>();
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

// The classic coning motion: the body's attitude is a rotation by the half-angle theta about a
// horizontal axis that itself turns at Omega,
//   R(t) = Rz(Omega t) Rx(theta) Rz(-Omega t)  = rotation by theta about (cos Omega t, sin Omega t, 0),
// so the body z axis sweeps a cone of half-angle theta about the space z axis. Its body angular
// velocity: with d/dt Rz(phi) = skew(z) Rz(phi) phi_dot,
//   R_dot = Omega (skew(z) R - R skew(z))  =>  skew(wB) = R^T R_dot = Omega (skew(R^T z) - skew(z)),
//   R^T z = Rz(Omega t) Rx(-theta) z = (-sin(theta) sin(Omega t), sin(theta) cos(Omega t), cos(theta)),
//   wB(t) = Omega (-sin(theta) sin(Omega t), sin(theta) cos(Omega t), cos(theta) - 1).
// No translation: the dual part of the twist is zero and rho stays 0.
struct Coning {
  double theta = 0.1;
  double omega = 2.0 * kPi * 10.0;
  Pose pose(double t) const {
    const Eigen::Vector3d axis(std::cos(omega * t), std::sin(omega * t), 0.0);
    return Pose::from_rotation_position(Eigen::Quaterniond(Eigen::AngleAxisd(theta, axis)), Eigen::Vector3d::Zero());
  }
  DualVector body_twist(double t) const {
    const double st = std::sin(theta);
    return {omega * Eigen::Vector3d(-st * std::sin(omega * t), st * std::cos(omega * t), std::cos(theta) - 1.0),
            Eigen::Vector3d::Zero()};
  }
  /// The twist in either frame: the space twist is Rh wB_hat (Rh_dot Rh^T = Rh skew(wB_hat) Rh^T).
  DualVector twist(double t, Frame frame) const {
    return frame == Frame::Body ? body_twist(t) : pose(t).transform_line(body_twist(t));
  }
};

/// Two constant screws with different axes composed, g(t) = exp(t a) exp(t b) from the identity:
/// a smooth motion whose twist turns (its commutator term is not zero). Body twist
/// g^-1 g_dot = Ad_{exp(-t b)} a + b, space twist g_dot g^-1 = a + Ad_{exp(t a)} b (Ad of a pose on
/// a twist: its dual tensor on the dual vector, Pose::transform_line).
struct TwoScrew {
  DualVector a{Eigen::Vector3d(0.4, -0.3, 1.0), Eigen::Vector3d(0.5, 0.2, -0.3)};
  DualVector b{Eigen::Vector3d(0.0, 2.0, 0.5), Eigen::Vector3d(-0.4, 0.1, 0.6)};
  Pose pose(double t) const { return exp(t * a) * exp(t * b); }
  DualVector twist(double t, Frame frame) const {
    return frame == Frame::Body ? exp(-t * b).transform_line(a) + b : a + exp(t * a).transform_line(b);
  }
};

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
