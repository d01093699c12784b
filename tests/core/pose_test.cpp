/// Pose conversions in both directions (dual quaternion, dual tensor, 4x4 matrix, position +
/// quaternion, rotation matrix + position, exponential, screw), composition and inverse, and the
/// action on points and lines, each against an independent construction. Round trips <= 1e-12.

#include <gtest/gtest.h>

#include <cmath>

#include <unsupported/Eigen/MatrixFunctions>

#include "test_support.hpp"

namespace dualpose::test {
namespace {

/// Unit dual quaternions are compared up to the sign of the whole (q and -q are the same pose).
::testing::AssertionResult near_up_to_sign(const DualQuaternion& got, const DualQuaternion& expected, Tol tol) {
  const double sign = got.real.coeffs().dot(expected.real.coeffs()) < 0.0 ? -1.0 : 1.0;
  const DualQuaternion flipped{Eigen::Quaterniond(sign * got.real.coeffs()),
                               Eigen::Quaterniond(sign * got.dual.coeffs())};
  return near(flipped, expected, tol, 1.0);
}

/// exp of the 4x4 twist matrix [skew(w) v0; 0 0] by Eigen's MatrixExponential (Pade): the
/// independent reference for the SE(3) exponential (Rh_dot = skew(w_hat) Rh <=> T_dot = Xi T).
Eigen::Matrix4d expm_twist(const DualVector& w_hat) {
  Eigen::Matrix4d xi = Eigen::Matrix4d::Zero();
  xi.topLeftCorner<3, 3>() = skew(w_hat.primal);
  xi.topRightCorner<3, 1>() = w_hat.dual;
  return xi.exp();
}

class PoseConversions : public ::testing::Test {
 protected:
  Rng rng{2001};
  PoseSampler sampler{0.0, kPi, 10.0};
};

TEST_F(PoseConversions, PositionQuaternionBothWays) {
  for (int i = 0; i < kRandomCases; ++i) {
    const Eigen::Quaterniond q = quaternion_angle_axis(uniform(rng, 0, kPi), random_unit_vector(rng));
    const Eigen::Vector3d rho = random_vector(rng, 10.0);
    // Either sign of the input quaternion is the same pose.
    const Eigen::Quaterniond input = (i % 2) ? Eigen::Quaterniond(-q.coeffs()) : q;
    const Pose pose = Pose::from_rotation_position(input, rho);
    const Eigen::Quaterniond canonical = q.w() < 0 ? Eigen::Quaterniond(-q.coeffs()) : q;
    ASSERT_TRUE(near(wxyz(pose.rotation()), wxyz(canonical), kRoundTripTol, 1.0)) << i;
    ASSERT_GE(pose.rotation().w(), 0.0);
    ASSERT_TRUE(near(pose.position(), rho, kRoundTripTol, 1.0)) << i;
    ASSERT_TRUE(near(pose.rotation_matrix(), q.toRotationMatrix(), kRoundTripTol, 1.0));
    // The dual quaternion by hand: q_d = 0.5 (0, rho) (x) q_r (docs/math.md §Conventions), w >= 0.
    const Eigen::Quaterniond qd =
        Eigen::Quaterniond(0.5 * (Eigen::Quaterniond(0, rho.x(), rho.y(), rho.z()) * canonical).coeffs());
    ASSERT_TRUE(near(pose.dual_quaternion(), DualQuaternion{canonical, qd}, kRoundTripTol, 1.0)) << i;
    ASSERT_TRUE(near(pose.dual_quaternion().squared_norm(), DualNumber{1.0, 0.0}, kRoundTripTol, 1.0));
  }
}

TEST_F(PoseConversions, DualQuaternionBothWays) {
  for (int i = 0; i < kRandomCases; ++i) {
    const Pose pose = sampler(rng);
    const DualQuaternion dq = pose.dual_quaternion();
    ASSERT_GE(dq.real.w(), 0.0);
    const Pose back = Pose::from_dual_quaternion(dq);
    ASSERT_TRUE(near(back.dual_quaternion(), dq, kRoundTripTol, 1.0));
    // -dq is the same pose; dual_quaternion() returns the canonical sign.
    const DualQuaternion neg{Eigen::Quaterniond(-dq.real.coeffs()), Eigen::Quaterniond(-dq.dual.coeffs())};
    const Pose from_neg = Pose::from_dual_quaternion(neg);
    ASSERT_TRUE(same_pose(from_neg, pose));
    ASSERT_TRUE(near_up_to_sign(from_neg.dual_quaternion(), dq, kRoundTripTol));
    // Conjugate is the inverse of a unit dual quaternion.
    const DualQuaternion one = dq * dq.conjugate();
    ASSERT_TRUE(near(one, DualQuaternion::identity(), kRoundTripTol, 1.0));
    // scalar()/vector() and from_scalar_vector are inverse to each other.
    ASSERT_TRUE(near(DualQuaternion::from_scalar_vector(dq.scalar(), dq.vector()), dq, {0, 0}));
  }
}

TEST_F(PoseConversions, DualTensorBothWays) {
  for (int i = 0; i < kRandomCases; ++i) {
    const Pose pose = sampler(rng);
    const DualTensor rh = pose.dual_tensor();
    // (I + eps skew(rho)) R, Condurache eq. 1.
    ASSERT_TRUE(near(rh, dual_tensor_by_hand(pose.rotation_matrix(), pose.position()), kRoundTripTol, 1.0));
    ASSERT_TRUE(near(rh.primal * rh.primal.transpose(), Eigen::Matrix3d::Identity().eval(), kRoundTripTol, 1.0));
    const Pose back = Pose::from_dual_tensor(rh);
    ASSERT_TRUE(near_up_to_sign(back.dual_quaternion(), pose.dual_quaternion(), kRoundTripTol)) << i;
    ASSERT_TRUE(near(back.dual_tensor(), rh, kRoundTripTol, 1.0));
  }
}

TEST_F(PoseConversions, MatrixBothWays) {
  for (int i = 0; i < kRandomCases; ++i) {
    const Pose pose = sampler(rng);
    const Eigen::Matrix4d m = pose.matrix();
    Eigen::Matrix4d expected = Eigen::Matrix4d::Identity();
    expected.topLeftCorner<3, 3>() = pose.rotation().toRotationMatrix();
    expected.topRightCorner<3, 1>() = pose.position();
    ASSERT_TRUE(near(m, expected, kRoundTripTol, 1.0));
    ASSERT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1));
    const Pose back = Pose::from_matrix(m);
    ASSERT_TRUE(near_up_to_sign(back.dual_quaternion(), pose.dual_quaternion(), kRoundTripTol)) << i;
    ASSERT_TRUE(near(back.matrix(), m, kRoundTripTol, 1.0));
    const Pose back3 = Pose::from_rotation_matrix_position(m.topLeftCorner<3, 3>(), m.topRightCorner<3, 1>());
    ASSERT_TRUE(same_pose(back3, pose));
  }
}

