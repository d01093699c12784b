/// Edge cases of every conversion: identity, pure translation, the half turn (alpha = pi exactly and
/// pi - 1e-9), tiny angles 1e-12 .. 1e-4 (against long-double expectations, not against the core),
/// translations up to 1e6, the branch singularities of every order, and the rule that a NaN is never
/// produced silently (undefined quantities are nullopt / flagged).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "test_support.hpp"

namespace dualpose::test {
namespace {

using L = long double;
using Vec3L = Eigen::Matrix<long double, 3, 1>;

Vec3L to_l(const Eigen::Vector3d& v) { return v.cast<long double>(); }
Eigen::Vector3d to_d(const Vec3L& v) { return v.cast<double>(); }

/// The unit quaternion of a rotation by `angle` about `axis`, rounded once from long double.
Eigen::Quaterniond exact_quaternion(L angle, const Eigen::Vector3d& axis) {
  const Vec3L u = to_l(axis).normalized();
  const L c = std::cos(angle / 2), s = std::sin(angle / 2);
  return Eigen::Quaterniond(static_cast<double>(c), static_cast<double>(s * u.x()), static_cast<double>(s * u.y()),
                            static_cast<double>(s * u.z()));
}

/// The rotation by pi - delta: w = sin(delta/2) from delta itself (cos(pi/2 - delta/2) in long
/// double would carry an ulp of pi/2, 1e-19, i.e. 2e-11 relative at delta = 1e-8).
Eigen::Quaterniond quaternion_pi_minus(L delta, const Eigen::Vector3d& axis) {
  const Vec3L u = to_l(axis).normalized();
  const L w = std::sin(delta / 2), c = std::cos(delta / 2);
  return Eigen::Quaterniond(static_cast<double>(w), static_cast<double>(c * u.x()), static_cast<double>(c * u.y()),
                            static_cast<double>(c * u.z()));
}

/// Screw parameters and log of the pose (q, rho) in long double, from the stored (double) data:
/// angle 2 atan2(|r|, w), u = r/|r|, d = u.rho, p* = (rho - d u + cot(alpha/2) u x rho)/2.
struct RefScrew {
  double angle, displacement;
  DualVector axis;
  Eigen::Vector3d point;
  DualVector log;
};
RefScrew reference_screw(const Pose& pose) {
  const DualQuaternion dq = pose.dual_quaternion();
  Vec3L r(dq.real.x(), dq.real.y(), dq.real.z());
  const L w = dq.real.w();
  // rho = 2 vec(q_d q_r^*) in long double
  const Eigen::Quaternion<L> qd = dq.dual.cast<long double>(), qr = dq.real.cast<long double>();
  const Vec3L rho = 2.0L * (qd * qr.conjugate()).vec();
  const L sin_x = r.norm();
  const L alpha = 2 * std::atan2(sin_x, w);
  const Vec3L u = r / sin_x;
  const L d = u.dot(rho);
  const Vec3L p = 0.5L * (rho - d * u + (w / sin_x) * u.cross(rho));
  const Vec3L m = p.cross(u);
  RefScrew out{static_cast<double>(alpha), static_cast<double>(d), DualVector{to_d(u), to_d(m)}, to_d(p),
               DualVector{to_d(alpha * u), to_d(d * u + alpha * m)}};
  return out;
}

/// exp(theta u + eps v) as a unit dual quaternion (cos(a_hat/2), sin(a_hat/2) u_hat) in long double,
/// with a_hat = theta + eps d, d = u.v, u_hat = u + eps (v - d u)/theta.
DualQuaternion reference_exp(const DualVector& w) {
  const Vec3L wp = to_l(w.primal), v = to_l(w.dual);
  const L theta = wp.norm();
  const Vec3L u = wp / theta;
  const L d = u.dot(v);
  const Vec3L moment = (v - d * u) / theta;
  const L c = std::cos(theta / 2), s = std::sin(theta / 2);
  const Vec3L real_vec = s * u;
  const Vec3L dual_vec = (d / 2) * c * u + s * moment;
  return {Eigen::Quaterniond(static_cast<double>(c), static_cast<double>(real_vec.x()),
                             static_cast<double>(real_vec.y()), static_cast<double>(real_vec.z())),
          Eigen::Quaterniond(static_cast<double>(-(d / 2) * s), static_cast<double>(dual_vec.x()),
                             static_cast<double>(dual_vec.y()), static_cast<double>(dual_vec.z()))};
}

/// Nothing the pose gives out is NaN/Inf unless it is flagged as absent.
void expect_all_finite(const Pose& pose) {
  EXPECT_TRUE(pose.allFinite());
  EXPECT_TRUE(pose.dual_quaternion().allFinite());
  EXPECT_TRUE(pose.dual_tensor().allFinite());
  EXPECT_TRUE(pose.matrix().allFinite());
  EXPECT_TRUE(pose.position().allFinite());
  const Screw s = screw(pose);
  EXPECT_TRUE(std::isfinite(s.angle));
  EXPECT_TRUE(std::isfinite(s.displacement));
  if (s.axis) {
    EXPECT_TRUE(s.axis->allFinite());
  }
  if (s.point) {
    EXPECT_TRUE(s.point->allFinite());
  }
  if (s.pitch) {
    EXPECT_TRUE(std::isfinite(*s.pitch));
  }
  EXPECT_TRUE(log(pose).allFinite());
  EXPECT_TRUE(pose_from_screw(s).allFinite());
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    for (int k = 0; k < n; ++k) {
      const RodriguesVector r = rodrigues(pose, order, k);
      if (r.singular()) continue;
      EXPECT_TRUE(r.vector->allFinite()) << "n=" << n << " k=" << k;
      EXPECT_TRUE(cayley(*r.vector, order).allFinite()) << "n=" << n << " k=" << k;
      const auto S = tangent_s(*r.vector, order);
      if (S) {
        EXPECT_TRUE(S->allFinite());
      }
      EXPECT_TRUE(tangent_t(*r.vector, order).allFinite()) << "n=" << n << " k=" << k;
    }
  }
}

/// Every branch of every order against the long-double reference, and back through cay_n.
void expect_branches(const Pose& pose, Tol tol, const std::string& what) {
  const DualQuaternion dq = pose.dual_quaternion();
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    for (int k = 0; k < n; ++k) {
      SCOPED_TRACE(what + " n=" + std::to_string(n) + " k=" + std::to_string(k));
      const RodriguesVector r = rodrigues(pose, order, k);
      const auto expected = reference_branch(dq, n, k);
      if (!expected) {
        EXPECT_TRUE(r.singular());
        continue;
      }
      const double vmag = expected->primal.norm();
      if (vmag > 1e14) {  // within rounding of a pole: either answer is acceptable
        if (!r.singular()) {
          EXPECT_TRUE(r.vector->allFinite());
        }
        continue;
      }
      ASSERT_FALSE(r.singular()) << fmt(*expected);
      EXPECT_TRUE(near(*r.vector, *expected, tol, 1.0)) << "dq=" << fmt(dq);
      const double cond = std::max(1.0, (vmag + expected->dual.norm()) / std::max(1.0, pose.position().norm()));
      EXPECT_TRUE(same_pose(cayley(*r.vector, order), pose, {1e-12 * cond, 1e-12 * cond}));
    }
  }
}

