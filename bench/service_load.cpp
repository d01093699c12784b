// dualpose_service_load: the load side of the service benchmarks (tools/bench_service.sh). One binary,
// four modes; every result is one JSON line on stdout (tools/bench_service.sh makes the tables).
//
//   latency    --rate HZ --duration S        one body: twist written -> pose received (steady
//                                            clock, same process), p50/p99/p99.9; against
//                                            dualposed or the relay (same topics, same QoS)
//   throughput --bodies N --rates R1,R2,..   the largest aggregate twist rate held with zero loss,
//              [--raw]                       counted as poses received; --raw: the same twists to
//                                            a `sink` instead, counted by the sink (raw DDS
//                                            one-way, no service)
//   sink                                     the raw baseline's reader: counts twists, publishes
//                                            the count as ServiceStatus.twists_received
//   feed --bodies N [--with-reader]          creates N bodies in dualposed (2 samples each) and
//              [--hold S]                    waits until its status counts them (memory per body)
//
// Bounded: every mode has a duration or a count; a trial stops at the first rate that loses.
#include <unistd.h>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <CLI/CLI.hpp>

#include "dds/convert.hpp"
#include "dds/entity.hpp"
#include "dds/pose_subscriber.hpp"
#include "dds/pubsub.hpp"
#include "dds/qos.hpp"
#include "dds/twist_publisher.hpp"

namespace {

using namespace dualpose;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

struct Common {
  std::optional<std::uint32_t> domain;
  std::string prefix{wire::kDefaultTopicPrefix};
  std::string label = "dualposed";
  dds::Participant participant() const {
    return dds::Participant(domain ? static_cast<dds_domainid_t>(*domain) : DDS_DOMAIN_DEFAULT);
  }
  dds::TopicNames names() const { return dds::TopicNames{prefix}; }
};

/// A wire key (string<63> with its NUL).
using BodyKey = std::array<char, 64>;

/// A twist writer with the service's default twist QoS, stamps strictly increasing.
class Source {
 public:
  Source(const dds::Participant& p, const Common& c, std::int32_t depth = dds::kDefaultTwistDepth)
      : writer_(p, c.names().twist(), dds::twist_qos(depth, dds::Durability::Volatile)) {}
  bool wait_for_readers(std::int32_t n) const { return writer_.wait_for_readers(n, 20s); }
  void write(const BodyKey& body, std::uint64_t seq) {
    msg_.seq = seq;
    const std::int64_t now = steady_ns();
    msg_.stamp_ns = last_stamp_ = std::max(now, last_stamp_ + 1);
    static_assert(sizeof msg_.body == std::tuple_size_v<BodyKey>);
    std::memcpy(msg_.body, body.data(), sizeof msg_.body);
    (void)writer_.write(msg_);
  }

 private:
  dds::Writer<dualpose_msg_Twist> writer_;
  dualpose_msg_Twist msg_ = [] {
    dualpose_msg_Twist m{};
    m.frame = dualpose_msg_SPACE;
    m.velocity.primal.z = 0.1;  // a slow turn: never rejected
    m.velocity.dual.x = 0.01;
    return m;
  }();
  std::int64_t last_stamp_ = 0;
};

/// A unique body name for this run (transient-local poses of earlier runs never match).
BodyKey body_name(const std::string& stem, std::size_t i) {
  const std::string name = stem + "-" + std::to_string(::getpid()) + "-" + std::to_string(i);
  BodyKey key{};
  if (name.size() >= key.size()) throw std::runtime_error("body name too long");
  std::copy(name.begin(), name.end(), key.begin());
  return key;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  const std::size_t k =
      std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size()))) - (p > 0 ? 1 : 0));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// ---- latency --------------------------------------------------------------------------------------
