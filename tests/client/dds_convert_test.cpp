// Wire <-> core conversions: exact copies, row-major tensors, NaN for the JSON nulls.
#include "dds/convert.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace dualpose;

namespace {

Pose random_pose(std::mt19937& rng) {
  std::normal_distribution<double> n;
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return Pose::from_rotation_position(q.normalized(), Eigen::Vector3d(n(rng), n(rng), n(rng)));
}

TEST(Convert, KeysAreBoundedAt63Bytes) {
  char key[64];
  EXPECT_TRUE(dds::set_key(key, std::string(63, 'a')));
  EXPECT_EQ(dds::key_view(key), std::string(63, 'a'));
  EXPECT_FALSE(dds::set_key(key, std::string(64, 'b')));
  EXPECT_EQ(dds::key_view(key), std::string(63, 'a'));  // untouched
  EXPECT_TRUE(dds::set_key(key, ""));
  EXPECT_EQ(dds::key_view(key), "");
}

TEST(Convert, TwistRoundTripsAndBadFrameIsRefused) {
  const TwistSample s{123456789, 42, Frame::Body, DualVector{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(-4, 5, -6)}};
  dualpose_msg_Twist msg{};
  dds::to_wire(s, msg);
  EXPECT_EQ(msg.frame, dualpose_msg_BODY);
  EXPECT_EQ(msg.velocity.primal.y, 2.0);
  EXPECT_EQ(msg.velocity.dual.z, -6.0);
  TwistSample back;
  ASSERT_TRUE(dds::to_core(msg, back));
  EXPECT_EQ(back.stamp_ns, s.stamp_ns);
  EXPECT_EQ(back.seq, s.seq);
  EXPECT_EQ(back.frame, s.frame);
  EXPECT_EQ(back.twist.primal, s.twist.primal);
  EXPECT_EQ(back.twist.dual, s.twist.dual);
  msg.frame = static_cast<dualpose_msg_Frame>(7);
  EXPECT_FALSE(dds::to_core(msg, back));
}

TEST(Convert, PosesRoundTrip) {
  std::mt19937 rng(4);
  for (int i = 0; i < 1000; ++i) {
    const Pose p = random_pose(rng);
    dualpose_msg_DualQuaternionPose dq{};
    dds::fill(dq, p);
    // The wire carries exactly the canonical dual quaternion (real w >= 0).
    EXPECT_EQ(dq.pose.real.w, p.dual_quaternion().real.w());
    EXPECT_GE(dq.pose.real.w, 0.0);
    EXPECT_EQ(dds::to_core(dq.pose).dual.coeffs(), p.dual_quaternion().dual.coeffs());
    EXPECT_TRUE(dds::to_pose(dq).matrix().isApprox(p.matrix(), 1e-12));

    dualpose_msg_DualTensorPose dt{};
    dds::fill(dt, p);
    const DualTensor t = p.dual_tensor();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(dt.primal[3 * r + c], t.primal(r, c));  // row-major
        EXPECT_EQ(dt.dual[3 * r + c], t.dual(r, c));
      }
    EXPECT_TRUE(dds::to_pose(dt).matrix().isApprox(p.matrix(), 1e-12));

    dualpose_msg_PositionQuaternionPose pq{};
    dds::fill(pq, p);
    EXPECT_EQ(pq.position.x, p.position().x());
    EXPECT_EQ(pq.orientation.w, p.rotation().w());
    EXPECT_TRUE(dds::to_pose(pq).matrix().isApprox(p.matrix(), 1e-12));
  }
}

TEST(Convert, RodriguesSingularIsNaNWithFlag) {
  const Pose half_turn = Pose::from_rotation_position(Eigen::Quaterniond(0, 0, 0, 1), Eigen::Vector3d(1, 0, 0));
  dualpose_msg_RodriguesPose msg{};
  dds::fill(msg, rodrigues(half_turn, cayley_order(1)));
  EXPECT_EQ(msg.order, 1);
  EXPECT_EQ(msg.branch, 0);
  EXPECT_TRUE(msg.singular);
  EXPECT_TRUE(std::isnan(msg.vector.primal.x));
  EXPECT_FALSE(dds::to_core(msg).vector.has_value());

  const RodriguesVector v = rodrigues(half_turn, cayley_order(2));
  ASSERT_TRUE(v.vector.has_value());
  dds::fill(msg, v);
  EXPECT_EQ(msg.order, 2);
  EXPECT_FALSE(msg.singular);
  const RodriguesVector back = dds::to_core(msg);
  ASSERT_TRUE(back.vector.has_value());
  EXPECT_EQ(back.vector->primal, v.vector->primal);
  EXPECT_EQ(back.vector->dual, v.vector->dual);
}

TEST(Convert, ScrewNullsAreNaNWithFlags) {
  dualpose_msg_ScrewPose msg{};
  dds::fill(msg, screw(Pose::identity()));
  EXPECT_TRUE(msg.identity);
  EXPECT_TRUE(std::isnan(msg.axis.primal.x));
  EXPECT_TRUE(std::isnan(msg.point.x));
  Screw back = dds::to_core(msg);
  EXPECT_FALSE(back.axis.has_value());
  EXPECT_FALSE(back.point.has_value());

  dds::fill(msg, screw(Pose::from_rotation_position(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 2, 0))));
  EXPECT_TRUE(msg.pure_translation);
  EXPECT_TRUE(std::isnan(msg.pitch));
  EXPECT_FALSE(std::isnan(msg.axis.primal.y));
  back = dds::to_core(msg);
  EXPECT_FALSE(back.pitch.has_value());
  EXPECT_TRUE(back.axis.has_value());
}

}  // namespace
