#pragma once
/// @file body_timeline.hpp
/// One body as the service keeps it: its integrator (integrator.hpp), its session
/// (session_rule.hpp) and its retained history (sample_history.hpp), and the operations on them:
///
/// - push(): a sample in order is integrated; a new writer starts a session; a stream the session
///   rejects takes over once it shows kTakeoverSamples consistent samples; a late sample inside
///   the reorder window is put in its place in stamp order and the body re-integrated from the
///   checkpoint before it (the corrected latest pose is then pose()).
/// - set_pose(): the body's pose at a stamp is a given pose: the start pose of a body not started,
///   the pose now for a stamp at or after the last one, or a rewind for a stamp inside the
///   retained history (the entries after it re-integrated from it); older: rejected.
///
/// Every path gives what BodyIntegrator gives for the same entries applied in stamp order, bit
/// for bit: the history's entries are re-applied by the very calls that applied them first
/// (apply()), from checkpoints that are copies of the integrator's state.
///
/// The state that survives a restart (snapshot()/restore(), and state_codec.hpp for its bytes):
/// the integrator's BodyState (pose, chart, the hold's samples, stamps, seq, frame) and the
/// SessionState (the session's writer, the replaced writer, a pending candidate). That is all the
/// future of in-order samples depends on. The history is optional in a snapshot: without it a
/// late sample or a set pose reaching before the snapshot is rejected as too old.
///
/// push() and set_pose() never throw and allocate nothing unless the history pool grows (see
/// sample_history.hpp); snapshot(true) and restore() of a snapshot with history are not hot.

#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "dualpose/integrator.hpp"
#include "dualpose/sample_history.hpp"
#include "dualpose/session_rule.hpp"

namespace dualpose {

/// The retained history and the reorder window (integrator.history_s, integrator.reorder_window_s).
struct HistoryConfig {
  double history_s = 0.5;            ///< retained span, seconds; 0: no history (no rewind, no reorder)
  std::uint32_t max_samples = 1024;  ///< retained entries at most (>= kBlockEntries), whatever the span
  double reorder_window_s = 0.0;     ///< a late sample this close to the last stamp is reordered; 0: off

