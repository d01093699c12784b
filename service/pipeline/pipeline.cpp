#include "pipeline/pipeline.hpp"

#include <algorithm>
#include <utility>

namespace dualpose::service {

Pipeline::Pipeline(const IntegratorConfig& config, const HistoryConfig& history, std::uint32_t max_bodies,
                   std::vector<PoseSink*> sinks, std::shared_ptr<spdlog::logger> log,
                   std::int64_t reject_log_interval_ns, Admission* admission)
    : registry_(config, history, max_bodies),
      admission_(admission != nullptr ? admission : &default_admission_),
      sinks_(std::move(sinks)),
      log_(std::move(log)),
      reject_interval_ns_(reject_log_interval_ns) {}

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
  if (!admission_->publishing()) return;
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
  // A standby published nothing, so its sinks hold nothing of the body to release.
  if (admission_->publishing())
    for (PoseSink* sink : sinks_) sink->forget(name, how);
  registry_.remove(name.view());
  changes_.fetch_add(1, std::memory_order_relaxed);
  if (keep_leaves_) try {
      leaves_.emplace_back(name.view(), how);
    } catch (...) {  // out of memory: its state record stays until the instance stops
      stats_.snapshot_failures.fetch_add(1, std::memory_order_relaxed);
    }
}

void Pipeline::keep_leaves() noexcept {
  std::lock_guard lock(mutex_);
  keep_leaves_ = true;
}

std::vector<std::pair<std::string, Leave>> Pipeline::take_leaves() noexcept {
  std::lock_guard lock(mutex_);
  return std::exchange(leaves_, {});
}

bool Pipeline::forget(std::string_view body, Leave how) noexcept {
  std::lock_guard lock(mutex_);
  const BodyEntry* b = registry_.find(body);
  if (b == nullptr) return false;
  forget_locked(*b, how);
  return true;
}

Pipeline::Chunk Pipeline::catch_up_chunk(std::size_t cursor, std::size_t max_slots,
                                         std::span<PoseSink* const> sinks) noexcept {
  Chunk c;
  PublishCount total;
  give_way();
  std::lock_guard lock(mutex_);
  if (!admission_->publishing()) return c;  // a standby publishes nothing, not even a catch-up
  c.next = visit_chunk_locked(cursor, max_slots, [&](BodyEntry& b) {
    if (!b.timeline.started()) return;
    const PoseUpdate update = update_of(b);
    for (PoseSink* sink : sinks) {
      const PublishCount n = sink->catch_up(update);
      total.written += n.written;
      total.failed += n.failed;
    }
    ++c.visited;
  });
  stats_.poses_published.fetch_add(total.written, std::memory_order_relaxed);
  stats_.catch_up_poses.fetch_add(total.written, std::memory_order_relaxed);
  if (total.failed != 0) {
    stats_.publish_errors.fetch_add(total.failed, std::memory_order_relaxed);
    stats_.catch_up_failed.fetch_add(total.failed, std::memory_order_relaxed);
  }
  return c;
}

Pipeline::Chunk Pipeline::snapshot_chunk(std::size_t cursor, std::size_t max_slots, bool changed_only,
                                         std::vector<NamedState>& out) noexcept {
  Chunk c;
  try {
    // Room for the whole chunk before the lock: a reallocation under it would move every state
    // copied so far (at 10^6 bodies, ~0.7 GB: a twist waited 1.7 s, BENCHMARKS.md "A million bodies").
    if (out.capacity() - out.size() < max_slots) out.reserve(std::max(out.size() + max_slots, 2 * out.capacity()));
    c.next = visit_chunk(cursor, max_slots, [&](BodyEntry& b) {
      if (changed_only && !b.state_unwritten) return;
      out.push_back(NamedState{std::string(b.name.view()), b.timeline.snapshot(false)});
      if (changed_only) b.state_unwritten = false;
      ++c.visited;
    });
  } catch (...) {  // out of memory for the copies: what was copied is returned, the rest waits
    stats_.snapshot_failures.fetch_add(1, std::memory_order_relaxed);
    c.next = 0;
  }
  return c;
}

