// service/lcm_bridge: the pose ring on its own, and the bridge between a Pipeline and real liblcm
// over udpm (inside tools/netns.sh only: DUALPOSE_IN_NETNS=1), each test on its own port.
#include <gtest/gtest.h>

#include <spdlog/sinks/null_sink.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "lcm/pose_subscriber.hpp"
#include "lcm/twist_publisher.hpp"
#include "lcm_transport/lcm_bridge.hpp"
#include "lcm_transport/lcm_udpm_output.hpp"

#include <arpa/inet.h>
#include <sys/socket.h>

namespace dl = dualpose::lcm;
namespace ds = dualpose::service;
using namespace std::chrono_literals;
using dualpose::Pose;
using dualpose::TwistSample;

namespace {

std::shared_ptr<spdlog::logger> quiet_log() {
  return std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>());
}

ds::BodyName name_of(const std::string& s) {
  ds::BodyName n{};
  std::memcpy(n.data, s.data(), std::min(s.size(), sizeof(n.data) - 1));
  return n;
}

Pose pose_at(double k) {
  return Pose::from_rotation_position(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d::UnitZ())),
                                      Eigen::Vector3d(k, -k, 0.5 * k));
}

TEST(PoseRing, KeepsOrderAndDropsWhenFull) {
  ds::PoseRing ring(3);  // rounded up to 4
  EXPECT_EQ(ring.capacity(), 4u);
  EXPECT_TRUE(ring.empty());
  const ds::BodyName body = name_of("arm");
  for (std::uint64_t i = 0; i < 6; ++i) {
    const Pose p = pose_at(static_cast<double>(i));
    EXPECT_EQ(ring.push(ds::PoseUpdate{body, static_cast<std::int64_t>(i), i, p}), i < 4);
  }
  EXPECT_EQ(ring.dropped(), 2u);
  ds::PoseRing::Entry e;
  for (std::uint64_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.pop(e));
    EXPECT_EQ(e.seq, i);
    EXPECT_EQ(e.body.view(), "arm");
    EXPECT_EQ(e.pose.position().x(), pose_at(static_cast<double>(i)).position().x());  // copied, not recomputed
  }
  EXPECT_FALSE(ring.pop(e));
  EXPECT_TRUE(ring.empty());
}

TEST(PoseRing, ProducerAndConsumerThreadsSeeEveryAcceptedUpdateInOrder) {
  ds::PoseRing ring(64);
  constexpr std::uint64_t kN = 200000;
  std::atomic<bool> done{false};
  std::thread producer([&] {
    const ds::BodyName body = name_of("b");
    const Pose p;
    for (std::uint64_t i = 1; i <= kN; ++i) ring.push(ds::PoseUpdate{body, static_cast<std::int64_t>(i), i, p});
    done = true;
  });
  std::uint64_t got = 0, last = 0;
  bool ordered = true;
  ds::PoseRing::Entry e;
  for (;;) {
    const bool finished = done.load();  // read before the last pops: nothing is pushed after it
    while (ring.pop(e)) {
      ordered = ordered && e.seq > last && e.stamp_ns == static_cast<std::int64_t>(e.seq) && e.body.view() == "b";
      last = e.seq, ++got;
    }
    if (finished) break;
  }
  producer.join();
  EXPECT_TRUE(ordered);
  EXPECT_GE(got, ring.capacity());
  EXPECT_EQ(got + ring.dropped(), kN);
}

TEST(LcmBridge, ABadUrlIsAnErrorNamingIt) {
  ds::LcmBridgeOptions o;
  o.url = "nonsense://x";
  try {
    ds::LcmBridge bridge(o, quiet_log());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nonsense://x"), std::string::npos) << e.what();
  }
}

/// Records every update the pipeline hands out (a second sink beside the bridge's).
class RecordingSink final : public ds::PoseSink {
 public:
  struct Record {
    std::string body;
    std::int64_t stamp_ns;
    std::uint64_t seq;
    Pose pose;
  };
  ds::PublishCount publish(const ds::PoseUpdate& u) noexcept override {
    records.push_back({std::string(u.body.view()), u.stamp_ns, u.seq, u.pose});
    return {};
  }
  std::vector<Record> records;
};

template <class Msg>
std::vector<std::uint8_t> bytes_of(const Msg& m) {
  dl::EncodeBuffer b;
  const std::size_t n = dl::encode(m, b);
  return {b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n)};
}

bool in_netns() {
  const char* in = std::getenv("DUALPOSE_IN_NETNS");
  return in && std::string(in) == "1";
}

