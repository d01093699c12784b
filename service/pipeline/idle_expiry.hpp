#pragma once
// service.body_idle_s: a sweep on the main loop forgets the bodies idle that long (Leave::Gone:
// every sink lets them go, DDS subscribers see them disposed), the registry a chunk at a time.
// Woken every min(idle / 4, 1 s), so that a body goes at most a quarter late (or 1 s) after its
// last accepted twist.
#include "pipeline/periodic.hpp"
#include "pipeline/pipeline.hpp"

#include <spdlog/logger.h>

#include <cstdint>
#include <memory>

namespace dualpose::service {

class IdleExpiry final : public Periodic {
 public:
  /// `idle_ns` 0: never. `log_interval_ns`: at most one summary line per interval.
  IdleExpiry(Pipeline& pipeline, std::int64_t idle_ns, std::int64_t log_interval_ns,
             std::shared_ptr<spdlog::logger> log);
  void tick(Clock::time_point now) noexcept override;
  Clock::time_point next_tick() const noexcept override { return next_; }

 private:
  Pipeline& pipeline_;
  std::int64_t idle_ns_;
  Clock::duration period_;
  std::int64_t log_interval_ns_;
  std::shared_ptr<spdlog::logger> log_;
  Clock::time_point next_;
  std::int64_t next_log_ns_ = 0;
  std::size_t unlogged_ = 0;
};

}  // namespace dualpose::service
