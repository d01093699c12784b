#pragma once
/// @file cayley_order.hpp
/// The polynomials of the n-th order Cayley transform (docs/math.md §Cayley; Condurache eq. 6, 7
/// and eq. 10), all as polynomials in the dual number s = v.v.
///
/// Condurache prints the binomials of eq. 6-7 upside down (docs/math.md §Errata); the correct ones are
///   p_n(s) = sum_k (-1)^k C(n, 2k)   s^k          (eq. 6, corrected)
///   q_n(s) = sum_k (-1)^k C(n, 2k+1) s^k          (eq. 7, corrected)
/// i.e. (1 + iX)^n = p_n(X^2) + i X q_n(X^2). Only even powers of |v| occur, so no square root of
/// a dual number is ever needed: this keeps pure dual v (pure translations) regular.
///
/// The v (x) v coefficients of eq. 10 divide by |v|^2, but their numerators vanish at s = 0; they
/// are divided here exactly, as polynomials, so S and T are smooth everywhere.

#include <array>
#include <cstddef>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>

#include "dualpose/detail/precondition.hpp"
#include "dualpose/dual_number.hpp"

namespace dualpose {

/// The order n of a Cayley transform with its precomputed polynomial coefficients.
/// Construct once (it validates n), then evaluate without allocation.
class CayleyOrder {
 public:
  static constexpr int kMaxOrder = 16;  ///< the largest supported n (binomials exact in double)

  /// Precomputes the coefficients of p_n, q_n and the two divided numerators of eq. 10.
  /// @param n the order, 1..kMaxOrder
  /// @throws std::invalid_argument unless 1 <= n <= kMaxOrder.
  explicit CayleyOrder(int n) : n_(check(n)), inverse_n_(1.0 / n_) {
    Coefficients binomial{};  // C(n, j), exact in double for n <= 16
    binomial[0] = 1.0;
    for (int j = 1; j <= n; ++j) binomial[j] = binomial[j - 1] * (n - j + 1) / j;

    for (int k = 0; 2 * k <= n; ++k) p_[k] = (k % 2 ? -1.0 : 1.0) * binomial[2 * k];
    for (int k = 0; 2 * k + 1 <= n; ++k) q_[k] = (k % 2 ? -1.0 : 1.0) * binomial[2 * k + 1];

    // (1 + s) q_n(s) - n p_n(s); constant term q_n(0) - n p_n(0) = n - n = 0.
    Coefficients s_num{};
    for (int k = 0; k < kMaxOrder; ++k) {
      s_num[k] += q_[k] - n * p_[k];
      s_num[k + 1] += q_[k];
    }
    // n (1 + s)^(n-1) - q_n(s) p_n(s); constant term n - n = 0.
    Coefficients t_num{};
    for (int k = 0; k <= n - 1; ++k) t_num[k] = n * binomial_of(n - 1, k);
    for (int i = 0; i <= kMaxOrder; ++i)
      for (int j = 0; i + j <= kMaxOrder; ++j) t_num[i + j] -= q_[i] * p_[j];
    for (int k = 0; k < kMaxOrder; ++k) {
      s_over_s_[k] = s_num[k + 1];
      t_over_s_[k] = t_num[k + 1];
    }
    for (Polynomial* poly : {&p_, &q_, &s_over_s_, &t_over_s_}) {
      poly->degree = kMaxOrder;
      while (poly->degree > 0 && poly->c[poly->degree] == 0.0) --poly->degree;
    }
  }

  /// @return the order n
  int n() const noexcept { return n_; }
  /// @return 1/n, so that hot paths multiply instead of dividing
  double inverse_n() const noexcept { return inverse_n_; }

  /// @param n a proposed order
  /// @return n if it is a supported order (1..kMaxOrder)
  /// @throws std::invalid_argument otherwise, with a message naming n
  static int check(int n) {
    if (n < 1 || n > kMaxOrder)
      throw std::invalid_argument("Cayley order must be in 1.." + std::to_string(kMaxOrder) + ", got " +
                                  std::to_string(n));
    return n;
  }

  /// The polynomials at s = v.v (a dual number; any value, the polynomials are entire):
  /// @return p_n(s) (Condurache eq. 6, corrected)
  DualNumber p(DualNumber s) const noexcept { return horner(p_, s); }
  /// @return q_n(s) (Condurache eq. 7, corrected)
  DualNumber q(DualNumber s) const noexcept { return horner(q_, s); }
  /// @return [(1 + s) q_n(s) - n p_n(s)] / s, divided exactly (numerator of S's v (x) v term, eq. 10)
  DualNumber s_numerator_over_s(DualNumber s) const noexcept { return horner(s_over_s_, s); }
  /// @return [n (1 + s)^(n-1) - q_n(s) p_n(s)] / s, divided exactly (numerator of T's v (x) v term, eq. 10)
  DualNumber t_numerator_over_s(DualNumber s) const noexcept { return horner(t_over_s_, s); }
  /// @return (1 + s)^n = p_n^2 + s q_n^2 = |(1, v)^n|^2
  DualNumber one_plus_s_to_n(DualNumber s) const noexcept { return pow(DualNumber(1.0) + s, n_); }