/// Each test twice: the bridge reading and sending on udpm sockets of its own (true), and liblcm
/// receiving and sending (false). The clients are liblcm's.
class BridgeOverUdpm : public ::testing::TestWithParam<bool> {
 protected:
  /// `port`: this test's own (7301..7318, 20 less for the liblcm runs; tests/lcm/process uses 7320 and up).
  void open(int port, ds::LcmBridgeOptions o = {}) {
    if (!in_netns()) GTEST_SKIP() << "udpm runs only inside tools/netns.sh (a loopback-only namespace)";
    o.udpm_own_socket = GetParam();
    o.udpm_own_output = GetParam();
    if (!o.udpm_own_socket) port -= 20;
    url_ = "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
    o.url = url_;
    bridge_ = std::make_unique<ds::LcmBridge>(o, log_);
    pipeline_ = std::make_unique<ds::Pipeline>(config_, history_, 100,
                                               std::vector<ds::PoseSink*>{&bridge_->sink(), &recorder_}, log_, 1.0);
    client_ = std::make_unique<dl::Lcm>(url_);
  }
  void TearDown() override {
    if (bridge_) bridge_->stop();
  }
  template <class Pred>
  bool spin(Pred done, std::chrono::milliseconds timeout = 5s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!done()) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      client_->handle(20ms);
    }
    return true;
  }
  static TwistSample twist(std::uint64_t seq) {
    TwistSample s;
    s.stamp_ns = 1'000'000'000 + 1'000'000 * static_cast<std::int64_t>(seq);
    s.seq = seq;
    const double t = 1e-3 * static_cast<double>(seq);
    s.twist.primal = {std::sin(3 * t), 0.5, 0.2};
    s.twist.dual = {0.3, -0.1 * t, 0.1};
    return s;
  }

  std::shared_ptr<spdlog::logger> log_ = quiet_log();
  dualpose::IntegratorConfig config_{};
  dualpose::HistoryConfig history_{};
  RecordingSink recorder_;
  std::string url_;
  std::unique_ptr<ds::LcmBridge> bridge_;
  std::unique_ptr<ds::Pipeline> pipeline_;
  std::unique_ptr<dl::Lcm> client_;
};

TEST_P(BridgeOverUdpm, TwistsInPosesOutOnEveryChannelAsTheCoreComputesThem) {
  open(7301);
  if (IsSkipped()) return;
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> got;  // channel -> messages
  dl::PoseHandlers h;
  h.dual_quaternion = [&](const dualpose::dual_quaternion_pose_t& m, std::int64_t) {
    got["dq"].push_back(bytes_of(m));
  };
  h.dual_tensor = [&](const dualpose::dual_tensor_pose_t& m, std::int64_t) { got["dt"].push_back(bytes_of(m)); };
  h.position_quaternion = [&](const dualpose::position_quaternion_pose_t& m, std::int64_t) {
    got["pq"].push_back(bytes_of(m));
  };
  h.rodrigues = [&](const dualpose::rodrigues_pose_t& m, std::int64_t) { got["rod"].push_back(bytes_of(m)); };
  h.screw = [&](const dualpose::screw_pose_t& m, std::int64_t) { got["screw"].push_back(bytes_of(m)); };
  dl::PoseSubscriber sub(*client_, h);
  bridge_->start(*pipeline_);
  dl::TwistPublisher pub(*client_);
  constexpr std::uint64_t kN = 50;
  for (std::uint64_t i = 1; i <= kN; ++i) {
    ASSERT_EQ(pub.publish("arm", twist(i)), dl::WireError::kNone);
    spin([] { return false; }, 2ms);  // keeps liblcm's per-subscription queues (30) from overflowing
  }
  ASSERT_TRUE(spin([&] {
    return got["screw"].size() == kN && got["rod"].size() == 2 * kN && got["dq"].size() == kN &&
           got["dt"].size() == kN && got["pq"].size() == kN;
  })) << "screw "
      << got["screw"].size() << " rodrigues " << got["rod"].size();
  ASSERT_EQ(recorder_.records.size(), kN);

  // Each message is exactly the one client/lcm makes from the pose the pipeline handed out.
  for (std::size_t i = 0; i < kN; ++i) {
    const RecordingSink::Record& r = recorder_.records[i];
    const dl::PoseHeader hd{r.body, r.stamp_ns, r.seq};
    dualpose::dual_quaternion_pose_t dq;
    dl::to_wire(hd, r.pose, dq);
    EXPECT_EQ(got["dq"][i], bytes_of(dq)) << i;
    dualpose::dual_tensor_pose_t dt;
    dl::to_wire(hd, r.pose, dt);
    EXPECT_EQ(got["dt"][i], bytes_of(dt)) << i;
    dualpose::position_quaternion_pose_t pq;
    dl::to_wire(hd, r.pose, pq);
    EXPECT_EQ(got["pq"][i], bytes_of(pq)) << i;
    for (int k = 0; k < 2; ++k) {  // orders 1 then 2, as configured
      dualpose::rodrigues_pose_t rod;
      dl::to_wire(hd, r.pose, dualpose::CayleyOrder(k + 1), rod);
      EXPECT_EQ(got["rod"][2 * i + static_cast<std::size_t>(k)], bytes_of(rod)) << i;
    }
    dualpose::screw_pose_t sc;
    dl::to_wire(hd, r.pose, sc);
    EXPECT_EQ(got["screw"][i], bytes_of(sc)) << i;
  }
  EXPECT_EQ(pipeline_->stats().twists_received, kN);
  EXPECT_EQ(pipeline_->stats().poses_published, 6 * kN);
  EXPECT_EQ(bridge_->poses_dropped(), 0u);
}

