#pragma once
/// @file dual_tensor.hpp
/// Dual 3x3 tensors `primal + eps*dual` (docs/math.md §Dual algebra; Angeles eq. 1.11-1.15):
/// products, transpose, inverse, determinant, the cross-product tensor of a dual vector, and the
/// linear invariants.

#include <Eigen/Core>
#include <Eigen/LU>

#include "dualpose/detail/precondition.hpp"
#include "dualpose/dual_number.hpp"
#include "dualpose/dual_vector.hpp"

namespace dualpose {

/// The cross-product (skew) matrix of a vector (Angeles eq. 1.25-1.26).
/// @return skew(a), with skew(a) b = a x b for every b
inline Eigen::Matrix3d skew(const Eigen::Vector3d& a) noexcept {
  Eigen::Matrix3d m;
  m << 0.0, -a.z(), a.y(),  //
      a.z(), 0.0, -a.x(),   //
      -a.y(), a.x(), 0.0;
  return m;
}

/// The axial vector of a matrix (Angeles eq. 1.26).
/// @return vect(A) = 1/2 [a32 - a23, a13 - a31, a21 - a12]; vect(skew(a)) = a
inline Eigen::Vector3d vect(const Eigen::Matrix3d& m) noexcept {
  return 0.5 * Eigen::Vector3d(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

/// A dual tensor `primal + eps*dual`.
struct DualTensor {
  Eigen::Matrix3d primal = Eigen::Matrix3d::Identity();  ///< primal part
  Eigen::Matrix3d dual = Eigen::Matrix3d::Zero();        ///< dual part (coefficient of eps)

  /// @return I (the default)
  static DualTensor identity() noexcept { return {}; }
  /// @return the zero tensor
  static DualTensor zero() noexcept { return {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()}; }
  /// @return c I for a dual number c
  static DualTensor scalar(DualNumber c) noexcept {
    return {c.re * Eigen::Matrix3d::Identity(), c.du * Eigen::Matrix3d::Identity()};
  }
  /// The cross-product tensor of a dual vector (Angeles eq. 1.25).
  /// @return skew(v), with skew(v) w = v x w for every dual w
  static DualTensor skew(const DualVector& v) noexcept { return {dualpose::skew(v.primal), dualpose::skew(v.dual)}; }
  /// The dual tensor product.
  /// @return u (x) w = u w^T (dual)
  static DualTensor outer(const DualVector& u, const DualVector& w) noexcept {
    return {u.primal * w.primal.transpose(), u.primal * w.dual.transpose() + u.dual * w.primal.transpose()};
  }

  /// @return the transpose of both parts
  DualTensor transpose() const noexcept { return {primal.transpose(), dual.transpose()}; }

  /// The inverse (Angeles eq. 1.13).
  /// @return (A + eps B)^-1 = A^-1 - eps A^-1 B A^-1
  /// @pre det A != 0 (the primal part is invertible)
  DualTensor inverse() const noexcept {
    DUALPOSE_PRECONDITION(primal.determinant() != 0.0, "inverse of a dual tensor with a singular primal part");
    const Eigen::Matrix3d a_inv = primal.inverse();
    return {a_inv, -a_inv * dual * a_inv};
  }

  /// The determinant (Angeles eq. 1.15 in adjugate form: adj(A) = det(A) A^-1 when A is
  /// invertible, and the adjugate form holds for a singular A too).
  /// @return det(A + eps B) = det A + eps tr(adj(A) B)
  DualNumber determinant() const noexcept {
    Eigen::Matrix3d adj;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const int r0 = (j + 1) % 3, r1 = (j + 2) % 3, c0 = (i + 1) % 3, c1 = (i + 2) % 3;
        adj(i, j) = primal(r0, c0) * primal(r1, c1) - primal(r0, c1) * primal(r1, c0);
      }
    return {primal.determinant(), (adj * dual).trace()};
  }

  /// Linear invariants (Angeles eq. 1.56): the dual trace, for an orthogonal dual tensor
  /// 1 + 2 cos(a_hat) ...
  /// @return tr(A) + eps tr(B)
  DualNumber trace() const noexcept { return {primal.trace(), dual.trace()}; }
  /// ... and the dual axial vector, for an orthogonal dual tensor sin(a_hat) u_hat (eq. 1.61).
  /// @return vect(A) + eps vect(B)
  DualVector vector() const noexcept { return {vect(primal), vect(dual)}; }

  /// @return true when every entry is a finite number
  bool allFinite() const noexcept { return primal.allFinite() && dual.allFinite(); }

  /// @return *this, plus (or minus) `o` part by part
  DualTensor& operator+=(const DualTensor& o) noexcept {
    primal += o.primal;
    dual += o.dual;
    return *this;
  }
  DualTensor& operator-=(const DualTensor& o) noexcept {
    primal -= o.primal;
    dual -= o.dual;
    return *this;
  }
};

/// @return a + b, a - b
inline DualTensor operator+(DualTensor a, const DualTensor& b) noexcept { return a += b; }
inline DualTensor operator-(DualTensor a, const DualTensor& b) noexcept { return a -= b; }
/// The product (Angeles eq. 1.12).
/// @return (A + eps B)(C + eps D) = AC + eps (AD + BC)
inline DualTensor operator*(const DualTensor& a, const DualTensor& b) noexcept {
  return {a.primal * b.primal, a.primal * b.dual + a.dual * b.primal};
}
/// @return c A for a dual scalar c
inline DualTensor operator*(DualNumber c, const DualTensor& a) noexcept {
  return {c.re * a.primal, c.re * a.dual + c.du * a.primal};
}
/// @return A v, the tensor applied to a dual vector
inline DualVector operator*(const DualTensor& a, const DualVector& v) noexcept {
  return {a.primal * v.primal, a.primal * v.dual + a.dual * v.primal};
}

/// The shape of every tensor of Condurache's paper (eq. 5 and eq. 10), built in one pass.
/// @param a, b, c the dual coefficients; @param v the dual vector
/// @return a I + b skew(v) + c v (x) v
inline DualTensor isotropic_skew_outer(DualNumber a, DualNumber b, DualNumber c, const DualVector& v) noexcept {
  return DualTensor::scalar(a) + b * DualTensor::skew(v) + c * DualTensor::outer(v, v);
}

}  // namespace dualpose
