// dualpose_soak: the meter of the soak (tools/soak.sh runs it). It subscribes to
// every pose stream dualposed publishes, on DDS (each <prefix>pose/<kind> topic, Rodrigues per
// order) and on LCM (each DUALPOSE_POSE_* channel), counts every pose of every body against the
// samples the senders (`dualpose send --count K`) wrote, measures twist stamped -> pose received
// latency per interval for each transport, and samples dualposed's VmRSS once a second.
//
//   dualpose_soak --group soak-dds:50 --group soak-lcm:50 --count 300000 --service-pid PID
//                 [--duration S] [--interval S] [--warmup S] [--max-rss-growth-mib M]
//                 [--rodrigues-orders 1,2] [--lcm-url URL] [--domain D] [--prefix P]
//
// A group NAME:N is the bodies NAME-0 .. NAME-(N-1) (what `dualpose send --name NAME --bodies N`
// names them), each sent with seq 1..K. Prints "ready" on stderr once every DDS pose topic is
// matched (start the senders then); SIGUSR1 says the senders are done: from then on it waits until
// every stream has every body's last pose and the service has integrated every twist, at most
// --drain s. One JSON line per interval and a summary line on stdout.
//
// Loss (exit 1 if any, or if dualposed rejected a twist, or its RSS grew by more than the bound
// between the end of the warm-up and the end):
//   - twists: K x bodies sent minus what dualposed integrated (its status: received - rejected);
//   - DDS poses: the pose topics are reliable and keep-last 1 per body (docs/protocol.md, QoS), so
//     a reader is owed every body's latest pose, never a stale one, but not every intermediate pose
//     (the next pose of the body may replace it in the writer's or the reader's history first). A
//     loss is a body whose last pose (seq K) never arrived on a topic, or a pose that arrived after
//     a later one of its body (or twice). The skipped intermediate poses are reported apart,
//     "superseded", and are not loss;
//   - LCM poses: the bridge sends every pose (no history to replace one), so every pose of seq
//     1..K that never arrived on a channel is a loss, as is a stale or repeated one.
//
#include <algorithm>
#include <array>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "dds/convert.hpp"
#include "dds/pose_subscriber.hpp"
#include "lcm/subscriber.hpp"
#include "pipeline/stats.hpp"  // pipeline/stats.hpp: the service's own latency histogram
#include "wire/limits.hpp"
#include "wire/pose_kinds.hpp"

namespace {

using namespace dualpose;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
using service::LatencyHistogram;

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::atomic<bool> g_stop{false};
std::atomic<bool> g_senders_done{false};
extern "C" void on_signal(int) { g_stop.store(true); }
extern "C" void on_senders_done(int) { g_senders_done.store(true); }

/// Bodies NAME-0 .. NAME-(count-1).
struct Group {
  std::string name;
  std::size_t count = 0;
  std::size_t first = 0;  // index of NAME-0 among all bodies
};

/// The body index of a name, or nullopt for a body of no group (another client's).
class BodyIndex {
 public:
  explicit BodyIndex(std::vector<Group> groups) : groups_(std::move(groups)) {
    for (Group& g : groups_) g.first = std::exchange(total_, total_ + g.count);
  }
  std::optional<std::size_t> operator()(std::string_view body) const noexcept {
    const std::size_t dash = body.rfind('-');
    if (dash == std::string_view::npos) return std::nullopt;
    std::size_t i = 0;
    const char* end = body.data() + body.size();
    if (std::from_chars(body.data() + dash + 1, end, i).ptr != end) return std::nullopt;
    const std::string_view stem = body.substr(0, dash);
    for (const Group& g : groups_)
      if (stem == g.name && i < g.count) return g.first + i;
    return std::nullopt;
  }
  std::size_t total() const noexcept { return total_; }