int run_latency(const Common& c, double rate_hz, double duration_s, double warmup_s) {
  const dds::Participant p = c.participant();
  const std::size_t total = static_cast<std::size_t>(rate_hz * (duration_s + warmup_s));
  std::vector<std::int64_t> sent(total + 2, 0);
  std::vector<std::atomic<std::int64_t>> received(total + 2);
  const BodyKey body = body_name("lat", 0);
  const std::string_view body_view(body.data());
  dds::Reader<dualpose_msg_DualQuaternionPose> reader(
      p, c.names().pose(wire::PoseKind::DualQuaternion), dds::pose_reader_qos(1000),
      [&](const dualpose_msg_DualQuaternionPose& m) {
        const std::int64_t now = steady_ns();
        if (m.seq < received.size() && dds::key_view(m.body) == body_view)
          received[m.seq].store(now, std::memory_order_relaxed);
      });
  Source source(p, c);
  if (!source.wait_for_readers(1) || !reader.wait_for_writers(1, 20s)) {
    std::fprintf(stderr, "latency: no service matched\n");
    return 1;
  }
  std::this_thread::sleep_for(500ms);
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  auto next = Clock::now();
  for (std::uint64_t seq = 1; seq <= total; ++seq) {
    std::this_thread::sleep_until(next);
    next += period;
    sent[seq] = steady_ns();
    source.write(body, seq);
  }
  std::this_thread::sleep_for(1s);
  std::vector<double> us;
  std::size_t lost = 0;
  const std::size_t first = static_cast<std::size_t>(rate_hz * warmup_s) + 1;
  for (std::size_t seq = first; seq <= total; ++seq) {
    const std::int64_t r = received[seq].load();
    if (r == 0)
      ++lost;
    else
      us.push_back(1e-3 * static_cast<double>(r - sent[seq]));
  }
  std::printf(
      "{\"mode\":\"latency\",\"label\":\"%s\",\"rate_hz\":%.0f,\"samples\":%zu,\"lost\":%zu,\"p50_us\":%.1f,"
      "\"p90_us\":%.1f,\"p99_us\":%.1f,\"p999_us\":%.1f,\"max_us\":%.1f}\n",
      c.label.c_str(), rate_hz, us.size(), lost, percentile(us, 0.5), percentile(us, 0.9), percentile(us, 0.99),
      percentile(us, 0.999), us.empty() ? NAN : *std::max_element(us.begin(), us.end()));
  return 0;
}

// ---- throughput -----------------------------------------------------------------------------------
/// The received count: poses (service) or the sink's twists_received (raw).
class Counter {
 public:
  Counter(const dds::Participant& p, const Common& c, bool raw) {
    if (raw)
      status_.emplace(dds::make_status_reader(p, c.names(), [this](const dualpose_msg_ServiceStatus& s) {
        count_.store(s.twists_received, std::memory_order_relaxed);
      }));
    else
      poses_.emplace(
          p, c.names().pose(wire::PoseKind::DualQuaternion), dds::pose_reader_qos(1000),
          [this](const dualpose_msg_DualQuaternionPose&) { count_.fetch_add(1, std::memory_order_relaxed); });
  }
  std::uint64_t get() const { return count_.load(std::memory_order_relaxed); }
  bool wait_for_writers() const {
    return status_ ? status_->wait_for_writers(1, 20s) : poses_->wait_for_writers(1, 20s);
  }

 private:
  std::atomic<std::uint64_t> count_{0};
  std::optional<dds::Reader<dualpose_msg_ServiceStatus>> status_;
  std::optional<dds::Reader<dualpose_msg_DualQuaternionPose>> poses_;
};

