/// The n-th order Cayley transform and its n-branch inverse (docs/math.md §Cayley, §Rodrigues;
/// Condurache eq. 3-7): the polynomials, the three evaluations of cay_n (quaternion form, tensor
/// form of eq. 5, product form of eq. 3), cay_n(v_k) = pose for every branch of every order 1..8,
/// the branch formula of eq. 4, the principal branch being the smallest, and the singular branches.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <stdexcept>

#include "test_support.hpp"

namespace dualpose::test {
namespace {

// ---- the polynomials p_n, q_n (eq. 6, 7 corrected) -------------------------------------------

TEST(CayleyOrder, PolynomialsAreTheRealAndImaginaryPartsOfOnePlusIXToTheN) {
  // (1 + iX)^n = p_n(X^2) + i X q_n(X^2): the corrected eq. 6-7 (docs/math.md §Errata).
  for (int n = 1; n <= CayleyOrder::kMaxOrder; ++n) {
    const CayleyOrder order(n);
    EXPECT_EQ(order.n(), n);
    for (double x : {0.0, 0.1, 0.5, 1.0, 1.7, 3.0}) {
      const std::complex<long double> z = std::pow(std::complex<long double>(1.0L, x), n);
      const double s = x * x;
      const double scale = std::pow(1.0 + s, 0.5 * n);
      EXPECT_TRUE(near(order.p(s).re, static_cast<double>(z.real()), {1e-14, 1e-14}, scale)) << "n=" << n << " x=" << x;
      if (x != 0.0)
        EXPECT_TRUE(near(order.q(s).re, static_cast<double>(z.imag() / x), {1e-14, 1e-14}, scale)) << n << " " << x;
      else
        EXPECT_EQ(order.q(s).re, n);
      // p^2 + s q^2 = (1 + s)^n
      const DualNumber sd{s, 0.7};
      EXPECT_TRUE(near(order.p(sd) * order.p(sd) + sd * order.q(sd) * order.q(sd), order.one_plus_s_to_n(sd),
                       {1e-13, 1e-13}, scale * scale));
    }
  }
  // The printed (upside-down) binomials would give p_3 = 1 - 0 ... ; the correct p_3(s) = 1 - 3 s,
  // q_3(s) = 3 - s, p_4 = 1 - 6 s + s^2, q_4 = 4 - 4 s.
  EXPECT_TRUE(near(CayleyOrder(3).p(2.0).re, 1.0 - 6.0, {0, 0}));
  EXPECT_TRUE(near(CayleyOrder(3).q(2.0).re, 3.0 - 2.0, {0, 0}));
  EXPECT_TRUE(near(CayleyOrder(4).p(2.0).re, 1.0 - 12.0 + 4.0, {0, 0}));
  EXPECT_TRUE(near(CayleyOrder(4).q(2.0).re, 4.0 - 8.0, {0, 0}));
}

TEST(CayleyOrder, ExactlyDividedNumeratorsAndDualDerivatives) {
  for (int n = 1; n <= CayleyOrder::kMaxOrder; ++n) {
    const CayleyOrder order(n);
    for (double s : {0.3, 1.0, 2.5}) {
      const DualNumber sd{s, 0.0};
      const DualNumber p = order.p(sd), q = order.q(sd);
      // [(1+s) q - n p] / s and [n (1+s)^(n-1) - q p] / s, multiplied back by s.
      const double scale = std::pow(1.0 + s, n);
      EXPECT_TRUE(near(order.s_numerator_over_s(sd).re * s, ((1.0 + s) * q.re - n * p.re), {1e-13, 1e-13}, scale)) << n;
      EXPECT_TRUE(
          near(order.t_numerator_over_s(sd).re * s, n * std::pow(1.0 + s, n - 1) - q.re * p.re, {1e-13, 1e-13}, scale))
          << n;
      // The dual parts are derivatives: f(s + eps) = f(s) + eps f'(s).
      const DualNumber ds{s, 1.0};
      const auto fd_p = derivative4([&](double h) { return order.p(s + h).re; }, 1e-4);
      const auto fd_q = derivative4([&](double h) { return order.q(s + h).re; }, 1e-4);
      const auto fd_t = derivative4([&](double h) { return order.t_numerator_over_s(s + h).re; }, 1e-4);
      EXPECT_TRUE(near(order.p(ds).du, fd_p, {1e-8, 1e-8}, scale));
      EXPECT_TRUE(near(order.q(ds).du, fd_q, {1e-8, 1e-8}, scale));
      EXPECT_TRUE(near(order.t_numerator_over_s(ds).du, fd_t, {1e-8, 1e-8}, scale));
    }
    // At s = 0 the exact quotients are the limits: [(1+s)q - n p]/s -> q(0) + q'(0) - n p'(0)
    // = n - C(n,3) + n C(n,2).
    const double c2 = n * (n - 1) / 2.0, c3 = n * (n - 1) * (n - 2) / 6.0;
    EXPECT_TRUE(near(order.s_numerator_over_s(0.0).re, n - c3 + n * c2, {1e-14, 1e-14})) << n;
  }
}

TEST(CayleyOrder, RejectsOrdersOutOfRange) {
  // Read through a volatile so the compiler does not constant-fold the rejected orders into the
  // (unreachable) table loops and warn about them.
  for (int bad : {0, -3, CayleyOrder::kMaxOrder + 1}) {
    volatile int n = bad;
    EXPECT_THROW(CayleyOrder{n}, std::invalid_argument) << bad;
    EXPECT_THROW(cayley_order(n), std::invalid_argument) << bad;
  }
  volatile int max = CayleyOrder::kMaxOrder;
  EXPECT_NO_THROW(CayleyOrder{max});
  EXPECT_EQ(cayley_order(3).n(), 3);
}

// ---- cay_n ----------------------------------------------------------------------------------

TEST(Cayley, QuaternionFormTensorFormAndProductFormAgree) {
  Rng rng(3001);
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    const CayleyOrder one(1);
    for (int i = 0; i < kRandomCases; ++i) {
      // moderate |v|: the product form loses accuracy as |v| grows (docs/math.md §Errata)
      const DualVector v{uniform(rng, 0.0, 2.0) * random_unit_vector(rng), random_vector(rng, 2.0)};
      const Pose pose = cayley(v, order);
      ASSERT_TRUE(near(pose.raw().squared_norm(), DualNumber{1.0, 0.0}, {1e-13, 1e-13})) << n << fmt(v);
      const DualTensor tensor = cayley_tensor(v, order);
      ASSERT_TRUE(near(pose.dual_tensor(), tensor, {1e-12, 1e-12}, 1.0)) << "n=" << n << " v=" << fmt(v);
      ASSERT_TRUE(near(cayley_product_form(v, order), tensor, {1e-11, 1e-11}, 1.0)) << "n=" << n << " v=" << fmt(v);
      // cay_n(v) = cay_1(v)^n, since (I+V)^n (I-V)^-n = [(I+V)(I-V)^-1]^n.
      const Pose gibbs = cayley(v, one);
      Pose power = Pose::identity();
      for (int j = 0; j < n; ++j) power = power * gibbs;
      ASSERT_TRUE(same_pose(pose, power, {1e-12, 1e-12})) << "n=" << n << " v=" << fmt(v);
      // The tensor is orthogonal and unimodular.
      ASSERT_TRUE(near(tensor.transpose() * tensor, DualTensor::identity(), {1e-12, 1e-12}, 1.0));
    }
  }
}

TEST(Cayley, GibbsVectorClosedForm) {
  // n = 1: cay_1(v) = (1, v)/sqrt(1 + v.v) for real v: the rotation by 2 atan|v| about v.
  Rng rng(3002);
  const CayleyOrder one(1);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d g = random_vector(rng, 3.0);
    const Pose p = cayley(DualVector{g, Eigen::Vector3d::Zero()}, one);
    const Eigen::Matrix3d expected = Eigen::AngleAxisd(2.0 * std::atan(g.norm()), g.normalized()).toRotationMatrix();
    ASSERT_TRUE(near(p.rotation_matrix(), expected, {1e-13, 1e-13}, 1.0));
    ASSERT_TRUE(near(p.position(), Eigen::Vector3d::Zero().eval(), {0, 1e-15}));
  }
}

