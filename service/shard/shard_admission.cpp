#include "shard/shard_admission.hpp"

#include <algorithm>

namespace dualpose::service {

ShardAdmission::ShardAdmission(ShardMap map, ShardBacklog backlog, std::int64_t adopt_wait_ns, Mirror mirror,
                               std::shared_ptr<spdlog::logger> log)
    : map_(std::move(map)),
      backlog_(std::move(backlog)),
      adopt_wait_ns_(adopt_wait_ns),
      mirror_(std::move(mirror)),
      log_(std::move(log)) {}

void ShardAdmission::keep(std::string_view body, const TwistArrival& twist) noexcept {
  backlog_.keep(body, twist);
  stats_.twists_kept.fetch_add(1, std::memory_order_relaxed);
}

Admission::Verdict ShardAdmission::admit_twist(std::string_view body, const TwistArrival& twist, Body known,
                                               BodySeed& seed) noexcept {
  std::lock_guard lock(mutex_);
  if (!map_.owns(body)) {
    keep(body, twist);
    return Verdict::Kept;
  }
  // A full registry refuses the body (too_many_bodies): its kept twists stay for later.
  if (known != Body::New || prepare_seed(body, &twist, twist.arrival_ns, /*may_wait=*/true, seed))
    return Verdict::Integrate;
  keep(body, twist);  // its last owner's state is on its way: kept until it comes
  return Verdict::Kept;
}

Admission::Verdict ShardAdmission::admit_set_pose(std::string_view body, Body known, BodySeed& seed) noexcept {
  std::lock_guard lock(mutex_);
  if (!map_.owns(body)) {  // its owner applies it (and publishes its state)
    stats_.set_poses_skipped.fetch_add(1, std::memory_order_relaxed);
    return Verdict::Skip;
  }
  // A set pose does not wait: the body starts now, from what there is.
  if (known == Body::New) (void)prepare_seed(body, nullptr, 0, /*may_wait=*/false, seed);
  return Verdict::Integrate;
}

bool ShardAdmission::seed(std::string_view body, std::int64_t now_ns, BodySeed& seed) noexcept {
  std::lock_guard lock(mutex_);
  if (!map_.owns(body)) {
    if (const auto it = waiting_.find(body); it != waiting_.end()) waiting_.erase(it);
    return false;
  }
  return prepare_seed(body, nullptr, now_ns, /*may_wait=*/true, seed);
}

bool ShardAdmission::prepare_seed(std::string_view body, const TwistArrival* next, std::int64_t now_ns, bool may_wait,
                                  BodySeed& seed) noexcept {
  try {
    std::optional<TimelineSnapshot> mirrored = mirror_ ? mirror_(body) : std::nullopt;
    if (mirrored && snapshot_problem(*mirrored) != nullptr) {
      log_->warn("shard: body \"{}\": the state another instance published is invalid; not used", body);
      mirrored.reset();
    }
    const std::deque<TwistArrival>* kept = backlog_.find(body);
    const TwistArrival* first = kept != nullptr && !kept->empty() ? &kept->front() : next;
    // The first seq the body needs after that state, and the first one there is to replay. A seq
    // that is a stamp (ROS 2) says nothing of samples missed.
    const std::uint64_t needed = mirrored ? mirrored->core.seq + 1 : 1;
    const bool hole = first != nullptr && first->seq_counts && first->sample.seq > needed;
    auto waited = waiting_.find(body);
    if (hole && may_wait) {
      if (waited == waiting_.end()) waited = waiting_.emplace(std::string(body), now_ns + adopt_wait_ns_).first;
      if (now_ns < waited->second) return false;
    }
    if (waited != waiting_.end()) waiting_.erase(waited);
    if (hole) {
      stats_.gaps.fetch_add(1, std::memory_order_relaxed);
      log_->warn(
          "shard: body \"{}\" taken over {} with seqs {}..{} missing (no state record reached back to the twists "
          "kept here in time)",
          body, mirrored ? "from its state record" : "afresh", needed, first->sample.seq - 1);
    }
    seed.samples = backlog_.take(body);
    if (mirrored) stats_.bodies_restored.fetch_add(1, std::memory_order_relaxed);
    log_->debug("shard: taking over body \"{}\" at seq {} ({}), {} twists kept", body,
                mirrored ? mirrored->core.seq : 0, mirrored ? "from its state record" : "afresh", seed.samples.size());
    seed.state = std::move(mirrored);
    stats_.bodies_taken.fetch_add(1, std::memory_order_relaxed);
    return true;
  } catch (...) {  // out of memory: the body starts from nothing but this sample
    seed.clear();
    return true;
  }
}

void ShardAdmission::set_map(ShardMap map) {
  std::lock_guard lock(mutex_);
  map_ = std::move(map);
}

bool ShardAdmission::owns(std::string_view body) const noexcept {
  std::lock_guard lock(mutex_);
  return map_.owns(body);
}

std::vector<std::string> ShardAdmission::owned_candidates(const std::vector<std::string>& mirrored) const {
  std::vector<std::string> out;
  std::lock_guard lock(mutex_);
  backlog_.for_each_body([&](std::string_view b) {
    if (map_.owns(b)) out.emplace_back(b);
  });
  for (const auto& [b, deadline] : waiting_)
    if (map_.owns(b)) out.push_back(b);
  for (const std::string& b : mirrored)
    if (map_.owns(b)) out.push_back(b);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<std::string> ShardAdmission::waiting() const {
  std::vector<std::string> out;
  std::lock_guard lock(mutex_);
  out.reserve(waiting_.size());
  for (const auto& [b, deadline] : waiting_) out.push_back(b);
  return out;
}

std::vector<std::string> ShardAdmission::kept_bodies() const {
  std::vector<std::string> out;
  std::lock_guard lock(mutex_);
  out.reserve(backlog_.bodies());
  backlog_.for_each_body([&](std::string_view b) { out.emplace_back(b); });
  return out;
}

void ShardAdmission::prune(const std::vector<std::pair<std::string, std::uint64_t>>& records,
                           const std::vector<std::string>& kept, std::int64_t now_ns, std::size_t chunk) noexcept {
  for (std::size_t i = 0; i < records.size(); i += chunk) {
    std::lock_guard lock(mutex_);
    for (std::size_t j = i; j < std::min(records.size(), i + chunk); ++j)
      backlog_.drop_through(records[j].first, records[j].second);
  }
  for (std::size_t i = 0; i < kept.size(); i += chunk) {
    std::lock_guard lock(mutex_);
    for (std::size_t j = i; j < std::min(kept.size(), i + chunk); ++j) backlog_.expire(kept[j], now_ns);
  }
}

void ShardAdmission::add_counters(Counters& counters) const {
  counters.add("shard_twists_kept", stats_.twists_kept);
  counters.add("shard_set_poses_skipped", stats_.set_poses_skipped);
  counters.add("shard_bodies_taken", stats_.bodies_taken);
  counters.add("shard_bodies_restored", stats_.bodies_restored);
  counters.add("shard_gaps", stats_.gaps);
  counters.add("shard_bodies_moved_out", stats_.bodies_moved_out);
  counters.add("shard_bodies_waiting", [this] {
    std::lock_guard lock(mutex_);
    return static_cast<std::uint64_t>(waiting_.size());
  });
  counters.add("shard_backlog_twists", [this] {
    std::lock_guard lock(mutex_);
    return backlog_.kept();
  });
  counters.add("shard_backlog_dropped", [this] {
    std::lock_guard lock(mutex_);
    return backlog_.dropped();
  });
  counters.add("shard_backlog_lost", [this] {
    std::lock_guard lock(mutex_);
    return backlog_.lost();
  });
}

Rebalance rebalance(Pipeline& pipeline, ShardAdmission& admission, ShardMap map,
                    const std::vector<std::string>& mirrored) {
  Rebalance r;
  // From here on the twist path routes by the new map; a body not handled yet below is taken over
  // by its next twist.
  admission.set_map(std::move(map));
  Pipeline::Chunk c;
  do {
    c = pipeline.forget_chunk(c.next, Pipeline::kTakeOversPerLock, Leave::Moved,
                              [&](const BodyEntry& b) { return !admission.owns(b.name.view()); });
    r.moved_out += c.visited;
  } while (c.next != 0);
  admission.stats().bodies_moved_out.fetch_add(r.moved_out, std::memory_order_relaxed);
  r.taken = pipeline.take_over(admission.owned_candidates(mirrored), steady_ns());
  r.waiting = admission.waiting().size();
  return r;
}

}  // namespace dualpose::service