 private:
  std::vector<Group> groups_;
  std::size_t total_ = 0;
};

enum class Transport : std::uint8_t { Dds, Lcm };
constexpr std::array<const char*, 2> kTransportNames{"dds", "lcm"};

/// One pose stream of one transport (a kind; Rodrigues once per order): per body, how many poses
/// arrived in seq order, how many out of it (a seq at or below one already received), and the
/// highest seq. Written by one receive thread, read by the main thread.
class Stream {
 public:
  Stream(Transport transport, std::string name, std::size_t bodies)
      : transport_(transport), name_(std::move(name)), in_order_(bodies), out_of_order_(bodies), last_seq_(bodies) {}
  void on_pose(std::size_t body, std::uint64_t seq) noexcept {
    if (seq > last_seq_[body].load(std::memory_order_relaxed)) {
      last_seq_[body].store(seq, std::memory_order_relaxed);
      in_order_[body].fetch_add(1, std::memory_order_relaxed);
    } else {
      out_of_order_[body].fetch_add(1, std::memory_order_relaxed);
    }
  }
  Transport transport() const noexcept { return transport_; }
  const std::string& name() const noexcept { return name_; }
  std::uint64_t received() const noexcept { return sum(in_order_) + sum(out_of_order_); }
  /// Poses of seq 1..per_body that never arrived (in order).
  std::uint64_t missed(std::uint64_t per_body) const noexcept {
    std::uint64_t n = 0;
    for (const auto& c : in_order_) n += per_body - std::min<std::uint64_t>(per_body, c.load());
    return n;
  }
  /// Bodies whose last pose (seq per_body) has not arrived.
  std::uint64_t without_last(std::uint64_t per_body) const noexcept {
    std::uint64_t n = 0;
    for (const auto& s : last_seq_) n += s.load(std::memory_order_relaxed) < per_body ? 1 : 0;
    return n;
  }
  std::uint64_t out_of_order() const noexcept { return sum(out_of_order_); }
  /// The loss of this stream (see the header): over DDS (keep-last 1) a body whose last pose never
  /// came, over LCM (every pose is sent) every pose that never came; and any stale or repeated one.
  std::uint64_t lost(std::uint64_t per_body) const noexcept {
    return (transport_ == Transport::Dds ? without_last(per_body) : missed(per_body)) + out_of_order();
  }
  /// DDS only: intermediate poses a keep-last-1 reader may skip (replaced by the body's next one).
  std::uint64_t superseded(std::uint64_t per_body) const noexcept {
    return transport_ == Transport::Dds ? missed(per_body) - without_last(per_body) : 0;
  }

 private:
  static std::uint64_t sum(const std::vector<std::atomic<std::uint64_t>>& v) noexcept {
    std::uint64_t n = 0;
    for (const auto& c : v) n += c.load(std::memory_order_relaxed);
    return n;
  }
  Transport transport_;
  std::string name_;
  std::vector<std::atomic<std::uint64_t>> in_order_, out_of_order_, last_seq_;
};

/// Latency histograms per interval and transport, indexed by the arrival's interval.
class Latencies {
 public:
  Latencies(std::size_t intervals, std::int64_t interval_ns) : interval_ns_(interval_ns), hist_(2 * intervals) {}
  void start(std::int64_t now_ns) noexcept { start_ns_.store(now_ns, std::memory_order_relaxed); }
  void record(Transport t, std::int64_t stamp_ns, std::int64_t now_ns) noexcept {
    const std::int64_t start = start_ns_.load(std::memory_order_relaxed);
    if (start == 0) return;
    const auto i = static_cast<std::size_t>(std::max<std::int64_t>(0, now_ns - start) / interval_ns_);
    const std::size_t slot = 2 * std::min(i, hist_.size() / 2 - 1) + static_cast<std::size_t>(t);
    hist_[slot].record(static_cast<std::uint64_t>(std::max<std::int64_t>(0, now_ns - stamp_ns)));
  }
  /// {count, p50, p99, p99.9} in us of interval i.
  std::array<double, 4> summary(std::size_t i, Transport t) const {
    LatencyHistogram::Snapshot now{}, zero{};
    hist_[2 * i + static_cast<std::size_t>(t)].snapshot(now);
    std::uint64_t n = 0;
    for (std::uint64_t c : now) n += c;
    return {static_cast<double>(n), LatencyHistogram::quantile(now, zero, 0.50) * 1e-3,
            LatencyHistogram::quantile(now, zero, 0.99) * 1e-3, LatencyHistogram::quantile(now, zero, 0.999) * 1e-3};
  }

