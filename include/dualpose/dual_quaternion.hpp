#pragma once
/// @file dual_quaternion.hpp
/// Dual quaternions `real + eps*dual` (components w, x, y, z). A unit dual quaternion
/// `q_r + eps*q_d` with `q_d = 0.5 (0, rho) (x) q_r` is a pose (docs/math.md §Conventions); it
/// equals Angeles' dual Euler-Rodrigues parameters `(r0_hat, r_hat) = (cos(a_hat/2), sin(a_hat/2)
/// u_hat)` (Angeles eq. 1.84-1.87, read as docs/math.md §Errata says).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dualpose/detail/inline.hpp"
#include "dualpose/dual_number.hpp"
#include "dualpose/dual_vector.hpp"

namespace dualpose {

namespace detail {
/// @return a + b, componentwise (Eigen's quaternions have no operator+)
inline Eigen::Quaterniond add(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) noexcept {
  return Eigen::Quaterniond(a.coeffs() + b.coeffs());
}
/// @return c a, componentwise
inline Eigen::Quaterniond scaled(const Eigen::Quaterniond& a, double c) noexcept {
  return Eigen::Quaterniond(c * a.coeffs());
}
}  // namespace detail

/// A dual quaternion `real + eps*dual`.
struct DualQuaternion {
  Eigen::Quaterniond real = Eigen::Quaterniond::Identity();          ///< q_r
  Eigen::Quaterniond dual = Eigen::Quaterniond(0.0, 0.0, 0.0, 0.0);  ///< q_d (m)

  /// @return the identity (1, 0, 0, 0) + eps 0
  static DualQuaternion identity() noexcept { return {}; }

  /// @param scalar the dual scalar part r0_hat; @param vector the dual vector part r_hat
  /// @return (r0_hat, r_hat)
  static DualQuaternion from_scalar_vector(DualNumber scalar, const DualVector& vector) noexcept {
    return {Eigen::Quaterniond(scalar.re, vector.primal.x(), vector.primal.y(), vector.primal.z()),
            Eigen::Quaterniond(scalar.du, vector.dual.x(), vector.dual.y(), vector.dual.z())};
  }
  /// @return the dual scalar part r0_hat = real.w + eps dual.w
  DualNumber scalar() const noexcept { return {real.w(), dual.w()}; }
  /// @return the dual vector part r_hat = real.vec + eps dual.vec
  DualVector vector() const noexcept { return {real.vec(), dual.vec()}; }

  /// @return the quaternion conjugate of both parts; for a unit dual quaternion, the inverse
  DualQuaternion conjugate() const noexcept { return {real.conjugate(), dual.conjugate()}; }

  /// @return the dual norm squared, |q_r|^2 + eps 2 q_r.q_d (1 + eps 0 for a unit dual quaternion)
  DUALPOSE_HOT_INLINE DualNumber squared_norm() const noexcept {
    return {real.coeffs().squaredNorm(), 2.0 * real.coeffs().dot(dual.coeffs())};
  }

  /// @return the same rigid motion with the real part's scalar w >= 0 (the published form,
  /// docs/protocol.md §JSON forms): q or -q
  DualQuaternion canonical() const noexcept {
    if (real.w() < 0.0) return {detail::scaled(real, -1.0), detail::scaled(dual, -1.0)};
    return *this;
  }

  /// @return true when every component is a finite number. Each component times 0 is 0 when it
  /// is finite and NaN otherwise, so the sum of those is 0 exactly for a finite quaternion: the
  /// same answer as Eigen's allFinite(), branch-free (every integration step ends with it).
  DUALPOSE_HOT_INLINE bool allFinite() const noexcept {
    return (real.coeffs() * 0.0 + dual.coeffs() * 0.0).sum() == 0.0;
  }
};

/// Dual scalar times dual quaternion.
/// @return (s + eps t)(r + eps d) = s r + eps (s d + t r)
DUALPOSE_HOT_INLINE DualQuaternion operator*(DualNumber a, const DualQuaternion& q) noexcept {
  return {Eigen::Quaterniond(a.re * q.real.coeffs()),
          Eigen::Quaterniond(a.re * q.dual.coeffs() + a.du * q.real.coeffs())};
}
/// @return a + b, part by part
DUALPOSE_HOT_INLINE DualQuaternion operator+(const DualQuaternion& a, const DualQuaternion& b) noexcept {
  return {detail::add(a.real, b.real), detail::add(a.dual, b.dual)};
}

/// The product; on unit dual quaternions it composes poses as Rh_a Rh_b (first b, then a).
/// @return (a + eps b)(c + eps d) = ac + eps (ad + bc)
DUALPOSE_HOT_INLINE DualQuaternion operator*(const DualQuaternion& a, const DualQuaternion& b) noexcept {
  return {a.real * b.real, detail::add(a.real * b.dual, a.dual * b.real)};
}

}  // namespace dualpose