TEST_F(PoseConversions, ExponentialBothWays) {
  for (int i = 0; i < kRandomCases; ++i) {
    const Pose pose = sampler(rng);
    const DualVector w = log(pose);
    // log = a_hat u_hat with the screw's dual angle and axis (Condurache eq. 2).
    const Screw s = screw(pose);
    ASSERT_TRUE(s.axis.has_value());
    const DualVector expected = DualNumber{s.angle, s.displacement} * *s.axis;
    ASSERT_TRUE(near(w, expected, {1e-11, 1e-11}, 1.0)) << i;
    ASSERT_LE(w.primal.norm(), kPi + 1e-15);
    const Pose back = exp(w);
    ASSERT_TRUE(near_up_to_sign(back.dual_quaternion(), pose.dual_quaternion(), kRoundTripTol)) << i;
    // exp against the 4x4 matrix exponential.
    ASSERT_TRUE(near(back.matrix(), expm_twist(w), {1e-12, 1e-12}, 1.0)) << i;
  }
  // log(exp(w)) = w for |w.primal| < pi; exp(w) vs expm for any w.
  for (int i = 0; i < kRandomCases; ++i) {
    const DualVector w{uniform(rng, 0.0, 3.1) * random_unit_vector(rng), random_vector(rng, 5.0)};
    const Pose p = exp(w);
    ASSERT_TRUE(near(p.dual_quaternion().squared_norm(), DualNumber{1.0, 0.0}, kRoundTripTol, 1.0));
    ASSERT_TRUE(near(p.matrix(), expm_twist(w), {1e-12, 1e-12}, 1.0)) << fmt(w);
    ASSERT_TRUE(near(log(p), w, {1e-11, 1e-12}, 1.0)) << fmt(w);
  }
}

