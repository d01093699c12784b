#pragma once
// When the pose writes go out. Each write is one packet and one sendmsg on the service's receive
// thread, and one recvmsg for every subscriber: at tens of thousands of twists a second that is
// most of the machine. The writers batch (Cyclone's write batching), and this decides the flush:
//   - a burst of writes (one listener call) that ends more than `window` after the previous one
//     is flushed at once, on the calling thread: at stream rates below 1/window (1 kHz and far
//     beyond, for the default window) every pose leaves exactly as without batching;
//   - closer bursts are left to a flusher thread that sends everything pending once per window,
//     so under load a packet carries the poses of a whole window and a pose waits at most one
//     window (plus the sleep's overshoot).
// A window of zero turns coalescing off: every burst is flushed at once.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>

namespace dualpose::service {

class WriteCoalescer {
 public:
  /// `flush` sends everything written so far; it is called on the writing threads and on the
  /// flusher thread, so it must be thread-safe (dds_write_flush locks the writer), and must not
  /// throw. Starts the flusher thread when `window` is positive.
  WriteCoalescer(std::chrono::nanoseconds window, std::function<void()> flush);
  /// Stops the flusher and flushes whatever is still pending.
  ~WriteCoalescer();
  WriteCoalescer(const WriteCoalescer&) = delete;
  WriteCoalescer& operator=(const WriteCoalescer&) = delete;

  /// A burst of writes ended at `now_ns` (steady clock). Never blocks beyond the flush itself.
  void end_of_writes(std::int64_t now_ns) noexcept;

  bool coalescing() const noexcept { return window_ns_ > 0; }
  std::uint64_t immediate_flushes() const noexcept { return immediate_.load(std::memory_order_relaxed); }
  std::uint64_t deferred_flushes() const noexcept { return deferred_.load(std::memory_order_relaxed); }

 private:
  void run() noexcept;

  const std::int64_t window_ns_;
  const std::function<void()> flush_;
  std::atomic<std::int64_t> last_end_ns_{INT64_MIN / 2};
  std::atomic<bool> pending_{false};  // writes left for the flusher
  std::atomic<bool> armed_{false};    // the flusher is in its per-window loop (or about to be)
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> immediate_{0}, deferred_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread thread_;
};

}  // namespace dualpose::service