// ---- the inverse: every branch ----------------------------------------------------------------

TEST(Cayley, EveryBranchOfEveryOrderMapsBackToThePose) {
  Rng rng(3010);
  // Angles stay away from the two ends here (test_edge_cases covers 0 and pi).
  const PoseSampler sampler{1e-3, kPi - 1e-3, 10.0};
  long checked = 0;
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    for (int i = 0; i < kRandomCases; ++i) {
      const Pose pose = sampler(rng);
      const DualQuaternion dq = pose.dual_quaternion();
      double norm0 = 0.0;
      for (int k = 0; k < n; ++k) {
        const RodriguesVector r = rodrigues(pose, order, k);
        ASSERT_EQ(r.order, n);
        ASSERT_EQ(r.branch, k);
        ASSERT_FALSE(r.singular()) << "n=" << n << " k=" << k << " dq=" << fmt(dq);
        const DualVector v = *r.vector;
        ASSERT_TRUE(v.allFinite());
        // cay_n(v_k) = pose: to 1e-12 for the principal branch (a parameterization: round trip);
        // the other branches are as well conditioned as |v_k| allows (near zero rotation their dual
        // part grows like |rho|/alpha, and rounding in it shows up in the position).
        const double cond =
            k == 0 ? 1.0 : std::max({1.0, v.primal.norm(), v.dual.norm() / std::max(1.0, pose.position().norm())});
        ASSERT_TRUE(same_pose(cayley(v, order), pose, {1e-12 * cond, 1e-12 * cond}))
            << "n=" << n << " k=" << k << " dq=" << fmt(dq);
        // eq. 4 against the long-double reference
        const auto expected = reference_branch(dq, n, k);
        ASSERT_TRUE(expected.has_value());
        // Near the pole the value is ill-conditioned in |v|; compare relative to |v|^2-ish scale.
        const double mag = std::max(1.0, v.primal.norm());
        ASSERT_TRUE(near(v, *expected, {1e-12 * mag, 1e-12}, 1.0)) << "n=" << n << " k=" << k << " dq=" << fmt(dq);
        // Branch 0 has the smallest norm (alpha in [0, pi]).
        if (k == 0)
          norm0 = v.primal.norm();
        else
          ASSERT_LE(norm0, v.primal.norm() * (1.0 + 1e-14)) << "n=" << n << " k=" << k;
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 36L * kRandomCases);
}

TEST(Cayley, BranchesAgreeWithTheScrewDualAngleAndAxis) {
  // v_k = tan((a_hat + 2k pi)/(2n)) u_hat, with a_hat and u_hat from screw().
  Rng rng(3011);
  const PoseSampler sampler{0.05, kPi - 0.05, 5.0};
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    for (int i = 0; i < 200; ++i) {
      const Pose pose = sampler(rng);
      const Screw s = screw(pose);
      const DualNumber a{s.angle, s.displacement};
      for (int k = 0; k < n; ++k) {
        const DualNumber y = (a + DualNumber(2.0 * k * kPi)) / DualNumber(2.0 * n);
        if (std::abs(std::cos(y.re)) < 1e-3) continue;  // next to a pole: ill-conditioned, covered above
        const DualVector expected = tan(y) * *s.axis;
        const auto got = rodrigues(pose, order, k).vector;
        ASSERT_TRUE(got.has_value());
        ASSERT_TRUE(near(*got, expected, {1e-10, 1e-10}, 1.0)) << "n=" << n << " k=" << k;
      }
    }
  }
}

