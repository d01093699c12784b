#pragma once
/// @file integrator.hpp
/// The per-body integrator of a streamed dual twist (docs/protocol.md §Integration; the equations:
/// docs/math.md §Integrator).
///
/// Samples (stamp_ns, seq, frame, twist) arrive one at a time. The first sets the body's start
/// time and its pose is the initial pose; each later accepted sample integrates the held twist
/// (twist_hold.hpp) from the previous stamp to its own, by one of four methods on the Cayley map
/// of order n (integrator_steps.hpp), in substeps no longer than `max_step_s`, and leaves the pose
/// at that stamp. Twists: space frame w + eps v0 (Rh_dot = skew(w_hat) Rh), body frame
/// Rh^T w_hat (Rh_dot = Rh skew(wB_hat)); rad/s and m/s; stamps in integer nanoseconds.
///
/// A sample is validated first; a rejected one changes nothing (push() computes the new state in
/// a copy of the motion state and commits it only on success). push() never allocates and never throws; its cost is
/// constant per substep.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "dualpose/cayley.hpp"
#include "dualpose/detail/precondition.hpp"
#include "dualpose/exponential.hpp"
#include "dualpose/integrator_steps.hpp"
#include "dualpose/pose.hpp"
#include "dualpose/twist_hold.hpp"

