#include "service.hpp"

#include "dds_sink.hpp"
#include "foxglove/json_channels.hpp"
#include "foxglove/server.hpp"
#include "lcm_bridge.hpp"
#include "pipeline.hpp"
#include "recovery.hpp"
#include "ros2/foxglove_channels.hpp"
#include "ros2/qos.hpp"
#include "ros2/tf_odom_sink.hpp"
#include "ros2/twist_stamped_source.hpp"
#include "shard.hpp"
#include "signals.hpp"
#include "twist_source.hpp"

#include "dds/convert.hpp"

#include <spdlog/async.h>
#include <spdlog/async_logger.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <stdexcept>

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

/// Publishes dualpose/status and logs the period's summary; on the main thread.
class StatusReporter {
 public:
  StatusReporter(const dds::Participant& participant, const ServiceConfig& config, Pipeline& pipeline,
                 std::shared_ptr<spdlog::logger> log)
      : writer_(participant, dds::TopicNames{config.prefix}.status(), dds::status_qos()),
        writer2_(participant, dds::TopicNames{config.prefix}.status2(), dds::status_qos()),
        pipeline_(pipeline),
        log_(std::move(log)) {
    if (!dds::set_key(msg_.instance, config.instance))
      throw std::invalid_argument("instance name longer than " + std::to_string(wire::kMaxNameBytes) + " bytes");
    std::memcpy(msg2_.instance, msg_.instance, sizeof(msg2_.instance));
    pipeline_.stats().latency.snapshot(before_);
  }

  /// Also publish every status on LCM, on Foxglove.
  void mirror_to(LcmBridge* lcm) noexcept { lcm_ = lcm; }
  void mirror_to(foxglove::Server* foxglove) noexcept { foxglove_ = foxglove; }

  /// Writes the status and returns it (other transports publish the same numbers).
  const dualpose_msg_ServiceStatus& report() {
    Stats& s = pipeline_.stats();
    s.latency.snapshot(now_);
    msg_.stamp_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
            .count();
    msg_.bodies = static_cast<std::uint32_t>(pipeline_.bodies());
    msg_.twists_received = s.twists_received.load(std::memory_order_relaxed);
    msg_.twists_rejected = s.twists_rejected.load(std::memory_order_relaxed);
    msg_.poses_published = s.poses_published.load(std::memory_order_relaxed);
    // Latency over the last period only (NaN if no sample arrived in it).
    msg_.latency_p50_us = LatencyHistogram::quantile(now_, before_, 0.50) * 1e-3;
    msg_.latency_p99_us = LatencyHistogram::quantile(now_, before_, 0.99) * 1e-3;
    before_ = now_;
    fill_status2(s);
    if (writer_.write(msg_) < 0) log_->warn("writing the status failed");
    if (writer2_.write(msg2_) < 0) log_->warn("writing the status2 failed");
    dds_write_flush(writer_.handle());  // writers batch when pose writes are coalesced (DdsPoseSink)
    dds_write_flush(writer2_.handle());
    if (lcm_) {
      lcm_->publish_status(msg_);  // the same numbers on DUALPOSE_STATUS
      lcm_->publish_status(msg2_);
    }
    if (foxglove_) foxglove_->publish_status(msg_);
    log_->debug(
        "status: bodies={} received={} rejected={} published={} publish_errors={} gap_resets={} session_restarts={} "
        "clock_resets={} reordered={} writer_replaced={} set_pose_applied={} set_pose_rewound={} set_pose_too_old={} "
        "set_pose_rejected={} p50={} p99={}",
        msg_.bodies, msg_.twists_received, msg_.twists_rejected, msg_.poses_published,
        s.publish_errors.load(std::memory_order_relaxed), msg2_.gap_resets, msg2_.session_restarts, msg2_.clock_resets,
        msg2_.reordered, msg2_.writer_replaced, msg2_.set_pose_applied, msg2_.set_pose_rewound, msg2_.set_pose_too_old,
        msg2_.set_pose_rejected, latency_text(msg_.latency_p50_us), latency_text(msg_.latency_p99_us));
    // Sessions, resets, reorders and set poses are rare: each change is worth an info line.
    const std::array<std::uint64_t, 7> events{msg2_.session_restarts, msg2_.clock_resets,     msg2_.reordered,
                                              msg2_.writer_replaced,  msg2_.set_pose_applied, msg2_.set_pose_too_old,
                                              msg2_.set_pose_rejected};
    if (events != last_events_) {
      last_events_ = events;
      log_->info(
          "state so far: session_restarts={} clock_resets={} reordered={} writer_replaced={} set_pose_applied={} "
          "(rewound {}) set_pose_too_old={} set_pose_rejected={}",
          msg2_.session_restarts, msg2_.clock_resets, msg2_.reordered, msg2_.writer_replaced, msg2_.set_pose_applied,
          msg2_.set_pose_rewound, msg2_.set_pose_too_old, msg2_.set_pose_rejected);
    }
    if (msg_.twists_rejected != last_rejected_) {
      last_rejected_ = msg_.twists_rejected;
      std::string by_reason;
      for (std::size_t i = 0; i < kRejectSlots; ++i)
        if (const auto n = s.rejected[i].load(std::memory_order_relaxed))
          by_reason += fmt::format(" {}={}", slot_name(i), n);
      log_->info("rejected so far:{}", by_reason);
    }
    return msg_;
  }

