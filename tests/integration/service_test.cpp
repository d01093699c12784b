// Integration tests of the service over DDS: the real dualposed and dualpose processes over real Cyclone DDS.
#include <csignal>
#include <map>
#include <ostream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "dds/convert.hpp"
#include "dds/entity.hpp"
#include "dds/pose_subscriber.hpp"
#include "harness.hpp"

namespace dualpose::it {
namespace {

/// Lines per body, in order.
std::map<std::string, std::vector<Json>> by_body(const std::vector<Json>& lines) {
  std::map<std::string, std::vector<Json>> out;
  for (const Json& line : lines) out[line.at("body").get<std::string>()].push_back(line);
  return out;
}

/// Every line of `received` bitwise equal to the line of `expected` at the same position.
void expect_same_lines(const std::vector<Json>& received, const std::vector<Json>& expected, const std::string& what) {
  ASSERT_EQ(received.size(), expected.size()) << what;
  for (std::size_t i = 0; i < received.size(); ++i)
    expect_bitwise_equal(received[i], expected[i], what + " line " + std::to_string(i));
}

std::vector<std::string> names(const std::string& base, int n) {
  std::vector<std::string> out;
  for (int i = 0; i < n; ++i) out.push_back(base + std::to_string(i));
  return out;
}

TEST(DomainIds, AreDistinctAndValid) {
  std::set<std::uint32_t> seen;
  for (const std::string& name : all_test_names()) {
    const std::uint32_t d = domain_for(name);
    EXPECT_TRUE(seen.insert(d).second) << name << " shares domain " << d;
    EXPECT_LE(d, dualpose::wire::kMaxDomainId) << name;
  }
}

class Service : public ProcessTest {
 protected:
  /// Starts dualposed as `instance`, sends it two bodies of 25 twists and s0's first sample again
  /// (rejected: its stamp is not after the last) and waits until its status has counted them all
  /// (51 received, 2 bodies): that status (nullopt if none came within 10 s).
  std::optional<dualpose_msg_ServiceStatus> run_two_bodies_and_a_repeat(const std::string& instance,
                                                                        std::optional<ChildProcess>& service) {
    const std::string input = scratch_.path("twists.jsonl");
    std::vector<Json> lines = twist_stream({"s0", "s1"}, 25, "space");
    lines.push_back(lines.front());
    write_json_lines(input, lines);
    dds::Participant participant(static_cast<dds_domainid_t>(domain_));
    auto status = dds::make_status_reader(participant);
    service.emplace(start_service({"--instance", instance}));
    send_file(input);
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    std::optional<dualpose_msg_ServiceStatus> last;
    while (std::chrono::steady_clock::now() < deadline && !(last && last->twists_received == 51 && last->bodies == 2))
      if (const auto s = status.wait(500ms)) last = s;
    return last;
  }
  /// `bodies` interleaved sample by sample, `count` samples each, sent at `rate_hz` in all through a
  /// running service and read on `topic`: each body's poses equal its offline integration, bitwise.
  void expect_interleaved_bodies_exact(ChildProcess& service, const std::vector<std::string>& bodies, int count,
                                       double rate_hz, const std::string& topic) {
    const std::string input = scratch_.path("twists.jsonl");
    write_json_lines(input, twist_stream(bodies, count, "space"));
    const auto expected = by_body(integrate_offline(input, {"--to", topic}));
    ChildProcess echo = start_echo(topic, bodies.size() * static_cast<std::uint64_t>(count), "echo");
    send_file(input, rate_hz);
    ASSERT_EQ(wait_exit(echo, 30s, "echo"), 0) << read_text(scratch_.path("echo.err"));
    const auto received = by_body(read_json_lines(scratch_.path("echo.out")));
    ASSERT_EQ(received.size(), bodies.size());
    for (const auto& [body, lines] : expected) expect_same_lines(received.at(body), lines, body);
    EXPECT_EQ(service.stop(10s), 0);
  }
};

// The pose published for every sample equals, to the last bit, what `dualpose integrate` prints
// offline for the same input (the same integrator code), over a long body-frame stream.
TEST_F(Service, PosesEqualOfflineIntegrateBitwise) {
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream({"arm"}, 1000, "body"));
  const std::vector<Json> expected = integrate_offline(input, {"--to", "dual_quaternion"});
  ASSERT_EQ(expected.size(), 1000u);

