#pragma once
/// @file pose.hpp
/// The pose of a rigid body: an element of SE(3), held as a unit dual quaternion.
///
/// Frames: the pose maps body coordinates to world coordinates. Its orthogonal dual tensor is
/// `Rh = (I + eps skew(rho)) R` (Condurache eq. 1, Angeles eq. 1.37 with D = skew(d)): `R` rotates
/// body axes into world axes, `rho` (metres) is the world position of the body origin, a body
/// point `x` sits at `R x + rho`, and a line with Plücker dual unit vector `f + eps (p x f)` maps
/// as `Rh * line`. The unit dual quaternion is `q_r + eps q_d`, `q_d = 0.5 (0, rho) (x) q_r`.
///
/// Every conversion here is exact up to rounding; none allocates or throws. Checking that an
/// input is a valid pose (unit norm, orthogonality) is the caller's job (see client/json).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dualpose/detail/inline.hpp"
#include "dualpose/dual_quaternion.hpp"
#include "dualpose/dual_tensor.hpp"
#include "dualpose/dual_vector.hpp"

namespace dualpose {

class Pose {
 public:
  /// The identity pose.
  Pose() noexcept = default;
  static Pose identity() noexcept { return Pose(); }

  /// From a unit dual quaternion (either sign).
  static Pose from_dual_quaternion(const DualQuaternion& dq) noexcept { return Pose(dq); }

  /// From a unit rotation quaternion (body -> world) and the world position rho of the body origin.
  static Pose from_rotation_position(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& rho) noexcept {
    const Eigen::Quaterniond position(0.0, rho.x(), rho.y(), rho.z());
    return Pose({rotation, detail::scaled(position * rotation, 0.5)});
  }

  /// From a rotation matrix (proper orthogonal) and a position.
  static Pose from_rotation_matrix_position(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& rho) noexcept {
    return from_rotation_position(Eigen::Quaterniond(rotation), rho);
  }

  /// From the orthogonal dual tensor `R + eps skew(rho) R`: skew(rho) = D R^T (Condurache eq. 1).
  static Pose from_dual_tensor(const DualTensor& rh) noexcept {
    return from_rotation_matrix_position(rh.primal, vect(rh.dual * rh.primal.transpose()));
  }

  /// From a 4x4 homogeneous transform [R rho; 0 1].
  static Pose from_matrix(const Eigen::Matrix4d& m) noexcept {
    return from_rotation_matrix_position(m.topLeftCorner<3, 3>(), m.topRightCorner<3, 1>());
  }

  /// The unit dual quaternion, real part with w >= 0 (CONTRACT section 1).
  DualQuaternion dual_quaternion() const noexcept { return dq_.canonical(); }
  /// The unit dual quaternion as stored (sign not normalized; composition is sign-agnostic).
  const DualQuaternion& raw() const noexcept { return dq_; }

  /// The rotation body -> world as a unit quaternion with w >= 0.
  Eigen::Quaterniond rotation() const noexcept { return dq_.canonical().real; }
  Eigen::Matrix3d rotation_matrix() const noexcept { return dq_.real.toRotationMatrix(); }
  /// The world position of the body origin: rho = 2 vec(q_d (x) q_r^*).
  Eigen::Vector3d position() const noexcept { return 2.0 * (dq_.dual * dq_.real.conjugate()).vec(); }

  /// The orthogonal dual tensor `R + eps skew(rho) R` (Condurache eq. 1).
  DualTensor dual_tensor() const noexcept {
    const Eigen::Matrix3d r = rotation_matrix();
    return {r, skew(position()) * r};
  }

  /// The 4x4 homogeneous transform [R rho; 0 1].
  Eigen::Matrix4d matrix() const noexcept {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = rotation_matrix();
    m.topRightCorner<3, 1>() = position();
    return m;
  }

  /// Composition `this * other`: first other, then this (as Rh_this Rh_other).
  DUALPOSE_HOT_INLINE Pose operator*(const Pose& other) const noexcept { return Pose(dq_ * other.dq_); }
  /// The inverse pose (the conjugate of a unit dual quaternion).
  Pose inverse() const noexcept { return Pose(dq_.conjugate()); }

  /// A body point x in world coordinates: R x + rho.
  Eigen::Vector3d transform_point(const Eigen::Vector3d& x) const noexcept { return dq_.real * x + position(); }
  /// A line (Plücker dual vector) in world coordinates: Rh * line.
  DualVector transform_line(const DualVector& line) const noexcept { return dual_tensor() * line; }

  /// Re-projects onto the unit dual quaternions: |q_r| = 1 and q_r . q_d = 0. Integrators call
  /// this after each step so that rounding never accumulates into drift off SE(3).
  void normalize() noexcept {
    const double inv = 1.0 / dq_.real.norm();
    dq_.real.coeffs() *= inv;
    dq_.dual.coeffs() *= inv;
    dq_.dual.coeffs() -= dq_.real.coeffs().dot(dq_.dual.coeffs()) * dq_.real.coeffs();
  }

  DUALPOSE_HOT_INLINE bool allFinite() const noexcept { return dq_.allFinite(); }

 private:
  explicit Pose(const DualQuaternion& dq) noexcept : dq_(dq) {}
  DualQuaternion dq_;
};

}  // namespace dualpose
