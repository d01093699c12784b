// The ROS 2 profile on the wire, with real processes: dualposed --ros2, and a ROS 2 node built
// only from idl/ros2/ and Cyclone's C API (ros_node.hpp) on the same domain, in the private
// loopback namespace (tools/netns.sh). The node sends TwistStamped and reads /tf and odometry;
// the poses equal `dualpose integrate` bit for bit; the bytes on the wire are what the
// independent ROS 2 serializer @foxglove/rosmsg2-serialization (tests/ros2/node) reads and writes;
// discovery shows ROS 2's topic names, type names and QoS.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>

#include "harness.hpp"
#include "ros2/cdr.hpp"
#include "ros_node.hpp"
#include "ros_poses.hpp"

#include <nlohmann/json.hpp>

namespace dualpose::it {
namespace {

using ros2_node::Bytes;
using TwistStamped = geometry_msgs_msg_dds__TwistStamped_;
using TFMessage = tf2_msgs_msg_dds__TFMessage_;
using Odometry = nav_msgs_msg_dds__Odometry_;

/// The tests' DDS domains: 180 + the test's rank (the harness numbers from 20 in every binary, and
/// these run beside the integration tests).
constexpr std::uint32_t kFirstRos2Domain = 180;

// ---- JSON forms of the ROS messages: the field names of the .msg files, as the serializer has them

Json vec3(const geometry_msgs_msg_dds__Vector3_& v) { return {{"x", v.x}, {"y", v.y}, {"z", v.z}}; }
Json point(const geometry_msgs_msg_dds__Point_& v) { return {{"x", v.x}, {"y", v.y}, {"z", v.z}}; }
Json quat(const geometry_msgs_msg_dds__Quaternion_& q) { return {{"x", q.x}, {"y", q.y}, {"z", q.z}, {"w", q.w}}; }
Json header(const std_msgs_msg_dds__Header_& h) {
  return {{"stamp", {{"sec", h.stamp.sec}, {"nanosec", h.stamp.nanosec}}}, {"frame_id", h.frame_id}};
}
Json twist(const geometry_msgs_msg_dds__Twist_& t) {
  return {{"linear", vec3(t.linear)}, {"angular", vec3(t.angular)}};
}
Json covariance(const double (&c)[36]) { return Json(std::vector<double>(c, c + 36)); }

Json to_json(const TwistStamped& m) { return {{"header", header(m.header)}, {"twist", twist(m.twist)}}; }
Json to_json(const geometry_msgs_msg_dds__TransformStamped_& t) {
  return {{"header", header(t.header)},
          {"child_frame_id", t.child_frame_id},
          {"transform", {{"translation", vec3(t.transform.translation)}, {"rotation", quat(t.transform.rotation)}}}};
}
Json to_json(const TFMessage& m) {
  Json transforms = Json::array();
  for (std::uint32_t i = 0; i < m.transforms._length; ++i) transforms.push_back(to_json(m.transforms._buffer[i]));
  return {{"transforms", transforms}};
}
Json to_json(const Odometry& m) {
  return {{"header", header(m.header)},
          {"child_frame_id", m.child_frame_id},
          {"pose",
           {{"pose", {{"position", point(m.pose.pose.position)}, {"orientation", quat(m.pose.pose.orientation)}}},
            {"covariance", covariance(m.pose.covariance)}}},
          {"twist", {{"twist", twist(m.twist.twist)}, {"covariance", covariance(m.twist.covariance)}}}};
}

/// The serializer's strings for numbers JSON lacks, back to numbers.
void restore_numbers(Json& j) {
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "-0") j = -0.0;
    if (s == "NaN") j = std::nan("");
  } else if (j.is_structured()) {
    for (Json& v : j) restore_numbers(v);
  }
}

std::string hex(const Bytes& b) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (std::uint8_t c : b) s += {digits[c >> 4], digits[c & 15]};
  return s;
}
Bytes unhex(const std::string& s) {
  Bytes b(s.size() / 2);
  for (std::size_t i = 0; i < b.size(); ++i)
    b[i] = static_cast<std::uint8_t>(std::stoi(s.substr(2 * i, 2), nullptr, 16));
  return b;
}
template <class Msg>
Bytes encoded(service::ros2::CdrEncoder& encoder, const Msg& msg) {
  const auto bytes = encoder.encode(msg);
  const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data());
  return Bytes(p, p + bytes.size());
}

