#pragma once
// Hot standby over DDS (docs/state-and-recovery.md §Hot standby, docs/protocol.md §State topic):
// the active dualposed writes every body's state on `<prefix>state` (BodyStateRecord; reliable,
// keep-last 1 per body, transient-local) and keeps that writer's liveliness (manual by topic, lease
// dds.liveliness_lease_s) asserted from a thread of its own. A standby reads the topic: once at
// start, to take every body's state from the active instance, and then only for the writer's
// liveliness, whose loss is its signal to take over. Neither side changes what pose subscribers
// see or need: pose topics keep the contract's QoS (shared ownership).
#include "pipeline/pipeline.hpp"
#include "state/checkpoint.hpp"

#include "dds/pubsub.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <unordered_set>
#include <vector>

namespace dualpose::service {

/// A body's state as a BodyStateRecord (the record without history); false if it does not fit.
bool to_wire(const NamedState& state, dualpose_msg_BodyStateRecord& msg) noexcept;
/// The state in a BodyStateRecord; nullptr, or why it is not one (the record's decode error).
const char* from_wire(const dualpose_msg_BodyStateRecord& msg, NamedState& out);

/// The active instance's side.
class StatePublisher {
 public:
  /// `user_data`: what the writer tells discovery (a shard's name, shard/shard_coordinator.hpp).
  /// @throws std::runtime_error if the writer cannot be created.
  StatePublisher(const dds::Participant& participant, const dds::TopicNames& names, double lease_s,
                 std::string_view user_data = {});
  ~StatePublisher();
  StatePublisher(const StatePublisher&) = delete;
  StatePublisher& operator=(const StatePublisher&) = delete;

  /// Writes every body's state (`bodies` holds them all), and disposes the record of each body
  /// written before and missing now (it left: a standby that syncs later must not restore it, and
  /// the transient-local writer must not keep its instance for ever). How many writes failed.
  std::size_t publish_all(const std::vector<NamedState>& bodies) noexcept;
  /// Writes these bodies' states (a shard: the bodies that changed). How many writes failed.
  std::size_t write(const std::vector<NamedState>& bodies) noexcept;
  /// The records of bodies that left: disposed for a body gone (idle expiry), unregistered for one
  /// moved to another shard (whose writer carries its record on). How many failed.
  std::size_t release(const std::vector<std::pair<std::string, Leave>>& left) noexcept;

 private:
  void heartbeat(std::chrono::nanoseconds period);

  dds::Writer<dualpose_msg_BodyStateRecord> writer_;
  std::unordered_set<std::string> written_;  // the bodies of the last publish_all()
  std::mutex mutex_;
  std::condition_variable stop_cv_;
  bool stop_ = false;
  std::thread thread_;
};

/// The standby's side.
class StateFollower {
 public:
  /// `on_active_lost` is called on a Cyclone thread when the active instance's liveliness is lost
  /// (killed, hung, or stopped); it must not block.
  StateFollower(const dds::Participant& participant, const dds::TopicNames& names, double lease_s,
                std::function<void()> on_active_lost);
  /// Waits at most `timeout` for an active instance, then reads the topic for `collect` (its
  /// history, and at least one full write of every body: the active instance writes them all each
  /// period). The latest state of each body; nullopt: no active instance appeared. Records that do
  /// not decode are counted in `bad` and left out.
  std::optional<std::vector<NamedState>> sync(std::chrono::nanoseconds timeout, std::chrono::nanoseconds collect,
                                              std::size_t& bad);
  /// An active instance's state writer is alive now.
  bool active_alive() const noexcept { return alive_.load(std::memory_order_relaxed) > 0; }

 private:
  static void on_liveliness(dds_entity_t reader, dds_liveliness_changed_status_t status, void* arg);

  std::function<void()> on_active_lost_;
  std::atomic<std::int32_t> alive_{0};
  dds::Entity topic_;
  dds::Entity reader_;
};

}  // namespace dualpose::service