 private:
  /// ServiceStatus2: msg_'s numbers and the counters of sessions, late data and set poses.
  void fill_status2(const Stats& s) noexcept {
    const auto n = [](const std::atomic<std::uint64_t>& a) { return a.load(std::memory_order_relaxed); };
    const auto set_pose = [&](SetPoseStatus k) { return n(s.set_pose[static_cast<std::size_t>(k)]); };
    msg2_.stamp_ns = msg_.stamp_ns;
    msg2_.bodies = msg_.bodies;
    msg2_.twists_received = msg_.twists_received;
    msg2_.twists_rejected = msg_.twists_rejected;
    msg2_.poses_published = msg_.poses_published;
    msg2_.latency_p50_us = msg_.latency_p50_us;
    msg2_.latency_p99_us = msg_.latency_p99_us;
    msg2_.gap_resets = n(s.gap_resets);
    msg2_.session_restarts = n(s.session_restarts);
    msg2_.clock_resets = n(s.clock_resets);
    msg2_.reordered = n(s.reordered);
    msg2_.writer_replaced = n(s.rejected[slot(SampleStatus::WriterReplaced)]);
    msg2_.set_pose_rewound = set_pose(SetPoseStatus::Rewound);
    msg2_.set_pose_applied =
        set_pose(SetPoseStatus::Started) + set_pose(SetPoseStatus::Applied) + msg2_.set_pose_rewound;
    msg2_.set_pose_too_old = set_pose(SetPoseStatus::TooOld);
    msg2_.set_pose_rejected = set_pose(SetPoseStatus::NonFinite) + set_pose(SetPoseStatus::NotUnit) +
                              set_pose(SetPoseStatus::IntegrationFailed) + n(s.set_pose_bad_input);
  }

  dds::Writer<dualpose_msg_ServiceStatus> writer_;
  dds::Writer<dualpose_msg_ServiceStatus2> writer2_;
  Pipeline& pipeline_;
  std::shared_ptr<spdlog::logger> log_;
  dualpose_msg_ServiceStatus msg_{};
  dualpose_msg_ServiceStatus2 msg2_{};
  std::array<std::uint64_t, 7> last_events_{};
  LatencyHistogram::Snapshot before_{}, now_{};
  std::uint64_t last_rejected_ = 0;
  LcmBridge* lcm_ = nullptr;
  foxglove::Server* foxglove_ = nullptr;
};

/// service.body_idle_s: a sweep on the main loop forgets the bodies idle that long, the registry a
/// chunk at a time (Pipeline::expire_idle). Woken every min(body_idle_s / 4, 1 s), so that a body
/// goes at most a quarter late (or 1 s) after its last twist.
class IdleExpiry {
 public:
  using Clock = std::chrono::steady_clock;
  IdleExpiry(const ServiceConfig& config, Pipeline& pipeline, DdsPoseSink& dds_sink,
             std::shared_ptr<spdlog::logger> log)
      : idle_ns_(gap_ns(config.body_idle_s)),
        period_(std::chrono::duration_cast<Clock::duration>(
            std::chrono::duration<double>(std::min(config.body_idle_s / 4, 1.0)))),
        log_interval_ns_(log_interval_ns(config.reject_log_interval_s)),
        pipeline_(pipeline),
        dds_sink_(dds_sink),
        log_(std::move(log)),
        next_(idle_ns_ > 0 ? Clock::now() + period_ : Clock::time_point::max()) {}