TEST(Cayley, OutOfRangeBranchesAreEmpty) {
  Rng rng(3012);
  const Pose pose = random_pose(rng);
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    EXPECT_TRUE(rodrigues(pose, CayleyOrder(n), -1).singular());
    EXPECT_TRUE(rodrigues(pose, CayleyOrder(n), n).singular());
    EXPECT_FALSE(rodrigues(pose, CayleyOrder(n), n - 1).singular());
  }
  EXPECT_EQ(rodrigues(pose, CayleyOrder(3)).branch, 0);  // default branch
}

TEST(Cayley, SingularBranchesAreReported) {
  Rng rng(3013);
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d u = random_unit_vector(rng), rho = random_vector(rng, 3.0);
      // A half turn, exactly: q_r = (0, u). Branch k is singular iff 2k + 1 = n (eq. 4: alpha + 2k pi = n pi).
      const Pose half = Pose::from_rotation_position(Eigen::Quaterniond(0.0, u.x(), u.y(), u.z()), rho);
      for (int k = 0; k < n; ++k) {
        const RodriguesVector r = rodrigues(half, order, k);
        if (2 * k + 1 == n) {
          EXPECT_TRUE(r.singular()) << "half turn n=" << n << " k=" << k;
        } else {
          ASSERT_FALSE(r.singular()) << "half turn n=" << n << " k=" << k;
          EXPECT_TRUE(r.vector->allFinite());
          EXPECT_TRUE(same_pose(cayley(*r.vector, order), half)) << "half turn n=" << n << " k=" << k;
        }
      }
      // Zero rotation: only the principal branch exists, v_0 = eps rho / (2n).
      const Pose shift = Pose::from_rotation_position(Eigen::Quaterniond::Identity(), rho);
      const RodriguesVector r0 = rodrigues(shift, order, 0);
      ASSERT_FALSE(r0.singular());
      EXPECT_TRUE(near(*r0.vector, DualVector{Eigen::Vector3d::Zero(), rho / (2.0 * n)}, {1e-15, 1e-16}));
      EXPECT_TRUE(same_pose(cayley(*r0.vector, order), shift));
      for (int k = 1; k < n; ++k)
        EXPECT_TRUE(rodrigues(shift, order, k).singular()) << "zero rotation n=" << n << " k=" << k;
    }
  }
  // n = 1 at a half turn built the usual way (w = 6e-17, not 0): still reported singular.
  const Pose half =
      Pose::from_rotation_position(quaternion_angle_axis(kPi, Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d(1, 0, 0));
  EXPECT_TRUE(rodrigues(half, CayleyOrder(1)).singular());
}

