// The LCM bridge as processes (docs/lcm.md): build/bin/dualposed --lcm, the dualpose CLI over LCM, and
// the real LCM tools (lcm-logger records, lcm-logplayer replays); logs are decoded with liblcm's
// lcm_eventlog_* API and every pose is compared bit for bit with `dualpose integrate` offline.
// Inside tools/netns.sh only (the fixture skips otherwise); each test has its own LCM port and DDS
// domain (kTests below) so that parallel ctest jobs do not meet.
#include <gtest/gtest.h>

#include <lcm/eventlog.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <functional>
#include <map>
#include <thread>

#include "cli/lcm_transport.hpp"
#include "harness.hpp"
#include "json/twist_json.hpp"
#include "lcm/convert.hpp"
#include "lcm/subscriber.hpp"
#include "lcm/twist_publisher.hpp"

namespace dualpose::it {
namespace {

namespace dl = dualpose::lcm;

/// Every test of this file, in order: test i gets LCM port 7320+i and DDS domain 220+i (above
/// tests/integration's 20..219 and below any Cyclone port; tests/lcm/bridge uses 7281..7319).
constexpr std::array<const char*, 7> kTests{"LoggedPosesMatchOfflineIntegration",
                                            "ReplayedTwistLogGivesTheSamePoses",
                                            "DdsBodyOnLcmAndLcmBodyOnDds",
                                            "CorruptAndForeignTwistsAreRejectedAndCounted",
                                            "EchoOverLcmPrintsWhatIntegratePrints",
                                            "ABadLcmUrlIsAConfigurationError",
                                            "StatusMirrorsTheDdsStatus"};

/// Not a contract channel: only the logger-readiness probe uses it.
constexpr const char* kProbeChannel = "DUALPOSE_TEST_PROBE";

const std::vector<std::string> kTopics{"dual_quaternion", "dual_tensor", "position_quaternion", "rodrigues", "screw"};

/// One logged event.
struct Event {
  std::string channel;
  std::vector<std::uint8_t> data;
};

std::vector<Event> read_log(const std::string& path) {
  std::vector<Event> out;
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
  if (!log) {
    ADD_FAILURE() << "cannot open the LCM log " << path;
    return out;
  }
  while (lcm_eventlog_event_t* e = lcm_eventlog_read_next_event(log)) {
    const auto* d = static_cast<const std::uint8_t*>(e->data);
    out.push_back({std::string(e->channel, static_cast<std::size_t>(e->channellen)), {d, d + e->datalen}});
    lcm_eventlog_free_event(e);
  }
  lcm_eventlog_destroy(log);
  return out;
}

/// The JSON lines `dualpose echo --topic T` would print for the logged messages of T's channel
/// (decoded with the checked decoder; a refused message fails the test).
template <class Msg>
std::vector<Json> lines_of(const std::vector<Event>& events, const std::string& topic, int order = 0) {
  std::vector<Json> out;
  Msg m;
  for (const Event& e : events) {
    if (e.channel != dl::default_channel<Msg>()) continue;
    const dl::WireError err = dl::decode(std::span<const std::uint8_t>(e.data), m);
    EXPECT_EQ(err, dl::WireError::kNone) << e.channel << ": " << dl::to_string(err);
    if (err != dl::WireError::kNone) continue;
    const cli::ReceivedPose p = cli::received(m);
    if (order != 0 && p.order != order) continue;
    Json line{{"body", p.body}, {"stamp_ns", p.stamp_ns}, {"seq", p.seq}};
    line[topic] = p.value;
    out.push_back(std::move(line));
  }
  return out;
}

std::vector<Json> lines_for(const std::vector<Event>& events, const std::string& topic) {
  if (topic == "dual_quaternion") return lines_of<dual_quaternion_pose_t>(events, topic);
  if (topic == "dual_tensor") return lines_of<dual_tensor_pose_t>(events, topic);
  if (topic == "position_quaternion") return lines_of<position_quaternion_pose_t>(events, topic);
  if (topic == "rodrigues") return lines_of<rodrigues_pose_t>(events, topic, 2);
  return lines_of<screw_pose_t>(events, topic);
}

class LcmProcessTest : public ProcessTest {
 protected:
  void SetUp() override {
    ProcessTest::SetUp();
    if (IsSkipped()) return;
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    const auto it = std::find(kTests.begin(), kTests.end(), name);
    ASSERT_NE(it, kTests.end()) << name << " is missing from kTests (its port and domain)";
    const int index = static_cast<int>(it - kTests.begin());
    domain_ = 220 + static_cast<std::uint32_t>(index);
    // recv_buf_size: the default kernel buffer drops bursts (BENCHMARKS.md, LCM bridge).
    url_ = "udpm://239.255.76.67:" + std::to_string(7320 + index) + "?ttl=0&recv_buf_size=4194304";
    lcm_ = std::make_unique<dl::Lcm>(url_);
    status_.emplace(*lcm_, [this](const service_status_t& m, std::int64_t) {
      last_status_ = m;
      ++statuses_;
    });
  }

