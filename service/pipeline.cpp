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
  BodyEntry* state = nullptr;
  try {
    state = registry_.find_or_add(body);
  } catch (...) {
    return reject(slot(Reject::Internal), body, sample.seq, arrival_ns);
  }
  if (state == nullptr) return reject(slot(Reject::TooManyBodies), body, sample.seq, arrival_ns);

  TwistSample numbered;
  const TwistSample* push = &sample;
  if (seq_from == SeqFrom::NextOfBody) {
    // Numbered under the lock, from the body's own state: a rejected sample uses no number, and
    // a body whose state was restored (or was fed by a numbered transport) counts on from there.
    numbered = sample;
    numbered.seq = state->timeline.seq() + 1;
    push = &numbered;
  }
  const PushResult result = state->timeline.push(*push, source);
  count(result.event, *state);
  if (!accepted(result.status)) return reject(slot(result.status), body, push->seq, arrival_ns);
  if (result.status == SampleStatus::AcceptedGapReset) stats_.gap_resets.fetch_add(1, std::memory_order_relaxed);

  state->last_active_ns = arrival_ns;
  publish(*state);
  const std::int64_t done = steady_ns();
  stats_.latency.record(static_cast<std::uint64_t>(done > arrival_ns ? done - arrival_ns : 0));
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
  BodyEntry* state = nullptr;
  try {
    state = registry_.find_or_add(body);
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
