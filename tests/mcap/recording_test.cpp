// The recording layout (client/recording) without a network: the schemas a file carries, the CDR
// decoder over good and bad bytes, the frames channel's JSON, the topic table, and what a recorded
// message's sequence is.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "dds/convert.hpp"
#include "mcap/format.hpp"
#include "mcap/reader.hpp"
#include "mcap/recorder.hpp"
#include "recording/capture.hpp"
#include "recording/cdr.hpp"
#include "recording/frames.hpp"
#include "recording/sample_cdr.hpp"
#include "recording/schemas.hpp"
#include "recording/topics.hpp"

namespace dualpose::recording {
namespace {

dualpose_msg_Twist a_twist(const char* body = "arm") {
  dualpose_msg_Twist m{};
  (void)dds::set_key(m.body, body);
  dds::to_wire(TwistSample{123456789, 42, Frame::Body,
                           DualVector{Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(1.5, 2.5, -3.5)}},
               m);
  return m;
}

mcap::Bytes encoded(const dualpose_msg_Twist& m) {
  SampleEncoder encoder;
  mcap::Bytes out;
  encoder.encode(dualpose_msg_Twist_desc, &m, out);
  return out;
}

TEST(Schemas, TheOmgidlOfATypeHoldsExactlyTheDefinitionsItNeeds) {
  const std::string twist = omgidl_schema("dualpose::msg::Twist");
  EXPECT_EQ(twist.rfind("module dualpose {\nmodule msg {\n", 0), 0u) << twist;
  for (const char* needed : {"struct Vector3 ", "struct DualVector3 ", "enum Frame ", "struct Twist "})
    EXPECT_NE(twist.find(needed), std::string::npos) << needed;
  for (const char* other : {"Quaternion", "Pose", "Status", "//"})
    EXPECT_EQ(twist.find(other), std::string::npos) << other;
  const std::string pq = omgidl_schema("dualpose::msg::PositionQuaternionPose");
  EXPECT_NE(pq.find("struct Quaternion "), std::string::npos);
  EXPECT_EQ(pq.find("DualQuaternion"), std::string::npos);
  EXPECT_THROW(omgidl_schema("dualpose::msg::Nothing"), std::invalid_argument);
  EXPECT_THROW(omgidl_schema("other::Twist"), std::invalid_argument);
}

TEST(Schemas, Ros2msgIsTheMsgFileThenEachDependencyAfterItsDelimiterSorted) {
  const std::string s = ros2msg_schema("geometry_msgs/msg/TwistStamped");
  const std::string rule = std::string(80, '=');
  EXPECT_EQ(s.rfind("# A twist with reference coordinate frame and timestamp", 0), 0u) << s;
  // rosbag2's order: the root's dependencies sorted (geometry_msgs/Twist before std_msgs/Header),
  // each followed depth first by its own.
  const auto twist = s.find(rule + "\nMSG: geometry_msgs/Twist\n");
  const auto vector3 = s.find(rule + "\nMSG: geometry_msgs/Vector3\n");
  const auto header = s.find(rule + "\nMSG: std_msgs/Header\n");
  const auto time = s.find(rule + "\nMSG: builtin_interfaces/Time\n");
  ASSERT_NE(twist, std::string::npos);
  ASSERT_NE(vector3, std::string::npos);
  ASSERT_NE(header, std::string::npos);
  ASSERT_NE(time, std::string::npos);
  EXPECT_LT(twist, vector3);
  EXPECT_LT(vector3, header);
  EXPECT_LT(header, time);
  EXPECT_EQ(s.find("MSG: geometry_msgs/Vector3", vector3 + rule.size() + 2), std::string::npos);  // once
  EXPECT_THROW(ros2msg_schema("geometry_msgs/msg/Nothing"), std::invalid_argument);
}

TEST(Schemas, TheFramesSchemaIsFoxglovesFrameTransforms) {
  const nlohmann::json schema = nlohmann::json::parse(frame_transforms_schema());
  EXPECT_EQ(schema.at("title"), "foxglove.FrameTransforms");
  EXPECT_TRUE(schema.at("properties").contains("transforms"));
}

TEST(Cdr, ASampleDecodesToItsStructAndEncodesBackToTheSameBytes) {
  const dualpose_msg_Twist m = a_twist();
  const mcap::Bytes bytes = encoded(m);
  ASSERT_GE(bytes.size(), 4u);
  EXPECT_EQ(bytes[0], 0x00);
  EXPECT_EQ(bytes[1], 0x01);  // CDR_LE
  const auto back = decode<dualpose_msg_Twist>(bytes);
  EXPECT_EQ(std::memcmp(&back, &m, sizeof m), 0);
  EXPECT_EQ(encoded(back), bytes);
}

TEST(Cdr, BigEndianAndXcdr2DecodeToTheSameValues) {
  // The same twist by hand, big-endian XCDR1 (8-byte values aligned to 8) and little-endian plain
  // XCDR2 (aligned to 4): body "ab", stamp 7, seq 9, frame BODY, velocity 1..6.
  const auto put = [](mcap::Bytes& b, std::uint64_t v, int n, bool big) {
    for (int i = 0; i < n; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * (big ? n - 1 - i : i))));
  };
  for (const bool xcdr2 : {false, true}) {
    const bool big = !xcdr2;
    mcap::Bytes b{0x00, static_cast<std::uint8_t>(xcdr2 ? 0x07 : 0x00), 0x00, 0x00};
    put(b, 3, 4, big);
    b.insert(b.end(), {'a', 'b', 0});
    while ((b.size() - 4) % (xcdr2 ? 4 : 8) != 0) b.push_back(0);
    put(b, 7, 8, big);
    put(b, 9, 8, big);
    put(b, 1, 4, big);
    while ((b.size() - 4) % (xcdr2 ? 4 : 8) != 0) b.push_back(0);
    for (int i = 1; i <= 6; ++i) {
      const double x = i;
      std::uint64_t bits;
      std::memcpy(&bits, &x, 8);
      put(b, bits, 8, big);
    }
    const auto m = decode<dualpose_msg_Twist>(b);
    EXPECT_EQ(std::string(dds::key_view(m.body)), "ab");
    EXPECT_EQ(m.stamp_ns, 7);
    EXPECT_EQ(m.seq, 9u);
    EXPECT_EQ(m.frame, dualpose_msg_BODY);
    EXPECT_EQ(m.velocity.primal.x, 1.0);
    EXPECT_EQ(m.velocity.dual.z, 6.0);
  }
}