TEST(Cayley, PureTranslationIsPureDual) {
  Rng rng(3014);
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d rho = random_vector(rng, 100.0);
      const DualVector v{Eigen::Vector3d::Zero(), rho / (2.0 * n)};
      const Pose p = cayley(v, order);
      EXPECT_TRUE(near(p.position(), rho, {1e-14, 1e-14}));
      EXPECT_TRUE(near(p.rotation_matrix(), Eigen::Matrix3d::Identity().eval(), {0, 0}));
      EXPECT_TRUE(near(cayley_tensor(v, order), dual_tensor_by_hand(Eigen::Matrix3d::Identity(), rho), {1e-14, 1e-14}));
    }
  }
}

// ---- cay_n of large vectors ----------------------------------------------------------------

/// A dual vector whose primal part is 10^[lo, hi] long and dual part 10^[-3, 25], uniform in the
/// exponents: the Rodrigues vectors from the chart steps up to those next to a branch's pole.
DualVector log_uniform_vector(Rng& rng, double lo, double hi) {
  return {std::pow(10.0, uniform(rng, lo, hi)) * random_unit_vector(rng),
          std::pow(10.0, uniform(rng, -3.0, 25.0)) * random_unit_vector(rng)};
}

TEST(Cayley, IsAUnitDualQuaternionAtEverySize) {
  Rng rng(3015);
  for (int n = 1; n <= CayleyOrder::kMaxOrder; ++n) {
    const CayleyOrder order(n);
    for (int i = 0; i < kRandomCases / 2; ++i) {
      const DualVector v = log_uniform_vector(rng, -3.0, 15.0);
      const DualQuaternion dq = cayley(v, order).raw();
      // Orthogonality relative to |q_d| itself: a dual part far below 1 m is held to it too.
      ASSERT_LE(std::abs(dq.real.coeffs().dot(dq.dual.coeffs())), 1e-14 * dq.dual.norm()) << n << fmt(v);
      ASSERT_LE(std::abs(dq.real.squaredNorm() - 1.0), 2e-14) << n << fmt(v);
    }
  }
}

