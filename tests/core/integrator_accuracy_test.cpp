/// @file integrator_accuracy_test.cpp
/// Accuracy of BodyIntegrator against closed forms (issue 3 item 5, docs/protocol.md §Integration):
/// constant twists in both frames for every method and order, cayley-exact over 10^5 steps,
/// tests/data/vectors/screw_motion.jsonl, 4th-order convergence on twists linear in time, the
/// coning motion for every hold, staying on SE(3) over 10^7 steps, long pure translations and
/// rotations through many full turns (rodrigues-rk4 branch switching).
///
/// Figures worth quoting are printed as "[ figure   ] key = value" and recorded as test properties.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "integrator_support.hpp"

namespace dualpose::test {
namespace {

/// Long runs: the full 10^7 steps in optimized builds, 10^5 in Debug (and ASan/UBSan) builds.
#ifdef NDEBUG
constexpr std::int64_t kDriftSteps = 10'000'000;
#else
constexpr std::int64_t kDriftSteps = 100'000;
#endif

/// The dual unit vector of a line with direction u through point p: u + eps p x u.
DualVector line_through(const Eigen::Vector3d& u, const Eigen::Vector3d& p) {
  const Eigen::Vector3d un = u.normalized();
  return {un, p.cross(un)};
}

// ---- constant twists ------------------------------------------------------------------------------

// Random initial poses and constant twists, both frames, every method, n = 1..6, sampled at 100 Hz
// (10 substeps of 1 ms each); the pose after every sample is checked against exp(t w) initial
// (space) or initial exp(t wB) (body).
TEST(IntegratorAccuracy, ConstantTwistMatchesClosedForm) {
  Rng rng(21);
  for (const Method method : kMethods) {
    double worst = 0.0;
    for (int n = 1; n <= kMaxIntegratorOrder; ++n) {
      for (const Frame frame : kFrames) {
        for (int trial = 0; trial < 3; ++trial) {
          SCOPED_TRACE(describe(method, Hold::Linear, n, frame) + " trial " + std::to_string(trial));
          IntegratorConfig cfg = config_with(method, Hold::Linear, n);
          cfg.initial = random_pose(rng);
          const DualVector twist = random_dual_vector(rng, 1.5, 2.0);
          BodyIntegrator body(cfg);
          for (int k = 0; k <= 100; ++k) {
            ASSERT_TRUE(push_accepted(body, make_sample(k * 10 * kMs, k, twist, frame)));
            const Pose expected = constant_twist_pose(cfg.initial, twist, frame, k * 1e-2);
            const double err = pose_error(body.pose(), expected);
            worst = std::max(worst, err);
            // cayley-exact is exact; the RK4 methods are 4th order with h = 1 ms, |w| <= 2.6 rad/s.
            ASSERT_TRUE(pose_near(body.pose(), expected, method == Method::CayleyExact ? 1e-13 : 1e-12))
                << "t = " << k * 1e-2;
          }
        }
      }
    }
    report(std::string("constant_twist_max_error.") + to_string(method), worst);
  }
}

// cayley-exact with a constant twist is the exact flow: over 10^5 steps (1 kHz, 100 s, ~150 rad of
// rotation) the pose stays within 1e-12 of the closed form, for the forward and backward holds and
// for linear and cubic (which reduce to the constant twist).
TEST(IntegratorAccuracy, CayleyExactIsExactOver1e5Steps) {
  Rng rng(22);
  constexpr int kSteps = 100'000;
  double worst = 0.0;
  for (const Hold hold : kHolds) {
    for (const Frame frame : kFrames) {
      for (int n = 1; n <= kMaxIntegratorOrder; ++n) {
#ifndef NDEBUG
        if (n != 2 && n != 5) continue;  // Debug/sanitizer builds: two orders only
#endif
        SCOPED_TRACE(describe(Method::CayleyExact, hold, n, frame));
        IntegratorConfig cfg = config_with(Method::CayleyExact, hold, n);
        cfg.initial = random_pose(rng);
        DualVector twist = random_dual_vector(rng, 1.0, 1.0);
        twist.primal = 1.5 * twist.primal.normalized();
        BodyIntegrator body(cfg);
        for (int k = 0; k <= kSteps; ++k) {
          ASSERT_TRUE(push_accepted(body, make_sample(k * kMs, k, twist, frame)));
          if (k % 10'000 == 0 || k == kSteps) {
            const Pose expected = constant_twist_pose(cfg.initial, twist, frame, k * 1e-3);
            worst = std::max(worst, pose_error(body.pose(), expected));
            ASSERT_TRUE(pose_near(body.pose(), expected, 1e-12)) << "after " << k << " steps";
          }
        }
      }
    }
  }
  report("cayley_exact_1e5_steps_max_error", worst);
}

// ---- the reference screw motions ------------------------------------------------------------------

// Every line of screw_motion.jsonl: the constant twist sampled at 1 kHz over `duration` (the last
// interval shorter), every method, n = 2. Stamps are integer ns, so the run ends at
// T = round(duration 1e9) ns, within 0.5 ns of `duration`; the expected pose is `final` carried by
// the exact flow over that residual (exp((T - duration) w) final, or final exp(... wB)).
TEST(IntegratorAccuracy, ScrewMotionVectors) {
  const auto lines = read_jsonl(vectors_path("screw_motion.jsonl"));
  ASSERT_GE(lines.size(), 10u);
  for (const Method method : kMethods) {
    double worst = 0.0;
    for (const JsonLine& line : lines) {
      SCOPED_TRACE("screw_motion.jsonl:" + std::to_string(line.number) + " " + to_string(method));
      const nlohmann::json& j = line.value;
      const std::string frame_name = j.at("frame").get<std::string>();
      ASSERT_TRUE(frame_name == "space" || frame_name == "body") << frame_name;
      const Frame frame = frame_name == "space" ? Frame::Space : Frame::Body;
      const DualVector twist = json_dual_vector(j.at("twist"));
      const double duration = j.at("duration").get<double>();
      IntegratorConfig cfg = config_with(method, Hold::Linear, 2);
      cfg.initial = Pose::from_matrix(json_mat4(j.at("initial").at("matrix")));
      const Pose final_pose = Pose::from_matrix(json_mat4(j.at("final").at("matrix")));

      const auto end_ns = static_cast<std::int64_t>(std::llround(duration * 1e9));
      BodyIntegrator body(cfg);
      std::uint64_t seq = 0;
      for (std::int64_t t = 0; t < end_ns; t += kMs)
        ASSERT_TRUE(push_accepted(body, make_sample(t, seq++, twist, frame)));
      ASSERT_TRUE(push_accepted(body, make_sample(end_ns, seq++, twist, frame)));
      const double residual = static_cast<double>(end_ns) * 1e-9 - duration;
      ASSERT_LE(std::abs(residual), 1e-9);
      const Pose expected = constant_twist_pose(final_pose, twist, frame, residual);
      EXPECT_TRUE(same_pose(body.pose(), expected, kVectorTol));
      worst = std::max(worst, pose_error(body.pose(), expected));
    }
    report(std::string("screw_motion_max_error.") + to_string(method), worst);
  }
}

// ---- twists linear in time: 4th-order convergence ---------------------------------------------------

/// A twist linear in time: w(t) = a + b t (dual vectors).
struct LinearTwist {
  DualVector a, b;
  DualVector at(double t) const { return a + t * b; }
};

/// Integrates a linear twist sampled every T/steps seconds with the linear hold (exact for it) and
/// max_step_s large, so that the sample spacing is the step.
Pose integrate_linear_twist(Method method, int n, Frame frame, const Pose& initial, const LinearTwist& w, int steps,
                            std::int64_t duration_ns) {
  IntegratorConfig cfg = config_with(method, Hold::Linear, n, 10.0);
  cfg.max_step_angle = 10.0;
  cfg.initial = initial;
  BodyIntegrator body(cfg);
  for (int k = 0; k <= steps; ++k) {
    const std::int64_t stamp = duration_ns / steps * k;
    EXPECT_TRUE(push_accepted(body, make_sample(stamp, k, w.at(static_cast<double>(stamp) * 1e-9), frame)));
  }
  EXPECT_EQ(body.stamp_ns(), duration_ns);
  return body.pose();
}

/// An independent reference for a linear twist: the 4th-order Magnus integrator with exp from
/// exponential.hpp. For Rh' = skew(w(t)) Rh with w = w_mid + b (t - t_mid) on a step of length h,
///   Omega = h w_mid - h^3/12 (w_mid x b) + O(h^5),  Rh <- exp(Omega) Rh;
/// for the body frame (Rh' = Rh skew(wB)) the commutator term changes sign and exp(Omega) multiplies
/// on the right. (The bracket of se(3) is the dual cross product.)
Pose magnus4_reference(Frame frame, const Pose& initial, const LinearTwist& w, double duration, int steps) {
  Pose pose = initial;
  const double h = duration / steps;
  const double sign = frame == Frame::Space ? -1.0 : 1.0;
  for (int k = 0; k < steps; ++k) {
    const DualVector mid = w.at((k + 0.5) * h);
    const DualVector omega = h * mid + (sign * h * h * h / 12.0) * cross(mid, w.b);
    pose = frame == Frame::Space ? exp(omega) * pose : pose * exp(omega);
    pose.normalize();
  }
  return pose;
}

/// Errors at steps N, 2N, 4N, ... and the ratios of successive errors: ~2^order each.
void expect_order(const std::vector<double>& errors, const std::string& what, int order = 4) {
  const double expected = std::ldexp(1.0, order);
  for (std::size_t i = 0; i + 1 < errors.size(); ++i) {
    const double ratio = errors[i] / errors[i + 1];
    report("convergence_ratio." + what + "." + std::to_string(i), ratio);
    EXPECT_GE(ratio, 0.75 * expected) << what << " halving " << i << ": errors " << fmt(errors[i]) << " -> "
                                      << fmt(errors[i + 1]);
    EXPECT_LE(ratio, 1.25 * expected) << what << " halving " << i << ": errors " << fmt(errors[i]) << " -> "
                                      << fmt(errors[i + 1]);
  }
}

constexpr int kCoarsestSteps = 20;
constexpr int kHalvings = 3;
constexpr std::int64_t kLinearDurationNs = 1'000'000'000;  // divisible by 20 * 2^3

// Closed form: a twist w(t) = lambda(t) u_hat along one fixed line u_hat (a screw axis through a
// point off the origin), lambda(t) = (a + b t) + eps (c + d t) a dual rate. All the twists commute,
// so the motion is exactly exp(Lambda(t) u_hat) initial, Lambda = a t + b t^2/2 + eps (c t + d t^2/2).
// (Body frame: a fixed body line, initial exp(Lambda(t) uB_hat).)
TEST(IntegratorAccuracy, LinearTwistAboutFixedAxisConvergesAtFourthOrder) {
  Rng rng(23);
  const DualVector axis = line_through(Eigen::Vector3d(0.3, -0.5, 0.8), Eigen::Vector3d(1.0, 2.0, -0.5));
  const DualNumber a{1.0, 0.4}, b{3.0, -0.7};  // rad/s, rad/s^2 (primal); m/s, m/s^2 (dual)
  const LinearTwist w{a * axis, b * axis};
  const double T = static_cast<double>(kLinearDurationNs) * 1e-9;
  const DualNumber angle = a * DualNumber(T) + b * DualNumber(0.5 * T * T);
  for (const Method method : {Method::CayleyRk4, Method::RodriguesRk4}) {
    for (const Frame frame : kFrames) {
      for (const int n : {1, 2, 4}) {
        const Pose initial = random_pose(rng, 3.0);
        const Pose step = exp(angle * axis);
        const Pose expected = frame == Frame::Space ? step * initial : initial * step;
        std::vector<double> errors;
        for (int level = 0; level <= kHalvings; ++level)
          errors.push_back(pose_error(
              integrate_linear_twist(method, n, frame, initial, w, kCoarsestSteps << level, kLinearDurationNs),
              expected));
        expect_order(
            errors, std::string("fixed_axis.") + to_string(method) + ".n" + std::to_string(n) + "." + to_string(frame));
      }
    }
  }
}

// A general (non-commuting) linear twist; the reference is the Magnus-4 integrator with 8000 steps,
// itself checked against 16000 steps. The RK4 methods converge at fourth order; cayley-magnus4,
// whose step is the sixth-order Magnus step for a twist linear over it, at sixth order (5, 10 and
// 20 steps a second, so that its errors stay far above the reference's).
TEST(IntegratorAccuracy, GeneralLinearTwistConvergesAtFourthOrder) {
  Rng rng(24);
  const LinearTwist w{{Eigen::Vector3d(1.2, -0.6, 0.9), Eigen::Vector3d(0.5, 1.0, -0.3)},
                      {Eigen::Vector3d(-1.5, 2.0, 0.7), Eigen::Vector3d(0.8, -0.4, 1.1)}};
  const double T = static_cast<double>(kLinearDurationNs) * 1e-9;
  for (const Frame frame : kFrames) {
    const Pose initial = random_pose(rng, 3.0);
    const Pose reference = magnus4_reference(frame, initial, w, T, 8000);
    const double reference_error = pose_error(reference, magnus4_reference(frame, initial, w, T, 16000));
    report(std::string("magnus4_reference_self_difference.") + to_string(frame), reference_error);
    ASSERT_LE(reference_error, 1e-13);
    for (const Method method : {Method::CayleyRk4, Method::RodriguesRk4, Method::CayleyMagnus4}) {
      const bool sixth = method == Method::CayleyMagnus4;
      for (const int n : {1, 2, 3, 6}) {
        std::vector<double> errors;
        for (int level = 0; level <= (sixth ? 2 : kHalvings); ++level)
          errors.push_back(pose_error(integrate_linear_twist(method, n, frame, initial, w,
                                                             (sixth ? 5 : kCoarsestSteps) << level, kLinearDurationNs),
                                      reference));
        ASSERT_GT(errors.back(), 100.0 * reference_error) << "reference not accurate enough to show the order";
        expect_order(errors,
                     std::string("general.") + to_string(method) + ".n" + std::to_string(n) + "." + to_string(frame),
                     sixth ? 6 : 4);
      }
    }
  }
}

// ---- coning -----------------------------------------------------------------------------------------

// The coning motion (Coning, integrator_support.hpp).

// The closed forms above agree with each other: R^T dR/dt (central differences) = skew(wB).
TEST(IntegratorAccuracy, ConingClosedFormsAreConsistent) {
  const Coning c;
  for (const double t : {0.0, 0.0123, 0.25, 0.777, 1.0}) {
    const double d = 1e-6;
    const Eigen::Matrix3d r = c.pose(t).rotation_matrix();
    const Eigen::Matrix3d r_dot = (c.pose(t + d).rotation_matrix() - c.pose(t - d).rotation_matrix()) / (2.0 * d);
    const Eigen::Matrix3d w = r.transpose() * r_dot;
    EXPECT_TRUE(near(vect(w), c.body_twist(t).primal, Tol{1e-7, 1e-7}, 1.0)) << "t = " << t;
    EXPECT_LE((w + w.transpose()).cwiseAbs().maxCoeff(), 1e-7);
  }
}

// Coning (half-angle 0.1 rad, 10 Hz, body frame, 1 s) sampled at 1 kHz, every hold: the hold, not
// the method, limits the accuracy. Issue 3: linear about 2e-4 rad, cubic about 4e-6 or better.
TEST(IntegratorAccuracy, ConingMotionForEveryHold) {
  const Coning coning;
  for (const Method method : kMethods) {
    for (const Hold hold : kHolds) {
      IntegratorConfig cfg = config_with(method, hold, 2);
      cfg.initial = coning.pose(0.0);
      BodyIntegrator body(cfg);
      for (int k = 0; k <= 1000; ++k) {
        const double t = k * 1e-3;
        ASSERT_TRUE(push_accepted(body, make_sample(k * kMs, k, coning.body_twist(t), Frame::Body)));
      }
      const double err = attitude_error(body.pose(), coning.pose(1.0));
      report(std::string("coning_final_attitude_error.") + to_string(method) + "." + to_string(hold), err);
      EXPECT_LE(body.pose().position().norm(), 1e-15);
      if (method == Method::CayleyExact) continue;  // its mid-step twist adds a 2nd-order method error
      // The bounds pin the errors this test reports (BENCHMARKS.md, "Accuracy versus cost", coning per
      // hold; cayley-rk4 and rodrigues-rk4 alike and unchanged with 0.01 ms substeps, so they are the
      // hold's error, not the method's) within a small margin, so that a regression fails. Issue 3
      // asks for the cubic "near 4e-6 or better"; it is a little above 4e-6, hence the 4.2e-6 bound.
      switch (hold) {
        case Hold::Forward:
        case Hold::Backward:
          EXPECT_GE(err, 0.8e-4) << to_string(method) << " " << to_string(hold);
          EXPECT_LE(err, 1.3e-4) << to_string(method) << " " << to_string(hold);
          break;
        case Hold::Linear:
          EXPECT_GE(err, 1.5e-4) << to_string(method);
          EXPECT_LE(err, 2.5e-4) << to_string(method);
          break;
        case Hold::Cubic: EXPECT_LE(err, 4.2e-6) << to_string(method); break;
      }
    }
  }
}

// ---- staying on SE(3) -------------------------------------------------------------------------------

// 10^7 steps (10^5 in Debug/sanitizer builds) of a constant twist, sampled at 1 kHz and split
// into 10 substeps of 0.1 ms per sample (cayley-exact and cayley-rk4; rodrigues-rk4, which rebuilds
// the pose from v at every step and cannot accumulate drift, runs a tenth): |Rh^T Rh - I| <= 1e-12,
// the dual quaternion unit and its parts orthogonal, checked every 10^4 steps; the pose error
// against the closed form after all the steps is reported.
TEST(IntegratorAccuracy, StaysOnSe3Over1e7Steps) {
  Rng rng(25);
  constexpr std::int64_t kSubsteps = 10;
  for (const Method method : kMethods) {
    SCOPED_TRACE(to_string(method));
    IntegratorConfig cfg = config_with(method, Hold::Linear, 2, 1e-4);
    cfg.initial = random_pose(rng);
    const DualVector twist{Eigen::Vector3d(0.6, -0.8, 0.5), Eigen::Vector3d(0.3, 0.2, -0.4)};
    const std::int64_t steps = method == Method::RodriguesRk4 ? kDriftSteps / 10 : kDriftSteps;
    BodyIntegrator body(cfg);
    double worst = 0.0;
    for (std::int64_t k = 0; k <= steps / kSubsteps; ++k) {
      ASSERT_TRUE(push_accepted(body, make_sample(k * kMs, static_cast<std::uint64_t>(k), twist, Frame::Space)));
      if (k % 1'000 == 0) {
        const Se3Defect d = se3_defect(body.pose());
        worst = std::max(worst, d.max());
        ASSERT_LE(d.orthogonality, 1e-12) << "after " << k * kSubsteps << " steps";
        ASSERT_LE(d.orthogonality_dual, 1e-12) << "after " << k * kSubsteps << " steps";
        ASSERT_LE(d.unit, 1e-12) << "after " << k * kSubsteps << " steps";
        ASSERT_LE(d.real_dot_dual, 1e-12) << "after " << k * kSubsteps << " steps";
      }
    }
    const Pose expected =
        constant_twist_pose(cfg.initial, twist, Frame::Space, static_cast<double>(steps / kSubsteps) * 1e-3);
    const std::string suffix = std::string(".") + to_string(method) + ".steps" + fmt(static_cast<double>(steps));
    report("se3_defect_max" + suffix, worst);
    report("drift_pose_error" + suffix, pose_error(body.pose(), expected));
  }
}

// ---- long pure translations ---------------------------------------------------------------------------

// w = 0: every method, n = 1..6, both frames, 1e6 m in 100 s (1e4 m/s, 10^4 samples, one step each),
// a constant and a linearly varying velocity. Exact up to rounding: the rotation never changes and
// rho = rho_0 + integral of v (space) or rho_0 + R_0 integral of vB (body).
TEST(IntegratorAccuracy, LongPureTranslationsAreExact) {
  Rng rng(26);
  double worst = 0.0;
  for (const Method method : kMethods) {
    for (int n = 1; n <= kMaxIntegratorOrder; ++n) {
      for (const Frame frame : kFrames) {
        for (const bool varying : {false, true}) {
          SCOPED_TRACE(describe(method, Hold::Linear, n, frame) + (varying ? " varying" : " constant"));
          IntegratorConfig cfg = config_with(method, Hold::Linear, n, 1e-2);
          cfg.initial = random_pose(rng);
          const Eigen::Vector3d v0 = 1e4 * random_unit_vector(rng);
          const Eigen::Vector3d v1 = varying ? Eigen::Vector3d(50.0 * v0.normalized() + Eigen::Vector3d(3.0, -2.0, 1.0))
                                             : Eigen::Vector3d::Zero();  // m/s^2
          BodyIntegrator body(cfg);
          for (int k = 0; k <= 10'000; ++k) {
            const double t = k * 1e-2;
            ASSERT_TRUE(
                push_accepted(body, make_sample(k * 10 * kMs, k, {Eigen::Vector3d::Zero(), v0 + t * v1}, frame)));
          }
          const double T = 100.0;
          const Eigen::Vector3d travel = T * v0 + 0.5 * T * T * v1;
          const Eigen::Vector3d rho =
              cfg.initial.position() +
              (frame == Frame::Space ? travel : Eigen::Vector3d(cfg.initial.rotation_matrix() * travel));
          EXPECT_GE(travel.norm(), 0.999e6);
          const double pos_err = (body.pose().position() - rho).norm() / rho.norm();
          const double rot_err = (body.pose().rotation_matrix() - cfg.initial.rotation_matrix()).cwiseAbs().maxCoeff();
          worst = std::max({worst, pos_err, rot_err});
          // No method error, only the rounding of 10^4 additions to a growing rho: bounded by N eps = 1e-12.
          EXPECT_LE(pos_err, 1e-12);
          EXPECT_LE(rot_err, 1e-14);
        }
      }
    }
  }
  report("pure_translation_max_relative_error", worst);
}

// ---- many full turns ------------------------------------------------------------------------------------

// 20 turns about a fixed screw axis (off the origin, with pitch), every method, n = 1..6, both frames,
// sampled at 100 Hz with 1 ms substeps; the pose is checked against the closed form after every
// sample. For rodrigues-rk4 the stored Rodrigues vector must stay within its bound (tan(pi/(2n))
// for n >= 2, 1 for n = 1: it is re-centred beyond), it must switch branch (or chart) at least once
// per turn, and the stored chart must reproduce the pose.
TEST(IntegratorAccuracy, ManyFullTurnsForEveryMethodAndOrder) {
  Rng rng(27);
  constexpr int kTurns = 20;
  constexpr double kRate = 2.0 * kPi * 2.0;  // 2 turns/s
  constexpr int kSamples = 1000;             // 10 s at 100 Hz
  const DualVector axis = line_through(Eigen::Vector3d(-0.2, 0.9, 0.4), Eigen::Vector3d(0.5, -1.0, 2.0));
  const DualVector twist = DualNumber(kRate, 0.3) * axis;
  for (const Method method : kMethods) {
    double worst = 0.0;
    for (int n = 1; n <= kMaxIntegratorOrder; ++n) {
      for (const Frame frame : kFrames) {
        SCOPED_TRACE(describe(method, Hold::Linear, n, frame));
        IntegratorConfig cfg = config_with(method, Hold::Linear, n);
        cfg.initial = random_pose(rng, 3.0);
        BodyIntegrator body(cfg);
        const double bound = n == 1 ? 1.0 : std::tan(kPi / (2.0 * n));
        int switches = 0;
        double largest = 0.0;
        DualVector previous = body.state().rodrigues;
        for (int k = 0; k <= kSamples; ++k) {
          ASSERT_TRUE(push_accepted(body, make_sample(k * 10 * kMs, k, twist, frame)));
          const Pose expected = constant_twist_pose(cfg.initial, twist, frame, k * 1e-2);
          worst = std::max(worst, pose_error(body.pose(), expected));
          // cayley-exact is exact; the RK4 methods carry their O(h^4) truncation error, h |w| = 0.0126
          // rad per step: measured up to 2.2e-9 (n = 1) after 20 turns, less for larger n.
          ASSERT_TRUE(pose_near(body.pose(), expected, method == Method::CayleyExact ? 1e-12 : 5e-9)) << "sample " << k;
          if (method != Method::RodriguesRk4) continue;
          const BodyState& s = body.state();
          largest = std::max(largest, s.rodrigues.primal.norm());
          ASSERT_LE(s.rodrigues.primal.norm(), bound * (1.0 + 1e-9)) << "sample " << k;
          if ((s.rodrigues.primal - previous.primal).norm() > 0.5 * bound) ++switches;
          previous = s.rodrigues;
          const Pose chart = cayley(s.rodrigues, cayley_order(n));
          ASSERT_TRUE(same_pose(frame == Frame::Space ? chart * s.chart_origin : s.chart_origin * chart, body.pose(),
                                Tol{1e-12, 1e-12}))
              << "sample " << k;
        }
        if (method == Method::RodriguesRk4) {
          EXPECT_GE(switches, kTurns) << "branch switching not exercised";
          EXPECT_GE(largest, 0.9 * bound);
          report("rodrigues_switches.n" + std::to_string(n) + "." + to_string(frame), switches);
        }
      }
    }
    report(std::string("many_turns_max_error.") + to_string(method), worst);
  }
}

// Initial poses at and just short of a half turn, where the Gibbs vector (n = 1) is huge or
// infinite: every method and order must follow the closed form from the first step, and
// rodrigues-rk4's stored vector must be within its bound from the start (regression: the n = 1
// chart used to start at the initial pose's Gibbs vector, |v| = 2e3 at 1e-3 rad short of a half
// turn, and was 0.05 rad off after 1 s; 1.7 rad at 1e-6 short).
TEST(IntegratorAccuracy, StartsAtAndNearAHalfTurn) {
  const DualVector twist{Eigen::Vector3d(0.3, -1.0, 0.5), Eigen::Vector3d(0.2, 0.1, -0.3)};
  for (const Method method : kMethods) {
    for (int n = 1; n <= kMaxIntegratorOrder; ++n) {
      for (const Frame frame : kFrames) {
        for (const double short_of : {1e-1, 1e-3, 1e-6, 1e-9, 0.0}) {
          SCOPED_TRACE(describe(method, Hold::Linear, n, frame) + " pi - " + fmt(short_of));
          IntegratorConfig cfg = config_with(method, Hold::Linear, n);
          cfg.initial = Pose::from_rotation_position(
              Eigen::Quaterniond(Eigen::AngleAxisd(kPi - short_of, Eigen::Vector3d(0.6, 0.0, 0.8))),
              Eigen::Vector3d(1, 2, 3));
          const double bound = n == 1 ? 1.0 : std::tan(kPi / (2.0 * n));
          BodyIntegrator body(cfg);
          for (int k = 0; k <= 100; ++k) {
            ASSERT_TRUE(push_accepted(body, make_sample(k * 10 * kMs, k, twist, frame)));
            ASSERT_TRUE(pose_near(body.pose(), constant_twist_pose(cfg.initial, twist, frame, k * 1e-2), 1e-12))
                << "t = " << k * 1e-2;
            if (method == Method::RodriguesRk4) {
              ASSERT_LE(body.state().rodrigues.primal.norm(), bound * (1.0 + 1e-9)) << "t = " << k * 1e-2;
            }
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace dualpose::test