namespace dualpose {

/// The integration method (docs/protocol.md §Integration).
/// The values are stable (a state record carries them, state_codec.hpp): a new method is appended.
enum class Method : std::uint8_t { CayleyRk4, CayleyExact, RodriguesRk4, CayleyMagnus4 };
template <>
struct EnumTable<Method> {
  static constexpr std::array<EnumEntry<Method>, 4> entries{{
      {Method::CayleyRk4, "cayley-rk4", "RK4 on the local Cayley chart of the pose (RKMK)"},
      {Method::CayleyExact, "cayley-exact", "the closed-form step of a twist held constant over the step"},
      {Method::RodriguesRk4, "rodrigues-rk4", "RK4 on the global Rodrigues vector of order n"},
      {Method::CayleyMagnus4, "cayley-magnus4",
       "fourth-order Magnus step on the local Cayley chart (two Gauss points, one cay_n)"},
  }};
};
inline const char* to_string(Method m) noexcept { return enum_name(m); }

/// What a gap longer than `max_gap_ns` does: Reset restarts the body's hold at the new sample
/// (the pose is kept, nothing is integrated across the gap); Hold integrates across it with the
/// last twist held constant (an exact screw motion, in constant time).
enum class GapPolicy : std::uint8_t { Reset, Hold };
template <>
struct EnumTable<GapPolicy> {
  static constexpr std::array<EnumEntry<GapPolicy>, 2> entries{{
      {GapPolicy::Reset, "reset", "restart the hold at the new sample, keep the pose"},
      {GapPolicy::Hold, "hold", "integrate the last twist across the gap"},
  }};
};
inline const char* to_string(GapPolicy g) noexcept { return enum_name(g); }

/// The outcome of one sample. The first four are acceptances.
enum class SampleStatus : std::uint8_t {
  Accepted,
  AcceptedGapReset,
  FirstSample,
  AcceptedGapHeld,
  NonFinite,
  StampNotAfterLast,
  SeqNotIncreasing,
  AngularRateTooLarge,
  LinearRateTooLarge,
  FrameChanged,
  IntegrationFailed,
  WriterReplaced,  ///< from a writer whose session a newer writer replaced (session_rule.hpp)
};
template <>
struct EnumTable<SampleStatus> {
  static constexpr std::array<EnumEntry<SampleStatus>, 12> entries{{
      {SampleStatus::Accepted, "accepted", "integrated up to the sample's stamp"},
      {SampleStatus::AcceptedGapReset, "accepted_gap_reset", "after a gap: the hold restarted, the pose kept"},
      {SampleStatus::FirstSample, "first_sample", "the body's first sample: its pose is the initial pose"},
      {SampleStatus::AcceptedGapHeld, "accepted_gap_held", "after a gap: the last twist held across it"},
      {SampleStatus::NonFinite, "non_finite", "a NaN or infinity in the twist"},
      {SampleStatus::StampNotAfterLast, "stamp_not_after_last", "stamp_ns not after the body's last one"},
      {SampleStatus::SeqNotIncreasing, "seq_not_increasing", "seq not above the body's last one"},
      {SampleStatus::AngularRateTooLarge, "angular_rate_too_large", "|w| above max_angular_rate"},
      {SampleStatus::LinearRateTooLarge, "linear_rate_too_large", "|v| above max_linear_rate"},
      {SampleStatus::FrameChanged, "frame_changed", "a frame other than the body's first sample's"},
      {SampleStatus::IntegrationFailed, "integration_failed", "a step gave a non-finite pose"},
      {SampleStatus::WriterReplaced, "writer_replaced", "from a writer whose session a newer writer replaced"},
  }};
};
inline const char* to_string(SampleStatus s) noexcept { return enum_name(s); }

/// @return true for the four outcomes that accept the sample
constexpr bool accepted(SampleStatus s) noexcept {
  return s == SampleStatus::Accepted || s == SampleStatus::AcceptedGapReset || s == SampleStatus::FirstSample ||
         s == SampleStatus::AcceptedGapHeld;
}

/// One twist sample of one body.
struct TwistSample {
  std::int64_t stamp_ns = 0;   ///< the sender's clock, ns
  std::uint64_t seq = 0;       ///< per body, strictly increasing
  Frame frame = Frame::Space;  ///< the frame of `twist`
  DualVector twist;            ///< w + eps v (rad/s, m/s), in `frame`
};

/// The most substeps one sample may take. IntegratorConfig::validate() bounds the worst case (an
/// interval of max_gap_ns at max_angular_rate) by it, so that no sample holds the receive thread
/// for long: about 20 ms at 20 ns a substep.
inline constexpr double kMaxSubstepsPerSample = 1e6;
/// The shortest max_step_s (s) and the smallest max_step_angle (rad).
inline constexpr double kMinStepS = 1e-6;
inline constexpr double kMinStepAngle = 1e-6;

/// How a body is integrated; one configuration serves every body (docs/protocol.md §Integration).
struct IntegratorConfig {
  /// cayley-magnus4 since issue 22: as accurate as cayley-rk4 on every benchmark motion and hold
  /// (more, once the hold's own error is set apart), at about half its cost (BENCHMARKS.md).
  Method method = Method::CayleyMagnus4;
  Hold hold = Hold::Linear;
  int order = 2;                            ///< n of the Cayley map, 1..16
  double max_step_s = 1e-3;                 ///< longer intervals are split into substeps
  double max_step_angle = 0.25;             ///< rad; substeps also keep h |w| below this
  std::int64_t max_gap_ns = 1'000'000'000;  ///< a longer gap triggers gap_policy
  GapPolicy gap_policy = GapPolicy::Reset;
  double max_angular_rate = 1e4;    ///< rad/s; |w| above is rejected
  double max_linear_rate = 1e9;     ///< m/s; |v| above is rejected (v0 grows with |w| |rho|)
  Pose initial = Pose::identity();  ///< every body's pose at its first sample

  /// What makes a configuration unusable: the member at fault, the other members the fault
  /// involves (nullptr when none), and what is wrong, in words that name no source (a caller
  /// prefixes the file position or the flag it has for `field`).
  struct Fault {
    const char* field;
    std::array<const char*, 2> also{};
    std::string message;
  };

