// DDS Security beside the features beyond the plain DDS service: each works under the grant of the
// role deploy/security/make-pki.sh gives it and under no narrower one. The state topic (hot standby,
// shards) needs service+state, the ROS 2 profile service+ros2 and a ros2-node on the other side;
// LCM and the Foxglove server are not DDS and need no grant. A grant is enforced: an identity
// without it is refused, at start for dualposed, at the endpoint for anyone else.
#include <algorithm>
#include <chrono>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include "dds/pubsub.hpp"
#include "dds/qos.hpp"
#include "dds/topics.hpp"
#include "recovery_support.hpp"
#include "ros_node.hpp"
#include "ros_poses.hpp"
#include "secure_fixture.hpp"

#include <nlohmann/json.hpp>

namespace dualpose::it {
namespace {

using TFMessage = tf2_msgs_msg_dds__TFMessage_;

class SecureFeatures : public Secure {
 protected:
  /// dualposed as `identity` with `args` stops at start, non-zero, with the log naming the topic
  /// (`topic`, a prefix of its name is enough) that DDS Security refused.
  void expect_refused_at_start(const std::string& identity, const std::vector<std::string>& args,
                               const std::string& topic, const std::string& name) {
    SCOPED_TRACE(name);
    ChildProcess service = service_as(identity, args, name);
    EXPECT_NE(wait_exit(service, 30s, name), 0);
    const std::string log = read_text(scratch_.path(name + ".log"));
    EXPECT_TRUE(std::regex_search(log, std::regex(" " + topic + "[^ ]*: not allowed by DDS Security"))) << log;
  }

  /// `count` samples of each of `bodies` in `input`, and `dualpose integrate --to dual_quaternion`'s
  /// lines over them in the returned file (for expect_every_pose_and_the_last).
  std::string stream_and_integrate(const std::vector<std::string>& bodies, int count, const std::string& input) {
    write_json_lines(input, twist_stream(bodies, count));
    const std::string integrated = scratch_.path("integrate.out");
    write_json_lines(integrated, integrate_offline(input, {"--to", "dual_quaternion"}));
    return integrated;
  }

  std::string log_of(const std::string& name) { return read_text(scratch_.path(name + ".log")); }
};

std::vector<std::string> bodies_named(const std::string& stem, int n) {
  std::vector<std::string> out;
  for (int i = 0; i < n; ++i) out.push_back(stem + std::to_string(i));
  return out;
}

/// The status line of an HTTP GET of `path` on 127.0.0.1:`port` ("" when nothing answers).
std::string http_status_line(int port, const std::string& path) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return "";
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string response;
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0) {
    const std::string request = "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
    if (::send(fd, request.data(), request.size(), 0) == static_cast<ssize_t>(request.size())) {
      char buf[512];
      ssize_t n = 0;
      while (response.find("\r\n") == std::string::npos && (n = ::recv(fd, buf, sizeof buf, 0)) > 0)
        response.append(buf, static_cast<std::size_t>(n));
    }
  }
  ::close(fd);
  return response.substr(0, response.find("\r\n"));
}

// ---- the state topic: hot standby and shards ----------------------------------------------------

// Without the state grant, every way of running a state topic stops at start, naming the topic.
TEST_F(SecureFeatures, StateTopicWithoutTheStateGrantStopsAtStart) {
  const std::string lease = "0.5";
  expect_refused_at_start("service", {"--liveliness-lease", lease}, "dualpose/state", "active");
  expect_refused_at_start("service", {"--standby", "--liveliness-lease", lease}, "dualpose/state", "standby");
  expect_refused_at_start("service", {"--shard", "--liveliness-lease", lease}, "dualpose/state", "shard");
  // The ROS 2 grant is no state grant.
  expect_refused_at_start("service-ros2", {"--liveliness-lease", lease}, "dualpose/state", "ros2-active");
}

