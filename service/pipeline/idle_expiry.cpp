#include "pipeline/idle_expiry.hpp"

#include <algorithm>

namespace dualpose::service {

IdleExpiry::IdleExpiry(Pipeline& pipeline, std::int64_t idle_ns, std::int64_t log_interval_ns,
                       std::shared_ptr<spdlog::logger> log)
    : pipeline_(pipeline),
      idle_ns_(idle_ns),
      period_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::nanoseconds(std::min<std::int64_t>(idle_ns / 4, 1'000'000'000)))),
      log_interval_ns_(log_interval_ns),
      log_(std::move(log)),
      next_(idle_ns > 0 ? Clock::now() + period_ : Clock::time_point::max()) {}

void IdleExpiry::tick(Clock::time_point now) noexcept {
  if (now < next_) return;
  next_ = now + period_;
  const std::int64_t t = steady_ns();
  const std::int64_t idle_before = t - idle_ns_;
  std::size_t expired = 0;
  Pipeline::Chunk c;
  do {
    c = pipeline_.forget_chunk(c.next, kBodiesPerChunk, Leave::Gone,
                               [idle_before](const BodyEntry& b) { return b.last_active_ns < idle_before; });
    expired += c.visited;
    // The disposes, batched when pose writes are coalesced: unsent, they would throttle the
    // writer under the pipeline's lock in the next chunk.
    if (c.visited != 0) pipeline_.flush();
  } while (c.next != 0);
  if (expired == 0) return;
  unlogged_ += expired;
  if (t < next_log_ns_) return;
  next_log_ns_ = t + log_interval_ns_;
  try {
    log_->info("idle expiry: {} bodies idle longer than {} s forgotten since the last report ({} in all, {} left)",
               unlogged_, static_cast<double>(idle_ns_) * 1e-9,
               pipeline_.stats().bodies_expired.load(std::memory_order_relaxed), pipeline_.bodies());
  } catch (...) {
  }
  unlogged_ = 0;
}

}  // namespace dualpose::service