// ---- identity ----------------------------------------------------------------------------------

TEST(EdgeIdentity, EveryParameterization) {
  const Pose id = Pose::identity();
  EXPECT_TRUE(near(id.dual_quaternion(), DualQuaternion::identity(), {0, 0}));
  EXPECT_TRUE(near(id.dual_tensor(), DualTensor::identity(), {0, 0}));
  EXPECT_TRUE(near(id.matrix(), Eigen::Matrix4d::Identity().eval(), {0, 0}));
  EXPECT_TRUE(near(id.position(), Eigen::Vector3d::Zero().eval(), {0, 0}));
  const Screw s = screw(id);
  EXPECT_TRUE(s.identity);
  EXPECT_FALSE(s.pure_translation);
  EXPECT_EQ(s.angle, 0.0);
  EXPECT_EQ(s.displacement, 0.0);
  EXPECT_FALSE(s.axis.has_value());
  EXPECT_FALSE(s.point.has_value());
  EXPECT_FALSE(s.pitch.has_value());
  EXPECT_TRUE(same_pose(pose_from_screw(s), id, {0, 0}));
  EXPECT_TRUE(near(log(id), DualVector::zero(), {0, 0}));
  EXPECT_TRUE(same_pose(exp(DualVector::zero()), id, {0, 0}));
  EXPECT_FALSE(screw_from_linear_invariants(id.dual_tensor()).has_value());
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    const RodriguesVector r0 = rodrigues(id, order, 0);
    ASSERT_FALSE(r0.singular());
    EXPECT_TRUE(near(*r0.vector, DualVector::zero(), {0, 0}));
    EXPECT_TRUE(same_pose(cayley(DualVector::zero(), order), id, {0, 0}));
    for (int k = 1; k < n; ++k) {
      EXPECT_TRUE(rodrigues(id, order, k).singular()) << n << " " << k;
    }
  }
  // The identity from every input form.
  EXPECT_TRUE(same_pose(Pose::from_matrix(Eigen::Matrix4d::Identity()), id, {0, 0}));
  EXPECT_TRUE(same_pose(Pose::from_dual_tensor(DualTensor::identity()), id, {0, 0}));
  expect_all_finite(id);
}

