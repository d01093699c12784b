#include "dds_transport/write_coalescer.hpp"

#include <sys/prctl.h>

namespace dualpose::service {

WriteCoalescer::WriteCoalescer(std::chrono::nanoseconds window, std::function<void()> flush)
    : window_ns_(window.count() > 0 ? window.count() : 0), flush_(std::move(flush)) {
  if (coalescing()) thread_ = std::thread([this] { run(); });
}

WriteCoalescer::~WriteCoalescer() {
  if (thread_.joinable()) {
    {
      std::lock_guard lock(mutex_);
      stop_.store(true);
    }
    wake_.notify_one();
    thread_.join();
  }
  flush_();
}

void WriteCoalescer::end_of_writes(std::int64_t now_ns) noexcept {
  const std::int64_t previous = last_end_ns_.exchange(now_ns);
  if (!coalescing() || now_ns - previous > window_ns_) {
    flush_();  // also sends anything still pending from a burst before
    immediate_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  // Sequentially consistent, paired with run(): either the flusher sees pending_ before it
  // disarms, or this sees armed_ cleared and wakes it. No deferred write is ever stranded.
  pending_.store(true);
  if (!armed_.exchange(true)) {
    std::lock_guard lock(mutex_);
    wake_.notify_one();
  }
}

void WriteCoalescer::run() noexcept {
  // Sleep to the window, not to the kernel's default 50 us timer slack.
  ::prctl(PR_SET_TIMERSLACK, 1000UL, 0UL, 0UL, 0UL);
  const std::chrono::nanoseconds window(window_ns_);
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return armed_.load() || stop_.load(); });
    if (stop_.load()) return;
    lock.unlock();
    for (;;) {
      std::this_thread::sleep_for(window);
      if (stop_.load()) break;  // the destructor flushes what is left
      if (pending_.exchange(false)) {
        flush_();
        deferred_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      // A window without writes: the burst is over. Disarm, then look once more: a write
      // deferred in between either is seen here or found armed_ false and notified.
      armed_.store(false);
      if (!pending_.load() || armed_.exchange(true)) break;
    }
    lock.lock();
  }
}

}  // namespace dualpose::service
