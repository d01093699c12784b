// The ROS 2 profile's sink (service/ros2/tf_odom_sink.hpp) in this process, over real Cyclone
// DDS, read by the test's ROS 2 node (ros_node.hpp) on the same domain: inside tools/netns.sh only
// (the tests skip elsewhere). Issue 19, defect 10: a pose update at the stamp a body's last
// message had is not sent again (tf2 listeners refuse it: TF_REPEATED_DATA), on /tf and on the
// odometry alike; and the odometry writers, a DDS topic and writer each, are made and deleted by
// the sink's tick() on the main loop, never by publish() or forget() on the receive path.
#include "ros2/tf_odom_sink.hpp"

#include "dds/pubsub.hpp"
#include "harness.hpp"
#include "ros_node.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>

#include <atomic>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace dualpose::it {
namespace {

using TFMessage = tf2_msgs_msg_dds__TFMessage_;

/// The DDS domains of these tests: 120 + the test's rank (clear of the other suites' ranges).
constexpr std::uint32_t kFirstRos2SinkDomain = 120;

constexpr std::int64_t kNsPerSecond = 1'000'000'000;

/// Every entity under `entity`, itself included: topics, publishers, writers, their conditions.
std::size_t entities_under(dds_entity_t entity) {
  std::vector<dds_entity_t> children(64);
  dds_return_t n = dds_get_children(entity, children.data(), children.size());
  if (n > static_cast<dds_return_t>(children.size())) {
    children.resize(static_cast<std::size_t>(n));
    n = dds_get_children(entity, children.data(), children.size());
  }
  std::size_t total = 1;
  for (dds_return_t i = 0; i < n; ++i) total += entities_under(children[static_cast<std::size_t>(i)]);
  return total;
}

service::BodyName name_of(const std::string& body) {
  service::BodyName n{};
  std::memcpy(n.data, body.data(), body.size());
  return n;
}

/// A distinct pose for each k.
Pose pose_of(int k) {
  return Pose::from_rotation_position(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d::UnitZ())),
                                      Eigen::Vector3d(0.5 * k, 1.0, -2.0));
}

class Ros2Sink : public ProcessTest {
 protected:
  void SetUp() override {
    ProcessTest::SetUp();
    if (IsSkipped()) return;
    domain_ = domain_ - kFirstDomain + kFirstRos2SinkDomain;
    participant_.emplace(domain_);
    sink_.emplace(*participant_, service::ros2::SinkOptions{},
                  std::make_shared<spdlog::logger>("null", std::make_shared<spdlog::sinks::null_sink_mt>()),
                  [this] { wakes_.fetch_add(1); });
    node_ = std::make_unique<ros2_node::Node>(domain_, "dualpose");
  }

  /// The pose of `body` at `stamp_ns` (pose_of(k)), as the pipeline hands it to the sink.
  service::PublishCount publish(const std::string& body, std::int64_t stamp_ns, int k) {
    const service::BodyName name = name_of(body);
    const Pose pose = pose_of(k);
    return sink_->publish(
        service::PoseUpdate{name, stamp_ns, static_cast<std::uint64_t>(stamp_ns), pose, &twist_, Frame::Body});
  }
  service::PublishCount catch_up(const std::string& body, std::int64_t stamp_ns, int k) {
    const service::BodyName name = name_of(body);
    const Pose pose = pose_of(k);
    return sink_->catch_up(
        service::PoseUpdate{name, stamp_ns, static_cast<std::uint64_t>(stamp_ns), pose, &twist_, Frame::Body});
  }
  /// What the service's main loop does: the sink's tick() when it has work.
  void run_main_loop_once() {
    if (sink_->next_tick() != service::Periodic::Clock::time_point::max()) sink_->tick(service::Periodic::Clock::now());
  }
  /// Until the sink's /tf writer sees the node's reader: a probe body's transforms, at stamps
  /// before every stamp the tests use.
  void wait_for_tf_reader() {
    for (int i = 1; i <= 400; ++i) {
      if (publish("probe", i, 0).written > 0) return;
      std::this_thread::sleep_for(50ms);
    }
    FAIL() << "the node's /tf reader never matched";
  }
  /// The stamps and translations x of `body`'s transforms on /tf, until one at `last_ns` came (one
  /// writer's messages arrive in the order written: everything before it is there).
  std::vector<std::pair<std::int64_t, double>> transforms_until(const std::string& body, std::int64_t last_ns) {
    std::vector<std::pair<std::int64_t, double>> got;
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while ((got.empty() || got.back().first != last_ns) && std::chrono::steady_clock::now() < deadline) {
      node_->wait_for_tf(100ms);
      for (const auto& m : node_->take_tf())
        for (std::uint32_t i = 0; i < m.msg->transforms._length; ++i) {
          const auto& t = m.msg->transforms._buffer[i];
          if (body != t.child_frame_id) continue;
          got.emplace_back(std::int64_t{t.header.stamp.sec} * kNsPerSecond + t.header.stamp.nanosec,
                           t.transform.translation.x);
        }
    }
    EXPECT_TRUE(!got.empty() && got.back().first == last_ns) << "the last transform never came";
    return got;
  }

  DualVector twist_{Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(1.0, 0.0, 0.0)};
  std::atomic<int> wakes_{0};
  std::optional<dds::Participant> participant_;
  std::optional<service::ros2::TfOdomSink> sink_;
  std::unique_ptr<ros2_node::Node> node_;
};