// The closed forms of orders 1 and 2, whose dual parts have no cancelling terms:
//   cay_1(v) = (1, v) / sqrt(1 + s),  cay_2(v) = (1 - s, 2 v) / (1 + s),  s = v.v (dual).
// Beyond |v| = 10 the direct form lost w's dual part for even n (1e-3 of |q_d| at |v| = 1e13).
TEST(Cayley, OfOrdersOneAndTwoIsTheClosedFormAtEverySize) {
  Rng rng(3016);
  for (int n : {1, 2}) {
    for (int i = 0; i < kRandomCases; ++i) {
      const DualVector v = log_uniform_vector(rng, -3.0, 15.0);
      const DualNumber s = dot(v, v);
      const double one_plus_s = 1.0 + s.re;
      DualNumber w, c;
      if (n == 1) {
        const double root = std::sqrt(one_plus_s);
        w = c = DualNumber(1.0 / root, -0.5 * s.du / (one_plus_s * root));
      } else {
        const double du = -2.0 * s.du / (one_plus_s * one_plus_s);
        w = DualNumber((1.0 - s.re) / one_plus_s, du);
        c = DualNumber(2.0 / one_plus_s, du);
      }
      const DualQuaternion expected = DualQuaternion::from_scalar_vector(w, c * v);
      const DualQuaternion got = cayley(v, CayleyOrder(n)).raw();
      // The dual part to the size of the terms it sums (c v_d and c_du v_p may cancel).
      const double scale = std::abs(w.du) + std::abs(c.re) * v.dual.norm() + std::abs(c.du) * v.primal.norm();
      ASSERT_LE((got.real.coeffs() - expected.real.coeffs()).norm(), 2e-15) << n << fmt(v);
      ASSERT_LE((got.dual.coeffs() - expected.dual.coeffs()).norm(), 1e-14 * scale) << n << fmt(v);
    }
  }
}

// Branch n/2 of an even order has its pole at zero rotation: |v| ~ 2n / alpha. Its pose comes back
// on SE(3) (before the scaled form, q_r . q_d was 7e-4 of |q_d| at alpha = 1e-12, n = 2).
TEST(Cayley, BranchNextToItsPoleGivesThePoseBackOnSE3) {
  Rng rng(3017);
  for (int n : {2, 4, 6, 16}) {
    const CayleyOrder order(n);
    for (int i = 0; i < 1000; ++i) {
      const double alpha = std::pow(10.0, uniform(rng, -12.0, -3.0));
      const Pose pose =
          Pose::from_rotation_position(quaternion_angle_axis(alpha, random_unit_vector(rng)), random_vector(rng, 10.0));
      const RodriguesVector v = rodrigues(pose, order, n / 2);
      ASSERT_TRUE(v.vector.has_value()) << n << " " << alpha;
      const Pose back = cayley(*v.vector, order);
      const DualQuaternion dq = back.raw();
      ASSERT_LE(std::abs(dq.real.coeffs().dot(dq.dual.coeffs())), 1e-14 * dq.dual.norm()) << n << " " << alpha;
      ASSERT_TRUE(same_pose(back, pose, {1e-14, 1e-14})) << n << " " << alpha;
    }
  }
}

// tests/data/baseline/typical_poses.jsonl holds cay_n(v) and exp(w) as the code gave them before
// the scaled form took over beyond |v| = 10: every vector up to it must still give those bits (the
// integrators' chart steps among them), so that no pose any path computed has changed.
TEST(Cayley, VectorsUpToTenKeepTheBitsTheyHadBefore) {
  int rodrigues_checked = 0, exponential_checked = 0;
  for (const JsonLine& line : read_jsonl(baseline_path("typical_poses.jsonl"))) {
    const nlohmann::json& input = line.value.at("input");
    const DualQuaternion expected = json_dual_quaternion(line.value.at("dual_quaternion"));
    if (input.contains("rodrigues")) {
      const nlohmann::json& r = input.at("rodrigues");
      const DualVector v = json_dual_vector(r.at("vector"));
      if (v.primal.squaredNorm() > detail::kCayleyScaledAboveS) continue;
      EXPECT_TRUE(same_bits(cayley(v, CayleyOrder(r.at("order").get<int>())).dual_quaternion(), expected))
          << "line " << line.number;
      ++rodrigues_checked;
    } else if (input.contains("exponential")) {
      EXPECT_TRUE(same_bits(exp(json_dual_vector(input.at("exponential"))).dual_quaternion(), expected))
          << "line " << line.number;
      ++exponential_checked;
    }
  }
  EXPECT_GE(rodrigues_checked, 400);
  EXPECT_GE(exponential_checked, 40);
}

}  // namespace
}  // namespace dualpose::test
