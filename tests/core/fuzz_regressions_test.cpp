// Inputs the fuzz harnesses (tests/fuzz) broke the core with, one test each, named by what went
// wrong; each input is also in tests/fuzz/corpus/<harness>/crash-<what>.
#include <cmath>

#include <gtest/gtest.h>

#include "dualpose/cayley.hpp"
#include "dualpose/exponential.hpp"
#include "dualpose/screw.hpp"

namespace dualpose {
namespace {

// Rotations and positions whose components are all below ~1e-154: their squares are subnormal.
constexpr double kTiny = 1e-160;

// pose_json: screw() of a pose rotated by 2e-160 rad gave an axis 1.0000056 long (|r| from
// subnormal squares), which the screw decoder refused: `convert` printed a screw it could not read.
TEST(CoreFuzzRegressions, ScrewAxisOfATinyRotationIsAUnitVector) {
  for (double scale : {kTiny, 1e-200, 1e-300}) {
    const Eigen::Quaterniond q(1.0, scale, 0.3 * scale, 0.0);
    const Pose pose = Pose::from_rotation_position(q.normalized(), Eigen::Vector3d(1.0, 2.0, -3.0));
    const Screw s = screw(pose);
    ASSERT_TRUE(s.axis.has_value()) << scale;
    EXPECT_NEAR(s.axis->primal.norm(), 1.0, 1e-15) << scale;
    EXPECT_NEAR(s.angle, 2.0 * std::hypot(scale, 0.3 * scale), 1e-15 * s.angle) << scale;
    const Pose back = pose_from_screw(s);
    EXPECT_LE((back.position() - pose.position()).norm(), 1e-12) << scale;
  }
}

// The same for a pure translation of 1e-160 m: its direction was not a unit vector either.
TEST(CoreFuzzRegressions, ScrewAxisOfATinyTranslationIsAUnitVector) {
  const Pose pose = Pose::from_rotation_position(Eigen::Quaterniond::Identity(), Eigen::Vector3d(kTiny, kTiny, 0.0));
  const Screw s = screw(pose);
  ASSERT_TRUE(s.pure_translation);
  EXPECT_NEAR(s.axis->primal.norm(), 1.0, 1e-15);
  EXPECT_NEAR(s.displacement, std::sqrt(2.0) * kTiny, 1e-15 * kTiny);
}

// pose_json: far along the axis (rho = 1e10 u) the axis point kept ~1e-6 m of rho's rounding
// along u, and the screw decoder (point within 1e-6 of u x moment) refused it.
TEST(CoreFuzzRegressions, ScrewPointIsPerpendicularToTheAxis) {
  const Eigen::Vector3d u = Eigen::Vector3d(1.0, 2.0, 3.0).normalized();
  for (double along : {1e6, 1e10, 1e15}) {
    const Pose pose = Pose::from_rotation_position(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, u)), along * u);
    const Screw s = screw(pose);
    EXPECT_LE(std::abs(s.point->dot(s.axis->primal)), 1e-15 * std::max(1.0, s.point->norm())) << along;
  }
}

// pose_json: a rotation of 2e-300 rad under a 1e10 m translation had an infinite pitch (printed
// null, then refused), and one of 2e-320 rad an infinite cot(alpha/2) (axis moment NaN).
TEST(CoreFuzzRegressions, ScrewOfARotationTooSmallForItIsATranslation) {
  const struct {
    double sin_half;
    Eigen::Vector3d rho;
  } cases[] = {{1e-300, {1e10, 0.0, 0.0}}, {1e-320, {1e-10, 1e-300, 0.0}}};
  for (const auto& c : cases) {
    const Pose pose = Pose::from_rotation_position(Eigen::Quaterniond(1.0, c.sin_half, 0.0, 0.0), c.rho);
    const Screw s = screw(pose);
    EXPECT_TRUE(s.pure_translation) << c.sin_half;
    EXPECT_TRUE(s.axis->allFinite() && s.point->allFinite()) << c.sin_half;
    EXPECT_LE((pose_from_screw(s).position() - c.rho).norm(), 1e-15 * c.rho.norm()) << c.sin_half;
  }
}

