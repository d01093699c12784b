/// The tensors S and T of the kinematic equations (docs/math.md §Tangent; Condurache eq. 8-12): S*T
/// = I, their values at v = 0 and for pure dual v, an independent long-double evaluation of eq. 10,
/// the kinematic equations against finite differences of exact screw motions in the space and body
/// frames, and the n = 2 closed form with the corrected eq. 12 (the printed one shown wrong).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <optional>

#include "test_support.hpp"

namespace dualpose::test {
namespace {

/// a I + b skew(v) + c v (x) v assembled entry by entry from dual coefficients (no core helper).
DualTensor assemble(LDual a, double b, LDual c, const DualVector& v) {
  const Eigen::Matrix3d vv = v.primal * v.primal.transpose();
  const Eigen::Matrix3d vv_dual = v.primal * v.dual.transpose() + v.dual * v.primal.transpose();
  DualTensor t;
  t.primal =
      static_cast<double>(a.re) * Eigen::Matrix3d::Identity() + b * skew(v.primal) + static_cast<double>(c.re) * vv;
  t.dual = static_cast<double>(a.du) * Eigen::Matrix3d::Identity() + b * skew(v.dual) +
           static_cast<double>(c.re) * vv_dual + static_cast<double>(c.du) * vv;
  return t;
}

/// Polynomial in LDual from the binomial sums of the corrected eq. 6-7, evaluated term by term.
LDual binomial_sum(int n, LDual s, int offset) {
  LDual sum{0, 0}, power{1, 0};
  long double binom = 1;  // C(n, j)
  std::vector<long double> c(n + 1);
  for (int j = 0; j <= n; ++j) {
    c[j] = binom;
    binom = binom * (n - j) / (j + 1);
  }
  for (int k = 0; 2 * k + offset <= n; ++k) {
    const long double coeff = (k % 2 ? -1.0L : 1.0L) * c[2 * k + offset];
    sum = {sum.re + coeff * power.re, sum.du + coeff * power.du};
    power = power * s;
  }
  return sum;
}

/// Eq. 10 exactly as printed (with the divisions by |v|^2), in long double: valid where s != 0.
std::pair<DualTensor, DualTensor> eq10_long_double(const DualVector& v, int n) {
  const LDual s{static_cast<long double>(v.primal.squaredNorm()), 2.0L * v.primal.dot(v.dual)};
  const LDual p = binomial_sum(n, s, 0), q = binomial_sum(n, s, 1);
  const LDual one_s{1 + s.re, s.du};
  LDual pw{1, 0}, pw1{1, 0};
  for (int j = 0; j < n; ++j) pw = pw * one_s;
  for (int j = 0; j < n - 1; ++j) pw1 = pw1 * one_s;
  const LDual two{2, 0}, nn{static_cast<long double>(n), 0};
  const LDual s_num{one_s.re * q.re - n * p.re, (one_s * q).du - n * p.du};
  const DualTensor S = assemble(p / (two * q), -0.5, s_num / (two * nn * s * q), v);
  const LDual t_num{n * pw1.re - (q * p).re, n * pw1.du - (q * p).du};
  const LDual q2 = q * q;
  const DualTensor T = [&] {
    DualTensor t = assemble(two * q * p / pw, 0.0, two * t_num / (s * pw), v);
    const LDual b = two * q2 / pw;  // the skew coefficient is dual here: add it by hand
    t.primal += static_cast<double>(b.re) * skew(v.primal);
    t.dual += static_cast<double>(b.re) * skew(v.dual) + static_cast<double>(b.du) * skew(v.primal);
    return t;
  }();
  return {S, T};
}

/// The condition number of evaluating q_n at s: sum |q_k| s^k / |q_n(s)| (S ~ 1/q_n, so this is
/// how much rounding in S is amplified next to the chart singularity q_n(s) = 0).
double q_condition(int n, double s) {
  double q_abs = 0.0, q = 0.0, binom = 1.0, power = 1.0, sign = 1.0;
  for (int j = 0; j <= n; ++j) {
    if (j % 2 == 1) {
      q_abs += binom * power;
      q += sign * binom * power;
      sign = -sign;
      power *= s;
    }
    binom = binom * (n - j) / (j + 1);
  }
  return std::max(1.0, q_abs / std::abs(q));
}

TEST(Tangent, STIsTheIdentityForRandomVectors) {
  Rng rng(4001);
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    for (int i = 0; i < kRandomCases; ++i) {
      const DualVector v{uniform(rng, 0.0, 3.0) * random_unit_vector(rng), random_vector(rng, 3.0)};
      if (q_condition(n, v.primal.squaredNorm()) > 100.0) continue;  // next to q_n(s) = 0 (see the next test)
      const auto S = tangent_s(v, order);
      if (!S) {
        ADD_FAILURE() << "S undefined at " << fmt(v) << " n=" << n << " q=" << fmt(order.q(dot(v, v)));
        continue;
      }
      const DualTensor T = tangent_t(v, order);
      // Conditioning: S is large next to q_n(s) = 0; scale the tolerance by |S||T| (1 + |v_dual|).
      const double cond = std::max(1.0, S->primal.norm() * T.primal.norm() * (1.0 + v.dual.norm()));
      ASSERT_TRUE(near(*S * T, DualTensor::identity(), {1e-13 * cond, 1e-13 * cond}, 1.0))
          << "n=" << n << " v=" << fmt(v);
      ASSERT_TRUE(near(T * *S, DualTensor::identity(), {1e-13 * cond, 1e-13 * cond}, 1.0))
          << "n=" << n << " v=" << fmt(v);
    }
  }
}

TEST(Tangent, STIsTheIdentityOnEveryBranchOfRandomPoses) {
  Rng rng(4002);
  const PoseSampler sampler{0.01, kPi - 0.01, 10.0};
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    for (int i = 0; i < kRandomCases / n; ++i) {
      const Pose pose = sampler(rng);
      for (int k = 0; k < n; ++k) {
        const auto v = rodrigues(pose, order, k).vector;
        ASSERT_TRUE(v.has_value());
        const auto S = tangent_s(*v, order);
        ASSERT_TRUE(S.has_value()) << "n=" << n << " k=" << k;
        const DualTensor T = tangent_t(*v, order);
        const double cond = std::max(1.0, S->primal.norm() * T.primal.norm() * (1.0 + v->dual.norm()));
        ASSERT_TRUE(near(*S * T, DualTensor::identity(), {1e-13 * cond, 1e-13 * cond}, 1.0)) << "n=" << n << " k=" << k;
      }
    }
  }
}

