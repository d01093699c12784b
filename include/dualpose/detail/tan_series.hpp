#pragma once
/// @file detail/tan_series.hpp
/// tan(z)/z as a power series in u = z^2, with its derivative in u, for small z:
///   tan(z)/z = T(u) = sum_k a_k u^k,  a_k = 2^(2k+2) (2^(2k+2) - 1) |B_(2k+2)| / (2k+2)!
/// (B the Bernoulli numbers: 1, 1/3, 2/15, 17/315, ...). Used where a step's rotation is small,
/// which at stream rates is every step: no sqrt, no division and no libm call, and no cancellation
/// as z -> 0 (the closed form divides tan z by z).

#include "dualpose/detail/inline.hpp"
#include "dualpose/detail/precondition.hpp"

namespace dualpose::detail {

/// The series is used for u <= kTanSeriesMaxU (|z| <= 1/8). There a_9 u^9 < 1.4e-20 and the
/// derivative's first omitted term 9 a_9 u^8 < 8e-18 of T'(0) = 1/3: both below half an ulp.
inline constexpr double kTanSeriesMaxU = 1.0 / 64.0;

/// tan(z)/z and its derivative, as functions of u = z^2.
struct TanOverZ {
  double value;       ///< T(u) = tan(z)/z
  double derivative;  ///< T'(u) = d/du [tan(z)/z]
};

/// Below this u (|z| < 2^-10, i.e. a step under 2^-9 n rad: every step of a stream at 1 kHz or
/// faster below ~2n rad/s) the first three terms suffice: a_3 u^3 < 5e-20 and 4 a_4 u^3 < 8e-20.
inline constexpr double kTanShortSeriesMaxU = 0x1p-20;

/// T(u) and T'(u): three terms below kTanShortSeriesMaxU, else a_0..a_8 by Estrin's scheme (pairs
/// combined with u^2, u^4, u^8) rather than Horner's rule, so that the dependency chain is four
/// multiply-adds long instead of eight: the step waits on it.
/// @param u z^2
/// @return T(u) = tan(z)/z and T'(u), to half an ulp
/// @pre 0 <= u <= kTanSeriesMaxU
DUALPOSE_HOT_INLINE TanOverZ tan_over_z_series(double u) noexcept {
  DUALPOSE_PRECONDITION(!(u < 0.0 || u > kTanSeriesMaxU), "the series of tan(z)/z holds for 0 <= z^2 <= 1/64");
  constexpr double a0 = 1.0, a1 = 1.0 / 3.0, a2 = 2.0 / 15.0, a3 = 17.0 / 315.0, a4 = 62.0 / 2835.0,
                   a5 = 1382.0 / 155925.0, a6 = 21844.0 / 6081075.0, a7 = 929569.0 / 638512875.0,
                   a8 = 6404582.0 / 10854718875.0;
  const double u2 = u * u;
  if (u < kTanShortSeriesMaxU) return {(a0 + a1 * u) + a2 * u2, (a1 + 2.0 * a2 * u) + 3.0 * a3 * u2};
  const double u4 = u2 * u2, u8 = u4 * u4;
  const double value = ((a0 + a1 * u) + (a2 + a3 * u) * u2) + ((a4 + a5 * u) + (a6 + a7 * u) * u2) * u4 + a8 * u8;
  // T'(u) = sum_k k a_k u^(k-1), k = 1..8.
  const double derivative = ((a1 + 2.0 * a2 * u) + (3.0 * a3 + 4.0 * a4 * u) * u2) +
                            ((5.0 * a5 + 6.0 * a6 * u) + (7.0 * a7 + 8.0 * a8 * u) * u2) * u4;
  return {value, derivative};
}

}  // namespace dualpose::detail