  /// The first fault; nullopt for a usable configuration.
  std::optional<Fault> fault() const {
    if (order < 1 || order > CayleyOrder::kMaxOrder)
      return Fault{"order", {}, "must be in 1.." + std::to_string(CayleyOrder::kMaxOrder) + ", got " + text(order)};
    if (!(max_step_s >= kMinStepS) || !std::isfinite(max_step_s))
      return Fault{"max_step_s", {}, "must be finite and at least " + text(kMinStepS) + " s, got " + text(max_step_s)};
    if (!(max_step_angle >= kMinStepAngle) || !std::isfinite(max_step_angle))
      return Fault{"max_step_angle",
                   {},
                   "must be finite and at least " + text(kMinStepAngle) + " rad, got " + text(max_step_angle)};
    if (!(max_angular_rate > 0.0) || !std::isfinite(max_angular_rate))
      return Fault{"max_angular_rate", {}, "must be positive and finite, got " + text(max_angular_rate)};
    if (!(max_linear_rate > 0.0) || !std::isfinite(max_linear_rate))
      return Fault{"max_linear_rate", {}, "must be positive and finite, got " + text(max_linear_rate)};
    if (max_gap_ns <= 0) return Fault{"max_gap_ns", {}, "must be positive, got " + text(max_gap_ns) + " ns"};
    if (!initial.allFinite()) return Fault{"initial", {}, "the initial pose must be finite"};
    // The longest interval integrated in substeps is max_gap_ns (a longer gap is gap_policy's).
    const double gap_s = static_cast<double>(max_gap_ns) * 1e-9;
    const double by_time = gap_s / max_step_s, by_angle = gap_s * max_angular_rate / max_step_angle;
    const std::string gap = "an interval of up to " + text(gap_s) + " s (the gap limit) ";
    const std::string limit = " substeps per sample, more than the " + text(kMaxSubstepsPerSample) + " allowed";
    if (by_time > kMaxSubstepsPerSample)
      return Fault{"max_step_s",
                   {"max_gap_ns", nullptr},
                   gap + "in substeps of max_step_s = " + text(max_step_s) + " s takes " + text(by_time) + limit};
    if (by_angle > kMaxSubstepsPerSample)
      return Fault{"max_step_angle",
                   {"max_gap_ns", "max_angular_rate"},
                   gap + "at max_angular_rate = " + text(max_angular_rate) + " rad/s in substeps of max_step_angle = " +
                       text(max_step_angle) + " rad takes " + text(by_angle) + limit};
    return std::nullopt;
  }

  /// @throws std::invalid_argument "<field>: <message>" for the first fault.
  void validate() const {
    if (const auto f = fault()) throw std::invalid_argument(std::string(f->field) + ": " + f->message);
  }

 private:
  /// A number in messages, shortest form ("1e-06", "0.25", "40000").
  template <class T>
  static std::string text(T x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", static_cast<double>(x));
    return buf;
  }
};

/// The state of one body: plain data (doubles and integers, no pointers), copyable with `=`, so a
/// checkpoint is a copy of it. Eigen's fixed-size members make it not `std::is_trivially_copyable`
/// in the standard's sense, so serialize it field by field, not with memcpy.
struct BodyState {
  static constexpr int kHistory = 4;  ///< samples kept for the cubic hold
  Pose pose;                          ///< at `stamp_ns`
  Pose chart_origin;                  ///< rodrigues-rk4: pose = cay_n(v) origin (space) / origin cay_n(v) (body)
  DualVector rodrigues;               ///< rodrigues-rk4: the global Rodrigues vector v
  DualVector twist[kHistory];         ///< newest last
  std::int64_t stamp_ns[kHistory] = {};
  std::uint64_t seq = 0;
  std::uint8_t history = 0;  ///< samples in the history (0 = not started)
  Frame frame = Frame::Space;
};

/// One body's integrator: its state and the configuration it follows.
class BodyIntegrator {
 public:
  /// @param config how to integrate; the integrator keeps a pointer to it
  /// @pre `config` outlives the integrator (one configuration serves every body)
  /// @throws std::invalid_argument for a bad configuration (IntegratorConfig::validate).
  explicit BodyIntegrator(const IntegratorConfig& config) : config_(&config), order_(&cayley_order(config.order)) {
    config.validate();
    state_.pose = config.initial;
    reset_chart(state_);
  }
  /// A temporary configuration would dangle.
  explicit BodyIntegrator(const IntegratorConfig&& config) = delete;