  ChildProcess service = start_service();
  ChildProcess echo = start_echo("dual_quaternion", 1000, "echo");
  send_file(input);
  ASSERT_EQ(wait_exit(echo, 30s, "echo"), 0) << read_text(scratch_.path("echo.err"));
  expect_same_lines(read_json_lines(scratch_.path("echo.out")), expected, "dual_quaternion");
  EXPECT_EQ(service.stop(10s), 0) << read_text(scratch_.path("dualposed.log"));
}

// Every pose topic, read at the same time by one echo each, bitwise equal to integrate --to NAME.
TEST_F(Service, EveryParameterizationTopic) {
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream({"wrist"}, 100, "space"));
  ChildProcess service = start_service();
  const std::vector<std::string> topics{"dual_quaternion", "dual_tensor", "position_quaternion", "rodrigues", "screw"};
  std::vector<ChildProcess> echoes;
  for (const std::string& topic : topics)
    echoes.push_back(
        start_echo(topic, 100, "echo_" + topic,
                   topic == "rodrigues" ? std::vector<std::string>{"--order", "2"} : std::vector<std::string>{}));
  ChildProcess order1 = start_echo("rodrigues", 100, "echo_rodrigues1", {"--order", "1"});
  send_file(input);
  for (std::size_t i = 0; i < topics.size(); ++i) {
    SCOPED_TRACE(topics[i]);
    ASSERT_EQ(wait_exit(echoes[i], 30s, topics[i]), 0) << read_text(scratch_.path("echo_" + topics[i] + ".err"));
    // --order 2 is both the integrator's Cayley order (the service's default) and the rodrigues order.
    const std::vector<Json> expected = integrate_offline(input, {"--to", topics[i], "--order", "2"});
    expect_same_lines(read_json_lines(scratch_.path("echo_" + topics[i] + ".out")), expected, topics[i]);
  }
  // The other configured Rodrigues order (1) is its own instance of the same body.
  ASSERT_EQ(wait_exit(order1, 30s, "rodrigues order 1"), 0);
  const std::vector<Json> first_order = read_json_lines(scratch_.path("echo_rodrigues1.out"));
  ASSERT_EQ(first_order.size(), 100u);
  for (const Json& line : first_order) EXPECT_EQ(line.at("rodrigues").at("order"), 1);
  EXPECT_EQ(service.stop(10s), 0);
}

// 64 bodies interleaved sample by sample: each body's poses are its own offline integration.
TEST_F(Service, ManyBodiesInterleaved) {
  ChildProcess service = start_service();
  expect_interleaved_bodies_exact(service, names("body", 64), 20, 5000.0, "position_quaternion");
}

// Twists closer together than the coalescing window (20 kHz in all, 50 us apart; the default
// window is 100 us): the poses go out packed by the flusher thread, and still every one of them
// arrives, each body's equal to its offline integration to the last bit.
TEST_F(Service, CoalescedPoseWritesLoseNothing) {
  ChildProcess service = start_service();
  expect_interleaved_bodies_exact(service, names("fast", 8), 1000, 20000.0, "dual_quaternion");
  // The service says how its pose writes went out: some must have been coalesced.
  const std::string log = read_text(scratch_.path("dualposed.log"));
  const auto at = log.find(" coalesced flushes");
  ASSERT_NE(at, std::string::npos) << log;
  const auto start = log.rfind(' ', at - 1) + 1;
  EXPECT_GT(std::stoull(log.substr(start, at - start)), 0u) << log;
}

// Transient-local poses: a subscriber that starts after the stream ended gets every body's latest
// pose at once.
TEST_F(Service, LateSubscriberGetsLatestPoseAtOnce) {
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream({"a", "b", "c"}, 30, "body"));
  const auto expected = by_body(integrate_offline(input, {"--to", "dual_quaternion"}));
  ChildProcess service = start_service();
  ChildProcess early = start_echo("dual_quaternion", 90, "early");  // also makes the service compute the topic
  send_file(input);
  ASSERT_EQ(wait_exit(early, 30s, "early echo"), 0);
  // One late reader per body: a body's latest pose may come twice (the writer's history, and the
  // catch-up dualposed republishes for a new reader), so "the first 3 poses" need not be 3 bodies.
  const auto started = std::chrono::steady_clock::now();
  std::vector<ChildProcess> late;
  for (const std::string body : {"a", "b", "c"})
    late.push_back(start_cli({"echo", "--topic", "dual_quaternion", "--body", body, "--count", "1", "--timeout", "10"},
                             "late_" + body));
  for (const std::string body : {"a", "b", "c"}) {
    ChildProcess& echo = late[static_cast<std::size_t>(body[0] - 'a')];
    ASSERT_EQ(wait_exit(echo, 15s, "late echo"), 0) << read_text(scratch_.path("late_" + body + ".err"));
    const auto lines = read_json_lines(scratch_.path("late_" + body + ".out"));
    ASSERT_EQ(lines.size(), 1u) << body;
    expect_bitwise_equal(lines[0], expected.at(body).back(), body);
  }
  EXPECT_LT(std::chrono::steady_clock::now() - started, 5s);
  EXPECT_EQ(service.stop(10s), 0);
}

