// dualpose_million_bodies: one instance with 10^6 bodies (BENCHMARKS.md "A million bodies"), with the real Pipeline
// and Registry and, for the catch-up, a real DdsPoseSink on a real participant with a matched pose
// reader. Every figure beside a baseline of the same run; one JSON line per result:
//
//   rss        VmRSS per body, before and after creating N bodies (3 samples each), without and
//              with retained history; each in a child process of its own, so that neither sees
//              the other's freed heap
//   create     ns to create a body (its first twist) beside a push to a known body
//   push       ns per push with N bodies live (a random body each time) beside 1 body live: the
//              ratio is the cost of the cache misses
//   catch_up   a newly matched reader's catch-up of N bodies: its duration, and the worst (and
//              p99) twist latency of another thread pushing meanwhile, with the registry under one
//              lock (the old way) and in chunks of 256, 1024 and 4096 bodies; beside the same
//              pushes with no catch-up running
//   checkpoint a checkpoint's snapshot and encoding of N bodies (state/checkpoint.hpp; the file's
//              write, which holds no lock, left out), and the same twist latencies meanwhile, with
//              the registry under one lock (the old way) and in the service's chunks
//
// Networked (a DDS participant): run inside tools/netns.sh, e.g.
//   bash tools/netns.sh build/bin/dualpose_million_bodies --bodies 1000000
#include "dds_transport/dds_pose_sink.hpp"
#include "pipeline/pipeline.hpp"
#include "state/checkpoint.hpp"

#include "dds/pubsub.hpp"
#include "dds/qos.hpp"
#include "dds/topics.hpp"

#include <spdlog/sinks/null_sink.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <numeric>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace dualpose;
using namespace dualpose::service;
using Clock = std::chrono::steady_clock;

std::uint64_t rss_bytes() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
  return 0;
}

std::shared_ptr<spdlog::logger> null_log() {
  return std::make_shared<spdlog::logger>("null", std::make_shared<spdlog::sinks::null_sink_mt>());
}

std::string body_name(std::size_t i) { return "body-" + std::to_string(i); }

TwistSample sample(std::int64_t k) {
  return TwistSample{1'000'000 * k, static_cast<std::uint64_t>(k), Frame::Space,
                     DualVector{Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(1, 0, 0)}};
}

/// N bodies, each its first `samples` twists; returns ns per body of the first twists (creation).
double create_bodies(Pipeline& p, const std::vector<std::string>& names, int samples) {
  const auto t0 = Clock::now();
  for (const std::string& n : names) p.on_twist(n, sample(1), 0);
  const auto t1 = Clock::now();
  for (int k = 2; k <= samples; ++k)
    for (const std::string& n : names) p.on_twist(n, sample(k), 0);
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(names.size());
}

/// ns per push over `order` (indices into names), samples from `first_k` on.
double push_ns(Pipeline& p, const std::vector<std::string>& names, const std::vector<std::uint32_t>& order,
               std::int64_t first_k) {
  const auto t0 = Clock::now();
  std::int64_t k = first_k;
  for (std::uint32_t i : order) p.on_twist(names[i], sample(k++), 0);
  return std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / static_cast<double>(order.size());
}

/// In a child process (its heap its own): RSS per body after creating `n` bodies.
void rss_in_child(std::size_t n, bool history) {
  std::fflush(stdout);
  const pid_t pid = ::fork();
  if (pid < 0) std::exit(1);
  if (pid > 0) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return;
  }
  IntegratorConfig config;
  HistoryConfig hc;
  if (!history) hc.history_s = 0.0;
  std::vector<std::string> names;
  names.reserve(n);
  for (std::size_t i = 0; i < n; ++i) names.push_back(body_name(i));
  const std::uint64_t before = rss_bytes();  // the names are the caller's, not the service's
  {
    Pipeline p(config, hc, static_cast<std::uint32_t>(n), {}, null_log(), 1'000'000'000);
    create_bodies(p, names, 3);
    const std::uint64_t after = rss_bytes();
    std::printf(
        "{\"bench\":\"rss\",\"history\":%s,\"bodies\":%zu,\"rss_before\":%llu,\"rss_after\":%llu,"
        "\"bytes_per_body\":%.1f,\"sizeof_body_entry\":%zu,\"pool_blocks_in_use\":%u,\"pool_exhausted\":%llu}\n",
        history ? "true" : "false", n, static_cast<unsigned long long>(before), static_cast<unsigned long long>(after),
        static_cast<double>(after - before) / static_cast<double>(n), sizeof(BodyEntry), p.history_pool().in_use(),
        static_cast<unsigned long long>(p.history_pool().exhausted()));
  }
  std::fflush(stdout);
  ::_exit(0);
}

