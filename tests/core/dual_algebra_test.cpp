/// Dual numbers, dual vectors and dual tensors (docs/math.md §Dual algebra; Angeles eq. 1.2-1.15):
/// the arithmetic against its definition, the analytic functions against central finite differences
/// of the real function (eq. 1.3), the tensor inverse and determinant against independent
/// evaluations.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <string>

#include "test_support.hpp"

namespace dualpose::test {
namespace {

// ---- dual numbers ----------------------------------------------------------------------------

TEST(DualNumber, ArithmeticFollowsEq1_2) {
  Rng rng(1001);
  for (int i = 0; i < 1000; ++i) {
    const double a = uniform(rng, -3, 3), a0 = uniform(rng, -3, 3);
    double b = uniform(rng, -3, 3);
    if (std::abs(b) < 0.1) b = 0.5;
    const double b0 = uniform(rng, -3, 3);
    const DualNumber x{a, a0}, y{b, b0};
    EXPECT_EQ((x + y).re, a + b);
    EXPECT_EQ((x + y).du, a0 + b0);
    EXPECT_EQ((x - y).re, a - b);
    EXPECT_EQ((x - y).du, a0 - b0);
    EXPECT_TRUE(near(x * y, DualNumber{a * b, a * b0 + a0 * b}, {1e-15, 1e-15}));               // eq. 1.2c
    EXPECT_TRUE(near(x / y, DualNumber{a / b, -(a * b0 - a0 * b) / (b * b)}, {1e-13, 1e-13}));  // eq. 1.2d
    EXPECT_TRUE(near((x / y) * y, x, {1e-13, 1e-13}));
    EXPECT_EQ((-x).re, -a);
    EXPECT_EQ((-x).du, -a0);
  }
  // eps^2 = 0, and a real number is a dual number with zero dual part.
  const DualNumber eps{0.0, 1.0};
  EXPECT_EQ((eps * eps).re, 0.0);
  EXPECT_EQ((eps * eps).du, 0.0);
  const DualNumber real = 2.5;
  EXPECT_EQ(real.re, 2.5);
  EXPECT_EQ(real.du, 0.0);
}

struct AnalyticCase {
  std::string name;
  std::function<DualNumber(DualNumber)> dual_f;
  std::function<double(double)> real_f;
  double lo, hi;  // primal range where f is analytic
};

TEST(DualNumber, AnalyticFunctionsMatchFiniteDifferences) {
  const std::array<AnalyticCase, 8> cases{{
      {"sin", [](DualNumber x) { return sin(x); }, [](double x) { return std::sin(x); }, -4, 4},
      {"cos", [](DualNumber x) { return cos(x); }, [](double x) { return std::cos(x); }, -4, 4},
      {"tan", [](DualNumber x) { return tan(x); }, [](double x) { return std::tan(x); }, -1.4, 1.4},
      {"sqrt", [](DualNumber x) { return sqrt(x); }, [](double x) { return std::sqrt(x); }, 0.05, 9},
      {"atan", [](DualNumber x) { return atan(x); }, [](double x) { return std::atan(x); }, -5, 5},
      {"pow5", [](DualNumber x) { return pow(x, 5); }, [](double x) { return std::pow(x, 5); }, -2, 2},
      {"pow2.5", [](DualNumber x) { return pow(x, 2.5); }, [](double x) { return std::pow(x, 2.5); }, 0.1, 3},
      {"atan2(x,1.3)", [](DualNumber x) { return atan2(x, DualNumber(1.3, 0.0)); },
       [](double x) { return std::atan2(x, 1.3); }, -3, 3},
  }};
  Rng rng(1002);
  for (const auto& c : cases) {
    for (int i = 0; i < 200; ++i) {
      const double a = uniform(rng, c.lo, c.hi), a0 = uniform(rng, -2, 2);
      const DualNumber y = c.dual_f({a, a0});
      EXPECT_TRUE(near(y.re, c.real_f(a), {1e-15, 0.0})) << c.name << " at " << a;
      const double h = 1e-4 * std::max(1.0, std::abs(a));
      const double fd = a0 * derivative4([&](double t) { return c.real_f(a + t); }, h);
      EXPECT_TRUE(near(y.du, fd, {1e-8, 1e-9})) << c.name << " at " << a << " + eps " << a0;
    }
  }
}

TEST(DualNumber, Atan2IsTheDualAngleOfAPoint) {
  // atan2(r sin(t_hat), r cos(t_hat)) = t_hat for a dual angle t_hat and r > 0.
  Rng rng(1003);
  for (int i = 0; i < 500; ++i) {
    const DualNumber t{uniform(rng, -3.1, 3.1), uniform(rng, -2, 2)};
    const double r = uniform(rng, 0.1, 5);
    const DualNumber got = atan2(DualNumber(r) * sin(t), DualNumber(r) * cos(t));
    EXPECT_TRUE(near(got, t, {1e-13, 1e-13}));
  }
}

TEST(DualNumber, TrigonometricIdentitiesHoldForDualAngles) {
  // Angeles eq. 1.6 and "all identities for ordinary trigonometry hold for dual angles".
  Rng rng(1004);
  for (int i = 0; i < 500; ++i) {
    const DualNumber t{uniform(rng, -1.5, 1.5), uniform(rng, -3, 3)};
    const DualNumber u{uniform(rng, -1.5, 1.5), uniform(rng, -3, 3)};
    EXPECT_TRUE(near(sin(t) * sin(t) + cos(t) * cos(t), DualNumber{1.0, 0.0}, {1e-14, 1e-14}));
    EXPECT_TRUE(near(tan(t), sin(t) / cos(t), {1e-12, 1e-12}));
    EXPECT_TRUE(near(sin(t + u), sin(t) * cos(u) + cos(t) * sin(u), {1e-13, 1e-13}));
    EXPECT_TRUE(near(cos(t), DualNumber{std::cos(t.re), -t.du * std::sin(t.re)}, {1e-15, 1e-15}));
    EXPECT_TRUE(near(atan(tan(t)), t, {1e-13, 1e-13}));
    const DualNumber x{uniform(rng, 0.1, 4), uniform(rng, -3, 3)};
    EXPECT_TRUE(near(sqrt(x) * sqrt(x), x, {1e-14, 1e-14}));  // eq. 1.7
    EXPECT_TRUE(near(pow(x, 3), x * x * x, {1e-14, 1e-14}));
    EXPECT_TRUE(near(pow(x, 0), DualNumber{1.0, 0.0}, {0, 0}));
  }
  EXPECT_TRUE(isfinite(DualNumber{1.0, 2.0}));
  EXPECT_FALSE(isfinite(DualNumber{1.0, std::nan("")}));
  EXPECT_FALSE(isfinite(DualNumber{HUGE_VAL, 0.0}));
}

// ---- dual vectors ----------------------------------------------------------------------------

/// A dual vector as three dual numbers, for evaluating the definitions component by component.
std::array<DualNumber, 3> components(const DualVector& v) {
  return {DualNumber{v.primal.x(), v.dual.x()}, DualNumber{v.primal.y(), v.dual.y()},
          DualNumber{v.primal.z(), v.dual.z()}};
}
DualVector from_components(const std::array<DualNumber, 3>& c) {
  return {{c[0].re, c[1].re, c[2].re}, {c[0].du, c[1].du, c[2].du}};
}

TEST(DualVector, ProductsFollowEq1_9) {
  Rng rng(1010);
  for (int i = 0; i < 1000; ++i) {
    const DualVector a = random_dual_vector(rng, 2, 3), b = random_dual_vector(rng, 2, 3);
    const DualNumber c{uniform(rng, -2, 2), uniform(rng, -2, 2)};
    const auto x = components(a), y = components(b);
    // eq. 1.9b, 1.9c, 1.9d evaluated in dual-number arithmetic, component by component.
    EXPECT_TRUE(near(c * a, from_components({c * x[0], c * x[1], c * x[2]}), {1e-15, 1e-15}));
    EXPECT_TRUE(near(dot(a, b), x[0] * y[0] + x[1] * y[1] + x[2] * y[2], {1e-14, 1e-14}));
    EXPECT_TRUE(near(cross(a, b),
                     from_components({x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]}),
                     {1e-14, 1e-14}));
    // eq. 1.9e: |a|^2 = |a|^2 + eps 2 a.a0
    EXPECT_TRUE(near(dot(a, a), DualNumber{a.primal.squaredNorm(), 2.0 * a.primal.dot(a.dual)}, {1e-14, 1e-14}));
    // a x b is orthogonal to a and b (dual part included); Lagrange's identity.
    EXPECT_TRUE(near(dot(a, cross(a, b)), DualNumber{0.0, 0.0}, {1e-13, 1e-13}));
    EXPECT_TRUE(near(dot(cross(a, b), cross(a, b)), dot(a, a) * dot(b, b) - dot(a, b) * dot(a, b), {1e-12, 1e-12}));
    EXPECT_TRUE(near(a + b - b, a, {1e-15, 1e-15}));
    EXPECT_TRUE(near(-a + a, DualVector::zero(), {0, 0}));
    EXPECT_TRUE(near(2.0 * a, a + a, {0, 0}));
  }
}

TEST(DualVector, PlueckerLinesLemma1_2_1) {
  // Two lines through a common point at right angles: e.f = 0 (eq. 1.10 and Lemma 1.2.1 iv);
  // a line crossed with itself is zero (iii); parallel lines have a pure dual cross product (i).
  Rng rng(1011);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p = random_vector(rng, 3), e = random_unit_vector(rng);
    const Eigen::Vector3d f = e.cross(random_unit_vector(rng)).normalized();
    const DualVector le{e, p.cross(e)}, lf{f, p.cross(f)};
    EXPECT_TRUE(near(dot(le, lf), DualNumber{0.0, 0.0}, {1e-13, 1e-13}));
    EXPECT_TRUE(near(cross(le, le), DualVector::zero(), {0, 1e-14}));
    const Eigen::Vector3d q = p + 0.5 * f + 3.0 * e;  // a parallel line at distance 0.5
    const DualVector parallel{e, q.cross(e)};
    EXPECT_LT(cross(le, parallel).primal.norm(), 1e-15);
    EXPECT_TRUE(near(cross(le, parallel).dual.norm(), 0.5, {1e-13, 1e-13}));
  }
}