// ---- pure translation --------------------------------------------------------------------------

TEST(EdgePureTranslation, UpToAMillionMetres) {
  Rng rng(6001);
  for (double magnitude : {1e-12, 1e-6, 1.0, 1e3, 1e6}) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d rho = magnitude * random_unit_vector(rng);
      SCOPED_TRACE("rho=" + fmt(rho));
      const Pose pose = Pose::from_rotation_position(Eigen::Quaterniond::Identity(), rho);
      EXPECT_TRUE(near(pose.position(), rho, {1e-15, 0}));
      EXPECT_TRUE(near(
          pose.dual_quaternion(),
          DualQuaternion{Eigen::Quaterniond::Identity(), Eigen::Quaterniond(0, rho.x() / 2, rho.y() / 2, rho.z() / 2)},
          {1e-16, 0}));
      EXPECT_TRUE(near(pose.dual_tensor(), dual_tensor_by_hand(Eigen::Matrix3d::Identity(), rho), {1e-15, 0}));
      // screw: angle 0, axis = direction of travel, moment 0, point = origin, pitch empty
      const Screw s = screw(pose);
      EXPECT_TRUE(s.pure_translation);
      EXPECT_FALSE(s.identity);
      EXPECT_EQ(s.angle, 0.0);
      EXPECT_TRUE(near(s.displacement, rho.norm(), {1e-15, 0}));
      ASSERT_TRUE(s.axis && s.point);
      EXPECT_TRUE(near(*s.axis, DualVector{rho.normalized(), Eigen::Vector3d::Zero()}, {1e-15, 0}));
      EXPECT_TRUE(near(*s.point, Eigen::Vector3d::Zero().eval(), {0, 0}));
      EXPECT_FALSE(s.pitch.has_value());
      EXPECT_TRUE(same_pose(pose_from_screw(s), pose, {1e-15, 0}));
      // exponential: eps rho, exactly
      EXPECT_TRUE(near(log(pose), DualVector{Eigen::Vector3d::Zero(), rho}, {1e-15, 0}));
      EXPECT_TRUE(near(exp(DualVector{Eigen::Vector3d::Zero(), rho}).position(), rho, {1e-15, 0}));
      EXPECT_TRUE(near(exp(DualVector{Eigen::Vector3d::Zero(), rho}).rotation_matrix(),
                       Eigen::Matrix3d::Identity().eval(), {0, 0}));
      // Rodrigues: v_0 = eps rho/(2n), the other branches undefined
      for (int n = 1; n <= kMaxTestedOrder; ++n) {
        const CayleyOrder order(n);
        const RodriguesVector r = rodrigues(pose, order, 0);
        ASSERT_FALSE(r.singular());
        EXPECT_TRUE(near(*r.vector, DualVector{Eigen::Vector3d::Zero(), rho / (2.0 * n)}, {1e-15, 0}));
        EXPECT_TRUE(same_pose(cayley(*r.vector, order), pose, {1e-15, 0}));
        for (int k = 1; k < n; ++k) {
          EXPECT_TRUE(rodrigues(pose, order, k).singular());
        }
        const auto S = tangent_s(*r.vector, order);
        ASSERT_TRUE(S.has_value());
        EXPECT_TRUE(near(*S * tangent_t(*r.vector, order), DualTensor::identity(), {1e-15, 1e-15 * magnitude}));
      }
      // Round trips through the matrix and the dual tensor.
      EXPECT_TRUE(same_pose(Pose::from_matrix(pose.matrix()), pose, {1e-15, 0}));
      EXPECT_TRUE(same_pose(Pose::from_dual_tensor(pose.dual_tensor()), pose, {1e-15, 0}));
      expect_all_finite(pose);
    }
  }
}