  /// The checks of a sample on its own, whatever the body's state.
  /// @param sample any twist sample
  /// @return NonFinite, AngularRateTooLarge, LinearRateTooLarge, or Accepted when it passes them
  SampleStatus validate(const TwistSample& sample) const noexcept {
    if (!sample.twist.allFinite()) return SampleStatus::NonFinite;
    if (exceeds(sample.twist.primal, config_->max_angular_rate)) return SampleStatus::AngularRateTooLarge;
    if (exceeds(sample.twist.dual, config_->max_linear_rate)) return SampleStatus::LinearRateTooLarge;
    return SampleStatus::Accepted;
  }

  /// Validates and integrates one sample; a rejected sample changes nothing. Any sample is a
  /// valid argument: validation is this function's job (docs/protocol.md §Integration).
  /// @param sample the body's next twist sample
  /// @return the outcome: accepted(status) says whether the pose moved on to sample.stamp_ns
  SampleStatus push(const TwistSample& sample) noexcept {
    if (const SampleStatus own = validate(sample); own != SampleStatus::Accepted) return own;
    if (state_.history == 0) {
      state_.frame = sample.frame;
      restart_history(state_, sample);
      return SampleStatus::FirstSample;
    }
    if (sample.frame != state_.frame) return SampleStatus::FrameChanged;
    const std::int64_t last = state_.stamp_ns[state_.history - 1];
    if (sample.stamp_ns <= last) return SampleStatus::StampNotAfterLast;
    if (sample.seq <= state_.seq) return SampleStatus::SeqNotIncreasing;

    // Stamps may span the whole int64 range; the difference is taken in unsigned arithmetic.
    const std::uint64_t gap = static_cast<std::uint64_t>(sample.stamp_ns) - static_cast<std::uint64_t>(last);
    if (gap > static_cast<std::uint64_t>(config_->max_gap_ns)) {
      if (config_->gap_policy == GapPolicy::Reset) {
        restart_history(state_, sample);
        return SampleStatus::AcceptedGapReset;
      }
      return hold_across_gap(sample, gap);
    }

    // The samples the hold of the new interval reads, oldest first: for the cubic the history
    // (the oldest dropped when full), else the last one; then the new sample. Read in place;
    // nothing is written before success.
    const int first = config_->hold != Hold::Cubic ? state_.history - 1 : state_.history == BodyState::kHistory ? 1 : 0;
    const int count = state_.history - first + 1;
    double tau[BodyState::kHistory];
    const DualVector* twist[BodyState::kHistory];
    double max_rate2 = sample.twist.primal.squaredNorm();
    for (int j = 0; j + 1 < count; ++j) {
      // Wrapping unsigned subtraction gives the exact signed difference for any two int64 stamps
      // less than 2^63 ns apart (the gap limit keeps them far closer).
      const std::uint64_t diff =
          static_cast<std::uint64_t>(state_.stamp_ns[first + j]) - static_cast<std::uint64_t>(last);
      tau[j] = static_cast<double>(static_cast<std::int64_t>(diff)) * 1e-9;
      twist[j] = &state_.twist[first + j];
      max_rate2 = std::max(max_rate2, twist[j]->primal.squaredNorm());
    }
    tau[count - 1] = static_cast<double>(gap) * 1e-9;
    twist[count - 1] = &sample.twist;
    const HeldTwist held = hold_twist(config_->hold, tau, twist, count);

    if (!integrate_interval(held, tau[count - 1], max_rate2)) return SampleStatus::IntegrationFailed;
    if (state_.history == BodyState::kHistory) {
      std::copy(state_.stamp_ns + 1, state_.stamp_ns + BodyState::kHistory, state_.stamp_ns);
      std::copy(state_.twist + 1, state_.twist + BodyState::kHistory, state_.twist);
      --state_.history;
    }
    state_.stamp_ns[state_.history] = sample.stamp_ns;
    state_.twist[state_.history] = sample.twist;
    ++state_.history;
    state_.seq = sample.seq;
    return SampleStatus::Accepted;
  }

