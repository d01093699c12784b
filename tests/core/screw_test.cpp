/// Screw parameters (Angeles section 1.3) and the twist from point velocities (section 1.4):
/// Example 1 (the cube) and Example 2 (the triangular plate) from seed_examples.jsonl together with
/// the closed-form values of docs/math.md §Worked examples, the linear invariants, screw_from_linear_invariants vs
/// screw() on random poses, least squares with more points and noise, degenerate point sets.

#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"

namespace dualpose::test {
namespace {

nlohmann::json seed_example(int index) {
  const auto lines = read_jsonl(vectors_path("seed_examples.jsonl"));
  EXPECT_EQ(lines.size(), 2u);
  return lines.at(index).value;
}

// ---- Example 1: the cube ---------------------------------------------------------------------

TEST(SeedExample1, CubeScrewFromTheFile) {
  const nlohmann::json j = seed_example(0);
  const DualTensor qh = json_dual_tensor(j.at("dual_tensor"));
  const nlohmann::json& e = j.at("expect");
  const Pose pose = Pose::from_dual_tensor(qh);
  EXPECT_TRUE(near(pose.dual_tensor(), qh, {1e-15, 1e-15}, 1.0));
  const Screw s = screw(pose);
  ASSERT_TRUE(s.axis && s.point && s.pitch);
  EXPECT_FALSE(s.identity || s.pure_translation);
  EXPECT_TRUE(near(s.angle, e.at("rotation_angle").get<double>(), kVectorTol));
  EXPECT_TRUE(near(s.displacement, e.at("displacement").get<double>(), kVectorTol));
  EXPECT_TRUE(near(*s.axis, json_dual_vector(e.at("axis")), kVectorTol));
  EXPECT_TRUE(near(*s.point, json_vec3(e.at("point")), kVectorTol));
  EXPECT_TRUE(near(*s.pitch, e.at("displacement").get<double>() / e.at("rotation_angle").get<double>(), kVectorTol));
  EXPECT_TRUE(near(pose.position(), json_vec3(e.at("position")), kVectorTol));
  EXPECT_TRUE(near(pose.dual_quaternion(), json_dual_quaternion(e.at("dual_quaternion")), kVectorTol));
}

TEST(SeedExample1, CubeClosedFormValues) {
  // docs/math.md §Worked examples: angle 120 deg, d = 2/sqrt(3), e_hat = sqrt(3)/3 [1,-1,-1] + eps sqrt(3)/9 [-1,4,-5],
  // p* = 1/3 [3,2,1], rho = [2,1,-1]; dual quaternion (0.5,0.5,-0.5,-0.5) + eps (-0.5,0,0.5,-1).
  const DualTensor qh = json_dual_tensor(seed_example(0).at("dual_tensor"));
  const Pose pose = Pose::from_dual_tensor(qh);
  const Screw s = screw(pose);
  const double r3 = std::sqrt(3.0);
  const Tol tight{1e-14, 1e-15};
  EXPECT_TRUE(near(s.angle, 2.0 * kPi / 3.0, tight));
  EXPECT_TRUE(near(s.displacement, 2.0 / r3, tight));
  EXPECT_TRUE(
      near(*s.axis, DualVector{r3 / 3.0 * Eigen::Vector3d(1, -1, -1), r3 / 9.0 * Eigen::Vector3d(-1, 4, -5)}, tight));
  EXPECT_TRUE(near(*s.point, Eigen::Vector3d(1.0, 2.0 / 3.0, 1.0 / 3.0), tight));
  EXPECT_TRUE(near(pose.position(), Eigen::Vector3d(2, 1, -1), tight));
  EXPECT_TRUE(near(pose.dual_quaternion(),
                   DualQuaternion{Eigen::Quaterniond(0.5, 0.5, -0.5, -0.5), Eigen::Quaterniond(-0.5, 0, 0.5, -1)},
                   tight));
  // The axis point lies on the axis and the screw rebuilds the given tensor.
  EXPECT_TRUE(near(s.point->cross(s.axis->primal), s.axis->dual, tight));
  EXPECT_TRUE(near(pose_from_screw(s).dual_tensor(), qh, {1e-14, 1e-14}, 1.0));
}

TEST(SeedExample1, CubeLinearInvariants) {
  const DualTensor qh = json_dual_tensor(seed_example(0).at("dual_tensor"));
  // vect(Qh) = 1/2 [1,-1,-1] + eps 1/2 [-1,2,-1], tr(Qh) = 0 - 2 eps
  EXPECT_TRUE(
      near(qh.vector(), DualVector{0.5 * Eigen::Vector3d(1, -1, -1), 0.5 * Eigen::Vector3d(-1, 2, -1)}, {0, 0}));
  EXPECT_TRUE(near(qh.trace(), DualNumber{0.0, -2.0}, {0, 0}));
  // |vect(Qh)| = sqrt(3)/2 - eps sqrt(3)/3 (= sin(a_hat) for a unit axis)
  const double r3 = std::sqrt(3.0);
  EXPECT_TRUE(near(sqrt(dot(qh.vector(), qh.vector())), DualNumber{r3 / 2.0, -r3 / 3.0}, {1e-15, 1e-15}));
  const auto inv = screw_from_linear_invariants(qh);
  ASSERT_TRUE(inv.has_value());
  EXPECT_TRUE(near(inv->angle, DualNumber{2.0 * kPi / 3.0, 2.0 / r3}, {1e-14, 1e-14}));
  EXPECT_TRUE(near(inv->axis, DualVector{r3 / 3.0 * Eigen::Vector3d(1, -1, -1), r3 / 9.0 * Eigen::Vector3d(-1, 4, -5)},
                   {1e-14, 1e-14}));
  // The orthogonal dual tensor is unimodular: det = 1 + eps 0.
  EXPECT_TRUE(near(qh.determinant(), DualNumber{1.0, 0.0}, {0, 0}));
}

// ---- screw() on random poses ------------------------------------------------------------------

TEST(Screw, PropertiesOnRandomPoses) {
  Rng rng(5001);
  const PoseSampler sampler{1e-3, kPi, 10.0};
  for (int i = 0; i < kRandomCases; ++i) {
    const Pose pose = sampler(rng);
    const Screw s = screw(pose);
    ASSERT_TRUE(s.axis && s.point && s.pitch);
    const Eigen::Vector3d u = s.axis->primal, m = s.axis->dual, p = *s.point;
    const Eigen::Vector3d rho = pose.position();
    const Eigen::Matrix3d R = pose.rotation_matrix();
    const double scale = std::max(1.0, rho.norm() / std::max(s.angle, 1e-3));
    ASSERT_GE(s.angle, 0.0);
    ASSERT_LE(s.angle, kPi);
    ASSERT_TRUE(near(u.norm(), 1.0, {1e-15, 1e-15}));
    ASSERT_TRUE(near(u.dot(m), 0.0, {1e-12, 1e-12}, scale));  // a Pluecker line
    ASSERT_TRUE(near(p.dot(u), 0.0, {1e-12, 1e-12}, scale));  // p* is the closest point
    ASSERT_TRUE(near(p.cross(u), m, {1e-12, 1e-12}, scale));  // on the axis
    ASSERT_TRUE(near(s.displacement, u.dot(rho), {1e-13, 1e-13}, scale));
    ASSERT_TRUE(near(*s.pitch, s.displacement / s.angle, {1e-15, 0}));
    // Rotation about u by alpha (sin alpha >= 0 convention): R u = u and R = AngleAxis(alpha, u).
    ASSERT_TRUE(near(R, Eigen::AngleAxisd(s.angle, u).toRotationMatrix(), {1e-13, 1e-13}, 1.0));
    // Mozzi-Chasles: the axis points slide along the axis by d: R p* + rho = p* + d u.
    ASSERT_TRUE(near((R * p + rho).eval(), (p + s.displacement * u).eval(), {1e-12, 1e-12}, scale));
  }
}

TEST(Screw, LinearInvariantsAgreeWithScrewOnRandomPoses) {
  Rng rng(5002);
  const PoseSampler sampler{0.01, kPi - 0.01, 10.0};
  for (int i = 0; i < kRandomCases; ++i) {
    const Pose pose = sampler(rng);
    const DualTensor rh = pose.dual_tensor();
    const Screw s = screw(pose);
    const auto inv = screw_from_linear_invariants(rh);
    ASSERT_TRUE(inv.has_value());
    // vect(Rh) = sin(a_hat) u_hat and tr(Rh) = 1 + 2 cos(a_hat) (Angeles section 1.3.3)
    const DualNumber a{s.angle, s.displacement};
    ASSERT_TRUE(near(rh.vector(), sin(a) * *s.axis, {1e-12, 1e-12}, 10.0));
    ASSERT_TRUE(near(rh.trace(), DualNumber(1.0) + DualNumber(2.0) * cos(a), {1e-12, 1e-12}, 10.0));
    // The invariants' conditioning degrades like 1/sin(alpha) at both ends.
    const double cond = 1.0 / std::sin(s.angle);
    ASSERT_TRUE(near(inv->angle.re, s.angle, {1e-13 * cond, 1e-13 * cond}));
    ASSERT_TRUE(near(inv->angle.du, s.displacement, {1e-12 * cond, 1e-12 * cond}, 10.0));
    ASSERT_TRUE(near(inv->axis, *s.axis, {1e-12 * cond, 1e-12 * cond}, 10.0 * cond));
  }
  // Undefined where sin(alpha) = 0: identity, pure translation, half turn.
  EXPECT_FALSE(screw_from_linear_invariants(Pose::identity().dual_tensor()).has_value());
  EXPECT_FALSE(screw_from_linear_invariants(
                   Pose::from_rotation_position(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 2, 3)).dual_tensor())
                   .has_value());
  EXPECT_FALSE(screw_from_linear_invariants(
                   Pose::from_rotation_position(Eigen::Quaterniond(0, 0, 0, 1), Eigen::Vector3d(1, 2, 3)).dual_tensor())
                   .has_value());
}

// ---- Example 2: the triangular plate ------------------------------------------------------------

Eigen::Matrix3Xd columns(const nlohmann::json& rows) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = json_vec3(rows.at(i));
  return m;
}