// ---- dual tensors ----------------------------------------------------------------------------

DualTensor random_dual_tensor(Rng& rng, double scale = 1.0) {
  DualTensor t;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      t.primal(r, c) = uniform(rng, -scale, scale);
      t.dual(r, c) = uniform(rng, -scale, scale);
    }
  return t;
}
DualNumber entry(const DualTensor& t, int r, int c) { return {t.primal(r, c), t.dual(r, c)}; }

/// det by the Leibniz formula in dual arithmetic: an independent evaluation of eq. 1.14-1.15.
DualNumber leibniz_det(const DualTensor& a) {
  const auto e = [&](int r, int c) { return entry(a, r, c); };
  return e(0, 0) * (e(1, 1) * e(2, 2) - e(1, 2) * e(2, 1)) - e(0, 1) * (e(1, 0) * e(2, 2) - e(1, 2) * e(2, 0)) +
         e(0, 2) * (e(1, 0) * e(2, 1) - e(1, 1) * e(2, 0));
}

TEST(DualTensor, ProductMatchesEq1_12EntryByEntry) {
  Rng rng(1020);
  for (int i = 0; i < 500; ++i) {
    const DualTensor a = random_dual_tensor(rng, 2), b = random_dual_tensor(rng, 2);
    const DualTensor ab = a * b;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        DualNumber sum = 0.0;
        for (int k = 0; k < 3; ++k) sum += entry(a, r, k) * entry(b, k, c);
        EXPECT_TRUE(near(entry(ab, r, c), sum, {1e-14, 1e-14}));
      }
    const DualVector v = random_dual_vector(rng, 2, 2);
    const auto x = components(v);
    std::array<DualNumber, 3> av{};
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) av[r] += entry(a, r, k) * x[k];
    EXPECT_TRUE(near(a * v, from_components(av), {1e-14, 1e-14}));
    EXPECT_TRUE(near((a * b) * v, a * (b * v), {1e-13, 1e-13}));
    EXPECT_TRUE(near((a * b).transpose(), b.transpose() * a.transpose(), {1e-14, 1e-14}));
    const DualNumber c{uniform(rng, -2, 2), uniform(rng, -2, 2)};
    EXPECT_TRUE(near((c * a) * v, c * (a * v), {1e-13, 1e-13}));
    EXPECT_TRUE(near(a + b - b, a, {1e-15, 1e-15}));
  }
}

