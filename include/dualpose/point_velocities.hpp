#pragma once
/// @file point_velocities.hpp
/// The twist of a rigid body from the velocities of three or more of its points, and its
/// instant screw axis (docs/math.md §Point velocities; Angeles section 1.4, Example 2).
///
/// Every point P of a rigid body moves as p_dot = v0 + w x p (Angeles eq. 1.47-1.48, 1.51): v0 is the
/// velocity of the body point at the world origin. Given N >= 3 non-collinear points this is
/// solved for the dual twist w_hat = w + eps v0 (rad/s, m/s, space frame) by least squares.

#include <cmath>
#include <optional>

#include <Eigen/Core>
#include <Eigen/QR>

#include "dualpose/dual_tensor.hpp"
#include "dualpose/dual_vector.hpp"

namespace dualpose {

/// Least-squares twist from point positions and velocities. Allocates: this is an analysis tool,
/// not a real-time step.
/// @param points the points' world positions (m), one a column
/// @param velocities their velocities (m/s), one a column, in the same order
/// @return the space twist w + eps v0 (rad/s, m/s); empty when the points do not determine the
///   motion (fewer than three, all on one line, or a different number of velocities)
inline std::optional<DualVector> twist_from_point_velocities(const Eigen::Matrix3Xd& points,
                                                             const Eigen::Matrix3Xd& velocities) {
  const Eigen::Index n = points.cols();
  if (n < 3 || velocities.cols() != n) return std::nullopt;
  Eigen::MatrixXd a(3 * n, 6);
  Eigen::VectorXd b(3 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    a.block<3, 3>(3 * i, 0) = -skew(points.col(i));  // w x p = -skew(p) w
    a.block<3, 3>(3 * i, 3) = Eigen::Matrix3d::Identity();
    b.segment<3>(3 * i) = velocities.col(i);
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 6) return std::nullopt;
  const Eigen::VectorXd x = qr.solve(b);
  return DualVector{x.head<3>(), x.tail<3>()};
}

/// The instant screw axis of a twist (Angeles eq. 1.53-1.54).
struct InstantScrewAxis {
  Eigen::Vector3d direction;  ///< w / |w|
  Eigen::Vector3d point;      ///< (w x v0) / |w|^2, m: the axis point closest to the origin
  double pitch;               ///< (w . v0) / |w|^2, m/rad
};
/// @param twist a space twist w + eps v0 (rad/s, m/s)
/// @return its instant screw axis; empty for a pure translation (w = 0)
inline std::optional<InstantScrewAxis> instant_screw_axis(const DualVector& twist) noexcept {
  const double w2 = twist.primal.squaredNorm();
  if (w2 == 0.0) return std::nullopt;
  return InstantScrewAxis{twist.primal / std::sqrt(w2), twist.primal.cross(twist.dual) / w2,
                          twist.primal.dot(twist.dual) / w2};
}

}  // namespace dualpose
