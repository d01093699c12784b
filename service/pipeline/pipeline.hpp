#pragma once
// The receive path, transport-agnostic: admission -> registry -> the body's timeline -> every sink.
// Called by every transport's receive thread (the DDS listeners, the LCM bridge's thread): one
// mutex, uncontended in the common case, serialises them and the main loop's walks over the
// registry (catch-up, expiry, snapshots), which take it one chunk of bodies at a time.
//
// The pipeline only integrates and publishes. Who may integrate a sample, and whether poses may
// leave, is the Admission's to say (pipeline/admission.hpp); where poses go is the sinks'
// (pipeline/pose_sink.hpp).
#include "pipeline/admission.hpp"
#include "pipeline/counters.hpp"
#include "pipeline/pose_sink.hpp"
#include "pipeline/registry.hpp"
#include "pipeline/sample_tap.hpp"
#include "pipeline/stats.hpp"
#include "pipeline/steady_clock.hpp"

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
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace dualpose::service {

/// Bodies per chunk when the main loop walks the registry (catch-up, idle expiry, snapshots), the
/// pipeline's lock released between chunks: a twist waits for one chunk at most. BENCHMARKS.md "A
/// million bodies": a chunk of 1024 poses is published in well under a millisecond.
inline constexpr std::size_t kBodiesPerChunk = 1024;

class Pipeline {
 public:
  /// `config`, `history`, `sinks` and `admission` must outlive the pipeline; no admission admits
  /// every sample and always publishes. `reject_log_interval_ns`: at most one log line per
  /// rejection reason per interval (the rest are counted and summarised).
  /// @throws std::invalid_argument for a bad history configuration.
  Pipeline(const IntegratorConfig& config, const HistoryConfig& history, std::uint32_t max_bodies,
           std::vector<PoseSink*> sinks, std::shared_ptr<spdlog::logger> log, std::int64_t reject_log_interval_ns,
           Admission* admission = nullptr);
  /// A temporary configuration would dangle (the registry keeps a reference).
  Pipeline(const IntegratorConfig&& config, const HistoryConfig& history, std::uint32_t max_bodies,
           std::vector<PoseSink*> sinks, std::shared_ptr<spdlog::logger> log, std::int64_t reject_log_interval_ns,
           Admission* admission = nullptr) = delete;
  Pipeline(const IntegratorConfig& config, const HistoryConfig&& history, std::uint32_t max_bodies,
           std::vector<PoseSink*> sinks, std::shared_ptr<spdlog::logger> log, std::int64_t reject_log_interval_ns,
           Admission* admission = nullptr) = delete;

  /// Every sample handed to a body's timeline goes to `tap` too (nullptr: none). Set at assembly,
  /// before samples flow; `tap` must outlive the pipeline.
  void set_tap(SampleTap* tap) noexcept { tap_ = tap; }

  // ---- the receive threads ----------------------------------------------------------------------

  /// One twist sample of `body` from writer `source` (kUnknownSource where the transport cannot
  /// tell; DDS: writer_id()) that arrived at `arrival_ns` (steady_ns()). Never throws, never blocks
  /// on logging; allocates only for a body seen for the first time (or when the history pool grows).
  void on_twist(std::string_view body, const TwistArrival& twist) noexcept;
  /// The same for a sample whose seq counts the body's samples.
  void on_twist(std::string_view body, const TwistSample& sample, std::int64_t arrival_ns,
                SourceId source = kUnknownSource) noexcept {
    on_twist(body, TwistArrival{sample, source, arrival_ns});
  }
  /// A sample the transport could not even decode (e.g. a bad frame enumerator); `reason` is the
  /// slot() of the verdict it gets.
  void on_undecodable(std::string_view body, std::uint64_t seq, std::size_t reason) noexcept;
  /// A set pose (`<prefix>set_pose`, DUALPOSE_SET_POSE): body `body`'s pose at `stamp_ns` is
  /// `pose` (BodyTimeline::set_pose). Counted by outcome; a corrected latest pose is published at
  /// once. nullopt: the body name is bad, the registry is full (counted set_pose_bad_input) or the
  /// admission skipped it.
  std::optional<SetPoseStatus> on_set_pose(std::string_view body, std::int64_t stamp_ns, const Pose& pose) noexcept;
  /// The same from a transport's dual quaternion, used as it is (a sender's pose is projected onto
  /// SE(3) where it was made: re-projecting here could change its last bits): NaN or infinity is
  /// set_pose_non_finite, a quaternion not unit to the core's tolerance set_pose_not_unit.
  std::optional<SetPoseStatus> on_set_pose(std::string_view body, std::int64_t stamp_ns,
                                           const DualQuaternion& pose) noexcept;
  /// A set pose the transport could not decode (counted set_pose_bad_input); `why` is logged.
  void on_undecodable_set_pose(std::string_view why) noexcept;
  /// The end of a burst of samples (one listener call), not under the lock: every sink's
  /// end_of_writes().
  void end_of_writes(std::int64_t now_ns) noexcept {
    for (PoseSink* sink : sinks_) sink->end_of_writes(now_ns);
  }
  /// Every sink's flush(), not under the lock.
  void flush() noexcept {
    for (PoseSink* sink : sinks_) sink->flush();
  }

  // ---- the main loop: walks of the registry, a chunk of bodies per hold of the lock ------------

  /// What a walk over the registry did in one chunk.
  struct Chunk {
    std::size_t next = 0;     ///< the next chunk's cursor; 0 once every slot was visited
    std::size_t visited = 0;  ///< bodies the walk acted on in this chunk
  };
  /// Hands the latest pose of every started body in slots [cursor, cursor + max_slots) to each of
  /// `sinks` (PoseSink::catch_up), counted as published, under the lock for that chunk: only while
  /// poses may leave (Admission::publishing(), read under the same lock as every publication, so
  /// a standby never publishes a catch-up). A body added between chunks may be missed (its next
  /// twist publishes it); a body forgotten between chunks is never visited.
  Chunk catch_up_chunk(std::size_t cursor, std::size_t max_slots, std::span<PoseSink* const> sinks) noexcept;
  /// Forgets (tells every sink why, then removes) each body in slots [cursor, cursor + max_slots)
  /// for which `leaves(const BodyEntry&)` is true, under the lock for that chunk.
  template <class F>
  Chunk forget_chunk(std::size_t cursor, std::size_t max_slots, Leave how, F&& leaves) noexcept {
    Chunk c;
    c.next = visit_chunk(cursor, max_slots, [&](BodyEntry& b) {
      if (!leaves(static_cast<const BodyEntry&>(b))) return;
      forget_locked(b, how);
      ++c.visited;
    });
    if (how == Leave::Gone && c.visited != 0) stats_.bodies_expired.fetch_add(c.visited, std::memory_order_relaxed);
    return c;
  }
  /// Appends to `out` the state of every body in slots [cursor, cursor + max_slots) (without its
  /// history), or with `changed_only` of those whose state changed since their last snapshot of that
  /// kind, under the lock for that chunk (checkpoints, the state topic). Room for `max_slots` more
  /// states is made in `out` before the lock is taken, so `max_slots` is a chunk's size.
  Chunk snapshot_chunk(std::size_t cursor, std::size_t max_slots, bool changed_only,
                       std::vector<NamedState>& out) noexcept;
  /// Every body's state (snapshot_chunk() over the whole registry, chunk by chunk).
  std::vector<NamedState> snapshot(bool changed_only = false) noexcept;
  /// From now on the pipeline keeps the names of the bodies that leave it, and why, until
  /// take_leaves() (a shard's state records follow them: a body gone is disposed, one moved is not).
  void keep_leaves() noexcept;
  /// The bodies that left since the last call, in order.
  std::vector<std::pair<std::string, Leave>> take_leaves() noexcept;
  /// Calls f(const PoseUpdate&) for the current pose of every started body, under the lock for
  /// the whole registry: for tests and the benchmarks' baseline (the service walks in chunks).
  template <class F>
  void for_each_pose(F&& f) {
    std::lock_guard lock(mutex_);
    registry_.for_each([&](const BodyEntry& b) {
      if (b.timeline.started()) f(update_of(b));
    });
  }

  /// Every body's state under the lock for the whole registry, as checkpoints took it before they
  /// were chunked: the benchmarks' baseline only (BENCHMARKS.md "A million bodies"); the service
  /// calls snapshot().
  std::vector<NamedState> snapshot_under_one_lock() {
    std::vector<NamedState> out;
    std::lock_guard lock(mutex_);
    out.reserve(registry_.size());
    registry_.for_each([&](const BodyEntry& b) {
      out.push_back(NamedState{std::string(b.name.view()), b.timeline.snapshot(false)});
    });
    return out;
  }

  /// Gives body `body` the state `snapshot` (added if unknown), as BodyTimeline::restore. Publishes
  /// nothing: the caller decides when the restored poses go out (a catch-up). nullopt: the body is
  /// unknown and the registry is full.
  std::optional<RestoreStatus> restore(std::string_view body, const TimelineSnapshot& snapshot) noexcept;
  /// Brings in each of `bodies` that the registry does not have and the admission can seed now
  /// (Admission::seed: a shard's take-over), publishing its pose; at most kTakeOversPerLock per
  /// hold of the lock. How many came in.
  std::size_t take_over(std::span<const std::string> bodies, std::int64_t now_ns) noexcept;
  /// Takes over at most this many bodies per hold of the lock (each replays its kept samples).
  static constexpr std::size_t kTakeOversPerLock = 64;
  /// Under the lock: removes the body from the registry and tells every sink (forget). false if
  /// unknown.
  bool forget(std::string_view body, Leave how) noexcept;

  // ---- anyone ---------------------------------------------------------------------------------

  std::size_t bodies() noexcept {
    std::lock_guard lock(mutex_);
    return registry_.size();
  }
  /// Grows by one with every change of any body's state (an accepted twist, an applied set pose,
  /// a restore, a take-over, a body forgotten): a checkpoint that sees the same value has nothing
  /// new to write.
  std::uint64_t changes() const noexcept { return changes_.load(std::memory_order_relaxed); }
  /// Whether poses may leave now (the admission's word).
  bool publishing() noexcept {
    std::lock_guard lock(mutex_);
    return admission_->publishing();
  }
  Stats& stats() noexcept { return stats_; }
  const Stats& stats() const noexcept { return stats_; }
  /// The pipeline's counters, by name (docs/protocol.md §Counters).
  void add_counters(Counters& counters) const;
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
    give_way();
    std::lock_guard lock(mutex_);
    return visit_chunk_locked(cursor, max_slots, f);
  }
  /// Waits (at most kGiveWay) while a sample waits for the lock.
  void give_way() const noexcept {
    const auto give_up = std::chrono::steady_clock::now() + kGiveWay;
    while (waiting_.load(std::memory_order_relaxed) != 0 && std::chrono::steady_clock::now() < give_up)
      std::this_thread::yield();
  }
  template <class F>
  std::size_t visit_chunk_locked(std::size_t cursor, std::size_t max_slots, F&& f) {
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
  /// What the registry has of a body, as the admission is told.
  Admission::Body body_is(const BodyEntry* found) const noexcept {
    return found != nullptr   ? Admission::Body::Known
           : registry_.full() ? Admission::Body::NoRoom
                              : Admission::Body::New;
  }
  /// The body's state changed: the next snapshot of changed bodies has it, a checkpoint is due.
  void changed(BodyEntry& body) noexcept {
    body.state_unwritten = true;
    changes_.fetch_add(1, std::memory_order_relaxed);
  }
  /// forget() with the lock held; `body` is the entry's own: it is copied before the entry goes.
  void forget_locked(const BodyEntry& body, Leave how) noexcept;
  /// The body's latest pose to every sink, counted; nothing while the admission keeps poses in.
  void publish(const BodyEntry& body) noexcept;
  /// The body `body`, new to the registry, from `seed` (emptied): its state, then its samples.
  /// nullptr: the registry is full. Throws as Registry::find_or_add does.
  BodyEntry* start_body(std::string_view body, BodySeed& seed, std::int64_t now_ns);
  /// Pushes one sample into the body's timeline, counted; true if accepted.
  bool push(BodyEntry& body, const TwistArrival& twist) noexcept;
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
  Admission default_admission_;
  Admission* admission_;
  BodySeed seed_;  ///< reused under the lock: a seed's samples keep their storage
  std::vector<PoseSink*> sinks_;
  SampleTap* tap_ = nullptr;
  std::shared_ptr<spdlog::logger> log_;
  std::int64_t reject_interval_ns_;
  std::atomic<std::uint64_t> changes_{0};
  bool keep_leaves_ = false;
  std::vector<std::pair<std::string, Leave>> leaves_;
  Stats stats_;
  std::array<RateLimit, kRejectSlots> limits_{};
};

}  // namespace dualpose::service