TEST(SeedExample2, PlateTwistFromThreePointVelocities) {
  const nlohmann::json j = seed_example(1);
  const Eigen::Matrix3Xd points = columns(j.at("points")), velocities = columns(j.at("velocities"));
  const auto twist = twist_from_point_velocities(points, velocities);
  ASSERT_TRUE(twist.has_value());
  EXPECT_TRUE(near(*twist, json_dual_vector(j.at("expect").at("twist")), kVectorTol));
  // docs/math.md §Worked examples: w = 1/2 [-1, sqrt(2), 0], v0 = (12 - sqrt(3))/12 [0, 0, 1]
  const double r2 = std::sqrt(2.0), r3 = std::sqrt(3.0);
  EXPECT_TRUE(near(*twist, DualVector{0.5 * Eigen::Vector3d(-1, r2, 0), (12 - r3) / 12 * Eigen::Vector3d(0, 0, 1)},
                   {1e-14, 1e-14}));
  // Every point velocity is reproduced: p_dot = v0 + w x p.
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE(
        near((twist->dual + twist->primal.cross(points.col(i))).eval(), velocities.col(i).eval(), {1e-14, 1e-14}));

  const auto isa = instant_screw_axis(*twist);
  ASSERT_TRUE(isa.has_value());
  EXPECT_TRUE(near(isa->point, json_vec3(j.at("expect").at("isa_point")), kVectorTol));
  // p* = (12 - sqrt(3))/18 [sqrt(2), 1, 0]; the axis is along w; pitch w.v0/|w|^2 = 0 (w is horizontal).
  EXPECT_TRUE(near(isa->point, ((12 - r3) / 18 * Eigen::Vector3d(r2, 1, 0)).eval(), {1e-14, 1e-14}));
  EXPECT_TRUE(near(isa->direction, (Eigen::Vector3d(-1, r2, 0) / r3).eval(), {1e-15, 1e-15}));
  EXPECT_TRUE(near(isa->pitch, 0.0, {0, 1e-15}));
}