  /// For large s, where p_n, q_n and (1 + s)^n overflow although their ratios do not, callers
  /// switch to the polynomials scaled by a power of b = 1/(1+s), evaluated in a = s/(1+s) and b
  /// (docs/math.md §Tangent). Above this s they must.
  static constexpr double kLargeS = 1e16;
  /// The arguments of the scaled polynomials, a = s/(1+s) and b = 1/(1+s), as dual numbers.
  struct ScaledArguments {
    DualNumber a;  ///< s/(1+s)
    DualNumber b;  ///< 1/(1+s)
  };
  /// a's dual part is taken as -b's (a + b = 1 exactly): the product rule on s b adds s.du b and
  /// s b.du, two terms of size s.du/s that cancel to s.du/s^2 and leave their rounding, eps s.du/s,
  /// s times the value (cay_2 of a vector of 7.5e9 came 3.6e-12 off SE(3); tests/fuzz/pose_json).
  /// @param s v.v, s.re >= 0
  /// @return a and b at s
  static ScaledArguments scaled_arguments(DualNumber s) noexcept {
    const DualNumber b = DualNumber(1.0) / (DualNumber(1.0) + s);
    return {DualNumber(s.re * b.re, -b.du), b};
  }
  /// @param a s/(1+s); @param b 1/(1+s)
  /// @return p_n(s) b^floor(n/2)
  /// @pre a and b in [0, 1] (they are s/(1+s) and 1/(1+s) of some s >= 0); the same for the next two
  DualNumber p_scaled(DualNumber a, DualNumber b) const noexcept {
    check_scaled_arguments(a, b);
    return homogeneous(p_, n_ / 2, a, b);
  }
  /// @return q_n(s) b^floor((n-1)/2)
  DualNumber q_scaled(DualNumber a, DualNumber b) const noexcept {
    check_scaled_arguments(a, b);
    return homogeneous(q_, (n_ - 1) / 2, a, b);
  }
  /// @return [n (1+s)^(n-1) - q_n p_n] / s * b^(n-2)   (0 for n = 1)
  DualNumber t_scaled(DualNumber a, DualNumber b) const noexcept {
    check_scaled_arguments(a, b);
    return homogeneous(t_over_s_, n_ - 2, a, b);
  }

 private:
  using Coefficients = std::array<double, kMaxOrder + 1>;  // ascending powers of s
  struct Polynomial {
    Coefficients c{};
    int degree = 0;
    double& operator[](int k) noexcept { return c[k]; }
    double operator[](int k) const noexcept { return c[k]; }
  };

  static void check_scaled_arguments([[maybe_unused]] DualNumber a, [[maybe_unused]] DualNumber b) noexcept {
    [[maybe_unused]] constexpr double slack = detail::kPreconditionTolerance;  // a = s b may round above 1
    DUALPOSE_PRECONDITION(!(a.re < -slack || a.re > 1.0 + slack || b.re < -slack || b.re > 1.0 + slack),
                          "the scaled polynomials take a = s/(1+s) and b = 1/(1+s), both in [0, 1]");
  }
  static double binomial_of(int n, int k) noexcept {
    double c = 1.0;
    for (int j = 1; j <= k; ++j) c = c * (n - j + 1) / j;
    return c;
  }
  /// sum_k c_k a^k b^(m-k) for a polynomial of degree <= m (m < degree only for the zero polynomial).
  static DualNumber homogeneous(const Polynomial& poly, int m, DualNumber a, DualNumber b) noexcept {
    if (m < poly.degree) return DualNumber(0.0);
    DualNumber acc = poly.c[poly.degree], b_power = 1.0;
    for (int k = poly.degree - 1; k >= 0; --k) {
      b_power *= b;
      acc = acc * a + poly.c[k] * b_power;
    }
    for (int k = poly.degree; k < m; ++k) acc *= b;
    return acc;
  }
  static DualNumber horner(const Polynomial& poly, DualNumber s) noexcept {
    DualNumber acc = poly.c[poly.degree];
    for (int k = poly.degree - 1; k >= 0; --k) acc = acc * s + poly.c[k];
    return acc;
  }

  int n_;
  double inverse_n_;
  Polynomial p_, q_, s_over_s_, t_over_s_;
};

namespace detail {
template <std::size_t... I>
std::array<CayleyOrder, sizeof...(I)> make_cayley_orders(std::index_sequence<I...>) {
  return {CayleyOrder(static_cast<int>(I) + 1)...};
}
}  // namespace detail

/// The shared, immutable CayleyOrder of order n, built once (thread-safe) on first use, so that
/// per-body integrator state holds no polynomial tables.
/// @param n the order, 1..CayleyOrder::kMaxOrder
/// @return the one CayleyOrder(n) of the process (lives until exit)
/// @throws std::invalid_argument for a bad n
inline const CayleyOrder& cayley_order(int n) {
  static const std::array<CayleyOrder, CayleyOrder::kMaxOrder> table =
      detail::make_cayley_orders(std::make_index_sequence<CayleyOrder::kMaxOrder>{});
  return table[CayleyOrder::check(n) - 1];
}

}  // namespace dualpose