TEST(Cdr, BadBytesAreRefusedNamingTheByte) {
  const mcap::Bytes good = encoded(a_twist());
  for (std::size_t cut = 0; cut < good.size(); ++cut) {  // every truncation
    const mcap::Bytes part(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(cut));
    try {
      (void)decode<dualpose_msg_Twist>(part);
      ADD_FAILURE() << "a twist cut to " << cut << " bytes decoded";
    } catch (const CdrError& e) {
      EXPECT_LE(e.offset(), cut);
    }
  }
  mcap::Bytes bad = good;
  bad[1] = 0x42;  // an encapsulation that is not plain CDR
  EXPECT_THROW((void)decode<dualpose_msg_Twist>(bad), CdrError);
  bad = good;
  bad[4] = 200;  // the body's length: over its bound of 63
  EXPECT_THROW((void)decode<dualpose_msg_Twist>(bad), CdrError);
  bad = good;
  bad[4 + 4 + 3] = 'x';  // "arm" loses its NUL
  EXPECT_THROW((void)decode<dualpose_msg_Twist>(bad), CdrError);
}

// Any bytes: a decoder throws CdrError or returns, never reads out of bounds (the sanitizers'
// build and the fuzzer see the same code).
TEST(Cdr, RandomBytesNeverCrashTheDecoders) {
  std::mt19937_64 rng(99);
  const mcap::Bytes good = encoded(a_twist());
  for (int trial = 0; trial < 20000; ++trial) {
    mcap::Bytes b = good;
    b.resize(rng() % (good.size() + 16));
    for (int k = 0; k < 3; ++k)
      if (!b.empty()) b[rng() % b.size()] = static_cast<std::uint8_t>(rng());
    for (auto f : {+[](std::span<const std::uint8_t> x) { (void)decode<dualpose_msg_Twist>(x); },
                   +[](std::span<const std::uint8_t> x) { (void)decode<dualpose_msg_ScrewPose>(x); },
                   +[](std::span<const std::uint8_t> x) { (void)decode<dualpose_msg_RodriguesPose>(x); },
                   +[](std::span<const std::uint8_t> x) { (void)decode_ros_twist_stamped(x); }}) {
      try {
        f(b);
      } catch (const CdrError&) {
      }
    }
  }
}