TEST_P(BridgeOverUdpm, OnlyTheConfiguredParameterizationsAndOrdersAreSent) {
  ds::LcmBridgeOptions o;
  o.kinds = {dualpose::wire::PoseKind::Rodrigues};
  o.rodrigues_orders = {3};
  open(7302, o);
  if (IsSkipped()) return;
  std::vector<int> orders;
  int others = 0;
  dl::PoseHandlers h;
  h.rodrigues = [&](const dualpose::rodrigues_pose_t& m, std::int64_t) { orders.push_back(m.order); };
  h.dual_quaternion = [&](const auto&, std::int64_t) { ++others; };
  h.screw = [&](const auto&, std::int64_t) { ++others; };
  dl::PoseSubscriber sub(*client_, h);
  bridge_->start(*pipeline_);
  dl::TwistPublisher pub(*client_);
  for (std::uint64_t i = 1; i <= 5; ++i) ASSERT_EQ(pub.publish("arm", twist(i)), dl::WireError::kNone);
  ASSERT_TRUE(spin([&] { return orders.size() == 5; }));
  spin([] { return false; }, 200ms);  // anything else would have come by now
  EXPECT_EQ(orders, std::vector<int>(5, 3));
  EXPECT_EQ(others, 0);
}

TEST_P(BridgeOverUdpm, RefusedMessagesAreCountedByReasonAndTheBridgeGoesOn) {
  open(7303);
  if (IsSkipped()) return;
  std::vector<std::int64_t> seqs;
  dl::PoseHandlers h;
  h.dual_quaternion = [&](const dualpose::dual_quaternion_pose_t& m, std::int64_t) { seqs.push_back(m.seq); };
  dl::PoseSubscriber sub(*client_, h);
  bridge_->start(*pipeline_);

  const char* channel = "DUALPOSE_TWIST";
  dualpose::dual_quaternion_pose_t foreign{};
  foreign.body = "arm";
  ASSERT_TRUE(client_->publish(channel, bytes_of(foreign)));  // another type's fingerprint
  dualpose::twist_t t;
  dl::to_wire("arm", twist(1), t);
  std::vector<std::uint8_t> b = bytes_of(t);
  ASSERT_TRUE(client_->publish(channel, std::span(b.data(), b.size() - 5)));      // truncated
  ASSERT_TRUE(client_->publish(channel, std::vector<std::uint8_t>{0xde, 0xad}));  // garbage
  std::vector<std::uint8_t> bad_frame = b;
  bad_frame[8 + 4 + 4 + 8 + 8] = 7;  // hash, length, "arm\0", stamp, seq, then the frame byte
  ASSERT_TRUE(client_->publish(channel, bad_frame));
  // A name one byte too long, encoded by lcm-gen's own encoder (ours refuses to).
  dl::to_wire(std::string(dualpose::wire::kMaxNameBytes + 1, 'n'), twist(1), t);
  std::vector<std::uint8_t> long_name(static_cast<std::size_t>(t.getEncodedSize()));
  ASSERT_EQ(t.encode(long_name.data(), 0, static_cast<int>(long_name.size())), static_cast<int>(long_name.size()));
  ASSERT_TRUE(client_->publish(channel, long_name));
  // Longer than any twist: liblcm sends it in fragments, and reassembles it when it receives.
  std::vector<std::uint8_t> oversized = b;
  oversized.resize(3000, 0);
  ASSERT_TRUE(client_->publish(channel, oversized));
  // Neighbouring channels are not twists, and are not counted.
  ASSERT_TRUE(client_->publish("DUALPOSE_TWISTS", b));
  ASSERT_TRUE(client_->publish("DUALPOSE_TWIS", b));
  dl::TwistPublisher pub(*client_);
  for (std::uint64_t i = 1; i <= 3; ++i) ASSERT_EQ(pub.publish("arm", twist(i)), dl::WireError::kNone);

  ASSERT_TRUE(spin([&] { return seqs.size() == 3; }));
  EXPECT_EQ(seqs, (std::vector<std::int64_t>{1, 2, 3}));
  const ds::Stats& s = pipeline_->stats();
  EXPECT_EQ(s.twists_received, 9u);
  EXPECT_EQ(s.twists_rejected, 6u);
  EXPECT_EQ(s.rejected[ds::slot(ds::Reject::Malformed)], 4u);
  EXPECT_EQ(s.rejected[ds::slot(ds::Reject::BadFrame)], 1u);
  EXPECT_EQ(s.rejected[ds::slot(ds::Reject::BodyTooLong)], 1u);  // as on DDS, not malformed nor too_many_bodies
  EXPECT_EQ(s.rejected[ds::slot(ds::Reject::TooManyBodies)], 0u);
  EXPECT_EQ(bridge_->twists_refused(dl::WireError::kNameTooLong), 1u);
  EXPECT_EQ(bridge_->twists_refused(dl::WireError::kFingerprint), 1u);
  EXPECT_EQ(bridge_->twists_refused(dl::WireError::kTruncated), 2u);
  EXPECT_EQ(bridge_->twists_refused(dl::WireError::kBadFrame), 1u);
  EXPECT_EQ(bridge_->twists_refused(dl::WireError::kTrailingBytes), 1u);
  EXPECT_EQ(bridge_->twists_decoded(), 3u);
}