constexpr std::int64_t kT = 1000 * kNsPerSecond;

TEST_F(Ros2Sink, AnUpdateAtTheStampLastSentSendsNoSecondTransform) {
  wait_for_tf_reader();
  EXPECT_EQ(publish("arm", kT, 1).written, 1u);
  EXPECT_EQ(publish("arm", kT, 2).written, 0u) << "a corrected pose at the same stamp";
  EXPECT_EQ(publish("arm", kT + 1, 3).written, 1u);
  const auto got = transforms_until("arm", kT + 1);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], std::make_pair(kT, pose_of(1).position().x()));
  EXPECT_EQ(got[1], std::make_pair(kT + 1, pose_of(3).position().x()));
  EXPECT_EQ(sink_->counters().repeated_stamps.load(), 1u);
}

TEST_F(Ros2Sink, AStampBeforeTheLastSentIsAClockResetAndIsSent) {
  wait_for_tf_reader();
  EXPECT_EQ(publish("arm", kT + 50, 1).written, 1u);
  EXPECT_EQ(publish("arm", kT + 5, 2).written, 1u);
  const auto got = transforms_until("arm", kT + 5);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(sink_->counters().repeated_stamps.load(), 0u);
}

TEST_F(Ros2Sink, ACatchUpSendsNothingAndItsStampCountsAsSent) {
  wait_for_tf_reader();
  // After a take-over the readers had this pose from the instance before.
  EXPECT_EQ(catch_up("arm", kT, 1).written, 0u);
  EXPECT_EQ(publish("arm", kT, 2).written, 0u);
  EXPECT_EQ(publish("arm", kT + 1, 3).written, 1u);
  const auto got = transforms_until("arm", kT + 1);
  ASSERT_EQ(got.size(), 1u);
}

TEST_F(Ros2Sink, OdometryIsNotSentTwiceAtAStampEither) {
  wait_for_tf_reader();
  publish("arm", kT, 1);
  run_main_loop_once();  // makes the body's odometry writer
  ASSERT_TRUE(node_->subscribe_odometry("arm", 20s));
  // The sink's side of the match: both the transform and the odometry go out once it sees the reader.
  std::int64_t stamp = kT;
  for (int i = 0; i < 400 && publish("arm", ++stamp, 1).written < 2; ++i) std::this_thread::sleep_for(50ms);
  const auto sent = [&] {
    std::vector<std::int64_t> stamps;
    for (const auto& o : node_->take_odometry("arm"))
      stamps.push_back(std::int64_t{o.msg->header.stamp.sec} * kNsPerSecond + o.msg->header.stamp.nanosec);
    return stamps;
  };
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  std::vector<std::int64_t> before;
  while (before.empty() && std::chrono::steady_clock::now() < deadline) {
    before = sent();
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(before, std::vector<std::int64_t>{stamp}) << "the first odometry the reader gets";
  publish("arm", stamp, 2);  // corrected: not sent again
  publish("arm", stamp + 1, 3);
  std::vector<std::int64_t> after;
  while (after.empty() && std::chrono::steady_clock::now() < deadline) {
    after = sent();
    std::this_thread::sleep_for(10ms);
  }
  std::this_thread::sleep_for(100ms);
  for (const std::int64_t s : sent()) after.push_back(s);
  EXPECT_EQ(after, std::vector<std::int64_t>{stamp + 1});
}

TEST_F(Ros2Sink, OdometryWritersAreMadeAndDeletedOnTheMainLoopOnly) {
  const dds_entity_t participant = participant_->get();
  const std::size_t before = entities_under(participant);
  // A new body on the receive path: the sink only queues its writer and wakes the main loop.
  publish("arm", kT, 1);
  EXPECT_EQ(entities_under(participant), before) << "publish() made a DDS entity";
  EXPECT_EQ(wakes_.load(), 1);
  EXPECT_EQ(sink_->counters().odom_writers_made.load(), 0u);
  publish("arm", kT + 1, 2);
  EXPECT_EQ(wakes_.load(), 1) << "a known body asks for nothing";
  run_main_loop_once();
  EXPECT_GT(entities_under(participant), before);
  EXPECT_EQ(sink_->counters().odom_writers_made.load(), 1u);
  EXPECT_TRUE(node_->subscribe_odometry("arm", 20s)) << "the odometry topic is there once the main loop ran";
  const std::size_t with_writer = entities_under(participant);
  // The body leaves (idle expiry, under the pipeline's lock): its writer goes on the main loop.
  sink_->forget(name_of("arm"), service::Leave::Gone);
  EXPECT_EQ(entities_under(participant), with_writer) << "forget() deleted a DDS entity";
  run_main_loop_once();
  EXPECT_EQ(entities_under(participant), before);
  EXPECT_EQ(sink_->next_tick(), service::Periodic::Clock::time_point::max()) << "nothing left to do";
}

TEST_F(Ros2Sink, ABodyThatLeavesBeforeTheMainLoopRunsGetsNoWriter) {
  const dds_entity_t participant = participant_->get();
  const std::size_t before = entities_under(participant);
  publish("arm", kT, 1);
  sink_->forget(name_of("arm"), service::Leave::Moved);
  run_main_loop_once();
  EXPECT_EQ(entities_under(participant), before);
  EXPECT_EQ(sink_->counters().odom_writers_made.load(), 0u);
}

}  // namespace
}  // namespace dualpose::it
