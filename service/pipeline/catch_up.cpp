#include "pipeline/catch_up.hpp"

#include <algorithm>
#include <stdexcept>

namespace dualpose::service {

CatchUp::CatchUp(Pipeline& pipeline, std::vector<PoseSink*> sinks) : pipeline_(pipeline), sinks_(std::move(sinks)) {
  if (sinks_.size() > kMaxSinks) throw std::invalid_argument("catch-up: more sinks than kMaxSinks");
}

CatchUp::Clock::time_point CatchUp::next_tick() const noexcept {
  const bool due = everyone_.load(std::memory_order_relaxed) ||
                   std::any_of(sinks_.begin(), sinks_.end(), [](const PoseSink* s) { return s->wants_catch_up(); });
  return due ? Clock::now() : Clock::time_point::max();
}

void CatchUp::tick(Clock::time_point) noexcept {
  if (!pipeline_.publishing()) {
    // A standby's sinks get nothing now (their wishes are let go); its take-over catches every sink up.
    for (PoseSink* s : sinks_)
      if (s->wants_catch_up()) s->begin_catch_up(PoseSink::CatchUpFor::NewReaders);
    return;
  }
  const bool everyone = everyone_.exchange(false, std::memory_order_relaxed);
  PoseSink* chosen[kMaxSinks];
  std::size_t n = 0;
  for (PoseSink* s : sinks_)
    if (everyone || s->wants_catch_up()) chosen[n++] = s;
  if (n == 0) return;
  const auto why = everyone ? PoseSink::CatchUpFor::TakeOver : PoseSink::CatchUpFor::NewReaders;
  for (std::size_t i = 0; i < n; ++i) chosen[i]->begin_catch_up(why);
  runs_.fetch_add(1, std::memory_order_relaxed);
  Pipeline::Chunk c;
  do {
    c = pipeline_.catch_up_chunk(c.next, kBodiesPerChunk, std::span<PoseSink* const>(chosen, n));
    // Batched writes left unsent would throttle a writer, under the lock, on acknowledgements of
    // data it has not sent.
    for (std::size_t i = 0; i < n; ++i) chosen[i]->flush();
  } while (c.next != 0);
  pipeline_.end_of_writes(steady_ns());
}

void CatchUp::add_counters(Counters& counters) const { counters.add("catch_ups", runs_); }

}  // namespace dualpose::service