  /// dualposed --lcm URL (fast status), returned once its first LCM status was heard.
  ChildProcess start_lcm_service(std::vector<std::string> args = {}, const std::string& name = "dualposed") {
    write_text(scratch_.path(name + ".toml"), "[service]\nstatus_period_s = 0.2\n");
    args.insert(args.begin(), {"--config", scratch_.path(name + ".toml"), "--lcm", url_});
    ChildProcess p = start_service(args, name);
    const int before = statuses_;
    EXPECT_TRUE(dispatch_until([&] { return statuses_ > before; }, 20s)) << read_text(scratch_.path(name + ".log"));
    return p;
  }
  /// lcm-logger of every channel into `file`, returned once it records: probes on a channel of
  /// its own until the log file grows (a fixed sleep is not enough on a loaded machine).
  ChildProcess start_logger(const std::string& file, const std::string& name = "logger") {
    ChildProcess::Options o = child_env_;
    o.stdout_path = scratch_.path(name + ".out");
    o.stderr_path = scratch_.path(name + ".err");
    ChildProcess p({LCM_LOGGER_PATH, "-q", "-f", "--flush-interval=10", "--lcm-url=" + url_, file}, o);
    const std::vector<std::uint8_t> probe{0};
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    std::error_code ec;
    while (std::filesystem::file_size(file, ec) == 0 || ec) {
      if (std::chrono::steady_clock::now() > deadline) {
        ADD_FAILURE() << "lcm-logger never recorded: " << read_text(o.stderr_path);
        break;
      }
      lcm_->publish(kProbeChannel, probe);
      std::this_thread::sleep_for(50ms);
    }
    return p;
  }
  /// Stops a process with SIGINT and expects exit status 0.
  void stop(ChildProcess& p, const std::string& what) {
    p.signal(SIGINT);
    EXPECT_EQ(wait_exit(p, 20s, what), 0) << what;
  }
  /// Dispatches this process's LCM (status) until `done`.
  template <class Pred>
  bool dispatch_until(Pred done, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!done()) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      lcm_->handle(20ms);
    }
    return true;
  }
  bool wait_received(std::uint64_t n) {
    return dispatch_until(
        [&] { return statuses_ > 0 && static_cast<std::uint64_t>(last_status_.twists_received) >= n; }, 30s);
  }
  /// `dualpose send --transport lcm` over a file (waits for a service's status unless `wait` is false).
  /// 250 twists/s: lcm-logger dispatches through liblcm's default per-subscription queue (30
  /// messages), which a loaded machine overflows at 6 poses per twist and 1 kHz (these tests also
  /// run serially, tests/lcm/CMakeLists.txt).
  void send_lcm(const std::string& input, bool wait = true, const std::string& name = "send_lcm") {
    ChildProcess send = start_cli({"send", "--transport", "lcm", "--lcm-url", url_, "--wait-readers", wait ? "1" : "0",
                                   "--rate", "250", "--quiet"},
                                  name, input);
    EXPECT_EQ(wait_exit(send, 60s, "dualpose send --transport lcm"), 0) << read_text(scratch_.path(name + ".err"));
  }
  /// Every parameterization in `events` against the offline integration of `input`.
  void expect_offline_poses(const std::vector<Event>& events, const std::string& input, std::size_t n) {
    for (const std::string& topic : kTopics) {
      const std::vector<Json> expected = integrate_offline(input, {"--to", topic, "--order", "2"});
      const std::vector<Json> got = lines_for(events, topic);
      ASSERT_EQ(expected.size(), n) << topic;
      ASSERT_EQ(got.size(), n) << topic << ": poses logged";
      for (std::size_t i = 0; i < n; ++i)
        expect_bitwise_equal(got[i], expected[i], topic + "[" + std::to_string(i) + "]");
    }
  }

  std::string url_;
  std::unique_ptr<dl::Lcm> lcm_;
  std::optional<dl::Subscriber<service_status_t>> status_;
  service_status_t last_status_{};
  int statuses_ = 0;
};

TEST_F(LcmProcessTest, LoggedPosesMatchOfflineIntegration) {
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream({"arm", "leg"}, 150, "space"));
  ChildProcess service = start_lcm_service();
  ChildProcess logger = start_logger(scratch_.path("poses.lcmlog"));
  send_lcm(input);
  ASSERT_TRUE(wait_received(300));
  stop(service, "dualposed");  // the bridge sends what is left before exiting
  std::this_thread::sleep_for(300ms);
  stop(logger, "lcm-logger");
  const std::vector<Event> events = read_log(scratch_.path("poses.lcmlog"));
  expect_offline_poses(events, input, 300);
  // Order 1 too (the default orders are 1 and 2), one message each.
  EXPECT_EQ(lines_of<rodrigues_pose_t>(events, "rodrigues", 1).size(), 300u);
}