TEST(Tangent, AgreesWithEq10EvaluatedAsPrintedInLongDouble) {
  Rng rng(4003);
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    for (int i = 0; i < kRandomCases / 5; ++i) {
      const DualVector v{uniform(rng, 0.3, 3.0) * random_unit_vector(rng), random_vector(rng, 3.0)};
      const auto [S_ref, T_ref] = eq10_long_double(v, n);
      const auto S = tangent_s(v, order);
      ASSERT_TRUE(S.has_value());
      const double kappa = q_condition(n, v.primal.squaredNorm());
      const double scale = std::max(1.0, S_ref.primal.norm());
      ASSERT_TRUE(near(*S, S_ref, {1e-13 * kappa, 1e-13 * kappa}, scale))
          << "n=" << n << " v=" << fmt(v) << " kappa=" << kappa;
      ASSERT_TRUE(near(tangent_t(v, order), T_ref, {1e-12, 1e-12}, std::max(1.0, T_ref.primal.norm())))
          << "n=" << n << " v=" << fmt(v);
    }
  }
}

TEST(Tangent, AtZeroAndForPureDualVectors) {
  Rng rng(4004);
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    // v = 0: S = I/(2n), T = 2n I.
    const auto S0 = tangent_s(DualVector::zero(), order);
    ASSERT_TRUE(S0.has_value());
    EXPECT_TRUE(near(*S0, DualTensor::scalar(1.0 / (2.0 * n)), {0, 1e-16}));
    EXPECT_TRUE(near(tangent_t(DualVector::zero(), order), DualTensor::scalar(2.0 * n), {0, 1e-15}));
    // Pure dual v = eps d: s = 0 exactly, S = I/(2n) - 1/2 eps skew(d), T = 2n I + 2 n^2 eps skew(d).
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d d = random_vector(rng, 1e3);
      const DualVector v{Eigen::Vector3d::Zero(), d};
      const auto S = tangent_s(v, order);
      ASSERT_TRUE(S.has_value());
      EXPECT_TRUE(near(*S, DualTensor{Eigen::Matrix3d::Identity() / (2.0 * n), -0.5 * skew(d)}, {1e-15, 1e-15}));
      const DualTensor T = tangent_t(v, order);
      EXPECT_TRUE(near(T, DualTensor{2.0 * n * Eigen::Matrix3d::Identity(), 2.0 * n * n * skew(d)}, {1e-15, 1e-15}));
      EXPECT_TRUE(near(*S * T, DualTensor::identity(), {1e-15, 1e-12}));
    }
    // Smooth through v -> 0: tiny v is within O(|v|) of the limit, never NaN.
    for (double r : {1e-300, 1e-150, 1e-12, 1e-8}) {
      const DualVector v{r * random_unit_vector(rng), random_vector(rng, 1.0)};
      const auto S = tangent_s(v, order);
      ASSERT_TRUE(S.has_value());
      ASSERT_TRUE(S->allFinite());
      EXPECT_TRUE(near(S->primal, (Eigen::Matrix3d::Identity() / (2.0 * n)).eval(), {0, 4 * r}));
      EXPECT_TRUE(near(S->dual, (-0.5 * skew(v.dual)).eval(), {0, 10 * r}));
      const DualTensor T = tangent_t(v, order);
      ASSERT_TRUE(T.allFinite());
      EXPECT_TRUE(near(T.primal, (2.0 * n * Eigen::Matrix3d::Identity()).eval(), {0, 10 * n * n * r}));
    }
  }
}

