#pragma once
/// @file dual_number.hpp
/// Dual numbers a + eps*b with eps^2 = 0 (docs/math.md §Dual algebra; Angeles section 1.2).
///
/// An analytic function extends to dual arguments by f(a + eps*b) = f(a) + eps*b*f'(a)
/// (Angeles eq. 1.3). Everything here is constexpr-friendly, allocation-free and noexcept.
/// Non-finite values propagate (no precondition rejects NaN; see detail/precondition.hpp).

#include <cmath>

#include "dualpose/detail/inline.hpp"
#include "dualpose/detail/precondition.hpp"

namespace dualpose {

/// pi, to double precision.
inline constexpr double kPi = 3.14159265358979323846;

/// A dual number `re + eps*du`.
struct DualNumber {
  double re = 0.0;  ///< primal part
  double du = 0.0;  ///< dual part (coefficient of eps)

  /// Zero.
  constexpr DualNumber() noexcept = default;
  /// @param primal the primal part; @param dual the dual part (0: a real number)
  constexpr DualNumber(double primal, double dual = 0.0) noexcept
      : re(primal), du(dual) {}  // NOLINT: a real is a dual number

  /// @return *this, plus `o` part by part (Angeles eq. 1.2b)
  constexpr DualNumber& operator+=(DualNumber o) noexcept {
    re += o.re;
    du += o.du;
    return *this;
  }
  /// @return *this, minus `o` part by part
  constexpr DualNumber& operator-=(DualNumber o) noexcept {
    re -= o.re;
    du -= o.du;
    return *this;
  }
  /// (a + eps b)(c + eps d) = ac + eps (ad + bc)   (Angeles eq. 1.2c)
  /// @return *this, times `o`
  constexpr DualNumber& operator*=(DualNumber o) noexcept {
    du = re * o.du + du * o.re;
    re *= o.re;
    return *this;
  }
  /// (a + eps b)/(c + eps d) = a/c + eps (bc - ad)/c^2   (Angeles eq. 1.2d)
  /// @return *this, divided by `o`
  /// @pre o.re != 0: a pure dual number has no inverse
  constexpr DualNumber& operator/=(DualNumber o) noexcept {
    DUALPOSE_PRECONDITION(o.re != 0.0, "division by a dual number whose primal part is 0");
    const double inv = 1.0 / o.re;
    du = (du * o.re - re * o.du) * inv * inv;
    re *= inv;
    return *this;
  }
};

/// @return a + b, a - b, a b, a / b (the last with b.re != 0, see operator/=), and -a
constexpr DualNumber operator+(DualNumber a, DualNumber b) noexcept { return a += b; }
constexpr DualNumber operator-(DualNumber a, DualNumber b) noexcept { return a -= b; }
constexpr DualNumber operator*(DualNumber a, DualNumber b) noexcept { return a *= b; }
constexpr DualNumber operator/(DualNumber a, DualNumber b) noexcept { return a /= b; }
constexpr DualNumber operator-(DualNumber a) noexcept { return {-a.re, -a.du}; }

/// The dual extension of an analytic f (Angeles eq. 1.3).
/// @param x the argument a + eps b
/// @param value f(a); @param derivative f'(a)
/// @return f(x) = f(a) + eps b f'(a)
constexpr DualNumber lift(DualNumber x, double value, double derivative) noexcept { return {value, x.du * derivative}; }

/// Dual trigonometric functions of a dual angle x = theta + eps s (rad, m): Angeles eq. 1.6.
/// @return sin(x), cos(x), tan(x); tan needs cos(x.re) != 0 (a pole gives Inf, not a check)
inline DualNumber sin(DualNumber x) noexcept { return lift(x, std::sin(x.re), std::cos(x.re)); }
inline DualNumber cos(DualNumber x) noexcept { return lift(x, std::cos(x.re), -std::sin(x.re)); }
inline DualNumber tan(DualNumber x) noexcept {
  const double t = std::tan(x.re);
  return lift(x, t, 1.0 + t * t);
}
/// Square root (Angeles eq. 1.7). sqrt is not differentiable at 0: this is why the kinematics
/// core works with s = v.v instead of |v| (docs/math.md §Errata, "only even powers").
/// @return sqrt(x) = sqrt(a) + eps b / (2 sqrt(a))
/// @pre x.re > 0
inline DualNumber sqrt(DualNumber x) noexcept {
  DUALPOSE_PRECONDITION(!(x.re <= 0.0), "sqrt of a dual number needs a positive primal part");
  const double r = std::sqrt(x.re);
  return {r, x.du / (2.0 * r)};
}
/// @return atan(x), in (-pi/2, pi/2) rad
inline DualNumber atan(DualNumber x) noexcept { return lift(x, std::atan(x.re), 1.0 / (1.0 + x.re * x.re)); }
/// atan2 of dual arguments: the primal angle of the point (x, y) and its derivative along
/// (x.du, y.du).
/// @return the dual angle, primal part in [-pi, pi] rad
/// @pre (x.re, y.re) != (0, 0): the angle of the origin has no derivative
inline DualNumber atan2(DualNumber y, DualNumber x) noexcept {
  DUALPOSE_PRECONDITION(x.re != 0.0 || y.re != 0.0, "atan2 of dual numbers at the origin");
  const double r2 = x.re * x.re + y.re * y.re;
  return {std::atan2(y.re, x.re), (x.re * y.du - y.re * x.du) / r2};
}
/// x^k by repeated squaring from the lowest set bit of k (so x^1 is x itself, not 1 * x).
/// @tparam T double or DualNumber
/// @return x^k (1 for k = 0)
/// @pre k >= 0
template <class T>
constexpr T integer_power(T x, int k) noexcept {
  DUALPOSE_PRECONDITION(k >= 0, "integer_power needs a non-negative exponent");
  if (k <= 0) return T(1.0);
  for (; !(k & 1); k >>= 1) x *= x;
  T result = x;
  while (k >>= 1) {
    x *= x;
    if (k & 1) result *= x;
  }
  return result;
}
/// Integer power in dual arithmetic.
/// @return x^k
/// @pre k >= 0
constexpr DualNumber pow(DualNumber x, int k) noexcept { return integer_power(x, k); }
/// x^(-n/2): (1/x)^(n/2), times sqrt(x) (1/x) for odd n. The one division and the square root
/// both start from x, so they run side by side, and the derivative -(n/2) x^(-n/2) / x reuses
/// the same reciprocal: no second division.
/// @return x^(-n/2)
/// @pre n >= 0 and x.re > 0
DUALPOSE_HOT_INLINE DualNumber inverse_half_power(DualNumber x, int n) noexcept {
  DUALPOSE_PRECONDITION(n >= 0 && !(x.re <= 0.0), "inverse_half_power needs n >= 0 and a positive primal part");
  const double inv = 1.0 / x.re;
  double value = integer_power(inv, n / 2);
  if (n % 2) value *= std::sqrt(x.re) * inv;
  return {value, -0.5 * n * value * inv * x.du};
}

/// Real power in dual arithmetic.
/// @return x^k = a^k + eps b k a^(k-1)
/// @pre x.re > 0
inline DualNumber pow(DualNumber x, double k) noexcept {
  DUALPOSE_PRECONDITION(!(x.re <= 0.0), "a real power of a dual number needs a positive primal part");
  const double p = std::pow(x.re, k);
  return {p, x.du * k * p / x.re};
}

/// @return true when both parts are finite
inline bool isfinite(DualNumber x) noexcept { return std::isfinite(x.re) && std::isfinite(x.du); }

}  // namespace dualpose