// rodrigues() beyond the principal branch divides by |r| too: v_k of a tiny rotation must still be
// finite and the pose's own vector. Its dual part is the screw axis's moment, ~|rho| / alpha (1e160
// here), so cay_n gives the position back only to the rounding of that: eps |v_du|, the
// conditioning of the branch, not an error of the code (before the fix v_k was NaN).
TEST(CoreFuzzRegressions, RodriguesBranchesOfATinyRotationAreThePose) {
  const Eigen::Quaterniond q(1.0, 0.0, kTiny, kTiny);
  const Pose pose = Pose::from_rotation_position(q.normalized(), Eigen::Vector3d(0.5, 0.0, 0.25));
  for (int n : {3, 5}) {
    const CayleyOrder order(n);
    for (int k = 1; k < n; ++k) {
      if (2 * k == n) continue;  // that branch's pole is zero rotation itself
      const RodriguesVector v = rodrigues(pose, order, k);
      ASSERT_TRUE(v.vector.has_value()) << n << "/" << k;
      const Pose back = cayley(*v.vector, order);
      EXPECT_LE((back.dual_quaternion().real.coeffs() - pose.dual_quaternion().real.coeffs()).norm(), 1e-15)
          << n << "/" << k;
      ASSERT_TRUE(v.vector->allFinite()) << n << "/" << k;
      EXPECT_LE((back.position() - pose.position()).norm(), 8e-16 * v.vector->dual.norm()) << n << "/" << k;
    }
  }
}

// pose_json: exp() of a rotation vector of 1e154 (the dual part 9e18) was 0.85 off SE(3): B'(s)
// divided by y^3, which overflowed to infinity for |w| above ~6e102, and the dual part lost its
// orthogonality term.
TEST(CoreFuzzRegressions, ExponentialOfAHugeRotationVectorIsOnSE3) {
  for (double scale : {1e50, 1e102, 1e103, 1e150}) {
    const DualVector w{scale * Eigen::Vector3d(-0.89, 1.76, -1.0).normalized(), Eigen::Vector3d(4.6, -12.2, 8.9e18)};
    const DualQuaternion dq = exp(w).raw();
    EXPECT_NEAR(dq.real.norm(), 1.0, 1e-15) << scale;
    EXPECT_LE(std::abs(dq.real.coeffs().dot(dq.dual.coeffs())), 1e-15 * std::max(1.0, dq.dual.norm())) << scale;
  }
}

// pose_json, in the fuzz build (preconditions on): cay_n of a Rodrigues vector whose v.v overflows
// took the square root of 1 / (1 + v.v) = 0 and failed sqrt's precondition (a release build gave
// NaN silently, which the decoder refused). The pose is NaN, for the callers' finiteness checks.
TEST(CoreFuzzRegressions, CayleyOfAVectorWhoseSquareOverflowsIsNotFinite) {
  const DualVector v{Eigen::Vector3d(1e300, 0.0, 0.0), Eigen::Vector3d(0.0, 1e300, 0.0)};
  for (int n : {1, 2, 3, 4}) EXPECT_FALSE(cayley(v, CayleyOrder(n)).allFinite()) << n;
}

// pose_json: cay_2 of a Rodrigues vector of 7.5e9 (branch 1 of a rotation by 5e-10 rad) was
// 3.6e-12 off SE(3): w's dual part, -9.2e-16, came out as -3.6e-12, the rounding of two terms of
// 2.6e4 that the product rule on a = s/(1+s) cancels. In closed form it is -2 s.du / (1+s)^2.
TEST(CoreFuzzRegressions, CayleyOfAHugeVectorIsOnSE3) {
  const DualVector v{Eigen::Vector3d(3.405995358726047, -1.41950562561385042164, 7536686553),
                     Eigen::Vector3d(92.25509372810669, -63.94759015531953, 98407511773010)};
  const DualQuaternion dq = cayley(v, CayleyOrder(2)).raw();
  const DualNumber s = dot(v, v);
  const double w_du = -2.0 * s.du / ((1.0 + s.re) * (1.0 + s.re));
  EXPECT_NEAR(dq.dual.w(), w_du, 1e-15 * dq.dual.norm());
  EXPECT_LE(std::abs(dq.real.coeffs().dot(dq.dual.coeffs())), 1e-15 * dq.dual.norm());
}

}  // namespace
}  // namespace dualpose
