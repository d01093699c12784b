// WriteCoalescer without a network: a "flush" that records what it sent. What must hold: sparse
// bursts go out at once; dense ones are sent by the flusher within about a window; nothing
// written is ever left unsent, also with two writing threads; the destructor sends the rest.
#include "dds_transport/write_coalescer.hpp"

#include "pipeline/pipeline.hpp"  // steady_ns

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

using namespace dualpose::service;
using namespace std::chrono_literals;

namespace {

/// Stands for the batched writers: `written` counts writes, a flush "sends" all of them.
struct FakeWriters {
  std::atomic<std::uint64_t> written{0};
  std::atomic<std::uint64_t> sent{0};
  std::atomic<std::uint64_t> flushes{0};
  std::atomic<std::int64_t> last_flush_ns{0};
  void write() { written.fetch_add(1); }
  void flush() {
    sent.store(written.load());
    flushes.fetch_add(1);
    last_flush_ns.store(steady_ns());
  }
};

/// Waits until everything written was sent, at most `timeout`; true if it was.
bool all_sent_within(const FakeWriters& w, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (w.sent.load() != w.written.load())
    if (std::chrono::steady_clock::now() > deadline)
      return false;
    else
      std::this_thread::sleep_for(50us);
  return true;
}

TEST(WriteCoalescer, ZeroWindowFlushesEveryBurstAtOnce) {
  FakeWriters w;
  WriteCoalescer c(0ns, [&] { w.flush(); });
  EXPECT_FALSE(c.coalescing());
  for (int k = 0; k < 1000; ++k) {
    w.write();
    c.end_of_writes(steady_ns());
    ASSERT_EQ(w.sent.load(), w.written.load()) << "burst " << k;
  }
  EXPECT_EQ(c.immediate_flushes(), 1000u);
  EXPECT_EQ(c.deferred_flushes(), 0u);
}

TEST(WriteCoalescer, SparseBurstsGoOutAtOnce) {
  FakeWriters w;
  WriteCoalescer c(100us, [&] { w.flush(); });
  // Stamps 1 ms apart (a 1 kHz stream): each burst is flushed by end_of_writes itself.
  std::int64_t now = steady_ns();
  for (int k = 0; k < 200; ++k) {
    now += 1'000'000;
    w.write();
    c.end_of_writes(now);
    ASSERT_EQ(w.sent.load(), w.written.load()) << "burst " << k;
  }
  EXPECT_EQ(c.immediate_flushes(), 200u);
  EXPECT_EQ(c.deferred_flushes(), 0u);
}

TEST(WriteCoalescer, DenseBurstsAreSentByTheFlusherWithinAboutAWindow) {
  FakeWriters w;
  const auto window = 200us;
  WriteCoalescer c(window, [&] { w.flush(); });
  // 20 000 bursts 5 us apart on the steady clock's own time (about 0.1 s).
  std::int64_t worst_wait_ns = 0;
  for (int k = 0; k < 20000; ++k) {
    w.write();
    c.end_of_writes(steady_ns());
    // A write waits for the next flush; measure how old the oldest unsent write gets.
    const std::int64_t since_flush = steady_ns() - w.last_flush_ns.load();
    if (w.sent.load() != w.written.load()) worst_wait_ns = std::max(worst_wait_ns, since_flush);
    const auto until = std::chrono::steady_clock::now() + 5us;
    while (std::chrono::steady_clock::now() < until) {
    }
  }
  EXPECT_TRUE(all_sent_within(w, 100ms)) << w.written.load() - w.sent.load() << " writes never sent";
  EXPECT_GT(c.deferred_flushes(), 0u);
  // Far fewer flushes than bursts: one per window, about 0.1 s / 200 us = 500, not 20 000.
  EXPECT_LT(w.flushes.load(), 5000u);
  // Bounded wait: one window plus the sleep's overshoot and scheduling; generous for a loaded CI
  // machine, but far below what an unflushed burst would wait (forever).
  EXPECT_LT(worst_wait_ns, 50'000'000) << "a write waited " << worst_wait_ns * 1e-6 << " ms";
}

TEST(WriteCoalescer, TheEndOfABurstIsSentWithoutAnotherWrite) {
  FakeWriters w;
  WriteCoalescer c(500us, [&] { w.flush(); });
  for (int round = 0; round < 50; ++round) {
    // Two bursts back to back: the second is deferred, then nothing more arrives.
    w.write();
    c.end_of_writes(steady_ns());
    w.write();
    c.end_of_writes(steady_ns());
    ASSERT_TRUE(all_sent_within(w, 100ms)) << "round " << round;
    std::this_thread::sleep_for(2ms);  // the flusher goes idle again
  }
  EXPECT_GT(c.deferred_flushes(), 0u);
}

TEST(WriteCoalescer, TwoWritingThreadsNeverStrandAWrite) {
  FakeWriters w;
  WriteCoalescer c(50us, [&] { w.flush(); });
  auto writer = [&](unsigned seed) {
    std::uint64_t x = seed;
    for (int k = 0; k < 20000; ++k) {
      w.write();
      c.end_of_writes(steady_ns());
      x = x * 6364136223846793005ULL + 1442695040888963407ULL;
      if ((x >> 60) == 0)
        std::this_thread::sleep_for(std::chrono::microseconds(x >> 54 & 255));  // an idle gap now and then
    }
  };
  std::thread a(writer, 1u), b(writer, 2u);
  a.join();
  b.join();
  EXPECT_TRUE(all_sent_within(w, 200ms)) << w.written.load() - w.sent.load() << " writes never sent";
}

TEST(WriteCoalescer, DestructorSendsWhatIsPending) {
  FakeWriters w;
  {
    WriteCoalescer c(100ms, [&] { w.flush(); });  // a window far longer than the test
    w.write();
    c.end_of_writes(steady_ns());
    w.write();
    c.end_of_writes(steady_ns());  // deferred: the flusher would send it only 100 ms from now
  }
  EXPECT_EQ(w.sent.load(), w.written.load());
}

}  // namespace
