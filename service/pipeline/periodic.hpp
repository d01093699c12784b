#pragma once
// A part of the service with work of its own on the main loop (status, catch-up, idle expiry,
// checkpoints, shards): the loop calls tick() and sleeps until the earliest next_tick() or a wakeup.
#include <chrono>

namespace dualpose::service {

class Periodic {
 public:
  using Clock = std::chrono::steady_clock;
  virtual ~Periodic() = default;
  /// The part's due work at `now`; never throws (failures are counted and logged).
  virtual void tick(Clock::time_point now) noexcept = 0;
  /// When tick() has work next (Clock::time_point::max(): only when woken).
  virtual Clock::time_point next_tick() const noexcept = 0;
};

}  // namespace dualpose::service