TEST_P(BridgeOverUdpm, AFullRingDropsAndCountsWithoutWaiting) {
  ds::LcmBridgeOptions o;
  o.ring_capacity = 4;
  o.kinds = {dualpose::wire::PoseKind::DualQuaternion};
  open(7304, o);
  if (IsSkipped()) return;
  std::vector<std::int64_t> seqs;
  dl::PoseHandlers h;
  h.dual_quaternion = [&](const dualpose::dual_quaternion_pose_t& m, std::int64_t) { seqs.push_back(m.seq); };
  dl::PoseSubscriber sub(*client_, h);
  // Not started: nothing drains, so the fifth and later updates are dropped at once.
  const ds::BodyName body = name_of("arm");
  const Pose p = pose_at(1.0);
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint64_t i = 1; i <= 10; ++i) bridge_->sink().publish(ds::PoseUpdate{body, 1, i, p});
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 50ms);
  EXPECT_EQ(bridge_->poses_dropped(), 6u);
  bridge_->start(*pipeline_);
  ASSERT_TRUE(spin([&] { return seqs.size() == 4; }));
  EXPECT_EQ(seqs, (std::vector<std::int64_t>{1, 2, 3, 4}));
}

TEST_P(BridgeOverUdpm, StatusGoesOutOnItsChannel) {
  open(7305);
  if (IsSkipped()) return;
  std::vector<dualpose::service_status_t> got;
  dl::Subscriber<dualpose::service_status_t> sub(
      *client_, [&](const dualpose::service_status_t& m, std::int64_t) { got.push_back(m); });
  bridge_->start(*pipeline_);
  dl::StatusSample s;
  s.instance = "dualposed@test";
  s.stamp_ns = 42;
  s.bodies = 3;
  s.twists_received = 10;
  s.twists_rejected = 2;
  s.poses_published = 48;
  s.latency_p50_us = std::nan("");
  s.latency_p99_us = 12.5;
  bridge_->publish_status(s);
  ASSERT_TRUE(spin([&] { return !got.empty(); }));
  EXPECT_EQ(got[0].instance, "dualposed@test");
  EXPECT_EQ(got[0].bodies, 3);
  EXPECT_EQ(got[0].twists_rejected, 2);
  EXPECT_EQ(got[0].poses_published, 48);
  EXPECT_TRUE(std::isnan(got[0].latency_p50_us));
  EXPECT_EQ(got[0].latency_p99_us, 12.5);
}

