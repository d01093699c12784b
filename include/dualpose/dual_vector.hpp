#pragma once
/// @file dual_vector.hpp
/// Dual vectors `primal + eps*dual` in R^3 (docs/math.md §Dual algebra; Angeles eq. 1.8-1.10):
/// lines as Plücker vectors `f + eps*(p x f)`, twists `w + eps*v0` (rad/s, m/s), Rodrigues dual
/// vectors. The dual part has the units of the primal part times metres.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dualpose/detail/inline.hpp"
#include "dualpose/dual_number.hpp"

namespace dualpose {

/// A dual vector `primal + eps*dual`.
struct DualVector {
  Eigen::Vector3d primal = Eigen::Vector3d::Zero();  ///< primal part
  Eigen::Vector3d dual = Eigen::Vector3d::Zero();    ///< dual part (coefficient of eps)

  /// @return the zero dual vector
  static DualVector zero() noexcept { return {}; }

  /// @return *this, plus (or minus) `o` part by part
  DUALPOSE_HOT_INLINE DualVector& operator+=(const DualVector& o) noexcept {
    primal += o.primal;
    dual += o.dual;
    return *this;
  }
  DUALPOSE_HOT_INLINE DualVector& operator-=(const DualVector& o) noexcept {
    primal -= o.primal;
    dual -= o.dual;
    return *this;
  }

  /// @return true when every component is a finite number (as DualQuaternion::allFinite: the
  /// components times 0 sum to 0 exactly when all are finite; branch-free)
  DUALPOSE_HOT_INLINE bool allFinite() const noexcept { return (primal * 0.0 + dual * 0.0).sum() == 0.0; }
};

/// @return a + b, a - b, -a
DUALPOSE_HOT_INLINE DualVector operator+(DualVector a, const DualVector& b) noexcept { return a += b; }
DUALPOSE_HOT_INLINE DualVector operator-(DualVector a, const DualVector& b) noexcept { return a -= b; }
DUALPOSE_HOT_INLINE DualVector operator-(const DualVector& a) noexcept { return {-a.primal, -a.dual}; }

/// Dual scalar times dual vector (Angeles eq. 1.9b).
/// @return (a + eps b)(u + eps w) = a u + eps (a w + b u)
DUALPOSE_HOT_INLINE DualVector operator*(DualNumber a, const DualVector& v) noexcept {
  return {a.re * v.primal, a.re * v.dual + a.du * v.primal};
}
/// @return a v for a real a (both parts scaled)
DUALPOSE_HOT_INLINE DualVector operator*(double a, const DualVector& v) noexcept { return {a * v.primal, a * v.dual}; }

/// Dual dot product (Angeles eq. 1.9c).
/// @return u.w = u.w + eps (u.w0 + u0.w), a dual number
DUALPOSE_HOT_INLINE DualNumber dot(const DualVector& u, const DualVector& w) noexcept {
  return {u.primal.dot(w.primal), u.primal.dot(w.dual) + u.dual.dot(w.primal)};
}

/// Dual cross product (Angeles eq. 1.9d).
/// @return u x w = u x w + eps (u x w0 + u0 x w)
DUALPOSE_HOT_INLINE DualVector cross(const DualVector& u, const DualVector& w) noexcept {
  return {u.primal.cross(w.primal), u.primal.cross(w.dual) + u.dual.cross(w.primal)};
}

}  // namespace dualpose
