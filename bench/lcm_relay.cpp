// dualpose_lcm_relay: two raw LCM hops, literally, the baseline the LCM bridge is held to (at
// most 1.2x, p50 and p99). A separate process that republishes every message of one channel, unchanged and
// undecoded, on another: sender -> relay -> receiver is two raw hops, with the process
// boundaries, thread wakeups and vCPU crossings of sender -> dualposed -> receiver and nothing of
// dualpose in between. bench/lcm_bridge.cpp --interleaved starts it and runs its stream beside the
// service's, half a period apart.
//   dualpose_lcm_relay URL IN_CHANNEL OUT_CHANNEL     (stops on SIGINT / SIGTERM)
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <string>

#include "lcm/lcm_handle.hpp"

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: dualpose_lcm_relay URL IN_CHANNEL OUT_CHANNEL\n");
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    dualpose::lcm::Lcm lcm(argv[1]);
    const std::string out = argv[3];
    std::uint64_t failed = 0;
    const auto sub = lcm.subscribe(
        argv[2], [&](std::span<const std::uint8_t> bytes, std::int64_t) { failed += !lcm.publish(out.c_str(), bytes); },
        /*queue_capacity=*/4096);  // as the bridge's own input queue
    while (!g_stop.load()) lcm.handle(std::chrono::milliseconds(100));
    if (failed)
      std::fprintf(stderr, "dualpose_lcm_relay: %llu publish failures\n", static_cast<unsigned long long>(failed));
    return failed ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dualpose_lcm_relay: %s\n", e.what());
    return 2;
  }
}
