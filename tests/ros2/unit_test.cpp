// The ROS 2 profile without a network: ROS 2's name rules, stamps, the TwistStamped and output
// conversions, the body-frame twist of a space-frame body, the CDR encoder against an independent
// little-endian packing, the [ros2] configuration, and the pipeline's numbering of seq-less samples.
#include "config/config.hpp"
#include "pipeline/pipeline.hpp"
#include "ros2/cdr.hpp"
#include "ros2/convert.hpp"
#include "wire/ros2_names.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace dualpose;
using namespace dualpose::service;
namespace r2 = dualpose::service::ros2;
namespace names = dualpose::wire::ros2;

namespace {

constexpr int kRandomCases = 5000;

TEST(Ros2Names, TopicPathsFollowRmwRules) {
  for (const char* ok : {"dualpose", "arm", "robot/arm_1", "A_b/c9", "_x", "x__y"})
    EXPECT_EQ(names::topic_path_error(ok), nullptr) << ok;
  for (const char* bad : {"", "/arm", "arm/", "a//b", "1arm", "a/2b", "arm-1", "arm 1", "arm.1", "ärm", "a~b", "{x}"})
    EXPECT_NE(names::topic_path_error(bad), nullptr) << bad;
}

TEST(Ros2Names, FrameIds) {
  EXPECT_EQ(names::frame_id_error("arm-1 left"), nullptr);
  EXPECT_EQ(names::frame_id_error("robot/arm"), nullptr);
  EXPECT_NE(names::frame_id_error(""), nullptr);
  EXPECT_NE(names::frame_id_error("/arm"), nullptr);
}

TEST(Ros2Names, TopicNames) {
  const names::TopicNames names("lab/cell");
  EXPECT_EQ(names.twist(), "rt/lab/cell/twist");
  EXPECT_EQ(names::TopicNames::tf(), "rt/tf");
  EXPECT_EQ(names.odom("arm"), "rt/lab/cell/arm/odom");
  EXPECT_EQ(names.odom("robot/arm"), "rt/lab/cell/robot/arm/odom");
  EXPECT_EQ(names.odom("arm-1"), "");
  EXPECT_EQ(names.odom("9"), "");
  EXPECT_EQ(names::ros_topic("rt/lab/cell/twist"), "/lab/cell/twist");
  // The full ROS name is at most 247 characters: a 63-byte body fits under a short namespace
  // and not under a long one.
  const std::string body(63, 'b');
  EXPECT_NE(names.odom(body), "");
  EXPECT_EQ(names::TopicNames(std::string(200, 'n')).odom(body), "");
  EXPECT_EQ(names::ros_topic(names::TopicNames(std::string(239, 'n')).odom("b")).size(), 247u);
  EXPECT_NE(names::TopicNames(std::string(239, 'n')).odom("b"), "");
  EXPECT_EQ(names::TopicNames(std::string(240, 'n')).odom("b"), "");
}

TEST(Ros2Time, RoundTripsAndFloors) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<std::int64_t> any(std::int64_t{INT32_MIN} * 1'000'000'000,
                                                  std::int64_t{INT32_MAX} * 1'000'000'000 + 999'999'999);
  for (int i = 0; i < kRandomCases; ++i) {
    const std::int64_t ns = any(rng);
    r2::Time t{};
    ASSERT_TRUE(r2::to_ros_time(ns, t)) << ns;
    EXPECT_LT(t.nanosec, 1'000'000'000u);
    std::int64_t back = 0;
    ASSERT_TRUE(r2::to_stamp_ns(t, back));
    EXPECT_EQ(back, ns);
  }
  r2::Time t{};
  ASSERT_TRUE(r2::to_ros_time(-1, t));
  EXPECT_EQ(t.sec, -1);
  EXPECT_EQ(t.nanosec, 999'999'999u);
  ASSERT_TRUE(r2::to_ros_time(1'500'000'000, t));
  EXPECT_EQ(t.sec, 1);
  EXPECT_EQ(t.nanosec, 500'000'000u);
  // Beyond int32 seconds: refused, the message untouched.
  t = {7, 8};
  EXPECT_FALSE(r2::to_ros_time(std::int64_t{INT32_MAX} * 1'000'000'000 + 1'000'000'000, t));
  EXPECT_FALSE(r2::to_ros_time(std::int64_t{INT32_MIN} * 1'000'000'000 - 1, t));
  EXPECT_FALSE(r2::to_ros_time(std::numeric_limits<std::int64_t>::max(), t));
  EXPECT_EQ(t.sec, 7);
  EXPECT_EQ(t.nanosec, 8u);
  std::int64_t ns = 0;
  EXPECT_FALSE(r2::to_stamp_ns(r2::Time{1, 1'000'000'000}, ns));
  EXPECT_TRUE(r2::to_stamp_ns(r2::Time{INT32_MIN, 0}, ns));
  EXPECT_EQ(ns, std::int64_t{INT32_MIN} * 1'000'000'000);
}

TEST(Ros2Convert, TwistStampedIsABodyFrameTwistLinearThenAngular) {
  r2::TwistStamped msg{};
  msg.header.stamp = {3, 25};
  msg.header.frame_id = const_cast<char*>("arm");
  msg.twist.linear = {1.5, -2.5, 3.5};
  msg.twist.angular = {0.1, 0.2, -0.3};
  TwistSample s;
  s.seq = 99;
  ASSERT_TRUE(r2::to_core(msg, s));
  EXPECT_EQ(s.stamp_ns, 3'000'000'025);
  EXPECT_EQ(s.seq, 3'000'000'025u);  // the stamp: ROS has no seq
  EXPECT_EQ(s.frame, Frame::Body);
  EXPECT_EQ(s.twist.primal, Eigen::Vector3d(0.1, 0.2, -0.3));
  EXPECT_EQ(s.twist.dual, Eigen::Vector3d(1.5, -2.5, 3.5));
  msg.header.stamp.nanosec = 1'000'000'000;
  EXPECT_FALSE(r2::to_core(msg, s));
}

Pose random_pose(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Quaterniond q = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
  return Pose::from_rotation_position(q, Eigen::Vector3d(n(rng), n(rng), n(rng)) * 3.0);
}

TEST(Ros2Convert, BodyTwistOfASpaceTwist) {
  // docs/math.md §Conventions: wB = R^T w and vB = R^T rho_dot with rho_dot = v0 + w x rho,
  // computed here from the rotation matrix and the position (not through dual tensors).
  std::mt19937_64 rng(12);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < kRandomCases; ++i) {
    const Pose pose = random_pose(rng);
    const DualVector space{Eigen::Vector3d(n(rng), n(rng), n(rng)), Eigen::Vector3d(n(rng), n(rng), n(rng))};
    const Eigen::Matrix3d r = pose.rotation_matrix();
    const Eigen::Vector3d rho = pose.position();
    const Eigen::Vector3d w_body = r.transpose() * space.primal;
    const Eigen::Vector3d v_body = r.transpose() * (space.dual + space.primal.cross(rho));
    const DualVector got = r2::body_twist(pose, space, Frame::Space);
    ASSERT_LT((got.primal - w_body).norm(), 1e-12);
    ASSERT_LT((got.dual - v_body).norm(), 1e-12 * (1.0 + rho.norm()));
    const DualVector same = r2::body_twist(pose, space, Frame::Body);
    ASSERT_EQ(same.primal, space.primal);
    ASSERT_EQ(same.dual, space.dual);
  }
}

TEST(Ros2Convert, TransformAndOdometryFields) {
  std::mt19937_64 rng(13);
  const Pose pose = random_pose(rng);
  const r2::Time stamp{12, 34};
  r2::TransformStamped t{};
  r2::fill(t, stamp, "world", "arm", pose);
  EXPECT_EQ(t.header.stamp.sec, 12);
  EXPECT_EQ(t.header.stamp.nanosec, 34u);
  EXPECT_STREQ(t.header.frame_id, "world");
  EXPECT_STREQ(t.child_frame_id, "arm");
  const Eigen::Vector3d p = pose.position();
  const Eigen::Quaterniond q = pose.rotation();
  EXPECT_GE(q.w(), 0.0);
  EXPECT_EQ(t.transform.translation.x, p.x());
  EXPECT_EQ(t.transform.translation.z, p.z());
  EXPECT_EQ(t.transform.rotation.x, q.x());
  EXPECT_EQ(t.transform.rotation.w, q.w());
  r2::Odometry o{};
  o.pose.covariance[5] = 1.0;
  const DualVector twist{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(4, 5, 6)};
  r2::fill(o, stamp, "world", "arm", pose, twist);
  EXPECT_STREQ(o.header.frame_id, "world");
  EXPECT_STREQ(o.child_frame_id, "arm");
  EXPECT_EQ(o.pose.pose.position.y, p.y());
  EXPECT_EQ(o.pose.pose.orientation.z, q.z());
  EXPECT_EQ(o.twist.twist.angular.x, 1.0);
  EXPECT_EQ(o.twist.twist.linear.z, 6.0);
  for (double c : o.pose.covariance) EXPECT_EQ(c, 0.0);
  for (double c : o.twist.covariance) EXPECT_EQ(c, 0.0);
}

/// An independent little-endian CDR packer (OMG CDR / XCDR1: each value aligned to its size,
/// relative to the body; strings are a uint32 length counting the NUL, the bytes and the NUL).
struct Packer {
  std::vector<std::byte> body;
  void align(std::size_t n) {
    while (body.size() % n) body.push_back(std::byte{0});
  }
  template <class T>
  void put(T v) {
    align(sizeof(T));
    const auto bytes = std::bit_cast<std::array<std::byte, sizeof(T)>>(v);
    body.insert(body.end(), bytes.begin(), bytes.end());
  }
  void str(const char* s) {
    put(static_cast<std::uint32_t>(std::strlen(s) + 1));
    for (const char* c = s; *c; ++c) body.push_back(static_cast<std::byte>(*c));
    body.push_back(std::byte{0});
  }
  std::vector<std::byte> message() const {
    const std::size_t pad = (4 - body.size() % 4) % 4;
    std::vector<std::byte> out(4 + body.size() + pad, std::byte{0});
    out[1] = std::byte{1};
    out[3] = static_cast<std::byte>(pad);
    std::copy(body.begin(), body.end(), out.begin() + 4);
    return out;
  }
};

std::vector<std::byte> bytes_of(std::span<const std::byte> s) { return {s.begin(), s.end()}; }

TEST(Ros2Cdr, EncoderMatchesAnIndependentPacking) {
  static_assert(std::endian::native == std::endian::little, "the packer writes host order");
  std::mt19937_64 rng(14);
  r2::CdrEncoder encoder;
  // Frame names of every length mod 8 move the doubles' padding about.
  for (const char* body : {"a", "ab", "abc", "abcd", "abcde", "abcdef", "abcdefg", "abcdefgh"}) {
    const Pose pose = random_pose(rng);
    const r2::Time stamp{-5, 999'999'999};
    r2::TransformStamped t{};
    r2::fill(t, stamp, "world", body, pose);
    r2::TFMessage tf{};
    tf.transforms = {1, 1, &t, false};
    Packer pt;
    pt.put<std::uint32_t>(1);  // sequence length
    pt.put<std::int32_t>(-5);
    pt.put<std::uint32_t>(999'999'999);
    pt.str("world");
    pt.str(body);
    for (double v : {t.transform.translation.x, t.transform.translation.y, t.transform.translation.z,
                     t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w})
      pt.put(v);
    EXPECT_EQ(bytes_of(encoder.encode(tf)), pt.message()) << body;

    r2::Odometry o{};
    const DualVector twist{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(4, 5, 6)};
    r2::fill(o, stamp, "world", body, pose, twist);
    o.pose.covariance[7] = 0.25;  // not all zero: the array's place matters
    Packer po;
    po.put<std::int32_t>(-5);
    po.put<std::uint32_t>(999'999'999);
    po.str("world");
    po.str(body);
    const auto& pp = o.pose.pose;
    for (double v : {pp.position.x, pp.position.y, pp.position.z, pp.orientation.x, pp.orientation.y, pp.orientation.z,
                     pp.orientation.w})
      po.put(v);
    for (double v : o.pose.covariance) po.put(v);
    for (double v : {4.0, 5.0, 6.0, 1.0, 2.0, 3.0}) po.put(v);  // linear, then angular
    for (double v : o.twist.covariance) po.put(v);
    EXPECT_EQ(bytes_of(encoder.encode(o)), po.message()) << body;
  }
  // A long message after short ones (the buffer grows), then a short one again.
  std::string long_name(4000, 'x');
  r2::TwistStamped ts{};
  ts.header.frame_id = long_name.data();
  EXPECT_EQ(encoder.encode(ts).size(), 4u + 8 + 4 + 4001 + 3 + 48 + 0);
  ts.header.frame_id = const_cast<char*>("abc");
  Packer pw;
  pw.put<std::int32_t>(0);
  pw.put<std::uint32_t>(0);
  pw.str("abc");
  for (int i = 0; i < 6; ++i) pw.put(0.0);
  EXPECT_EQ(bytes_of(encoder.encode(ts)), pw.message());
}

// ---- [ros2] configuration -----------------------------------------------------------------------

CommandLine parse(std::vector<const char*> args) {
  args.insert(args.begin(), "dualposed");
  return parse_command_line(static_cast<int>(args.size()), args.data());
}

TEST(Ros2Config, DefaultsOffDualposeWorld) {
  const ServiceConfig c;
  EXPECT_FALSE(c.ros2_enabled);
  EXPECT_EQ(c.ros2_namespace, "dualpose");
  EXPECT_EQ(c.ros2_world_frame, "world");
  const ServiceConfig file = load_config(DUALPOSE_SOURCE_DIR "/deploy/dualposed.toml");
  EXPECT_FALSE(file.ros2_enabled);
  EXPECT_EQ(file.ros2_namespace, "dualpose");
  EXPECT_EQ(file.ros2_world_frame, "world");
}

TEST(Ros2Config, TomlFlagsAndRoundTrip) {
  ServiceConfig c = parse_config("[ros2]\nenabled = true\nnamespace = \"lab/cell_2\"\nworld_frame = \"map\"\n");
  EXPECT_TRUE(c.ros2_enabled);
  EXPECT_EQ(c.ros2_namespace, "lab/cell_2");
  EXPECT_EQ(c.ros2_world_frame, "map");
  const ServiceConfig back = parse_config(to_toml(c));
  EXPECT_TRUE(back.ros2_enabled);
  EXPECT_EQ(back.ros2_namespace, c.ros2_namespace);
  EXPECT_EQ(back.ros2_world_frame, c.ros2_world_frame);
  const CommandLine cl = parse({"--ros2", "--ros2-namespace", "cell", "--ros2-world-frame", "odom"});
  EXPECT_TRUE(cl.config.ros2_enabled);
  EXPECT_EQ(cl.config.ros2_namespace, "cell");
  EXPECT_EQ(cl.config.ros2_world_frame, "odom");
  EXPECT_FALSE(parse({}).config.ros2_enabled);
}

TEST(Ros2Config, BadNamesAreConfigErrors) {
  auto error_of = [](std::vector<const char*> args) {
    try {
      parse(std::move(args));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // A flag's error names the flag (it is where the value came from), a file's its position and key.
  EXPECT_EQ(error_of({"--ros2-namespace", "/dualpose"}).rfind("--ros2-namespace: ", 0), 0u);
  EXPECT_EQ(error_of({"--ros2-namespace", "my-robot"}).rfind("--ros2-namespace: ", 0), 0u);
  EXPECT_EQ(error_of({"--ros2-namespace", ""}).rfind("--ros2-namespace: ", 0), 0u);
  EXPECT_NE(error_of({"--ros2-namespace", std::string(250, 'n').c_str()}).find("too long"), std::string::npos);
  EXPECT_EQ(error_of({"--ros2-world-frame", "/world"}).rfind("--ros2-world-frame: ", 0), 0u);
  try {
    validate(parse_config("[ros2]\nnamespace = \"my-robot\"\n", "t.toml"));
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("t.toml:2:13: ros2.namespace: ", 0), 0u) << e.what();
  }
  EXPECT_THROW(parse_config("[ros2]\nenable = true\n"), ConfigError);  // a typo is an error
  EXPECT_THROW(parse_config("[ros2]\nenabled = 1\n"), ConfigError);
}

// ---- samples without seq ---------------------------------------------------------------------

struct SeqSink final : PoseSink {
  std::vector<std::uint64_t> seqs;
  std::vector<Frame> frames;
  std::vector<DualVector> twists;
  PublishCount publish(const PoseUpdate& u) noexcept override {
    seqs.push_back(u.seq);
    frames.push_back(u.frame);
    twists.push_back(u.twist ? *u.twist : DualVector{Eigen::Vector3d::Constant(NAN), Eigen::Vector3d::Zero()});
    return {1, 0};
  }
};

/// A TwistStamped of body `body` at `stamp_ms`, as the ROS 2 source reads it (r2::to_core).
TwistArrival ros_sample(std::int64_t stamp_ms) {
  r2::TwistStamped msg{};
  msg.header.stamp = {static_cast<std::int32_t>(stamp_ms / 1000),
                      static_cast<std::uint32_t>(stamp_ms % 1000) * 1'000'000};
  msg.twist.linear = {1, 0, 0};
  msg.twist.angular = {0.1, 0.2, 0.3 + 0.01 * static_cast<double>(stamp_ms)};
  TwistArrival a;
  EXPECT_TRUE(r2::to_core(msg, a.sample));
  a.arrival_ns = steady_ns();
  a.seq_counts = false;
  return a;
}

struct SeqTest : ::testing::Test {
  IntegratorConfig config;
  SeqSink sink;
  HistoryConfig history{0.5, 1024, /*reorder_window_s=*/0.05};
  Pipeline pipeline{config,
                    history,
                    16,
                    {&sink},
                    std::make_shared<spdlog::logger>("null", std::make_shared<spdlog::sinks::null_sink_mt>()),
                    1'000'000'000};
  void push(std::string_view body, std::int64_t stamp_ms) { pipeline.on_twist(body, ros_sample(stamp_ms)); }
};

TEST_F(SeqTest, ASamplesSeqIsItsStampAndARefusedOneIsNotPublished) {
  push("a", 1);
  push("b", 1);
  push("a", 2);
  push("a", 2);  // same stamp: stamp_not_after_last
  push("a", 3);
  push("b", 5);
  EXPECT_EQ(sink.seqs, (std::vector<std::uint64_t>{1'000'000, 1'000'000, 2'000'000, 3'000'000, 5'000'000}));
  EXPECT_EQ(pipeline.stats().rejected[slot(SampleStatus::StampNotAfterLast)].load(), 1u);
}

TEST_F(SeqTest, PosesEqualTheOfflineIntegratorWithTheStampsAsSeqs) {
  // What `dualpose integrate` computes for the same samples with seq = stamp_ns.
  BodyIntegrator offline(config);
  for (std::int64_t k = 1; k <= 200; ++k) {
    push("arm", k);
    ASSERT_TRUE(accepted(offline.push(ros_sample(k).sample)));
  }
  ASSERT_EQ(sink.seqs.size(), 200u);
  pipeline.for_each_pose([&](const PoseUpdate& u) {
    EXPECT_EQ(u.seq, 200'000'000u);
    EXPECT_EQ(u.pose.raw().real.coeffs(), offline.pose().raw().real.coeffs());
    EXPECT_EQ(u.pose.raw().dual.coeffs(), offline.pose().raw().dual.coeffs());
    ASSERT_NE(u.twist, nullptr);
    EXPECT_EQ(u.twist->primal, ros_sample(200).sample.twist.primal);
    EXPECT_EQ(u.frame, Frame::Body);
  });
}

// A TwistStamped 2 ms late inside the reorder window used to get the next
// number with an earlier stamp and be refused (stamp_not_after_last); its stamp is its seq now, so
// it is put in its place and the body ends exactly where the samples in order take it.
TEST_F(SeqTest, ALateSampleInsideTheReorderWindowIsReorderedToTheInOrderBits) {
  Pipeline in_order{config,
                    history,
                    16,
                    {},
                    std::make_shared<spdlog::logger>("null", std::make_shared<spdlog::sinks::null_sink_mt>()),
                    1'000'000'000};
  for (std::int64_t k = 1; k <= 40; ++k) in_order.on_twist("arm", ros_sample(10 * k));
  for (std::int64_t k = 1; k <= 40; ++k) {
    if (k == 20) continue;
    push("arm", 10 * k);
    if (k == 21) push("arm", 200);  // the sample of 200 ms arrives after the one of 210 ms
  }
  EXPECT_EQ(pipeline.stats().reordered.load(), 1u);
  EXPECT_EQ(pipeline.stats().twists_rejected.load(), 0u);
  DualQuaternion late{}, ordered{};
  pipeline.for_each_pose([&](const PoseUpdate& u) { late = u.pose.raw(); });
  in_order.for_each_pose([&](const PoseUpdate& u) { ordered = u.pose.raw(); });
  EXPECT_EQ(late.real.coeffs(), ordered.real.coeffs());
  EXPECT_EQ(late.dual.coeffs(), ordered.dual.coeffs());
}

TEST_F(SeqTest, UpdatesCarryTheSampleTwist) {
  push("arm", 1);
  push("arm", 2);
  ASSERT_EQ(sink.twists.size(), 2u);
  EXPECT_EQ(sink.twists[1].primal, ros_sample(2).sample.twist.primal);
  EXPECT_EQ(sink.twists[1].dual, ros_sample(2).sample.twist.dual);
  EXPECT_EQ(sink.frames[1], Frame::Body);
}

}  // namespace