// Restart of both clients: an echo is stopped and a new one started, a sender ends and a new one
// continues the stream; the service carries the bodies across, the new echo gets the latest pose
// at once and then the continuation. The new sender is a new DDS writer, so its first sample starts
// a new session (docs/state-and-recovery.md: the pose kept, nothing integrated across the
// restart): from its third sample on the poses are those of `dualpose integrate` over the two
// runs with the second renumbered from seq 1 (there the same re-anchor, by take-over).
TEST_F(Service, ClientRestart) {
  const std::string first = scratch_.path("first.jsonl"), second = scratch_.path("second.jsonl"),
                    restarted = scratch_.path("restarted.jsonl");
  const std::vector<Json> a = twist_stream({"x", "y"}, 50, "space", 1), b = twist_stream({"x", "y"}, 50, "space", 51);
  std::vector<Json> whole = a;
  for (Json line : b) {
    line["seq"] = line.at("seq").get<std::uint64_t>() - 50;
    whole.push_back(line);
  }
  write_json_lines(first, a);
  write_json_lines(second, b);
  write_json_lines(restarted, whole);
  ChildProcess integrate = start_cli({"integrate", "--to", "screw"}, "integrate", restarted);
  wait_exit(integrate, 60s, "dualpose integrate");  // exit 1: the lines the take-over waited for
  std::vector<Json> poses;
  for (const Json& line : read_json_lines(scratch_.path("integrate.out")))
    if (!line.contains("error")) poses.push_back(line);
  const auto expected = by_body(poses);

  ChildProcess service = start_service();
  ChildProcess echo1 = start_echo("screw", 2 * 50, "echo1");
  send_file(first, 2000.0, "send1");
  ASSERT_EQ(wait_exit(echo1, 30s, "echo1"), 0);
  ChildProcess echo2 = start_echo("screw", 2 * 51, "echo2");  // the latest pose of each body, then 50 more each
  send_file(second, 2000.0, "send2");
  ASSERT_EQ(wait_exit(echo2, 30s, "echo2"), 0) << read_text(scratch_.path("echo2.err"));

  const auto got1 = by_body(read_json_lines(scratch_.path("echo1.out")));
  const auto got2 = by_body(read_json_lines(scratch_.path("echo2.out")));
  for (const std::string body : {"x", "y"}) {
    const std::vector<Json>& e = expected.at(body);
    ASSERT_EQ(e.size(), 98u);
    expect_same_lines(got1.at(body), std::vector<Json>(e.begin(), e.begin() + 50), body + " first echo");
    const std::vector<Json>& g = got2.at(body);
    ASSERT_EQ(g.size(), 51u);
    expect_bitwise_equal(g[0], e[49], body + " latest pose");
    expect_bitwise_equal(g[1].at("screw"), e[49].at("screw"), body + " new session keeps the pose");
    for (std::size_t i = 3; i < 51; ++i) {
      expect_bitwise_equal(g[i].at("screw"), e[i + 47].at("screw"), body + " second echo line " + std::to_string(i));
      EXPECT_EQ(g[i].at("seq").get<std::uint64_t>(), e[i + 47].at("seq").get<std::uint64_t>() + 50);
    }
  }
  EXPECT_EQ(service.stop(10s), 0);
}

// The status topic: bodies and counters, rejections counted.
TEST_F(Service, StatusTopic) {
  std::optional<ChildProcess> service;
  const std::optional<dualpose_msg_ServiceStatus> last = run_two_bodies_and_a_repeat("it-status", service);
  ASSERT_TRUE(last.has_value()) << "no status message";
  EXPECT_EQ(dds::key_view(last->instance), "it-status");
  EXPECT_EQ(last->bodies, 2u);
  EXPECT_EQ(last->twists_received, 51u);
  EXPECT_EQ(last->twists_rejected, 1u);
  EXPECT_GT(last->stamp_ns, 0);
  EXPECT_EQ(service->stop(10s), 0);
}

