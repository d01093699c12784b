#pragma once
/// @file dual_vector.hpp
/// Dual vectors `primal + eps*dual` in R^3 (Angeles section 1.2.1): lines as Plücker vectors
/// `f + eps*(p x f)`, twists `w + eps*v0`, Rodrigues dual vectors.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dualpose/detail/inline.hpp"
#include "dualpose/dual_number.hpp"

namespace dualpose {

/// A dual vector `primal + eps*dual`.
struct DualVector {
  Eigen::Vector3d primal = Eigen::Vector3d::Zero();
  Eigen::Vector3d dual = Eigen::Vector3d::Zero();

  static DualVector zero() noexcept { return {}; }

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

  /// True when every component is a finite number.
  DUALPOSE_HOT_INLINE bool allFinite() const noexcept { return primal.allFinite() && dual.allFinite(); }
};

DUALPOSE_HOT_INLINE DualVector operator+(DualVector a, const DualVector& b) noexcept { return a += b; }
DUALPOSE_HOT_INLINE DualVector operator-(DualVector a, const DualVector& b) noexcept { return a -= b; }
DUALPOSE_HOT_INLINE DualVector operator-(const DualVector& a) noexcept { return {-a.primal, -a.dual}; }

/// Dual scalar times dual vector: (a + eps b)(u + eps w) = a u + eps (a w + b u).
DUALPOSE_HOT_INLINE DualVector operator*(DualNumber a, const DualVector& v) noexcept {
  return {a.re * v.primal, a.re * v.dual + a.du * v.primal};
}
DUALPOSE_HOT_INLINE DualVector operator*(double a, const DualVector& v) noexcept { return {a * v.primal, a * v.dual}; }

/// Dual dot product u.w (Angeles eq. 1.9c), a dual number.
DUALPOSE_HOT_INLINE DualNumber dot(const DualVector& u, const DualVector& w) noexcept {
  return {u.primal.dot(w.primal), u.primal.dot(w.dual) + u.dual.dot(w.primal)};
}

/// Dual cross product u x w (Angeles eq. 1.9d).
DUALPOSE_HOT_INLINE DualVector cross(const DualVector& u, const DualVector& w) noexcept {
  return {u.primal.cross(w.primal), u.primal.cross(w.dual) + u.dual.cross(w.primal)};
}

}  // namespace dualpose