TEST(DualTensor, InverseFollowsEq1_13) {
  Rng rng(1021);
  int tested = 0;
  for (int i = 0; i < 1000; ++i) {
    const DualTensor a = random_dual_tensor(rng, 2);
    if (std::abs(a.primal.determinant()) < 0.2) continue;  // well conditioned only
    ++tested;
    const DualTensor inv = a.inverse();
    EXPECT_TRUE(near(a * inv, DualTensor::identity(), {1e-12, 1e-11}));
    EXPECT_TRUE(near(inv * a, DualTensor::identity(), {1e-12, 1e-11}));
    // The dual part is the derivative of the inverse along the dual part: d/dt (A + t A0)^-1.
    const Eigen::Matrix3d fd =
        derivative4([&](double t) -> Eigen::Matrix3d { return (a.primal + t * a.dual).inverse(); }, 1e-4);
    EXPECT_TRUE(near(inv.dual, fd, {1e-7, 1e-8}));
  }
  EXPECT_GT(tested, 100);
}

TEST(DualTensor, DeterminantFollowsEq1_15) {
  Rng rng(1022);
  for (int i = 0; i < 1000; ++i) {
    const DualTensor a = random_dual_tensor(rng, 2), b = random_dual_tensor(rng, 2);
    const DualNumber det = a.determinant();
    EXPECT_TRUE(near(det, leibniz_det(a), {1e-12, 1e-12}));
    EXPECT_TRUE(near((a * b).determinant(), det * b.determinant(), {1e-11, 1e-11}));
    // eq. 1.15 as printed, where det A != 0: det(A) [1 + eps tr(A0 A^-1)].
    if (std::abs(a.primal.determinant()) > 0.2) {
      const double d = a.primal.determinant();
      EXPECT_TRUE(near(det, DualNumber{d, d * (a.dual * a.primal.inverse()).trace()}, {1e-11, 1e-11}));
    }
  }
  // A singular primal part: eq. 1.15 has no A^-1, the adjugate form still gives the derivative.
  DualTensor singular = random_dual_tensor(rng, 1);
  singular.primal.col(2) = singular.primal.col(0) + 2.0 * singular.primal.col(1);
  const double fd = derivative4([&](double t) { return (singular.primal + t * singular.dual).determinant(); }, 1e-3);
  EXPECT_TRUE(near(singular.determinant(), DualNumber{0.0, fd}, {1e-9, 1e-12}));
  // Rank one: the derivative of det vanishes too (every 2x2 minor is zero).
  DualTensor rank_one = random_dual_tensor(rng, 1);
  rank_one.primal = Eigen::Vector3d(1, 2, 3) * Eigen::RowVector3d(-1, 0.5, 2);
  EXPECT_TRUE(near(rank_one.determinant(), DualNumber{0.0, 0.0}, {0, 1e-14}));
}