TEST_P(BridgeOverUdpm, StopSendsThePosesStillInTheRing) {
  ds::LcmBridgeOptions o;
  o.kinds = {dualpose::wire::PoseKind::DualQuaternion};
  open(7306, o);
  if (IsSkipped()) return;
  std::vector<std::int64_t> seqs;
  // A deep queue: the 100 poses come as one burst while nothing dispatches here.
  dl::Subscriber<dualpose::dual_quaternion_pose_t> sub(
      *client_, "DUALPOSE_POSE_DUAL_QUATERNION",
      [&](const dualpose::dual_quaternion_pose_t& m, std::int64_t) { seqs.push_back(m.seq); }, {}, 1000);
  bridge_->start(*pipeline_);
  const ds::BodyName body = name_of("arm");
  const Pose p = pose_at(2.0);
  for (std::uint64_t i = 1; i <= 100; ++i) bridge_->sink().publish(ds::PoseUpdate{body, 1, i, p});
  bridge_->stop();
  ASSERT_TRUE(spin([&] { return seqs.size() == 100; })) << seqs.size();
  EXPECT_EQ(seqs.back(), 100);
}

// Regression: stop() logged its summary after removing the subscription, so it always read
// "0 twists decoded, 0 refused"; the counts now outlive the subscription.
TEST_P(BridgeOverUdpm, StopKeepsTheTwistCountsAndLogsThem) {
  auto lines = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(64);
  log_ = std::make_shared<spdlog::logger>("test", lines);
  open(7307);
  if (IsSkipped()) return;
  bridge_->start(*pipeline_);
  dl::TwistPublisher pub(*client_);
  for (std::uint64_t i = 1; i <= 3; ++i) ASSERT_EQ(pub.publish("arm", twist(i)), dl::WireError::kNone);
  ASSERT_TRUE(client_->publish("DUALPOSE_TWIST", std::vector<std::uint8_t>{0xde, 0xad}));  // refused
  ASSERT_TRUE(spin([&] { return pipeline_->stats().twists_received == 4; }));
  bridge_->stop();

  EXPECT_EQ(bridge_->twists_decoded(), 3u);
  EXPECT_EQ(bridge_->twists_refused(), 1u);
  EXPECT_EQ(bridge_->twists_refused(dl::WireError::kTruncated), 1u);
  std::string summary;
  for (const std::string& line : lines->last_formatted())
    if (line.find("bridge stopped") != std::string::npos) summary = line;
  EXPECT_NE(summary.find("3 twists decoded, 1 refused"), std::string::npos) << "summary: " << summary;
}

INSTANTIATE_TEST_SUITE_P(Input, BridgeOverUdpm, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& p) { return p.param ? "OwnSocket" : "Liblcm"; });

TEST(UdpmUrl, ReadsGroupPortReceiveBufferAndTtlAsLiblcmDoes) {
  auto e = ds::parse_udpm_url("udpm://239.255.76.67:7667?ttl=0&recv_buf_size=8388608");
  ASSERT_TRUE(e);
  EXPECT_EQ(ntohl(e->group.s_addr), 0xefff4c43u);
  EXPECT_EQ(e->port, 7667);
  EXPECT_EQ(e->recv_buf_size, 8388608);
  EXPECT_EQ(e->ttl, 0);
  e = ds::parse_udpm_url("udpm://");  // liblcm's defaults
  ASSERT_TRUE(e);
  EXPECT_EQ(ntohl(e->group.s_addr), 0xefff4c43u);
  EXPECT_EQ(e->port, 7667);
  EXPECT_EQ(e->recv_buf_size, 0);
  EXPECT_EQ(e->ttl, 0);
  e = ds::parse_udpm_url("udpm://239.1.2.3:7700?ttl=255");
  ASSERT_TRUE(e);
  EXPECT_EQ(e->port, 7700);
  EXPECT_EQ(e->ttl, 255);
  // Other providers, and what this parser does not read as liblcm would: liblcm receives and sends.
  // liblcm's port for "udpm://<group>" is 0; its TTL a uint8_t, so 256 would wrap there.
  for (const char* url : {"memq://", "file:///tmp/x.log?mode=r", "tcpq://localhost:7700", "udpm://host:1",
                          "udpm://239.1.2.3", "udpm://239.1.2.3:x", "udpm://239.1.2.3:70000",
                          "udpm://239.1.2.3:7667?recv_buf_size=big", "udpm://239.1.2.3:7667?mystery=1",
                          "udpm://239.1.2.3:7667?ttl", "udpm://239.1.2.3:7667?ttl=256", "udpm://239.1.2.3:7667?ttl=-1"})
    EXPECT_FALSE(ds::parse_udpm_url(url)) << url;
}