TEST_F(PoseConversions, ScrewBothWays) {
  for (int i = 0; i < kRandomCases; ++i) {
    const Pose pose = sampler(rng);
    const Screw s = screw(pose);
    ASSERT_FALSE(s.identity);
    ASSERT_FALSE(s.pure_translation);
    ASSERT_TRUE(s.axis && s.point && s.pitch);
    const Pose back = pose_from_screw(s);
    ASSERT_TRUE(near_up_to_sign(back.dual_quaternion(), pose.dual_quaternion(), kRoundTripTol)) << i;
    // Rh = I + sin(a_hat) U + (1 - cos(a_hat)) U^2 (Condurache eq. 2), in dual arithmetic.
    const DualNumber a{s.angle, s.displacement};
    const DualTensor u = DualTensor::skew(*s.axis);
    const DualTensor rh = DualTensor::identity() + sin(a) * u + (DualNumber(1.0) - cos(a)) * (u * u);
    ASSERT_TRUE(near(rh, pose.dual_tensor(), {1e-11, 1e-11}, 1.0)) << i;
    // And back: the screw of the rebuilt pose.
    const Screw s2 = screw(back);
    ASSERT_TRUE(near(s2.angle, s.angle, {1e-12, 1e-12}));
    ASSERT_TRUE(near(s2.displacement, s.displacement, {1e-11, 1e-11}, 1.0));
    ASSERT_TRUE(near(*s2.axis, *s.axis, {1e-10, 1e-10}, 1.0));
  }
}

// ---- composition and inverse -----------------------------------------------------------------

TEST(PoseComposition, MatchesMatricesAndDualTensors) {
  Rng rng(2010);
  for (int i = 0; i < kRandomCases; ++i) {
    const Pose a = random_pose(rng), b = random_pose(rng), c = random_pose(rng);
    const Pose ab = a * b;
    ASSERT_TRUE(near(ab.matrix(), (a.matrix() * b.matrix()).eval(), {1e-12, 1e-12}, 10.0));
    ASSERT_TRUE(near(ab.dual_tensor(), a.dual_tensor() * b.dual_tensor(), {1e-12, 1e-12}, 10.0));
    ASSERT_TRUE(same_pose((a * b) * c, a * (b * c), {1e-12, 1e-12}));
    // "first other, then this": a body point goes through b, then a.
    const Eigen::Vector3d x = random_vector(rng, 3.0);
    ASSERT_TRUE(near(ab.transform_point(x), a.transform_point(b.transform_point(x)), {1e-12, 1e-12}, 10.0));
    ASSERT_TRUE(near(ab.dual_quaternion().squared_norm(), DualNumber{1.0, 0.0}, {1e-12, 1e-12}, 10.0));
  }
}