struct Latencies {
  std::vector<std::int64_t> ns;
  std::int64_t max() const { return ns.empty() ? 0 : *std::max_element(ns.begin(), ns.end()); }
  std::int64_t quantile(double q) {
    if (ns.empty()) return 0;
    std::sort(ns.begin(), ns.end());
    return ns[std::min(ns.size() - 1, static_cast<std::size_t>(q * static_cast<double>(ns.size())))];
  }
};

/// Pushes to body "probe" every ~50 us on another thread while `work` runs (or for `idle_for`
/// when work is empty); each push's time from its call to its return (lock wait included).
template <class Work>
Latencies probe_while(Pipeline& p, std::int64_t& k, Work&& work) {
  Latencies l;
  l.ns.reserve(1 << 20);
  std::atomic<bool> done{false};
  std::thread probe([&] {
    while (!done.load(std::memory_order_relaxed)) {
      const std::int64_t t0 = steady_ns();
      p.on_twist("probe", sample(k++), t0);
      l.ns.push_back(steady_ns() - t0);
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  });
  work();
  done.store(true);
  probe.join();
  return l;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t n = 1'000'000;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--bodies") == 0) n = std::strtoull(argv[i + 1], nullptr, 10);

  rss_in_child(n, false);
  rss_in_child(n, true);

  std::vector<std::string> names;
  names.reserve(n);
  for (std::size_t i = 0; i < n; ++i) names.push_back(body_name(i));
  IntegratorConfig config;
  HistoryConfig hc;  // the default: 0.5 s of history, as dualposed runs

  // The catch-up's sink: the real DDS pose writer (dual quaternions only: one message a body),
  // with a reader matched in this process, as a newly matched subscriber makes the service do.
  const dds::Participant participant(DDS_DOMAIN_DEFAULT);
  const dds::TopicNames topics{};
  DdsPoseSink dds_sink(participant, topics, {wire::PoseKind::DualQuaternion}, {1}, std::chrono::microseconds(100),
                       [] {});
  dds::Reader<dualpose_msg_DualQuaternionPose> reader(participant, topics.pose(wire::PoseKind::DualQuaternion),
                                                      dds::pose_qos());
  // Not a sink of the pipeline: the twists publish nothing (as with no reader matched when the
  // bodies come); only the catch-up writes, as the service's CatchUp does.
  Pipeline p(config, hc, static_cast<std::uint32_t>(n + 1), {}, null_log(), 1'000'000'000);

  // Creation beside pushes to one known body.
  std::int64_t k = 1;
  p.on_twist("probe", sample(k++), 0);
  const std::vector<std::uint32_t> one(200'000, 0);
  const std::vector<std::string> probe_name{"probe"};
  const double one_before = push_ns(p, probe_name, one, k);
  k += static_cast<std::int64_t>(one.size());
  const double create = create_bodies(p, names, 3);
  std::printf("{\"bench\":\"create\",\"bodies\":%zu,\"create_ns\":%.1f,\"push_known_ns\":%.1f,\"ratio\":%.2f}\n", n,
              create, one_before, create / one_before);

  // Push with N live: a random body each time (the fleet's twists arrive in no order).
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), std::mt19937(12));
  const double many = push_ns(p, names, order, 4);
  const double one_after = push_ns(p, probe_name, one, k);
  k += static_cast<std::int64_t>(one.size());
  std::printf(
      "{\"bench\":\"push\",\"bodies\":%zu,\"push_ns_n_live_random\":%.1f,\"push_ns_one_body\":%.1f,\"ratio\":%.2f}\n",
      n, many, one_after, many / one_after);
  std::fflush(stdout);

  const wire::PoseKindMask kinds = wire::bit(wire::PoseKind::DualQuaternion);
  std::vector<dualpose_msg_DualQuaternionPose> taken;
  const auto drain = [&] {
    taken.clear();
    while (reader.take(taken) != 0) taken.clear();
  };
  auto report = [&](const char* how, std::size_t chunk, double seconds, Latencies& l) {
    const std::int64_t worst = l.max();
    std::printf(
        "{\"bench\":\"catch_up\",\"how\":\"%s\",\"chunk\":%zu,\"bodies\":%zu,\"seconds\":%.3f,\"probes\":%zu,"
        "\"worst_us\":%.1f,\"p99_us\":%.1f,\"p50_us\":%.1f}\n",
        how, chunk, n, seconds, l.ns.size(), static_cast<double>(worst) * 1e-3,
        static_cast<double>(l.quantile(0.99)) * 1e-3, static_cast<double>(l.quantile(0.5)) * 1e-3);
    std::fflush(stdout);
  };
  {
    Latencies idle = probe_while(p, k, [] { std::this_thread::sleep_for(std::chrono::seconds(2)); });
    report("none", 0, 2.0, idle);
  }
  for (int round = 0; round < 2; ++round) {
    {
      const auto t0 = Clock::now();
      Latencies l = probe_while(p, k, [&] {
        p.for_each_pose([&](const PoseUpdate& u) { (void)dds_sink.publish(u, kinds); });
        dds_sink.flush();
      });
      report("one_lock", n, std::chrono::duration<double>(Clock::now() - t0).count(), l);
      drain();
    }
    for (std::size_t chunk : {std::size_t{256}, std::size_t{1024}, std::size_t{4096}}) {
      const auto t0 = Clock::now();
      Latencies l = probe_while(p, k, [&] {
        PoseSink* const sinks[] = {&dds_sink};
        dds_sink.begin_catch_up(PoseSink::CatchUpFor::TakeOver);  // every kind with a reader
        Pipeline::Chunk c;
        do {
          c = p.catch_up_chunk(c.next, chunk, sinks);
          dds_sink.flush();
        } while (c.next != 0);
      });
      report("chunked", chunk, std::chrono::duration<double>(Clock::now() - t0).count(), l);
      drain();
    }
  }

  // A checkpoint as Recovery takes one: every body's state, then encoded (outside the lock).
  const auto checkpoint = [&](const char* how, std::size_t chunk, const auto& take) {
    std::size_t bytes = 0, bodies = 0;
    const auto t0 = Clock::now();
    Latencies l = probe_while(p, k, [&] {
      const std::vector<NamedState> states = take();
      bodies = states.size();
      bytes = encode_checkpoint(states, 0).size();
    });
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf(
        "{\"bench\":\"checkpoint\",\"how\":\"%s\",\"chunk\":%zu,\"bodies\":%zu,\"bytes\":%zu,\"seconds\":%.3f,"
        "\"probes\":%zu,\"worst_us\":%.1f,\"p99_us\":%.1f,\"p50_us\":%.1f}\n",
        how, chunk, bodies, bytes, seconds, l.ns.size(), static_cast<double>(l.max()) * 1e-3,
        static_cast<double>(l.quantile(0.99)) * 1e-3, static_cast<double>(l.quantile(0.5)) * 1e-3);
    std::fflush(stdout);
  };
  for (int round = 0; round < 2; ++round) {
    checkpoint("one_lock", n, [&] { return p.snapshot_under_one_lock(); });
    checkpoint("chunked", kBodiesPerChunk, [&] { return p.snapshot(); });
  }
  return 0;
}
