#pragma once
/// @file bench/motions.hpp
/// Reference motions with closed-form body twists and exact poses, shared by the integrator
/// benchmark (as a realistic twist stream) and the accuracy-versus-cost study (as ground truth),
/// and the configuration sweep both run.
///
/// Both are body-frame motions: wB_hat(t) = Rh(t)^T w_hat(t) = omega_B + eps R^T rho_dot.

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dualpose/exponential.hpp"
#include "dualpose/integrator.hpp"
#include "dualpose/pose.hpp"

namespace dualpose::bench {

/// The benchmarks' sweep: f(config) for every method x hold x order n = 1..6, the rest of the
/// configuration at its defaults.
template <class F>
void for_each_method_hold_order(F&& f) {
  for (Method method : {Method::CayleyRk4, Method::CayleyExact, Method::RodriguesRk4})
    for (Hold hold : {Hold::Forward, Hold::Backward, Hold::Linear, Hold::Cubic})
      for (int n = 1; n <= 6; ++n) {
        IntegratorConfig config;
        config.method = method;
        config.hold = hold;
        config.order = n;
        f(config);
      }
}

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

  DualVector body_twist(double t) const noexcept {
    const double s = std::sin(alpha), h = std::sin(0.5 * alpha);
    return {Eigen::Vector3d(-2.0 * omega * h * h, -omega * s * std::sin(omega * t), omega * s * std::cos(omega * t)),
            Eigen::Vector3d(speed, 0.0, 0.0)};
  }

  Pose pose(double t) const noexcept {
    const double c2 = std::cos(0.5 * alpha), s2 = std::sin(0.5 * alpha), sa = std::sin(alpha);
    const Eigen::Quaterniond q(c2, 0.0, s2 * std::cos(omega * t), s2 * std::sin(omega * t));
    const Eigen::Vector3d rho = speed * Eigen::Vector3d(t * std::cos(alpha), sa * (1.0 - std::cos(omega * t)) / omega,
                                                        -sa * std::sin(omega * t) / omega);
    return Pose::from_rotation_position(q, rho);
  }
};

/// Two constant screws with different axes composed: g(t) = exp(t a) exp(t b) (identity at 0).
/// Body twist g^-1 g_dot = Ad_{exp(-t b)} a + b, where Ad of a pose on a twist is its dual tensor
/// acting on the dual vector (twists transform as lines).
struct TwoScrewMotion {
  DualVector a{Eigen::Vector3d(0.4, -0.3, 1.0), Eigen::Vector3d(0.5, 0.2, -0.3)};
  DualVector b{Eigen::Vector3d(0.0, 2.0, 0.5), Eigen::Vector3d(-0.4, 0.1, 0.6)};

  DualVector body_twist(double t) const noexcept { return exp(-t * b).transform_line(a) + b; }
  Pose pose(double t) const noexcept { return exp(t * a) * exp(t * b); }
};

/// Attitude error (rad, the angle of R_a R_b^T) and position error (m) between two poses.
struct PoseError {
  double attitude = 0.0;
  double position = 0.0;
};
inline PoseError pose_error(const Pose& estimate, const Pose& exact) noexcept {
  const Eigen::Quaterniond d = estimate.rotation() * exact.rotation().conjugate();
  return {2.0 * std::atan2(d.vec().norm(), std::abs(d.w())), (estimate.position() - exact.position()).norm()};
}

}  // namespace dualpose::bench
