#pragma once
/// @file twist_hold.hpp
/// The continuous twist between two samples of one body (CONTRACT section 3, `--hold`).
///
/// Over the newest interval [t_i, t_i+1] the held twist is a polynomial of degree <= 3 in the
/// local time tau = t - t_i (seconds):
///   forward:  w_i on [t_i, t_i+1)                    backward: w_i+1 on (t_i, t_i+1]
///   linear:   w_i + tau/h (w_i+1 - w_i)              cubic:    the interpolating cubic through
///             (the contract's default)                         the last four samples (causal: the
///                                                              newest sample ends the interval);
///                                                              linear until four samples exist.
/// Twists are dual vectors w + eps v (rad/s, m/s) in whatever frame the samples use.

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "dualpose/dual_vector.hpp"

namespace dualpose {

enum class Hold : std::uint8_t { Forward, Backward, Linear, Cubic };

inline const char* to_string(Hold h) noexcept {
  switch (h) {
    case Hold::Forward: return "forward";
    case Hold::Backward: return "backward";
    case Hold::Linear: return "linear";
    case Hold::Cubic: return "cubic";
  }
  return "?";
}

inline std::optional<Hold> parse_hold(std::string_view name) noexcept {
  for (Hold h : {Hold::Forward, Hold::Backward, Hold::Linear, Hold::Cubic})
    if (name == to_string(h)) return h;
  return std::nullopt;
}

/// The held twist on one interval: w(tau) = c0 + c1 tau + c2 tau^2 + c3 tau^3.
struct HeldTwist {
  std::array<DualVector, 4> c{};
  int degree = 0;

  DualVector at(double tau) const noexcept {
    DualVector w = c[degree];
    for (int k = degree - 1; k >= 0; --k) w = tau * w + c[k];
    return w;
  }
};

/// The hold over [t_i, t_i + h] from the newest `count` samples (1 <= count <= 4), oldest first:
/// `tau[j]` is sample j's time relative to t_i (so tau[count-2] = 0 and tau[count-1] = h), and
/// `twist[j]` its twist. With count == 1 (a lone sample) the hold is that sample's twist.
inline HeldTwist hold_twist(Hold hold, const double* tau, const DualVector* twist, int count) noexcept {
  HeldTwist out;
  if (count == 1) {
    out.c[0] = twist[0];
    return out;
  }
  const int last = count - 1;
  const DualVector& w0 = twist[last - 1];
  const DualVector& w1 = twist[last];
  if (hold == Hold::Forward) {
    out.c[0] = w0;
  } else if (hold == Hold::Backward) {
    out.c[0] = w1;
  } else if (hold == Hold::Linear || count < 4) {
    out.c[0] = w0;
    out.c[1] = (1.0 / tau[last]) * (w1 - w0);
    out.degree = 1;
  } else {
    // Newton divided differences of the four samples, then expanded into powers of tau.
    std::array<DualVector, 4> f{twist[0], twist[1], twist[2], twist[3]};
    for (int level = 1; level < 4; ++level)
      for (int j = 3; j >= level; --j) f[j] = (1.0 / (tau[j] - tau[j - level])) * (f[j] - f[j - 1]);
    std::array<DualVector, 4> poly{};  // coefficients, ascending
    poly[0] = f[3];
    for (int k = 2; k >= 0; --k) {
      // poly <- poly * (tau - tau_k) + f_k
      for (int j = 3; j >= 1; --j) poly[j] = poly[j - 1] - tau[k] * poly[j];
      poly[0] = f[k] - tau[k] * poly[0];
    }
    out.c = poly;
    out.degree = 3;
  }
  return out;
}

}  // namespace dualpose
