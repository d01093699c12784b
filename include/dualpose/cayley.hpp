#pragma once
/// @file cayley.hpp
/// The n-th order Cayley transform on dual vectors and its n-branch inverse (docs/math.md §Cayley,
/// §Rodrigues; Condurache eq. 3-5): higher-order Rodrigues dual vectors.
///
/// `cay_n(v) = (I + V)^n (I - V)^-n` (eq. 3), evaluated by the polynomial form (eq. 5)
///   Rh = I + 2 p_n(s) q_n(s) / (1+s)^n V + 2 q_n(s)^2 / (1+s)^n V^2,   s = v.v (dual),
/// whose quaternion counterpart is the normalized power (1, v)^n:
///   cay_n(v) = (p_n(s), q_n(s) v) / (1+s)^(n/2)   (a unit dual quaternion).
/// The inverse is a multifunction (eq. 4): v_k = tan((a_hat + 2k pi) / (2n)) u_hat, k = 0..n-1,
/// with the dual angle a_hat = alpha + eps d, alpha in [0, pi]. Branch k = 0 has the smallest norm.
/// Dimensionless primal part; the dual part has units of metres (like rho).

#include <cmath>
#include <limits>
#include <optional>

#include "dualpose/cayley_order.hpp"
#include "dualpose/detail/half_angle_vector.hpp"
#include "dualpose/detail/inline.hpp"
#include "dualpose/detail/precondition.hpp"
#include "dualpose/dual_number.hpp"
#include "dualpose/dual_quaternion.hpp"
#include "dualpose/dual_tensor.hpp"
#include "dualpose/dual_vector.hpp"
#include "dualpose/pose.hpp"

