// dualpose_lcm_bridge_bench: LCM twist -> LCM pose through a real dualposed
// --lcm process, beside the raw LCM publish -> subscribe baseline, in the same run and on the same
// URL. Latency: twists at --rate on DUALPOSE_TWIST whose stamp_ns is the send time (the steady
// clock, shared by every process on the host); each pose carries its twist's stamp, so the
// receiver's now - stamp_ns is twist sent -> pose received. Throughput: --burst twists back to
// back, poses counted. The service runs twice: publishing dual_quaternion only (one LCM message
// per twist, latency to it) and every parameterization (six messages per twist with orders 1, 2;
// latency to screw, the last one sent). Run it inside tools/netns.sh (multicast stays on lo):
//   bash tools/netns.sh build/bin/dualpose_lcm_bridge_bench [--url URL] [--count N] [--rate HZ] [--burst N]
//       [--rounds N] [--baseline PATH] [--sweep HZ,HZ,...] [--sweep-s S]
// Each service run is made twice: "own socket" (the bridge reads DUALPOSE_TWIST from its own
// filtered socket, the default) and "liblcm input" (DUALPOSE_LCM_INPUT=liblcm: liblcm's receive
// thread, as before the bridge read its own socket). --rounds repeats the latency runs (raw, then each service) in
// alternating rounds; --baseline adds a second dualposed (e.g. an older build) to every round;
// --sweep runs, after the rounds, paced streams of --sweep-s seconds at each rate, raw and through
// the service (one parameterization), and reports what was lost: the largest loss-free paced rate.
// --interleaved N runs, after everything else, N rounds in which a baseline stream and the stream
// through the service run at once, a baseline twist and a service twist alternating half a period
// apart: one stretch of the machine for both, where the rounds above compare stretches seconds
// apart. The baselines: one raw hop (its latency doubled), and two raw hops through a relay
// process (dualpose_lcm_relay, --relay PATH), which wakes threads across processes as the service
// does (lcm_interleaved_latency lines, and lcm_interleaved_ratio: p50 and p99 over two raw hops).
// One JSON object a line.
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "lcm_bench.hpp"
#include "process/child_process.hpp"

