#pragma once
// What the pipeline consults, under its lock, when this instance is one shard of several
// (README "Scaling out"): who owns each body now, the twists kept of the others' bodies, and
// the latest state the others published of theirs.
#include "shard_backlog.hpp"
#include "shard_map.hpp"

#include <dualpose/body_timeline.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace dualpose::service {

struct ShardState {
  /// Before this instance joins, `map` holds only the others: it owns nothing and keeps every twist.
  ShardMap map;
  ShardBacklog backlog;
  /// The latest state another instance published of `body` (the state topic's reader cache), if any.
  std::function<std::optional<TimelineSnapshot>(std::string_view body)> mirrored;
  /// How long a body this instance now owns may wait for a state record that reaches back to its
  /// oldest kept twist (the record is on its way, or the twists before it were never kept) before
  /// it starts from what there is, with a gap (counted shard_gaps, logged).
  std::int64_t adopt_wait_ns = 0;
  /// Owned bodies waiting so, with their deadline (steady ns). Under the pipeline's lock.
  std::unordered_map<std::string, std::int64_t> waiting;
};

}  // namespace dualpose::service