TEST(PointVelocities, LeastSquaresWithMorePointsAndNoise) {
  Rng rng(5010);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int count = 3 + static_cast<int>(rng() % 40);
    const DualVector twist{random_vector(rng, 2.0), random_vector(rng, 2.0)};
    Eigen::Matrix3Xd points(3, count), velocities(3, count), noisy(3, count);
    for (int i = 0; i < count; ++i) {
      points.col(i) = random_vector(rng, 1.0);
      velocities.col(i) = twist.dual + twist.primal.cross(points.col(i));
    }
    // Exact data: the twist is recovered to rounding.
    const auto exact = twist_from_point_velocities(points, velocities);
    ASSERT_TRUE(exact.has_value()) << count;
    ASSERT_TRUE(near(*exact, twist, {1e-11, 1e-11}, 1.0)) << count;
    // Noisy data (sigma = 1e-6): the least-squares twist is within a few sigma, and it is the
    // least-squares solution: the residual is orthogonal to the columns (normal equations).
    const double sigma = 1e-6;
    for (int i = 0; i < count; ++i)
      noisy.col(i) = velocities.col(i) + sigma * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const auto fit = twist_from_point_velocities(points, noisy);
    ASSERT_TRUE(fit.has_value());
    if (count >= 10) {
      ASSERT_TRUE(near(*fit, twist, {0, 50 * sigma})) << count;
    }
    Eigen::MatrixXd a(3 * count, 6);
    Eigen::VectorXd r(3 * count);
    for (int i = 0; i < count; ++i) {
      a.block<3, 3>(3 * i, 0) = -skew(points.col(i));
      a.block<3, 3>(3 * i, 3).setIdentity();
      r.segment<3>(3 * i) = noisy.col(i) - (fit->dual + fit->primal.cross(points.col(i)));
    }
    ASSERT_LT((a.transpose() * r).cwiseAbs().maxCoeff(), 1e-12) << count;
  }
}

