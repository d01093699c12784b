#pragma once
/// @file twist_hold.hpp
/// The continuous twist between two samples of one body (CONTRACT section 3, `--hold`).
///
/// Over the newest interval [t_i, t_i+1] the held twist is a polynomial of degree <= 3 in the
/// local time tau = t - t_i (seconds), h = t_i+1 - t_i:
///   forward:  w_i on [t_i, t_i+1)                    backward: w_i+1 on (t_i, t_i+1]
///   linear:   w_i + tau/h (w_i+1 - w_i)              cubic:    the interpolating cubic through
///             (the contract's default)                         the last four samples (causal: the
///                                                              newest sample ends the interval);
///                                                              linear until four samples exist.
/// Twists are dual vectors w + eps v (rad/s, m/s) in whatever frame the samples use.

#include <algorithm>
#include <array>
#include <cstdint>

#include "dualpose/detail/inline.hpp"
#include "dualpose/dual_vector.hpp"
#include "dualpose/enum_names.hpp"

namespace dualpose {

enum class Hold : std::uint8_t { Forward, Backward, Linear, Cubic };
template <>
struct EnumTable<Hold> {
  static constexpr std::array<EnumEntry<Hold>, 4> entries{{
      {Hold::Forward, "forward", "the older sample's twist over the interval"},
      {Hold::Backward, "backward", "the newer sample's twist over the interval"},
      {Hold::Linear, "linear", "linear between the two samples"},
      {Hold::Cubic, "cubic", "the cubic through the last four samples (linear until four exist)"},
  }};
};
inline const char* to_string(Hold h) noexcept { return enum_name(h); }

/// The held twist on one interval of `span` seconds, as a polynomial in the interval fraction
/// sigma = tau / span in [0, 1]: w = c0 + c1 sigma + c2 sigma^2 + c3 sigma^3. In that form the
/// linear hold is c1 = w_i+1 - w_i, with no division, and the integrator, which steps in fractions
/// of the interval, evaluates it without dividing by the span either.
struct HeldTwist {
  std::array<DualVector, 4> c{};
  int degree = 0;
  double span = 0.0;  ///< seconds (0 for a lone sample's constant hold)

  /// The twist at fraction sigma of the interval.
  DUALPOSE_HOT_INLINE DualVector at_fraction(double sigma) const noexcept {
    DualVector w = c[degree];
    for (int k = degree - 1; k >= 0; --k) w = sigma * w + c[k];
    return w;
  }
  /// The twist at tau seconds into the interval.
  DualVector at(double tau) const noexcept { return degree == 0 ? c[0] : at_fraction(tau / span); }
};

namespace detail {
/// The interpolating cubic through four samples at tau[0..3] (tau[2] = 0, tau[3] = span), in
/// powers of sigma = tau/span: Newton divided differences, then expanded. Kept apart: the other
/// holds are a few operations, inlined into the step.
inline HeldTwist cubic_through(const double* tau, const DualVector* const* twist) noexcept {
  const double span = tau[3];
  const double sigma[4] = {tau[0] / span, tau[1] / span, 0.0, 1.0};
  std::array<DualVector, 4> f{*twist[0], *twist[1], *twist[2], *twist[3]};
  for (int level = 1; level < 4; ++level)
    for (int j = 3; j >= level; --j) f[j] = (1.0 / (sigma[j] - sigma[j - level])) * (f[j] - f[j - 1]);
  HeldTwist out;
  out.c[0] = f[3];
  for (int k = 2; k >= 0; --k) {
    // c <- c * (sigma - sigma_k) + f_k
    for (int j = 3; j >= 1; --j) out.c[j] = out.c[j - 1] - sigma[k] * out.c[j];
    out.c[0] = f[k] - sigma[k] * out.c[0];
  }
  out.degree = 3;
  out.span = span;
  return out;
}
}  // namespace detail

/// The hold over [t_i, t_i + h] from the newest `count` samples (1 <= count <= 4), oldest first:
/// `tau[j]` is sample j's time relative to t_i (so tau[count-2] = 0 and tau[count-1] = h), and
/// `*twist[j]` its twist. With count == 1 (a lone sample) the hold is that sample's twist.
DUALPOSE_HOT_INLINE HeldTwist hold_twist(Hold hold, const double* tau, const DualVector* const* twist,
                                         int count) noexcept {
  HeldTwist out;
  if (count == 1) {
    out.c[0] = *twist[0];
    return out;
  }
  const int last = count - 1;
  const DualVector& w0 = *twist[last - 1];
  const DualVector& w1 = *twist[last];
  out.span = tau[last];
  if (hold == Hold::Forward) {
    out.c[0] = w0;
  } else if (hold == Hold::Backward) {
    out.c[0] = w1;
  } else if (hold == Hold::Linear || count < 4) {
    out.c[0] = w0;
    out.c[1] = w1 - w0;
    out.degree = 1;
  } else {
    out = detail::cubic_through(tau, twist);
  }
  return out;
}

/// The same for samples held contiguously, `twist[j]` sample j's twist.
inline HeldTwist hold_twist(Hold hold, const double* tau, const DualVector* twist, int count) noexcept {
  const DualVector* samples[4] = {};
  for (int j = 0; j < count && j < 4; ++j) samples[j] = &twist[j];
  return hold_twist(hold, tau, samples, count);
}

}  // namespace dualpose