TEST(Frames, TheJsonIsFoxglovesFormWithTheNumbersExact) {
  const double t[3] = {0.1, -2.5e-300, 1e300};
  const double q[4] = {std::sqrt(0.5), 0.0, std::sqrt(0.5), -0.0};
  const nlohmann::json j = nlohmann::json::parse(frame_transforms_json("world", "arm \"7\"\n\x01", -1500000001, t, q));
  ASSERT_EQ(j.at("transforms").size(), 1u);
  const nlohmann::json& f = j.at("transforms")[0];
  EXPECT_EQ(f.at("parent_frame_id"), "world");
  EXPECT_EQ(f.at("child_frame_id"), "arm \"7\"\n\x01");
  EXPECT_EQ(f.at("timestamp").at("sec"), -2);  // floor division: nsec is never negative
  EXPECT_EQ(f.at("timestamp").at("nsec"), 499999999);
  EXPECT_EQ(f.at("translation").at("y").get<double>(), t[1]);
  EXPECT_EQ(f.at("translation").at("z").get<double>(), t[2]);
  EXPECT_EQ(f.at("rotation").at("w").get<double>(), q[0]);
  EXPECT_EQ(f.at("rotation").at("y").get<double>(), q[2]);
  const double nan[3] = {std::numeric_limits<double>::quiet_NaN(), 0, 0};
  EXPECT_TRUE(
      nlohmann::json::parse(frame_transforms_json("w", "b", 0, nan, q))["transforms"][0]["translation"]["x"].is_null());
  // A name that is not ASCII is escaped by the JSON library (invalid UTF-8 replaced).
  EXPECT_NO_THROW(nlohmann::json::parse(frame_transforms_json("w", "b\xc3\xa9\xff", 0, t, q)));
}

TEST(Topics, EveryDualposeTopicHasItsTypeAndEveryNameSelectsIt) {
  const std::vector<TopicSpec> all = dualpose_topics("dualpose/");
  EXPECT_EQ(all.size(), 10u);
  for (const TopicSpec& s : all) {
    EXPECT_EQ(s.channel_topic, s.dds_topic);
    EXPECT_EQ(std::string(s.descriptor->m_typename), s.schema_name) << s.name;
    EXPECT_EQ(select_topics(all, {s.name}).front().dds_topic, s.dds_topic);
    EXPECT_EQ(select_topics(all, {s.dds_topic}).front().name, s.name);
    EXPECT_NO_THROW((void)s.schema_data());
  }
  EXPECT_THROW(select_topics(all, {"pose/matrix"}), std::invalid_argument);
  for (const TopicSpec& s : ros2_topics("dualpose")) {
    EXPECT_EQ("rt" + s.channel_topic, s.dds_topic);
    EXPECT_NE(s.channel_metadata().at("offered_qos_profiles").find("reliability: 1"), std::string::npos);
  }
  EXPECT_EQ(odom_body("dualpose", "rt/dualpose/arm/odom"), "arm");
  EXPECT_FALSE(odom_body("dualpose", "rt/dualpose/a/b/odom"));
  EXPECT_FALSE(odom_body("dualpose", "rt/other/arm/odom"));
}

