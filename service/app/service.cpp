#include "app/service.hpp"

#include "app/signals.hpp"
#include "app/status_reporter.hpp"
#include "app/transports.hpp"
#include "dds/qos.hpp"
#include "flight_recorder/flight_recorder.hpp"
#include "pipeline/admission.hpp"
#include "pipeline/catch_up.hpp"
#include "pipeline/counters.hpp"
#include "pipeline/idle_expiry.hpp"
#include "pipeline/pipeline.hpp"
#include "shard/shard_coordinator.hpp"
#include "state/recovery.hpp"

#include <spdlog/async.h>
#include <spdlog/async_logger.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dualpose::service {
namespace {

std::shared_ptr<spdlog::logger> make_logger(const ServiceConfig& c) {
  // Bounded queue, one worker thread, overrun_oldest: a full queue drops the oldest line rather
  // than blocking the receive thread.
  spdlog::init_thread_pool(c.log_queue_size, 1);
  auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto log = std::make_shared<spdlog::async_logger>("dualposed", sink, spdlog::thread_pool(),
                                                    spdlog::async_overflow_policy::overrun_oldest);
  log->set_level(c.log_level);
  log->set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ dualposed: %v");
  log->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(log);
  return log;
}

std::string join_kinds(const std::vector<wire::PoseKind>& kinds) {
  std::string s;
  for (wire::PoseKind k : kinds) {
    if (!s.empty()) s += ',';
    s += wire::to_string(k);
  }
  return s;
}

/// The service's participant. With a liveliness lease (standby, shards) its lease is the same
/// (Cyclone's participant liveliness QoS, sent as the SPDP lease): the peers drop a killed
/// instance, and with it its twist readers, within the lease, so a sender's reliable writer stops
/// waiting for their acknowledgements then, not at Cyclone's Discovery/LeaseDuration (10 s). A
/// keep-all writer would stall that long. DUALPOSE_PARTICIPANT_LEASE=cyclone keeps Cyclone's
/// lease: the baseline of tools/bench_lease_stall.sh (BENCHMARKS.md).
dds::Participant open_participant(const ServiceConfig& c, spdlog::logger& log) {
  const dds_domainid_t domain = c.domain ? static_cast<dds_domainid_t>(*c.domain) : DDS_DOMAIN_DEFAULT;
  const char* keep = std::getenv("DUALPOSE_PARTICIPANT_LEASE");
  if (c.liveliness_lease_s <= 0.0 || (keep != nullptr && std::string_view(keep) == "cyclone"))
    return dds::Participant(domain);
  log.info("dds: participant lease {} s (dds.liveliness_lease_s)", c.liveliness_lease_s);
  return dds::Participant(domain, dds::participant_qos(c.liveliness_lease_s).get());
}

/// Runs every part's due work, then sleeps until the earliest next one or a wakeup, until stopped.
void main_loop(const std::vector<Periodic*>& parts, const StopSignals& signals, const Waker& waker) {
  while (!signals.stop_requested()) {
    auto next = Periodic::Clock::time_point::max();
    for (Periodic* part : parts) {
      part->tick(Periodic::Clock::now());
      next = std::min(next, part->next_tick());
    }
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next - Periodic::Clock::now());
    waker.wait(static_cast<int>(std::clamp<std::int64_t>(wait.count() + 1, 0, 1000)));
  }
}

}  // namespace

int run(const ServiceConfig& config) {
  auto log = make_logger(config);
  Waker waker;
  const auto wake = [&waker] { waker.wake(); };
  const StopSignals signals(waker);  // uninstalled when run() returns or throws
  // The flight recorder's file first: a path that cannot be written stops the service before any
  // DDS entity exists.
  std::optional<FlightRecorder> recorder;
  if (!config.record.empty()) recorder.emplace(config, log);
  const dds::TopicNames names{config.prefix};
  const dds::Participant participant = open_participant(config, *log);

  // Where poses go, who may integrate a sample, and the pipeline between them.
  Transports transports(config, participant, log, wake);
  // The flight recorder sees every published pose as a sink, but no catch-up: it holds them all.
  std::vector<PoseSink*> sinks = transports.sinks();
  if (recorder) sinks.push_back(&*recorder);
  AdmissionChain admission;  // the parts below add theirs (replay filter, standby gate, shard)
  Pipeline pipeline(config.integrator, config.history, config.max_bodies, sinks, log,
                    log_interval_ns(config.reject_log_interval_s), &admission);
  if (recorder) pipeline.set_tap(&*recorder);
  // The parts with work of their own on the main loop.
  CatchUp catch_up(pipeline, transports.sinks());
  Recovery recovery(config, participant, names, pipeline, admission, catch_up, log, wake);
  recovery.start();  // bodies from the checkpoint or the active instance, before any twist
  std::optional<ShardCoordinator> shard;
  if (config.shard == ShardMode::Auto)
    shard.emplace(config, participant, names, pipeline, admission, log, wake, recovery.take_shard_fallback());
  IdleExpiry expiry(pipeline, gap_ns(config.body_idle_s), log_interval_ns(config.reject_log_interval_s), log);
  Counters counters;
  pipeline.add_counters(counters);
  catch_up.add_counters(counters);
  recovery.add_counters(counters);
  if (shard) shard->add_counters(counters);
  transports.add_counters(counters);
  if (recorder) recorder->add_counters(counters);
  StatusReporter status(participant, config, pipeline, counters, log);
  status.mirror_to(transports.lcm());
  status.mirror_to(transports.foxglove());
  std::vector<Periodic*> parts{&catch_up, &recovery, &expiry, &status};
  if (shard) parts.push_back(&*shard);
  for (Periodic* part : transports.parts()) parts.push_back(part);

  transports.start_inputs(pipeline);  // samples flow from here on
  // Whatever unwinds from here, no reader outlives the pipeline it feeds.
  const std::unique_ptr<Transports, void (*)(Transports*)> inputs_running(&transports,
                                                                          [](Transports* t) { t->stop_inputs(); });
  log->info(
      "running: domain {} topics {}twist -> {}pose/{{{}}} rodrigues orders {} method {} hold {} order {} instance "
      "\"{}\"{}",
      config.domain ? std::to_string(*config.domain) : std::string("default"), config.prefix, config.prefix,
      join_kinds(config.topics), fmt::join(config.rodrigues_orders, ","), to_string(config.integrator.method),
      to_string(config.integrator.hold), config.integrator.order, config.instance,
      recorder ? " recording to " + recorder->files().back() : std::string());
  main_loop(parts, signals, waker);

  log->info("stopping");
  transports.stop_inputs();  // no more samples; the last poses are written
  transports.flush();
  if (shard) shard->shutdown();  // the last states, for the shards that inherit these bodies
  recovery.shutdown();           // the last checkpoint, every sample in
  status.report();
  transports.wait_for_acks(std::chrono::steady_clock::now() +
                           std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::duration<double>(config.shutdown_ack_timeout_s)));
  if (recorder) {
    recorder->close();  // every sample in: the last file is complete and indexed
    log->info("recorded: {}", fmt::join(recorder->files(), " "));
  }
  const Stats& s = pipeline.stats();
  log->info("stopped: {} twists received, {} rejected, {} poses published", s.twists_received.load(),
            s.twists_rejected.load(), s.poses_published.load());
  log->info("pose writes: {} bursts flushed at once, {} coalesced flushes (window {} us)",
            transports.coalescer().immediate_flushes(), transports.coalescer().deferred_flushes(), config.coalesce_us);
  transports.stop();
  spdlog::shutdown();
  return 0;
}

}  // namespace dualpose::service