TEST_F(LcmProcessTest, ReplayedTwistLogGivesTheSamePoses) {
  const std::string input = scratch_.path("twists.jsonl");
  const std::vector<Json> stream = twist_stream({"arm"}, 200, "body");
  write_json_lines(input, stream);
  // Record the twist stream alone (no service is running).
  ChildProcess twist_logger = start_logger(scratch_.path("twists.lcmlog"), "twist_logger");
  send_lcm(input, false);
  std::this_thread::sleep_for(300ms);
  stop(twist_logger, "lcm-logger (twists)");
  const std::vector<Event> twists = read_log(scratch_.path("twists.lcmlog"));
  std::vector<Json> logged;
  for (const Event& e : twists) {
    twist_t m;
    if (e.channel != "DUALPOSE_TWIST") continue;
    ASSERT_EQ(dl::decode(std::span<const std::uint8_t>(e.data), m), dl::WireError::kNone);
    logged.push_back(json::twist_sample_to_json(m.body, dl::to_core(m)));
  }
  ASSERT_EQ(logged.size(), stream.size());
  for (std::size_t i = 0; i < logged.size(); ++i)
    expect_bitwise_equal(logged[i], stream[i], "twist " + std::to_string(i));

  // Replay it into a fresh service, recording the poses.
  ChildProcess service = start_lcm_service();
  ChildProcess logger = start_logger(scratch_.path("poses.lcmlog"));
  ChildProcess player({LCM_LOGPLAYER_PATH, "--lcm-url=" + url_, scratch_.path("twists.lcmlog")}, [&] {
    ChildProcess::Options o = child_env_;
    o.stdout_path = scratch_.path("player.out");
    o.stderr_path = scratch_.path("player.err");
    return o;
  }());
  EXPECT_EQ(wait_exit(player, 60s, "lcm-logplayer"), 0) << read_text(scratch_.path("player.err"));
  ASSERT_TRUE(wait_received(200));
  stop(service, "dualposed");
  std::this_thread::sleep_for(300ms);
  stop(logger, "lcm-logger");
  expect_offline_poses(read_log(scratch_.path("poses.lcmlog")), input, 200);
}

TEST_F(LcmProcessTest, DdsBodyOnLcmAndLcmBodyOnDds) {
  const std::string dds_in = scratch_.path("dds.jsonl"), lcm_in = scratch_.path("lcm.jsonl");
  write_json_lines(dds_in, twist_stream({"via-dds"}, 50));
  write_json_lines(lcm_in, twist_stream({"via-lcm"}, 50));
  // One parameterization, at 250 twists/s: the LCM traffic lcm-logger must keep up with (send_lcm).
  ChildProcess service = start_lcm_service({"--topics", "dual_quaternion"});
  ChildProcess logger = start_logger(scratch_.path("poses.lcmlog"));
  ChildProcess echo = start_echo("dual_quaternion", 50, "echo_dds", {"--body", "via-lcm"});
  send_file(dds_in, 250.0, "send_dds");
  send_lcm(lcm_in);
  ASSERT_EQ(wait_exit(echo, 30s, "dualpose echo (DDS)"), 0) << read_text(scratch_.path("echo_dds.err"));
  ASSERT_TRUE(wait_received(100));
  stop(service, "dualposed");
  std::this_thread::sleep_for(300ms);
  stop(logger, "lcm-logger");

  // The LCM-fed body on DDS, as integrated offline.
  const std::vector<Json> lcm_expected = integrate_offline(lcm_in, {"--to", "dual_quaternion"});
  const std::vector<Json> on_dds = read_json_lines(scratch_.path("echo_dds.out"));
  ASSERT_EQ(on_dds.size(), lcm_expected.size());
  for (std::size_t i = 0; i < on_dds.size(); ++i) expect_bitwise_equal(on_dds[i], lcm_expected[i], "via-lcm on DDS");
  // The DDS-fed body on LCM.
  const std::vector<Json> dds_expected = integrate_offline(dds_in, {"--to", "dual_quaternion"});
  std::vector<Json> on_lcm;
  for (Json& line : lines_of<dual_quaternion_pose_t>(read_log(scratch_.path("poses.lcmlog")), "dual_quaternion"))
    if (line.at("body") == "via-dds") on_lcm.push_back(std::move(line));
  ASSERT_EQ(on_lcm.size(), dds_expected.size());
  for (std::size_t i = 0; i < on_lcm.size(); ++i) expect_bitwise_equal(on_lcm[i], dds_expected[i], "via-dds on LCM");
}