// A standby of the state grant syncs from the active instance over the encrypted state topic,
// follows the stream and takes over after a kill -9 mid-stream: every pose a reader gets, the
// active instance's and then the standby's, equals `dualpose integrate`'s for its seq, and each
// body's last is that of its last sample.
TEST_F(SecureFeatures, StandbyTakesOverAfterKillNineUnderTheStateGrant) {
  const std::vector<std::string> bodies{"a", "b"};
  constexpr int kCount = 3000;  // per body; 6 s at 1000 samples/s
  const std::string input = scratch_.path("twists.jsonl");
  const std::string integrated = stream_and_integrate(bodies, kCount, input);

  const dds::Participant participant(domain_);  // the read-only identity
  PosesByWriter poses(participant);
  const std::vector<std::string> common{"--liveliness-lease", "0.3", "--topics", "dual_quaternion"};
  auto with = [&](std::vector<std::string> args) {
    args.insert(args.end(), common.begin(), common.end());
    return args;
  };
  ChildProcess primary = service_as("service-state", with({"--instance", "primary"}), "primary");
  ASSERT_TRUE(wait_for_text(scratch_.path("primary.log"), "running:", 20s)) << log_of("primary");
  ChildProcess send = as("client", [&] {
    return start_cli({"send", "--wait-readers", "1", "--rate", "1000", "--quiet"}, "send", input);
  });
  ASSERT_TRUE(poses.wait_for_seq(bodies.size(), 100, 20s)) << read_text(scratch_.path("send.err"));
  ChildProcess standby = service_as("service-state", with({"--standby", "--instance", "standby"}), "standby");
  ASSERT_TRUE(wait_for_text(scratch_.path("standby.log"), "standby: 2 bodies synced", 20s)) << log_of("standby");
  // The standby integrates the stream itself from here on; let it for a few hundred samples.
  std::uint64_t seq_at_sync = 0;
  for (const auto& p : poses.poses()) seq_at_sync = std::max(seq_at_sync, p.msg.seq);
  ASSERT_TRUE(poses.wait_for_seq(bodies.size(), seq_at_sync + 300, 20s));
  const auto killed = std::chrono::steady_clock::now();
  primary.signal(SIGKILL);
  primary.wait_for(5s);
  ASSERT_FALSE(send.wait_for(0ms).has_value()) << "the stream ended before the kill: nothing to take over";
  ASSERT_TRUE(wait_for_text(scratch_.path("standby.log"), "taking over", 20s)) << log_of("standby");
  ASSERT_EQ(wait_exit(send, 60s, "send"), 0) << read_text(scratch_.path("send.err"));
  EXPECT_TRUE(poses.wait_for_seq(bodies.size(), kCount, 20s)) << log_of("standby");
  EXPECT_EQ(standby.stop(10s), 0) << log_of("standby");

  const std::vector<PosesByWriter::Pose> got = poses.poses();
  // The active instance's poses alone before the kill; the standby's too after it.
  const auto now = std::chrono::steady_clock::now();
  EXPECT_EQ(all_writers(writers_by_body(got, got.front().arrival, killed)).size(), 1u);
  EXPECT_EQ(all_writers(writers_by_body(got, got.front().arrival, now)).size(), 2u);
  expect_every_pose_and_the_last(got, integrated, 1e-12);
}

