/// @file integrator_magnus4_test.cpp
/// cayley-magnus4 (docs/math.md §Magnus4): the series of Condurache's S that the step rests on,
/// checked against S itself (eq. 10) for every order; one step against a fine integration of the
/// chart ODE dv_dot = S(dv) w_hat (local error O(h^5)); fourth-order convergence on the smooth
/// closed-form motions (coning, two screws) in both frames, beside cayley-rk4; exactness where the
/// Magnus series ends (a twist about a fixed axis, a constant twist).

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "integrator_support.hpp"

namespace dualpose::test {
namespace {

/// S(v) w to third order in v (docs/math.md §Magnus4):
///   S(v) = I/(2n) - V/2 + (1 - n^2)/(6n) (v.v) I + (n^2 + 2)/(6n) v (x) v + O(|v|^4);
/// the transpose (body frame) flips the sign of V.
DualVector s_series_times(const DualVector& v, const DualVector& w, int n, bool transposed) {
  const double skew = transposed ? 0.5 : -0.5;
  const double identity_s = (1.0 - n * n) / (6.0 * n), outer = (n * n + 2.0) / (6.0 * n);
  return (1.0 / (2.0 * n)) * w + DualNumber(skew) * cross(v, w) + (DualNumber(identity_s) * dot(v, v)) * w +
         (DualNumber(outer) * dot(v, w)) * v;
}

double dual_norm(const DualVector& v) { return std::max(v.primal.norm(), v.dual.norm()); }

// The series against S of eq. 10 (tangent.hpp) for n = 1..16, random directions, both frames, pure
// dual vectors too. For n = 1, 2 (eq. 11, 12) the series is S itself: equal to rounding. For n >= 3
// the remainder falls by 2^4 = 16 as |v| halves (a wrong coefficient of the quadratic terms would
// leave one falling by 4) and is at most n^3 |v|^4 |w| (measured: below 0.3 n^3).
TEST(Magnus4, SeriesOfSMatchesEq10ToThirdOrder) {
  Rng rng(41);
  double worst_ratio = 1e9, worst_constant = 0.0;
  for (int n = 1; n <= CayleyOrder::kMaxOrder; ++n) {
    const CayleyOrder& order = cayley_order(n);
    for (int trial = 0; trial < 200; ++trial) {
      const bool pure_dual = trial % 10 == 0;
      const DualVector direction{pure_dual ? Eigen::Vector3d::Zero() : random_unit_vector(rng), random_vector(rng)};
      const DualVector w = random_dual_vector(rng, 1.0, 1.0);
      for (const bool transposed : {false, true}) {
        std::vector<double> remainders;
        for (const double size : {2e-2, 1e-2, 5e-3}) {
          const DualVector v = size * direction;
          const auto k = tangent_s_coefficients(v, order);
          ASSERT_TRUE(k.has_value());
          const DualVector exact = apply_tangent_s(*k, v, w, transposed);
          const double remainder = dual_norm(exact - s_series_times(v, w, n, transposed));
          const double v4w = std::pow(size * std::max(1.0, dual_norm(direction)), 4) * dual_norm(w);
          if (n <= 2 || pure_dual) {
            ASSERT_LE(remainder, 1e-16 * dual_norm(w)) << "n = " << n << " |v| = " << size;
            continue;
          }
          worst_constant = std::max(worst_constant, remainder / (v4w * n * n * n));
          ASSERT_LE(remainder, n * n * n * v4w) << "n = " << n << " |v| = " << size << " transposed " << transposed;
          remainders.push_back(remainder);
        }
        for (std::size_t i = 0; i + 1 < remainders.size(); ++i) {
          const double ratio = remainders[i] / remainders[i + 1];
          worst_ratio = std::min(worst_ratio, ratio);
          EXPECT_GE(ratio, 14.0) << "n = " << n << " trial " << trial;
          EXPECT_LE(ratio, 18.0) << "n = " << n << " trial " << trial;
        }
      }
    }
  }
  report("magnus4.s_series_remainder_ratio_min", worst_ratio);
  report("magnus4.s_series_remainder_over_n3_v4_max", worst_constant);
}

/// The chart ODE dv_dot = S(dv) w(t) from dv(0) = 0 over [0, h], integrated by RK4 on the global
/// Rodrigues vector (rk4_chart_step, S of eq. 10) in `substeps` steps: the reference of one
/// magnus4 step.
template <class Twist>
DualVector chart_ode_reference(const Twist& w, double h, const CayleyOrder& order, Frame frame, int substeps) {
  DualVector v = DualVector::zero();
  const double step = h / substeps;
  for (int k = 0; k < substeps; ++k) {
    const double t = k * step;
    const auto next = rk4_chart_step(v, StepTwists{w(t), w(t + 0.5 * step), w(t + step)}, step, order, frame);
    EXPECT_TRUE(next.has_value());
    v = *next;
  }
  return v;
}

// One step against the chart ODE itself: for a random smooth twist (a cubic in time with random
// dual coefficients), both frames, n = 1..6, the step's dv differs from the ODE's solution by
// O(h^5): the difference falls by ~32 as h halves.
TEST(Magnus4, OneStepSolvesTheChartOdeWithLocalErrorOfFifthOrder) {
  Rng rng(42);
  double worst = 1e9;
  for (int n = 1; n <= 6; ++n) {
    const CayleyOrder& order = cayley_order(n);
    for (const Frame frame : kFrames) {
      for (int trial = 0; trial < 10; ++trial) {
        const DualVector c0 = random_dual_vector(rng, 2.0, 2.0), c1 = random_dual_vector(rng, 3.0, 3.0),
                         c2 = random_dual_vector(rng, 3.0, 3.0), c3 = random_dual_vector(rng, 3.0, 3.0);
        const auto w = [&](double t) { return c0 + t * (c1 + t * (c2 + t * c3)); };
        std::vector<double> errors;
        for (const double h : {0.04, 0.02, 0.01}) {
          const double a = h * (0.5 - kGaussOffset), b = h * (0.5 + kGaussOffset);
          const DualVector step = magnus4_chart_step(w(a), w(b), h, order, frame);
          errors.push_back(dual_norm(step - chart_ode_reference(w, h, order, frame, 100)));
        }
        for (std::size_t i = 0; i + 1 < errors.size(); ++i) {
          const double ratio = errors[i] / errors[i + 1];
          worst = std::min(worst, ratio);
          EXPECT_GE(ratio, 28.0) << "n = " << n << " " << to_string(frame) << " errors " << fmt(errors[i]) << " -> "
                                 << fmt(errors[i + 1]);
          EXPECT_LE(ratio, 36.0) << "n = " << n << " " << to_string(frame);
        }
      }
    }
  }
  report("magnus4.local_error_ratio_min", worst);
}

/// Steps `steps` equal steps of one method over [0, duration] from `initial`, the twist read from the
/// closed form where the method reads the held twist (Gauss points; start, middle, end).
template <class Motion>
Pose step_closed_form(Method method, const Motion& motion, Frame frame, int n, double duration, int steps) {
  const CayleyOrder& order = cayley_order(n);
  const double h = duration / steps;
  Pose pose = motion.pose(0.0);
  for (int k = 0; k < steps; ++k) {
    const double t = k * h;
    DualVector dv;
    if (method == Method::CayleyMagnus4) {
      dv = magnus4_chart_step(motion.twist(t + h * (0.5 - kGaussOffset), frame),
                              motion.twist(t + h * (0.5 + kGaussOffset), frame), h, order, frame);
    } else {
      const StepTwists w{motion.twist(t, frame), motion.twist(t + 0.5 * h, frame), motion.twist(t + h, frame)};
      dv = *rk4_local_chart_step(w, h, order, frame);
    }
    pose = apply_chart_step(pose, dv, order, frame);
  }
  return pose;
}

template <class Motion>
void expect_fourth_order_on(const Motion& motion, const std::string& name, double duration, int coarsest) {
  for (const Frame frame : kFrames) {
    for (const int n : {1, 2, 5}) {
      std::vector<double> magnus, rk4;
      for (int level = 0; level <= 3; ++level) {
        const Pose exact = motion.pose(duration);
        magnus.push_back(
            pose_error(step_closed_form(Method::CayleyMagnus4, motion, frame, n, duration, coarsest << level), exact));
        rk4.push_back(
            pose_error(step_closed_form(Method::CayleyRk4, motion, frame, n, duration, coarsest << level), exact));
      }
      const std::string what = name + ".n" + std::to_string(n) + "." + to_string(frame);
      for (std::size_t i = 0; i + 1 < magnus.size(); ++i) {
        const double ratio = magnus[i] / magnus[i + 1];
        report("magnus4.order_ratio." + what + "." + std::to_string(i), ratio);
        EXPECT_GE(ratio, 13.0) << what << " errors " << fmt(magnus[i]) << " -> " << fmt(magnus[i + 1]);
        EXPECT_LE(ratio, 19.0) << what << " errors " << fmt(magnus[i]) << " -> " << fmt(magnus[i + 1]);
      }
      report("magnus4.error_over_rk4." + what, magnus.back() / rk4.back());
    }
  }
}

// The coning motion (10 Hz, 0.1 rad) over 0.5 s in 100 to 800 steps and the two-screw motion over
// 2 s in 20 to 160 steps, the twist taken from the closed form at the Gauss points: the error
// against the exact pose falls by ~16 as the step halves, in both frames and for n = 1, 2, 5.
TEST(Magnus4, ConvergesAtFourthOrderOnSmoothMotions) {
  expect_fourth_order_on(Coning{}, "coning", 0.5, 100);
  expect_fourth_order_on(TwoScrew{}, "two_screw", 2.0, 20);
}

// Twists along one fixed screw axis commute: the Magnus series ends at its first term, and the
// Gauss rule integrates a twist linear (or cubic) in time exactly, so magnus4 is exact, through
// BodyIntegrator and the linear hold, for any step: from 5 samples per second on.
TEST(Magnus4, LinearTwistAboutAFixedAxisIsExact) {
  Rng rng(43);
  const DualVector axis{Eigen::Vector3d(0.3, -0.5, 0.8).normalized(),
                        Eigen::Vector3d(1.0, 2.0, -0.5).cross(Eigen::Vector3d(0.3, -0.5, 0.8).normalized())};
  const DualNumber a{1.0, 0.4}, b{3.0, -0.7};
  for (const Frame frame : kFrames) {
    for (int n = 1; n <= kMaxIntegratorOrder; ++n) {
      IntegratorConfig cfg = config_with(Method::CayleyMagnus4, Hold::Linear, n, 10.0);
      cfg.max_step_angle = 10.0;
      cfg.initial = random_pose(rng, 3.0);
      BodyIntegrator body(cfg);
      for (int k = 0; k <= 5; ++k) {
        const double t = 0.2 * k;
        ASSERT_TRUE(push_accepted(body, make_sample(200 * kMs * k, k, (a + b * DualNumber(t)) * axis, frame)));
        const Pose step = exp((a * DualNumber(t) + b * DualNumber(0.5 * t * t)) * axis);
        EXPECT_TRUE(pose_near(body.pose(), frame == Frame::Space ? step * cfg.initial : cfg.initial * step, 1e-13))
            << describe(Method::CayleyMagnus4, Hold::Linear, n, frame) << " t = " << t;
      }
    }
  }
}

// A twist held constant (every hold, when the samples agree): the Gauss points read the same twist,
// the brackets vanish and the step is cayley-exact's closed form; only the composition's rounding
// differs (dv applied as g(Omega.Omega) times Omega): within 1e-13 over 200 samples (0.6 s, up to
// 2 rad), and within 1e-12 of the closed form.
TEST(Magnus4, ConstantTwistGivesCayleyExactsPoses) {
  Rng rng(44);
  for (const Hold hold : kHolds) {
    for (const Frame frame : kFrames) {
      for (int n = 1; n <= kMaxIntegratorOrder; ++n) {
        IntegratorConfig magnus_cfg = config_with(Method::CayleyMagnus4, hold, n);
        magnus_cfg.initial = random_pose(rng);
        IntegratorConfig exact_cfg = magnus_cfg;
        exact_cfg.method = Method::CayleyExact;
        BodyIntegrator magnus(magnus_cfg), exact(exact_cfg);
        const DualVector twist = random_dual_vector(rng, 2.0, 2.0);
        for (int k = 0; k <= 200; ++k) {
          const TwistSample s = make_sample(k * 3 * kMs, k, twist, frame);
          ASSERT_TRUE(push_accepted(magnus, s));
          ASSERT_TRUE(push_accepted(exact, s));
          ASSERT_LE(pose_error(magnus.pose(), exact.pose()), 1e-13) << describe(Method::CayleyMagnus4, hold, n, frame);
          ASSERT_TRUE(pose_near(magnus.pose(), constant_twist_pose(magnus_cfg.initial, twist, frame, k * 3e-3), 1e-12))
              << describe(Method::CayleyMagnus4, hold, n, frame);
        }
      }
    }
  }
}

}  // namespace
}  // namespace dualpose::test
