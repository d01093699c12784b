#pragma once
/// @file pose.hpp
/// The pose of a rigid body: an element of SE(3), held as a unit dual quaternion.
///
/// Frames (docs/math.md §Conventions, §Poses): the pose maps body coordinates to world coordinates.
/// Its orthogonal dual tensor is `Rh = (I + eps skew(rho)) R` (Condurache eq. 1, Angeles eq. 1.37
/// and 1.42 with D = skew(d)): `R` rotates
/// body axes into world axes, `rho` (metres) is the world position of the body origin, a body
/// point `x` sits at `R x + rho`, and a line with Plücker dual unit vector `f + eps (p x f)` maps
/// as `Rh * line`. The unit dual quaternion is `q_r + eps q_d`, `q_d = 0.5 (0, rho) (x) q_r`.
///
/// Every conversion here is exact up to rounding; none allocates or throws. Checking that an
/// input is a valid pose (unit norm, orthogonality) is the caller's job (see client/json); the
/// constructors state it as a precondition, checked in debug builds to kPreconditionTolerance.

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dualpose/detail/inline.hpp"
#include "dualpose/detail/precondition.hpp"
#include "dualpose/dual_quaternion.hpp"
#include "dualpose/dual_tensor.hpp"
#include "dualpose/dual_vector.hpp"

namespace dualpose {

class Pose;

namespace detail {
// The pose preconditions. Each is false only when a finite value is measurably not what it should
// be: a non-finite one passes (see precondition.hpp), the validation downstream rejects it.

/// @return false when `q` is finite and not a unit quaternion
inline bool near_unit(const Eigen::Quaterniond& q) noexcept {
  return !q.coeffs().allFinite() || std::abs(q.squaredNorm() - 1.0) <= kPreconditionTolerance;
}
/// @return false when `q` is finite and not a unit dual quaternion (|q_r| = 1, q_r . q_d = 0)
inline bool near_unit(const DualQuaternion& q) noexcept {
  return !q.allFinite() || (near_unit(q.real) && std::abs(q.real.coeffs().dot(q.dual.coeffs())) <=
                                                     kPreconditionTolerance * std::max(1.0, q.dual.norm()));
}
/// @return false when `r` is finite and not a rotation matrix (R^T R = I, det R > 0)
inline bool near_rotation(const Eigen::Matrix3d& r) noexcept {
  return !r.allFinite() ||
         ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= kPreconditionTolerance &&
          r.determinant() > 0.0);
}
/// @return false when `rh` is finite and its dual part D is not skew(rho) R (D R^T not skew)
inline bool near_orthogonal_dual_part(const DualTensor& rh) noexcept {
  const Eigen::Matrix3d x = rh.dual * rh.primal.transpose();
  return !rh.allFinite() || (x + x.transpose()).cwiseAbs().maxCoeff() <=
                                kPreconditionTolerance * std::max(1.0, rh.dual.cwiseAbs().maxCoeff());
}
/// @return false when `m` is finite and its last row is not 0 0 0 1
inline bool near_homogeneous(const Eigen::Matrix4d& m) noexcept {
  return !m.allFinite() ||
         (m.row(3) - Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)).cwiseAbs().maxCoeff() <= kPreconditionTolerance;
}

/// The pose of a dual quaternion the core computed itself and knows to be unit to its rounding
/// (cay_n, see cayley()), without from_dual_quaternion's check of a caller's value. Not for input:
/// a value from outside goes through Pose::from_dual_quaternion.
Pose pose_of_computed(const DualQuaternion& dq) noexcept;
}  // namespace detail

/// A rigid-body pose (an element of SE(3)): body coordinates -> world coordinates.
class Pose {
 public:
  /// The identity pose.
  Pose() noexcept = default;
  /// @return the identity pose
  static Pose identity() noexcept { return Pose(); }

  /// @param dq a unit dual quaternion, either sign
  /// @return its pose
  /// @pre |q_r| = 1 and q_r . q_d = 0 (to kPreconditionTolerance; Pose::normalize() then makes it exact)
  static Pose from_dual_quaternion(const DualQuaternion& dq) noexcept {
    DUALPOSE_PRECONDITION(detail::near_unit(dq), "not a unit dual quaternion");
    return Pose(dq);
  }

  /// The same without the precondition, for values that are checked after they are read (a decoded
  /// record, a set-pose request from the wire): the caller refuses the pose unless it is a finite
  /// unit dual quaternion (body_timeline.hpp's set_pose and state_codec.hpp's decode do).
  /// @param dq any dual quaternion
  /// @return a Pose holding dq as it is
  static Pose from_unchecked_dual_quaternion(const DualQuaternion& dq) noexcept { return Pose(dq); }

  /// @param rotation the rotation body -> world as a unit quaternion (either sign)
  /// @param rho the world position of the body origin, m
  /// @return the pose
  /// @pre |rotation| = 1
  static Pose from_rotation_position(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& rho) noexcept {
    DUALPOSE_PRECONDITION(detail::near_unit(rotation), "rotation is not a unit quaternion");
    const Eigen::Quaterniond position(0.0, rho.x(), rho.y(), rho.z());
    return Pose({rotation, detail::scaled(position * rotation, 0.5)});
  }