 private:
  std::int64_t interval_ns_;
  std::atomic<std::int64_t> start_ns_{0};
  std::vector<LatencyHistogram> hist_;
};

/// x with one decimal, or null when there is none (NaN: no pose in the interval).
std::string json_number(double x) {
  if (!std::isfinite(x)) return "null";
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", x);
  return text;
}

/// VmRSS of a process in KiB (0 if it is gone).
std::uint64_t rss_kb(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stoull(line.substr(6));
  return 0;
}

/// CPU seconds (user + system) a process used so far, from /proc/PID/stat (0 if it is gone).
double cpu_s(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t paren = stat.rfind(')');  // the command name may hold spaces
  if (paren == std::string::npos) return 0;
  std::istringstream fields(stat.substr(paren + 2));
  std::string f;
  double ticks = 0;
  for (int i = 3; i <= 15 && fields >> f; ++i)
    if (i >= 14) ticks += std::stod(f);  // utime, stime
  return ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

/// The datagrams the kernel dropped on the UDP sockets of a process: the drops column of
/// /proc/net/udp and udp6 for the socket inodes among /proc/PID/fd. It counts a full receive
/// buffer, and also every datagram a socket filter refused (dualposed's LCM inputs refuse those of
/// other channels: every pose it publishes comes back to them).
std::uint64_t udp_drops(int pid) {
  std::vector<std::string> inodes;
  const std::string fd_dir = "/proc/" + std::to_string(pid) + "/fd/";
  for (int fd = 0; fd < 4096; ++fd) {
    char target[64];
    const ssize_t n = ::readlink((fd_dir + std::to_string(fd)).c_str(), target, sizeof target - 1);
    if (n <= 0) continue;
    const std::string_view t(target, static_cast<std::size_t>(n));
    if (t.rfind("socket:[", 0) == 0) inodes.emplace_back(t.substr(8, t.size() - 9));
  }
  std::uint64_t drops = 0;
  for (const char* table : {"/proc/net/udp", "/proc/net/udp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);  // the header
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::vector<std::string> f;
      for (std::string x; fields >> x;) f.push_back(x);
      if (f.size() >= 13 && std::find(inodes.begin(), inodes.end(), f[9]) != inodes.end())
        drops += std::stoull(f.back());
    }
  }
  return drops;
}

struct Options {
  std::vector<std::string> groups;
  std::uint64_t count = 0;
  int service_pid = 0;
  double duration_s = 0;  // 0: until every pose arrived (or SIGINT)
  double interval_s = 60;
  double warmup_s = 10;
  double max_rss_growth_mib = 16;
  double drain_s = 10;
  std::vector<int> orders{1, 2};
  std::string lcm_url{wire::kDefaultLcmUrl};
  std::optional<std::uint32_t> domain;
  std::string prefix{wire::kDefaultTopicPrefix};
};

std::vector<Group> parse_groups(const std::vector<std::string>& specs) {
  std::vector<Group> out;
  for (const std::string& s : specs) {
    const std::size_t colon = s.rfind(':');
    if (colon == std::string::npos || colon == 0) throw std::invalid_argument("--group NAME:COUNT, got " + s);
    out.push_back({s.substr(0, colon), std::stoul(s.substr(colon + 1))});
  }
  return out;
}

int run(const Options& o) {
  const BodyIndex index(parse_groups(o.groups));
  const std::size_t bodies = index.total();
  const double expected_s = o.duration_s > 0 ? o.duration_s : 3600.0;
  const auto interval_ns = static_cast<std::int64_t>(o.interval_s * 1e9);
  const std::size_t max_intervals = static_cast<std::size_t>(std::ceil((expected_s + o.drain_s) / o.interval_s)) + 2;
  Latencies latency(max_intervals, interval_ns);

  // The streams: DDS kinds, then LCM channels, Rodrigues once per order.
  std::vector<std::unique_ptr<Stream>> streams;
  auto add_streams = [&](Transport t) {
    const std::size_t first = streams.size();
    for (wire::PoseKind k : wire::kAllPoseKinds) {
      const std::string name = std::string(kTransportNames[static_cast<std::size_t>(t)]) + "/" + wire::to_string(k);
      if (k != wire::PoseKind::Rodrigues) {
        streams.push_back(std::make_unique<Stream>(t, name, bodies));
        continue;
      }
      for (int n : o.orders) streams.push_back(std::make_unique<Stream>(t, name + "-" + std::to_string(n), bodies));
    }
    return first;
  };
  const std::size_t dds_first = add_streams(Transport::Dds), lcm_first = add_streams(Transport::Lcm);
  // Stream of (kind, Rodrigues order) within a transport's block.
  auto stream_of = [&](std::size_t first, wire::PoseKind kind, int order) -> Stream* {
    std::size_t i = first;
    for (wire::PoseKind k : wire::kAllPoseKinds) {
      if (k == kind && k != wire::PoseKind::Rodrigues) return streams[i].get();
      if (k != wire::PoseKind::Rodrigues) {
        ++i;
        continue;
      }
      for (int n : o.orders) {
        if (k == kind && n == order) return streams[i].get();
        ++i;
      }
    }
    return nullptr;
  };
  std::atomic<std::uint64_t> foreign{0};
  auto on_pose = [&](Transport t, Stream* s, std::string_view body, std::int64_t stamp, std::uint64_t seq) {
    const std::int64_t now = wall_ns();
    const std::optional<std::size_t> i = index(body);
    if (!i || s == nullptr) {
      foreign.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    s->on_pose(*i, seq);
    latency.record(t, stamp, now);
  };

  // DDS: one subscriber per kind, each on Cyclone's receive thread.
  const dds::Participant participant(o.domain ? static_cast<dds_domainid_t>(*o.domain) : DDS_DOMAIN_DEFAULT);
  dds::PoseSubscriberOptions sub_options;
  sub_options.names = dds::TopicNames{o.prefix};
  std::vector<std::unique_ptr<dds::PoseSubscriber>> dds_subs;
  for (wire::PoseKind k : wire::kAllPoseKinds)
    dds_subs.push_back(
        std::make_unique<dds::PoseSubscriber>(participant, k, sub_options, [&, k](const dds::PoseMessage& m) {
          const int order = k == wire::PoseKind::Rodrigues ? std::get<dualpose_msg_RodriguesPose>(m).order : 0;
          on_pose(Transport::Dds, stream_of(dds_first, k, order), dds::body_of(m), dds::stamp_of(m), dds::seq_of(m));
        }));
  std::atomic<std::uint64_t> twists_received{0}, twists_rejected{0};
  const auto status = dds::make_status_reader(participant, sub_options.names, [&](const dualpose_msg_ServiceStatus& s) {
    twists_received.store(s.twists_received, std::memory_order_relaxed);
    twists_rejected.store(s.twists_rejected, std::memory_order_relaxed);
  });
  auto twists_integrated = [&] {
    return twists_received.load() - std::min(twists_received.load(), twists_rejected.load());
  };

  // LCM: one subscription per channel with a deep liblcm queue (its default of 30 drops bursts),
  // dispatched on a thread of its own.
  lcm::Lcm lcm_handle(o.lcm_url);
  constexpr int kQueue = 1 << 16;
  auto lcm_pose = [&](wire::PoseKind k) {
    return [&, k](const auto& m, std::int64_t) {
      int order = 0;
      if constexpr (requires { m.order; }) order = m.order;
      on_pose(Transport::Lcm, stream_of(lcm_first, k, order), m.body, m.stamp_ns, static_cast<std::uint64_t>(m.seq));
    };
  };
  std::atomic<std::uint64_t> lcm_refused{0};
  auto refused = [&](lcm::WireError, std::string_view) { lcm_refused.fetch_add(1, std::memory_order_relaxed); };
  lcm::Subscriber<dual_quaternion_pose_t> l1(lcm_handle, std::string(lcm::kDualQuaternionChannel),
                                             lcm_pose(wire::PoseKind::DualQuaternion), refused, kQueue);
  lcm::Subscriber<dual_tensor_pose_t> l2(lcm_handle, std::string(lcm::kDualTensorChannel),
                                         lcm_pose(wire::PoseKind::DualTensor), refused, kQueue);
  lcm::Subscriber<position_quaternion_pose_t> l3(lcm_handle, std::string(lcm::kPositionQuaternionChannel),
                                                 lcm_pose(wire::PoseKind::PositionQuaternion), refused, kQueue);
  lcm::Subscriber<rodrigues_pose_t> l4(lcm_handle, std::string(lcm::kRodriguesChannel),
                                       lcm_pose(wire::PoseKind::Rodrigues), refused, kQueue);
  lcm::Subscriber<screw_pose_t> l5(lcm_handle, std::string(lcm::kScrewChannel), lcm_pose(wire::PoseKind::Screw),
                                   refused, kQueue);
  std::atomic<bool> lcm_stop{false};
  std::thread lcm_thread([&] {
    while (!lcm_stop.load(std::memory_order_relaxed)) lcm_handle.handle(100ms);
  });

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGUSR1, on_senders_done);
  for (const auto& s : dds_subs)
    if (!s->wait_for_writers(1, 30s)) {
      std::fprintf(stderr, "soak: no pose writer matched in 30 s (is dualposed running?)\n");
      lcm_stop = true;
      lcm_thread.join();
      return 1;
    }
  std::fprintf(stderr, "ready: %zu bodies, %zu streams\n", bodies, streams.size());

  // Until the senders are done (SIGUSR1) and then every stream has every body's last pose and the
  // service has integrated every twist, or --drain s more; RSS and the service's count once a second.
  const std::uint64_t expected_twists = o.count * bodies;
  auto complete = [&] {
    for (const auto& s : streams)
      if (s->without_last(o.count) > 0) return false;
    return twists_integrated() >= expected_twists;
  };
  auto any_pose = [&] {
    for (const auto& s : streams)
      if (s->received() > 0) return true;
    return false;
  };
  while (!g_stop && !any_pose()) std::this_thread::sleep_for(1ms);
  const auto start = Clock::now();
  latency.start(wall_ns());
  std::vector<std::uint64_t> rss_by_second, twists_by_second;
  std::uint64_t rss_warm = 0;
  // Senders that never finish (killed, or far behind): the run ends anyway, at twice the duration.
  const auto hard_deadline =
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(2 * expected_s + o.drain_s));
  std::optional<Clock::time_point> drain_deadline;
  auto next_sample = start;
  while (!g_stop && Clock::now() < hard_deadline) {
    if (g_senders_done && !drain_deadline)
      drain_deadline =
          Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.drain_s));
    if (drain_deadline && (complete() || Clock::now() >= *drain_deadline)) break;
    std::this_thread::sleep_until(std::min(next_sample + 1s, drain_deadline.value_or(hard_deadline)));
    if (Clock::now() < next_sample + 1s) continue;
    next_sample += 1s;
    rss_by_second.push_back(rss_kb(o.service_pid));
    twists_by_second.push_back(twists_integrated());
    if (rss_warm == 0 && std::chrono::duration<double>(Clock::now() - start).count() >= o.warmup_s)
      rss_warm = rss_by_second.back();
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  const std::uint64_t rss_end = rss_kb(o.service_pid);
  std::this_thread::sleep_for(1500ms);  // the service's next status, with its final counters
  const std::uint64_t service_udp_drops = udp_drops(o.service_pid), meter_udp_drops = udp_drops(::getpid());
  const double service_cpu = cpu_s(o.service_pid), meter_cpu = cpu_s(::getpid());
  lcm_stop = true;
  lcm_thread.join();
  if (rss_warm == 0 && !rss_by_second.empty()) rss_warm = rss_by_second.front();