  /// @throws std::invalid_argument with a message naming the bad field.
  void validate() const {
    auto seconds = [](double x, const char* name) {
      if (!(x >= 0.0 && x <= 1e9)) throw std::invalid_argument(std::string(name) + " must be in [0, 1e9] seconds");
    };
    seconds(history_s, "history_s");
    seconds(reorder_window_s, "reorder_window_s");
    if (reorder_window_s > history_s) throw std::invalid_argument("reorder_window_s must not exceed history_s");
    if (history_s > 0.0 && max_samples < static_cast<std::uint32_t>(kBlockEntries))
      throw std::invalid_argument("max_samples must be at least " + std::to_string(kBlockEntries));
  }
  static std::int64_t to_ns(double s) noexcept { return static_cast<std::int64_t>(std::llround(s * 1e9)); }
};

/// What a push did beyond its SampleStatus.
enum class TimelineEvent : std::uint8_t {
  None,
  SessionRestart,  ///< a new session began (status FirstSample, or the take-over's last push)
  ClockReset,      ///< the body re-anchored in time, its pose kept
  Reordered,       ///< a late sample was put in its place; the latest pose was corrected
};
inline const char* to_string(TimelineEvent e) noexcept {
  switch (e) {
    case TimelineEvent::None: return "none";
    case TimelineEvent::SessionRestart: return "session_restart";
    case TimelineEvent::ClockReset: return "clock_reset";
    case TimelineEvent::Reordered: return "reordered";
  }
  return "?";
}

struct PushResult {
  SampleStatus status = SampleStatus::Accepted;
  TimelineEvent event = TimelineEvent::None;
};

enum class SetPoseStatus : std::uint8_t {
  Started,            ///< a body not started takes it as its start pose
  Applied,            ///< at or after the last stamp: the pose now
  Rewound,            ///< inside the history: re-integrated, the latest pose corrected
  TooOld,             ///< before the retained history (set_pose_too_old)
  NonFinite,          ///< NaN or infinity in the pose
  NotUnit,            ///< not a unit dual quaternion (beyond kSetPoseUnitTolerance)
  IntegrationFailed,  ///< the re-integration failed; nothing changed
};
constexpr bool applied(SetPoseStatus s) noexcept {
  return s == SetPoseStatus::Started || s == SetPoseStatus::Applied || s == SetPoseStatus::Rewound;
}
inline const char* to_string(SetPoseStatus s) noexcept {
  switch (s) {
    case SetPoseStatus::Started: return "started";
    case SetPoseStatus::Applied: return "applied";
    case SetPoseStatus::Rewound: return "rewound";
    case SetPoseStatus::TooOld: return "set_pose_too_old";
    case SetPoseStatus::NonFinite: return "set_pose_non_finite";
    case SetPoseStatus::NotUnit: return "set_pose_not_unit";
    case SetPoseStatus::IntegrationFailed: return "set_pose_integration_failed";
  }
  return "?";
}

/// How far from unit a set pose (or a restored one) may be: |q_r|^2 - 1 and q_r . q_d (relative to
/// max(1, |q_d|)). A pose read from JSON or the wire is projected onto SE(3) before; this only
/// keeps a wrong one out of the state.
inline constexpr double kSetPoseUnitTolerance = 1e-6;

/// What restore() takes: everything a body's future depends on, plain data.
struct TimelineSnapshot {
  Method method = IntegratorConfig{}.method;  ///< the configuration it was taken under: what the chart means
  std::uint8_t order = 2;
  BodyState core;
  SessionState session;
  bool has_history = false;
  BodyState history_checkpoint;       ///< the state before history[0]
  std::vector<HistoryEntry> history;  ///< oldest first
};

enum class RestoreStatus : std::uint8_t {
  Restored,
  Recharted,       ///< taken under another method or order: chart derived afresh, history dropped
  HistoryDropped,  ///< its history did not replay to its state (another configuration): dropped
  Invalid,         ///< not a state a body can be in (snapshot_problem()); nothing changed
};
inline const char* to_string(RestoreStatus s) noexcept {
  switch (s) {
    case RestoreStatus::Restored: return "restored";
    case RestoreStatus::Recharted: return "recharted";
    case RestoreStatus::HistoryDropped: return "history_dropped";
    case RestoreStatus::Invalid: return "invalid";
  }
  return "?";
}

namespace detail {

inline bool unit_pose(const Pose& p, double tolerance) noexcept {
  const DualQuaternion& q = p.raw();
  if (!q.allFinite()) return false;
  const double norm2 = q.real.coeffs().squaredNorm();
  const double dot = q.real.coeffs().dot(q.dual.coeffs());
  return std::abs(norm2 - 1.0) <= tolerance && std::abs(dot) <= tolerance * std::max(1.0, q.dual.coeffs().norm());
}

inline bool valid_frame(Frame f) noexcept { return f == Frame::Space || f == Frame::Body; }

/// Bitwise equality of the doubles of two Eigen objects.
template <class A>
bool same_bits(const A& a, const A& b) noexcept {
  return std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}
inline bool same_bits(const DualVector& a, const DualVector& b) noexcept {
  return same_bits(a.primal, b.primal) && same_bits(a.dual, b.dual);
}
inline bool same_bits(const Pose& a, const Pose& b) noexcept {
  return same_bits(a.raw().real.coeffs(), b.raw().real.coeffs()) &&
         same_bits(a.raw().dual.coeffs(), b.raw().dual.coeffs());
}

}  // namespace detail

/// Two integrator states are the same bits, field by field (padding aside).
inline bool identical(const BodyState& a, const BodyState& b) noexcept {
  using detail::same_bits;
  if (!same_bits(a.pose, b.pose) || !same_bits(a.chart_origin, b.chart_origin) || !same_bits(a.rodrigues, b.rodrigues))
    return false;
  for (int k = 0; k < BodyState::kHistory; ++k)
    if (!same_bits(a.twist[k], b.twist[k]) || a.stamp_ns[k] != b.stamp_ns[k]) return false;
  return a.seq == b.seq && a.history == b.history && a.frame == b.frame;
}

/// Why `s` is not a state an integrator can be in, or nullptr.
inline const char* body_state_problem(const BodyState& s) noexcept {
  if (s.history > BodyState::kHistory) return "more samples in the hold than it keeps";
  if (!detail::valid_frame(s.frame)) return "frame neither space nor body";
  if (!detail::unit_pose(s.pose, kSetPoseUnitTolerance)) return "pose not a finite unit dual quaternion";
  if (!detail::unit_pose(s.chart_origin, kSetPoseUnitTolerance))
    return "chart origin not a finite unit dual quaternion";
  if (!s.rodrigues.allFinite()) return "Rodrigues vector not finite";
  for (int k = 0; k < BodyState::kHistory; ++k)
    if (!s.twist[k].allFinite()) return "twist not finite";
  for (int k = 1; k < s.history; ++k)
    if (s.stamp_ns[k] <= s.stamp_ns[k - 1]) return "hold stamps not increasing";
  return nullptr;
}

/// Why `s` is not a state a body can be in, or nullptr.
inline const char* snapshot_problem(const TimelineSnapshot& s) noexcept {
  if (static_cast<std::size_t>(s.method) >= kEnumCount<Method>) return "unknown method";
  if (s.order < 1 || s.order > CayleyOrder::kMaxOrder) return "order out of range";
  if (const char* p = body_state_problem(s.core)) return p;
  const SessionState& session = s.session;
  if (session.candidate_count >= kTakeoverSamples) return "candidate complete (it would have taken over)";
  for (int k = 0; k < kTakeoverSamples; ++k) {
    if (!session.candidate[k].twist.allFinite()) return "candidate twist not finite";
    if (!detail::valid_frame(session.candidate[k].frame)) return "candidate frame neither space nor body";
  }
  for (int k = 1; k < session.candidate_count; ++k) {
    const TwistSample &a = session.candidate[k - 1], &b = session.candidate[k];
    if (!(b.stamp_ns > a.stamp_ns && b.seq > a.seq && b.frame == a.frame)) return "candidate not self-consistent";
  }
  if (!s.has_history) return s.history.empty() ? nullptr : "history entries without the history flag";
  if (const char* p = body_state_problem(s.history_checkpoint)) return p;
  for (std::size_t i = 0; i < s.history.size(); ++i) {
    const HistoryEntry& e = s.history[i];
    if (static_cast<int>(e.kind) >= kEntryKindCount) return "unknown history entry kind";
    if (!detail::valid_frame(e.frame)) return "history entry frame neither space nor body";
    for (double x : e.payload)
      if (!std::isfinite(x)) return "history entry not finite";
    if (e.kind == EntryKind::SetPose && !detail::unit_pose(e.pose(), kSetPoseUnitTolerance))
      return "history set pose not a unit dual quaternion";
    if (i > 0) {
      const HistoryEntry& before = s.history[i - 1];
      if (!(e.stamp_ns > before.stamp_ns || (e.stamp_ns == before.stamp_ns && e.kind == EntryKind::SetPose)))
        return "history entries not in stamp order";
    }
  }
  return nullptr;
}

class BodyTimeline {
 public:
  /// @throws std::invalid_argument for a bad configuration. Keeps pointers: the configurations
  /// and the pool must outlive the body (one of each serves every body).
  BodyTimeline(const IntegratorConfig& integrator, const HistoryConfig& history, HistoryPool& pool)
      : integrator_(integrator),
        history_config_(&history),
        history_(pool),
        span_ns_(HistoryConfig::to_ns(history.history_s)),
        window_ns_(HistoryConfig::to_ns(history.reorder_window_s)) {
    history.validate();
  }

