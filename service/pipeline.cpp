#include "pipeline.hpp"

#include <algorithm>
#include <cmath>

namespace dualpose::service {

std::int64_t log_interval_ns(double seconds) noexcept {
  const double s = std::clamp(std::isnan(seconds) ? 0.0 : seconds, 0.0, kMaxRejectLogInterval);
  return static_cast<std::int64_t>(std::llround(s * 1e9));
}

Pipeline::Pipeline(const IntegratorConfig& config, const HistoryConfig& history, std::uint32_t max_bodies,
                   std::vector<PoseSink*> sinks, std::shared_ptr<spdlog::logger> log, double reject_log_interval_s)
    : registry_(config, history, max_bodies),
      sinks_(std::move(sinks)),
      log_(std::move(log)),
      reject_interval_ns_(log_interval_ns(reject_log_interval_s)) {}

void Pipeline::reject(std::size_t s, std::string_view body, std::uint64_t seq, std::int64_t now_ns) noexcept {
  stats_.twists_rejected.fetch_add(1, std::memory_order_relaxed);
  stats_.rejected[s].fetch_add(1, std::memory_order_relaxed);
  RateLimit& limit = limits_[s];
  std::int64_t next = limit.next_ns.load(std::memory_order_relaxed);
  // One thread wins the right to log for this interval; the others only count.
  if (now_ns < next ||
      !limit.next_ns.compare_exchange_strong(next, now_ns + reject_interval_ns_, std::memory_order_relaxed)) {
    limit.suppressed.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const std::uint64_t more = limit.suppressed.exchange(0, std::memory_order_relaxed);
  try {
    // Async logger with overrun_oldest: formats here into a stack buffer, enqueues, never waits.
    log_->warn("rejected twist: body=\"{}\" seq={} reason={} (+{} more of this reason since the last report)", body,
               seq, slot_name(s), more);
  } catch (...) {
  }
}

void Pipeline::on_undecodable(std::string_view body, std::uint64_t seq, std::size_t reason) noexcept {
  stats_.twists_received.fetch_add(1, std::memory_order_relaxed);
  reject(reason < kRejectSlots ? reason : slot(Reject::Internal), body, seq, steady_ns());
}

void Pipeline::count(TimelineEvent event, BodyEntry& body) noexcept {
  switch (event) {
    case TimelineEvent::None: return;
    case TimelineEvent::SessionRestart: stats_.session_restarts.fetch_add(1, std::memory_order_relaxed); return;
    case TimelineEvent::Reordered: stats_.reordered.fetch_add(1, std::memory_order_relaxed); return;
    case TimelineEvent::ClockReset:
      stats_.clock_resets.fetch_add(1, std::memory_order_relaxed);
      if (body.clock_reset_logged) return;
      body.clock_reset_logged = true;
      try {
        log_->warn(
            "body \"{}\": its stamps or seqs went back (a clock or seq reset); it re-anchored at stamp {} seq {}, "
            "pose kept (logged once per body; counted clock_resets)",
            body.name.view(), body.timeline.stamp_ns(), body.timeline.seq());
      } catch (...) {
      }
      return;
  }
}

void Pipeline::publish(const BodyEntry& body) noexcept {
  body.state_unwritten = true;  // every change of a body's state publishes its pose
  const PoseUpdate update = update_of(body);
  PublishCount total;
  for (PoseSink* sink : sinks_) {
    const PublishCount c = sink->publish(update);
    total.written += c.written;
    total.failed += c.failed;
  }
  stats_.poses_published.fetch_add(total.written, std::memory_order_relaxed);
  if (total.failed != 0) stats_.publish_errors.fetch_add(total.failed, std::memory_order_relaxed);
}

void Pipeline::forget_locked(const BodyEntry& body, Leave how) noexcept {
  const BodyName name = body.name;  // the entry, and its name, go with remove()
  for (PoseSink* sink : sinks_) sink->forget(name, how);
  registry_.remove(name.view());
}

bool Pipeline::forget(std::string_view body, Leave how) noexcept {
  std::lock_guard lock(mutex_);
  const BodyEntry* b = registry_.find(body);
  if (b == nullptr) return false;
  forget_locked(*b, how);
  return true;
}

Pipeline::Expiry Pipeline::expire_idle(std::size_t cursor, std::size_t max_slots,
                                       std::int64_t idle_before_ns) noexcept {
  Expiry e;
  e.next = visit_chunk(cursor, max_slots, [&](BodyEntry& b) {
    if (b.last_active_ns >= idle_before_ns) return;
    forget_locked(b, Leave::Gone);
    ++e.expired;
  });
  if (e.expired != 0) stats_.bodies_expired.fetch_add(e.expired, std::memory_order_relaxed);
  return e;
}

void Pipeline::on_twist(std::string_view body, const TwistSample& sample, std::int64_t arrival_ns, SeqFrom seq_from,
                        SourceId source) noexcept {
  stats_.twists_received.fetch_add(1, std::memory_order_relaxed);
  if (body.empty()) return reject(slot(Reject::EmptyBody), body, sample.seq, arrival_ns);
  if (body.size() > wire::kMaxNameBytes) return reject(slot(Reject::BodyTooLong), body, sample.seq, arrival_ns);
  const auto lock = lock_for_sample();
  if (shard_ != nullptr && !shard_->map.owns(body)) {
    shard_->backlog.keep(body, KeptTwist{sample, source, arrival_ns, seq_from == SeqFrom::Sample});
    stats_.shard_twists_kept.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  BodyEntry* state = nullptr;
  try {
    state = registry_.find(body);
    if (state == nullptr && shard_ != nullptr) {
      state = adopt(body, &sample, arrival_ns, /*force=*/seq_from == SeqFrom::NextOfBody);
      // nullptr: its last owner's state is on its way (kept until it comes), or the registry is full.
      if (state == nullptr && shard_->waiting.count(std::string(body)) == 0)
        return reject(slot(Reject::TooManyBodies), body, sample.seq, arrival_ns);
      if (state == nullptr) {
        shard_->backlog.keep(body, KeptTwist{sample, source, arrival_ns, true});
        stats_.shard_twists_kept.fetch_add(1, std::memory_order_relaxed);
        return;
      }
    } else if (state == nullptr) {
      state = registry_.find_or_add(body);
    }
  } catch (...) {
    return reject(slot(Reject::Internal), body, sample.seq, arrival_ns);
  }
  if (state == nullptr) return reject(slot(Reject::TooManyBodies), body, sample.seq, arrival_ns);
  if (!push(*state, sample, seq_from, source, arrival_ns)) return;
  state->last_active_ns = arrival_ns;
  publish(*state);
  const std::int64_t done = steady_ns();
  stats_.latency.record(static_cast<std::uint64_t>(done > arrival_ns ? done - arrival_ns : 0));
}

bool Pipeline::push(BodyEntry& body, const TwistSample& sample, SeqFrom seq_from, SourceId source,
                    std::int64_t arrival_ns) noexcept {
  TwistSample numbered;
  const TwistSample* pushed = &sample;
  if (seq_from == SeqFrom::NextOfBody) {
    // Numbered under the lock, from the body's own state: a rejected sample uses no number, and
    // a body whose state was restored (or was fed by a numbered transport) counts on from there.
    numbered = sample;
    numbered.seq = body.timeline.seq() + 1;
    pushed = &numbered;
  }
  const PushResult result = body.timeline.push(*pushed, source);
  count(result.event, body);
  if (!accepted(result.status)) {
    reject(slot(result.status), body.name.view(), pushed->seq, arrival_ns);
    return false;
  }
  if (result.status == SampleStatus::AcceptedGapReset) stats_.gap_resets.fetch_add(1, std::memory_order_relaxed);
  return true;
}

BodyEntry* Pipeline::adopt(std::string_view body, const TwistSample* next, std::int64_t now_ns, bool force) {
  std::optional<TimelineSnapshot> mirrored = shard_->mirrored ? shard_->mirrored(body) : std::nullopt;
  if (mirrored && snapshot_problem(*mirrored) != nullptr) {
    try {
      log_->warn("shard: body \"{}\": the state another instance published is invalid; not used", body);
    } catch (...) {
    }
    mirrored.reset();
  }
  std::deque<KeptTwist>* kept = shard_->backlog.find(body);
  // The first seq the body needs after that state, and the first one there is to replay.
  const std::uint64_t needed = mirrored ? mirrored->core.seq + 1 : 1;
  const bool numbered = kept == nullptr || kept->empty() || kept->front().numbered;
  const std::uint64_t available = kept != nullptr && !kept->empty() ? kept->front().sample.seq
                                  : next != nullptr                 ? next->seq
                                                                    : needed;
  const bool hole = numbered && available > needed;
  if (hole && !force) {
    const auto [it, first] = shard_->waiting.try_emplace(std::string(body), now_ns + shard_->adopt_wait_ns);
    if (now_ns < it->second) return nullptr;
  }
  shard_->waiting.erase(std::string(body));
  BodyEntry* entry = registry_.find_or_add(body);
  if (entry == nullptr) return nullptr;
  entry->last_active_ns = now_ns;  // idle expiry counts from the take-over
  if (mirrored && entry->timeline.restore(*mirrored) != RestoreStatus::Invalid)
    stats_.shard_bodies_restored.fetch_add(1, std::memory_order_relaxed);
  if (hole) {
    stats_.shard_gaps.fetch_add(1, std::memory_order_relaxed);
    try {
      log_->warn(
          "shard: body \"{}\" taken over {} with seqs {}..{} missing (no state record reached back to the twists "
          "kept here in time)",
          body, mirrored ? "from its state record" : "afresh", needed, available - 1);
    } catch (...) {
    }
  }
  // The twists after that state, which its last owner integrated (or would have) after writing it.
  const std::deque<KeptTwist> backlog = shard_->backlog.take(body);
  if (entry->timeline.started() || !backlog.empty()) try {
      log_->debug("shard: taking over body \"{}\" at seq {} ({}), {} twists kept (seqs {}..{})", body,
                  entry->timeline.seq(), entry->timeline.started() ? "from its state record" : "afresh", backlog.size(),
                  backlog.empty() ? 0 : backlog.front().sample.seq, backlog.empty() ? 0 : backlog.back().sample.seq);
    } catch (...) {
    }
  for (const KeptTwist& k : backlog) {
    const bool started = entry->timeline.started();
    const bool newer =
        k.numbered ? k.sample.seq > entry->timeline.seq() : k.sample.stamp_ns > entry->timeline.stamp_ns();
    if (started && !newer) continue;
    (void)push(*entry, k.sample, k.numbered ? SeqFrom::Sample : SeqFrom::NextOfBody, k.source, k.arrival_ns);
  }
  return entry;
}

Pipeline::Rebalance Pipeline::rebalance(ShardMap map, const std::vector<std::string>& mirrored,
                                        std::size_t chunk) noexcept {
  Rebalance r;
  std::vector<std::string> leaving, coming;
  try {
    std::lock_guard lock(mutex_);
    if (shard_ == nullptr) return r;
    shard_->map = std::move(map);
    // From here on the twist path routes by the new map; a body not handled yet is taken over by
    // its next twist, or below.
    registry_.for_each([&](const BodyEntry& b) {
      if (!shard_->map.owns(b.name.view())) leaving.emplace_back(b.name.view());
    });
    shard_->backlog.for_each_body([&](std::string_view b) {
      if (shard_->map.owns(b)) coming.emplace_back(b);
    });
    for (const std::string& b : mirrored)
      if (shard_->map.owns(b)) coming.push_back(b);
  } catch (...) {
    try {
      log_->error("shard: rebalancing ran out of memory; bodies not yet taken over start at their next twist");
    } catch (...) {
    }
  }
  for (std::size_t i = 0; i < leaving.size(); i += chunk) {
    std::lock_guard lock(mutex_);
    for (std::size_t j = i; j < std::min(leaving.size(), i + chunk); ++j) {
      const BodyEntry* body = shard_->map.owns(leaving[j]) ? nullptr : registry_.find(leaving[j]);
      if (body == nullptr) continue;
      forget_locked(*body, Leave::Moved);
      ++r.moved_out;
    }
  }
  const std::int64_t now = steady_ns();
  for (std::size_t i = 0; i < coming.size(); i += chunk) {
    std::lock_guard lock(mutex_);
    for (std::size_t j = i; j < std::min(coming.size(), i + chunk); ++j) {
      if (!shard_->map.owns(coming[j]) || registry_.find(coming[j]) != nullptr) continue;  // kept and mirrored both
      try {
        BodyEntry* entry = adopt(coming[j], nullptr, now, false);
        if (entry == nullptr) continue;
        ++r.taken;
        if (entry->timeline.started()) publish(*entry);
      } catch (...) {
      }
    }
  }
  {
    std::lock_guard lock(mutex_);
    r.waiting = shard_->waiting.size();
  }
  stats_.shard_bodies_moved_out.fetch_add(r.moved_out, std::memory_order_relaxed);
  stats_.shard_bodies_taken.fetch_add(r.taken, std::memory_order_relaxed);
  return r;
}

std::size_t Pipeline::adopt_waiting(std::int64_t now_ns) noexcept {
  std::size_t taken = 0;
  std::lock_guard lock(mutex_);
  if (shard_ == nullptr || shard_->waiting.empty()) return 0;
  try {
    std::vector<std::pair<std::string, std::int64_t>> waiting(shard_->waiting.begin(), shard_->waiting.end());
    for (const auto& [body, deadline] : waiting) {
      if (!shard_->map.owns(body)) {
        shard_->waiting.erase(body);
        continue;
      }
      BodyEntry* entry = adopt(body, nullptr, now_ns, now_ns >= deadline);
      if (entry == nullptr) continue;
      ++taken;
      if (entry->timeline.started()) publish(*entry);
    }
  } catch (...) {
  }
  stats_.shard_bodies_taken.fetch_add(taken, std::memory_order_relaxed);
  return taken;
}

void Pipeline::on_undecodable_set_pose(std::string_view why) noexcept {
  stats_.set_pose_bad_input.fetch_add(1, std::memory_order_relaxed);
  try {
    log_->warn("set pose refused: the message did not decode: {}", why);
  } catch (...) {
  }
}

std::optional<SetPoseStatus> Pipeline::on_set_pose(std::string_view body, std::int64_t stamp_ns,
                                                   const DualQuaternion& pose) noexcept {
  SetPoseStatus refused = SetPoseStatus::NonFinite;
  if (pose.allFinite()) {
    if (dualpose::detail::near_unit(pose)) return on_set_pose(body, stamp_ns, Pose::from_dual_quaternion(pose));
    refused = SetPoseStatus::NotUnit;
  }
  stats_.set_pose[static_cast<std::size_t>(refused)].fetch_add(1, std::memory_order_relaxed);
  try {
    log_->warn("set pose refused: body=\"{}\" stamp_ns={}: {}", body, stamp_ns, to_string(refused));
  } catch (...) {
  }
  return refused;
}

std::optional<SetPoseStatus> Pipeline::on_set_pose(std::string_view body, std::int64_t stamp_ns,
                                                   const Pose& pose) noexcept {
  auto bad_input = [&](const char* why) -> std::optional<SetPoseStatus> {
    stats_.set_pose_bad_input.fetch_add(1, std::memory_order_relaxed);
    try {
      log_->warn("set pose refused: body=\"{}\" stamp_ns={}: {}", body, stamp_ns, why);
    } catch (...) {
    }
    return std::nullopt;
  };
  if (body.empty()) return bad_input("empty body name");
  if (body.size() > wire::kMaxNameBytes) return bad_input("body name longer than the wire's limit");
  const auto lock = lock_for_sample();
  if (shard_ != nullptr && !shard_->map.owns(body)) {  // its owner applies it (and publishes its state)
    stats_.shard_set_poses_skipped.fetch_add(1, std::memory_order_relaxed);
    return std::nullopt;
  }
  BodyEntry* state = nullptr;
  try {
    state = registry_.find(body);
    if (state == nullptr)
      state = shard_ != nullptr ? adopt(body, nullptr, steady_ns(), true) : registry_.find_or_add(body);
  } catch (...) {
    return bad_input("out of memory adding the body");
  }
  if (state == nullptr) return bad_input("a new body when service.max_bodies are known");
  const SetPoseStatus status = state->timeline.set_pose(stamp_ns, pose);
  if (applied(status)) state->last_active_ns = steady_ns();
  stats_.set_pose[static_cast<std::size_t>(status)].fetch_add(1, std::memory_order_relaxed);
  try {
    if (applied(status))
      log_->debug("set pose: body=\"{}\" stamp_ns={}: {}", body, stamp_ns, to_string(status));
    else
      log_->warn("set pose refused: body=\"{}\" stamp_ns={}: {}", body, stamp_ns, to_string(status));
  } catch (...) {
  }
  // A body not started publishes nothing until its first twist (nothing is integrated before it).
  if (status == SetPoseStatus::Applied || status == SetPoseStatus::Rewound) publish(*state);
  return status;
}

}  // namespace dualpose::service
