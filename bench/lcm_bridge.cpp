// dualpose_lcm_bridge_bench (issue 5, item 5): LCM twist -> LCM pose through a real dualposed
// --lcm process, beside the raw LCM publish -> subscribe baseline, in the same run and on the same
// URL. Latency: twists at --rate on DUALPOSE_TWIST whose stamp_ns is the send time (the steady
// clock, shared by every process on the host); each pose carries its twist's stamp, so the
// receiver's now - stamp_ns is twist sent -> pose received. Throughput: --burst twists back to
// back, poses counted. The service runs twice: publishing dual_quaternion only (one LCM message
// per twist, latency to it) and every parameterization (six messages per twist with orders 1, 2;
// latency to screw, the last one sent). Run it inside tools/netns.sh (multicast stays on lo):
//   bash tools/netns.sh build/bin/dualpose_lcm_bridge_bench [--url URL] [--count N] [--rate HZ] [--burst N]
// One JSON object a line.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#include "lcm_bench.hpp"
#include "process/child_process.hpp"

namespace {

using namespace dualpose::bench;
using dualpose::process::ChildProcess;

constexpr const char* kRawChannel = "DUALPOSE_BENCH_RAW";  // not a contract channel

struct Options : RunOptions {
  std::string dualposed = dualpose::process::executable_dir() + "/dualposed";
  int domain = 231;  // the service's DDS domain (nothing reads it)
};

Options parse(int argc, char** argv) {
  Options o;
  parse_options(argc, argv, o, [&o](std::string_view flag, const std::string& value) {
    if (flag == "--dualposed")
      o.dualposed = value;
    else if (flag == "--domain")
      o.domain = std::stoi(value);
    else
      return false;
    return true;
  });
  return o;
}

void print(const char* bench, const Options& o, const char* extra, const PacedResult& r) {
  std::printf(
      "{\"bench\":\"%s\",%s\"url\":\"%s\",\"bytes\":%zu,\"rate_hz\":%.0f,\"sent\":%zu,\"received\":%zu,"
      "\"send_failed\":%llu,\"rejected\":%llu,\"p50_us\":%.1f,\"p90_us\":%.1f,\"p99_us\":%.1f,\"max_us\":%.1f}\n",
      bench, extra, o.url.c_str(), r.bytes, o.rate_hz, r.sent, r.received,
      static_cast<unsigned long long>(r.send_failed), static_cast<unsigned long long>(r.rejected), r.p50_us, r.p90_us,
      r.p99_us, r.max_us);
  std::fflush(stdout);
}

void print(const char* bench, const Options& o, const char* extra, const BurstResult& r) {
  std::printf(
      "{\"bench\":\"%s\",%s\"url\":\"%s\",\"bytes\":%zu,\"sent\":%zu,\"received\":%llu,\"send_failed\":%llu,"
      "\"send_msgs_per_s\":%.0f,\"recv_msgs_per_s\":%.0f,\"loss\":%.4f}\n",
      bench, extra, o.url.c_str(), r.bytes, r.sent, static_cast<unsigned long long>(r.received),
      static_cast<unsigned long long>(r.send_failed), r.send_per_s, r.recv_per_s, r.loss);
  std::fflush(stdout);
}

/// dualposed --lcm URL publishing `topics`, returned once its status is heard on LCM.
ChildProcess start_service(const Options& o, const std::string& topics) {
  ChildProcess::Options po;
  po.stdin_path = "/dev/null";
  po.stderr_path = "/tmp/dualpose_lcm_bridge_bench.dualposed.log";
  if (!std::getenv("CYCLONEDDS_URI"))
    po.env.emplace_back("CYCLONEDDS_URI", "file://" DUALPOSE_SOURCE_DIR "/deploy/cyclonedds-loopback.xml");
  ChildProcess p(
      {o.dualposed, "--domain", std::to_string(o.domain), "--lcm", o.url, "--topics", topics, "--log-level", "warn"},
      po);
  dl::Lcm lcm(o.url);
  bool heard = false;
  dl::Subscriber<dualpose::service_status_t> status(
      lcm, [&](const dualpose::service_status_t&, std::int64_t) { heard = true; });
  const auto deadline = Clock::now() + 20s;
  while (!heard && Clock::now() < deadline) lcm.handle(50ms);
  if (!heard) throw std::runtime_error("dualposed never published its status (see " + po.stderr_path + ")");
  return p;
}

template <class Msg>
void bridge_runs(const Options& o, const std::string& topics, const char* extra) {
  ChildProcess service = start_service(o, topics);
  const std::string out(dl::default_channel<Msg>());
  print("lcm_bridge_latency", o, extra,
        paced_run<Msg>(o.url, std::string(dl::kTwistChannel), out, "lat", o.warmup, o.count, o.rate_hz));
  print("lcm_bridge_throughput", o, extra,
        burst_run<Msg>(o.url, std::string(dl::kTwistChannel), out, "burst", static_cast<std::size_t>(o.burst)));
  if (service.stop(5s) != 0) std::fprintf(stderr, "dualposed did not exit cleanly\n");
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o = parse(argc, argv);
    print("lcm_raw_latency", o, "",
          paced_run<dualpose::twist_t>(o.url, kRawChannel, kRawChannel, "arm", o.warmup, o.count, o.rate_hz));
    print("lcm_raw_throughput", o, "",
          burst_run<dualpose::twist_t>(o.url, kRawChannel, kRawChannel, "arm", static_cast<std::size_t>(o.burst)));
    bridge_runs<dualpose::dual_quaternion_pose_t>(o, "dual_quaternion",
                                                  "\"topics\":\"dual_quaternion\",\"measured\":\"dual_quaternion\",");
    bridge_runs<dualpose::screw_pose_t>(o, "dual_quaternion,dual_tensor,position_quaternion,rodrigues,screw",
                                        "\"topics\":\"all\",\"measured\":\"screw\",");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dualpose_lcm_bridge_bench: %s\n", e.what());
    return 2;
  }
}