// Two shards of the state grant agree on their members over the encrypted state topic and split
// the bodies: one publisher a body, every pose that of `dualpose integrate`.
TEST_F(SecureFeatures, ShardsSplitTheBodiesUnderTheStateGrant) {
  const std::vector<std::string> bodies = bodies_named("body", 12);
  constexpr int kCount = 100;
  const std::string input = scratch_.path("twists.jsonl");
  const std::string integrated = stream_and_integrate(bodies, kCount, input);
  write_text(scratch_.path("shard.toml"), "[dds]\ntopics = [\"dual_quaternion\"]\n");

  const dds::Participant participant(domain_);  // the read-only identity
  PosesByWriter poses(participant);
  auto shard = [&](const std::string& name) {
    return service_as(
        "service-state",
        {"--shard", "--liveliness-lease", "0.5", "--instance", name, "--config", scratch_.path("shard.toml")}, name);
  };
  ChildProcess a = shard("shard-a");
  ASSERT_TRUE(wait_for_text(scratch_.path("shard-a.log"), "joined: members [shard-a]", 30s)) << log_of("shard-a");
  ChildProcess b = shard("shard-b");
  ASSERT_TRUE(wait_for_text(scratch_.path("shard-b.log"), "joined: members [shard-a,shard-b]", 30s))
      << log_of("shard-b");
  ASSERT_TRUE(wait_for_text(scratch_.path("shard-a.log"), "members [shard-a,shard-b]", 30s)) << log_of("shard-a");

  ChildProcess send = as("client", [&] {
    return start_cli({"send", "--wait-readers", "2", "--rate", "2000", "--quiet"}, "send", input);
  });
  ASSERT_EQ(wait_exit(send, 60s, "send"), 0) << read_text(scratch_.path("send.err"));
  EXPECT_TRUE(poses.wait_for_seq(bodies.size(), kCount, 30s)) << log_of("shard-a") << log_of("shard-b");
  // Before the stops: a stopping shard hands its bodies to the other, which then publishes them.
  const auto streamed = std::chrono::steady_clock::now();
  EXPECT_EQ(a.stop(15s), 0) << log_of("shard-a");
  EXPECT_EQ(b.stop(15s), 0) << log_of("shard-b");

  const std::vector<PosesByWriter::Pose> got = poses.poses();
  ASSERT_FALSE(got.empty());
  const auto by_body = writers_by_body(got, got.front().arrival, streamed);
  EXPECT_EQ(by_body.size(), bodies.size());
  EXPECT_EQ(all_writers(by_body).size(), 2u) << "both shards publish";
  for (const auto& [body, writers] : by_body) EXPECT_EQ(writers.size(), 1u) << body << ": two publishers";
  expect_every_pose_and_the_last(got, integrated, 1e-12);
}

// Only a service may write or read the state topic: a full client (this process) is refused
// both, so no one but a service can feed a standby states or read every body's state.
TEST_F(SecureFeatures, ClientMayNeitherWriteNorReadTheStateTopic) {
  use_identity("client");
  const dds::Participant participant(domain_);
  const std::string state = dds::TopicNames{}.state();
  try {
    dds::Writer<dualpose_msg_BodyStateRecord> writer(participant, state, dds::state_qos(0.5));
    ADD_FAILURE() << "a client could write " << state;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not allowed by DDS Security"), std::string::npos) << e.what();
  }
  try {
    dds::Reader<dualpose_msg_BodyStateRecord> reader(participant, state, dds::state_qos(0.5));
    ADD_FAILURE() << "a client could read " << state;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not allowed by DDS Security"), std::string::npos) << e.what();
  }
  // The same process may still send twists: the refusals were the grant's, not the setup's.
  dds::Writer<dualpose_msg_Twist> twists(participant, dds::TopicNames{}.twist(),
                                         dds::twist_qos(16, dds::Durability::Volatile));
}

// ---- the ROS 2 profile ---------------------------------------------------------------------------

// Without the ROS 2 grant, or with it for another namespace, dualposed --ros2 stops at start.
TEST_F(SecureFeatures, Ros2ProfileWithoutItsGrantStopsAtStart) {
  expect_refused_at_start("service", {"--ros2"}, "rt/", "plain");
  expect_refused_at_start("service-state", {"--ros2"}, "rt/", "state");
  expect_refused_at_start("service-ros2", {"--ros2", "--ros2-namespace", "elsewhere"}, "rt/elsewhere/", "namespace");
}