  /// @return the pose at stamp_ns() (the initial pose before the first sample)
  const Pose& pose() const noexcept { return state_.pose; }
  /// @return the stamp of the last accepted sample, ns (0 before the first)
  std::int64_t stamp_ns() const noexcept { return state_.history ? state_.stamp_ns[state_.history - 1] : 0; }
  /// @return the seq of the last accepted sample (0 before the first)
  std::uint64_t seq() const noexcept { return state_.seq; }
  /// @return true once a sample was accepted
  bool started() const noexcept { return state_.history > 0; }
  /// @return the configuration this integrator follows
  const IntegratorConfig& config() const noexcept { return *config_; }

  /// Starts the body afresh at `sample`, keeping its pose: nothing is integrated from the previous
  /// sample (a new session, a re-anchor in time). Afterwards it is bit for bit an integrator whose
  /// initial pose is the kept one and whose first sample is `sample` (its frame; rodrigues-rk4's
  /// chart derived afresh from the pose).
  /// @param sample the first sample of the body's new session
  /// @return FirstSample, or the sample's own rejection (then nothing changed)
  SampleStatus restart(const TwistSample& sample) noexcept {
    const std::uint8_t kept = state_.history;
    state_.history = 0;
    const SampleStatus status = push(sample);
    if (!accepted(status)) {
      state_.history = kept;
      return status;
    }
    reset_chart(state_);
    return status;
  }

  /// The body's pose at `stamp_ns` is `pose` (finite, unit; for a started body stamp_ns >=
  /// stamp_ns()). A body not started only takes `pose` as its start pose. A started one restarts
  /// its hold at `stamp_ns` from its last sample's twist, held: the next sample integrates from
  /// `pose` at `stamp_ns`; seq and frame are kept.
  /// @param stamp_ns the instant the pose holds, ns
  /// @param pose the body's pose at stamp_ns (body to world)
  /// @pre pose is finite and unit; for a started body stamp_ns >= stamp_ns()
  void set_pose(std::int64_t stamp_ns, const Pose& pose) noexcept {
    DUALPOSE_PRECONDITION(pose.allFinite(), "set_pose takes a finite pose");
    DUALPOSE_PRECONDITION(!started() || stamp_ns >= this->stamp_ns(), "set_pose does not go back in time");
    state_.pose = pose;
    reset_chart(state_);
    if (state_.history == 0) return;
    state_.twist[0] = state_.twist[state_.history - 1];
    state_.stamp_ns[0] = stamp_ns;
    state_.history = 1;
  }

  /// @return the whole per-body state, for checkpoints; restore() takes one back
  const BodyState& state() const noexcept { return state_; }
  /// @param s a state taken by state() of an integrator with the same configuration
  /// @pre s.history <= BodyState::kHistory
  void restore(const BodyState& s) noexcept {
    DUALPOSE_PRECONDITION(s.history <= BodyState::kHistory, "a BodyState holds at most kHistory samples");
    state_ = s;
  }
  /// restore() of a state saved under another method or order: the rodrigues-rk4 chart, the one
  /// method-dependent part, is derived afresh from the pose.
  /// @param s a state taken by state() of an integrator with the same hold and gap settings
  /// @pre s.history <= BodyState::kHistory
  void restore_rechart(const BodyState& s) noexcept {
    restore(s);
    reset_chart(state_);
  }