int run_throughput(const Common& c, std::size_t bodies, const std::vector<double>& rates, double trial_s, bool raw) {
  const dds::Participant p = c.participant();
  std::vector<BodyKey> names;
  for (std::size_t i = 0; i < bodies; ++i) names.push_back(body_name(raw ? "raw" : "thr", i));
  Counter counter(p, c, raw);
  Source source(p, c);
  if (!source.wait_for_readers(1) || !counter.wait_for_writers()) {
    std::fprintf(stderr, "throughput: nothing matched\n");
    return 1;
  }
  std::this_thread::sleep_for(1s);
  std::uint64_t seq = 0;  // per round: every body has the same seq
  double best = 0.0;
  for (double rate : rates) {
    const std::uint64_t base = counter.get();
    std::uint64_t sent = 0;
    const auto start = Clock::now();
    const auto end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(trial_s));
    std::size_t next_body = 0;
    // Paced in 1 ms ticks: at each tick, write what the rate owes so far.
    for (auto now = start; now < end; now = Clock::now()) {
      const auto owed = static_cast<std::uint64_t>(rate * std::chrono::duration<double>(now - start).count());
      while (sent < owed) {
        if (next_body == 0) ++seq;
        source.write(names[next_body], seq);
        next_body = (next_body + 1) % bodies;
        ++sent;
      }
      std::this_thread::sleep_for(1ms);
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    // Drain: until everything counted, or 3 s.
    const auto drain_end = Clock::now() + 3s;
    while (counter.get() - base < sent && Clock::now() < drain_end) std::this_thread::sleep_for(5ms);
    std::this_thread::sleep_for(raw ? 200ms : 50ms);  // the sink's status period
    const std::uint64_t got = counter.get() - base;
    const std::uint64_t lost = got >= sent ? 0 : sent - got;
    const double achieved = static_cast<double>(sent) / elapsed;
    std::printf(
        "{\"mode\":\"throughput\",\"label\":\"%s\",\"bodies\":%zu,\"rate_hz\":%.0f,\"achieved_hz\":%.0f,\"sent\":%llu,"
        "\"received\":%llu,\"lost\":%llu}\n",
        c.label.c_str(), bodies, rate, achieved, static_cast<unsigned long long>(sent),
        static_cast<unsigned long long>(got), static_cast<unsigned long long>(lost));
    std::fflush(stdout);
    if (lost > 0) break;
    // Held with zero loss at the rate actually sent; once the writer cannot go faster, stop.
    if (achieved < 1.05 * best) break;
    best = std::max(best, achieved);
    std::this_thread::sleep_for(500ms);
  }
  std::printf("{\"mode\":\"throughput_max\",\"label\":\"%s\",\"bodies\":%zu,\"max_zero_loss_hz\":%.0f}\n",
              c.label.c_str(), bodies, best);
  return 0;
}

// ---- sink -----------------------------------------------------------------------------------------
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

int run_sink(const Common& c, double duration_s) {
  const dds::Participant p = c.participant();
  std::atomic<std::uint64_t> count{0};
  dds::Reader<dualpose_msg_Twist> reader(
      p, c.names().twist(), dds::twist_qos(dds::kDefaultTwistDepth, dds::Durability::Volatile),
      [&](const dualpose_msg_Twist&) { count.fetch_add(1, std::memory_order_relaxed); });
  dds::Writer<dualpose_msg_ServiceStatus> status(p, c.names().status(), dds::status_qos());
  dualpose_msg_ServiceStatus s{};
  (void)dds::set_key(s.instance, "raw-sink");
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto end =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(duration_s));
  while (!g_stop.load() && Clock::now() < end) {
    s.twists_received = count.load(std::memory_order_relaxed);
    s.stamp_ns = steady_ns();
    (void)status.write(s);
    std::this_thread::sleep_for(50ms);
  }
  return 0;
}