// The kernel filter: only the channel's datagrams reach the socket (none is read and discarded),
// short ones whole and the first fragment of a long one marked partial.
TEST(UdpmChannelInput, TheKernelPassesOnlyTheChannel) {
  if (!in_netns()) GTEST_SKIP() << "udpm runs only inside tools/netns.sh (a loopback-only namespace)";
  const std::string url = "udpm://239.255.76.67:7319?ttl=0";
  ds::UdpmChannelInput input(*ds::parse_udpm_url(url), "DUALPOSE_TWIST");
  dl::Lcm client(url);
  const std::vector<std::uint8_t> small{1, 2, 3, 4, 5};
  std::vector<std::uint8_t> large(5000);
  for (std::size_t i = 0; i < large.size(); ++i) large[i] = static_cast<std::uint8_t>(i);
  for (const char* other : {"DUALPOSE_POSE_DUAL_QUATERNION", "DUALPOSE_TWISTS", "DUALPOSE_TWIS", "X"}) {
    ASSERT_TRUE(client.publish(other, small));
    ASSERT_TRUE(client.publish(other, large));
  }
  ASSERT_TRUE(client.publish("DUALPOSE_TWIST", small));
  ASSERT_TRUE(client.publish("DUALPOSE_TWIST", large));  // 4 fragments: only the first passes
  ASSERT_TRUE(client.publish("DUALPOSE_TWIST", small));
  std::vector<ds::UdpmChannelInput::Message> got;
  std::vector<std::vector<std::uint8_t>> bytes;
  int read = 0;
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (got.size() < 3 && std::chrono::steady_clock::now() < deadline) {
    read += input.receive(64, [&](const ds::UdpmChannelInput::Message& m) {
      got.push_back(m);
      bytes.emplace_back(m.bytes.begin(), m.bytes.end());
    });
    std::this_thread::sleep_for(1ms);
  }
  std::this_thread::sleep_for(100ms);  // anything else would have come by now
  read += input.receive(64, [&](const ds::UdpmChannelInput::Message& m) { got.push_back(m); });
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(read, 3);
  EXPECT_EQ(input.discarded(), 0u);
  EXPECT_FALSE(got[0].partial);
  EXPECT_EQ(bytes[0], small);
  EXPECT_TRUE(got[1].partial);
  ASSERT_GT(bytes[1].size(), 400u);  // the first bytes of the first fragment (a slot)
  EXPECT_TRUE(std::equal(bytes[1].begin(), bytes[1].end(), large.begin()));
  EXPECT_FALSE(got[2].partial);
  EXPECT_EQ(bytes[2], small);
}

/// Every datagram that reaches a plain socket joined to a udpm group, with the TTL it came with:
/// the wire itself, read without liblcm.
class DatagramCapture {
 public:
  struct Datagram {
    std::vector<std::uint8_t> bytes;
    int ttl = -1;
  };
  explicit DatagramCapture(const ds::UdpmEndpoint& e) : socket_(e, SOCK_NONBLOCK, "capture") {
    socket_.set(SOL_SOCKET, SO_REUSEADDR, 1, "SO_REUSEADDR");
    socket_.set(SOL_SOCKET, SO_RCVBUF, 4 << 20, "SO_RCVBUF");
    socket_.set(IPPROTO_IP, IP_RECVTTL, 1, "IP_RECVTTL");
    socket_.bind_port();
  }
  /// What arrived, once `n` datagrams have (or 5 s passed), and 50 ms later for any surplus.
  std::vector<Datagram> take(std::size_t n) {
    std::vector<Datagram> got;
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    auto read_all = [&] {
      for (;;) {
        std::vector<std::uint8_t> buf(70000);
        iovec iov{buf.data(), buf.size()};
        alignas(cmsghdr) char control[CMSG_SPACE(sizeof(int))];
        msghdr msg{};
        msg.msg_iov = &iov;
        msg.msg_iovlen = 1;
        msg.msg_control = control;
        msg.msg_controllen = sizeof(control);
        const ssize_t r = ::recvmsg(socket_.fd(), &msg, 0);
        if (r < 0) return;
        buf.resize(static_cast<std::size_t>(r));
        Datagram d{std::move(buf), -1};
        for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c))
          if (c->cmsg_level == IPPROTO_IP && c->cmsg_type == IP_TTL) std::memcpy(&d.ttl, CMSG_DATA(c), sizeof(int));
        got.push_back(std::move(d));
      }
    };
    while (got.size() < n && std::chrono::steady_clock::now() < deadline) {
      read_all();
      std::this_thread::sleep_for(1ms);
    }
    std::this_thread::sleep_for(50ms);
    read_all();
    return got;
  }

 private:
  ds::UdpSocket socket_;
};