 private:
  /// GapPolicy::Hold: the last twist held constant across the gap is an exact screw motion,
  /// exp(gap w_hat) (Condurache eq. 2), applied in one step: a day-long gap costs what a millisecond
  /// costs, and a gap of any length up to 2^64 - 1 ns is integrated forwards. The hold then restarts
  /// at the new sample.
  SampleStatus hold_across_gap(const TwistSample& sample, std::uint64_t gap_ns) noexcept {
    const Pose motion = exp((static_cast<double>(gap_ns) * 1e-9) * state_.twist[state_.history - 1]);
    Pose pose = on_chart(motion, state_.pose, state_.frame);
    reproject_if_needed(pose);
    if (!pose.allFinite()) return SampleStatus::IntegrationFailed;
    state_.pose = pose;
    reset_chart(state_);
    restart_history(state_, sample);
    return SampleStatus::AcceptedGapHeld;
  }

  /// |x| > bound, without a sqrt unless |x|^2 is at or beyond bound^2 (which may round or overflow).
  static bool exceeds(const Eigen::Vector3d& x, double bound) noexcept {
    return !(x.squaredNorm() < bound * bound) && x.norm() > bound;
  }

  /// The history restarted at `sample` (first sample, gap reset); the pose is kept.
  static void restart_history(BodyState& s, const TwistSample& sample) noexcept {
    s.twist[0] = sample.twist;
    s.stamp_ns[0] = sample.stamp_ns;
    s.history = 1;
    s.seq = sample.seq;
  }

  /// rodrigues-rk4's chart: the principal Rodrigues vector of the pose about the identity, or
  /// v = 0 about the pose itself where that vector is singular or beyond the switching bound. For
  /// n >= 2 the principal vector is always within the bound; for n = 1 (Gibbs vector tan(alpha/2))
  /// it is not beyond a quarter turn, and starting RK4 there is badly conditioned: from a pose
  /// 1e-3 rad short of a half turn (|v| = 2e3) the first second of integration was 0.05 rad off,
  /// 1.7 rad at 1e-6 rad short.
  void reset_chart(BodyState& s) const noexcept {
    const RodriguesVector v = rodrigues(s.pose, *order_, 0);
    const bool usable = v.vector && v.vector->primal.norm() <= switch_bound();
    s.chart_origin = usable ? Pose::identity() : s.pose;
    s.rodrigues = usable ? *v.vector : DualVector::zero();
  }

  /// The largest |v| rodrigues-rk4 keeps: tan(pi/(2n)) for n >= 2 (the principal branch's largest
  /// norm), 1 for n = 1 (a quarter turn of the Gibbs vector).
  double switch_bound() const noexcept {
    const int n = order_->n();
    return n == 1 ? 1.0 : std::tan(kPi / (2.0 * n));
  }