// ---- the half turn -------------------------------------------------------------------------------

TEST(EdgeHalfTurn, ExactlyPi) {
  Rng rng(6010);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d u = random_unit_vector(rng);
    const Eigen::Vector3d rho = random_vector(rng, i < 25 ? 5.0 : 1e6);
    SCOPED_TRACE("u=" + fmt(u) + " rho=" + fmt(rho));
    const Pose pose = Pose::from_rotation_position(Eigen::Quaterniond(0.0, u.x(), u.y(), u.z()), rho);
    const Screw s = screw(pose);
    EXPECT_EQ(s.angle, kPi);
    ASSERT_TRUE(s.axis && s.point && s.pitch);
    // The axis is +-u (both are the same half turn); p* = rho_perp / 2.
    const double sign = s.axis->primal.dot(u) < 0 ? -1.0 : 1.0;
    EXPECT_TRUE(near(s.axis->primal, (sign * u).eval(), {1e-15, 1e-15}));
    EXPECT_TRUE(near(s.displacement, sign * u.dot(rho), {1e-15, 1e-15}, rho.norm()));
    EXPECT_TRUE(near(*s.point, (0.5 * (rho - u.dot(rho) * u)).eval(), {1e-15, 1e-15}, rho.norm()));
    EXPECT_TRUE(near(*s.pitch, s.displacement / kPi, {1e-15, 0}));
    EXPECT_TRUE(same_pose(pose_from_screw(s), pose, {1e-14, 1e-14}));
    // log = pi u_hat scaled; exp(log) = pose; the 4x4 exp agrees.
    const RefScrew ref = reference_screw(pose);
    EXPECT_TRUE(near(log(pose), ref.log, {1e-14, 1e-14}, 1.0));
    EXPECT_TRUE(same_pose(exp(log(pose)), pose, {1e-14, 1e-14}));
    // Branches: 2k + 1 = n singular (n = 1 at k = 0: the Gibbs vector is infinite), the others exact.
    expect_branches(pose, {1e-12, 1e-12}, "half turn");
    EXPECT_FALSE(screw_from_linear_invariants(pose.dual_tensor()).has_value());
    expect_all_finite(pose);
  }
  // Built the usual ways (w = 6e-17 from AngleAxis, w = 0 from a rotation matrix): same answers.
  const Eigen::Vector3d u = Eigen::Vector3d(1, -2, 2) / 3.0;
  const Eigen::Vector3d rho(0.3, 0.2, -0.1);
  const Pose from_aa = Pose::from_rotation_position(Eigen::Quaterniond(Eigen::AngleAxisd(kPi, u)), rho);
  const Pose from_m = Pose::from_rotation_matrix_position(2.0 * u * u.transpose() - Eigen::Matrix3d::Identity(), rho);
  for (const Pose& p : {from_aa, from_m}) {
    EXPECT_TRUE(near(screw(p).angle, kPi, {1e-15, 1e-15}));
    EXPECT_TRUE(rodrigues(p, CayleyOrder(1)).singular());
    EXPECT_TRUE(rodrigues(p, CayleyOrder(3), 1).singular());
    EXPECT_FALSE(rodrigues(p, CayleyOrder(2)).singular());
    EXPECT_TRUE(near(rodrigues(p, CayleyOrder(2)).vector->primal.norm(), 1.0, {1e-15, 1e-15}));  // MRP: tan(pi/4)
    expect_all_finite(p);
  }
}