  /// @param rotation the rotation body -> world as a matrix
  /// @param rho the world position of the body origin, m
  /// @return the pose
  /// @pre rotation is proper orthogonal (R^T R = I, det R = 1)
  static Pose from_rotation_matrix_position(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& rho) noexcept {
    DUALPOSE_PRECONDITION(detail::near_rotation(rotation), "not a rotation matrix");
    return from_rotation_position(Eigen::Quaterniond(rotation), rho);
  }

  /// From the orthogonal dual tensor `R + eps skew(rho) R`: skew(rho) = D R^T (Condurache eq. 1).
  /// @param rh the dual tensor R + eps D
  /// @return its pose
  /// @pre R is a rotation matrix and D R^T is skew-symmetric
  static Pose from_dual_tensor(const DualTensor& rh) noexcept {
    DUALPOSE_PRECONDITION(detail::near_orthogonal_dual_part(rh), "the dual part is not skew(rho) R");
    return from_rotation_matrix_position(rh.primal, vect(rh.dual * rh.primal.transpose()));
  }

  /// @param m a 4x4 homogeneous transform [R rho; 0 0 0 1], rho in m
  /// @return its pose
  /// @pre R is a rotation matrix and the last row is 0 0 0 1
  static Pose from_matrix(const Eigen::Matrix4d& m) noexcept {
    DUALPOSE_PRECONDITION(detail::near_homogeneous(m), "the last row of a homogeneous transform is not 0 0 0 1");
    return from_rotation_matrix_position(m.topLeftCorner<3, 3>(), m.topRightCorner<3, 1>());
  }

  /// @return the unit dual quaternion, real part with w >= 0 (docs/protocol.md §JSON forms)
  DualQuaternion dual_quaternion() const noexcept { return dq_.canonical(); }
  /// @return the unit dual quaternion as stored (sign not normalized; composition is sign-agnostic)
  const DualQuaternion& raw() const noexcept { return dq_; }

  /// @return the rotation body -> world as a unit quaternion with w >= 0
  Eigen::Quaterniond rotation() const noexcept { return dq_.canonical().real; }
  /// @return the rotation body -> world as a matrix R
  Eigen::Matrix3d rotation_matrix() const noexcept { return dq_.real.toRotationMatrix(); }
  /// @return the world position of the body origin, m: rho = 2 vec(q_d (x) q_r^*)
  Eigen::Vector3d position() const noexcept { return 2.0 * (dq_.dual * dq_.real.conjugate()).vec(); }

  /// @return the orthogonal dual tensor `R + eps skew(rho) R` (Condurache eq. 1)
  DualTensor dual_tensor() const noexcept {
    const Eigen::Matrix3d r = rotation_matrix();
    return {r, skew(position()) * r};
  }

  /// @return the 4x4 homogeneous transform [R rho; 0 0 0 1]
  Eigen::Matrix4d matrix() const noexcept {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = rotation_matrix();
    m.topRightCorner<3, 1>() = position();
    return m;
  }

  /// @return the composition `this * other`: first other, then this (as Rh_this Rh_other)
  DUALPOSE_HOT_INLINE Pose operator*(const Pose& other) const noexcept { return Pose(dq_ * other.dq_); }
  /// @return the inverse pose (the conjugate of a unit dual quaternion)
  Pose inverse() const noexcept { return Pose(dq_.conjugate()); }

  /// @param x a point in body coordinates, m
  /// @return the point in world coordinates, R x + rho
  Eigen::Vector3d transform_point(const Eigen::Vector3d& x) const noexcept { return dq_.real * x + position(); }
  /// @param line a line as a Plücker dual vector f + eps (p x f) in body coordinates
  /// @return the line in world coordinates, Rh line
  DualVector transform_line(const DualVector& line) const noexcept { return dual_tensor() * line; }

  /// Re-projects onto the unit dual quaternions: |q_r| = 1 and q_r . q_d = 0 (docs/math.md
  /// §Poses). Integrators call it when rounding has moved the pose measurably, so that rounding
  /// never accumulates into drift off SE(3).
  /// @pre q_r != 0
  void normalize() noexcept {
    DUALPOSE_PRECONDITION(dq_.real.squaredNorm() != 0.0, "normalize() of a zero rotation quaternion");
    const double inv = 1.0 / dq_.real.norm();
    dq_.real.coeffs() *= inv;
    dq_.dual.coeffs() *= inv;
    dq_.dual.coeffs() -= dq_.real.coeffs().dot(dq_.dual.coeffs()) * dq_.real.coeffs();
  }

  /// @return true when every component is a finite number
  DUALPOSE_HOT_INLINE bool allFinite() const noexcept { return dq_.allFinite(); }

 private:
  friend Pose detail::pose_of_computed(const DualQuaternion& dq) noexcept;
  explicit Pose(const DualQuaternion& dq) noexcept : dq_(dq) {}
  DualQuaternion dq_;
};

inline Pose detail::pose_of_computed(const DualQuaternion& dq) noexcept { return Pose(dq); }

}  // namespace dualpose
