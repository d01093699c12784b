#pragma once
// The receive path, transport-agnostic: validate -> registry -> the body's timeline -> every sink.
// Called by the DDS twist listener (and later by the LCM bridge, on its own thread: a mutex,
// uncontended in the common case, serialises them and the catch-up publishing of the main loop).
#include "pose_sink.hpp"
#include "registry.hpp"
#include "shard_state.hpp"
#include "stats.hpp"

#include <dualpose/body_timeline.hpp>

#include <spdlog/logger.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string_view>
#include <thread>
#include <vector>

namespace dualpose::service {

/// Nanoseconds on the steady clock: arrival and latency times (never the wire's stamp clock).
inline std::int64_t steady_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// log.reject_interval_s's default (s): at most one log line per rejection reason a second.
inline constexpr double kDefaultRejectLogInterval = 1.0;
/// The longest log.reject_interval_s (s): an hour, like service.status_period_s. Beyond some 9.2e9 s
/// the interval in nanoseconds, and the next report time, would not fit an int64.
inline constexpr double kMaxRejectLogInterval = 3600.0;
/// A rate-limiting interval in nanoseconds; `seconds` is clamped to [0, kMaxRejectLogInterval]
/// (NaN gives 0), so that adding it to a steady_ns() time cannot overflow.
std::int64_t log_interval_ns(double seconds) noexcept;

/// Bodies per chunk when the main loop walks the registry (catch-up, idle expiry), the pipeline's
/// lock released between chunks: a twist waits for one chunk at most. BENCHMARKS.md "A million
/// bodies": a chunk of 1024 poses is published in well under a millisecond.
inline constexpr std::size_t kBodiesPerChunk = 1024;

class Pipeline {
 public:
  /// `config`, `history` and `sinks` must outlive the pipeline. `reject_log_interval_s`: at most
  /// one log line per rejection reason per interval (the rest are counted and summarised).
  /// @throws std::invalid_argument for a bad history configuration.
  Pipeline(const IntegratorConfig& config, const HistoryConfig& history, std::uint32_t max_bodies,
           std::vector<PoseSink*> sinks, std::shared_ptr<spdlog::logger> log, double reject_log_interval_s);
  /// A temporary configuration would dangle (the registry keeps a reference).
  Pipeline(const IntegratorConfig&& config, const HistoryConfig& history, std::uint32_t max_bodies,
           std::vector<PoseSink*> sinks, std::shared_ptr<spdlog::logger> log, double reject_log_interval_s) = delete;
  Pipeline(const IntegratorConfig& config, const HistoryConfig&& history, std::uint32_t max_bodies,
           std::vector<PoseSink*> sinks, std::shared_ptr<spdlog::logger> log, double reject_log_interval_s) = delete;

  /// Where a sample's seq comes from.
  enum class SeqFrom : std::uint8_t {
    Sample,      ///< the sample's own (dualpose DDS and LCM twists)
    NextOfBody,  ///< the body's last accepted seq + 1: for transports without one (ROS 2 TwistStamped)
  };