TEST(EdgeHalfTurn, PiMinusOneNanoradian) {
  Rng rng(6011);
  const L delta = 1e-9L, alpha = 3.141592653589793238462643383279502884L - delta;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d u = random_unit_vector(rng), rho = random_vector(rng, i < 25 ? 5.0 : 1e6);
    SCOPED_TRACE("u=" + fmt(u) + " rho=" + fmt(rho));
    const Pose pose = Pose::from_rotation_position(quaternion_pi_minus(delta, u), rho);
    const RefScrew ref = reference_screw(pose);
    const Screw s = screw(pose);
    EXPECT_TRUE(near(s.angle, static_cast<double>(alpha), {1e-15, 1e-15}));
    EXPECT_TRUE(near(s.angle, ref.angle, {1e-15, 1e-15}));
    ASSERT_TRUE(s.axis && s.point);
    EXPECT_TRUE(near(*s.axis, ref.axis, {1e-13, 1e-13}, 1.0));
    EXPECT_TRUE(near(*s.point, ref.point, {1e-13, 1e-13}, 1.0));
    EXPECT_TRUE(near(s.displacement, ref.displacement, {1e-13, 1e-13}, 1.0));
    EXPECT_TRUE(same_pose(pose_from_screw(s), pose, {1e-13, 1e-13}));
    EXPECT_TRUE(near(log(pose), ref.log, {1e-13, 1e-13}, 1.0));
    EXPECT_TRUE(same_pose(exp(log(pose)), pose, {1e-13, 1e-13}));
    // The Gibbs vector is ~2e9 long here, but defined: it must be exact, not just finite.
    const RodriguesVector gibbs = rodrigues(pose, CayleyOrder(1));
    ASSERT_FALSE(gibbs.singular());
    EXPECT_TRUE(near(gibbs.vector->primal.norm(), static_cast<double>(1.0L / std::tan(delta / 2)), {1e-14, 0}));
    expect_branches(pose, {1e-12, 1e-12}, "pi - 1e-9");
    expect_all_finite(pose);
  }
}

// ---- tiny angles ---------------------------------------------------------------------------------

TEST(EdgeTinyAngles, EveryConversionIsStillExact) {
  Rng rng(6020);
  for (L alpha : {1e-12L, 1e-11L, 1e-10L, 1e-9L, 1e-8L, 1e-7L, 1e-6L, 1e-5L, 1e-4L, 1.99e-4L, 2.01e-4L, 1e-3L}) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d u = random_unit_vector(rng), rho = random_vector(rng, i < 10 ? 3.0 : 1e6);
      SCOPED_TRACE("alpha=" + fmt(static_cast<double>(alpha)) + " u=" + fmt(u) + " rho=" + fmt(rho));
      const Pose pose = Pose::from_rotation_position(exact_quaternion(alpha, u), rho);
      const RefScrew ref = reference_screw(pose);
      // screw: the angle to full relative precision, the axis point (~ |rho|/alpha) relative to itself
      const Screw s = screw(pose);
      ASSERT_TRUE(s.axis && s.point && s.pitch);
      EXPECT_FALSE(s.identity || s.pure_translation);
      EXPECT_TRUE(near(s.angle, static_cast<double>(alpha), {1e-14, 0}));
      EXPECT_TRUE(near(s.angle, ref.angle, {1e-15, 0}));
      EXPECT_TRUE(near(s.displacement, ref.displacement, {1e-13, 1e-13}, rho.norm()));
      EXPECT_TRUE(near(*s.axis, ref.axis, {1e-12, 1e-12}, 1.0));
      EXPECT_TRUE(near(*s.point, ref.point, {1e-12, 1e-12}));
      EXPECT_TRUE(near(*s.pitch, ref.displacement / ref.angle, {1e-12, 0}));
      EXPECT_TRUE(same_pose(pose_from_screw(s), pose, {1e-12, 1e-12}));
      // exponential: log to full precision (no 1/alpha anywhere), exp back exact
      const DualVector w = log(pose);
      EXPECT_TRUE(near(w.primal, ref.log.primal, {1e-14, 0}));
      EXPECT_TRUE(near(w.dual, ref.log.dual, {1e-14, 1e-300}));
      EXPECT_TRUE(same_pose(exp(w), pose, {1e-15, 1e-15}));
      EXPECT_TRUE(near(exp(w).dual_quaternion(), reference_exp(w), {1e-15, 1e-300}, 1.0));
      // exp of a tiny twist directly, against the long-double closed form
      const DualVector tw{static_cast<double>(alpha) * u, random_vector(rng, 2.0)};
      EXPECT_TRUE(near(exp(tw).dual_quaternion(), reference_exp(tw), {1e-15, 1e-300}, 1.0)) << fmt(tw);
      EXPECT_TRUE(near(log(exp(tw)), tw, {1e-14, 1e-300}, 1.0)) << fmt(tw);
      // matrix and dual tensor round trips
      EXPECT_TRUE(same_pose(Pose::from_matrix(pose.matrix()), pose, {1e-15, 1e-15}));
      EXPECT_TRUE(same_pose(Pose::from_dual_tensor(pose.dual_tensor()), pose, {1e-15, 1e-15}));
      EXPECT_TRUE(near(Pose::from_matrix(pose.matrix()).rotation().vec(), pose.rotation().vec(), {1e-14, 0}));
      // Rodrigues, every branch (the 2k = n branch is next to its pole here and ~ 2n/alpha long)
      expect_branches(pose, {1e-12, 1e-12}, "tiny");
      expect_all_finite(pose);
    }
  }
}

