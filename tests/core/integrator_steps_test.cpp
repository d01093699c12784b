// The pieces a cayley-exact step is built from, against their closed forms: the tan(z)/z series
// on both of its tiers and across the switch to std::tan, the dual power (1+s)^(-n/2), and the
// Cayley coefficients evaluated with it.

#include <cmath>
#include <limits>
#include <vector>

#include "test_support.hpp"

namespace dualpose::test {
namespace {

/// u from 0 up to the series' limit: a log sweep (tiny steps) and a uniform one (large steps),
/// plus both sides of each tier boundary.
std::vector<double> series_arguments() {
  std::vector<double> u{0.0, detail::kTanShortSeriesMaxU, std::nextafter(detail::kTanShortSeriesMaxU, 0.0),
                        detail::kTanSeriesMaxU, std::nextafter(detail::kTanSeriesMaxU, 0.0)};
  for (int k = 0; k <= 400; ++k) u.push_back(std::pow(10.0, -20.0 + 18.2 * k / 400.0) * detail::kTanSeriesMaxU);
  Rng rng(7);
  for (int k = 0; k < kRandomCases; ++k) u.push_back(uniform(rng, 0.0, detail::kTanSeriesMaxU));
  return u;
}

TEST(TanSeries, MatchesTanOverZToAnUlpOnBothTiers) {
  for (double u : series_arguments()) {
    const double z = std::sqrt(u);
    const double expected = z == 0.0 ? 1.0 : std::tan(z) / z;
    const detail::TanOverZ t = detail::tan_over_z_series(u);
    // tan and the division round twice, the series' sum once or twice: 3 ulp of T ~ 1 covers both.
    EXPECT_LE(std::abs(t.value - expected), 3.0 * std::numeric_limits<double>::epsilon() * expected)
        << "u = " << fmt(u);
  }
}

TEST(TanSeries, DerivativeMatchesClosedForm) {
  for (double u : series_arguments()) {
    const double z = std::sqrt(u);
    const detail::TanOverZ t = detail::tan_over_z_series(u);
    if (z < 1e-2) {
      // The closed form cancels here; the Taylor polynomial 1/3 + 4u/15 + 51u^2/315 is exact to
      // O(u^3) ~ 1e-13 relative at z = 1e-2.
      EXPECT_TRUE(near(t.derivative, 1.0 / 3.0 + 4.0 / 15.0 * u + 51.0 / 315.0 * u * u, Tol{1e-12, 0.0}, 1.0 / 3.0))
          << "u = " << fmt(u);
      continue;
    }
    const double sec2 = 1.0 + std::tan(z) * std::tan(z);
    const double expected = (z * sec2 - std::tan(z)) / (2.0 * z * z * z);  // d/du tan(z)/z, u = z^2
    EXPECT_TRUE(near(t.derivative, expected, Tol{1e-11, 0.0}, expected)) << "u = " << fmt(u);
  }
}

TEST(ExactChartStep, ContinuousWhereTheSeriesHandsOverToTan) {
  Rng rng(11);
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder& order = cayley_order(n);
    for (int trial = 0; trial < 200; ++trial) {
      const DualVector w{random_unit_vector(rng), random_vector(rng, 3.0)};
      // h |w| = 2n z with z^2 at the hand-over, so one step lands on each side of it.
      const double h_switch = 2.0 * n * std::sqrt(detail::kTanSeriesMaxU) / w.primal.norm();
      const DualVector below = exact_chart_step(w, h_switch * (1.0 - 1e-12), order);
      const DualVector above = exact_chart_step(w, h_switch * (1.0 + 1e-12), order);
      // dv is smooth in h: the two sides differ by ~1e-12 relative (the step), never by a jump.
      EXPECT_TRUE(near(below, above, Tol{1e-11, 1e-14})) << "n = " << n;
      // And cay_n of either is exp(h w) (Condurache eq. 2, 4).
      EXPECT_TRUE(same_pose(cayley(above, order), exp((h_switch * (1.0 + 1e-12)) * w))) << "n = " << n;
    }
  }
}

TEST(DualPower, InverseHalfPowerMatchesStdPow) {
  Rng rng(5);
  for (int n = 0; n <= CayleyOrder::kMaxOrder; ++n) {
    for (int trial = 0; trial < 1000; ++trial) {
      const DualNumber x{std::exp(uniform(rng, -5.0, 5.0)), uniform(rng, -3.0, 3.0)};
      const double value = std::pow(x.re, -0.5 * n);
      const DualNumber expected{value, -0.5 * n * value / x.re * x.du};  // d/dx x^(-n/2)
      EXPECT_TRUE(near(inverse_half_power(x, n), expected, Tol{1e-14, 0.0}, std::max(value, std::abs(expected.du))))
          << "n = " << n << " x = " << fmt(x);
    }
  }
}

TEST(DualPower, IntegerPowerByRepeatedSquaring) {
  for (int k = 0; k <= 40; ++k) {
    EXPECT_EQ(integer_power(2.0, k), std::ldexp(1.0, k));
    EXPECT_TRUE(near(integer_power(1.1, k), std::pow(1.1, k), Tol{1e-15, 0.0}));
    const DualNumber p = pow(DualNumber{1.1, 1.0}, k);
    EXPECT_TRUE(
        near(p, DualNumber{std::pow(1.1, k), k * std::pow(1.1, k - 1)}, Tol{1e-14, 0.0}, std::pow(1.1, k) * (k + 1)));
  }
}

}  // namespace
}  // namespace dualpose::test