Json ros_twist_json(const RosTwist& t) {
  return {{"header", {{"stamp", {{"sec", t.sec}, {"nanosec", t.nanosec}}}, {"frame_id", t.body}}},
          {"twist",
           {{"linear", {{"x", t.linear[0]}, {"y", t.linear[1]}, {"z", t.linear[2]}}},
            {"angular", {{"x", t.angular[0]}, {"y", t.angular[1]}, {"z", t.angular[2]}}}}}};
}

class Ros2Wire : public ProcessTest {
 protected:
  void SetUp() override {
    ProcessTest::SetUp();
    if (IsSkipped()) return;
    domain_ = domain_ - kFirstDomain + kFirstRos2Domain;
  }

  /// dualposed --ros2 and the node, matched to each other.
  void start(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args{"--ros2", "--log-level", "info"};
    args.insert(args.end(), extra.begin(), extra.end());
    service_.emplace(start_service(args));
    node_ = std::make_unique<ros2_node::Node>(domain_, "dualpose");
    ASSERT_TRUE(node_->wait_for_service(20s)) << read_text(scratch_.path("dualposed.log"));
    std::this_thread::sleep_for(300ms);  // dualposed's side of the match
  }
  void stop_service() {
    node_.reset();
    EXPECT_EQ(service_->stop(10s), 0) << read_text(scratch_.path("dualposed.log"));
  }

  void send(const Json& sample) {
    const RosTwist t = ros_twist(sample);
    ASSERT_TRUE(node_->send(t.body.c_str(), t.sec, t.nanosec, t.linear, t.angular));
  }

  /// Every transform on /tf until `n` arrived (or 20 s passed), in order of arrival.
  std::vector<ros2_node::Received<TFMessage>> tf_messages(std::size_t n) {
    std::vector<ros2_node::Received<TFMessage>> all;
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (all.size() < n && std::chrono::steady_clock::now() < deadline) {
      node_->wait_for_tf(100ms);
      for (auto& m : node_->take_tf()) all.push_back(std::move(m));
    }
    return all;
  }
  /// A body's odometry for its `n` samples: at least those from its second on (the topic appears
  /// with the first pose, which a reader matched in time also gets), in order of arrival.
  std::vector<ros2_node::Received<Odometry>> odometry(const std::string& body, std::size_t n) {
    std::vector<ros2_node::Received<Odometry>> all;
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (all.size() < n - 1 && std::chrono::steady_clock::now() < deadline) {
      for (auto& m : node_->take_odometry(body)) all.push_back(std::move(m));
      std::this_thread::sleep_for(10ms);
    }
    std::this_thread::sleep_for(50ms);
    for (auto& m : node_->take_odometry(body)) all.push_back(std::move(m));
    EXPECT_TRUE(all.size() == n - 1 || all.size() == n) << body << ": " << all.size() << " of " << n;
    return all;
  }

  /// The serializer over JSON lines (decode: {type, cdr}; encode: {type, message}).
  std::vector<Json> serializer(const std::string& mode, const std::vector<Json>& lines) {
    const std::string in = scratch_.path("js_" + mode + ".in"), out = scratch_.path("js_" + mode + ".out");
    write_json_lines(in, lines);
    ChildProcess::Options o;
    o.stdin_path = in;
    o.stdout_path = out;
    o.stderr_path = scratch_.path("js_" + mode + ".err");
    ChildProcess js({DUALPOSE_NODE, DUALPOSE_ROS2_JS_DIR "/cdr.js", DUALPOSE_ROS2_MSG_DIR, mode}, o);
    EXPECT_EQ(wait_exit(js, 60s, "node cdr.js"), 0) << read_text(o.stderr_path);
    std::vector<Json> result = read_json_lines(out);
    for (Json& j : result) restore_numbers(j);
    return result;
  }
  void require_serializer() {
    if (std::string(DUALPOSE_NODE).empty() ||
        !std::filesystem::exists(DUALPOSE_ROS2_JS_DIR "/node_modules/@foxglove/rosmsg2-serialization"))
      GTEST_SKIP() << "needs node and `npm ci` in tests/ros2/node (tools/setup.sh does it when npm exists)";
  }