// A ROS 2 node of the ros2-node role (this process) feeds dualposed --ros2 of the service+ros2
// role; /tf equals `dualpose integrate` bit for bit, and each body's odometry arrives, one of them
// on a topic with a '/' in the body's name (the grant's rt/<ns>/*/odom covers it).
TEST_F(SecureFeatures, Ros2NodeFeedsAndReadsTheProfileUnderItsGrants) {
  const std::vector<std::string> bodies{"arm", "robot/wrist"};
  constexpr int kCount = 60;
  const std::vector<Json> samples = twist_stream(bodies, kCount, "body");
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, samples);
  const auto expected = by_body(integrate_offline(input, {"--to", "position_quaternion"}));

  use_identity("ros2-node");
  ChildProcess service = service_as("service-ros2", {"--ros2"}, "dualposed");
  // A ROS 2 node does not read its own twists back: its grant has no subscription to them.
  ros2_node::Node node(domain_, "dualpose", ros2_node::Node::OwnTwists::not_read);
  ASSERT_TRUE(node.wait_for_service(20s)) << log_of("dualposed");
  auto send = [&](const Json& sample) {
    const RosTwist t = ros_twist(sample);
    ASSERT_TRUE(node.send(t.body.c_str(), t.sec, t.nanosec, t.linear, t.angular));
  };
  // This node's reader seeing the service's /tf writer (wait_for_service) does not mean that
  // writer has matched the reader yet (DDS Security's handshake makes the gap longer), and a /tf
  // written before then is lost (volatile). A warm-up body, a new stamp each, until one of its
  // transforms is back shows both sides matched; its transforms are left out of what is counted.
  const std::string warm_up = "warm-up";
  auto is_warm_up = [&](const ros2_node::Received<TFMessage>& m) {
    return m.msg->transforms._length > 0 && warm_up == m.msg->transforms._buffer[0].child_frame_id;
  };
  {
    const double still[3]{0.0, 0.0, 0.0}, turning[3]{0.0, 0.0, 0.1};
    bool back = false;
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    for (std::uint32_t k = 1; !back && std::chrono::steady_clock::now() < deadline; ++k) {
      ASSERT_TRUE(node.send(warm_up.c_str(), 1, k * 1'000'000U, still, turning));
      node.wait_for_tf(200ms);
      for (const auto& m : node.take_tf()) back = back || is_warm_up(m);
    }
    ASSERT_TRUE(back) << log_of("dualposed");
  }
  std::vector<ros2_node::Received<TFMessage>> tf;
  auto take_tf_until = [&](std::size_t n) {
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (tf.size() < n && std::chrono::steady_clock::now() < deadline) {
      node.wait_for_tf(100ms);
      for (auto& m : node.take_tf())
        if (!is_warm_up(m)) tf.push_back(std::move(m));
    }
  };
  // Each body's first sample until its pose is back on /tf, so that the body's odometry topic exists.
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    send(samples[i]);
    take_tf_until(i + 1);
    ASSERT_EQ(tf.size(), i + 1) << log_of("dualposed");
  }
  for (const std::string& body : bodies) ASSERT_TRUE(node.subscribe_odometry(body, 20s)) << body;
  for (std::size_t i = bodies.size(); i < samples.size(); ++i) send(samples[i]);
  take_tf_until(samples.size());

  const auto by = transforms_by_body(tf);
  ASSERT_EQ(by.size(), bodies.size());
  for (const std::string& body : bodies) expect_tf_equals(by.at(body), expected.at(body), "world");
  // Odometry: from the match of this node's reader on, so the last pose at least, bit for bit.
  for (const std::string& body : bodies) {
    const std::int64_t last_stamp = expected.at(body).back().at("stamp_ns").get<std::int64_t>();
    std::vector<ros2_node::Received<nav_msgs_msg_dds__Odometry_>> odom;
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while ((odom.empty() || stamp_of(odom.back().msg->header) != last_stamp) &&
           std::chrono::steady_clock::now() < deadline) {
      for (auto& m : node.take_odometry(body)) odom.push_back(std::move(m));
      std::this_thread::sleep_for(10ms);
    }
    ASSERT_FALSE(odom.empty()) << body << ": no odometry";
    const auto& o = *odom.back().msg;
    EXPECT_EQ(stamp_of(o.header), last_stamp) << body;
    expect_bitwise_equal(position_quaternion(o.pose.pose.position, o.pose.pose.orientation),
                         expected.at(body).back().at("position_quaternion"), "odom " + body);
  }
  EXPECT_EQ(service.stop(10s), 0) << log_of("dualposed");
}

