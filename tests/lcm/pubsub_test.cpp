// Publish and subscribe over real liblcm: memq:// (in-process) always, and the contract's udpm://
// multicast only inside tools/netns.sh (DUALPOSE_IN_NETNS=1), so no packet can leave this machine.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <vector>

#include "lcm/convert.hpp"
#include "lcm/pose_subscriber.hpp"
#include "lcm/subscriber.hpp"
#include "lcm/twist_publisher.hpp"

namespace dl = dualpose::lcm;
using namespace std::chrono_literals;

namespace {

class LcmPubSub : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam().rfind("udpm", 0) == 0 && std::getenv("DUALPOSE_IN_NETNS") == nullptr)
      GTEST_SKIP() << "udpm runs only inside tools/netns.sh (a loopback-only namespace)";
  }
  // Dispatches until `done` or the deadline.
  template <class Pred>
  static void spin(dl::Lcm& lcm, Pred done) {
    const auto deadline = std::chrono::steady_clock::now() + 2s;
    while (!done() && std::chrono::steady_clock::now() < deadline) lcm.handle(20ms);
  }
};

TEST_P(LcmPubSub, TwistsArriveDecodedAndBadBytesAreCounted) {
  dl::Lcm lcm(GetParam());
  std::vector<dualpose::TwistSample> got;
  std::vector<std::string> bodies;
  std::vector<dl::WireError> errors;
  dl::Subscriber<dualpose::twist_t> sub(
      lcm,
      [&](const dualpose::twist_t& m, std::int64_t) {
        got.push_back(dl::to_core(m));
        bodies.push_back(m.body);
      },
      [&](dl::WireError e, std::string_view) { errors.push_back(e); });
  dl::TwistPublisher pub(lcm);

  for (std::uint64_t i = 1; i <= 5; ++i) {
    dualpose::TwistSample s;
    s.stamp_ns = static_cast<std::int64_t>(i) * 1'000'000;
    s.seq = i;
    s.twist.primal = {0, 0, 0.1 * static_cast<double>(i)};
    ASSERT_EQ(pub.publish("arm", s), dl::WireError::kNone);
  }
  // A foreign type on our channel, a truncated twist, and garbage.
  dualpose::dual_quaternion_pose_t foreign{};
  foreign.body = "arm";
  dl::EncodeBuffer fb;
  const std::size_t fn = dl::encode(foreign, fb);
  ASSERT_GT(fn, 0u);
  ASSERT_TRUE(lcm.publish("DUALPOSE_TWIST", std::span(fb.data(), fn)));
  dualpose::twist_t t{};
  t.body = "arm";
  dl::EncodeBuffer tb;
  const std::size_t tn = dl::encode(t, tb);
  ASSERT_TRUE(lcm.publish("DUALPOSE_TWIST", std::span(tb.data(), tn - 3)));
  const std::vector<std::uint8_t> garbage{1, 2, 3};
  ASSERT_TRUE(lcm.publish("DUALPOSE_TWIST", garbage));

  spin(lcm, [&] { return got.size() + errors.size() >= 8; });
  ASSERT_EQ(got.size(), 5u);
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].seq, i + 1);
    EXPECT_EQ(bodies[i], "arm");
    EXPECT_DOUBLE_EQ(got[i].twist.primal.z(), 0.1 * static_cast<double>(i + 1));
  }
  EXPECT_EQ(sub.counters().accepted, 5u);
  EXPECT_EQ(sub.counters().rejected_for(dl::WireError::kFingerprint), 1u);
  EXPECT_EQ(sub.counters().rejected_for(dl::WireError::kTruncated), 2u);  // short twist, 3 bytes
  EXPECT_EQ(sub.counters().rejected_total(), 3u);
  EXPECT_EQ(errors.size(), 3u);
  EXPECT_EQ(pub.published(), 5u);
}