  std::optional<ChildProcess> service_;
  std::unique_ptr<ros2_node::Node> node_;
};

// ---- the tests ----------------------------------------------------------------------------------

// Three bodies (one of them with a '/' in its name) stream body-frame TwistStamped; every sample's
// pose comes back on /tf and on the body's odometry, bitwise equal to `dualpose integrate` over
// the same samples numbered 1..N, and the dualpose pose topics carry those numbers.
TEST_F(Ros2Wire, PosesOnTfAndOdometryEqualIntegrate) {
  const std::vector<std::string> bodies{"arm", "robot/wrist", "base_2"};
  constexpr int kCount = 80;
  const std::vector<Json> samples = twist_stream(bodies, kCount, "body");
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, samples);
  const auto expected = by_body(integrate_offline(input, {"--to", "position_quaternion"}));

  start();
  ChildProcess echo = start_echo("position_quaternion", samples.size(), "echo");
  // The first sample of each body creates its odometry topic; subscribe to it, then stream the rest.
  for (std::size_t i = 0; i < bodies.size(); ++i) send(samples[i]);
  for (const std::string& body : bodies) ASSERT_TRUE(node_->subscribe_odometry(body, 20s)) << body;
  std::this_thread::sleep_for(500ms);
  for (std::size_t i = bodies.size(); i < samples.size(); ++i) {
    send(samples[i]);
    if (i % 20 == 0) std::this_thread::sleep_for(5ms);  // a paced stream, not one burst
  }

  const auto tf = tf_messages(samples.size());
  for (const auto& m : tf) EXPECT_EQ(m.msg->transforms._length, 1u);  // one transform per pose update
  const auto by = transforms_by_body(tf);
  ASSERT_EQ(by.size(), bodies.size());
  for (const std::string& body : bodies) expect_tf_equals(by.at(body), expected.at(body), "world");

  for (const std::string& body : bodies) {
    const auto odom = odometry(body, kCount);
    const std::size_t first = kCount - odom.size();  // 0 when the first pose's odometry came too
    ASSERT_LE(first, 1u) << body;
    for (std::size_t k = 0; k < odom.size(); ++k) {
      const Odometry& o = *odom[k].msg;
      const Json& want = expected.at(body)[first + k];
      EXPECT_STREQ(o.header.frame_id, "world");
      EXPECT_EQ(std::string(o.child_frame_id), body);
      EXPECT_EQ(stamp_of(o.header), want.at("stamp_ns").get<std::int64_t>());
      expect_bitwise_equal(position_quaternion(o.pose.pose.position, o.pose.pose.orientation),
                           want.at("position_quaternion"), "odom " + body);
      // The twist is the sample's own body-frame twist, as sent (README: the velocity at the stamp).
      const std::size_t column =
          static_cast<std::size_t>(std::find(bodies.begin(), bodies.end(), body) - bodies.begin());
      const RosTwist sent = ros_twist(samples[(first + k) * bodies.size() + column]);
      ASSERT_EQ(sent.body, body);
      const geometry_msgs_msg_dds__Twist_& tw = o.twist.twist;
      expect_bitwise_equal(
          Json({tw.linear.x, tw.linear.y, tw.linear.z, tw.angular.x, tw.angular.y, tw.angular.z}),
          Json({sent.linear[0], sent.linear[1], sent.linear[2], sent.angular[0], sent.angular[1], sent.angular[2]}),
          "odom twist " + body);
      for (double c : o.pose.covariance) EXPECT_EQ(c, 0.0);
      for (double c : o.twist.covariance) EXPECT_EQ(c, 0.0);
    }
  }

  // The same poses on the dualpose topic, with seq 1..N per body (ROS gives none: the service
  // numbers each body's accepted samples).
  ASSERT_EQ(wait_exit(echo, 30s, "echo"), 0) << read_text(scratch_.path("echo.err"));
  const auto dds = by_body(read_json_lines(scratch_.path("echo.out")));
  for (const std::string& body : bodies) {
    ASSERT_EQ(dds.at(body).size(), static_cast<std::size_t>(kCount));
    for (int k = 0; k < kCount; ++k) expect_bitwise_equal(dds.at(body)[k], expected.at(body)[k], body);
  }
  stop_service();
}