  /// One sample from writer `source` (kUnknownSource where the transport cannot tell). When the
  /// status is an acceptance the body's pose changed: pose() at stamp_ns(), seq() is the one to
  /// publish (for Reordered the latest pose, corrected).
  PushResult push(const TwistSample& sample, SourceId source = kUnknownSource) noexcept {
    if (const SampleStatus own = integrator_.validate(sample); own != SampleStatus::Accepted) return {own};
    if (!integrator_.started()) {
      const SampleStatus status = commit(EntryKind::Anchor, sample);
      if (accepted(status)) session_.begin(source);
      return {status};
    }
    const SessionDecision decision = session_.classify(sample, source, stamp_ns(), seq());
    switch (decision.verdict) {
      case SessionVerdict::Continue: {
        const SampleStatus status = commit(EntryKind::Sample, sample);
        if (accepted(status)) {
          session_.continued(source);
          return {status};
        }
        // A frame change that persists is a new session; once it is not.
        if (status == SampleStatus::FrameChanged) return offer(sample, source, status);
        return {status};
      }
      case SessionVerdict::NewWriter: {
        // Its earlier samples, held back as a candidate (stamps not after ours): it starts there.
        if (session_.extends_candidate(sample, source)) {
          session_.offer(sample, source);
          return take_over();
        }
        const SampleStatus status = commit(EntryKind::Anchor, sample);
        session_.begin(source);
        return {status, TimelineEvent::SessionRestart};
      }
      case SessionVerdict::Late:
        if (window_ns_ > 0) {
          switch (reorder(sample)) {
            case Reorder::Done: session_.continued(source); return {SampleStatus::Accepted, TimelineEvent::Reordered};
            case Reorder::Failed: return {SampleStatus::IntegrationFailed};
            case Reorder::NotHere: break;
          }
        }
        return offer(sample, source, decision.reason);
      case SessionVerdict::Rejected: return offer(sample, source, decision.reason);
    }
    return {SampleStatus::IntegrationFailed};
  }