TEST_P(LcmPubSub, PublisherRefusesInvalidSamples) {
  dl::Lcm lcm(GetParam());
  dl::TwistPublisher pub(lcm);
  dualpose::TwistSample s;
  EXPECT_EQ(pub.publish(std::string(64, 'x'), s), dl::WireError::kNameTooLong);
  s.twist.dual.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(pub.publish("arm", s), dl::WireError::kNonFinite);
  EXPECT_EQ(pub.failed(), 2u);
  EXPECT_EQ(pub.published(), 0u);
}

TEST_P(LcmPubSub, PoseSubscriberGetsTheChannelsItAsksFor) {
  dl::Lcm lcm(GetParam());
  int dq = 0, screw = 0;
  dl::PoseHandlers h;
  h.dual_quaternion = [&](const dualpose::dual_quaternion_pose_t& m, std::int64_t) { dq += m.body == "arm"; };
  h.screw = [&](const dualpose::screw_pose_t& m, std::int64_t) { screw += m.identity ? 1 : 0; };
  dl::PoseSubscriber sub(lcm, h);

  const dl::PoseHeader hdr{"arm", 1, 1};
  auto send = [&](const auto& msg) {
    dl::EncodeBuffer b;
    const std::size_t n = dl::encode(msg, b);
    ASSERT_GT(n, 0u);
    using Msg = std::decay_t<decltype(msg)>;
    ASSERT_TRUE(lcm.publish(std::string(dl::default_channel<Msg>()).c_str(), std::span(b.data(), n)));
  };
  dualpose::dual_quaternion_pose_t a;
  dl::to_wire(hdr, dualpose::Pose::identity(), a);
  dualpose::screw_pose_t s;
  dl::to_wire(hdr, dualpose::Pose::identity(), s);
  dualpose::dual_tensor_pose_t t;  // nobody asked for this one
  dl::to_wire(hdr, dualpose::Pose::identity(), t);
  send(a);
  send(s);
  send(t);
  // A screw message whose flags lie (identity, but a finite axis) is refused. Our encoder would
  // not send it, so encode a valid general screw and flip the flag, the last byte.
  dualpose::screw_pose_t lie;
  dl::to_wire(hdr,
              dualpose::Pose::from_rotation_position(
                  Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(1, 0, 0)),
              lie);
  dl::EncodeBuffer b;
  const std::size_t n = dl::encode(lie, b);
  ASSERT_GT(n, 0u);
  b[n - 1] = 1;
  ASSERT_TRUE(lcm.publish("DUALPOSE_POSE_SCREW", std::span(b.data(), n)));

  spin(lcm, [&] { return dq + screw + static_cast<int>(sub.rejected()) >= 3; });
  EXPECT_EQ(dq, 1);
  EXPECT_EQ(screw, 1);
  EXPECT_EQ(sub.accepted(), 2u);
  EXPECT_EQ(sub.rejected_for(dl::WireError::kNonFinite), 1u);
}

INSTANTIATE_TEST_SUITE_P(Providers, LcmPubSub,
                         ::testing::Values(std::string("memq://"), std::string(dualpose::wire::kDefaultLcmUrl)),
                         [](const auto& p) { return p.param.rfind("udpm", 0) == 0 ? "udpm" : "memq"; });

TEST(LcmHandle, BadUrlThrowsWithTheUrl) {
  try {
    dl::Lcm lcm("bogus://nowhere");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bogus://nowhere"), std::string::npos) << e.what();
  }
}

TEST(LcmHandle, HandlerExceptionsStopAtTheCBoundary) {
  dl::Lcm lcm("memq://");
  auto sub = lcm.subscribe("X", [](std::span<const std::uint8_t>, std::int64_t) { throw std::runtime_error("x"); });
  const std::vector<std::uint8_t> one{1};
  ASSERT_TRUE(lcm.publish("X", one));
  EXPECT_GT(lcm.handle(500ms), 0);
  EXPECT_EQ(sub.handler_exceptions(), 1u);
  EXPECT_EQ(lcm.handle(10ms), 0);  // timeout, nothing left
}

}  // namespace