TEST(DualTensor, SkewOuterTraceVector) {
  Rng rng(1023);
  for (int i = 0; i < 500; ++i) {
    const DualVector u = random_dual_vector(rng, 2, 2), w = random_dual_vector(rng, 2, 2),
                     x = random_dual_vector(rng, 2, 2);
    EXPECT_TRUE(near(DualTensor::skew(u) * w, cross(u, w), {1e-14, 1e-14}));  // eq. 1.25
    EXPECT_TRUE(near(DualTensor::outer(u, w) * x, dot(w, x) * u, {1e-13, 1e-13}));
    EXPECT_TRUE(near(DualTensor::skew(u).vector(), u, {0, 0}));  // vect(skew(a)) = a
    EXPECT_TRUE(near(DualTensor::skew(u).trace(), DualNumber{0.0, 0.0}, {0, 0}));
    EXPECT_TRUE(near(DualTensor::outer(u, w).trace(), dot(u, w), {1e-14, 1e-14}));
    EXPECT_TRUE(near(DualTensor::skew(u).transpose(), DualTensor::skew(-u), {0, 0}));
    const DualNumber a{uniform(rng, -2, 2), uniform(rng, -2, 2)}, b{uniform(rng, -2, 2), uniform(rng, -2, 2)},
        c{uniform(rng, -2, 2), uniform(rng, -2, 2)};
    // a I + b skew(u) + c u (x) u applied to x, term by term.
    EXPECT_TRUE(
        near(isotropic_skew_outer(a, b, c, u) * x, a * x + b * cross(u, x) + (c * dot(u, x)) * u, {1e-13, 1e-13}));
    EXPECT_TRUE(near(DualTensor::scalar(a) * x, a * x, {1e-15, 1e-15}));
  }
  EXPECT_TRUE(near(skew(Eigen::Vector3d(1, 2, 3)) * Eigen::Vector3d(-4, 5, 0.5),
                   Eigen::Vector3d(1, 2, 3).cross(Eigen::Vector3d(-4, 5, 0.5)), {0, 0}));
  Eigen::Matrix3d m;
  m << 1, 2, 3, 4, 5, 6, 7, 8, 10;
  EXPECT_TRUE(near(vect(m), Eigen::Vector3d(0.5 * (8 - 6), 0.5 * (3 - 7), 0.5 * (4 - 2)), {0, 0}));  // eq. 1.26
  EXPECT_TRUE(DualTensor::identity().allFinite());
  DualTensor bad = DualTensor::zero();
  bad.dual(1, 2) = std::nan("");
  EXPECT_FALSE(bad.allFinite());
}

TEST(DualTensor, OrthogonalDualTensorIsUnimodularAndInvertedByTranspose) {
  Rng rng(1024);
  for (int i = 0; i < 500; ++i) {
    const Pose pose = random_pose(rng, 5.0);
    const DualTensor rh = pose.dual_tensor();
    EXPECT_TRUE(near(rh.determinant(), DualNumber{1.0, 0.0}, {1e-13, 1e-13}));
    EXPECT_TRUE(near(rh.inverse(), rh.transpose(), {1e-13, 1e-12}, 5.0));
    EXPECT_TRUE(near(rh.transpose() * rh, DualTensor::identity(), {1e-13, 1e-12}, 5.0));
  }
}

}  // namespace
}  // namespace dualpose::test
