// Wire <-> core: every field lands where the contract says (row-major tensors, canonical dual
// quaternion, nulls as NaN with their flags), unsigned values survive LCM's signed integers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lcm/codec.hpp"
#include "lcm/convert.hpp"

namespace dl = dualpose::lcm;
using dualpose::Pose;

namespace {

Pose sample_pose() {
  const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, 2, 3).normalized()));
  return Pose::from_rotation_position(q, Eigen::Vector3d(0.5, -1.0, 2.0));
}

const dl::PoseHeader kHeader{"arm", 123, std::numeric_limits<std::uint64_t>::max() - 1};

TEST(LcmConvert, TwistRoundTripsIncludingSeqAbove2To63) {
  dualpose::TwistSample s;
  s.stamp_ns = -5;
  s.seq = (std::uint64_t{1} << 63) + 9;
  s.frame = dualpose::Frame::Body;
  s.twist.primal = {1, 2, 3};
  s.twist.dual = {4, 5, 6};
  dualpose::twist_t m;
  dl::to_wire("arm", s, m);
  EXPECT_EQ(m.frame, 1);
  ASSERT_EQ(dl::validate(m), dl::WireError::kNone);
  const dualpose::TwistSample back = dl::to_core(m);
  EXPECT_EQ(back.stamp_ns, s.stamp_ns);
  EXPECT_EQ(back.seq, s.seq);
  EXPECT_EQ(back.frame, s.frame);
  EXPECT_EQ(back.twist.primal, s.twist.primal);
  EXPECT_EQ(back.twist.dual, s.twist.dual);
}

TEST(LcmConvert, PoseMessagesCarryTheCoreValues) {
  const Pose p = sample_pose();
  dualpose::dual_quaternion_pose_t dq;
  dl::to_wire(kHeader, p, dq);
  EXPECT_EQ(dq.body, "arm");
  EXPECT_EQ(dq.stamp_ns, 123);
  EXPECT_EQ(static_cast<std::uint64_t>(dq.seq), kHeader.seq);
  EXPECT_GE(dq.pose.real.w, 0.0);
  EXPECT_TRUE(dl::to_pose(dq).dual_quaternion().real.isApprox(p.dual_quaternion().real, 1e-15));

  dualpose::dual_tensor_pose_t dt;
  dl::to_wire(kHeader, p, dt);
  const dualpose::DualTensor t = p.dual_tensor();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(dt.primal[3 * r + c], t.primal(r, c));
      EXPECT_EQ(dt.dual[3 * r + c], t.dual(r, c));
    }
  EXPECT_EQ(dl::to_core(dt).primal, t.primal);

  dualpose::position_quaternion_pose_t pq;
  dl::to_wire(kHeader, p, pq);
  EXPECT_DOUBLE_EQ(pq.position.x, 0.5);
  EXPECT_DOUBLE_EQ(pq.position.z, 2.0);
  EXPECT_GE(pq.orientation.w, 0.0);
  EXPECT_TRUE(dl::to_pose(pq).position().isApprox(p.position(), 1e-15));
  EXPECT_EQ(dl::validate(dq), dl::WireError::kNone);
  EXPECT_EQ(dl::validate(dt), dl::WireError::kNone);
  EXPECT_EQ(dl::validate(pq), dl::WireError::kNone);
}

TEST(LcmConvert, RodriguesNullIsNaNWithSingular) {
  dualpose::rodrigues_pose_t m;
  // Order 1 at a half turn: the principal branch is singular (docs/protocol.md §JSON forms).
  const Pose half = Pose::from_rotation_position(Eigen::Quaterniond(0, 1, 0, 0), Eigen::Vector3d::Zero());
  dl::to_wire(kHeader, half, dualpose::CayleyOrder(1), m);
  EXPECT_TRUE(m.singular);
  EXPECT_TRUE(std::isnan(m.vector.primal.x) && std::isnan(m.vector.dual.z));
  EXPECT_EQ(dl::validate(m), dl::WireError::kNone);
  EXPECT_FALSE(dl::to_core(m).vector.has_value());

  dl::to_wire(kHeader, sample_pose(), dualpose::CayleyOrder(3), m, 1);
  EXPECT_EQ(m.order, 3);
  EXPECT_EQ(m.branch, 1);
  EXPECT_FALSE(m.singular);
  EXPECT_EQ(dl::validate(m), dl::WireError::kNone);
  const dualpose::RodriguesVector expect = dualpose::rodrigues(sample_pose(), dualpose::CayleyOrder(3), 1);
  ASSERT_TRUE(expect.vector && dl::to_core(m).vector);
  EXPECT_EQ(dl::to_core(m).vector->primal, expect.vector->primal);
}

TEST(LcmConvert, ScrewNullsAreNaNWithFlags) {
  dualpose::screw_pose_t m;
  dl::to_wire(kHeader, Pose::identity(), m);
  EXPECT_TRUE(m.identity);
  EXPECT_TRUE(std::isnan(m.axis.primal.x) && std::isnan(m.point.y) && std::isnan(m.pitch));
  EXPECT_EQ(dl::validate(m), dl::WireError::kNone);
  EXPECT_FALSE(dl::to_core(m).axis.has_value());

  dl::to_wire(kHeader, Pose::from_rotation_position(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 2, 0)), m);
  EXPECT_TRUE(m.pure_translation);
  EXPECT_TRUE(std::isnan(m.pitch));
  EXPECT_DOUBLE_EQ(m.axis.primal.y, 1.0);
  EXPECT_EQ(dl::validate(m), dl::WireError::kNone);
  EXPECT_FALSE(dl::to_core(m).pitch.has_value());
  EXPECT_TRUE(dl::to_core(m).axis.has_value());

  dl::to_wire(kHeader, sample_pose(), m);
  EXPECT_FALSE(m.identity || m.pure_translation);
  EXPECT_EQ(dl::validate(m), dl::WireError::kNone);
  const dualpose::Screw expect = dualpose::screw(sample_pose());
  EXPECT_EQ(m.pitch, *expect.pitch);
  EXPECT_EQ(dl::to_core(m).point, expect.point);
}

TEST(LcmConvert, StatusCountersSurviveSignedIntegers) {
  dl::StatusSample s;
  s.instance = "dualposed-1";
  s.bodies = 0xffffffffu;
  s.twists_received = std::numeric_limits<std::uint64_t>::max();
  s.latency_p50_us = std::numeric_limits<double>::quiet_NaN();
  dualpose::service_status_t m;
  dl::to_wire(s, m);
  EXPECT_EQ(static_cast<std::uint32_t>(m.bodies), s.bodies);
  EXPECT_EQ(static_cast<std::uint64_t>(m.twists_received), s.twists_received);
  EXPECT_EQ(dl::validate(m), dl::WireError::kNone);
}

}  // namespace