  void tick(Clock::time_point now) {
    if (now < next_) return;
    next_ = now + period_;
    const std::int64_t t = steady_ns();
    std::size_t expired = 0;
    Pipeline::Expiry e;
    do {
      e = pipeline_.expire_idle(e.next, kBodiesPerChunk, t - idle_ns_);
      expired += e.expired;
      // The disposes, batched when pose writes are coalesced: unsent, they would throttle the
      // writer under the pipeline's lock in the next chunk (Pipeline::for_each_pose_chunked).
      if (e.expired != 0) dds_sink_.flush();
    } while (e.next != 0);
    if (expired == 0) return;
    unlogged_ += expired;
    if (t < next_log_ns_) return;
    next_log_ns_ = t + log_interval_ns_;
    log_->info("idle expiry: {} bodies idle longer than {} s forgotten since the last report ({} in all, {} left)",
               unlogged_, static_cast<double>(idle_ns_) * 1e-9,
               pipeline_.stats().bodies_expired.load(std::memory_order_relaxed), pipeline_.bodies());
    unlogged_ = 0;
  }
  Clock::time_point next_tick() const noexcept { return next_; }

 private:
  std::int64_t idle_ns_;  // 0: never
  Clock::duration period_;
  std::int64_t log_interval_ns_;
  Pipeline& pipeline_;
  DdsPoseSink& dds_sink_;
  std::shared_ptr<spdlog::logger> log_;
  Clock::time_point next_;
  std::int64_t next_log_ns_ = 0;
  std::size_t unlogged_ = 0;
};

/// ros2.* of the configuration (issue 11).
ros2::SinkOptions ros2_sink_options(const ServiceConfig& c) {
  return {c.ros2_namespace, c.ros2_world_frame, c.ros2_max_odom_bodies};
}

/// foxglove.* of the configuration (issue 11).
foxglove::ServerOptions foxglove_options(const ServiceConfig& c) {
  foxglove::ServerOptions o;
  o.bind = c.foxglove_bind;
  o.port = c.foxglove_port;
  o.client_queue = c.foxglove_client_queue;
  o.max_body_channels = c.foxglove_max_body_channels;
  o.name = "dualposed " + c.instance;
  o.drop_log_interval_s = c.reject_log_interval_s;
  return o;
}

std::string join_kinds(const std::vector<wire::PoseKind>& kinds) {
  std::string s;
  for (wire::PoseKind k : kinds) {
    if (!s.empty()) s += ',';
    s += wire::to_string(k);
  }
  return s;
}

}  // namespace

