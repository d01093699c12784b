// dualpose_integrator_bench: ns per integration step of the per-body integrator (issue 3, item 6),
// beside a baseline stepping a 4x4 homogeneous matrix with the closed-form SE(3) exponential,
// measured in the same run.
//
// A step is one BodyIntegrator::push of a 1 kHz sample (one substep: the default max_step_s is
// 1 ms), validation, hold and state commit included. The samples come from a pre-computed ring of
// the two-screw motion's twists (client/motions), so the twist varies as in a real stream.
// Consecutive steps depend on each other (the pose is carried), for core and baseline alike, so
// the figures are latencies per step.
//
// Names: "push/<method>/<hold>/n:<order>" (space frame), "push_body/<method>/<hold>/n:<order>",
// "baseline/se3_exp_matrix4d[_body]" (the issue-3 baseline, the one BENCHMARKS.md's earlier ratios and
// issue 22's "Sophus" figures were read against) and "baseline/sophus_se3_exp[_body]" (Sophus's
// SE3d::exp(h xi) * T, its quaternion algorithm written out). Table: python3 tools/integrator_bench_table.py.
//
// The body as the service will keep it (BodyTimeline, issue 9), read against push/<method>/linear/
// n:2 of the same run: "timeline/<method>/history:off" (the session rule on top of push),
// "timeline/<method>/history:0.5s" (the retained history kept: an entry per sample, a checkpoint
// per block), "timeline_reorder/<method>/late_every:8" (one sample in 8 arrives one place late
// and is reordered: re-integration from the checkpoint before it, per push averaged), and
// "timeline_rewind/<method>/100ms" (a push plus a set pose 100 ms back: 100 samples re-integrated).
// At start-up the binary checks that both baselines integrate the same motion as cayley-exact
// (exits non-zero otherwise).

#include <benchmark/benchmark.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "dualpose/dualpose.hpp"
#include "motions/reference_motions.hpp"
#include "sweep.hpp"

