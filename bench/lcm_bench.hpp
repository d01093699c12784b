#pragma once
// The pieces of the LCM benchmarks (bench/lcm_raw.cpp, bench/lcm_bridge.cpp): a receiver that
// dispatches on its own thread and records one-way latency per seq from the message's stamp_ns
// (the steady clock, which every process on the host shares), a twist sender, percentiles.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "lcm/subscriber.hpp"

namespace dualpose::bench {

namespace dl = dualpose::lcm;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

inline std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

/// The options both LCM benchmarks take.
struct RunOptions {
  std::string url{wire::kDefaultLcmUrl};
  int count = 10000;  // timed samples of the latency run (after `warmup`)
  int warmup = 500;
  double rate_hz = 1000;  // the stream rate the service is designed for (docs/design.md)
  int burst = 50000;      // messages of the throughput run, sent back to back
};

/// Parses `--flag value` pairs into `o`: the RunOptions flags here, any other through
/// `extra(flag, value)`, which returns false for a flag it does not know either.
template <class Extra>
void parse_options(int argc, char** argv, RunOptions& o, Extra&& extra) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (i + 1 >= argc) throw std::invalid_argument(std::string(a) + " needs a value");
    const std::string v = argv[++i];
    if (a == "--url")
      o.url = v;
    else if (a == "--count")
      o.count = std::stoi(v);
    else if (a == "--warmup")
      o.warmup = std::stoi(v);
    else if (a == "--rate")
      o.rate_hz = std::stod(v);
    else if (a == "--burst")
      o.burst = std::stoi(v);
    else if (!extra(a, v))
      throw std::invalid_argument("unknown option " + std::string(a));
  }
  if (o.count < 1 || o.warmup < 0 || o.rate_hz <= 0 || o.burst < 1) throw std::invalid_argument("bad option value");
}

/// One receiving lcm_t on `channel`, dispatching on its own thread; records now - stamp_ns per seq
/// in [0, n).
template <class Msg>
class Receiver {
 public:
  Receiver(const std::string& url, const std::string& channel, std::size_t n)
      : lcm_(url),
        latency_ns_(n, -1),
        sub_(
            lcm_, channel,
            [this](const Msg& m, std::int64_t) {
              const std::int64_t t = now_ns();
              if (m.seq >= 0 && static_cast<std::size_t>(m.seq) < latency_ns_.size())
                latency_ns_[static_cast<std::size_t>(m.seq)] = t - m.stamp_ns;
              last_ns_.store(t, std::memory_order_relaxed);
              received_.fetch_add(1, std::memory_order_release);
            },
            {}, /*queue_capacity=*/static_cast<int>(n) + 16),  // liblcm's queue must not be the limit
        thread_([this] {
          while (!stop_.load(std::memory_order_relaxed)) lcm_.handle(20ms);
        }) {}
  ~Receiver() {
    stop_ = true;
    thread_.join();
  }
  Receiver(const Receiver&) = delete;
  Receiver& operator=(const Receiver&) = delete;

  /// Waits until `n` arrived or nothing arrived for `quiet`.
  void wait_for(std::uint64_t n, std::chrono::milliseconds quiet) const {
    std::uint64_t seen = received();
    auto last_change = Clock::now();
    while (seen < n && Clock::now() - last_change < quiet) {
      std::this_thread::sleep_for(1ms);
      if (const std::uint64_t r = received(); r != seen) seen = r, last_change = Clock::now();
    }
  }
  std::uint64_t received() const { return received_.load(std::memory_order_acquire); }
  std::int64_t last_ns() const { return last_ns_.load(std::memory_order_relaxed); }
  /// The latencies of seq in [from, n) that arrived.
  std::vector<std::int64_t> latencies(std::size_t from) const {
    std::vector<std::int64_t> out;
    for (std::size_t i = from; i < latency_ns_.size(); ++i)
      if (latency_ns_[i] >= 0) out.push_back(latency_ns_[i]);
    return out;
  }
  std::uint64_t rejected() const { return sub_.counters().rejected_total(); }

 private:
  dl::Lcm lcm_;
  std::vector<std::int64_t> latency_ns_;  // written by the dispatch thread, read after it is idle
  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::int64_t> last_ns_{0};
  std::atomic<bool> stop_{false};
  dl::Subscriber<Msg> sub_;
  std::thread thread_;  // last: starts once everything it touches exists
};

/// Encodes a twist_t with the given seq and the current time as stamp_ns, and sends it.
class Sender {
 public:
  Sender(const std::string& url, std::string channel, const std::string& body = "arm")
      : lcm_(url), channel_(std::move(channel)) {
    msg_.body = body;
    msg_.frame = 0;
    msg_.velocity.primal.z = 0.5;
    msg_.velocity.dual.x = 0.1;
  }
  bool send(std::int64_t seq) {
    msg_.seq = seq;
    msg_.stamp_ns = now_ns();
    const std::size_t n = dl::encode(msg_, buf_);
    return n > 0 && lcm_.publish(channel_.c_str(), std::span(buf_.data(), n));
  }
  std::size_t size() const { return static_cast<std::size_t>(msg_.getEncodedSize()); }

 private:
  dl::Lcm lcm_;
  std::string channel_;
  dualpose::twist_t msg_{};
  dl::EncodeBuffer buf_{};
};

/// Nearest-rank percentile of nanosecond samples, in microseconds (0 for none).
inline double percentile_us(std::vector<std::int64_t> v, double p) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return static_cast<double>(v[k]) / 1e3;
}