TEST(Tangent, SIsUndefinedOnlyWhereQnVanishes) {
  // q_3(s) = 3 - s: zero at v = (1,1,1); q_4(s) = 4 - 4 s: zero at |v| = 1 (a full turn of the chart).
  const DualVector v3{Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(0.2, -0.1, 0.3)};
  const DualVector v4{Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 2, 3)};
  EXPECT_FALSE(tangent_s(v3, CayleyOrder(3)).has_value());
  EXPECT_FALSE(tangent_s(v4, CayleyOrder(4)).has_value());
  EXPECT_TRUE(tangent_t(v3, CayleyOrder(3)).allFinite());
  EXPECT_TRUE(tangent_t(v4, CayleyOrder(4)).allFinite());
  // The same vectors are regular points for the other orders.
  // (q_6(3) = 6 - 60 + 54 = 0 as well: tan^2(pi/3) = 3 and sin(6 pi/3) = 0.)
  EXPECT_FALSE(tangent_s(v3, CayleyOrder(6)).has_value());
  for (int n : {1, 2, 4, 5, 7}) {
    EXPECT_TRUE(tangent_s(v3, CayleyOrder(n)).has_value()) << n;
  }
  for (int n : {1, 2, 3}) {
    EXPECT_TRUE(tangent_s(v4, CayleyOrder(n)).has_value()) << n;
  }
}

// ---- closed forms for n = 1 and n = 2 (eq. 11, 12) --------------------------------------------

DualTensor closed_form_s2(const DualVector& v, double identity_divisor) {
  const DualNumber s = dot(v, v);
  const DualNumber a = (DualNumber(1.0) - s) / DualNumber(identity_divisor);
  return DualTensor::scalar(a) + DualNumber(-0.5) * DualTensor::skew(v) + DualNumber(0.5) * DualTensor::outer(v, v);
}

TEST(Tangent, Eq11ForOrderOne) {
  Rng rng(4010);
  const CayleyOrder one(1);
  for (int i = 0; i < 2000; ++i) {
    const DualVector v = random_dual_vector(rng, 3.0, 3.0);
    const DualNumber s = dot(v, v);
    const DualTensor S =
        DualTensor::scalar(0.5) + DualNumber(-0.5) * DualTensor::skew(v) + DualNumber(0.5) * DualTensor::outer(v, v);
    const DualTensor T = (DualNumber(2.0) / (DualNumber(1.0) + s)) * (DualTensor::identity() + DualTensor::skew(v));
    ASSERT_TRUE(near(*tangent_s(v, one), S, {1e-14, 1e-14}, 1.0));
    ASSERT_TRUE(near(tangent_t(v, one), T, {1e-14, 1e-14}, 1.0));
  }
}

