// dualpose_lcm_send_bench (issue 22, item 1): the LCM bridge's sustained pose output, datagrams per
// second, beside a bare liblcm publisher of the same messages, in the same run and on the same URL.
//   bash tools/netns.sh build/bin/dualpose_lcm_send_bench [--url URL] [--seconds S] [--rounds N]
// Each round, one after the other, each for --seconds:
//   raw liblcm       one thread encodes and lcm_publish()es the six pose messages of an update (the
//                    kinds and Rodrigues orders 1, 2 the bridge sends), update after update;
//   bridge, batched  a real LcmBridge (its thread, ring, conversions, encode) fed pose updates by a
//                    producer thread that keeps the ring half full; the poses of a drain leave with
//                    sendmmsg on the bridge's own socket (the default on udpm://);
//   bridge, liblcm   the same bridge with lcm_publish per message (DUALPOSE_LCM_OUTPUT=liblcm).
// A receiver thread, a plain UDP socket joined to the group, counts every datagram that arrives
// (what the senders sent and the kernel delivered to one reader). Before the rounds, the issue's
// baseline figure: lcm_raw_throughput's burst (bench/lcm_raw.cpp, one twist_t after another).
// One JSON object a line: datagrams sent and received per second, and the sending side's CPU per
// datagram: the process's CPU less the receiver thread's and, for the bridge, the producer's
// (each thread's own CPU clock), so the sender's syscalls and the kernel's delivery are in it.
#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>

#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "lcm/convert.hpp"
#include "lcm_bench.hpp"
#include "lcm_transport/lcm_bridge.hpp"
#include "pipeline/pipeline.hpp"

