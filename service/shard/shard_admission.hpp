#pragma once
// A shard's side of admission (docs/scaling.md §Shards): which samples this instance integrates
// when it is one of several that split the bodies between them.
//   - A body another member owns: its twists are kept (shard_backlog.hpp), for a take-over.
//   - A body this instance owns and does not have yet (a member left, or it just joined): it starts
//     from its last owner's state record and the twists kept here since, so that it continues
//     exactly where its last owner was. If the newest record does not reach back to the oldest
//     kept twist (the record is on its way, or the twists before it were never kept here), the
//     body waits for one, at most adopt_wait_ns, then starts from what there is: a gap, counted
//     (shard_gaps) and logged.
// The pipeline calls it under its own lock; this lock orders it with the coordinator's walks over
// the backlog on the main loop (the pipeline's lock is never taken while this one is held).
#include "pipeline/admission.hpp"
#include "pipeline/counters.hpp"
#include "pipeline/pipeline.hpp"
#include "shard/shard_backlog.hpp"
#include "shard/shard_map.hpp"

#include <spdlog/logger.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace dualpose::service {

class ShardAdmission final : public Admission {
 public:
  /// The latest state another instance published of `body` (the state topic's reader cache), if any.
  using Mirror = std::function<std::optional<TimelineSnapshot>(std::string_view body)>;
  /// Before this instance joins, `map` holds only the others: it owns nothing and keeps every twist.
  /// `adopt_wait_ns`: how long an owned body may wait for a state record that reaches back to its
  /// oldest kept twist.
  ShardAdmission(ShardMap map, ShardBacklog backlog, std::int64_t adopt_wait_ns, Mirror mirror,
                 std::shared_ptr<spdlog::logger> log);

  Verdict admit_twist(std::string_view body, const TwistArrival& twist, Body known, BodySeed& seed) noexcept override;
  Verdict admit_set_pose(std::string_view body, Body known, BodySeed& seed) noexcept override;
  bool seed(std::string_view body, std::int64_t now_ns, BodySeed& seed) noexcept override;

  /// From now on the bodies are split by `map` (a member came or went).
  void set_map(ShardMap map);
  bool owns(std::string_view body) const noexcept;
  /// The bodies `map` gives this instance among those kept here, those waiting, and `mirrored`
  /// (the bodies with a state record): the candidates of a take-over.
  std::vector<std::string> owned_candidates(const std::vector<std::string>& mirrored) const;
  /// The bodies waiting for their state record (Pipeline::take_over seeds them once it comes, or
  /// once their wait is over).
  std::vector<std::string> waiting() const;
  /// The bodies with kept twists.
  std::vector<std::string> kept_bodies() const;
  /// Drops each body's kept twists up to the seq of its newest state record (`records`: body, seq),
  /// and those older than the backlog's window at `now_ns`; `chunk` bodies per hold of the lock.
  void prune(const std::vector<std::pair<std::string, std::uint64_t>>& records, const std::vector<std::string>& kept,
             std::int64_t now_ns, std::size_t chunk = 256) noexcept;

  /// Counted here: twists kept, set poses left to their owner, bodies taken over (and of those
  /// restored from a record, and started with a gap), bodies given up (the coordinator counts them).
  struct Stats {
    std::atomic<std::uint64_t> twists_kept{0};
    std::atomic<std::uint64_t> set_poses_skipped{0};
    std::atomic<std::uint64_t> bodies_taken{0};
    std::atomic<std::uint64_t> bodies_restored{0};
    std::atomic<std::uint64_t> gaps{0};
    std::atomic<std::uint64_t> bodies_moved_out{0};
  };
  Stats& stats() noexcept { return stats_; }
  void add_counters(Counters& counters) const;

 private:
  /// Fills `seed` for owned body `body` new here, unless it must wait (false: only if `may_wait`).
  /// `next`: the twist that asks, if any. Under mutex_.
  bool prepare_seed(std::string_view body, const TwistArrival* next, std::int64_t now_ns, bool may_wait,
                    BodySeed& seed) noexcept;
  void keep(std::string_view body, const TwistArrival& twist) noexcept;

  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const noexcept { return std::hash<std::string_view>{}(s); }
  };

  mutable std::mutex mutex_;
  ShardMap map_;
  ShardBacklog backlog_;
  std::int64_t adopt_wait_ns_;
  Mirror mirror_;
  std::shared_ptr<spdlog::logger> log_;
  /// Owned bodies waiting for their state record, with their deadline (steady ns).
  std::unordered_map<std::string, std::int64_t, Hash, std::equal_to<>> waiting_;
  Stats stats_;
};

/// What a change of members did to one instance.
struct Rebalance {
  std::size_t moved_out = 0;  ///< bodies another member owns now: forgotten here (Leave::Moved)
  std::size_t taken = 0;      ///< bodies this instance owns now: brought in and published
  std::size_t waiting = 0;    ///< bodies it owns now whose state record has not come yet
};
/// The members are `map`'s from now on: each body `pipeline` has that another member owns is
/// forgotten, a chunk per hold of the lock, and each body this instance owns now among those kept
/// here, those waiting and `mirrored` (the bodies with a state record) is taken over.
Rebalance rebalance(Pipeline& pipeline, ShardAdmission& admission, ShardMap map,
                    const std::vector<std::string>& mirrored = {});

}  // namespace dualpose::service