TEST(Tangent, Eq12ForOrderTwoWithTheCorrectedIdentityCoefficient) {
  Rng rng(4011);
  const CayleyOrder two(2);
  double printed_worst = 0.0;
  for (int i = 0; i < kRandomCases / 5; ++i) {
    const DualVector v{uniform(rng, 0.1, 2.0) * random_unit_vector(rng), random_vector(rng, 2.0)};
    const DualNumber s = dot(v, v);
    const DualTensor S = *tangent_s(v, two);
    // S = (1 - s)/4 I - 1/2 V + 1/2 v (x) v  (corrected; docs/math.md §Errata, Condurache eq. 12)
    ASSERT_TRUE(near(S, closed_form_s2(v, 4.0), {1e-14, 1e-14}, 1.0)) << fmt(v);
    // T = 4/(1+s)^2 [(1 - s) I + 2 V + 2 v (x) v]  (as printed, correct)
    const DualTensor T = (DualNumber(4.0) / ((DualNumber(1.0) + s) * (DualNumber(1.0) + s))) *
                         (DualTensor::scalar(DualNumber(1.0) - s) + DualNumber(2.0) * DualTensor::skew(v) +
                          DualNumber(2.0) * DualTensor::outer(v, v));
    ASSERT_TRUE(near(tangent_t(v, two), T, {1e-13, 1e-13}, 1.0)) << fmt(v);
    // The printed S (identity coefficient (1 - s)/2) is not the inverse of T.
    const DualTensor printed = closed_form_s2(v, 2.0);
    const double residual = (printed * T - DualTensor::identity()).primal.cwiseAbs().maxCoeff();
    printed_worst = std::max(printed_worst, residual);
    if (std::abs(1.0 - s.re) > 0.05) {
      ASSERT_GT(residual, 1e-2) << "the printed eq. 12 unexpectedly inverts T at " << fmt(v);
    }
  }
  EXPECT_GT(printed_worst, 0.5);
}

// ---- the kinematic equations vs finite differences of exact screw motions (eq. 8) ---------------

struct KinematicsCase {
  double worst_space = 0.0, worst_body = 0.0;
  long checked = 0;
};

/// 6-vector max-norm relative error of a dual vector against an expected one.
double relative_error(const DualVector& got, const DualVector& expected) {
  Eigen::Matrix<double, 6, 1> g, e;
  g << got.primal, got.dual;
  e << expected.primal, expected.dual;
  return (g - e).cwiseAbs().maxCoeff() / std::max(e.cwiseAbs().maxCoeff(), 1e-300);
}

