#pragma once
// One catch-up for every late reader: a DDS reader that matched a pose writer, a Foxglove client
// that subscribed, the subscribers of an instance that has just taken over. A sink says it wants
// one (PoseSink::wants_catch_up(), and wakes the main loop); a take-over asks for every sink
// (request_all()); tick(), on the main loop, hands every body's latest pose to those sinks, a chunk
// of bodies per hold of the pipeline's lock, under the same gate as every other publication
// (Pipeline::catch_up_chunk: a standby publishes nothing, whenever a reader comes).
#include "pipeline/periodic.hpp"
#include "pipeline/pipeline.hpp"
#include "pipeline/pose_sink.hpp"

#include <atomic>
#include <cstdint>
#include <vector>

namespace dualpose::service {

class CatchUp final : public Periodic {
 public:
  /// `sinks`: the pipeline's (at most kMaxSinks).
  CatchUp(Pipeline& pipeline, std::vector<PoseSink*> sinks);

  static constexpr std::size_t kMaxSinks = 16;
  /// Every sink gets a catch-up (CatchUpFor::TakeOver) at the next tick (the caller wakes the loop).
  void request_all() noexcept { everyone_.store(true, std::memory_order_relaxed); }

  void tick(Clock::time_point now) noexcept override;
  Clock::time_point next_tick() const noexcept override;
  void add_counters(Counters& counters) const;

 private:
  Pipeline& pipeline_;
  std::vector<PoseSink*> sinks_;
  std::atomic<bool> everyone_{false};
  std::atomic<std::uint64_t> runs_{0};
};

}  // namespace dualpose::service
