#pragma once
// What survives: the checkpoint file and the hot standby, around the pipeline (README "State and
// recovery"). Owned by run(): start() before the twist readers exist, tick() on the main loop,
// shutdown() after the readers are gone.
#include "checkpoint.hpp"
#include "config.hpp"
#include "pipeline.hpp"
#include "replay_filter.hpp"
#include "signals.hpp"
#include "standby_gate.hpp"
#include "state_topic.hpp"

#include <spdlog/logger.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>

namespace dualpose::service {

/// Every body's state (without history).
std::vector<NamedState> snapshot_bodies(Pipeline& pipeline);

class Recovery {
 public:
  using Clock = std::chrono::steady_clock;
  /// Everything must outlive this object. `gate` closes the sinks of a standby; tick() opens it.
  Recovery(const ServiceConfig& config, const dds::Participant& participant, const dds::TopicNames& names,
           Pipeline& pipeline, StandbyGate& gate, std::shared_ptr<spdlog::logger> log, const Waker& waker);

  /// The bodies from the checkpoint file (a missing file: none; a bad one throws CheckpointError),
  /// then, for a standby (or a primary that finds an active instance alive, which then stands by),
  /// from the active instance over the state topic. Every body given a state
  /// gets its replay horizon (replay()).
  void start();
  /// The periodic work: a checkpoint, the state topic; and a standby's take-over. Returns true once
  /// when the standby has just taken over: the caller publishes every body's pose.
  bool tick(Clock::time_point now);
  /// When tick() has work next.
  Clock::time_point next_tick() const noexcept { return next_; }
  /// The last checkpoint, after the readers have stopped.
  void shutdown();

  ReplayFilter& replay() noexcept { return replay_; }
  /// service.shard = auto: the checkpoint's bodies, which start() left to the shard layer.
  std::vector<NamedState> take_shard_fallback() noexcept { return std::move(shard_fallback_); }

 private:
  std::size_t restore(const std::vector<NamedState>& bodies, const char* from);
  /// Follows the state topic: waits at most `wait_s` for an active instance and restores every
  /// body from it. False: none appeared.
  bool follow(double wait_s);
  void write_checkpoint(const std::vector<NamedState>& bodies);
  void become_active();

  const ServiceConfig& config_;
  const dds::Participant& participant_;
  const dds::TopicNames& names_;
  Pipeline& pipeline_;
  std::shared_ptr<spdlog::logger> log_;
  const Waker& waker_;
  ReplayFilter replay_;
  StandbyGate& gate_;
  std::atomic<bool> active_lost_{false};
  std::optional<StateFollower> follower_;
  std::optional<StatePublisher> publisher_;
  Clock::duration period_;
  Clock::time_point next_ = Clock::now();
  std::uint64_t last_received_ = ~std::uint64_t{0};  // twists_received + bodies_expired at the last checkpoint
  std::uint64_t checkpoint_failures_ = 0;
  std::vector<NamedState> shard_fallback_;
};

}  // namespace dualpose::service
