#pragma once
/// @file bench/sweep.hpp
/// The configuration sweep of the integrator benchmark and the accuracy-versus-cost study.

#include "dualpose/integrator.hpp"

namespace dualpose::bench {

/// f(config) for every method x hold x order n = 1..6, the rest of the configuration at its
/// defaults.
template <class F>
void for_each_method_hold_order(F&& f) {
  for (Method method : enum_values<Method>())
    for (Hold hold : {Hold::Forward, Hold::Backward, Hold::Linear, Hold::Cubic})
      for (int n = 1; n <= 6; ++n) {
        IntegratorConfig config;
        config.method = method;
        config.hold = hold;
        config.order = n;
        f(config);
      }
}

}  // namespace dualpose::bench