TEST(Tangent, KinematicEquationsMatchFiniteDifferencesOfScrewMotions) {
  Rng rng(4020);
  // Away from the chart singularities: a turn of 0.2 rad from both ends keeps every branch's v
  // moderate, and the motion never crosses alpha = pi within the stencil.
  const PoseSampler sampler{0.2, kPi - 0.2, 2.0};
  const double h = 1e-3;
  KinematicsCase stats;
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    for (int i = 0; i < kRandomCases; ++i) {
      const Pose rh0 = sampler(rng);
      const DualVector w_hat{uniform(rng, 0.1, 1.0) * random_unit_vector(rng), random_vector(rng, 1.0)};
      const int k = static_cast<int>(rng() % static_cast<unsigned>(n));  // one branch per case, all covered
      const auto v0 = rodrigues(rh0, order, k).vector;
      ASSERT_TRUE(v0.has_value());
      if (v0->primal.norm() > 20.0) continue;  // next to a pole of tan: ill-conditioned
      const auto S = tangent_s(*v0, order);
      ASSERT_TRUE(S.has_value());
      const DualTensor T = tangent_t(*v0, order);

      // space frame: Rh(t) = exp(t w_hat) Rh0, v_dot = S w_hat, w_hat = T v_dot
      const auto v_space = [&](double t) { return *rodrigues(exp(t * w_hat) * rh0, order, k).vector; };
      const DualVector fd_space = derivative4(v_space, h);
      const DualVector predicted_space = *S * w_hat;
      const double err_space = relative_error(fd_space, predicted_space);
      ASSERT_LT(err_space, 1e-7) << "space n=" << n << " k=" << k << " v=" << fmt(*v0) << " w=" << fmt(w_hat)
                                 << " fd=" << fmt(fd_space) << " S w=" << fmt(predicted_space);
      // w_hat = T v_dot: the finite-difference error is amplified by |T| |v_dot| / |w_hat|.
      const double amp = std::max(1.0, T.primal.norm() * (fd_space.primal.norm() + fd_space.dual.norm()) /
                                           (w_hat.primal.norm() + w_hat.dual.norm()));
      ASSERT_LT(relative_error(T * fd_space, w_hat), 1e-7 * amp) << "space T n=" << n << " k=" << k;

      // body frame: Rh(t) = Rh0 exp(t wB_hat), v_dot = S^T wB_hat, wB_hat = T^T v_dot
      const DualVector wb_hat = w_hat;  // any twist, now read in body axes
      const auto v_body = [&](double t) { return *rodrigues(rh0 * exp(t * wb_hat), order, k).vector; };
      const DualVector fd_body = derivative4(v_body, h);
      const DualVector predicted_body = S->transpose() * wb_hat;
      const double err_body = relative_error(fd_body, predicted_body);
      ASSERT_LT(err_body, 1e-7) << "body n=" << n << " k=" << k << " v=" << fmt(*v0) << " wB=" << fmt(wb_hat)
                                << " fd=" << fmt(fd_body) << " S^T wB=" << fmt(predicted_body);
      ASSERT_LT(relative_error(T.transpose() * fd_body, wb_hat), 1e-7 * amp) << "body T n=" << n << " k=" << k;

      // The two frames are one motion: the space twist of the body motion is Rh0 wB_hat Rh0^-1.
      const DualVector w_equiv = rh0.dual_tensor() * wb_hat;
      ASSERT_LT(relative_error(*S * w_equiv, predicted_body), 1e-10) << "frames n=" << n << " k=" << k;

      stats.worst_space = std::max(stats.worst_space, err_space);
      stats.worst_body = std::max(stats.worst_body, err_body);
      ++stats.checked;
    }
  }
  EXPECT_GT(stats.checked, 7L * kRandomCases);
  RecordProperty("worst_space_relative_error", std::to_string(stats.worst_space));
  RecordProperty("worst_body_relative_error", std::to_string(stats.worst_body));
  std::printf("[   INFO   ] %ld cases, worst relative error: space %.2e, body %.2e\n", stats.checked, stats.worst_space,
              stats.worst_body);
}

TEST(Tangent, ThePrintedEq12DisagreesWithTheMotion) {
  // The printed n = 2 identity coefficient (1 - s)/2 predicts a v_dot that the exact motion does not have.
  Rng rng(4021);
  const CayleyOrder two(2);
  int wrong = 0;
  for (int i = 0; i < 200; ++i) {
    const Pose rh0 = PoseSampler{0.3, kPi - 0.3, 2.0}(rng);
    const DualVector w_hat{random_unit_vector(rng), random_vector(rng, 1.0)};
    const DualVector v0 = *rodrigues(rh0, two).vector;
    const DualVector fd = derivative4([&](double t) { return *rodrigues(exp(t * w_hat) * rh0, two).vector; }, 1e-3);
    EXPECT_LT(relative_error(fd, closed_form_s2(v0, 4.0) * w_hat), 1e-7);
    if (relative_error(fd, closed_form_s2(v0, 2.0) * w_hat) > 1e-2) ++wrong;
  }
  EXPECT_GT(wrong, 190);
}

TEST(Tangent, PureTranslationMotion) {
  // w = 0: v(t) = eps (rho0 + t v0)/(2n) exactly, and S w_hat = eps v0/(2n).
  Rng rng(4022);
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    const Eigen::Vector3d rho0 = random_vector(rng, 5.0), vel = random_vector(rng, 2.0);
    const DualVector w_hat{Eigen::Vector3d::Zero(), vel};
    const Pose rh0 = Pose::from_rotation_position(Eigen::Quaterniond::Identity(), rho0);
    const auto v_of = [&](double t) { return *rodrigues(exp(t * w_hat) * rh0, order).vector; };
    EXPECT_TRUE(near(v_of(0.7), DualVector{Eigen::Vector3d::Zero(), (rho0 + 0.7 * vel) / (2.0 * n)}, {1e-14, 1e-15}));
    const DualVector predicted = *tangent_s(v_of(0.0), order) * w_hat;
    EXPECT_TRUE(near(predicted, DualVector{Eigen::Vector3d::Zero(), vel / (2.0 * n)}, {1e-15, 1e-16}));
    EXPECT_TRUE(near(derivative4(v_of, 1e-2), predicted, {1e-12, 1e-14}));
  }
}

}  // namespace
}  // namespace dualpose::test