// The bytes of every type on the wire, as the node's reader took them: plain CDR little-endian
// (XCDR1), equal to service::ros2::CdrEncoder's bytes for the same message, and decoded by the
// independent serializer into the same values Cyclone decoded.
TEST_F(Ros2Wire, WireBytesAreRos2Cdr) {
  require_serializer();
  if (IsSkipped()) return;
  start();
  const std::vector<Json> samples = twist_stream({"wrist"}, 6, "body");
  send(samples[0]);
  ASSERT_TRUE(node_->subscribe_odometry("wrist", 20s));
  std::this_thread::sleep_for(500ms);
  for (std::size_t i = 1; i < samples.size(); ++i) send(samples[i]);
  const auto tf = tf_messages(samples.size());
  const auto odom = odometry("wrist", samples.size());
  std::this_thread::sleep_for(100ms);
  const auto own = node_->take_own_twists();
  ASSERT_EQ(tf.size(), samples.size());
  ASSERT_GE(odom.size(), samples.size() - 1);
  ASSERT_EQ(own.size(), samples.size());

  std::vector<Json> lines, cyclone;
  std::vector<Bytes> wire;
  service::ros2::CdrEncoder encoder;
  auto add = [&](const char* type, const Bytes& cdr, const Json& decoded, const Bytes& ours) {
    ASSERT_GE(cdr.size(), 4u);
    // Encapsulation CDR_LE (0x0001): XCDR1, little-endian. XCDR2 would be CDR2_LE (0x0007).
    EXPECT_EQ(cdr[0], 0x00);
    EXPECT_EQ(cdr[1], 0x01);
    EXPECT_EQ(cdr.size() % 4, 0u);
    EXPECT_EQ(ours, cdr) << type << ": the encoder's bytes are not the wire's";
    lines.push_back({{"type", type}, {"cdr", hex(cdr)}});
    cyclone.push_back(decoded);
    wire.push_back(cdr);
  };
  for (const auto& m : tf) add("tf2_msgs/msg/TFMessage", m.cdr, to_json(*m.msg), encoded(encoder, *m.msg));
  for (const auto& m : odom) add("nav_msgs/msg/Odometry", m.cdr, to_json(*m.msg), encoded(encoder, *m.msg));
  for (const auto& m : own) add("geometry_msgs/msg/TwistStamped", m.cdr, to_json(*m.msg), encoded(encoder, *m.msg));

  const std::vector<Json> decoded = serializer("decode", lines);
  ASSERT_EQ(decoded.size(), lines.size());
  for (std::size_t i = 0; i < decoded.size(); ++i) {
    const std::string what = lines[i].at("type").get<std::string>() + " #" + std::to_string(i);
    expect_bitwise_equal(decoded[i].at("message"), cyclone[i], what);
    // Read to the end: every byte but the padding the header's options count.
    const std::size_t padding = wire[i][3] & 3u;
    EXPECT_EQ(decoded[i].at("consumed").get<std::size_t>() + padding, wire[i].size()) << what;
  }
  stop_service();
}