  /// One twist sample from writer `source` (kUnknownSource where the transport cannot tell; DDS:
  /// writer_id()) that arrived at `arrival_ns` (steady_ns()). Never throws, never blocks on
  /// logging; allocates only for a body seen for the first time (or when the history pool grows).
  void on_twist(std::string_view body, const TwistSample& sample, std::int64_t arrival_ns,
                SeqFrom seq_from = SeqFrom::Sample, SourceId source = kUnknownSource) noexcept;
  /// A set pose (`<prefix>set_pose`, DUALPOSE_SET_POSE): body `body`'s pose at `stamp_ns` is
  /// `pose` (BodyTimeline::set_pose). Counted by outcome; a corrected latest pose is published at
  /// once. nullopt: the body name is bad or the registry is full (counted set_pose_bad_input).
  std::optional<SetPoseStatus> on_set_pose(std::string_view body, std::int64_t stamp_ns, const Pose& pose) noexcept;
  /// The same from a transport's dual quaternion, used as it is (a sender's pose is projected onto
  /// SE(3) where it was made: re-projecting here could change its last bits): NaN or infinity is
  /// set_pose_non_finite, a quaternion not unit to the core's tolerance set_pose_not_unit.
  std::optional<SetPoseStatus> on_set_pose(std::string_view body, std::int64_t stamp_ns,
                                           const DualQuaternion& pose) noexcept;
  /// The end of a burst of on_twist() calls (one listener call), not under the lock: every sink's
  /// end_of_writes().
  void end_of_writes(std::int64_t now_ns) noexcept {
    for (PoseSink* sink : sinks_) sink->end_of_writes(now_ns);
  }
  /// A set pose the transport could not decode (counted set_pose_bad_input); `why` is logged.
  void on_undecodable_set_pose(std::string_view why) noexcept;
  /// A sample the transport could not even decode (e.g. a bad frame enumerator); `reason` is the
  /// slot() of the verdict it gets.
  void on_undecodable(std::string_view body, std::uint64_t seq, std::size_t reason) noexcept;

  /// Calls f(const PoseUpdate&) for the current pose of every started body, under the lock for the
  /// whole registry (tests, the bench's baseline: the service publishes in chunks).
  template <class F>
  void for_each_pose(F&& f) {
    std::lock_guard lock(mutex_);
    registry_.for_each([&](const BodyEntry& b) {
      if (b.timeline.started()) f(update_of(b));
    });
  }
  /// for_each_pose() over the registry slots [cursor, cursor + max_slots) only, under the lock for
  /// that chunk: catch-up for a newly matched reader calls it until it returns 0, so that a twist
  /// waits for one chunk at most, never for the whole registry (issue 12). Returns the next
  /// chunk's cursor, 0 once every slot was visited. A body added between chunks may be missed
  /// (its next twist publishes it); a body forgotten between chunks is never visited.
  template <class F>
  std::size_t for_each_pose_chunk(std::size_t cursor, std::size_t max_slots, F&& f) {
    return visit_chunk(cursor, max_slots, [&](BodyEntry& b) {
      if (b.timeline.started()) f(update_of(b));
    });
  }

  /// for_each_pose_chunk() over the whole registry, `chunk` slots at a time, after_chunk() after
  /// each chunk, outside the lock (the DDS sink flushes there: batched writes left unsent would
  /// throttle the writer, under the lock, on acknowledgements of data it has not sent).
  template <class F, class G>
  void for_each_pose_chunked(F&& f, G&& after_chunk, std::size_t chunk = kBodiesPerChunk) {
    std::size_t cursor = 0;
    do {
      cursor = for_each_pose_chunk(cursor, chunk, f);
      after_chunk();
    } while (cursor != 0);
  }

  /// Under the lock: removes the body from the registry and tells every sink (forget). false if
  /// unknown.
  bool forget(std::string_view body, Leave how) noexcept;
  /// What one chunk of idle expiry did.
  struct Expiry {
    std::size_t next = 0;     ///< the next chunk's cursor; 0 once every slot was visited
    std::size_t expired = 0;  ///< bodies forgotten (Leave::Gone) in this chunk
  };
  /// Forgets (Leave::Gone, counted bodies_expired) every body in slots [cursor, cursor + max_slots)
  /// last active before `idle_before_ns` (steady_ns()); one chunk under the lock, as
  /// for_each_pose_chunk().
  Expiry expire_idle(std::size_t cursor, std::size_t max_slots, std::int64_t idle_before_ns) noexcept;

