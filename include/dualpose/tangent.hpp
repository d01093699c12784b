#pragma once
/// @file tangent.hpp
/// The tensors S and T of the kinematic equations of higher-order Rodrigues dual vectors
/// (docs/math.md §Tangent; Condurache eq. 8-10):
///   space frame:  v_dot = S w_hat,      w_hat  = T v_dot      (eq. 8, 9)
///   body frame:   v_dot = S^T wB_hat,   wB_hat = T^T v_dot
/// with w_hat = w + eps v0 the space twist (rad/s, m/s) and wB_hat = Rh^T w_hat the body twist.
///
///   S = p_n/(2 q_n) I - 1/2 V + [(1+s) q_n - n p_n] / (2 n s q_n) v (x) v                 (eq. 10)
///   T = 2 q_n p_n/(1+s)^n I + 2 q_n^2/(1+s)^n V + 2 [n (1+s)^(n-1) - q_n p_n] / (s (1+s)^n) v (x) v
/// The printed eq. 12 (n = 2) has the wrong identity coefficient for S: it is (1 - s)/4, not
/// (1 - s)/2 (docs/math.md §Errata). Both v (x) v numerators are divided by s exactly (cayley_order.hpp),
/// so S and T are smooth at v = 0 and for pure dual v. T is never singular; S is singular only
/// where q_n(s) = 0 (a full turn of the chart).

#include <optional>

#include "dualpose/cayley_order.hpp"
#include "dualpose/detail/inline.hpp"
#include "dualpose/dual_number.hpp"
#include "dualpose/dual_tensor.hpp"
#include "dualpose/dual_vector.hpp"

namespace dualpose {

/// The coefficients of S = a I + b V + c v (x) v (Condurache eq. 10, its v (x) v numerator divided
/// by s exactly, docs/math.md §Errata).
struct TangentCoefficients {
  DualNumber identity;  ///< a = p_n / (2 q_n)
  DualNumber skew;      ///< b = -1/2
  DualNumber outer;     ///< c = [(1+s) q_n - n p_n] / (2 n s q_n), divided by s exactly
};

/// @param v a Rodrigues dual vector of order n; @param order n
/// @return S's coefficients at v; empty where q_n(s) = 0 (the chart's only singularity)
DUALPOSE_HOT_INLINE std::optional<TangentCoefficients> tangent_s_coefficients(const DualVector& v,
                                                                              const CayleyOrder& order) noexcept {
  const DualNumber s = dot(v, v);
  const DualNumber q = order.q(s);
  if (q.re == 0.0) return std::nullopt;
  const DualNumber inv_2q = DualNumber(1.0) / (DualNumber(2.0) * q);
  return TangentCoefficients{order.p(s) * inv_2q, DualNumber(-0.5),
                             order.s_numerator_over_s(s) * inv_2q * order.inverse_n()};
}

/// S (Condurache eq. 10), space frame: v_dot = S w_hat.
/// @param v a Rodrigues dual vector of order n; @param order n
/// @return S (dimensionless primal part), empty where q_n(s) = 0 or S overflows
inline std::optional<DualTensor> tangent_s(const DualVector& v, const CayleyOrder& order) noexcept {
  const auto k = tangent_s_coefficients(v, order);
  if (!k) return std::nullopt;
  const DualTensor result = isotropic_skew_outer(k->identity, k->skew, k->outer, v);
  if (!result.allFinite()) return std::nullopt;
  return result;
}

/// v_dot = S w_hat (space frame) or S^T wB_hat (body frame, `transposed`), eq. 8, without forming
/// the tensor: S w = a w + b v x w + c v (v . w); the transpose flips the sign of the skew term.
/// @param k S's coefficients at `v` (tangent_s_coefficients)
/// @param v the Rodrigues dual vector; @param w the twist (rad/s, m/s)
/// @param transposed apply S^T (body-frame twist) instead of S
/// @return v_dot (1/s, m/s)
DUALPOSE_HOT_INLINE DualVector apply_tangent_s(const TangentCoefficients& k, const DualVector& v, const DualVector& w,
                                               bool transposed) noexcept {
  const DualNumber b = transposed ? -k.skew : k.skew;
  return k.identity * w + b * cross(v, w) + (k.outer * dot(v, w)) * v;
}

/// T (Condurache eq. 10), space frame: w_hat = T v_dot; the inverse of S, defined everywhere.
/// @param v a Rodrigues dual vector of order n (any size: scaled polynomials above kLargeS)
/// @param order n
/// @return T
inline DualTensor tangent_t(const DualVector& v, const CayleyOrder& order) noexcept {
  const DualNumber s = dot(v, v);
  if (s.re > CayleyOrder::kLargeS) {  // |v| > 1e8: scaled so that nothing overflows (T -> 0 as |v| grows)
    const auto [a, b] = CayleyOrder::scaled_arguments(s);
    const DualNumber ps = order.p_scaled(a, b), qs = order.q_scaled(a, b);
    const DualNumber skew_b = order.n() % 2 ? b : b * b;
    return isotropic_skew_outer(DualNumber(2.0) * qs * ps * b, DualNumber(2.0) * qs * qs * skew_b,
                                DualNumber(2.0) * order.t_scaled(a, b) * b * b, v);
  }
  const DualNumber p = order.p(s), q = order.q(s);
  const DualNumber inv = DualNumber(2.0) / order.one_plus_s_to_n(s);
  return isotropic_skew_outer(q * p * inv, q * q * inv, order.t_numerator_over_s(s) * inv, v);
}

}  // namespace dualpose
