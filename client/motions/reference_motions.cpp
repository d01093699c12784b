#include "motions/reference_motions.hpp"

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dualpose/exponential.hpp"

namespace dualpose::motions {

DualVector ConingMotion::body_twist(double t) const noexcept {
  const double s = std::sin(alpha), h = std::sin(0.5 * alpha);
  return {Eigen::Vector3d(-2.0 * omega * h * h, -omega * s * std::sin(omega * t), omega * s * std::cos(omega * t)),
          Eigen::Vector3d(speed, 0.0, 0.0)};
}

Pose ConingMotion::pose(double t) const noexcept {
  const double c2 = std::cos(0.5 * alpha), s2 = std::sin(0.5 * alpha), sa = std::sin(alpha);
  const Eigen::Quaterniond q(c2, 0.0, s2 * std::cos(omega * t), s2 * std::sin(omega * t));
  const Eigen::Vector3d rho = speed * Eigen::Vector3d(t * std::cos(alpha), sa * (1.0 - std::cos(omega * t)) / omega,
                                                      -sa * std::sin(omega * t) / omega);
  return Pose::from_rotation_position(q, rho);
}

DualVector TwoScrewMotion::body_twist(double t) const noexcept { return exp(-t * b).transform_line(a) + b; }

Pose TwoScrewMotion::pose(double t) const noexcept { return exp(t * a) * exp(t * b); }

}  // namespace dualpose::motions