TEST(Topics, ARecordedChannelIsKnownByItsSchemaAndTopic) {
  mcap::Schema dq{1, "dualpose::msg::DualQuaternionPose", "omgidl", ""};
  const auto set = spec_of_channel({1, 1, "x/set_pose", "cdr", {}}, &dq);
  ASSERT_TRUE(set);
  EXPECT_EQ(set->kind, TopicKind::SetPose);
  EXPECT_EQ(set->dds_topic, "x/set_pose");
  const auto pose = spec_of_channel({2, 1, "x/pose/dual_quaternion", "cdr", {}}, &dq);
  ASSERT_TRUE(pose);
  EXPECT_EQ(pose->kind, TopicKind::Pose);
  EXPECT_FALSE(spec_of_channel({3, 1, "t", "json", {}}, &dq));     // not CDR
  EXPECT_FALSE(spec_of_channel({4, 0, "t", "cdr", {}}, nullptr));  // no schema
  mcap::Schema ros{2, "geometry_msgs/msg/TwistStamped", "ros2msg", ""};
  const auto twist = spec_of_channel({5, 2, "/ns/twist", "cdr", {}}, &ros);
  ASSERT_TRUE(twist);
  EXPECT_EQ(twist->dds_topic, "rt/ns/twist");
}

// The flight recorder's channels: a pushed struct is written as the CDR Cyclone would put on the
// wire for it, and the frames are derived from it as from a recorded sample.
TEST(Recording, ASampleChannelWritesTheSamplesCdrAndDerivesFrames) {
  const std::string path = (std::filesystem::temp_directory_path() / "dualpose-sample-channel.mcap").string();
  dualpose_msg_PositionQuaternionPose pq{};
  char key[dds::kKeyBytes]{};
  (void)dds::set_key(key, "tool");
  dds::set_header(pq, key, 2000000000, 7);
  dds::fill(pq, Pose::from_rotation_position(Eigen::Quaterniond(std::sqrt(0.5), 0, std::sqrt(0.5), 0),
                                             Eigen::Vector3d(1, 2, 3)));
  {
    mcap::RecorderOptions o;
    o.path = path;
    o.overflow = mcap::Overflow::Drop;
    mcap::Recorder recorder(o);
    const TopicSpec spec = select_topics(dualpose_topics("dualpose/"), {"pose/position_quaternion"}).front();
    const std::uint16_t frames = declare_frames_channel(recorder);
    const std::uint16_t channel = declare_channel(recorder, spec, frames, "world", Payload::Sample);
    ASSERT_TRUE(recorder.push(channel, 7, 10, 9, {reinterpret_cast<const std::uint8_t*>(&pq), sizeof pq}));
    recorder.close();
  }
  mcap::Reader reader(path);
  std::map<std::string, mcap::Bytes> got;
  reader.read_messages({}, [&](const mcap::MessageView& m) {
    got[m.channel.topic].assign(m.data.begin(), m.data.end());
    return true;
  });
  SampleEncoder encoder;
  mcap::Bytes expected;
  encoder.encode(dualpose_msg_PositionQuaternionPose_desc, &pq, expected);
  EXPECT_EQ(got.at("dualpose/pose/position_quaternion"), expected);
  const auto frame =
      nlohmann::json::parse(std::string(got.at("/dualpose/frames").begin(), got.at("/dualpose/frames").end()));
  EXPECT_EQ(frame["transforms"][0]["child_frame_id"], "tool");
  EXPECT_EQ(frame["transforms"][0]["translation"]["z"].get<double>(), pq.position.z);
  std::filesystem::remove(path);
}

TEST(Topics, TheSequenceIsTheLow32BitsOfSeq) {
  dualpose_msg_Twist m = a_twist();
  m.seq = 0x123456789ull;
  const TopicSpec twist = select_topics(dualpose_topics("dualpose/"), {"twist"}).front();
  EXPECT_EQ(twist.sequence_of(encoded(m)), 0x23456789u);
  const TopicSpec status = select_topics(dualpose_topics("dualpose/"), {"status"}).front();
  EXPECT_EQ(status.sequence_of({}), 0u);  // a type without a seq
}

}  // namespace
}  // namespace dualpose::recording