TEST(PoseComposition, InverseIsTheInverseTransform) {
  Rng rng(2011);
  for (int i = 0; i < kRandomCases; ++i) {
    const Pose a = random_pose(rng);
    const Pose inv = a.inverse();
    ASSERT_TRUE(near(inv.matrix(), a.matrix().inverse().eval(), {1e-12, 1e-12}, 10.0));
    ASSERT_TRUE(same_pose(a * inv, Pose::identity()));
    ASSERT_TRUE(same_pose(inv * a, Pose::identity()));
    ASSERT_TRUE(near(inv.position(), (-(a.rotation_matrix().transpose() * a.position())).eval(), {1e-12, 1e-12}, 10.0));
    ASSERT_TRUE(near(inv.dual_tensor(), a.dual_tensor().transpose(), {1e-12, 1e-12}, 10.0));
    ASSERT_TRUE(same_pose(inv.inverse(), a));
  }
  EXPECT_TRUE(same_pose(Pose::identity() * Pose::identity(), Pose()));
  EXPECT_TRUE(near(Pose::identity().matrix(), Eigen::Matrix4d::Identity().eval(), {0, 0}));
}

TEST(PoseAction, PointsAndLinesAgreeWithTheDualTensor) {
  Rng rng(2012);
  for (int i = 0; i < kRandomCases; ++i) {
    const Pose pose = random_pose(rng);
    const Eigen::Vector3d x = random_vector(rng, 5.0);
    const Eigen::Vector4d hx = pose.matrix() * Eigen::Vector4d(x.x(), x.y(), x.z(), 1.0);
    ASSERT_TRUE(near(pose.transform_point(x), hx.head<3>().eval(), {1e-12, 1e-12}, 10.0));
    ASSERT_TRUE(
        near(pose.transform_point(x), (pose.rotation_matrix() * x + pose.position()).eval(), {1e-12, 1e-12}, 10.0));
    // A line through body point p along f: its image is the line through the image of p along R f.
    const Eigen::Vector3d p = random_vector(rng, 5.0), f = random_unit_vector(rng);
    const DualVector line{f, p.cross(f)};
    const DualVector got = pose.transform_line(line);
    const Eigen::Vector3d p_world = pose.transform_point(p), f_world = pose.rotation_matrix() * f;
    ASSERT_TRUE(near(got, DualVector{f_world, p_world.cross(f_world)}, {1e-12, 1e-12}, 10.0));
    ASSERT_TRUE(near(got, pose.dual_tensor() * line, {1e-14, 1e-14}, 10.0));
    // The image of a point q on the line lies on the image line: q' x f' = m'.
    const Eigen::Vector3d q = p + uniform(rng, -3, 3) * f;
    ASSERT_TRUE(near(pose.transform_point(q).cross(got.primal), got.dual, {1e-12, 1e-12}, 10.0));
  }
}

TEST(PoseNormalize, ProjectsBackOntoUnitDualQuaternions) {
  Rng rng(2013);
  for (int i = 0; i < 1000; ++i) {
    const Pose pose = random_pose(rng);
    DualQuaternion dq = pose.raw();
    // Perturb off SE(3) without changing the motion: scale both parts, add a component along q_r
    // to the dual part (both are what rounding drift looks like).
    dq.real.coeffs() *= 1.0 + 1e-6;
    dq.dual.coeffs() *= 1.0 + 1e-6;
    dq.dual.coeffs() += 1e-6 * dq.real.coeffs();
    Pose p = Pose::from_dual_quaternion(dq);
    p.normalize();
    const DualQuaternion n = p.raw();
    ASSERT_TRUE(near(n.real.norm(), 1.0, {1e-15, 1e-15}));
    ASSERT_TRUE(near(n.real.coeffs().dot(n.dual.coeffs()), 0.0, {1e-14, 1e-14}, 10.0));
    ASSERT_TRUE(same_pose(p, pose, {1e-13, 1e-13}));
  }
}

}  // namespace
}  // namespace dualpose::test