// ---- feed -----------------------------------------------------------------------------------------
int run_feed(const Common& c, std::size_t bodies, double rate_hz, bool with_reader, double hold_s) {
  const dds::Participant p = c.participant();
  std::optional<dds::Reader<dualpose_msg_DualQuaternionPose>> poses;
  std::atomic<std::uint64_t> pose_count{0};
  if (with_reader)
    poses.emplace(p, c.names().pose(wire::PoseKind::DualQuaternion), dds::pose_reader_qos(1),
                  [&](const dualpose_msg_DualQuaternionPose&) { pose_count.fetch_add(1, std::memory_order_relaxed); });
  std::atomic<std::uint32_t> service_bodies{0};
  std::atomic<std::uint64_t> received{0};
  const auto status = dds::make_status_reader(p, c.names(), [&](const dualpose_msg_ServiceStatus& s) {
    service_bodies.store(s.bodies, std::memory_order_relaxed);
    received.store(s.twists_received, std::memory_order_relaxed);
  });
  Source source(p, c, 1);
  if (!source.wait_for_readers(1)) return 1;
  if (poses && !poses->wait_for_writers(1, 20s)) return 1;
  std::this_thread::sleep_for(500ms);
  const auto start = Clock::now();
  std::uint64_t sent = 0;
  for (std::uint64_t seq = 1; seq <= 2; ++seq)
    for (std::size_t i = 0; i < bodies; ++i) {
      source.write(body_name("mem", i), seq);
      if (++sent % 1000 == 0)
        std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(
                                                  std::chrono::duration<double>(static_cast<double>(sent) / rate_hz)));
    }
  const auto deadline = Clock::now() + 60s;
  // Until the reader (dualposed or the raw sink) has counted every sample.
  while (received.load() < sent && Clock::now() < deadline) std::this_thread::sleep_for(50ms);
  std::printf(
      "{\"mode\":\"feed\",\"label\":\"%s\",\"bodies\":%zu,\"twists_received\":%llu,\"service_bodies\":%u,\"with_"
      "reader\":%s,\"poses_received\":%llu}\n",
      c.label.c_str(), bodies, static_cast<unsigned long long>(received.load()), service_bodies.load(),
      with_reader ? "true" : "false", static_cast<unsigned long long>(pose_count.load()));
  std::fflush(stdout);
  std::this_thread::sleep_for(std::chrono::duration<double>(hold_s));
  return received.load() >= sent ? 0 : 1;
}

std::vector<double> parse_rates(const std::string& s) {
  std::vector<double> out;
  std::size_t pos = 0;
  while (pos < s.size()) {
    const std::size_t comma = s.find(',', pos);
    out.push_back(std::stod(s.substr(pos, comma - pos)));
    pos = comma == std::string::npos ? s.size() : comma + 1;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dualpose_service_load: latency, throughput and memory load for dualposed (tools/bench_service.sh)"};
  app.require_subcommand(1);
  Common c;
  app.add_option("--domain", c.domain, "DDS domain id");
  app.add_option("--prefix", c.prefix, "Topic prefix");
  app.add_option("--label", c.label, "Label of the result lines");
  double rate = 1000, duration = 10, warmup = 1, trial = 2, hold = 0;
  std::size_t bodies = 1;
  std::string rates = "1000,2000,5000,10000,20000,50000,100000,200000";
  bool raw = false, with_reader = false;
  CLI::App* lat = app.add_subcommand("latency", "twist written -> pose received, one body");
  lat->add_option("--rate", rate);
  lat->add_option("--duration", duration);
  lat->add_option("--warmup", warmup);
  CLI::App* thr = app.add_subcommand("throughput", "the largest rate held with zero loss");
  thr->add_option("--bodies", bodies);
  thr->add_option("--rates", rates);
  thr->add_option("--trial", trial, "seconds per rate");
  thr->add_flag("--raw", raw, "to a sink: raw DDS one-way");
  CLI::App* sink = app.add_subcommand("sink", "the raw baseline's twist reader");
  sink->add_option("--duration", duration);
  CLI::App* feed = app.add_subcommand("feed", "create N bodies in dualposed");
  feed->add_option("--bodies", bodies);
  feed->add_option("--rate", rate);
  feed->add_flag("--with-reader", with_reader);
  feed->add_option("--hold", hold);
  CLI11_PARSE(app, argc, argv);
  try {
    if (*lat) return run_latency(c, rate, duration, warmup);
    if (*thr) return run_throughput(c, bodies, parse_rates(rates), trial, raw);
    if (*sink) return run_sink(c, duration);
    if (*feed) return run_feed(c, bodies, rate, with_reader, hold);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dualpose_service_load: %s\n", e.what());
    return 1;
  }
  return 2;
}