std::vector<NamedState> Pipeline::snapshot(bool changed_only) noexcept {
  std::vector<NamedState> out;
  Chunk c;
  do {
    c = snapshot_chunk(c.next, kBodiesPerChunk, changed_only, out);
  } while (c.next != 0);
  return out;
}

std::optional<RestoreStatus> Pipeline::restore(std::string_view body, const TimelineSnapshot& snapshot) noexcept {
  std::lock_guard lock(mutex_);
  try {
    BodyEntry* b = registry_.find_or_add(body);
    if (b == nullptr) return std::nullopt;
    const RestoreStatus status = b->timeline.restore(snapshot);
    if (status == RestoreStatus::Invalid) return status;
    b->last_active_ns = steady_ns();  // idle from now: a restored body gets service.body_idle_s to come back
    changed(*b);
    return status;
  } catch (...) {
    return std::nullopt;
  }
}

BodyEntry* Pipeline::start_body(std::string_view body, BodySeed& seed, std::int64_t now_ns) {
  BodyEntry* entry = registry_.find_or_add(body);
  if (entry == nullptr) {
    seed.clear();
    return nullptr;
  }
  entry->last_active_ns = now_ns;                              // idle expiry counts from the take-over
  if (seed.state) (void)entry->timeline.restore(*seed.state);  // a seed's state was checked by the admission
  // The samples after that state, which its last owner integrated (or would have) after writing it.
  for (const TwistArrival& t : seed.samples) {
    if (entry->timeline.started() && t.sample.seq <= entry->timeline.seq()) continue;
    (void)push(*entry, t);
  }
  changed(*entry);
  seed.clear();
  return entry;
}

std::size_t Pipeline::take_over(std::span<const std::string> bodies, std::int64_t now_ns) noexcept {
  std::size_t taken = 0;
  for (std::size_t i = 0; i < bodies.size(); i += kTakeOversPerLock) {
    const auto lock = lock_for_sample();
    for (std::size_t j = i; j < std::min(bodies.size(), i + kTakeOversPerLock); ++j) {
      // A full registry takes nobody in: the body's kept samples stay for when there is room.
      if (registry_.find(bodies[j]) != nullptr || registry_.full() || !admission_->seed(bodies[j], now_ns, seed_))
        continue;
      try {
        if (const BodyEntry* entry = start_body(bodies[j], seed_, now_ns)) {
          ++taken;
          if (entry->timeline.started()) publish(*entry);
        }
      } catch (...) {  // out of memory: the body comes in with its next sample
        seed_.clear();
      }
    }
  }
  return taken;
}

void Pipeline::on_twist(std::string_view body, const TwistArrival& twist) noexcept {
  const TwistSample& sample = twist.sample;
  const std::int64_t arrival_ns = twist.arrival_ns;
  stats_.twists_received.fetch_add(1, std::memory_order_relaxed);
  if (body.empty()) return reject(slot(Reject::EmptyBody), body, sample.seq, arrival_ns);
  if (body.size() > wire::kMaxNameBytes) return reject(slot(Reject::BodyTooLong), body, sample.seq, arrival_ns);
  const auto lock = lock_for_sample();
  BodyEntry* state = registry_.find(body);
  switch (admission_->admit_twist(body, twist, body_is(state), seed_)) {
    case Admission::Verdict::Integrate: break;
    case Admission::Verdict::Skip:
    case Admission::Verdict::Kept: seed_.clear(); return;
  }
  try {
    if (state == nullptr) state = start_body(body, seed_, arrival_ns);
  } catch (...) {
    seed_.clear();
    return reject(slot(Reject::Internal), body, sample.seq, arrival_ns);
  }
  if (state == nullptr) return reject(slot(Reject::TooManyBodies), body, sample.seq, arrival_ns);
  if (tap_ != nullptr) tap_->twist(state->name, twist);
  if (!push(*state, twist)) return;
  state->last_active_ns = arrival_ns;
  changed(*state);
  publish(*state);
  const std::int64_t done = steady_ns();
  stats_.latency.record(static_cast<std::uint64_t>(done > arrival_ns ? done - arrival_ns : 0));
}