// The ros2-node role is the ROS 2 side only: its `dualpose send` on the dualpose twist topic is
// refused, as the full client's ROS 2 node is refused the ROS 2 twist topic.
TEST_F(SecureFeatures, Ros2NodeAndClientStayOnTheirSide) {
  ChildProcess send = cli_as("ros2-node", {"send", "--motion", "screw", "--count", "10"}, "send-ros2-node");
  EXPECT_NE(wait_exit(send, 30s, "send as ros2-node"), 0);
  const std::string err = read_text(scratch_.path("send-ros2-node.err"));
  EXPECT_NE(err.find("dualpose/twist"), std::string::npos) << err;
  EXPECT_NE(err.find("not allowed by DDS Security"), std::string::npos) << err;

  use_identity("client");
  try {
    ros2_node::Node node(domain_, "dualpose", ros2_node::Node::OwnTwists::not_read);
    ADD_FAILURE() << "a client could publish rt/dualpose/twist";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("Not Allowed By Security"), std::string::npos) << e.what();
  }
}

// ---- transports that are not DDS ------------------------------------------------------------------

// LCM and the Foxglove server take no DDS grant: dualposed of the plain service role runs both
// beside its secured DDS side. Twists over LCM come back over LCM and over DDS (to the read-only
// identity) equal to `dualpose integrate`, and the web view is served.
TEST_F(SecureFeatures, LcmAndFoxgloveNeedNoGrant) {
  const std::string url =
      "udpm://239.255.76.67:" + std::to_string(7700 + domain_ - kFirstSecureDomain) + "?ttl=0&recv_buf_size=4194304";
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream({"lcm-body"}, 200));
  const std::vector<Json> expected = integrate_offline(input, {"--to", "screw"});

  ChildProcess service = service_as(
      "service", {"--lcm", url, "--foxglove", "0", "--config", scratch_.path("fast-status.toml")}, "dualposed");
  std::smatch port;
  ASSERT_TRUE(wait_for_text(scratch_.path("dualposed.log"), "running:", 20s)) << log_of("dualposed");
  const std::string log = log_of("dualposed");
  ASSERT_TRUE(std::regex_search(log, port, std::regex(R"(foxglove\.websocket\.v1 on ws://127\.0\.0\.1:(\d+))"))) << log;
  EXPECT_EQ(http_status_line(std::stoi(port[1]), "/").rfind("HTTP/1.1 200", 0), 0u);

  ChildProcess lcm_echo = as("reader", [&] {
    return start_cli(
        {"echo", "--transport", "lcm", "--lcm-url", url, "--topic", "screw", "--count", "200", "--timeout", "60"},
        "echo-lcm");
  });
  ASSERT_TRUE(wait_for_text(scratch_.path("echo-lcm.err"), "matched", 20s)) << "the LCM echo never heard the service";
  ChildProcess dds_echo = as("reader", [&] { return start_echo("screw", 200, "echo-dds"); });
  ChildProcess send = as("client", [&] {
    return start_cli({"send", "--transport", "lcm", "--lcm-url", url, "--wait-readers", "1", "--rate", "1000"},
                     "send-lcm", input);
  });
  ASSERT_EQ(wait_exit(send, 60s, "send over LCM"), 0) << read_text(scratch_.path("send-lcm.err"));
  for (const char* name : {"echo-lcm", "echo-dds"}) {
    SCOPED_TRACE(name);
    ChildProcess& echo = std::string(name) == "echo-lcm" ? lcm_echo : dds_echo;
    ASSERT_EQ(wait_exit(echo, 60s, name), 0) << read_text(scratch_.path(std::string(name) + ".err"));
    const std::vector<Json> got = read_json_lines(scratch_.path(std::string(name) + ".out"));
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t i = 0; i < got.size(); ++i) expect_bitwise_equal(got[i], expected[i], "line " + std::to_string(i));
  }
  EXPECT_EQ(service.stop(10s), 0) << log_of("dualposed");
}

}  // namespace
}  // namespace dualpose::it