// ---- large translations ---------------------------------------------------------------------------

TEST(EdgeLargeTranslations, RoundTripsRelativeToTheTranslation) {
  Rng rng(6030);
  for (double magnitude : {1e3, 1e4, 1e5, 1e6}) {
    const PoseSampler sampler{0.01, kPi - 0.01, magnitude};
    for (int i = 0; i < kRandomCases / 20; ++i) {
      const Pose pose = sampler(rng);
      const double scale = pose.position().norm();
      const Tol tol{1e-12, 1e-12 * scale};
      EXPECT_TRUE(same_pose(Pose::from_matrix(pose.matrix()), pose, tol));
      EXPECT_TRUE(same_pose(Pose::from_dual_tensor(pose.dual_tensor()), pose, tol));
      EXPECT_TRUE(same_pose(pose_from_screw(screw(pose)), pose, tol));
      EXPECT_TRUE(same_pose(exp(log(pose)), pose, tol));
      const RefScrew ref = reference_screw(pose);
      EXPECT_TRUE(near(log(pose), ref.log, {1e-12, 1e-12}, scale));
      for (int n = 1; n <= kMaxTestedOrder; ++n) {
        const auto v = rodrigues(pose, CayleyOrder(n)).vector;
        ASSERT_TRUE(v.has_value());
        EXPECT_TRUE(same_pose(cayley(*v, CayleyOrder(n)), pose, tol)) << n;
      }
    }
  }
}

// ---- branch singularities of every order -----------------------------------------------------------

TEST(EdgeBranchSingularities, ApproachingEveryPole) {
  // Odd n: branch (n-1)/2 has its pole at the half turn; even n: branch n/2 at zero rotation.
  // Next to the pole the branch is defined, finite and exact; at it, it is reported singular.
  Rng rng(6040);
  for (L delta : {1e-2L, 1e-4L, 1e-6L, 1e-8L, 1e-10L, 1e-12L}) {
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector3d u = random_unit_vector(rng), rho = random_vector(rng, 3.0);
      const Pose near_half = Pose::from_rotation_position(quaternion_pi_minus(delta, u), rho);
      const Pose near_zero = Pose::from_rotation_position(exact_quaternion(delta, u), rho);
      expect_branches(near_half, {1e-12, 1e-12}, "pi - " + fmt(static_cast<double>(delta)));
      expect_branches(near_zero, {1e-12, 1e-12}, "zero + " + fmt(static_cast<double>(delta)));
      // And against eq. 4 from the angle itself: tan((alpha + 2k pi)/(2n)) u, i.e.
      // cot(delta/(2n)) u at alpha = pi - delta (2k + 1 = n), -cot(delta/(2n)) u at alpha = delta (2k = n).
      for (int n = 1; n <= kMaxTestedOrder; ++n) {
        const CayleyOrder order(n);
        const int k = n / 2;
        const Pose& p = n % 2 ? near_half : near_zero;
        const L t = (n % 2 ? 1.0L : -1.0L) / std::tan(delta / (2 * n));
        const auto v = rodrigues(p, order, k).vector;
        ASSERT_TRUE(v.has_value()) << "n=" << n << " delta=" << fmt(static_cast<double>(delta));
        EXPECT_TRUE(near(v->primal, to_d(t * to_l(u)), {1e-13, 0}))
            << "n=" << n << " delta=" << fmt(static_cast<double>(delta));
      }
    }
  }
}

// ---- no silent NaN -------------------------------------------------------------------------------