TEST_F(LcmProcessTest, CorruptAndForeignTwistsAreRejectedAndCounted) {
  ChildProcess service = start_lcm_service();
  const char* channel = "DUALPOSE_TWIST";
  dl::EncodeBuffer buf;
  dual_quaternion_pose_t foreign{};
  foreign.body = "arm";
  const std::size_t fn = dl::encode(foreign, buf);
  ASSERT_TRUE(lcm_->publish(channel, std::span(buf.data(), fn)));  // wrong fingerprint
  twist_t t;
  TwistSample s;
  s.stamp_ns = 1'000'000'000;
  s.seq = 1;
  dl::to_wire("arm", s, t);
  const std::size_t tn = dl::encode(t, buf);
  ASSERT_TRUE(lcm_->publish(channel, std::span(buf.data(), tn - 1)));  // truncated
  std::vector<std::uint8_t> flipped(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(tn));
  flipped[3] ^= 0x40;  // a corrupted fingerprint byte
  ASSERT_TRUE(lcm_->publish(channel, flipped));
  std::vector<std::uint8_t> long_name(buf.begin(), buf.begin() + 8);  // length prefix far beyond the bytes
  for (std::uint8_t b : {0x7f, 0xff, 0xff, 0xff}) long_name.push_back(b);
  ASSERT_TRUE(lcm_->publish(channel, long_name));
  // Then valid twists: the service is still there and integrates them.
  dl::TwistPublisher pub(*lcm_);
  for (std::uint64_t i = 1; i <= 3; ++i) {
    s.stamp_ns = 1'000'000'000 + static_cast<std::int64_t>(i) * 1'000'000, s.seq = i;
    ASSERT_EQ(pub.publish("arm", s), dl::WireError::kNone);
  }
  ASSERT_TRUE(wait_received(7)) << read_text(scratch_.path("dualposed.log"));
  ASSERT_TRUE(dispatch_until([&] { return last_status_.twists_rejected >= 4 && last_status_.bodies == 1; }, 5s));
  EXPECT_EQ(last_status_.twists_received, 7);
  EXPECT_EQ(last_status_.twists_rejected, 4);
  EXPECT_EQ(last_status_.bodies, 1);
  EXPECT_FALSE(service.wait_for(0ms).has_value()) << "dualposed exited";
  stop(service, "dualposed");
  const std::string log = read_text(scratch_.path("dualposed.log"));
  EXPECT_NE(log.find("fingerprint=2"), std::string::npos) << log;
  EXPECT_NE(log.find("truncated=1"), std::string::npos) << log;
  EXPECT_NE(log.find("name_too_long=1"), std::string::npos) << log;
}

TEST_F(LcmProcessTest, EchoOverLcmPrintsWhatIntegratePrints) {
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream({"arm"}, 80));
  ChildProcess service = start_lcm_service();
  ChildProcess echo = start_cli(
      {"echo", "--transport", "lcm", "--lcm-url", url_, "--topic", "screw", "--count", "80", "--timeout", "60"},
      "echo_lcm");
  ASSERT_TRUE(wait_for_text(scratch_.path("echo_lcm.err"), "matched", 20s)) << "echo never heard the service";
  send_lcm(input);
  ASSERT_EQ(wait_exit(echo, 30s, "dualpose echo --transport lcm"), 0) << read_text(scratch_.path("echo_lcm.err"));
  stop(service, "dualposed");
  const std::vector<Json> expected = integrate_offline(input, {"--to", "screw"});
  const std::vector<Json> got = read_json_lines(scratch_.path("echo_lcm.out"));
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) expect_bitwise_equal(got[i], expected[i], "screw");
}

TEST_F(LcmProcessTest, ABadLcmUrlIsAConfigurationError) {
  ChildProcess service = start_service({"--lcm", "nonsense://nowhere"});
  const int status = wait_exit(service, 20s, "dualposed with a bad URL");
  EXPECT_NE(status, 0);
  const std::string log = read_text(scratch_.path("dualposed.log"));
  EXPECT_NE(log.find("nonsense://nowhere"), std::string::npos) << log;
}

TEST_F(LcmProcessTest, StatusMirrorsTheDdsStatus) {
  ChildProcess service = start_lcm_service({"--instance", "lcm-status-test"});
  ASSERT_TRUE(dispatch_until([&] { return statuses_ >= 2; }, 10s));
  EXPECT_EQ(last_status_.instance, "lcm-status-test");
  EXPECT_EQ(last_status_.twists_received, 0);
  EXPECT_TRUE(std::isnan(last_status_.latency_p50_us));
  stop(service, "dualposed");
}

}  // namespace
}  // namespace dualpose::it