  /// The body's pose at `stamp_ns` is `pose` (see the file comment and SetPoseStatus).
  SetPoseStatus set_pose(std::int64_t stamp_ns, const Pose& pose) noexcept {
    if (!pose.allFinite()) return SetPoseStatus::NonFinite;
    if (!detail::unit_pose(pose, kSetPoseUnitTolerance)) return SetPoseStatus::NotUnit;
    if (!started()) {
      integrator_.set_pose(stamp_ns, pose);
      return SetPoseStatus::Started;
    }
    const HistoryEntry entry = HistoryEntry::of_set_pose(stamp_ns, pose);
    if (stamp_ns >= this->stamp_ns()) {
      commit(entry);
      return SetPoseStatus::Applied;
    }
    return rewind(entry);
  }

  const Pose& pose() const noexcept { return integrator_.pose(); }
  std::int64_t stamp_ns() const noexcept { return integrator_.stamp_ns(); }
  std::uint64_t seq() const noexcept { return integrator_.seq(); }
  bool started() const noexcept { return integrator_.started(); }
  const BodyIntegrator& integrator() const noexcept { return integrator_; }
  const SessionRule& session() const noexcept { return session_; }
  const SampleHistory& history() const noexcept { return history_; }
  bool keeps_history() const noexcept { return span_ns_ > 0; }

  /// The state that survives; with `with_history` also the retained history (allocates).
  TimelineSnapshot snapshot(bool with_history = false) const {
    TimelineSnapshot s;
    s.method = integrator_.config().method;
    s.order = static_cast<std::uint8_t>(integrator_.config().order);
    s.core = integrator_.state();
    s.session = session_.state();
    if (with_history && history_.has_blocks()) {
      s.has_history = true;
      s.history_checkpoint = *history_.first_checkpoint();
      s.history.reserve(history_.size());
      history_.for_each([&](const HistoryEntry& e) { s.history.push_back(e); });
    }
    return s;
  }

