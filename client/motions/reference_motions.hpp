#pragma once
/// @file motions/reference_motions.hpp
/// Reference motions with closed-form body twists and exact poses: the twist sources of
/// `dualpose send --motion`, the realistic twist stream of the integrator benchmark, and the
/// ground truth of the accuracy-versus-cost study (bench/).
///
/// Both are body-frame motions: wB_hat(t) = Rh(t)^T w_hat(t) = omega_B + eps R^T rho_dot.

#include "dualpose/dual_vector.hpp"
#include "dualpose/pose.hpp"

namespace dualpose::motions {

/// The classic coning motion: the body rotates by the half-angle `alpha` about an axis in the
/// body y-z plane that itself turns at `omega` rad/s, q(t) = (cos a/2, 0, sin a/2 cos wt,
/// sin a/2 sin wt); the body x axis sweeps a cone of half-angle alpha. Its body rate is
///   omega_B = (-2 w sin^2(a/2), -w sin a sin wt, w sin a cos wt)
/// (constant x component: the coning drift a bad integrator gets wrong). The body also moves at
/// `speed` m/s along its own x axis, so rho(t) = int R(t) e_x dt in closed form:
///   R e_x = cos a e_x + sin a (0, sin wt, -cos wt)
///   rho(t) = speed [t cos a, sin a (1 - cos wt)/w, -sin a sin(wt)/w].
struct ConingMotion {
  double alpha = 0.1;             ///< rad, cone half-angle
  double omega = 2.0 * kPi * 10;  ///< rad/s (10 Hz)
  double speed = 1.0;             ///< m/s along body x

  /// The body-frame twist at `t` s.
  DualVector body_twist(double t) const noexcept;
  /// The exact pose at `t` s.
  Pose pose(double t) const noexcept;
};

/// Two constant screws with different axes composed: g(t) = exp(t a) exp(t b) (identity at 0).
/// Body twist g^-1 g_dot = Ad_{exp(-t b)} a + b, where Ad of a pose on a twist is its dual tensor
/// acting on the dual vector (twists transform as lines).
struct TwoScrewMotion {
  DualVector a{Eigen::Vector3d(0.4, -0.3, 1.0), Eigen::Vector3d(0.5, 0.2, -0.3)};
  DualVector b{Eigen::Vector3d(0.0, 2.0, 0.5), Eigen::Vector3d(-0.4, 0.1, 0.6)};

  /// The body-frame twist at `t` s.
  DualVector body_twist(double t) const noexcept;
  /// The exact pose at `t` s.
  Pose pose(double t) const noexcept;
};

}  // namespace dualpose::motions