int run(const ServiceConfig& config) {
  auto log = make_logger(config);
  Waker waker;
  const StopSignals signals(waker);  // uninstalled when run() returns or throws

  const dds::TopicNames names{config.prefix};
  const dds::Participant participant(config.domain ? *config.domain : DDS_DOMAIN_DEFAULT);

  // Kinds whose writer got a new reader: the main loop republishes the latest pose of every
  // body on them, so that a late subscriber gets it at once even when no reader was there to
  // make the receive path compute it.
  std::atomic<wire::PoseKindMask> catch_up{0};
  const auto coalesce = std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(config.coalesce_us * 1e3)));
  DdsPoseSink dds_sink(participant, names, config.topics, config.rodrigues_orders, coalesce, [&](wire::PoseKind k) {
    catch_up.fetch_or(wire::bit(k), std::memory_order_relaxed);
    waker.wake();
  });
  std::vector<PoseSink*> sinks{&dds_sink};
  std::optional<LcmBridge> lcm;  // lcm.enabled: its own thread and lcm_t (service/lcm_bridge.hpp)
  if (config.lcm_enabled) sinks.push_back(&lcm.emplace(LcmBridgeOptions::from(config), log).sink());
  std::optional<ros2::TfOdomSink> ros2_sink;  // ros2.enabled: rt/tf and rt/<ns>/<body>/odom
  if (config.ros2_enabled) sinks.push_back(&ros2_sink.emplace(participant, ros2_sink_options(config), log));
  // foxglove.enabled: its own thread; a new pose subscriber asks the main loop for every body's pose.
  std::optional<foxglove::Server> foxglove;
  std::atomic<bool> foxglove_catch_up{false};
  if (config.foxglove_enabled) {
    foxglove.emplace(foxglove_options(config), log);
    for (auto& channel : foxglove::json_channels({config.prefix, config.rodrigues_orders, config.ros2_world_frame}))
      foxglove->add_channel(std::move(channel));
    if (ros2_sink) {  // the same messages as ROS 2 CDR (ros2/foxglove_channels.hpp)
      for (auto& channel : ros2::foxglove_channels(ros2_sink_options(config)))
        foxglove->add_channel(std::move(channel));
      foxglove->add_body_channels(ros2::foxglove_body_channels(ros2_sink_options(config)));
    }
    sinks.push_back(&foxglove->sink());
  }

  // A standby's sinks stay closed until it takes over (service/standby_gate.hpp); with a lease a
  // primary may find an active instance at start and stand by too.
  std::vector<PoseSink*> open_sinks = sinks;
  StandbyGate standby_gate(!config.standby);
  std::vector<std::unique_ptr<GatedSink>> gated;
  if (config.standby || config.liveliness_lease_s > 0.0) {
    for (PoseSink*& s : sinks) s = gated.emplace_back(std::make_unique<GatedSink>(*s, standby_gate)).get();
  }
  Pipeline pipeline(config.integrator, config.history, config.max_bodies, sinks, log, config.reject_log_interval_s);
  StatusReporter status(participant, config, pipeline, log);
  Recovery recovery(config, participant, names, pipeline, standby_gate, log, waker);
  recovery.start();                       // bodies from the checkpoint or the active instance, before any twist
  std::optional<ShardCoordinator> shard;  // service.shard = auto: before any twist too
  if (config.shard == ShardMode::Auto)
    shard.emplace(config, participant, names, pipeline, log, waker, recovery.take_shard_fallback());
  DdsTwistSource source(participant, names, dds::twist_qos(config.twist_depth, config.twist_durability), pipeline, log,
                        Writers::All, &recovery.replay());
  // A transient-local reader does not match volatile writers: a second reader takes theirs.
  std::optional<DdsTwistSource> volatile_source;
  if (config.twist_durability == dds::Durability::TransientLocal)
    volatile_source.emplace(participant, names, dds::twist_qos(config.twist_depth, dds::Durability::Volatile), pipeline,
                            log, Writers::VolatileOnly, &recovery.replay());
  // <prefix>set_pose: on Cyclone's receive thread, as the twists (the pipeline's lock orders them).
  std::optional<dds::Reader<dualpose_msg_DualQuaternionPose>> set_pose_reader;
  set_pose_reader.emplace(participant, names.set_pose(), dds::set_pose_qos(),
                          [&pipeline](const dualpose_msg_DualQuaternionPose& m) {
                            pipeline.on_set_pose(dds::key_view(m.body), m.stamp_ns, dds::to_core(m.pose));
                            pipeline.end_of_writes(steady_ns());
                          });
  std::optional<ros2::TwistStampedSource> ros2_source;  // ros2.enabled: rt/<ns>/twist
  if (config.ros2_enabled) {
    // The reader keeps at least ROS's default depth, and as many samples as the dualpose twist reader.
    ros2_source.emplace(participant, ros2_sink->names(), std::max(ros2::kDefaultDepth, config.twist_depth), pipeline);
    log->info("ros2: {} (geometry_msgs/msg/TwistStamped) -> /tf and /{}/<body>/odom, world frame \"{}\"",
              ros2::ros_topic(ros2_sink->names().twist()), config.ros2_namespace, config.ros2_world_frame);
  }
  if (lcm) {
    lcm->start(pipeline);
    status.mirror_to(&*lcm);
  }
  if (foxglove) {
    foxglove->start([&] {
      foxglove_catch_up.store(true, std::memory_order_relaxed);
      waker.wake();
    });
    status.mirror_to(&*foxglove);
  }
  // The bridge thread stops before the pipeline goes, also when an exception unwinds.
  const std::unique_ptr<LcmBridge, void (*)(LcmBridge*)> lcm_running(lcm ? &*lcm : nullptr,
                                                                     [](LcmBridge* b) { b->stop(); });

  log->info(
      "running: domain {} topics {}twist -> {}pose/{{{}}} rodrigues orders {} method {} hold {} order {} instance "
      "\"{}\"",
      config.domain ? std::to_string(*config.domain) : std::string("default"), config.prefix, config.prefix,
      join_kinds(config.topics), fmt::join(config.rodrigues_orders, ","), to_string(config.integrator.method),
      to_string(config.integrator.hold), config.integrator.order, config.instance);

  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(config.status_period_s));
  auto next_status = std::chrono::steady_clock::now();
  IdleExpiry expiry(config, pipeline, dds_sink, log);
  while (!signals.stop_requested()) {
    if (shard) shard->tick(std::chrono::steady_clock::now());
    if (recovery.tick(std::chrono::steady_clock::now())) {
      // Taken over: every body's latest pose at once, on every transport.
      std::size_t written = 0;
      pipeline.for_each_pose_chunked(
          [&](const PoseUpdate& u) {
            for (PoseSink* s : open_sinks) written += s->publish(u).written;
          },
          [&] {
            pipeline.end_of_writes(steady_ns());
            dds_sink.flush();
          });
      pipeline.stats().poses_published.fetch_add(written, std::memory_order_relaxed);
    }
    if (!standby_gate.open()) catch_up.store(0, std::memory_order_relaxed), foxglove_catch_up.store(false);
    if (const wire::PoseKindMask kinds = catch_up.exchange(0, std::memory_order_relaxed)) {
      PublishCount total;
      pipeline.for_each_pose_chunked(
          [&](const PoseUpdate& u) {
            const PublishCount c = dds_sink.publish(u, kinds);
            total.written += c.written;
            total.failed += c.failed;
          },
          [&] { dds_sink.flush(); });
      pipeline.stats().poses_published.fetch_add(total.written, std::memory_order_relaxed);
      log->debug("new reader: republished {} poses", total.written);
    }
    if (foxglove && foxglove_catch_up.exchange(false, std::memory_order_relaxed))
      pipeline.for_each_pose_chunked([&](const PoseUpdate& u) { foxglove->publish_catch_up(u); }, [] {});
    const auto now = std::chrono::steady_clock::now();
    expiry.tick(now);
    if (now >= next_status) {
      status.report();
      next_status += period;
      if (next_status < now) next_status = now + period;  // after a stall, do not burst
    }
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(
        std::min({next_status, recovery.next_tick(), expiry.next_tick(), shard ? shard->next_tick() : next_status}) -
        std::chrono::steady_clock::now());
    waker.wait(static_cast<int>(std::max<std::int64_t>(wait.count() + 1, 0)));
  }

  log->info("stopping");
  source.stop();  // no more samples; the last poses are written
  if (volatile_source) volatile_source->stop();
  set_pose_reader.reset();
  if (ros2_source) ros2_source->stop();
  if (lcm) lcm->stop();  // LCM input too; the poses left in its ring are sent
  dds_sink.flush();
  if (shard) shard->shutdown();  // the last states, for the shards that inherit these bodies
  recovery.shutdown();           // the last checkpoint, every sample in
  status.report();
  // One bound for all the waiting: the ROS 2 writers get what the DDS writers left of it.
  const auto ack_deadline =
      std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                             std::chrono::duration<double>(config.shutdown_ack_timeout_s));
  dds_sink.wait_for_acks(ack_deadline - std::chrono::steady_clock::now());
  if (ros2_sink) ros2_sink->wait_for_acks(ack_deadline - std::chrono::steady_clock::now());
  log->info("stopped: {} twists received, {} rejected, {} poses published, {} replayed samples skipped",
            pipeline.stats().twists_received.load(), pipeline.stats().twists_rejected.load(),
            pipeline.stats().poses_published.load(), recovery.replay().skipped());
  if (shard)
    log->info(
        "shard: {} twists integrated here, {} kept for the other shards' bodies; {} bodies given up, {} taken over "
        "({} from a state record)",
        pipeline.stats().twists_received.load() - pipeline.stats().shard_twists_kept.load(),
        pipeline.stats().shard_twists_kept.load(), pipeline.stats().shard_bodies_moved_out.load(),
        pipeline.stats().shard_bodies_taken.load(), pipeline.stats().shard_bodies_restored.load());
  log->info("pose writes: {} bursts flushed at once, {} coalesced flushes (window {} us)",
            dds_sink.coalescer().immediate_flushes(), dds_sink.coalescer().deferred_flushes(), config.coalesce_us);
  if (foxglove) foxglove->stop();
  spdlog::shutdown();
  return 0;
}

}  // namespace dualpose::service