  /// Takes a snapshot back: afterwards the body behaves as the one the snapshot was taken of
  /// (with the same configuration: see RestoreStatus). The history is rebuilt by replaying the
  /// snapshot's, which must arrive at the snapshot's state bit for bit, or it is dropped.
  RestoreStatus restore(const TimelineSnapshot& s) noexcept {
    if (snapshot_problem(s) != nullptr) return RestoreStatus::Invalid;
    history_.clear();
    session_.restore(s.session);
    if (s.method != integrator_.config().method || s.order != integrator_.config().order) {
      integrator_.restore_rechart(s.core);
      return RestoreStatus::Recharted;
    }
    if (s.has_history && keeps_history()) {
      integrator_.restore(s.history_checkpoint);
      bool replayed = true;
      for (const HistoryEntry& e : s.history) replayed = replayed && accepted(commit(e));
      if (replayed && identical(integrator_.state(), s.core)) return RestoreStatus::Restored;
      history_.clear();
      integrator_.restore(s.core);
      return RestoreStatus::HistoryDropped;
    }
    integrator_.restore(s.core);
    return RestoreStatus::Restored;
  }

 private:
  enum class Reorder : std::uint8_t { Done, NotHere, Failed };

  /// The one place an entry changes the integrator, live or replayed.
  SampleStatus apply(const HistoryEntry& e) noexcept {
    switch (e.kind) {
      case EntryKind::Sample: return integrator_.push(e.sample());
      case EntryKind::Anchor: return integrator_.restart(e.sample());
      case EntryKind::SetPose: integrator_.set_pose(e.stamp_ns, e.pose()); return SampleStatus::Accepted;
    }
    return SampleStatus::IntegrationFailed;
  }

  /// Makes a change (`change()`, its SampleStatus) and, when the history is kept and the change
  /// was accepted, records its entry (`entry()`).
  template <class Change, class Entry>
  SampleStatus record(Change&& change, Entry&& entry) noexcept {
    const bool kept = keeps_history() && history_.make_room(integrator_.state());
    const SampleStatus status = change();
    if (kept && accepted(status)) {
      history_.append(entry());
      history_.trim(stamp_ns(), span_ns_, history_config_->max_samples);
    }
    return status;
  }
  /// A new entry, applied and recorded.
  SampleStatus commit(const HistoryEntry& e) noexcept {
    return record([&] { return apply(e); }, [&] { return e; });
  }
  /// A new sample, pushed as it came (its entry, replayed later, gives the same bits).
  SampleStatus commit(EntryKind kind, const TwistSample& s) noexcept {
    return record([&] { return kind == EntryKind::Anchor ? integrator_.restart(s) : integrator_.push(s); },
                  [&] { return HistoryEntry::of_sample(kind, s); });
  }

  bool replay_from(SampleHistory::Position p) noexcept {
    return history_.replay(p, integrator_, [this](const HistoryEntry& e) { return accepted(apply(e)); });
  }

  /// Not a sample held already (a duplicate is rejected, never a candidate).
  bool duplicate(const TwistSample& s) const noexcept {
    if (s.stamp_ns == stamp_ns() && s.seq == seq()) return true;
    return keeps_history() && history_.holds_sample(s.stamp_ns, s.seq);
  }

  PushResult offer(const TwistSample& s, SourceId source, SampleStatus reason) noexcept {
    if (duplicate(s) || !session_.offer(s, source)) return {reason};
    return take_over();
  }

  /// The candidate takes over: re-anchor at its first sample, integrate the others.
  PushResult take_over() noexcept {
    const bool new_session = session_.take_over_is_new_session(stamp_ns());
    const TwistSample* candidate = session_.candidate();
    // Stamps gone back: the history's past is on another clock and cannot be rewound into.
    if (candidate[0].stamp_ns <= stamp_ns()) history_.clear();
    SampleStatus status = commit(EntryKind::Anchor, candidate[0]);
    const int count = session_.candidate_count();
    for (int k = 1; k < count && accepted(status); ++k) status = commit(EntryKind::Sample, candidate[k]);
    const SourceId source = session_.candidate_source();
    if (new_session) {
      session_.begin(source);
    } else {
      session_.continued(source);
    }
    return {status, new_session ? TimelineEvent::SessionRestart : TimelineEvent::ClockReset};
  }