// `dualpose status` prints a running instance's report as one JSON line: its status numbers and
// every counter by name, the two halves of one report (one stamp), for the instance asked for.
TEST_F(Service, StatusCommandPrintsTheStatusAndEveryCounterOfAnInstance) {
  std::optional<ChildProcess> service;
  const std::optional<dualpose_msg_ServiceStatus> last = run_two_bodies_and_a_repeat("it-status-cli", service);
  ASSERT_TRUE(last && last->twists_received == 51u);
  // The topics are transient-local: the first report printed is that one or a later one.
  ChildProcess cli = start_cli({"status", "--instance", "it-status-cli", "--count", "1", "--timeout", "10"}, "status");
  ASSERT_EQ(wait_exit(cli, 20s, "dualpose status"), 0)
      << read_text(scratch_.path("status.err")) << read_text(scratch_.path("dualposed.log"));
  const std::vector<Json> reports = read_json_lines(scratch_.path("status.out"));
  ASSERT_EQ(reports.size(), 1u);
  const Json& r = reports[0];
  EXPECT_GE(r.at("stamp_ns").get<std::int64_t>(), last->stamp_ns);
  EXPECT_EQ(r.at("instance"), "it-status-cli");
  EXPECT_EQ(r.at("status").at("bodies"), 2);
  EXPECT_EQ(r.at("status").at("twists_received"), 51);
  EXPECT_EQ(r.at("status").at("twists_rejected"), 1);
  const Json& counters = r.at("counters");
  EXPECT_EQ(counters.at("twists_received"), 51);
  EXPECT_EQ(counters.at("rejected_stamp_not_after_last"), 1);
  EXPECT_GT(counters.size(), 20u);  // every counter, not a digest
  // Another instance's name: nothing printed, exit 1 once the timeout passes.
  ChildProcess none = start_cli({"status", "--instance", "not-running", "--count", "1", "--timeout", "2"}, "none");
  EXPECT_EQ(wait_exit(none, 20s, "dualpose status"), 1);
  EXPECT_TRUE(read_json_lines(scratch_.path("none.out")).empty());
  EXPECT_EQ(service->stop(10s), 0);
}

// A bad configuration: non-zero exit and exactly one clear line naming the problem.
struct BadConfig {
  const char* name;
  const char* toml;
  const char* mentions;
};
void PrintTo(const BadConfig& c, std::ostream* os) { *os << c.name; }
class ConfigErrors : public ProcessTest, public ::testing::WithParamInterface<BadConfig> {};

TEST_P(ConfigErrors, ExitNonZeroWithOneLine) {
  const std::string path = scratch_.path("bad.toml");
  write_text(path, GetParam().toml);
  ChildProcess service = start_service({"--config", path});
  const int status = wait_exit(service, 10s, "dualposed");
  EXPECT_NE(status, 0);
  std::string log = read_text(scratch_.path("dualposed.log"));
  while (!log.empty() && log.back() == '\n') log.pop_back();
  EXPECT_EQ(log.find('\n'), std::string::npos) << "more than one line:\n" << log;
  EXPECT_NE(log.find(GetParam().mentions), std::string::npos) << log;
}

INSTANTIATE_TEST_SUITE_P(
    Service, ConfigErrors,
    ::testing::Values(BadConfig{"UnknownKey", "[integrator]\nmethd = \"cayley-rk4\"\n", "methd"},
                      BadConfig{"UnknownSection", "[integrater]\nmethod = \"cayley-rk4\"\n", "integrater"},
                      BadConfig{"BadEnum", "[integrator]\nmethod = \"euler\"\n", "integrator.method"},
                      BadConfig{"WrongType", "[integrator]\norder = \"two\"\n", "order"},
                      BadConfig{"OutOfRange", "[integrator]\norder = 99\n", "order"},
                      BadConfig{"NotToml", "[dds\nprefix = 1\n", "bad.toml"}),
    [](const ::testing::TestParamInfo<BadConfig>& p) { return p.param.name; });

// SIGINT and SIGTERM: the service writes its last poses and exits 0.
class Shutdown : public ProcessTest, public ::testing::WithParamInterface<int> {};

TEST_P(Shutdown, CleanExitZero) {
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream({"q"}, 20, "space"));
  ChildProcess service = start_service();
  ChildProcess echo = start_echo("dual_quaternion", 20, "echo");
  send_file(input);
  EXPECT_EQ(wait_exit(echo, 30s, "echo"), 0);
  service.signal(GetParam());
  EXPECT_EQ(wait_exit(service, 10s, "dualposed"), 0) << read_text(scratch_.path("dualposed.log"));
}

INSTANTIATE_TEST_SUITE_P(Service, Shutdown, ::testing::Values(SIGINT, SIGTERM),
                         [](const ::testing::TestParamInfo<int>& p) {
                           return p.param == SIGINT ? "SIGINT" : "SIGTERM";
                         });

// The demo runs the service, a coning source and the live view, and stops cleanly by itself.
TEST_F(Service, DemoRunsAndStops) {
  ChildProcess demo = start_cli({"demo", "--duration", "3", "--log", scratch_.path("demo-dualposed.log")}, "demo");
  EXPECT_EQ(wait_exit(demo, 30s, "demo"), 0) << read_text(scratch_.path("demo.err"));
  EXPECT_NE(read_text(scratch_.path("demo.out")).find("coning-0"), std::string::npos)
      << read_text(scratch_.path("demo.out"));
}

}  // namespace
}  // namespace dualpose::it