struct PacedResult {
  std::size_t bytes = 0, sent = 0, received = 0;
  std::uint64_t send_failed = 0, rejected = 0;
  std::uint64_t lost = 0;  ///< of every message sent, warm-up included
  double send_per_s = 0;   ///< the rate achieved (the pacing catches up after a late wakeup)
  double p50_us = 0, p90_us = 0, p99_us = 0, max_us = 0;
};

/// Waits for what `rx` is owed, then fills in r's counts and percentiles (of the last `count`).
template <class Msg>
void summarize(PacedResult& r, const Receiver<Msg>& rx, const Sender& tx, int warmup, int count) {
  const auto total = static_cast<std::size_t>(warmup + count);
  rx.wait_for(total, 500ms);
  r.lost = rx.received() >= total ? 0 : total - rx.received();
  const std::vector<std::int64_t> lat = rx.latencies(static_cast<std::size_t>(warmup));
  r.bytes = tx.size(), r.sent = static_cast<std::size_t>(count), r.received = lat.size(), r.rejected = rx.rejected();
  r.p50_us = percentile_us(lat, 0.5), r.p90_us = percentile_us(lat, 0.9), r.p99_us = percentile_us(lat, 0.99);
  r.max_us = percentile_us(lat, 1.0);
}

/// `warmup + count` twists at `rate_hz` on `in`, each answered (or echoed) by one Msg on `out`
/// with the same seq and stamp; the latencies of the last `count`.
template <class Msg>
PacedResult paced_run(const std::string& url, const std::string& in, const std::string& out, const std::string& body,
                      int warmup, int count, double rate_hz) {
  const auto total = static_cast<std::size_t>(warmup + count);
  Receiver<Msg> rx(url, out, total);
  Sender tx(url, in, body);
  std::this_thread::sleep_for(100ms);  // let the receiver's socket join the group
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  const auto t0 = Clock::now();
  auto next = t0;
  PacedResult r;
  for (std::size_t i = 0; i < total; ++i) {
    r.send_failed += !tx.send(static_cast<std::int64_t>(i));
    next += period;
    std::this_thread::sleep_until(next);
  }
  r.send_per_s = static_cast<double>(total) / std::chrono::duration<double>(Clock::now() - t0).count();
  summarize(r, rx, tx, warmup, count);
  return r;
}

/// Two paced streams at once, for a comparison that the machine's moment cannot skew: `a` (twists
/// on a_in, echoed on a_out as MsgA) and `b` (on b_in, answered on b_out as MsgB), each at
/// `rate_hz`, b's sends half a period after a's. A run of one stream after the other compares two
/// different stretches of a shared machine, whose tails come and go by the second.
struct InterleavedResult {
  PacedResult a, b;
};
template <class MsgA, class MsgB>
InterleavedResult interleaved_run(const std::string& url, const std::string& a_in, const std::string& a_out,
                                  const std::string& b_in, const std::string& b_out, int warmup, int count,
                                  double rate_hz) {
  const auto total = static_cast<std::size_t>(warmup + count);
  Receiver<MsgA> rx_a(url, a_out, total);
  Receiver<MsgB> rx_b(url, b_out, total);
  Sender tx_a(url, a_in, "arm"), tx_b(url, b_in, "lat");
  std::this_thread::sleep_for(100ms);
  const auto half = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(0.5 / rate_hz));
  const auto t0 = Clock::now();
  auto next = t0;
  InterleavedResult r;
  for (std::size_t i = 0; i < total; ++i) {
    r.a.send_failed += !tx_a.send(static_cast<std::int64_t>(i));
    std::this_thread::sleep_until(next += half);
    r.b.send_failed += !tx_b.send(static_cast<std::int64_t>(i));
    std::this_thread::sleep_until(next += half);
  }
  r.a.send_per_s = r.b.send_per_s =
      static_cast<double>(total) / std::chrono::duration<double>(Clock::now() - t0).count();
  summarize(r.a, rx_a, tx_a, warmup, count);
  summarize(r.b, rx_b, tx_b, warmup, count);
  return r;
}

struct BurstResult {
  std::size_t bytes = 0, sent = 0;
  std::uint64_t received = 0, send_failed = 0;
  double send_per_s = 0, recv_per_s = 0, loss = 0;
};

/// `n` twists back to back on `in`; what arrives on `out`, and how fast.
template <class Msg>
BurstResult burst_run(const std::string& url, const std::string& in, const std::string& out, const std::string& body,
                      std::size_t n) {
  Receiver<Msg> rx(url, out, n);
  Sender tx(url, in, body);
  std::this_thread::sleep_for(100ms);
  BurstResult r;
  const std::int64_t t0 = now_ns();
  for (std::size_t i = 0; i < n; ++i) r.send_failed += !tx.send(static_cast<std::int64_t>(i));
  const std::int64_t t_sent = now_ns();
  rx.wait_for(n, 500ms);
  const double send_s = static_cast<double>(t_sent - t0) / 1e9;
  const double recv_s = static_cast<double>(rx.last_ns() - t0) / 1e9;
  r.bytes = tx.size(), r.sent = n, r.received = rx.received();
  r.send_per_s = static_cast<double>(n) / send_s;
  r.recv_per_s = recv_s > 0 ? static_cast<double>(r.received) / recv_s : 0.0;
  r.loss = 1.0 - static_cast<double>(r.received) / static_cast<double>(n);
  return r;
}

}  // namespace dualpose::bench