  /// A set pose before the last stamp: inserted after every entry at or before its stamp, the
  /// body re-integrated from the checkpoint before it.
  SetPoseStatus rewind(const HistoryEntry& entry) noexcept {
    if (!history_.has_blocks()) return SetPoseStatus::TooOld;
    const SampleHistory::Position at = history_.first_after(entry.stamp_ns, false);
    // Before the oldest entry: fine after the oldest checkpoint's last sample, or before a body's
    // first sample (then it is the start pose).
    const BodyState& oldest = *history_.first_checkpoint();
    if (history_.is_first(at) && oldest.history > 0 && entry.stamp_ns < oldest.stamp_ns[oldest.history - 1])
      return SetPoseStatus::TooOld;
    if (!history_.insert(at, entry)) return SetPoseStatus::TooOld;
    if (!replay_from(at)) {
      history_.erase(at);
      replay_from(at);  // what succeeded before succeeds again
      return SetPoseStatus::IntegrationFailed;
    }
    history_.trim(stamp_ns(), span_ns_, history_config_->max_samples);
    return SetPoseStatus::Rewound;
  }

  /// A late sample (stamp before the last) inside the reorder window: inserted in stamp order in
  /// the current session with seqs still increasing, the body re-integrated. Before the body's
  /// very first sample it becomes the first sample (as if it had arrived first); before a later
  /// session's first sample it is not placed (it could as well belong to the session before).
  Reorder reorder(const TwistSample& s) noexcept {
    if (!history_.has_blocks() || history_.size() == 0) return Reorder::NotHere;
    const std::uint64_t lateness = static_cast<std::uint64_t>(stamp_ns()) - static_cast<std::uint64_t>(s.stamp_ns);
    if (lateness > static_cast<std::uint64_t>(window_ns_) || s.frame != integrator_.state().frame)
      return Reorder::NotHere;
    const SampleHistory::Position at = history_.first_after(s.stamp_ns, true);
    if (history_.at_end(at)) return Reorder::NotHere;
    if (history_.at(at).is_sample() && history_.at(at).stamp_ns == s.stamp_ns) return Reorder::NotHere;

    // From `at` on: no session start, except the body's first sample at `at` itself; the next
    // sample's seq above s.seq.
    const bool before_first_sample =
        history_.at(at).kind == EntryKind::Anchor && history_.is_first(at) && history_.first_checkpoint()->history == 0;
    bool next_seen = false;
    for (SampleHistory::Position q = at; !history_.at_end(q); q = history_.next(q)) {
      const HistoryEntry& e = history_.at(q);
      if (e.kind == EntryKind::Anchor && !before_first_sample) return Reorder::NotHere;
      if (e.is_sample() && !next_seen) {
        next_seen = true;
        if (!(s.seq < e.seq)) return Reorder::NotHere;
      }
    }
    // Before it: the session's previous sample (seq below), or the oldest checkpoint's.
    SampleHistory::Position q = at;
    bool prev_seen = false;
    while (!prev_seen && history_.prev(q)) {
      if (!history_.at(q).is_sample()) continue;
      prev_seen = true;
      if (!(history_.at(q).seq < s.seq)) return Reorder::NotHere;
    }
    if (!prev_seen) {
      const BodyState& c = *history_.first_checkpoint();
      if (c.history > 0 && !(s.stamp_ns > c.stamp_ns[c.history - 1] && s.seq > c.seq)) return Reorder::NotHere;
    }

    const EntryKind kind = before_first_sample ? EntryKind::Anchor : EntryKind::Sample;
    if (!history_.insert(at, HistoryEntry::of_sample(kind, s))) return Reorder::NotHere;
    const SampleHistory::Position old_first = history_.next(at);
    if (before_first_sample) history_.at(old_first).kind = EntryKind::Sample;
    if (!replay_from(at)) {
      if (before_first_sample) history_.at(old_first).kind = EntryKind::Anchor;
      history_.erase(at);
      replay_from(at);  // what succeeded before succeeds again
      return Reorder::Failed;
    }
    history_.trim(stamp_ns(), span_ns_, history_config_->max_samples);
    return Reorder::Done;
  }

  BodyIntegrator integrator_;
  SessionRule session_;
  const HistoryConfig* history_config_;
  SampleHistory history_;
  std::int64_t span_ns_;
  std::int64_t window_ns_;
};

}  // namespace dualpose
