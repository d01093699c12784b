#pragma once
// The service's own clock: arrival times, latency, idle expiry and rate limits run on the steady
// clock, never on the wire's stamp clock (which is the publishers').
#include <chrono>
#include <cstdint>

namespace dualpose::service {

/// Nanoseconds on the steady clock.
inline std::int64_t steady_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace dualpose::service