  // Per interval: latency per transport, the twists the service integrated in it, the RSS at its end.
  const std::size_t intervals = std::min(max_intervals, static_cast<std::size_t>(std::ceil(elapsed / o.interval_s)));
  for (std::size_t i = 0; i < intervals; ++i) {
    const double from_s = static_cast<double>(i) * o.interval_s;
    const double to_s = std::min(elapsed, from_s + o.interval_s);
    auto at = [&](const std::vector<std::uint64_t>& v, double t) -> std::uint64_t {
      const std::size_t k = std::min(v.size(), static_cast<std::size_t>(t));
      return k ? v[k - 1] : 0;
    };
    const std::uint64_t twists =
        (i + 1 == intervals ? twists_integrated() : at(twists_by_second, to_s)) - at(twists_by_second, from_s);
    std::printf(
        "{\"mode\":\"soak_interval\",\"interval\":%zu,\"from_s\":%.1f,\"to_s\":%.1f,\"rss_kb\":%llu,\"twists\":%llu", i,
        from_s, to_s, static_cast<unsigned long long>(at(rss_by_second, to_s)),
        static_cast<unsigned long long>(twists));
    for (Transport t : {Transport::Dds, Transport::Lcm}) {
      const auto s = latency.summary(i, t);
      std::printf(",\"%s\":{\"poses\":%.0f,\"p50_us\":%s,\"p99_us\":%s,\"p999_us\":%s}",
                  kTransportNames[static_cast<std::size_t>(t)], s[0], json_number(s[1]).c_str(),
                  json_number(s[2]).c_str(), json_number(s[3]).c_str());
    }
    std::printf("}\n");
  }
  std::array<std::uint64_t, 2> lost{}, superseded{};
  std::uint64_t disordered = 0;
  std::string per_stream;
  for (const auto& s : streams) {
    lost[static_cast<std::size_t>(s->transport())] += s->lost(o.count);
    superseded[static_cast<std::size_t>(s->transport())] += s->superseded(o.count);
    disordered += s->out_of_order();
    char line[320];
    std::snprintf(
        line, sizeof line,
        "%s{\"stream\":\"%s\",\"received\":%llu,\"lost\":%llu,\"superseded\":%llu,"
        "\"without_last\":%llu,\"out_of_order\":%llu}",
        per_stream.empty() ? "" : ",", s->name().c_str(), static_cast<unsigned long long>(s->received()),
        static_cast<unsigned long long>(s->lost(o.count)), static_cast<unsigned long long>(s->superseded(o.count)),
        static_cast<unsigned long long>(s->without_last(o.count)), static_cast<unsigned long long>(s->out_of_order()));
    per_stream += line;
  }
  const std::uint64_t integrated = twists_integrated();
  const std::uint64_t twists_lost = expected_twists - std::min(expected_twists, integrated);
  const double growth_mib = (static_cast<double>(rss_end) - static_cast<double>(rss_warm)) / 1024.0;
  const bool pass = twists_lost == 0 && lost[0] == 0 && lost[1] == 0 && twists_rejected.load() == 0 &&
                    lcm_refused.load() == 0 && growth_mib <= o.max_rss_growth_mib;
  std::printf(
      "{\"mode\":\"soak\",\"bodies\":%zu,\"per_body\":%llu,\"streams\":%zu,\"elapsed_s\":%.1f,"
      "\"twists_sent\":%llu,\"twists_integrated\":%llu,\"twists_lost\":%llu,\"dds_poses_lost\":%llu,"
      "\"dds_poses_superseded\":%llu,\"lcm_poses_lost\":%llu,\"out_of_order\":%llu,\"foreign\":%llu,"
      "\"lcm_refused\":%llu,\"service_twists_received\":%llu,\"service_twists_rejected\":%llu,\"rss_warm_kb\":%llu,"
      "\"rss_end_kb\":%llu,\"service_cpu_s\":%.1f,\"meter_cpu_s\":%.1f,\"service_udp_drops\":%llu,\"meter_udp_drops\":%"
      "llu,\"rss_growth_mib\":%.2f,\"max_rss_"
      "growth_mib\":%.1f,\"pass\":%s,\"per_stream\":[%s]}\n",
      bodies, static_cast<unsigned long long>(o.count), streams.size(), elapsed,
      static_cast<unsigned long long>(expected_twists), static_cast<unsigned long long>(integrated),
      static_cast<unsigned long long>(twists_lost), static_cast<unsigned long long>(lost[0]),
      static_cast<unsigned long long>(superseded[0]), static_cast<unsigned long long>(lost[1]),
      static_cast<unsigned long long>(disordered), static_cast<unsigned long long>(foreign.load()),
      static_cast<unsigned long long>(lcm_refused.load()), static_cast<unsigned long long>(twists_received.load()),
      static_cast<unsigned long long>(twists_rejected.load()), static_cast<unsigned long long>(rss_warm),
      static_cast<unsigned long long>(rss_end), service_cpu, meter_cpu,
      static_cast<unsigned long long>(service_udp_drops), static_cast<unsigned long long>(meter_udp_drops), growth_mib,
      o.max_rss_growth_mib, pass ? "true" : "false", per_stream.c_str());
  std::fflush(stdout);
  return pass ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dualpose_soak: counts every pose of every stream of dualposed, latency per interval, RSS"};
  Options o;
  app.add_option("--group", o.groups, "NAME:N, the bodies NAME-0 .. NAME-(N-1) (repeatable)")->required();
  app.add_option("--count", o.count, "Samples per body the senders write (seq 1..K)")->required();
  app.add_option("--service-pid", o.service_pid, "dualposed's pid (VmRSS)")->required();
  app.add_option("--duration", o.duration_s, "Expected seconds of traffic (the run ends at most --drain later)");
  app.add_option("--interval", o.interval_s, "Seconds per latency row")->capture_default_str();
  app.add_option("--warmup", o.warmup_s, "Seconds before the RSS reference sample")->capture_default_str();
  app.add_option("--drain", o.drain_s, "Seconds past --duration to wait for late poses")->capture_default_str();
  app.add_option("--max-rss-growth-mib", o.max_rss_growth_mib, "RSS growth that fails the soak")->capture_default_str();
  app.add_option("--rodrigues-orders", o.orders, "dualposed's dds.rodrigues_orders")->delimiter(',');
  app.add_option("--lcm-url", o.lcm_url, "LCM URL")->capture_default_str();
  app.add_option("--domain", o.domain, "DDS domain id");
  app.add_option("--prefix", o.prefix, "Topic prefix")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dualpose_soak: %s\n", e.what());
    return 2;
  }
}
