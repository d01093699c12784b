#pragma once
/// @file exponential.hpp
/// The exponential map of SE(3) on dual vectors (docs/math.md §Exponential): a pose is
/// `exp(a_hat skew(u_hat))` (Condurache eq. 2, Angeles eq. 1.43-1.44) and its log is the dual rotation vector `a_hat
/// u_hat` (twist coordinates: primal alpha u in rad, dual d u + alpha (p* x u) in m).
///
/// Both are written as functions of s = w_hat . w_hat (never |w_hat|), so that zero rotation
/// and pure translations are regular points, and evaluated in dual arithmetic with Taylor series
/// where the closed forms cancel.

#include <cmath>

#include "dualpose/detail/half_angle_vector.hpp"
#include "dualpose/dual_number.hpp"
#include "dualpose/dual_quaternion.hpp"
#include "dualpose/dual_vector.hpp"
#include "dualpose/pose.hpp"

namespace dualpose {

/// exp(w_hat): the pose of the screw motion with dual rotation vector w_hat. As a unit dual
/// quaternion, (cos(sqrt(s)/2), sin(sqrt(s)/2)/sqrt(s) w_hat), with
///   A(s) = cos(sqrt(s)/2), A'(s) = -B(s)/4,  B(s) = sin(sqrt(s)/2)/sqrt(s),
///   B'(s) = [y cos(y/2)/2 - sin(y/2)] / (2 y^3),  y = sqrt(s).
/// @param w_hat a dual rotation vector alpha u + eps (d u + alpha p* x u) (rad, m), any size;
///   h w_hat for a twist w_hat held h seconds
/// @return the pose exp(skew(w_hat))
inline Pose exp(const DualVector& w_hat) noexcept {
  const DualNumber s = dot(w_hat, w_hat);
  const double y = std::sqrt(s.re);
  double b, b_du;  // B(s) and the dual part of B(s_hat), B'(s) s.du
  if (y < 2.0 * detail::kSeriesHalfAngle) {
    b = 0.5 - s.re / 48.0;
    b_du = (-1.0 / 48.0 + s.re / 1920.0) * s.du;
  } else {
    const double sn = std::sin(0.5 * y), cs = std::cos(0.5 * y);
    b = sn / y;
    // B'(s) s.du = (cos(y/2)/2 - B) s.du / (2 y^2), dividing by y one at a time: y^3 overflows from
    // |w| = 6e102 and 1 / y^2 is subnormal near 1e154 (exp left SE(3); found by tests/fuzz/pose_json).
    b_du = (0.5 * cs - b) * (s.du / y) / (2.0 * y);
  }
  const DualNumber a{std::cos(0.5 * y), -0.25 * b * s.du};
  const DualNumber bb{b, b_du};
  return Pose::from_dual_quaternion(DualQuaternion::from_scalar_vector(a, bb * w_hat));
}

/// log(pose) = a_hat u_hat with alpha in [0, pi] (the inverse of exp on that range):
/// F(x_hat) r_hat with F(x) = 2x / sin(x), G(x) = F'(x)/sin(x) = 2 (sin x - x cos x) / sin^3 x.
/// @param pose any pose
/// @return its dual rotation vector (the `exponential` form), primal part of norm alpha in [0, pi]
inline DualVector log(const Pose& pose) noexcept {
  const DualQuaternion dq = pose.dual_quaternion();
  const double x = detail::half_angle(dq);
  double f, g;
  if (x < detail::kSeriesHalfAngle) {
    f = 2.0 + x * x / 3.0;
    g = 2.0 / 3.0 + 4.0 / 15.0 * x * x;
  } else {
    const double sn = std::sin(x);
    f = 2.0 * x / sn;
    g = 2.0 * (sn - x * std::cos(x)) / (sn * sn * sn);
  }
  return detail::scale_vector_part(dq, f, g);
}

}  // namespace dualpose
