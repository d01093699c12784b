#pragma once
/// @file twist_hold.hpp
/// The continuous twist between two samples of one body (docs/protocol.md §Integration, `--hold`;
/// docs/math.md §Holds).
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
#include "dualpose/detail/precondition.hpp"
#include "dualpose/dual_vector.hpp"
#include "dualpose/enum_names.hpp"

namespace dualpose {

/// The twist between two samples (docs/protocol.md §Integration).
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
  std::array<DualVector, 4> c{};  ///< c0..c3 (rad/s, m/s); c[k] for k > degree unused
  int degree = 0;                 ///< 0 (forward, backward, a lone sample), 1 (linear) or 3 (cubic)
  double span = 0.0;              ///< seconds (0 for a lone sample's constant hold)

  /// @param sigma the fraction of the interval (0 at its start, 1 at its end); the polynomial is
  ///   defined for any sigma, and the cubic's passes through the older samples at negative sigma
  /// @return the held twist there
  DUALPOSE_HOT_INLINE DualVector at_fraction(double sigma) const noexcept {
    DualVector w = c[degree];
    for (int k = degree - 1; k >= 0; --k) w = sigma * w + c[k];
    return w;
  }
  /// @param tau seconds from the interval's start (any value, see at_fraction)
  /// @return the held twist there (the constant twist of a lone sample for any tau)
  DualVector at(double tau) const noexcept { return degree == 0 ? c[0] : at_fraction(tau / span); }
};

namespace detail {
/// The interpolating cubic through four samples at tau[0..3] (tau[2] = 0, tau[3] = span), in
/// powers of sigma = tau/span: Newton divided differences, then expanded. Kept apart: the other
/// holds are a few operations, inlined into the step.
/// @pre tau strictly increasing
inline HeldTwist cubic_through(const double* tau, const DualVector* const* twist) noexcept {
  DUALPOSE_PRECONDITION(tau[0] < tau[1] && tau[1] < tau[2] && tau[2] < tau[3], "the cubic's samples are in time order");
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

/// The hold over [t_i, t_i + h] from the newest samples of one body, oldest first.
/// @param hold which hold (docs/protocol.md §Integration)
/// @param tau `tau[j]` is sample j's time relative to t_i, s: tau[count-2] = 0 and tau[count-1] = h
/// @param twist `*twist[j]` is sample j's twist (rad/s, m/s, one frame for all)
/// @param count how many samples, 1..4 (the cubic uses four, the others the last two); with
///   count == 1 (a lone sample) the hold is that sample's twist
/// @return the held twist as a polynomial in the interval fraction
/// @pre 1 <= count <= 4; for count >= 2, tau[count-2] == 0 < tau[count-1]
DUALPOSE_HOT_INLINE HeldTwist hold_twist(Hold hold, const double* tau, const DualVector* const* twist,
                                         int count) noexcept {
  DUALPOSE_PRECONDITION(count >= 1 && count <= 4, "a hold is made of 1 to 4 samples");
  DUALPOSE_PRECONDITION(count == 1 || (tau[count - 2] == 0.0 && tau[count - 1] > 0.0),
                        "the newest interval starts at tau = 0 and has a positive length");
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

/// The same for samples held contiguously, `twist[j]` sample j's twist (same preconditions).
inline HeldTwist hold_twist(Hold hold, const double* tau, const DualVector* twist, int count) noexcept {
  const DualVector* samples[4] = {};
  for (int j = 0; j < count && j < 4; ++j) samples[j] = &twist[j];
  return hold_twist(hold, tau, samples, count);
}

}  // namespace dualpose