bool Pipeline::push(BodyEntry& body, const TwistArrival& twist) noexcept {
  const bool started = body.timeline.started();
  const std::uint64_t last_seq = body.timeline.seq();
  const PushResult result = body.timeline.push(twist.sample, twist.source);
  count(result.event, body);
  if (!accepted(result.status)) {
    reject(slot(result.status), body.name.view(), twist.sample.seq, twist.arrival_ns);
    return false;
  }
  if (result.status == SampleStatus::AcceptedGapReset) stats_.gap_resets.fetch_add(1, std::memory_order_relaxed);
  // Samples the body's sender numbered but that never came (lost on the way, or overwritten in a
  // keep-last reader that fell behind): the poses after them are not those of every sample.
  if (started && twist.seq_counts && result.event == TimelineEvent::None && twist.sample.seq > last_seq + 1)
    stats_.seqs_missed.fetch_add(twist.sample.seq - last_seq - 1, std::memory_order_relaxed);
  return true;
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
  BodyEntry* state = registry_.find(body);
  if (admission_->admit_set_pose(body, body_is(state), seed_) != Admission::Verdict::Integrate) {
    seed_.clear();
    return std::nullopt;
  }
  try {
    if (state == nullptr) state = start_body(body, seed_, steady_ns());
  } catch (...) {
    seed_.clear();
    return bad_input("out of memory adding the body");
  }
  if (state == nullptr) return bad_input("a new body when service.max_bodies are known");
  if (tap_ != nullptr) tap_->set_pose(state->name, stamp_ns, pose);
  const SetPoseStatus status = state->timeline.set_pose(stamp_ns, pose);
  stats_.set_pose[static_cast<std::size_t>(status)].fetch_add(1, std::memory_order_relaxed);
  if (applied(status)) {
    state->last_active_ns = steady_ns();
    changed(*state);
  }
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

void Pipeline::add_counters(Counters& counters) const {
  const Stats& s = stats_;
  counters.add("twists_received", s.twists_received);
  counters.add("twists_rejected", s.twists_rejected);
  for (std::size_t i = 0; i < kRejectSlots; ++i) {
    // Only the rejecting verdicts: an accepted sample is never counted as one.
    if (i < kEnumCount<SampleStatus> && accepted(static_cast<SampleStatus>(i))) continue;
    counters.add(std::string("rejected_") + slot_name(i), s.rejected[i]);
  }
  counters.add("poses_published", s.poses_published);
  counters.add("publish_errors", s.publish_errors);
  counters.add("catch_up_poses", s.catch_up_poses);
  counters.add("catch_up_failed", s.catch_up_failed);
  counters.add("gap_resets", s.gap_resets);
  counters.add("seqs_missed", s.seqs_missed);
  counters.add("session_restarts", s.session_restarts);
  counters.add("clock_resets", s.clock_resets);
  counters.add("reordered", s.reordered);
  counters.add("bodies_expired", s.bodies_expired);
  counters.add("snapshot_failures", s.snapshot_failures);
  for (std::size_t i = 0; i < kSetPoseStatuses; ++i) {
    const std::string_view name = to_string(static_cast<SetPoseStatus>(i));  // "applied", "set_pose_too_old", ...
    counters.add(name.substr(0, 9) == "set_pose_" ? std::string(name) : "set_pose_" + std::string(name), s.set_pose[i]);
  }
  counters.add("set_pose_bad_input", s.set_pose_bad_input);
}

}  // namespace dualpose::service
