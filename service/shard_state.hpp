#pragma once
// What the pipeline consults, under its lock, when this instance is one shard of several
// (README "Scaling out"): who owns each body now, the twists kept of the others' bodies, and
// the latest state the others published of theirs.
#include "shard_backlog.hpp"
#include "shard_map.hpp"

#include <dualpose/body_timeline.hpp>

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dualpose::service {

struct ShardState {
  /// Before this instance joins, `map` holds only the others: it owns nothing and keeps every twist.
  ShardMap map;
  ShardBacklog backlog;
  /// The latest state another instance published of `body` (the state topic's reader cache), if any.
  std::function<std::optional<TimelineSnapshot>(std::string_view body)> mirrored;
  /// Every body with a published state (candidates of a take-over that sent nothing lately).
  std::function<std::vector<std::string>()> mirrored_bodies;
};

}  // namespace dualpose::service
