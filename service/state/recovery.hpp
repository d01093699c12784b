#pragma once
// What survives: the checkpoint file and the hot standby, around the pipeline
// (docs/state-and-recovery.md). Owned by the assembly: start() before the twist readers exist,
// tick() on the main loop, shutdown() after the readers are gone. Its admissions (the replay
// filter, the standby gate) sit in front of the pipeline as every admission does.
#include "config/config.hpp"
#include "pipeline/catch_up.hpp"
#include "pipeline/periodic.hpp"
#include "pipeline/pipeline.hpp"
#include "state/checkpoint.hpp"
#include "state/replay_filter.hpp"
#include "state/standby_gate.hpp"
#include "state/state_topic.hpp"

#include <spdlog/logger.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>

namespace dualpose::service {

class Recovery final : public Periodic {
 public:
  /// Everything must outlive this object. Adds the replay filter and, when a standby may be
  /// needed, the standby gate to `admission`; a take-over opens the gate and asks `catch_up` for
  /// every sink. `wake` wakes the main loop (from a Cyclone thread: it must not block).
  Recovery(const ServiceConfig& config, const dds::Participant& participant, const dds::TopicNames& names,
           Pipeline& pipeline, AdmissionChain& admission, CatchUp& catch_up, std::shared_ptr<spdlog::logger> log,
           std::function<void()> wake);

  /// The bodies from the checkpoint file (a missing file: none; a bad one throws CheckpointError),
  /// then, for a standby (or a primary that finds an active instance alive, which then stands by),
  /// from the active instance over the state topic. Every body given a state gets its replay
  /// horizon.
  void start();
  /// The periodic work: a checkpoint, the state topic; and a standby's take-over.
  void tick(Clock::time_point now) noexcept override;
  Clock::time_point next_tick() const noexcept override { return next_; }
  /// The last checkpoint, after the readers have stopped.
  void shutdown();

  /// service.shard = auto: the checkpoint's bodies, which start() left to the shard layer.
  std::vector<NamedState> take_shard_fallback() noexcept { return std::move(shard_fallback_); }
  void add_counters(Counters& counters) const;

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
  CatchUp& catch_up_;
  std::shared_ptr<spdlog::logger> log_;
  std::function<void()> wake_;
  ReplayFilter replay_;
  StandbyGate gate_;
  std::atomic<bool> active_lost_{false};
  std::optional<StateFollower> follower_;
  std::optional<StatePublisher> publisher_;
  Clock::duration period_;
  Clock::time_point next_ = Clock::now();
  std::uint64_t written_changes_ = ~std::uint64_t{0};  // Pipeline::changes() at the last write
  std::atomic<std::uint64_t> checkpoints_written_{0}, checkpoint_failures_{0}, state_write_failures_{0};
  std::atomic<std::uint64_t> takeovers_{0};
  std::vector<NamedState> shard_fallback_;
};

}  // namespace dualpose::service