  /// Registry::for_each_state under the lock (checkpoints, state sync: the shared API of issue 9).
  template <class F>
  void for_each_state(F&& f, bool with_history = false) {
    std::lock_guard lock(mutex_);
    registry_.for_each_state(std::forward<F>(f), with_history);
  }
  /// f(std::string_view name, const TimelineSnapshot&) for every started body whose state changed
  /// since the last call (shards' state records), under the lock.
  template <class F>
  void for_each_changed_state(F&& f) {
    std::lock_guard lock(mutex_);
    registry_.for_each([&](const BodyEntry& b) {
      if (!b.state_unwritten || !b.timeline.started()) return;
      b.state_unwritten = false;
      f(b.name.view(), b.timeline.snapshot(false));
    });
  }
  /// Registry::restore under the lock. Publishes nothing: the caller decides when the restored
  /// poses go out (for_each_pose()).
  std::optional<RestoreStatus> restore(std::string_view body, const TimelineSnapshot& snapshot) {
    std::lock_guard lock(mutex_);
    const auto status = registry_.restore(body, snapshot);
    // Idle from now: a restored body gets service.body_idle_s to come back.
    if (BodyEntry* b = status ? registry_.find(body) : nullptr) b->last_active_ns = steady_ns();
    return status;
  }

  /// Shards (README "Scaling out"): from now on the pipeline integrates only the bodies
  /// `shard->map` gives this instance and keeps the others' twists in `shard->backlog`; a body it
  /// comes to own starts from its mirrored state plus the kept twists after it. Before the twist
  /// readers start; `shard` must outlive the pipeline.
  void shard_with(ShardState* shard) noexcept { shard_ = shard; }
  struct Rebalance {
    std::size_t moved_out = 0;  ///< bodies another instance owns now: forgotten here (Leave::Moved)
    std::size_t taken = 0;      ///< bodies this instance owns now: restored, replayed, published
    std::size_t waiting = 0;    ///< bodies it owns now whose state record has not come yet
  };
  /// `map` is the new member set; every body is given up or taken over accordingly, `chunk` bodies
  /// per hold of the lock (the twist path waits at most one chunk). `mirrored`: the bodies with a
  /// published state (the state topic's reader cache, read by the caller outside the lock).
  Rebalance rebalance(ShardMap map, const std::vector<std::string>& mirrored = {}, std::size_t chunk = 64) noexcept;
  /// The waiting bodies (ShardState::waiting) whose record has come, or whose wait is over, are
  /// taken over now (main loop). How many.
  std::size_t adopt_waiting(std::int64_t now_ns) noexcept;
  /// Drops kept twists older than the backlog's window (main loop).
  void expire_backlog(std::int64_t now_ns) noexcept {
    std::lock_guard lock(mutex_);
    if (shard_) shard_->backlog.expire(now_ns);
  }
  /// The bodies with kept twists (outside the lock the caller finds each one's newest record).
  std::vector<std::string> kept_bodies() {
    std::vector<std::string> out;
    std::lock_guard lock(mutex_);
    if (shard_) shard_->backlog.for_each_body([&](std::string_view b) { out.emplace_back(b); });
    return out;
  }
  /// Drops each body's kept twists up to the seq of its newest state record (`records`: body,
  /// seq): that record holds them. `chunk` bodies per hold of the lock.
  void drop_recorded(const std::vector<std::pair<std::string, std::uint64_t>>& records,
                     std::size_t chunk = 256) noexcept {
    for (std::size_t i = 0; i < records.size(); i += chunk) {
      std::lock_guard lock(mutex_);
      if (!shard_) return;
      for (std::size_t j = i; j < std::min(records.size(), i + chunk); ++j)
        shard_->backlog.drop_through(records[j].first, records[j].second);
    }
  }
  std::size_t bodies() noexcept {
    std::lock_guard lock(mutex_);
    return registry_.size();
  }
  Stats& stats() noexcept { return stats_; }
  /// The registry's history pool, not under the lock: for tests and benches, between twists.
  const HistoryPool& history_pool() const noexcept { return registry_.history_pool(); }

