#pragma once
/// @file dual_number.hpp
/// Dual numbers a + eps*b with eps^2 = 0 (Angeles section 1.2).
///
/// An analytic function extends to dual arguments by f(a + eps*b) = f(a) + eps*b*f'(a)
/// (Angeles eq. 1.3). Everything here is constexpr-friendly, allocation-free and noexcept.

#include <cmath>

#include "dualpose/detail/inline.hpp"

namespace dualpose {

inline constexpr double kPi = 3.14159265358979323846;

/// A dual number `re + eps*du`.
struct DualNumber {
  double re = 0.0;  ///< primal part
  double du = 0.0;  ///< dual part (coefficient of eps)

  constexpr DualNumber() noexcept = default;
  constexpr DualNumber(double primal, double dual = 0.0) noexcept
      : re(primal), du(dual) {}  // NOLINT: a real is a dual number

  constexpr DualNumber& operator+=(DualNumber o) noexcept {
    re += o.re;
    du += o.du;
    return *this;
  }
  constexpr DualNumber& operator-=(DualNumber o) noexcept {
    re -= o.re;
    du -= o.du;
    return *this;
  }
  /// (a + eps b)(c + eps d) = ac + eps (ad + bc)   (Angeles eq. 1.2)
  constexpr DualNumber& operator*=(DualNumber o) noexcept {
    du = re * o.du + du * o.re;
    re *= o.re;
    return *this;
  }
  /// Division needs a non-zero primal part of the divisor (Angeles eq. 1.2d).
  constexpr DualNumber& operator/=(DualNumber o) noexcept {
    const double inv = 1.0 / o.re;
    du = (du * o.re - re * o.du) * inv * inv;
    re *= inv;
    return *this;
  }
};

constexpr DualNumber operator+(DualNumber a, DualNumber b) noexcept { return a += b; }
constexpr DualNumber operator-(DualNumber a, DualNumber b) noexcept { return a -= b; }
constexpr DualNumber operator*(DualNumber a, DualNumber b) noexcept { return a *= b; }
constexpr DualNumber operator/(DualNumber a, DualNumber b) noexcept { return a /= b; }
constexpr DualNumber operator-(DualNumber a) noexcept { return {-a.re, -a.du}; }

/// The dual extension of an analytic f: value f(a) and derivative f'(a) give f(a + eps b).
constexpr DualNumber lift(DualNumber x, double value, double derivative) noexcept { return {value, x.du * derivative}; }

inline DualNumber sin(DualNumber x) noexcept { return lift(x, std::sin(x.re), std::cos(x.re)); }
inline DualNumber cos(DualNumber x) noexcept { return lift(x, std::cos(x.re), -std::sin(x.re)); }
inline DualNumber tan(DualNumber x) noexcept {
  const double t = std::tan(x.re);
  return lift(x, t, 1.0 + t * t);
}
/// Square root; the primal part must be positive (sqrt is not differentiable at 0: this is why the
/// kinematics core works with s = v.v instead of |v|, see MATH_NOTES).
inline DualNumber sqrt(DualNumber x) noexcept {
  const double r = std::sqrt(x.re);
  return {r, x.du / (2.0 * r)};
}
inline DualNumber atan(DualNumber x) noexcept { return lift(x, std::atan(x.re), 1.0 / (1.0 + x.re * x.re)); }
/// atan2 of dual arguments: the primal angle of (x, y) and its derivative along (x.du, y.du).
inline DualNumber atan2(DualNumber y, DualNumber x) noexcept {
  const double r2 = x.re * x.re + y.re * y.re;
  return {std::atan2(y.re, x.re), (x.re * y.du - y.re * x.du) / r2};
}
/// x^k for k >= 0, a double or a dual number, by repeated squaring from the lowest set bit of k
/// (so x^1 is x itself, not 1 * x).
template <class T>
constexpr T integer_power(T x, int k) noexcept {
  if (k <= 0) return T(1.0);
  for (; !(k & 1); k >>= 1) x *= x;
  T result = x;
  while (k >>= 1) {
    x *= x;
    if (k & 1) result *= x;
  }
  return result;
}
/// Integer power (x^k for k >= 0) in dual arithmetic.
constexpr DualNumber pow(DualNumber x, int k) noexcept { return integer_power(x, k); }
/// x^(-n/2) for n >= 0 and a positive primal part: (1/x)^(n/2), times sqrt(x) (1/x) for odd n.
/// The one division and the square root both start from x, so they run side by side, and the
/// derivative -(n/2) x^(-n/2) / x reuses the same reciprocal: no second division.
DUALPOSE_HOT_INLINE DualNumber inverse_half_power(DualNumber x, int n) noexcept {
  const double inv = 1.0 / x.re;
  double value = integer_power(inv, n / 2);
  if (n % 2) value *= std::sqrt(x.re) * inv;
  return {value, -0.5 * n * value * inv * x.du};
}

inline DualNumber pow(DualNumber x, double k) noexcept {
  const double p = std::pow(x.re, k);
  return {p, x.du * k * p / x.re};
}

inline bool isfinite(DualNumber x) noexcept { return std::isfinite(x.re) && std::isfinite(x.du); }

}  // namespace dualpose
