#pragma once
// The transports of one dualposed, as its configuration asks for them: their pose sinks (DDS
// always; the LCM bridge, the ROS 2 profile, the Foxglove server when enabled) and, once the
// pipeline exists, their inputs (the DDS twist and set-pose readers, rt/<ns>/twist, the LCM
// channels). Each transport stays in its own folder; only this assembly sees them all.
#include "config/config.hpp"
#include "dds_transport/dds_pose_sink.hpp"
#include "dds_transport/dds_twist_source.hpp"
#include "foxglove/server.hpp"
#include "lcm_transport/lcm_bridge.hpp"
#include "pipeline/counters.hpp"
#include "pipeline/periodic.hpp"
#include "pipeline/pipeline.hpp"
#include "ros2/tf_odom_sink.hpp"
#include "ros2/twist_stamped_source.hpp"

#include "dds/pubsub.hpp"

#include <spdlog/logger.h>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

namespace dualpose::service {

class Transports {
 public:
  /// The sinks. `wake` wakes the main loop (a sink that wants a catch-up calls it).
  Transports(const ServiceConfig& config, const dds::Participant& participant, std::shared_ptr<spdlog::logger> log,
             std::function<void()> wake);
  /// Stops whatever is still running, inputs first.
  ~Transports();
  Transports(const Transports&) = delete;
  Transports& operator=(const Transports&) = delete;

  /// Every sink, for the pipeline and the catch-up.
  const std::vector<PoseSink*>& sinks() const noexcept { return sinks_; }
  /// Creates the readers and starts the bridge: samples flow into `pipeline` from here on.
  void start_inputs(Pipeline& pipeline);
  /// No sample reaches the pipeline after this; the LCM bridge has sent the poses left in its ring.
  void stop_inputs() noexcept;
  /// The batched pose writes go out.
  void flush() noexcept { dds_sink_.flush(); }
  /// Waits (until `deadline`) for every matched reader to acknowledge every pose written.
  void wait_for_acks(std::chrono::steady_clock::time_point deadline) noexcept;
  /// The Foxglove server's connections close.
  void stop() noexcept;

  /// The transports' parts with work of their own on the main loop (the ROS 2 profile's writers).
  std::vector<Periodic*> parts() noexcept;
  LcmBridge* lcm() noexcept { return lcm_ ? &*lcm_ : nullptr; }
  foxglove::Server* foxglove() noexcept { return foxglove_ ? &*foxglove_ : nullptr; }
  void add_counters(Counters& counters) const;
  /// The DDS sink's coalescing, for the shutdown's log line.
  const WriteCoalescer& coalescer() const noexcept { return dds_sink_.coalescer(); }

 private:
  const ServiceConfig& config_;
  const dds::Participant& participant_;
  dds::TopicNames names_;
  std::shared_ptr<spdlog::logger> log_;
  DdsPoseSink dds_sink_;
  std::optional<LcmBridge> lcm_;               // lcm.enabled: its own thread and lcm_t
  std::optional<ros2::TfOdomSink> ros2_sink_;  // ros2.enabled: rt/tf and rt/<ns>/<body>/odom (made on the main loop)
  std::optional<foxglove::Server> foxglove_;   // foxglove.enabled: its own thread
  std::vector<PoseSink*> sinks_;
  std::optional<DdsTwistSource> twists_;
  /// A transient-local reader does not match volatile writers: a second reader takes theirs.
  std::optional<DdsTwistSource> volatile_twists_;
  std::optional<DdsSetPoseSource> set_poses_;
  std::optional<ros2::TwistStampedSource> ros2_twists_;
};

}  // namespace dualpose::service