 private:
  void reject(std::size_t slot, std::string_view body, std::uint64_t seq, std::int64_t now_ns) noexcept;
  /// Counts a timeline event; a body's first clock reset is logged.
  void count(TimelineEvent event, BodyEntry& body) noexcept;
  /// f(BodyEntry&) for every body in slots [cursor, cursor + max_slots), under the lock; the next
  /// cursor, 0 after the last slot.
  /// Samples go first: a std::mutex is not fair, and a walk that re-locks at once after each chunk
  /// kept a waiting twist out for up to 2 s of a 10^6-body catch-up (BENCHMARKS.md "A million
  /// bodies"). So the walk waits (at most kGiveWay) while a sample waits, and ends its chunk early
  /// when one comes.
  template <class F>
  std::size_t visit_chunk(std::size_t cursor, std::size_t max_slots, F&& f) {
    const auto give_up = std::chrono::steady_clock::now() + kGiveWay;
    while (waiting_.load(std::memory_order_relaxed) != 0 && std::chrono::steady_clock::now() < give_up)
      std::this_thread::yield();
    std::lock_guard lock(mutex_);
    const std::size_t end = std::min(registry_.slots(), cursor + std::max<std::size_t>(max_slots, 1));
    std::size_t i = cursor;
    while (i < end) {
      if (BodyEntry* b = registry_.at(i)) f(*b);
      ++i;
      if (waiting_.load(std::memory_order_relaxed) != 0) break;
    }
    return i < registry_.slots() ? i : 0;
  }
  /// The lock for a sample, counted in waiting_ while it waits (visit_chunk gives way to it).
  std::unique_lock<std::mutex> lock_for_sample() {
    waiting_.fetch_add(1, std::memory_order_relaxed);
    std::unique_lock lock(mutex_);
    waiting_.fetch_sub(1, std::memory_order_relaxed);
    return lock;
  }
  /// How long a walk waits for the waiting samples at most, so that a saturating stream cannot
  /// starve a catch-up or an expiry sweep.
  static constexpr std::chrono::milliseconds kGiveWay{2};
  /// forget() with the lock held; `body` is the entry's own: it is copied before the entry goes.
  void forget_locked(const BodyEntry& body, Leave how) noexcept;
  /// The body's latest pose to every sink, counted.
  void publish(const BodyEntry& body) noexcept;
  /// Pushes one sample into the body's timeline, numbered per `seq_from`, counted; true if accepted.
  bool push(BodyEntry& body, const TwistSample& sample, SeqFrom seq_from, SourceId source,
            std::int64_t arrival_ns) noexcept;
  /// A body this shard owns and has no state of: from the state another instance published of it,
  /// then every kept twist after that state. nullptr: that state has not come yet (a twist
  /// `next` of the body, if any, is then kept for later); `force` takes it over anyway, from what
  /// there is. Throws as Registry::find_or_add does.
  BodyEntry* adopt(std::string_view body, const TwistSample* next, std::int64_t now_ns, bool force);
  /// A started body's current pose, stamp, seq and last twist.
  static PoseUpdate update_of(const BodyEntry& b) noexcept {
    const BodyIntegrator& integ = b.timeline.integrator();
    const BodyState& state = integ.state();
    return PoseUpdate{b.name,     integ.stamp_ns(), integ.seq(), integ.pose(), &state.twist[state.history - 1],
                      state.frame};
  }

  /// Per reason: the earliest time of the next log line, and how many were not logged since.
  struct RateLimit {
    std::atomic<std::int64_t> next_ns{0};
    std::atomic<std::uint64_t> suppressed{0};
  };

  std::mutex mutex_;
  std::atomic<std::uint32_t> waiting_{0};  ///< samples waiting for mutex_ (lock_for_sample)
  Registry registry_;
  ShardState* shard_ = nullptr;
  std::vector<PoseSink*> sinks_;
  std::shared_ptr<spdlog::logger> log_;
  std::int64_t reject_interval_ns_;
  Stats stats_;
  std::array<RateLimit, kRejectSlots> limits_{};
};

}  // namespace dualpose::service
