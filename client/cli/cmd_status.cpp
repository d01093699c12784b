// dualpose status [--domain D] [--prefix P] [--instance NAME] [--count K] [--timeout S]
//
// Prints what each running dualposed reports once a status period, one JSON line per report:
//   {"instance":..,"stamp_ns":..,"status":{ServiceStatus2's numbers},"counters":{name:value,...}}
// from <prefix>status2 and <prefix>status/counters (docs/protocol.md §DDS), which the service
// writes together, under one stamp; a report is printed once both halves are in. Transient-local:
// each running instance's latest report comes at once.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "cli/commands.hpp"
#include "cli/transport.hpp"
#include "dds/convert.hpp"
#include "dds/entity.hpp"
#include "dds/pose_subscriber.hpp"
#include "json/json_fwd.hpp"
#include "process/stop_signal.hpp"

namespace dualpose::cli {

namespace {

struct StatusOptions {
  std::optional<std::uint32_t> domain;
  std::string prefix{wire::kDefaultTopicPrefix};
  std::string instance;     ///< only this instance; empty: every instance
  std::uint64_t count = 0;  ///< exit after this many reports; 0: no limit
  double timeout_s = 0.0;   ///< exit after this long; 0: no limit
};

json::Json status_json(const dualpose_msg_ServiceStatus2& s) {
  // JSON has no NaN: a period without samples has no latency (null).
  const auto latency = [](double us) { return std::isnan(us) ? json::Json(nullptr) : json::Json(us); };
  return json::Json{{"bodies", s.bodies},
                    {"twists_received", s.twists_received},
                    {"twists_rejected", s.twists_rejected},
                    {"poses_published", s.poses_published},
                    {"latency_p50_us", latency(s.latency_p50_us)},
                    {"latency_p99_us", latency(s.latency_p99_us)},
                    {"gap_resets", s.gap_resets},
                    {"session_restarts", s.session_restarts},
                    {"clock_resets", s.clock_resets},
                    {"reordered", s.reordered},
                    {"writer_replaced", s.writer_replaced},
                    {"set_pose_applied", s.set_pose_applied},
                    {"set_pose_rewound", s.set_pose_rewound},
                    {"set_pose_too_old", s.set_pose_too_old},
                    {"set_pose_rejected", s.set_pose_rejected}};
}

json::Json counters_json(const dualpose_msg_ServiceCounters& m) {
  json::Json out = json::Json::object();
  const std::uint32_t n = std::min<std::uint32_t>(m.count, static_cast<std::uint32_t>(std::size(m.counters)));
  for (std::uint32_t i = 0; i < n; ++i) {
    const dualpose_msg_Counter& c = m.counters[i];
    out[std::string(c.name, ::strnlen(c.name, sizeof c.name))] = c.value;
  }
  return out;
}

/// The two halves of the reports, matched by instance and stamp as they arrive (Cyclone's threads).
class Reports {
 public:
  explicit Reports(std::string instance) : instance_(std::move(instance)) {}
  void add(const dualpose_msg_ServiceStatus2& m) { add(dds::key_view(m.instance), m.stamp_ns, status_json(m), true); }
  void add(const dualpose_msg_ServiceCounters& m) {
    add(dds::key_view(m.instance), m.stamp_ns, counters_json(m), false);
  }
  /// The next whole report, waiting at most `timeout`.
  std::optional<json::Json> next(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    if (!arrived_.wait_for(lock, timeout, [this] { return !ready_.empty(); })) return std::nullopt;
    json::Json line = std::move(ready_.begin()->second);
    ready_.erase(ready_.begin());
    return line;
  }

 private:
  struct Half {
    std::optional<json::Json> status, counters;
  };
  void add(std::string_view instance, std::int64_t stamp_ns, json::Json part, bool is_status) {
    if (!instance_.empty() && instance != instance_) return;
    {
      std::lock_guard lock(mutex_);
      const auto key = std::make_pair(std::string(instance), stamp_ns);
      Half& h = pending_[key];
      (is_status ? h.status : h.counters) = std::move(part);
      if (!h.status || !h.counters) return;
      ready_.emplace(sequence_++, json::Json{{"instance", key.first},
                                             {"stamp_ns", stamp_ns},
                                             {"status", std::move(*h.status)},
                                             {"counters", std::move(*h.counters)}});
      // A half whose other half never came (a reader's keep-last let it go) is older than this one.
      for (auto it = pending_.begin(); it != pending_.end();)
        it = it->first.first == key.first && it->first.second <= stamp_ns ? pending_.erase(it) : std::next(it);
    }
    arrived_.notify_one();
  }

  std::string instance_;
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::map<std::pair<std::string, std::int64_t>, Half> pending_;
  std::map<std::uint64_t, json::Json> ready_;  // by arrival
  std::uint64_t sequence_ = 0;
};

int run_status(const StatusOptions& o) {
  using Clock = std::chrono::steady_clock;
  const dds::Participant participant(o.domain ? static_cast<dds_domainid_t>(*o.domain) : DDS_DOMAIN_DEFAULT);
  const dds::TopicNames names{o.prefix};
  Reports reports(o.instance);
  // Both readers hand their samples to `reports` on Cyclone's threads; declared after it, they go first.
  const auto status2 = dds::make_status2_reader(participant, names, [&](const auto& m) { reports.add(m); });
  const auto counters = dds::make_counters_reader(participant, names, [&](const auto& m) { reports.add(m); });
  const auto deadline =
      o.timeout_s > 0
          ? Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.timeout_s))
          : Clock::time_point::max();
  std::uint64_t printed = 0;
  while (!process::stop_requested() && Clock::now() < deadline) {
    const std::optional<json::Json> line = reports.next(std::chrono::milliseconds(100));
    if (!line) continue;
    std::cout << line->dump() << '\n' << std::flush;
    if (o.count != 0 && ++printed >= o.count) return 0;
  }
  if (o.count != 0 && !process::stop_requested()) {
    std::fprintf(stderr, "dualpose status: %llu of %llu reports before the timeout\n",
                 static_cast<unsigned long long>(printed), static_cast<unsigned long long>(o.count));
    return 1;
  }
  return 0;
}

}  // namespace

void register_status(CLI::App& app) {
  auto options = std::make_shared<StatusOptions>();
  CLI::App* sub = app.add_subcommand(
      "status", "Print each running dualposed's status and counters as JSON lines, one a status period (DDS)");
  add_domain_option(*sub, options->domain);
  sub->add_option("--prefix", options->prefix, "Topic prefix")->capture_default_str();
  sub->add_option("--instance", options->instance, "Only this instance (dds.instance)");
  sub->add_option("--count", options->count, "Exit after K reports (status 1 if --timeout comes first)");
  sub->add_option("--timeout", options->timeout_s, "Exit after S seconds")->check(CLI::NonNegativeNumber);
  sub->callback([options] {
    process::install_stop_handlers();
    if (const int status = run_status(*options)) throw CLI::RuntimeError(status);
  });
}

}  // namespace dualpose::cli
