#pragma once
/// @file session_rule.hpp
/// Sessions of one body's twist stream: which samples that do not continue the stream start a
/// new session or re-anchor the body in time, so that a body is never frozen by its own history.
///
/// A *session* is a run of samples from one writer that continue each other: stamps and seqs
/// strictly increasing. The body integrates within a session; across a session boundary nothing
/// is integrated: the pose is kept and the hold restarts at the new session's first sample, as at
/// a body's first sample (a new writer's first twist says nothing about the motion since the old
/// writer's last one).
///
/// The rule, for a sample that passed its own checks (finite, rates) and arrives at a started
/// body whose last accepted stamp and seq are (t, s) and whose session writer is W:
///
///   writer (source)          stamp, seq              verdict
///   known, != W, replaced    any                     Rejected (writer_replaced), a candidate
///   known, != W, new         stamp > t               NewWriter: a new session now (from its
///                                                      earliest sample held as a candidate)
///   known, != W, new         stamp <= t              Rejected (stamp_not_after_last), a candidate
///   W or unknown             stamp <= t              Late: reordered if it fits (reorder window),
///                                                      else rejected, a candidate
///   W or unknown             stamp > t, seq <= s     Rejected (seq_not_increasing), a candidate
///   W or unknown             stamp > t, seq > s      Continue (a frame change is rejected, a candidate)
///
/// "W or unknown": a sample's writer is unknown (0) on LCM, and a session's writer is unknown
/// until a sample with a known writer continues it (a restored body): unknown never differs.
/// "replaced": the writer of the session that the current one replaced. Two live writers of one
/// body therefore cannot take it from each other at every sample: the newer one keeps it while it
/// sends, and the older one's samples are rejected as writer_replaced.
///
/// A *candidate* is a stream the session rejected that is consistent with itself: the last
/// rejected samples, all from one writer and one frame, stamps and seqs strictly increasing, with
/// no accepted sample between them (an accepted sample clears the candidate, so isolated
/// out-of-order or stale samples are rejected as before). When a candidate holds
/// kTakeoverSamples samples it takes over: the body re-anchors at the candidate's first sample
/// (pose kept, hold restarted) and integrates the others, so none of them is lost. The take-over
/// is a new session (session_restarts) when the candidate's writer differs from the session's or
/// its first stamp is after t (a seq that starts over while stamps move forward: a restarted LCM
/// publisher); otherwise, stamps gone back, it is a clock or seq reset (clock_resets). Duplicates of
/// samples the body already holds are never candidates. So a restarted publisher, a clock stepped
/// back, and the samples after a single far-future stamp (which otherwise leaves every later sample
/// "not after last") all resume after at most kTakeoverSamples - 1 rejected samples, integrated
/// once the candidate takes over. A new writer's samples rejected before it starts its session
/// (stamps not after t: a clock slightly behind) are such a candidate: its session starts at the
/// first of them, so none of them is lost either.
///
/// This is the decision logic and its state only; BodyTimeline (body_timeline.hpp) acts on it.

#include <cstdint>

#include "dualpose/integrator.hpp"