  /// Integrates the held twist over [0, span] (seconds) into the state's pose (and, for
  /// rodrigues-rk4, its chart); `max_rate2` is the largest |w|^2 of the hold's samples. Computes
  /// into locals and writes the state only on success; false if a step failed (non-finite).
  bool integrate_interval(const HeldTwist& twist, double span, double max_rate2) noexcept {
    // One substep (the usual case) without the sqrt and the two divisions: span <= max_step_s
    // gives span / max_step_s <= 1 exactly, and the 1e-12 margin covers the rounding of the
    // squared angle test, so this takes the same count as the formula below, never another.
    const double angle = config_->max_step_angle;
    std::int64_t count = 1;
    if (!(span <= config_->max_step_s && span * span * max_rate2 <= (1.0 - 1e-12) * (angle * angle))) {
      const double needed = std::ceil(std::max(span / config_->max_step_s, span * std::sqrt(max_rate2) / angle));
      count = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::min(needed, kMaxSubstepsPerSample)));
    }
    const Substeps substeps =
        count == 1 ? Substeps{1, span, 1.0}
                   : Substeps{count, span / static_cast<double>(count), 1.0 / static_cast<double>(count)};
    switch (config_->method) {
      case Method::CayleyExact: return integrate_cayley_exact(twist, substeps);
      case Method::CayleyRk4: return integrate_cayley_rk4(twist, substeps);
      case Method::RodriguesRk4: return integrate_rodrigues_rk4(twist, substeps);
      case Method::CayleyMagnus4: return integrate_cayley_magnus4(twist, substeps);
    }
    return false;
  }

  /// An interval split into `count` equal substeps of h seconds, each `fraction` of the interval.
  struct Substeps {
    std::int64_t count;
    double h;
    double fraction;
    double start(std::int64_t k) const noexcept { return static_cast<double>(k) * fraction; }
  };

  // The four methods; each steps a copy of the state and writes it back only on success.

  bool integrate_cayley_exact(const HeldTwist& twist, const Substeps& steps) noexcept {
    Pose pose = state_.pose;
    for (std::int64_t k = 0; k < steps.count; ++k)
      pose = cayley_exact_substep(pose, twist, steps.start(k), steps.fraction, steps.h, *order_, state_.frame);
    return commit_pose(pose);
  }

  bool integrate_cayley_magnus4(const HeldTwist& twist, const Substeps& steps) noexcept {
    Pose pose = state_.pose;
    for (std::int64_t k = 0; k < steps.count; ++k)
      pose = cayley_magnus4_substep(pose, twist, steps.start(k), steps.fraction, steps.h, *order_, state_.frame);
    return commit_pose(pose);
  }

  bool integrate_cayley_rk4(const HeldTwist& twist, const Substeps& steps) noexcept {
    Pose pose = state_.pose;
    for (std::int64_t k = 0; k < steps.count; ++k) {
      const auto next = cayley_rk4_substep(pose, twist, steps.start(k), steps.fraction, steps.h, *order_, state_.frame);
      if (!next) return false;
      pose = *next;
    }
    return commit_pose(pose);
  }

  bool integrate_rodrigues_rk4(const HeldTwist& twist, const Substeps& steps) noexcept {
    const Frame frame = state_.frame;
    Pose pose = state_.pose, origin = state_.chart_origin;
    DualVector v = state_.rodrigues;
    for (std::int64_t k = 0; k < steps.count; ++k) {
      const auto next = rk4_chart_step(v, step_twists(twist, steps.start(k), steps.fraction), steps.h, *order_, frame);
      if (!next || !next->allFinite()) return false;
      v = *next;
      switch_branch_if_needed(v, origin, frame);
      pose = on_chart(cayley(v, *order_), origin, frame);
      pose.normalize();
    }
    if (!pose.allFinite()) return false;
    state_.pose = pose;
    state_.chart_origin = origin;
    state_.rodrigues = v;
    return true;
  }

  bool commit_pose(const Pose& pose) noexcept {
    if (!pose.allFinite()) return false;
    state_.pose = pose;
    return true;
  }

  /// The pose of chart point `chart` about `origin`: chart origin (space), origin chart (body).
  static Pose on_chart(const Pose& chart, const Pose& origin, Frame frame) noexcept {
    return frame == Frame::Space ? chart * origin : origin * chart;
  }

  /// Keeps the Rodrigues vector away from the chart's singularity (|v| -> infinity at
  /// (alpha + 2k pi)/(2n) = pi/2). For n >= 2 it switches to the principal branch (smallest norm,
  /// |v| <= tan(pi/(2n))) of the same pose as soon as |v| exceeds that bound: for n = 2 this is the
  /// MRP shadow-set switch at |v| = 1. For n = 1 there is no other branch (the Gibbs vector is
  /// infinite at every half turn), so the chart is re-centred on the current pose at |v| > 1.
  void switch_branch_if_needed(DualVector& v, Pose& origin, Frame frame) const noexcept {
    if (v.primal.norm() <= switch_bound()) return;
    if (order_->n() >= 2) {
      const RodriguesVector principal = rodrigues(cayley(v, *order_), *order_, 0);
      if (principal.vector) {
        v = *principal.vector;
        return;
      }
    }
    origin = on_chart(cayley(v, *order_), origin, frame);
    origin.normalize();
    v = DualVector::zero();
  }

  const IntegratorConfig* config_;
  const CayleyOrder* order_;
  BodyState state_;
};

}  // namespace dualpose