std::vector<std::uint8_t> counting_bytes(std::size_t n, std::size_t seed) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(seed * 31 + i * 7);
  return v;
}

/// Each pose channel, the longest channel name LCM allows, and payloads from empty to the longest
/// a slot holds (the largest dualpose message is dl::kMaxEncodedSize): more messages than one batch.
std::vector<std::pair<std::string, std::vector<std::uint8_t>>> mixed_messages() {
  const std::vector<std::string> channels{"DUALPOSE_POSE_DUAL_QUATERNION",
                                          "DUALPOSE_POSE_DUAL_TENSOR",
                                          "DUALPOSE_POSE_POSITION_QUATERNION",
                                          "DUALPOSE_POSE_RODRIGUES",
                                          "DUALPOSE_POSE_SCREW",
                                          std::string(63, 'C'),
                                          "X"};
  const std::vector<std::size_t> sizes{0, 1, 100, 236, dl::kMaxEncodedSize, ds::UdpmBatchSender::kMaxPayload};
  std::vector<std::pair<std::string, std::vector<std::uint8_t>>> out;
  for (std::size_t i = 0; i < 3 * ds::UdpmBatchSender::kBatch + 5; ++i)
    out.emplace_back(channels[i % channels.size()], counting_bytes(sizes[i % sizes.size()], i));
  return out;
}

// Byte for byte what liblcm puts on the wire for the same messages, its sequence numbers included
// (each sender counts from 0): any LCM reader reads them as liblcm's.
TEST(UdpmBatchSender, EachDatagramIsTheOneLiblcmSendsForTheSameMessage) {
  if (!in_netns()) GTEST_SKIP() << "udpm runs only inside tools/netns.sh (a loopback-only namespace)";
  const std::string url = "udpm://239.255.76.67:7308?ttl=0";
  const ds::UdpmEndpoint endpoint = *ds::parse_udpm_url(url);
  DatagramCapture capture(endpoint);
  const auto messages = mixed_messages();
  {
    dl::Lcm liblcm(url);
    for (const auto& [channel, payload] : messages) ASSERT_TRUE(liblcm.publish(channel.c_str(), payload));
  }
  const std::vector<DatagramCapture::Datagram> expected = capture.take(messages.size());
  ASSERT_EQ(expected.size(), messages.size());
  ds::UdpmBatchSender sender(endpoint);
  for (const auto& [channel, payload] : messages) ASSERT_TRUE(sender.add(channel, payload));
  sender.flush();
  EXPECT_TRUE(sender.empty());
  const ds::SendCount count = sender.take();
  EXPECT_EQ(count.sent, messages.size());
  EXPECT_EQ(count.failed, 0u);
  const std::vector<DatagramCapture::Datagram> got = capture.take(messages.size());
  ASSERT_EQ(got.size(), messages.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].bytes, expected[i].bytes) << "datagram " << i;
    EXPECT_EQ(got[i].ttl, expected[i].ttl) << "datagram " << i;
  }
}

// The URL's TTL is the datagrams' TTL, as on liblcm's (0, its default, keeps them on this host).
TEST(UdpmBatchSender, SendsWithTheUrlsTtlAsLiblcmDoes) {
  if (!in_netns()) GTEST_SKIP() << "udpm runs only inside tools/netns.sh (a loopback-only namespace)";
  for (const int ttl : {0, 1, 7}) {
    const std::string url = "udpm://239.255.76.67:7309?ttl=" + std::to_string(ttl);
    const ds::UdpmEndpoint endpoint = *ds::parse_udpm_url(url);
    DatagramCapture capture(endpoint);
    const std::vector<std::uint8_t> payload = counting_bytes(50, 1);
    {
      dl::Lcm liblcm(url);
      ASSERT_TRUE(liblcm.publish("TTL", payload));
    }
    ds::UdpmBatchSender sender(endpoint);
    ASSERT_TRUE(sender.add("TTL", payload));
    sender.flush();
    const std::vector<DatagramCapture::Datagram> got = capture.take(2);
    ASSERT_EQ(got.size(), 2u) << "ttl " << ttl;
    EXPECT_EQ(got[0].ttl, ttl) << "liblcm";
    EXPECT_EQ(got[1].ttl, ttl) << "ours";
    EXPECT_EQ(got[1].bytes, got[0].bytes);
  }
}