// TwistStamped bytes written by the independent serializer, sent raw: the service decodes them
// and the poses equal the offline integration.
TEST_F(Ros2Wire, ForeignCdrIsIntegrated) {
  require_serializer();
  if (IsSkipped()) return;
  const std::vector<Json> samples = twist_stream({"foxglove"}, 50, "body");
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, samples);
  const auto expected = by_body(integrate_offline(input, {"--to", "position_quaternion"}));
  std::vector<Json> lines;
  for (const Json& s : samples)
    lines.push_back({{"type", "geometry_msgs/msg/TwistStamped"}, {"message", ros_twist_json(ros_twist(s))}});
  const std::vector<Json> encoded_lines = serializer("encode", lines);
  ASSERT_EQ(encoded_lines.size(), samples.size());

  start();
  // One ordinary message of the node, looped back to it, gives Cyclone's type object for raw writes.
  const double zero[3] = {0, 0, 0};
  ASSERT_TRUE(node_->send("probe", 1, 0, zero, zero));
  std::this_thread::sleep_for(100ms);
  ASSERT_EQ(node_->take_own_twists().size(), 1u);
  service::ros2::CdrEncoder encoder;
  for (std::size_t i = 0; i < encoded_lines.size(); ++i) {
    const Bytes cdr = unhex(encoded_lines[i].at("cdr").get<std::string>());
    // The same body as Cyclone's encoding of the same message (the serializer pads no tail).
    const RosTwist t = ros_twist(samples[i]);
    TwistStamped msg{};
    msg.header.stamp = {t.sec, t.nanosec};
    msg.header.frame_id = const_cast<char*>(t.body.c_str());
    msg.twist.linear = {t.linear[0], t.linear[1], t.linear[2]};
    msg.twist.angular = {t.angular[0], t.angular[1], t.angular[2]};
    Bytes ours = encoded(encoder, msg);
    ours.resize(ours.size() - (ours[3] & 3u));
    ours[3] = 0;
    EXPECT_EQ(cdr, ours) << "message " << i;
    ASSERT_TRUE(node_->send_cdr(cdr));
  }
  const auto tf = tf_messages(samples.size() + 1);
  auto by = transforms_by_body(tf);
  ASSERT_EQ(by.count("foxglove"), 1u);
  expect_tf_equals(by.at("foxglove"), expected.at("foxglove"), "world");
  stop_service();
}

// What `ros2 topic list -t` and `ros2 topic info -v` are made of: the endpoints discovery
// announces, with ROS 2's topic and type names and its default QoS, plain CDR only.
TEST_F(Ros2Wire, DiscoveryShowsRos2NamesTypesAndQos) {
  start({"--ros2-world-frame", "map"});
  const std::vector<Json> samples = twist_stream({"arm"}, 3, "body");
  send(samples[0]);
  ASSERT_TRUE(node_->subscribe_odometry("arm", 20s));
  std::this_thread::sleep_for(300ms);
  send(samples[1]);
  const auto tf = tf_messages(2);
  ASSERT_EQ(tf.size(), 2u);
  EXPECT_STREQ(tf[0].msg->transforms._buffer[0].header.frame_id, "map");

  auto find = [](const std::vector<ros2_node::Endpoint>& all, const std::string& topic) {
    const auto it = std::find_if(all.begin(), all.end(), [&](const auto& e) { return e.topic == topic; });
    return it == all.end() ? std::optional<ros2_node::Endpoint>{} : std::optional<ros2_node::Endpoint>{*it};
  };
  const std::vector<ros2_node::Endpoint> pubs = node_->publications(), subs = node_->subscriptions();
  const std::vector<dds_data_representation_id_t> xcdr1{DDS_DATA_REPRESENTATION_XCDR1};
  // ROS 2's default QoS: reliable and volatile; plain CDR only.
  auto expect_endpoint = [&](const std::vector<ros2_node::Endpoint>& all, const std::string& topic,
                             const std::string& type) {
    const auto e = find(all, topic);
    ASSERT_TRUE(e) << topic;
    EXPECT_EQ(e->type, type) << topic;
    EXPECT_TRUE(e->reliable) << topic;
    EXPECT_FALSE(e->transient_local) << topic;
    EXPECT_EQ(e->representations, xcdr1) << topic;
  };
  expect_endpoint(pubs, "rt/tf", "tf2_msgs::msg::dds_::TFMessage_");
  expect_endpoint(pubs, "rt/dualpose/arm/odom", "nav_msgs::msg::dds_::Odometry_");
  expect_endpoint(subs, "rt/dualpose/twist", "geometry_msgs::msg::dds_::TwistStamped_");
  // Every ROS-profile endpoint of the service has a ROS 2 name (rt/...) and a ROS 2 type; there
  // is nothing static to put on /tf_static.
  EXPECT_FALSE(find(pubs, "rt/tf_static"));
  for (const auto& e : pubs) {
    if (e.topic.rfind("rt/", 0) == 0) {
      EXPECT_NE(e.type.find("::msg::dds_::"), std::string::npos) << e.topic;
    }
  }
  stop_service();
}