namespace dualpose {

/// A higher-order Rodrigues dual vector v_k of order n: `vector` is empty where branch k is
/// singular (n = 1 at a half turn; any k >= 1 at zero rotation, where every axis fits).
struct RodriguesVector {
  int order = 2;                     ///< n, 1..CayleyOrder::kMaxOrder
  int branch = 0;                    ///< k, 0..n-1
  std::optional<DualVector> vector;  ///< v_k (dimensionless primal, dual in m); empty where singular
  /// @return true where branch k has no vector
  bool singular() const noexcept { return !vector.has_value(); }
};

/// The scalar coefficients (w, c) of cay_n(v) = (w, c v): w = p_n / (1+s)^(n/2), c = q_n / (1+s)^(n/2).
struct CayleyCoefficients {
  DualNumber scalar;  ///< w
  DualNumber vector;  ///< c
};

namespace detail {
/// Above this s = v.v (|v| > 10) cayley_coefficients takes the scaled polynomials. The direct form
/// loses the dual parts there for even n: w = p_n(s) / (1+s)^(n/2) tends to +-1 and its dual part,
/// ~n s.du / s^2, is the difference of two terms ~s.du / s, whose rounding is s times the value and
/// goes into q_r . q_d (1e-9 of |q_d| at |v| = 1e6, 1e-3 at 1e13). In the scaled form no dual part
/// cancels: cay_n(v) is within ~1e-14 of the exact one at any |v| (tests/core/cayley_test.cpp).
/// The integrators' chart steps stay far below it (|v| <= 1 and one step), so they keep their bits.
inline constexpr double kCayleyScaledAboveS = 100.0;

/// cayley_coefficients for s > kCayleyScaledAboveS, by the scaled polynomials, which also keep
/// p_n and (1+s)^(n/2) from overflowing beyond CayleyOrder::kLargeS (|v| > 1e8). Kept apart, off
/// the step's path.
inline CayleyCoefficients cayley_coefficients_large(DualNumber s, const CayleyOrder& order) noexcept {
  const auto [a, b] = CayleyOrder::scaled_arguments(s);
  // v.v overflowed (|v| beyond ~1e154): b is 0, outside sqrt's domain, and no pose is finite. NaN,
  // as for any overflow, which every caller's finiteness check refuses.
  if (!(b.re > 0.0)) {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    return {DualNumber(nan, nan), DualNumber(nan, nan)};
  }
  const DualNumber root_b = sqrt(b);
  const bool odd = order.n() % 2;
  return {order.p_scaled(a, b) * (odd ? root_b : DualNumber(1.0)), order.q_scaled(a, b) * (odd ? root_b : b)};
}
}  // namespace detail

namespace detail {
/// cayley_coefficients for s <= kCayleyScaledAboveS: p_n(s) and q_n(s) over (1+s)^(n/2).
DUALPOSE_HOT_INLINE CayleyCoefficients cayley_coefficients_direct(DualNumber s, const CayleyOrder& order) noexcept {
  const DualNumber inv = inverse_half_power(DualNumber(1.0) + s, order.n());  // (1+s)^(-n/2)
  return {order.p(s) * inv, order.q(s) * inv};
}
}  // namespace detail

/// The coefficients of cay_n(v) = (w, c v) as a unit dual quaternion (docs/math.md §Cayley).
/// @param s v.v, a dual number
/// @param order n
/// @return w = p_n(s) / (1+s)^(n/2) and c = q_n(s) / (1+s)^(n/2)
/// @pre s.re >= 0 (s is the dual square of a dual vector)
DUALPOSE_HOT_INLINE CayleyCoefficients cayley_coefficients(DualNumber s, const CayleyOrder& order) noexcept {
  DUALPOSE_PRECONDITION(!(s.re < 0.0), "s = v.v has a non-negative primal part");
  if (s.re > detail::kCayleyScaledAboveS) return detail::cayley_coefficients_large(s, order);
  return detail::cayley_coefficients_direct(s, order);
}

namespace detail {
/// cay_n(v) beyond |v| = 10, on SE(3): by the scaled polynomials, and the dual part's component
/// along the real part, which is rounding only, taken away, so that q_r . q_d = 0 to an ulp of
/// |q_d| however large v is. Out of line: the steps' path never comes here.
/// @param v the vector; @param s v.v, s.re > kCayleyScaledAboveS; @param order n
/// @return cay_n(v)
[[gnu::cold, gnu::noinline]] inline Pose cayley_of_large_vector(const DualVector& v, DualNumber s,
                                                                const CayleyOrder& order) noexcept {
  const CayleyCoefficients k = cayley_coefficients_large(s, order);
  DualQuaternion dq = DualQuaternion::from_scalar_vector(k.scalar, k.vector * v);
  dq.dual.coeffs() -= dq.real.coeffs().dot(dq.dual.coeffs()) * dq.real.coeffs();
  return pose_of_computed(dq);
}
}  // namespace detail

/// cay_n(v) as a pose (Condurache eq. 5 in quaternion form).
/// @param v any dual vector (dimensionless primal part, dual part in m)
/// @param order n
/// @return the pose cay_n(v), a unit dual quaternion to rounding at any |v| (beyond |v| = 10 its
///   parts are made orthogonal); NaN where v.v overflows
DUALPOSE_HOT_INLINE Pose cayley(const DualVector& v, const CayleyOrder& order) noexcept {
  const DualNumber s = dot(v, v);
  if (s.re > detail::kCayleyScaledAboveS) return detail::cayley_of_large_vector(v, s, order);
  const CayleyCoefficients k = detail::cayley_coefficients_direct(s, order);
  return detail::pose_of_computed(DualQuaternion::from_scalar_vector(k.scalar, k.vector * v));
}

/// cay_n(v) as an orthogonal dual tensor, exactly as printed (Condurache eq. 5).
/// @param v any dual vector; @param order n
/// @return Rh = I + 2 p q / (1+s)^n V + 2 q^2 / (1+s)^n V^2
inline DualTensor cayley_tensor(const DualVector& v, const CayleyOrder& order) noexcept {
  const CayleyCoefficients k = cayley_coefficients(dot(v, v), order);
  const DualTensor V = DualTensor::skew(v);
  return DualTensor::identity() + DualNumber(2.0) * k.scalar * k.vector * V +
         DualNumber(2.0) * k.vector * k.vector * (V * V);
}

/// cay_n(v) by the product form (Condurache eq. 3). Loses accuracy as |v| grows (docs/math.md
/// §Errata); kept as an independent cross-check of eq. 5 at moderate |v|.
/// @param v any dual vector; @param order n
/// @return (I + V)^n (I - V)^-n
inline DualTensor cayley_product_form(const DualVector& v, const CayleyOrder& order) noexcept {
  const DualTensor V = DualTensor::skew(v);
  const DualTensor plus = DualTensor::identity() + V;
  const DualTensor minus_inv = (DualTensor::identity() - V).inverse();
  DualTensor result = DualTensor::identity();
  for (int i = 0; i < order.n(); ++i) result = plus * result * minus_inv;  // plus and minus_inv commute
  return result;
}

namespace detail {
/// F(x) = tan(x/n) / sin(x) and G = F'(x)/sin(x) for the principal branch, with series at x -> 0.
/// For n = 1, F = 1/cos x and G = 1/cos^2 x are taken straight from w = cos x: through x, tan x
/// would lose digits next to the half turn (x is only known to an ulp of pi/2 there).
/// @param canonical the pose's unit dual quaternion with w >= 0; @param x its half_angle(); @param n the order
/// @return v_0 = F(x_hat) r_hat
/// @pre w >= 0 and, for n = 1, w > 0 (branch 0 of order 1 is singular at the half turn)
inline DualVector principal_rodrigues(const DualQuaternion& canonical, double x, int n) noexcept {
  DUALPOSE_PRECONDITION(!(canonical.real.w() < 0.0) && !(n == 1 && canonical.real.w() == 0.0),
                        "principal_rodrigues takes a canonical quaternion, off the half turn for n = 1");
  double f, g;
  if (n == 1) {
    const double w = canonical.real.w();
    f = 1.0 / w;
    g = f * f;
  } else if (x < kSeriesHalfAngle) {
    const double c1 = 1.0 / (3.0 * n * n) + 1.0 / 6.0;  // tan(y)/y = 1 + y^2/3, x/sin x = 1 + x^2/6
    f = (1.0 + c1 * x * x) / n;
    g = 2.0 * c1 / n;
  } else {
    const double y = x / n, s = std::sin(x), t = std::tan(y);
    f = t / s;
    g = ((1.0 + t * t) / n - t * std::cos(x) / s) / (s * s);
  }
  return scale_vector_part(canonical, f, g);
}

/// @param y (x + k pi)/n for half angle x and branch k
/// @return true where branch k is singular: cos(y) = 0 to rounding, i.e. alpha + 2k pi = n pi (mod 2n pi).
/// cos has no zero for |y| < 1.5 nor for 1.65 < |y| < 4.6: there |cos y| > 0.07, far above the
/// tolerance (< 2e-14), so the answer is "no" without a call to cos (every y = (x + k pi)/n < pi
/// of rodrigues() outside [1.5, 1.65]). Same answers as the cos test alone, a libm call cheaper.
inline bool branch_is_singular(double y) noexcept {
  const double a = std::abs(y);
  if (a < 1.5 || (a > 1.65 && a < 4.6)) return false;
  return std::abs(std::cos(y)) <= 8.0 * 2.220446049250313e-16 * (1.0 + a);
}
}  // namespace detail

/// The Rodrigues dual vector v_k of order n of a pose (docs/math.md §Rodrigues, Condurache eq. 4).
/// Branch 0 goes through the dual quaternion, never the screw axis, so it is exact down to and
/// including zero rotation (v_0 = eps rho / (2n) for a pure translation).
/// @param pose the pose; @param order n
/// @param branch k; outside 0..n-1 the result is singular (empty), not an error
/// @return v_k = tan((a_hat + 2k pi)/(2n)) u_hat, or empty where branch k is singular
inline RodriguesVector rodrigues(const Pose& pose, const CayleyOrder& order, int branch = 0) noexcept {
  RodriguesVector out{order.n(), branch, std::nullopt};
  if (branch < 0 || branch >= order.n()) return out;
  const DualQuaternion dq = pose.dual_quaternion();
  const double x = detail::half_angle(dq);
  const double y = (x + branch * kPi) / order.n();
  if (detail::branch_is_singular(y)) return out;
  if (branch == 0) {
    out.vector = detail::principal_rodrigues(dq, x, order.n());
    return out;
  }
  const double sin_x = detail::vector_norm(dq.real);
  if (sin_x == 0.0) return out;  // zero rotation: every axis gives the identity, branch undefined
  // tan(y), y = (x + k pi)/n. The two branches whose pole is at an end of [0, pi] are evaluated by
  // their complementary forms: x + k pi would round x away (tiny angles) and x itself is only known
  // to an ulp of pi/2 next to the half turn, which tan next to its pole amplifies (1e-4 relative
  // error at alpha = 1e-12, 2e-7 at alpha = pi - 1e-9).
  const int n = order.n();
  const double w = dq.real.w();
  double t;
  if (2 * branch == n) {
    t = -1.0 / std::tan(x / n);  // tan(pi/2 + x/n): pole at zero rotation
  } else if (2 * branch + 1 == n) {
    t = 1.0 / std::tan(std::atan2(w, sin_x) / n);  // tan(pi/2 - c/n), c = pi/2 - x: pole at the half turn
  } else {
    t = std::tan(y);
  }
  const double x_du = -dq.dual.w() / sin_x;  // cos(x_hat) = w + eps w_d
  const DualNumber tan_y{t, (1.0 + t * t) * x_du / n};
  // v_k = tan(y_hat) u_hat with the unit screw axis u_hat = r_hat / sin(x_hat) = u + eps u_du,
  // u_du = (r_d - u cos(x) x_du) / sin(x), dividing by sin x once: r_hat / sin(x_hat) as a dual
  // quotient divides by sin(x)^2, which underflows for rotations below ~1e-154 rad and made v_k
  // NaN (found by tests/fuzz/pose_json).
  const Eigen::Vector3d u = dq.real.vec() / sin_x;
  const Eigen::Vector3d u_du = (dq.dual.vec() - (w * x_du) * u) / sin_x;
  out.vector = tan_y * DualVector{u, u_du};
  return out;
}

}  // namespace dualpose
