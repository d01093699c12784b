/// @file integrator_hold_test.cpp
/// The holds of twist_hold.hpp (docs/protocol.md §Integration): forward/backward/linear
/// reproduce their polynomials, the cubic hold reproduces an exact cubic (coefficients and values,
/// uniform and jittered stamps), falls back to linear for the first samples (and after a gap
/// reset), and integrates a cubic twist to the method's accuracy.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include "integrator_support.hpp"

namespace dualpose::test {
namespace {

/// A twist polynomial in time: c0 + c1 t + c2 t^2 + c3 t^3.
struct PolyTwist {
  std::array<DualVector, 4> c;
  DualVector at(double t) const { return c[0] + t * (c[1] + t * (c[2] + t * c[3])); }
};

bool same_hold(const HeldTwist& a, const HeldTwist& b) {
  if (a.degree != b.degree) return false;
  for (int k = 0; k < 4; ++k)
    if (!same_bits(a.c[k].primal, b.c[k].primal) || !same_bits(a.c[k].dual, b.c[k].dual)) return false;
  return true;
}

/// Stencils tau_0 < tau_1 < tau_2 = 0 < tau_3 = h (seconds relative to the interval's start).
const std::array<std::array<double, 4>, 5> kStencils{{
    {-2.0, -1.0, 0.0, 1.0},
    {-2.5, -0.7, 0.0, 1.3},
    {-2e-3, -1e-3, 0.0, 1e-3},
    {-2.1e-3, -0.95e-3, 0.0, 1.07e-3},
    {-0.3, -0.299, 0.0, 0.002},  // very uneven spacing
}};

TEST(IntegratorHold, CubicInterpolatesAnExactCubicExactly) {
  Rng rng(31);
  for (const auto& tau : kStencils) {
    for (int trial = 0; trial < 20; ++trial) {
      const double span = tau[3] - tau[0];
      PolyTwist p;  // scaled so that every term is O(1) over the stencil
      for (int k = 0; k < 4; ++k)
        p.c[static_cast<std::size_t>(k)] = (1.0 / std::pow(span, k)) * random_dual_vector(rng, 2.0, 3.0);
      std::array<DualVector, 4> samples;
      for (int j = 0; j < 4; ++j) samples[static_cast<std::size_t>(j)] = p.at(tau[static_cast<std::size_t>(j)]);
      const HeldTwist held = hold_twist(Hold::Cubic, tau.data(), samples.data(), 4);
      ASSERT_EQ(held.degree, 3);
      const std::string where = "stencil " + fmt(Eigen::Vector4d(tau[0], tau[1], tau[2], tau[3]));
      for (int j = 0; j < 4; ++j)
        EXPECT_TRUE(near(held.at(tau[static_cast<std::size_t>(j)]), samples[static_cast<std::size_t>(j)],
                         Tol{1e-13, 1e-13}, 1.0))
            << where << " at sample " << j;
      for (int i = 0; i <= 10; ++i) {
        const double t = tau[3] * i / 10.0;
        EXPECT_TRUE(near(held.at(t), p.at(t), Tol{1e-13, 1e-13}, 1.0)) << where << " at tau " << t;
      }
      // The coefficients themselves: the hold's are in powers of sigma = tau / h (h = tau[3]), so
      // c_sigma[k] = h^k c_tau[k]; both scaled by (span / h)^k = span^k / h^k to be O(1).
      for (int k = 0; k < 4; ++k) {
        const double s = std::pow(span, k);
        const double tol = tau[1] - tau[0] < 0.01 * span ? 1e-9 : 1e-12;  // the uneven stencil is ill-conditioned
        EXPECT_TRUE(near(std::pow(span / tau[3], k) * held.c[static_cast<std::size_t>(k)],
                         s * p.c[static_cast<std::size_t>(k)], Tol{tol, tol}, 1.0))
            << where << " coefficient " << k;
      }
    }
  }
}

TEST(IntegratorHold, StepAndLinearHoldsReproduceTheirPolynomials) {
  Rng rng(32);
  for (const auto& tau : kStencils) {
    const DualVector a = random_dual_vector(rng), b = random_dual_vector(rng);
    std::array<DualVector, 4> samples;
    for (int j = 0; j < 4; ++j) samples[static_cast<std::size_t>(j)] = a + tau[static_cast<std::size_t>(j)] * b;
    for (const int count : {2, 3, 4}) {
      const double* t = tau.data() + (4 - count);
      const DualVector* w = samples.data() + (4 - count);
      const HeldTwist forward = hold_twist(Hold::Forward, t, w, count);
      const HeldTwist backward = hold_twist(Hold::Backward, t, w, count);
      const HeldTwist linear = hold_twist(Hold::Linear, t, w, count);
      EXPECT_EQ(forward.degree, 0);
      EXPECT_EQ(backward.degree, 0);
      EXPECT_EQ(linear.degree, 1);
      for (int i = 0; i <= 10; ++i) {
        const double x = tau[3] * i / 10.0;
        EXPECT_TRUE(same_bits(forward.at(x).primal, samples[2].primal) &&
                    same_bits(forward.at(x).dual, samples[2].dual));
        EXPECT_TRUE(same_bits(backward.at(x).primal, samples[3].primal) &&
                    same_bits(backward.at(x).dual, samples[3].dual));
        EXPECT_TRUE(near(linear.at(x), a + x * b, Tol{1e-14, 1e-14}, 1.0)) << "tau " << x;
        // Cubic through four samples of a line is that line.
        if (count == 4) {
          EXPECT_TRUE(near(hold_twist(Hold::Cubic, t, w, count).at(x), a + x * b, Tol{1e-12, 1e-12}, 1.0));
        }
      }
    }
  }
}

TEST(IntegratorHold, CubicFallsBackToLinearForTheFirstSamples) {
  const std::array<double, 4> tau{-2e-3, -1e-3, 0.0, 1e-3};
  const PolyTwist p{{DualVector{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(-1, 0, 1)},
                     DualVector{Eigen::Vector3d(40, -10, 5), Eigen::Vector3d(3, 3, -8)},
                     DualVector{Eigen::Vector3d(-900, 300, 100), Eigen::Vector3d(50, -70, 20)},
                     DualVector{Eigen::Vector3d(2e4, 1e4, -3e4), Eigen::Vector3d(-5e3, 1e3, 4e3)}}};
  std::array<DualVector, 4> samples;
  for (int j = 0; j < 4; ++j) samples[static_cast<std::size_t>(j)] = p.at(tau[static_cast<std::size_t>(j)]);

  // A lone sample holds its own twist.
  const HeldTwist lone = hold_twist(Hold::Cubic, tau.data() + 3, samples.data() + 3, 1);
  EXPECT_EQ(lone.degree, 0);
  EXPECT_TRUE(same_bits(lone.c[0].primal, samples[3].primal) && same_bits(lone.c[0].dual, samples[3].dual));
  // Two or three samples: exactly the linear hold.
  for (const int count : {2, 3}) {
    const double* t = tau.data() + (4 - count);
    const DualVector* w = samples.data() + (4 - count);
    EXPECT_TRUE(same_hold(hold_twist(Hold::Cubic, t, w, count), hold_twist(Hold::Linear, t, w, count))) << count;
  }
  EXPECT_FALSE(same_hold(hold_twist(Hold::Cubic, tau.data(), samples.data(), 4),
                         hold_twist(Hold::Linear, tau.data(), samples.data(), 4)));

  // In the integrator: cubic and linear agree bitwise over the first two intervals, differ on the third.
  for (const Method method : kMethods) {
    for (const GapPolicy policy : {GapPolicy::Reset, GapPolicy::Hold}) {
      SCOPED_TRACE(std::string(to_string(method)) + " gap " + to_string(policy));
      IntegratorConfig cubic_cfg;
      cubic_cfg.method = method;
      cubic_cfg.hold = Hold::Cubic;
      cubic_cfg.gap_policy = policy;
      cubic_cfg.max_gap_ns = 20 * kMs;
      IntegratorConfig linear_cfg = cubic_cfg;
      linear_cfg.hold = Hold::Linear;
      BodyIntegrator cubic(cubic_cfg), linear(linear_cfg);
      auto sample = [&](std::int64_t stamp, std::uint64_t seq) {
        return make_sample(stamp, seq, p.at(static_cast<double>(stamp) * 1e-9), Frame::Body);
      };
      for (int k = 0; k < 3; ++k) {
        const TwistSample s = sample(k * 7 * kMs, k);
        ASSERT_TRUE(push_accepted(cubic, s));
        ASSERT_TRUE(push_accepted(linear, s));
        EXPECT_TRUE(same_state(cubic.state(), linear.state())) << "sample " << k;
      }
      ASSERT_TRUE(push_accepted(cubic, sample(21 * kMs, 3)));
      ASSERT_TRUE(push_accepted(linear, sample(21 * kMs, 3)));
      EXPECT_FALSE(same_bits(cubic.pose().raw(), linear.pose().raw())) << "the cubic never engaged";

      // After a gap the cubic restarts from scratch: from the same state, a linear integrator
      // matches it again for two intervals (a held gap is one exact screw step, then the hold
      // restarts at the new sample exactly as after a reset).
      ASSERT_TRUE(push_accepted(cubic, sample(22 * kMs, 4)));
      const std::int64_t restart = 22 * kMs + cubic_cfg.max_gap_ns + 1;
      ASSERT_TRUE(accepted(cubic.push(sample(restart, 5))));
      linear.restore(cubic.state());
      const int fallback_intervals = 2;
      for (int k = 1; k <= 3; ++k) {
        const TwistSample s = sample(restart + k * 7 * kMs, 5 + k);
        ASSERT_TRUE(push_accepted(cubic, s));
        ASSERT_TRUE(push_accepted(linear, s));
        if (k <= fallback_intervals) {
          EXPECT_TRUE(same_state(cubic.state(), linear.state())) << "interval " << k << " after the gap";
        } else {
          EXPECT_FALSE(same_bits(cubic.pose().raw(), linear.pose().raw())) << "interval " << k << " after the gap";
        }
      }
    }
  }
}

// A twist cubic in time along one fixed screw axis (the twists commute, so the motion is
// exp(Lambda(t) u_hat) with Lambda the integral of the dual rate), sampled at ~100 Hz with jitter;
// cayley-rk4 with 0.1 ms substeps. From the fourth sample on the cubic hold is exact, so the pose
// follows the closed form (carried from the pose at the fourth sample) to the method's accuracy,
// while the linear hold is off by its O(h^2) interpolation error.
TEST(IntegratorHold, CubicTwistIntegratesToMethodAccuracy) {
  const DualVector axis = [] {
    const Eigen::Vector3d u = Eigen::Vector3d(0.2, 0.7, -0.4).normalized();
    return DualVector{u, Eigen::Vector3d(1.0, -0.5, 0.3).cross(u)};
  }();
  // Dual rate lambda(t) = sum r_k t^k; its integral Lambda(t) = sum r_k t^(k+1)/(k+1).
  const std::array<DualNumber, 4> r{DualNumber(0.5, 0.2), DualNumber(2.0, -1.0), DualNumber(-3.0, 0.5),
                                    DualNumber(1.5, 0.8)};
  auto rate = [&](double t) { return r[0] + t * (r[1] + t * (r[2] + t * r[3])); };
  auto integral = [&](double t) {
    return t * (r[0] + t * (DualNumber(0.5) * r[1] + t * (DualNumber(1.0 / 3.0) * r[2] + t * DualNumber(0.25) * r[3])));
  };
  for (const Frame frame : kFrames) {
    double error[2] = {0.0, 0.0};
    for (const Hold hold : {Hold::Cubic, Hold::Linear}) {
      IntegratorConfig cfg;
      cfg.method = Method::CayleyRk4;
      cfg.hold = hold;
      cfg.max_step_s = 1e-4;
      Rng rng(33);
      cfg.initial = random_pose(rng, 2.0);
      BodyIntegrator body(cfg);
      Pose origin;
      double t_origin = 0.0;
      std::int64_t stamp = 0;
      for (int k = 0; k <= 100; ++k) {
        const double t = static_cast<double>(stamp) * 1e-9;
        ASSERT_TRUE(push_accepted(body, make_sample(stamp, k, rate(t) * axis, frame)));
        if (k == 3) {
          origin = body.pose();
          t_origin = t;
        } else if (k > 3) {
          const Pose step = exp((integral(t) - integral(t_origin)) * axis);
          const Pose expected = frame == Frame::Space ? step * origin : origin * step;
          error[hold == Hold::Cubic ? 0 : 1] =
              std::max(error[hold == Hold::Cubic ? 0 : 1], pose_error(body.pose(), expected));
        }
        stamp += 10 * kMs + (k % 3 - 1) * 700'000;  // 9.3, 10 and 10.7 ms
      }
    }
    report(std::string("cubic_twist_max_error.cubic.") + to_string(frame), error[0]);
    report(std::string("cubic_twist_max_error.linear.") + to_string(frame), error[1]);
    EXPECT_LE(error[0], 1e-12) << to_string(frame);
    EXPECT_GE(error[1], 1e-7) << to_string(frame);
  }
}

}  // namespace
}  // namespace dualpose::test