namespace dualpose {

/// The writer of a sample as the transport identifies it (for DDS a hash of the writer's GUID,
/// which is the same in every process, so that a checkpoint or a standby's copy keeps meaning it);
/// kUnknownSource where the transport cannot tell (LCM).
using SourceId = std::uint64_t;
inline constexpr SourceId kUnknownSource = 0;

/// Consecutive self-consistent samples after which a stream the session rejects takes over. Two
/// would let one stale pair re-anchor a body; three make it a stream.
inline constexpr int kTakeoverSamples = 3;

/// The session state of one body: plain data (see BodyState), saved with it.
struct SessionState {
  SourceId source = kUnknownSource;    ///< the current session's writer
  SourceId replaced = kUnknownSource;  ///< the writer of the session it replaced
  SourceId candidate_source = kUnknownSource;
  std::uint8_t candidate_count = 0;  ///< 0 .. kTakeoverSamples - 1 between samples
  TwistSample candidate[kTakeoverSamples];
};

enum class SessionVerdict : std::uint8_t {
  Continue,   ///< integrate it
  Late,       ///< not after the last stamp, in the session: reorder it or reject it (`reason`)
  NewWriter,  ///< a new session starts at it
  Rejected,   ///< reject it (`reason`) and offer it as a candidate
};

struct SessionDecision {
  SessionVerdict verdict;
  SampleStatus reason = SampleStatus::Accepted;  ///< the rejection if it is not integrated
};

class SessionRule {
 public:
  /// The verdict on `sample` from `source` for a started body whose last accepted sample had
  /// `last_stamp_ns`, `last_seq` (the table above).
  SessionDecision classify(const TwistSample& sample, SourceId source, std::int64_t last_stamp_ns,
                           std::uint64_t last_seq) const noexcept {
    if (foreign(source)) {
      if (source == state_.replaced) return {SessionVerdict::Rejected, SampleStatus::WriterReplaced};
      if (sample.stamp_ns > last_stamp_ns) return {SessionVerdict::NewWriter};
      return {SessionVerdict::Rejected, SampleStatus::StampNotAfterLast};
    }
    if (sample.stamp_ns <= last_stamp_ns) return {SessionVerdict::Late, SampleStatus::StampNotAfterLast};
    if (sample.seq <= last_seq) return {SessionVerdict::Rejected, SampleStatus::SeqNotIncreasing};
    return {SessionVerdict::Continue};
  }

  /// A sample from `source` was integrated in the current session (in order or reordered): the
  /// candidate is cleared, and a session whose writer was unknown takes `source` as its writer.
  void continued(SourceId source) noexcept {
    state_.candidate_count = 0;
    if (state_.source == kUnknownSource) state_.source = source;
  }

  /// A session from `source` starts (the body's first sample, a new writer, a take-over).
  void begin(SourceId source) noexcept {
    if (source != state_.source) {
      state_.replaced = state_.source;
      state_.source = source;
    }
    state_.candidate_count = 0;
  }

  /// Adds a rejected sample to the candidate (which restarts at it unless the sample extends
  /// it); true when the candidate is complete and must take over (take_over_is_new_session).
  bool offer(const TwistSample& sample, SourceId source) noexcept {
    if (!extends_candidate(sample, source)) {
      state_.candidate_count = 0;
      state_.candidate_source = source;
    }
    state_.candidate[state_.candidate_count++] = sample;
    return state_.candidate_count == kTakeoverSamples;
  }

  /// Whether `sample` from `source` continues the candidate (then offer() appends it).
  bool extends_candidate(const TwistSample& sample, SourceId source) const noexcept {
    if (state_.candidate_count == 0 || source != state_.candidate_source) return false;
    const TwistSample& last = state_.candidate[state_.candidate_count - 1];
    return sample.frame == last.frame && sample.stamp_ns > last.stamp_ns && sample.seq > last.seq;
  }

  /// The candidate: candidate_count() samples, oldest first, from candidate_source().
  const TwistSample* candidate() const noexcept { return state_.candidate; }
  int candidate_count() const noexcept { return state_.candidate_count; }
  SourceId candidate_source() const noexcept { return state_.candidate_source; }

  /// Whether the candidate's take-over is a new session (else a clock or seq reset).
  bool take_over_is_new_session(std::int64_t last_stamp_ns) const noexcept {
    return foreign(state_.candidate_source) || state_.candidate[0].stamp_ns > last_stamp_ns;
  }

  SourceId source() const noexcept { return state_.source; }
  SourceId replaced() const noexcept { return state_.replaced; }
  const SessionState& state() const noexcept { return state_; }
  void restore(const SessionState& s) noexcept { state_ = s; }

 private:
  /// A known writer other than the session's known writer.
  bool foreign(SourceId source) const noexcept {
    return source != kUnknownSource && state_.source != kUnknownSource && source != state_.source;
  }

  SessionState state_;
};

}  // namespace dualpose