namespace {

using namespace dualpose::bench;
namespace ds = dualpose::service;

struct Options : RunOptions {
  double seconds = 3.0;
  int rounds = 3;
};

Options parse(int argc, char** argv) {
  Options o;
  o.burst = 50000;
  parse_options(argc, argv, o, [&o](std::string_view flag, const std::string& value) {
    if (flag == "--seconds")
      o.seconds = std::stod(value);
    else if (flag == "--rounds")
      o.rounds = std::stoi(value);
    else
      return false;
    return true;
  });
  if (o.seconds <= 0 || o.rounds < 1) throw std::invalid_argument("bad option value");
  return o;
}

double cpu_s(clockid_t clock) {
  timespec t{};
  ::clock_gettime(clock, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
double process_cpu_s() { return cpu_s(CLOCK_PROCESS_CPUTIME_ID); }
double thread_cpu_s() { return cpu_s(CLOCK_THREAD_CPUTIME_ID); }

/// Counts every datagram that reaches a socket joined to the URL's group (its own thread).
class DatagramCounter {
 public:
  explicit DatagramCounter(const ds::UdpmEndpoint& e) : socket_(e, 0, "counter") {
    socket_.set(SOL_SOCKET, SO_REUSEADDR, 1, "SO_REUSEADDR");
    socket_.set(SOL_SOCKET, SO_RCVBUF, 8 << 20, "SO_RCVBUF");
    const timeval tick{0, 20000};  // how soon the thread sees stop_
    if (::setsockopt(socket_.fd(), SOL_SOCKET, SO_RCVTIMEO, &tick, sizeof(tick)) < 0)
      ds::throw_udpm_error("SO_RCVTIMEO", e);
    socket_.bind_port();
    thread_ = std::thread([this] { run(); });
  }
  ~DatagramCounter() {
    stop_ = true;
    thread_.join();
  }
  DatagramCounter(const DatagramCounter&) = delete;
  DatagramCounter& operator=(const DatagramCounter&) = delete;
  std::uint64_t count() const { return count_.load(std::memory_order_relaxed); }
  /// The receiving thread's CPU seconds so far (updated after each read).
  double cpu_s() const { return cpu_s_.load(std::memory_order_relaxed); }

 private:
  void run() {
    constexpr unsigned kN = 64;
    std::vector<std::uint8_t> buf(kN * 512);
    std::array<mmsghdr, kN> msgs{};
    std::array<iovec, kN> iov{};
    while (!stop_) {
      for (unsigned i = 0; i < kN; ++i) {
        iov[i] = {buf.data() + i * 512, 512};
        msgs[i] = {};
        msgs[i].msg_hdr.msg_iov = &iov[i];
        msgs[i].msg_hdr.msg_iovlen = 1;
      }
      const int r = ::recvmmsg(socket_.fd(), msgs.data(), kN, MSG_WAITFORONE, nullptr);
      if (r > 0) count_.fetch_add(static_cast<std::uint64_t>(r), std::memory_order_relaxed);
      cpu_s_.store(thread_cpu_s(), std::memory_order_relaxed);
    }
  }
  ds::UdpSocket socket_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<double> cpu_s_{0};
  std::thread thread_;
};

dualpose::Pose pose_at(double k) {
  return dualpose::Pose::from_rotation_position(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d(0.3, -0.2, 0.9).normalized())),
      Eigen::Vector3d(k, -k, 0.5 * k));
}

struct Result {
  std::uint64_t sent = 0, failed = 0, received = 0;
  double seconds = 0, cpu_s = 0;
};

void print(const char* run, int round, const Options& o, const Result& r, std::size_t per_update) {
  std::printf(
      "{\"bench\":\"lcm_send_sustained\",\"round\":%d,\"run\":\"%s\",\"url\":\"%s\",\"messages_per_update\":%zu,"
      "\"seconds\":%.2f,\"sent\":%llu,\"failed\":%llu,\"received\":%llu,\"sent_per_s\":%.0f,\"received_per_s\":%.0f,"
      "\"sender_cpu_s\":%.2f,\"sender_cpu_us_per_datagram\":%.3f}\n",
      round, run, o.url.c_str(), per_update, r.seconds, static_cast<unsigned long long>(r.sent),
      static_cast<unsigned long long>(r.failed), static_cast<unsigned long long>(r.received),
      static_cast<double>(r.sent) / r.seconds, static_cast<double>(r.received) / r.seconds, r.cpu_s,
      r.sent ? 1e6 * r.cpu_s / static_cast<double>(r.sent) : 0.0);
  std::fflush(stdout);
}

/// The six messages of an update, encoded and published by one thread through liblcm.
Result raw_run(const Options& o, const DatagramCounter& counter) {
  dl::Lcm lcm(o.url);
  dualpose::dual_quaternion_pose_t dq;
  dualpose::dual_tensor_pose_t dt;
  dualpose::position_quaternion_pose_t pq;
  dualpose::rodrigues_pose_t r1, r2;
  dualpose::screw_pose_t sc;
  dl::EncodeBuffer buf{};
  Result r;
  const std::uint64_t received0 = counter.count();
  const double cpu0 = process_cpu_s(), counter_cpu0 = counter.cpu_s();
  const std::int64_t t0 = now_ns(), end = t0 + static_cast<std::int64_t>(o.seconds * 1e9);
  const auto publish = [&](const auto& msg) {
    const std::size_t n = dl::encode(msg, buf);
    (n > 0 && lcm.publish(dl::default_channel<std::decay_t<decltype(msg)>>().data(), std::span(buf.data(), n))
         ? r.sent
         : r.failed)++;
  };
  const dualpose::Pose p = pose_at(1.0);
  for (std::uint64_t seq = 1; now_ns() < end; ++seq) {
    const dl::PoseHeader h{"body-0", now_ns(), seq};
    dl::to_wire(h, p, dq), publish(dq);
    dl::to_wire(h, p, dt), publish(dt);
    dl::to_wire(h, p, pq), publish(pq);
    dl::to_wire(h, p, dualpose::cayley_order(1), r1), publish(r1);
    dl::to_wire(h, p, dualpose::cayley_order(2), r2), publish(r2);
    dl::to_wire(h, p, sc), publish(sc);
  }
  r.seconds = static_cast<double>(now_ns() - t0) / 1e9;
  r.cpu_s = process_cpu_s() - cpu0 - (counter.cpu_s() - counter_cpu0);
  std::this_thread::sleep_for(200ms);  // the last datagrams reach the counter
  r.received = counter.count() - received0;
  return r;
}

/// A real LcmBridge fed pose updates as fast as it sends them, for o.seconds.
Result bridge_run(const Options& o, bool own_output, const DatagramCounter& counter, std::size_t& per_update) {
  auto log = std::make_shared<spdlog::logger>("bench", std::make_shared<spdlog::sinks::null_sink_mt>());
  ds::LcmBridgeOptions bo;
  bo.url = o.url;
  bo.udpm_own_output = own_output;
  ds::LcmBridge bridge(bo, log);
  const dualpose::IntegratorConfig config{};
  const dualpose::HistoryConfig history{};
  ds::Pipeline pipeline(config, history, 100, std::vector<ds::PoseSink*>{&bridge.sink()}, log, 1'000'000'000);
  bridge.start(pipeline);
  constexpr std::size_t kBodies = 100;
  std::vector<ds::BodyName> names(kBodies);
  std::vector<dualpose::Pose> poses;
  for (std::size_t i = 0; i < kBodies; ++i) {
    std::snprintf(names[i].data, sizeof(names[i].data), "body-%zu", i);
    poses.push_back(pose_at(static_cast<double>(i)));
  }
  const std::size_t in_flight = bo.ring_capacity / 2;  // updates the producer lets wait in the ring
  // One update first, to learn how many messages the bridge makes of it.
  bridge.sink().publish(ds::PoseUpdate{names[0], now_ns(), 1, poses[0]});
  while (bridge.counters().messages_published.load() == 0) std::this_thread::sleep_for(1ms);
  std::this_thread::sleep_for(20ms);
  per_update = bridge.counters().messages_published.load();
  Result r;
  const std::uint64_t published0 = bridge.counters().messages_published.load();
  const std::uint64_t failed0 = bridge.counters().publish_failed.load();
  const std::uint64_t received0 = counter.count();
  const double cpu0 = process_cpu_s(), counter_cpu0 = counter.cpu_s(), producer_cpu0 = thread_cpu_s();
  const std::int64_t t0 = now_ns(), end = t0 + static_cast<std::int64_t>(o.seconds * 1e9);
  std::uint64_t pushed = 0;
  for (std::uint64_t seq = 2; now_ns() < end; ++seq) {
    const std::uint64_t done = (bridge.counters().messages_published.load(std::memory_order_relaxed) - published0) /
                               std::max<std::size_t>(per_update, 1);
    if (pushed - done >= in_flight) {
      std::this_thread::sleep_for(20us);
      continue;
    }
    for (std::size_t i = 0; i < kBodies; ++i, ++pushed)
      bridge.sink().publish(ds::PoseUpdate{names[i], now_ns(), seq, poses[i]});
  }
  // The window closes when what was pushed has left (or was refused): the ring's backlog counts.
  const auto left = [&] {
    return bridge.counters().messages_published.load() - published0 + bridge.counters().publish_failed.load() - failed0;
  };
  const std::int64_t give_up = now_ns() + 10'000'000'000;
  while (left() + bridge.poses_dropped() * per_update < pushed * per_update && now_ns() < give_up)
    std::this_thread::sleep_for(50us);
  r.seconds = static_cast<double>(now_ns() - t0) / 1e9;
  r.sent = bridge.counters().messages_published.load() - published0;
  r.failed = bridge.counters().publish_failed.load() - failed0;
  r.cpu_s = process_cpu_s() - cpu0 - (counter.cpu_s() - counter_cpu0) - (thread_cpu_s() - producer_cpu0);
  bridge.stop();
  std::this_thread::sleep_for(200ms);
  r.received = counter.count() - received0;
  if (bridge.poses_dropped() != 0)
    std::fprintf(stderr, "lcm_send_bench: the bridge dropped %llu updates (ring full)\n",
                 static_cast<unsigned long long>(bridge.poses_dropped()));
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o = parse(argc, argv);
    const std::optional<ds::UdpmEndpoint> endpoint = ds::parse_udpm_url(o.url);
    if (!endpoint) throw std::invalid_argument("--url must be a udpm:// URL: " + o.url);
    {
      const BurstResult b = burst_run<dualpose::twist_t>(o.url, "DUALPOSE_BENCH_RAW", "DUALPOSE_BENCH_RAW", "arm",
                                                         static_cast<std::size_t>(o.burst));
      std::printf(
          "{\"bench\":\"lcm_raw_throughput\",\"url\":\"%s\",\"bytes\":%zu,\"sent\":%zu,\"received\":%llu,"
          "\"send_msgs_per_s\":%.0f,\"recv_msgs_per_s\":%.0f,\"loss\":%.4f}\n",
          o.url.c_str(), b.bytes, b.sent, static_cast<unsigned long long>(b.received), b.send_per_s, b.recv_per_s,
          b.loss);
    }
    const DatagramCounter counter(*endpoint);
    for (int round = 1; round <= o.rounds; ++round) {
      print("raw liblcm", round, o, raw_run(o, counter), 6);
      std::size_t per_update = 0;
      const Result batched = bridge_run(o, true, counter, per_update);
      print("bridge, batched", round, o, batched, per_update);
      const Result single = bridge_run(o, false, counter, per_update);
      print("bridge, liblcm", round, o, single, per_update);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dualpose_lcm_send_bench: %s\n", e.what());
    return 2;
  }
}
