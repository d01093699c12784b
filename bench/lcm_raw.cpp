// dualpose_lcm_raw_bench: the raw LCM baseline of the LCM bridge benchmark: one-way publish -> subscriber
// latency and burst throughput of a twist_t-sized message (body "arm": 81 bytes encoded), with
// nothing of dualpose in between but the checked decode. The service benchmark (twist in -> pose
// out over LCM) is read against these figures.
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

#include "lcm_bench.hpp"

namespace {

using namespace dualpose::bench;

constexpr const char* kChannel = "DUALPOSE_BENCH_RAW";  // not a contract channel: nothing else reads it

using Options = RunOptions;

Options parse(int argc, char** argv) {
  Options o;
  parse_options(argc, argv, o, [](std::string_view, const std::string&) { return false; });
  return o;
}

void latency_run(const Options& o) {
  const PacedResult r = paced_run<dualpose::twist_t>(o.url, kChannel, kChannel, "arm", o.warmup, o.count, o.rate_hz);
  std::printf(
      "{\"bench\":\"lcm_raw_latency\",\"url\":\"%s\",\"bytes\":%zu,\"rate_hz\":%.0f,\"sent\":%zu,\"received\":%zu,"
      "\"send_failed\":%llu,\"rejected\":%llu,\"p50_us\":%.1f,\"p90_us\":%.1f,\"p99_us\":%.1f,\"max_us\":%.1f}\n",
      o.url.c_str(), r.bytes, o.rate_hz, r.sent, r.received, static_cast<unsigned long long>(r.send_failed),
      static_cast<unsigned long long>(r.rejected), r.p50_us, r.p90_us, r.p99_us, r.max_us);
}

void throughput_run(const Options& o) {
  const BurstResult r =
      burst_run<dualpose::twist_t>(o.url, kChannel, kChannel, "arm", static_cast<std::size_t>(o.burst));
  std::printf(
      "{\"bench\":\"lcm_raw_throughput\",\"url\":\"%s\",\"bytes\":%zu,\"sent\":%zu,\"received\":%llu,"
      "\"send_failed\":%llu,\"send_msgs_per_s\":%.0f,\"recv_msgs_per_s\":%.0f,\"loss\":%.4f}\n",
      o.url.c_str(), r.bytes, r.sent, static_cast<unsigned long long>(r.received),
      static_cast<unsigned long long>(r.send_failed), r.send_per_s, r.recv_per_s, r.loss);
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