TEST(PointVelocities, DegeneratePointSetsGiveNothing) {
  Rng rng(5011);
  const DualVector twist{Eigen::Vector3d(0.3, -1, 2), Eigen::Vector3d(1, 0.5, -0.2)};
  const auto velocities_of = [&](const Eigen::Matrix3Xd& pts) {
    Eigen::Matrix3Xd v(3, pts.cols());
    for (Eigen::Index i = 0; i < pts.cols(); ++i) v.col(i) = twist.dual + twist.primal.cross(pts.col(i));
    return v;
  };
  for (int trial = 0; trial < 100; ++trial) {
    // Collinear points (any number): rotation about the line is unobservable.
    const int count = 3 + trial % 10;
    const Eigen::Vector3d a = random_vector(rng, 5.0), d = random_unit_vector(rng);
    Eigen::Matrix3Xd line(3, count);
    for (int i = 0; i < count; ++i) line.col(i) = a + uniform(rng, -3, 3) * d;
    EXPECT_FALSE(twist_from_point_velocities(line, velocities_of(line)).has_value()) << "collinear, " << count;
    // Three points of which two coincide: collinear too.
    Eigen::Matrix3Xd twin(3, 3);
    twin << a, a, a + d;
    EXPECT_FALSE(twist_from_point_velocities(twin, velocities_of(twin)).has_value());
  }
  // Fewer than three points, mismatched sizes.
  Eigen::Matrix3Xd two(3, 2);
  two << Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0);
  EXPECT_FALSE(twist_from_point_velocities(two, velocities_of(two)).has_value());
  Eigen::Matrix3Xd three(3, 3);
  three << Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0);
  EXPECT_TRUE(twist_from_point_velocities(three, velocities_of(three)).has_value());
  EXPECT_FALSE(twist_from_point_velocities(three, velocities_of(two)).has_value());
  // A pure translation has no instant screw axis.
  EXPECT_FALSE(instant_screw_axis(DualVector{Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 2, 3)}).has_value());
}

TEST(PointVelocities, InstantScrewAxisOfRandomTwists) {
  Rng rng(5012);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d u = random_unit_vector(rng), p0 = random_vector(rng, 3.0);
    const double omega = uniform(rng, 0.1, 3.0), pitch = uniform(rng, -2.0, 2.0);
    // A screw motion about the line (u through p0) with this rate and pitch: w = omega u,
    // v0 = p0 x w... the velocity of the origin point is w x (0 - p0) + pitch w.
    const Eigen::Vector3d w = omega * u;
    const DualVector twist{w, w.cross(-p0) + pitch * w};
    const auto isa = instant_screw_axis(twist);
    ASSERT_TRUE(isa.has_value());
    const Eigen::Vector3d closest = p0 - p0.dot(u) * u;
    ASSERT_TRUE(near(isa->direction, u, {1e-15, 1e-15}));
    ASSERT_TRUE(near(isa->point, closest, {1e-13, 1e-13}, 1.0));
    ASSERT_TRUE(near(isa->pitch, pitch, {1e-13, 1e-13}));
  }
}

}  // namespace
}  // namespace dualpose::test