/// cay_n(v) = (1, v)^n / |(1, v)^n| as a unit dual quaternion, by repeated dual-quaternion products
/// in long double (range 1e4932: no overflow for |v| up to 1e150, n <= 8).
DualQuaternion reference_cayley(const DualVector& v, int n) {
  using Q = Eigen::Quaternion<long double>;
  const Q a0(1.0L, v.primal.x(), v.primal.y(), v.primal.z()), b0(0.0L, v.dual.x(), v.dual.y(), v.dual.z());
  Q a(1.0L, 0, 0, 0), b(0.0L, 0, 0, 0);
  for (int i = 0; i < n; ++i) {
    const Q na = a * a0;
    Q nb = a * b0;
    nb.coeffs() += (b * a0).coeffs();
    a = na;
    b = nb;
  }
  const long double norm = a.norm(), ab = a.coeffs().dot(b.coeffs());
  const Eigen::Matrix<long double, 4, 1> real = a.coeffs() / norm;
  const Eigen::Matrix<long double, 4, 1> dual = b.coeffs() / norm - a.coeffs() * (ab / (norm * norm * norm));
  DualQuaternion out;
  out.real.coeffs() = real.cast<double>();
  out.dual.coeffs() = dual.cast<double>();
  return out.canonical();
}

TEST(EdgeNoSilentNaN, CayleyOfHugeVectorsIsExact) {
  // A huge v is a rotation by nearly 2n atan(inf) = n pi: defined, and cay_n must say so.
  Rng rng(6051);
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    for (double r : {1e6, 1e8 * (1 - 1e-12), 1e8 * (1 + 1e-12), 1e10, 1e15, 1e20, 1e40, 1e80, 1e150}) {
      const DualVector v{r * random_unit_vector(rng), random_vector(rng, 1.0)};
      SCOPED_TRACE("n=" + std::to_string(n) + " |v|=" + fmt(r));
      const DualQuaternion expected = reference_cayley(v, n);
      const DualQuaternion got = cayley(v, order).dual_quaternion();
      // The dual part scales like |v_dual|/|v|; compare up to the overall sign at w ~ 0.
      const double sign = got.real.coeffs().dot(expected.real.coeffs()) < 0 ? -1.0 : 1.0;
      const DualQuaternion signed_got{Eigen::Quaterniond(sign * got.real.coeffs()),
                                      Eigen::Quaterniond(sign * got.dual.coeffs())};
      EXPECT_TRUE(near(signed_got, expected, {1e-12, 1e-300}, 1.0));
      const DualTensor T = tangent_t(v, order);
      EXPECT_TRUE(T.allFinite());
      // T is the inverse of S, which grows like s: |T| -> 0, never NaN.
      EXPECT_LT(T.primal.cwiseAbs().maxCoeff(), 10.0 * n * n / r);
    }
  }
}

TEST(EdgeNoSilentNaN, HugeAndTinyDualVectors) {
  // cay_n and T are defined for every finite v; S is flagged (nullopt) where it is not.
  Rng rng(6050);
  for (int n = 1; n <= kMaxTestedOrder; ++n) {
    const CayleyOrder order(n);
    for (double r : {0.0, 1e-300, 1e-150, 1e-20, 1e-8, 1.0, 1e8, 1e15, 1e20, 1e40, 1e80, 1e150}) {
      const DualVector v{r * random_unit_vector(rng), random_vector(rng, 1.0)};
      SCOPED_TRACE("n=" + std::to_string(n) + " |v|=" + fmt(r));
      const Pose p = cayley(v, order);
      EXPECT_TRUE(p.allFinite()) << fmt(p.raw());
      EXPECT_TRUE(cayley_tensor(v, order).allFinite());
      EXPECT_TRUE(tangent_t(v, order).allFinite());
      const auto S = tangent_s(v, order);
      if (S) {
        EXPECT_TRUE(S->allFinite());
      }
      // (|v| = 1 is a singular point of S for n = 4 and 8: q_n(1) = 0.)
      if (r <= 1e15 && r != 1.0) {
        EXPECT_TRUE(S.has_value());
      }
    }
  }
  // The exponential of huge and tiny twists.
  for (double r : {0.0, 1e-300, 1e-20, 1e-8, 1.0, 1e3, 1e8}) {
    const DualVector w{r * random_unit_vector(rng), random_vector(rng, 1e3)};
    EXPECT_TRUE(exp(w).allFinite()) << fmt(w);
    EXPECT_TRUE(log(exp(w)).allFinite()) << fmt(w);
  }
  // Denormal rotations: the screw's zero-rotation test is exact, so a 1e-300 rotation is a rotation.
  const Pose denormal = Pose::from_rotation_position(Eigen::Quaterniond(1.0, 1e-300, 0, 0), Eigen::Vector3d(1, 2, 3));
  expect_all_finite(denormal);
}

}  // namespace
}  // namespace dualpose::test