namespace {

using namespace dualpose;

constexpr std::size_t kRing = 1024;  // power of two
constexpr std::size_t kMask = kRing - 1;
constexpr std::int64_t kPeriodNs = 1'000'000;  // 1 kHz
constexpr double kPeriodS = 1e-3;

/// The twist stream: the two-screw motion's body twist sampled at 1 kHz (used in either frame).
const std::vector<DualVector>& twist_ring() {
  static const std::vector<DualVector> ring = [] {
    std::vector<DualVector> r(kRing);
    const motions::TwoScrewMotion motion;
    for (std::size_t k = 0; k < kRing; ++k) r[k] = motion.body_twist(static_cast<double>(k) * kPeriodS);
    return r;
  }();
  return ring;
}

// ---- the baseline: T <- exp(h xi^) T on 4x4 matrices ----------------------------------------

/// exp(h xi^) for xi = (w, v) (space twist w + eps v0): R by Rodrigues' formula and the
/// translation V h v, V = I + (1 - cos t)/t^2 K + (t - sin t)/t^3 K^2, K = skew(h w), t = |h w|.
Eigen::Matrix4d se3_exp_matrix(const DualVector& xi, double h) {
  const Eigen::Vector3d w = h * xi.primal, v = h * xi.dual;
  const double t2 = w.squaredNorm(), t = std::sqrt(t2);
  double a, b, c;  // sin t / t, (1 - cos t) / t^2, (t - sin t) / t^3
  if (t < 1e-4) {
    a = 1.0 - t2 / 6.0;
    b = 0.5 - t2 / 24.0;
    c = 1.0 / 6.0 - t2 / 120.0;
  } else {
    const double s = std::sin(t), co = std::cos(t);
    a = s / t;
    b = (1.0 - co) / t2;
    c = (t - s) / (t2 * t);
  }
  const Eigen::Matrix3d k = skew(w), k2 = k * k;
  Eigen::Matrix4d e = Eigen::Matrix4d::Identity();
  e.topLeftCorner<3, 3>() += a * k + b * k2;
  e.topRightCorner<3, 1>() = v + b * (k * v) + c * (k2 * v);
  return e;
}

/// One first-order polar step R <- R (3 I - R^T R) / 2, enough to hold R on SO(3) when applied
/// every step.
void reorthonormalize(Eigen::Matrix4d& m) {
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  m.topLeftCorner<3, 3>() = r * (1.5 * Eigen::Matrix3d::Identity() - 0.5 * (r.transpose() * r));
}

/// One baseline step over [t_i, t_i + h] with the twist at mid-interval (as cayley-exact with the
/// linear hold): space T <- exp(h xi^) T, body T <- T exp(h xi^).
void baseline_step(Eigen::Matrix4d& m, const DualVector& w0, const DualVector& w1, double h, Frame frame) {
  const Eigen::Matrix4d e = se3_exp_matrix(0.5 * (w0 + w1), h);
  m = frame == Frame::Space ? Eigen::Matrix4d(e * m) : Eigen::Matrix4d(m * e);
  reorthonormalize(m);
}

// ---- the Sophus baseline: T <- SE3d::exp(h xi) * T, as Sophus computes it --------------------

/// A pose as Sophus's SE3d holds it: a unit quaternion and a translation.
struct QuaternionPose {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

/// Sophus::SE3d::exp of the tangent (upsilon, omega) = h (v0, w), written out as Sophus (1.22)
/// computes it: SO3::expAndTheta (the unit quaternion (cos(theta/2), sin(theta/2)/theta omega),
/// Taylor terms below theta = 1e-10), then V = I + (1 - cos t)/t^2 Omega + (t - sin t)/t^3 Omega^2
/// on upsilon (V = R below 1e-10). Sophus is not in Debian 12, and fetched sources may not
/// be built into the repository: this is its algorithm, operation for operation.
QuaternionPose sophus_se3_exp(const DualVector& xi, double h) {
  constexpr double kEpsilon = 1e-10;  // Sophus::Constants<double>::epsilon()
  const Eigen::Vector3d omega = h * xi.primal, upsilon = h * xi.dual;
  const double theta_sq = omega.squaredNorm();
  double theta, real, imag;
  if (theta_sq < kEpsilon * kEpsilon) {
    theta = 0.0;
    const double theta_po4 = theta_sq * theta_sq;
    imag = 0.5 - theta_sq / 48.0 + theta_po4 / 3840.0;
    real = 1.0 - theta_sq / 8.0 + theta_po4 / 384.0;
  } else {
    theta = std::sqrt(theta_sq);
    const double half = 0.5 * theta;
    imag = std::sin(half) / theta;
    real = std::cos(half);
  }
  QuaternionPose e;
  e.q = Eigen::Quaterniond(real, imag * omega.x(), imag * omega.y(), imag * omega.z());
  const Eigen::Matrix3d big_omega = skew(omega);
  Eigen::Matrix3d v;
  if (theta < kEpsilon) {
    v = e.q.toRotationMatrix();
  } else {
    v = Eigen::Matrix3d::Identity() + (1.0 - std::cos(theta)) / theta_sq * big_omega +
        (theta - std::sin(theta)) / (theta_sq * theta) * (big_omega * big_omega);
  }
  e.t = v * upsilon;
  return e;
}

/// Sophus's SE3 product: SO3 * SO3 (the Hamilton product, then the square-root-free
/// re-normalization q *= 2 / (1 + |q|^2) whenever |q|^2 != 1), translation a.t + a.q * b.t.
QuaternionPose sophus_product(const QuaternionPose& a, const QuaternionPose& b) {
  QuaternionPose out;
  out.q = a.q * b.q;
  const double squared_norm = out.q.squaredNorm();
  if (squared_norm != 1.0) out.q.coeffs() *= 2.0 / (1.0 + squared_norm);
  out.t = a.t + a.q * b.t;
  return out;
}

/// One Sophus step with the mid-interval twist: space T <- exp(h xi) * T, body T <- T * exp(h xi).
void sophus_step(QuaternionPose& pose, const DualVector& w0, const DualVector& w1, double h, Frame frame) {
  const QuaternionPose e = sophus_se3_exp(0.5 * (w0 + w1), h);
  pose = frame == Frame::Space ? sophus_product(e, pose) : sophus_product(pose, e);
}

// ---- benchmarks ----------------------------------------------------------------------------

/// A body already started, with its history full (so the cubic hold runs its cubic).
struct Stream {
  explicit Stream(const IntegratorConfig& config, Frame f) : body(config), frame(f) {
    for (int k = 0; k < BodyState::kHistory; ++k) push();
  }
  SampleStatus push() {
    ++seq;
    stamp += kPeriodNs;
    return body.push(TwistSample{stamp, seq, frame, twist_ring()[seq & kMask]});
  }
  BodyIntegrator body;
  Frame frame;
  std::int64_t stamp = 0;
  std::uint64_t seq = 0;
};

void bm_push(benchmark::State& state, IntegratorConfig config, Frame frame) {
  Stream stream(config, frame);
  for (auto _ : state) {
    const SampleStatus status = stream.push();
    if (!accepted(status)) {
      state.SkipWithError(to_string(status));
      break;
    }
    benchmark::DoNotOptimize(stream.body.pose());
  }
}

/// One integration step alone, the work the baseline does (hold the twist, step, compose,
/// re-project), without push()'s validation and history: the linear hold of two consecutive
/// samples, then one substep of the method, from the core functions push() itself runs.
void bm_step(benchmark::State& state, Method method, int n, Frame frame) {
  const std::vector<DualVector>& ring = twist_ring();
  const CayleyOrder& order = cayley_order(n);
  const double tau[2] = {0.0, kPeriodS};
  Pose pose;
  std::size_t k = 0;
  for (auto _ : state) {
    const DualVector* samples[2] = {&ring[k & kMask], &ring[(k + 1) & kMask]};
    const HeldTwist held = hold_twist(Hold::Linear, tau, samples, 2);
    if (method == Method::CayleyExact) {
      pose = cayley_exact_substep(pose, held, 0.0, 1.0, kPeriodS, order, frame);
    } else if (method == Method::CayleyMagnus4) {
      pose = cayley_magnus4_substep(pose, held, 0.0, 1.0, kPeriodS, order, frame);
    } else {
      const auto next = cayley_rk4_substep(pose, held, 0.0, 1.0, kPeriodS, order, frame);
      if (!next) {
        state.SkipWithError("chart singularity");
        break;
      }
      pose = *next;
    }
    ++k;
    benchmark::DoNotOptimize(pose);
  }
}

void bm_baseline(benchmark::State& state, Frame frame) {
  const std::vector<DualVector>& ring = twist_ring();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  std::size_t k = 0;
  for (auto _ : state) {
    baseline_step(m, ring[k & kMask], ring[(k + 1) & kMask], kPeriodS, frame);
    ++k;
    benchmark::DoNotOptimize(m.data());
    benchmark::ClobberMemory();
  }
}

void bm_sophus(benchmark::State& state, Frame frame) {
  const std::vector<DualVector>& ring = twist_ring();
  QuaternionPose pose;
  std::size_t k = 0;
  for (auto _ : state) {
    sophus_step(pose, ring[k & kMask], ring[(k + 1) & kMask], kPeriodS, frame);
    ++k;
    benchmark::DoNotOptimize(pose.q.coeffs().data());
    benchmark::DoNotOptimize(pose.t.data());
    benchmark::ClobberMemory();
  }
}

/// A BodyTimeline streaming at 1 kHz, its history (if kept) already full.
struct TimelineStream {
  TimelineStream(const IntegratorConfig& config, const HistoryConfig& history) : body(config, history, pool) {
    for (int k = 0; k < 1000; ++k) body.push(next());
  }
  TwistSample next() {
    ++seq;
    stamp += kPeriodNs;
    return TwistSample{stamp, seq, Frame::Space, twist_ring()[seq & kMask]};
  }
  HistoryPool pool{1u << 10};
  BodyTimeline body;
  std::int64_t stamp = 0;
  std::uint64_t seq = 0;
};

bool integrated(benchmark::State& state, const PushResult& r) {
  if (accepted(r.status)) return true;
  state.SkipWithError(to_string(r.status));
  return false;
}

void bm_timeline(benchmark::State& state, IntegratorConfig config, HistoryConfig history) {
  TimelineStream stream(config, history);
  for (auto _ : state) {
    if (!integrated(state, stream.body.push(stream.next()))) break;
    benchmark::DoNotOptimize(stream.body.pose());
  }
}

void bm_timeline_reorder(benchmark::State& state, IntegratorConfig config, HistoryConfig history) {
  TimelineStream stream(config, history);
  std::optional<TwistSample> late;
  int k = 0;
  for (auto _ : state) {
    PushResult r;
    if (late) {
      r = stream.body.push(*late);
      late.reset();
      if (r.event != TimelineEvent::Reordered) {
        state.SkipWithError("not reordered");
        break;
      }
    } else if (++k % 8 == 0) {
      late = stream.next();  // held back: the next one arrives first
      r = stream.body.push(stream.next());
    } else {
      r = stream.body.push(stream.next());
    }
    if (!integrated(state, r)) break;
    benchmark::DoNotOptimize(stream.body.pose());
  }
}

void bm_timeline_rewind(benchmark::State& state, IntegratorConfig config, HistoryConfig history) {
  TimelineStream stream(config, history);
  const Pose fix = stream.body.pose();
  for (auto _ : state) {
    if (!integrated(state, stream.body.push(stream.next()))) break;
    if (stream.body.set_pose(stream.stamp - 100 * kPeriodNs - kPeriodNs / 2, fix) != SetPoseStatus::Rewound) {
      state.SkipWithError("not rewound");
      break;
    }
    benchmark::DoNotOptimize(stream.body.pose());
  }
}

/// The baseline and cayley-exact (linear hold: the mid-interval twist) integrate the same ODE
/// with the same step; over 1 s they must agree to the O(h^2) splitting error of the midpoint
/// rule alike, far below 1e-6. A wrong baseline would be off by O(1).
bool baseline_agrees() {
  for (Frame frame : {Frame::Space, Frame::Body}) {
    IntegratorConfig config;
    config.method = Method::CayleyExact;
    BodyIntegrator body(config);
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    const std::vector<DualVector>& ring = twist_ring();
    for (std::size_t k = 0; k <= 1000; ++k) {
      body.push(TwistSample{static_cast<std::int64_t>(k) * kPeriodNs, k + 1, frame, ring[k]});
      if (k > 0) baseline_step(m, ring[k - 1], ring[k], kPeriodS, frame);
    }
    const double diff = (body.pose().matrix() - m).cwiseAbs().maxCoeff();
    if (!(diff < 1e-9)) {
      std::fprintf(stderr, "baseline disagrees with cayley-exact (%s frame): max |diff| = %g\n", to_string(frame),
                   diff);
      return false;
    }
    QuaternionPose sophus;
    for (std::size_t k = 1; k <= 1000; ++k) sophus_step(sophus, ring[k - 1], ring[k], kPeriodS, frame);
    const Pose as_pose = Pose::from_rotation_position(sophus.q, sophus.t);
    const double sophus_diff = (body.pose().matrix() - as_pose.matrix()).cwiseAbs().maxCoeff();
    if (!(sophus_diff < 1e-9)) {
      std::fprintf(stderr, "Sophus baseline disagrees with cayley-exact (%s frame): max |diff| = %g\n",
                   to_string(frame), sophus_diff);
      return false;
    }
  }
  return true;
}

void register_all() {
  bench::for_each_method_hold_order([](const IntegratorConfig& config) {
    const std::string suffix =
        std::string(to_string(config.method)) + "/" + to_string(config.hold) + "/n:" + std::to_string(config.order);
    benchmark::RegisterBenchmark(("push/" + suffix).c_str(), bm_push, config, Frame::Space);
    if (config.hold == Hold::Linear && config.order == 2)
      benchmark::RegisterBenchmark(("push_body/" + suffix).c_str(), bm_push, config, Frame::Body);
  });
  for (Method method : {Method::CayleyExact, Method::CayleyRk4, Method::CayleyMagnus4})
    for (int n = 1; n <= 6; ++n)
      benchmark::RegisterBenchmark(
          ("step/" + std::string(to_string(method)) + "/linear/n:" + std::to_string(n)).c_str(), bm_step, method, n,
          Frame::Space);
  for (Method method : enum_values<Method>()) {
    IntegratorConfig config;
    config.method = method;
    const std::string m = to_string(method);
    HistoryConfig off, kept, reordering;
    off.history_s = 0.0;
    reordering.reorder_window_s = 0.01;
    benchmark::RegisterBenchmark(("timeline/" + m + "/history:off").c_str(), bm_timeline, config, off);
    benchmark::RegisterBenchmark(("timeline/" + m + "/history:0.5s").c_str(), bm_timeline, config, kept);
    benchmark::RegisterBenchmark(("timeline_reorder/" + m + "/late_every:8").c_str(), bm_timeline_reorder, config,
                                 reordering);
    benchmark::RegisterBenchmark(("timeline_rewind/" + m + "/100ms").c_str(), bm_timeline_rewind, config, kept);
  }
  benchmark::RegisterBenchmark("baseline/se3_exp_matrix4d", bm_baseline, Frame::Space);
  benchmark::RegisterBenchmark("baseline/se3_exp_matrix4d_body", bm_baseline, Frame::Body);
  benchmark::RegisterBenchmark("baseline/sophus_se3_exp", bm_sophus, Frame::Space);
  benchmark::RegisterBenchmark("baseline/sophus_se3_exp_body", bm_sophus, Frame::Body);
}

}  // namespace

int main(int argc, char** argv) {
  if (!baseline_agrees()) return 1;
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