namespace {

using namespace dualpose::bench;
using dualpose::process::ChildProcess;

constexpr const char* kRawChannel = "DUALPOSE_BENCH_RAW";  // not a contract channel
constexpr const char *kRelayIn = "DUALPOSE_BENCH_RELAY_IN", *kRelayOut = "DUALPOSE_BENCH_RELAY_OUT";

struct Options : RunOptions {
  std::string dualposed = dualpose::process::executable_dir() + "/dualposed";
  std::string baseline;  // a second dualposed to compare, empty: none
  std::string relay = dualpose::process::executable_dir() + "/dualpose_lcm_relay";
  int domain = 231;  // the service's DDS domain (nothing reads it)
  int rounds = 1;
  int interleaved = 0;
  std::vector<double> sweep_hz;
  double sweep_s = 1.0;
};

std::vector<double> parse_rates(const std::string& list) {
  std::vector<double> out;
  std::size_t from = 0;
  while (from <= list.size()) {
    const std::size_t comma = std::min(list.find(',', from), list.size());
    out.push_back(std::stod(list.substr(from, comma - from)));
    from = comma + 1;
  }
  return out;
}

Options parse(int argc, char** argv) {
  Options o;
  parse_options(argc, argv, o, [&o](std::string_view flag, const std::string& value) {
    if (flag == "--dualposed")
      o.dualposed = value;
    else if (flag == "--domain")
      o.domain = std::stoi(value);
    else if (flag == "--baseline")
      o.baseline = value;
    else if (flag == "--relay")
      o.relay = value;
    else if (flag == "--rounds")
      o.rounds = std::stoi(value);
    else if (flag == "--interleaved")
      o.interleaved = std::stoi(value);
    else if (flag == "--sweep")
      o.sweep_hz = parse_rates(value);
    else if (flag == "--sweep-s")
      o.sweep_s = std::stod(value);
    else
      return false;
    return true;
  });
  if (o.rounds < 0 || o.interleaved < 0 || o.sweep_s <= 0) throw std::invalid_argument("bad option value");
  return o;
}

void print(const char* bench, const Options& o, const std::string& extra, const PacedResult& r, double rate_hz) {
  std::printf(
      "{\"bench\":\"%s\",%s\"url\":\"%s\",\"bytes\":%zu,\"rate_hz\":%.0f,\"send_per_s\":%.0f,\"sent\":%zu,"
      "\"received\":%zu,\"lost\":%llu,\"send_failed\":%llu,\"rejected\":%llu,\"p50_us\":%.1f,\"p90_us\":%.1f,"
      "\"p99_us\":%.1f,\"max_us\":%.1f}\n",
      bench, extra.c_str(), o.url.c_str(), r.bytes, rate_hz, r.send_per_s, r.sent, r.received,
      static_cast<unsigned long long>(r.lost), static_cast<unsigned long long>(r.send_failed),
      static_cast<unsigned long long>(r.rejected), r.p50_us, r.p90_us, r.p99_us, r.max_us);
  std::fflush(stdout);
}

void print(const char* bench, const Options& o, const std::string& extra, const BurstResult& r) {
  std::printf(
      "{\"bench\":\"%s\",%s\"url\":\"%s\",\"bytes\":%zu,\"sent\":%zu,\"received\":%llu,\"send_failed\":%llu,"
      "\"send_msgs_per_s\":%.0f,\"recv_msgs_per_s\":%.0f,\"loss\":%.4f}\n",
      bench, extra.c_str(), o.url.c_str(), r.bytes, r.sent, static_cast<unsigned long long>(r.received),
      static_cast<unsigned long long>(r.send_failed), r.send_per_s, r.recv_per_s, r.loss);
  std::fflush(stdout);
}

/// dualposed --lcm URL publishing `topics`, returned once its status is heard on LCM.
ChildProcess start_service(const Options& o, const std::string& dualposed, const std::string& topics,
                           bool liblcm_input) {
  ChildProcess::Options po;
  if (liblcm_input) po.env.emplace_back("DUALPOSE_LCM_INPUT", "liblcm");
  po.stdin_path = "/dev/null";
  po.stderr_path = "/tmp/dualpose_lcm_bridge_bench.dualposed.log";
  if (!std::getenv("CYCLONEDDS_URI"))
    po.env.emplace_back("CYCLONEDDS_URI", "file://" DUALPOSE_SOURCE_DIR "/deploy/cyclonedds-loopback.xml");
  ChildProcess p(
      {dualposed, "--domain", std::to_string(o.domain), "--lcm", o.url, "--topics", topics, "--log-level", "warn"}, po);
  dl::Lcm lcm(o.url);
  bool heard = false;
  dl::Subscriber<dualpose::service_status_t> status(
      lcm, [&](const dualpose::service_status_t&, std::int64_t) { heard = true; });
  const auto deadline = Clock::now() + 20s;
  while (!heard && Clock::now() < deadline) lcm.handle(50ms);
  if (!heard) throw std::runtime_error("dualposed never published its status (see " + po.stderr_path + ")");
  return p;
}

constexpr const char* kAllTopics = "dual_quaternion,dual_tensor,position_quaternion,rodrigues,screw";

/// One service variant: which binary, which topics, and the message the latency is measured to.
struct Variant {
  std::string label;  // "own socket", "liblcm input" (DUALPOSE_LCM_INPUT=liblcm) or "baseline"
  std::string dualposed;
  bool all_topics = false;
  bool liblcm_input = false;
  std::string extra() const {
    return "\"service\":\"" + label + "\",\"topics\":\"" + (all_topics ? "all" : "dual_quaternion") +
           "\",\"measured\":\"" + (all_topics ? "screw" : "dual_quaternion") + "\",";
  }
};

template <class Msg>
PacedResult through(const Options& o, const Variant& v, double rate_hz, int warmup, int count) {
  ChildProcess service = start_service(o, v.dualposed, v.all_topics ? kAllTopics : "dual_quaternion", v.liblcm_input);
  const PacedResult r = paced_run<Msg>(o.url, std::string(dl::kTwistChannel), std::string(dl::default_channel<Msg>()),
                                       "lat", warmup, count, rate_hz);
  if (service.stop(5s) != 0) std::fprintf(stderr, "dualposed did not exit cleanly\n");
  return r;
}

PacedResult through(const Options& o, const Variant& v, double rate_hz, int warmup, int count) {
  return v.all_topics ? through<dualpose::screw_pose_t>(o, v, rate_hz, warmup, count)
                      : through<dualpose::dual_quaternion_pose_t>(o, v, rate_hz, warmup, count);
}

template <class Msg>
void burst_through(const Options& o, const Variant& v) {
  ChildProcess service = start_service(o, v.dualposed, v.all_topics ? kAllTopics : "dual_quaternion", v.liblcm_input);
  print("lcm_bridge_throughput", o, v.extra(),
        burst_run<Msg>(o.url, std::string(dl::kTwistChannel), std::string(dl::default_channel<Msg>()), "burst",
                       static_cast<std::size_t>(o.burst)));
  if (service.stop(5s) != 0) std::fprintf(stderr, "dualposed did not exit cleanly\n");
}

/// One interleaved round of variant `v`: the service's stream at once with one raw hop's, then
/// (one parameterization) with two raw hops' through dualpose_lcm_relay, literally.
template <class Msg>
void interleaved_through(const Options& o, const Variant& v, int round) {
  ChildProcess service = start_service(o, v.dualposed, v.all_topics ? kAllTopics : "dual_quaternion", v.liblcm_input);
  const std::string head = "\"round\":" + std::to_string(round) + "," + v.extra();
  const auto report = [&](const char* path, const InterleavedResult& r, double hops) {
    print("lcm_interleaved_latency", o, head + "\"path\":\"" + path + "\",", r.a, o.rate_hz);
    print("lcm_interleaved_latency", o, head + "\"path\":\"through dualposed\",", r.b, o.rate_hz);
    std::printf(
        "{\"bench\":\"lcm_interleaved_ratio\",%s\"baseline\":\"%s\",\"p50_over_two_raw_hops\":%.3f,"
        "\"p99_over_two_raw_hops\":%.3f}\n",
        head.c_str(), path, r.b.p50_us / (hops * r.a.p50_us), r.b.p99_us / (hops * r.a.p99_us));
    std::fflush(stdout);
  };
  const std::string twists(dl::kTwistChannel), poses(dl::default_channel<Msg>());
  report("raw LCM (one hop) x 2",
         interleaved_run<dualpose::twist_t, Msg>(o.url, kRawChannel, kRawChannel, twists, poses, o.warmup, o.count,
                                                 o.rate_hz),
         2.0);
  if (!v.all_topics) {
    ChildProcess::Options po;
    po.stdin_path = "/dev/null";
    ChildProcess relay({o.relay, o.url, kRelayIn, kRelayOut}, po);
    std::this_thread::sleep_for(300ms);  // its subscription joins the group
    report("two raw hops (dualpose_lcm_relay)",
           interleaved_run<dualpose::twist_t, Msg>(o.url, kRelayIn, kRelayOut, twists, poses, o.warmup, o.count,
                                                   o.rate_hz),
           1.0);
    if (relay.stop(5s) != 0) std::fprintf(stderr, "dualpose_lcm_relay did not exit cleanly\n");
  }
  if (service.stop(5s) != 0) std::fprintf(stderr, "dualposed did not exit cleanly\n");
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o = parse(argc, argv);
    std::vector<Variant> variants;
    for (const bool all : {false, true}) {
      variants.push_back({"own socket", o.dualposed, all, false});
      variants.push_back({"liblcm input", o.dualposed, all, true});
      if (!o.baseline.empty()) variants.push_back({"baseline", o.baseline, all, false});
    }
    for (int round = 1; round <= o.rounds; ++round) {
      const std::string r = "\"round\":" + std::to_string(round) + ",";
      print("lcm_raw_latency", o, r,
            paced_run<dualpose::twist_t>(o.url, kRawChannel, kRawChannel, "arm", o.warmup, o.count, o.rate_hz),
            o.rate_hz);
      for (const Variant& v : variants)
        print("lcm_bridge_latency", o, r + v.extra(), through(o, v, o.rate_hz, o.warmup, o.count), o.rate_hz);
    }
    print("lcm_raw_throughput", o, "",
          burst_run<dualpose::twist_t>(o.url, kRawChannel, kRawChannel, "arm", static_cast<std::size_t>(o.burst)));
    for (const Variant& v : variants)
      v.all_topics ? burst_through<dualpose::screw_pose_t>(o, v)
                   : burst_through<dualpose::dual_quaternion_pose_t>(o, v);
    for (const double hz : o.sweep_hz) {
      const int n = std::max(1000, static_cast<int>(hz * o.sweep_s));
      print("lcm_raw_paced", o, "", paced_run<dualpose::twist_t>(o.url, kRawChannel, kRawChannel, "arm", 0, n, hz), hz);
      for (const Variant& v : variants)
        if (!v.all_topics) print("lcm_bridge_paced", o, v.extra(), through(o, v, hz, 0, n), hz);
    }
    for (int round = 1; round <= o.interleaved; ++round)
      for (const Variant& v : variants)
        v.all_topics ? interleaved_through<dualpose::screw_pose_t>(o, v, round)
                     : interleaved_through<dualpose::dual_quaternion_pose_t>(o, v, round);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dualpose_lcm_bridge_bench: %s\n", e.what());
    return 2;
  }
}