// ros2.max_odom_bodies bounds the odometry writers (a DDS topic each): of three bodies, two get
// rt/dualpose/<body>/odom, the third is logged and still has its transform on /tf.
TEST_F(Ros2Wire, MaxOdomBodiesCapsTheOdometryTopics) {
  const std::string config = scratch_.path("cap.toml");
  std::ofstream(config) << "[ros2]\nmax_odom_bodies = 2\n";
  start({"--config", config});
  const std::vector<std::string> bodies{"arm", "tool", "probe"};
  const std::vector<Json> samples = twist_stream(bodies, 1, "body");
  for (const Json& sample : samples) send(sample);
  const auto by = transforms_by_body(tf_messages(samples.size()));
  EXPECT_EQ(by.size(), bodies.size()) << "every body is on /tf";
  auto odom_topics = [&] {
    std::vector<std::string> out;
    for (const ros2_node::Endpoint& e : node_->publications())
      if (e.topic.size() > 5 && e.topic.compare(e.topic.size() - 5, 5, "/odom") == 0) out.push_back(e.topic);
    std::sort(out.begin(), out.end());
    return out;
  };
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (odom_topics().size() < 2 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(50ms);
  std::this_thread::sleep_for(300ms);  // a third writer, if there were one, would be discovered by now
  EXPECT_EQ(odom_topics(), (std::vector<std::string>{"rt/dualpose/arm/odom", "rt/dualpose/tool/odom"}));
  stop_service();
  EXPECT_NE(read_text(scratch_.path("dualposed.log"))
                .find("ros2: body \"probe\" gets no odometry topic: 2 bodies have one (ros2.max_odom_bodies)"),
            std::string::npos)
      << read_text(scratch_.path("dualposed.log"));
}

// Malformed TwistStamped are refused with a reason and change nothing: the poses of the good
// samples around them still equal the offline integration, numbered without gaps. Body names
// that ROS cannot use get what they can: tf without odometry, or odometry without tf.
TEST_F(Ros2Wire, BadMessagesAreRejectedAndCounted) {
  const std::vector<Json> samples = twist_stream({"arm"}, 5, "body");
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, samples);
  const auto expected = by_body(integrate_offline(input, {"--to", "position_quaternion"}));
  start();
  ChildProcess echo = start_echo("position_quaternion", 5 + 3, "echo");
  const double v[3] = {0.1, 0.2, 0.3};
  send(samples[0]);
  send(samples[1]);
  ASSERT_TRUE(node_->send("", 5, 0, v, v));                            // empty_body
  ASSERT_TRUE(node_->send(std::string(64, 'x').c_str(), 5, 0, v, v));  // body_too_long (name over 63 bytes)
  ASSERT_TRUE(node_->send("arm", 5, 1'000'000'000, v, v));             // malformed (nanosec)
  const RosTwist stale = ros_twist(samples[0]);
  ASSERT_TRUE(node_->send("arm", stale.sec, stale.nanosec, v, v));  // stamp_not_after_last
  for (std::size_t i = 2; i < samples.size(); ++i) send(samples[i]);
  // Names: "arm-1" is a frame but no topic token; "/lead" is neither; "world" is the world frame.
  ASSERT_TRUE(node_->send("arm-1", 1, 0, v, v));
  ASSERT_TRUE(node_->send("/lead", 1, 0, v, v));
  ASSERT_TRUE(node_->send("world", 1, 0, v, v));

  const auto tf = tf_messages(5 + 1);
  const auto by = transforms_by_body(tf);
  expect_tf_equals(by.at("arm"), expected.at("arm"), "world");
  EXPECT_EQ(by.count("arm-1"), 1u);
  EXPECT_EQ(by.count("/lead"), 0u);
  EXPECT_EQ(by.count("world"), 0u);
  ASSERT_EQ(wait_exit(echo, 30s, "echo"), 0) << read_text(scratch_.path("echo.err"));
  const auto dds = by_body(read_json_lines(scratch_.path("echo.out")));
  ASSERT_EQ(dds.at("arm").size(), 5u);
  for (int k = 0; k < 5; ++k) expect_bitwise_equal(dds.at("arm")[k], expected.at("arm")[k], "arm");
  EXPECT_EQ(dds.count("arm-1") + dds.count("/lead") + dds.count("world"),
            3u);  // on dualpose's own topics all are bodies

  const std::string log = scratch_.path("dualposed.log");
  EXPECT_TRUE(wait_for_text(log, "empty_body=1", 5s)) << read_text(log);
  EXPECT_TRUE(wait_for_text(log, "body_too_long=1", 5s)) << read_text(log);
  EXPECT_TRUE(wait_for_text(log, "malformed=1", 5s)) << read_text(log);
  EXPECT_TRUE(wait_for_text(log, "stamp_not_after_last=1", 5s)) << read_text(log);
  EXPECT_TRUE(wait_for_text(log, "body \"arm-1\" gets no odometry topic", 5s)) << read_text(log);
  EXPECT_TRUE(wait_for_text(log, "body \"/lead\" gets no transform on /tf", 5s)) << read_text(log);
  EXPECT_TRUE(wait_for_text(log, "body \"world\" gets no transform on /tf", 5s)) << read_text(log);
  std::this_thread::sleep_for(300ms);
  for (const auto& e : node_->publications()) EXPECT_EQ(e.topic.find("arm-1"), std::string::npos) << e.topic;
  EXPECT_TRUE(node_->subscribe_odometry("world", 5s));  // a body may be called "world": it has odometry
  stop_service();
}

// A body fed space-frame twists on the dualpose topic is on /tf and has odometry too, its twist
// turned into the body frame (R^T w, R^T rho_dot): what a ROS user sees of any body.
TEST_F(Ros2Wire, BodiesFromDualposeTopicsAppearOnRos2) {
  const std::vector<Json> samples = twist_stream({"dds_arm"}, 40, "space");
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, samples);
  // Two senders, two DDS writers: the second one's samples are a new session of the body (README
  // "State and recovery"), which goes on from the body's pose then, integrating nothing across the
  // boundary. So the poses are the first sample's, then those of the rest integrated on their own.
  write_json_lines(scratch_.path("first.jsonl"), {samples[0]});
  write_json_lines(scratch_.path("rest.jsonl"), std::vector<Json>(samples.begin() + 1, samples.end()));
  auto expected = by_body(integrate_offline(scratch_.path("first.jsonl"), {"--to", "position_quaternion"}));
  auto rest = by_body(integrate_offline(scratch_.path("rest.jsonl"), {"--to", "position_quaternion"}));
  for (Json& pose : rest["dds_arm"]) expected["dds_arm"].push_back(std::move(pose));
  ASSERT_EQ(expected["dds_arm"].size(), samples.size());
  start();
  send_file(scratch_.path("first.jsonl"), 1000.0, "send_first");
  ASSERT_TRUE(node_->subscribe_odometry("dds_arm", 20s));
  std::this_thread::sleep_for(500ms);
  send_file(scratch_.path("rest.jsonl"), 1000.0, "send_rest");

  const auto tf = tf_messages(samples.size());
  expect_tf_equals(transforms_by_body(tf).at("dds_arm"), expected.at("dds_arm"), "world");
  const auto odom = odometry("dds_arm", samples.size());
  const std::size_t first = samples.size() - odom.size();
  ASSERT_LE(first, 1u);
  for (std::size_t k = 0; k < odom.size(); ++k) {
    const Odometry& o = *odom[k].msg;
    const Json& s = samples[first + k];
    Eigen::Vector3d w, v0;
    for (int i = 0; i < 3; ++i) {
      w[i] = s.at("twist").at("primal").at(i).get<double>();
      v0[i] = s.at("twist").at("dual").at(i).get<double>();
    }
    const auto& q = o.pose.pose.orientation;
    const Eigen::Matrix3d r = Eigen::Quaterniond(q.w, q.x, q.y, q.z).toRotationMatrix();
    const Eigen::Vector3d rho(o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z);
    const Eigen::Vector3d w_body = r.transpose() * w, v_body = r.transpose() * (v0 + w.cross(rho));
    const auto& tw = o.twist.twist;
    EXPECT_LT((Eigen::Vector3d(tw.angular.x, tw.angular.y, tw.angular.z) - w_body).norm(), 1e-12);
    EXPECT_LT((Eigen::Vector3d(tw.linear.x, tw.linear.y, tw.linear.z) - v_body).norm(), 1e-12);
    expect_bitwise_equal(position_quaternion(o.pose.pose.position, o.pose.pose.orientation),
                         expected.at("dds_arm")[first + k].at("position_quaternion"), "odom");
  }
  stop_service();
}

}  // namespace
}  // namespace dualpose::it