// liblcm readers (two of them, each its own lcm_t) get every message of every batch, in order,
// decoded equal.
TEST(UdpmBatchSender, LiblcmSubscribersReceiveEveryMessageInOrder) {
  if (!in_netns()) GTEST_SKIP() << "udpm runs only inside tools/netns.sh (a loopback-only namespace)";
  const std::string url = "udpm://239.255.76.67:7310?ttl=0";
  const auto messages = mixed_messages();
  std::vector<std::unique_ptr<dl::Lcm>> readers;
  std::vector<std::vector<std::pair<std::string, std::vector<std::uint8_t>>>> got(2);
  std::vector<dl::Lcm::Subscription> subscriptions;
  for (std::size_t r = 0; r < 2; ++r) {
    readers.push_back(std::make_unique<dl::Lcm>(url));
    for (const std::string& channel : std::vector<std::string>{"DUALPOSE_POSE_.*", std::string(63, 'C'), "X"})
      subscriptions.push_back(readers[r]->subscribe(
          channel,
          [&got, r, channel](std::span<const std::uint8_t> bytes, std::int64_t) {
            got[r].emplace_back(channel, std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
          },
          static_cast<int>(messages.size())));
  }
  ds::UdpmBatchSender sender(*ds::parse_udpm_url(url));
  for (const auto& [channel, payload] : messages) ASSERT_TRUE(sender.add(channel, payload));
  sender.flush();
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while ((got[0].size() < messages.size() || got[1].size() < messages.size()) &&
         std::chrono::steady_clock::now() < deadline)
    for (auto& reader : readers) reader->handle(5ms);
  for (std::size_t r = 0; r < 2; ++r) {
    ASSERT_EQ(got[r].size(), messages.size()) << "reader " << r;
    for (std::size_t i = 0; i < messages.size(); ++i) {
      EXPECT_EQ(got[r][i].second, messages[i].second) << "reader " << r << " message " << i;
      const std::string& channel = messages[i].first;
      EXPECT_EQ(got[r][i].first, channel.rfind("DUALPOSE_POSE_", 0) == 0 ? "DUALPOSE_POSE_.*" : channel);
    }
  }
}

TEST(UdpmBatchSender, RefusesWhatLiblcmWouldNotSendAsOneShortMessage) {
  if (!in_netns()) GTEST_SKIP() << "udpm runs only inside tools/netns.sh (a loopback-only namespace)";
  ds::UdpmBatchSender sender(*ds::parse_udpm_url("udpm://239.255.76.67:7311?ttl=0"));
  EXPECT_FALSE(sender.add(std::string(64, 'C'), counting_bytes(10, 0)));  // liblcm: channel name too long
  EXPECT_FALSE(sender.add("X", counting_bytes(ds::UdpmBatchSender::kSlot, 0)));
  EXPECT_FALSE(sender.add(std::string("A\0B", 3), counting_bytes(10, 0)));  // would name channel "A"
  EXPECT_TRUE(sender.empty());
}

// In the loop a refused datagram is counted with its reason, never thrown: here the kernel refuses
// every one (destination port 0: EINVAL), and every one is counted.
TEST(UdpmBatchSender, EveryDatagramTheKernelRefusesIsCounted) {
  if (!in_netns()) GTEST_SKIP() << "udpm runs only inside tools/netns.sh (a loopback-only namespace)";
  ds::UdpmEndpoint endpoint = *ds::parse_udpm_url("udpm://239.255.76.67:7312?ttl=0");
  endpoint.port = 0;
  ds::UdpmBatchSender sender(endpoint);
  const std::size_t n = ds::UdpmBatchSender::kBatch + 10;
  for (std::size_t i = 0; i < n; ++i) ASSERT_TRUE(sender.add("X", counting_bytes(20, i)));
  sender.flush();
  const ds::SendCount count = sender.take();
  EXPECT_EQ(count.sent, 0u);
  EXPECT_EQ(count.failed, n);
  EXPECT_EQ(sender.last_error(), EINVAL);
  EXPECT_EQ(sender.take().failed, 0u);  // taken once
}

TEST(UdpmBatchSender, ASocketThatCannotBeSetUpIsAnErrorNamingTheGroupAndTheCall) {
  if (!in_netns()) GTEST_SKIP() << "udpm runs only inside tools/netns.sh (a loopback-only namespace)";
  ds::UdpmEndpoint endpoint = *ds::parse_udpm_url("udpm://239.255.76.67:7313?ttl=0");
  ::inet_pton(AF_INET, "127.0.0.1", &endpoint.group);  // not a multicast group: no membership
  try {
    ds::UdpmBatchSender sender(endpoint);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("udpm 127.0.0.1:7313: IP_ADD_MEMBERSHIP"), std::string::npos) << e.what();
  }
}

}  // namespace
