// dualpose_lcm_raw_bench: the raw LCM baseline of issue 5, item 5: one-way publish -> subscriber
// latency and burst throughput of a twist_t-sized message (body "arm": 81 bytes encoded), with nothing of
// dualpose in between but the checked decode (well under a microsecond). The service benchmark
// (twist in -> pose out over LCM) is read against these figures.
//
// Sender and receiver are two lcm_t instances in one process, on their own threads, so both ends
// read the same steady clock: the sender writes its send time into stamp_ns. Run it inside
// tools/netns.sh (multicast stays on lo):
//   bash tools/netns.sh build/bin/dualpose_lcm_raw_bench [--count N] [--rate HZ] [--burst N] [--url URL]
// It prints one JSON object a line (latency, then throughput); tools may turn them into the table
// of BENCHMARKS.md.
//
// A plain executable rather than Google Benchmark: the figures that matter are percentiles of a
// paced stream and a loss count, which Google Benchmark's per-iteration model does not express.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "lcm/subscriber.hpp"

namespace {

namespace dl = dualpose::lcm;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr const char* kChannel = "DUALPOSE_BENCH_RAW";  // not a contract channel: nothing else reads it

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

struct Options {
  std::string url{dl::kDefaultUrl};
  int count = 10000;      // timed samples of the latency run (after `warmup`)
  int warmup = 500;
  double rate_hz = 1000;  // the service's design rate (DESIGN.md)
  int burst = 50000;      // messages of the throughput run, sent back to back
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(std::string(a) + " needs a value");
      return argv[++i];
    };
    if (a == "--url") o.url = value();
    else if (a == "--count") o.count = std::stoi(value());
    else if (a == "--warmup") o.warmup = std::stoi(value());
    else if (a == "--rate") o.rate_hz = std::stod(value());
    else if (a == "--burst") o.burst = std::stoi(value());
    else throw std::invalid_argument("unknown option " + std::string(a));
  }
  if (o.count < 1 || o.warmup < 0 || o.rate_hz <= 0 || o.burst < 1) throw std::invalid_argument("bad option value");
  return o;
}

// One receiving lcm_t dispatching on its own thread; records the one-way latency per seq.
class Receiver {
 public:
  Receiver(const std::string& url, std::size_t n)
      : lcm_(url),
        latency_ns_(n, -1),
        sub_(lcm_, kChannel,
             [this](const dualpose::twist_t& m, std::int64_t) {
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
  // Waits until `n` arrived or nothing arrived for `quiet`.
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
  const std::vector<std::int64_t>& latency_ns() const { return latency_ns_; }
  std::uint64_t rejected() const { return sub_.counters().rejected_total(); }

 private:
  dl::Lcm lcm_;
  std::vector<std::int64_t> latency_ns_;  // written by the dispatch thread, read after it is idle
  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::int64_t> last_ns_{0};
  std::atomic<bool> stop_{false};
  dl::Subscriber<dualpose::twist_t> sub_;
  std::thread thread_;  // last: starts once everything it touches exists
};

// Encodes a twist_t with the given seq and the current time as stamp_ns, and sends it.
class Sender {
 public:
  explicit Sender(const std::string& url) : lcm_(url) {
    msg_.body = "arm";
    msg_.frame = 0;
    msg_.velocity.primal.z = 0.5;
    msg_.velocity.dual.x = 0.1;
  }
  bool send(std::int64_t seq) {
    msg_.seq = seq;
    msg_.stamp_ns = now_ns();
    const std::size_t n = dl::encode(msg_, buf_);
    return n > 0 && lcm_.publish(kChannel, std::span(buf_.data(), n));
  }
  std::size_t size() const { return static_cast<std::size_t>(msg_.getEncodedSize()); }

 private:
  dl::Lcm lcm_;
  dualpose::twist_t msg_{};
  dl::EncodeBuffer buf_{};
};

double percentile_us(std::vector<std::int64_t> v, double p) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return static_cast<double>(v[k]) / 1e3;
}

void latency_run(const Options& o) {
  const std::size_t total = static_cast<std::size_t>(o.warmup + o.count);
  Receiver rx(o.url, total);
  Sender tx(o.url);
  std::this_thread::sleep_for(100ms);  // let the receiver's socket join the group
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.rate_hz));
  auto next = Clock::now();
  std::uint64_t send_failed = 0;
  for (std::size_t i = 0; i < total; ++i) {
    send_failed += !tx.send(static_cast<std::int64_t>(i));
    next += period;
    std::this_thread::sleep_until(next);
  }
  rx.wait_for(total, 500ms);
  std::vector<std::int64_t> lat;
  for (std::size_t i = static_cast<std::size_t>(o.warmup); i < total; ++i)
    if (rx.latency_ns()[i] >= 0) lat.push_back(rx.latency_ns()[i]);
  std::printf(
      "{\"bench\":\"lcm_raw_latency\",\"url\":\"%s\",\"bytes\":%zu,\"rate_hz\":%.0f,\"sent\":%d,\"received\":%zu,"
      "\"send_failed\":%llu,\"rejected\":%llu,\"p50_us\":%.1f,\"p90_us\":%.1f,\"p99_us\":%.1f,\"max_us\":%.1f}\n",
      o.url.c_str(), tx.size(), o.rate_hz, o.count, lat.size(), static_cast<unsigned long long>(send_failed),
      static_cast<unsigned long long>(rx.rejected()), percentile_us(lat, 0.5), percentile_us(lat, 0.9),
      percentile_us(lat, 0.99), percentile_us(lat, 1.0));
}

void throughput_run(const Options& o) {
  const auto n = static_cast<std::size_t>(o.burst);
  Receiver rx(o.url, n);
  Sender tx(o.url);
  std::this_thread::sleep_for(100ms);
  const std::int64_t t0 = now_ns();
  std::uint64_t send_failed = 0;
  for (std::size_t i = 0; i < n; ++i) send_failed += !tx.send(static_cast<std::int64_t>(i));
  const std::int64_t t_sent = now_ns();
  rx.wait_for(n, 500ms);
  const double send_s = static_cast<double>(t_sent - t0) / 1e9;
  const double recv_s = static_cast<double>(rx.last_ns() - t0) / 1e9;
  const std::uint64_t got = rx.received();
  std::printf(
      "{\"bench\":\"lcm_raw_throughput\",\"url\":\"%s\",\"bytes\":%zu,\"sent\":%zu,\"received\":%llu,"
      "\"send_failed\":%llu,\"send_msgs_per_s\":%.0f,\"recv_msgs_per_s\":%.0f,\"loss\":%.4f}\n",
      o.url.c_str(), tx.size(), n, static_cast<unsigned long long>(got), static_cast<unsigned long long>(send_failed),
      static_cast<double>(n) / send_s, recv_s > 0 ? static_cast<double>(got) / recv_s : 0.0,
      1.0 - static_cast<double>(got) / static_cast<double>(n));
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o = parse(argc, argv);
    latency_run(o);
    throughput_run(o);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dualpose_lcm_raw_bench: %s\n", e.what());
    return 2;
  }
}
