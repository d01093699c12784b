// Integration tests of sessions, set pose and late data (docs/state-and-recovery.md): the real
// dualposed, `dualpose send`, `dualpose set-pose` and `dualpose echo` processes over real Cyclone
// DDS and LCM, each result compared with `dualpose integrate` over the same lines (the same
// BodyTimeline code).
#include <algorithm>
#include <chrono>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "dds/convert.hpp"
#include "dds/entity.hpp"
#include "dds/pose_subscriber.hpp"
#include "harness.hpp"

namespace dualpose::it {
namespace {

/// The lines of `integrate` that are poses (a rejected sample's line is {"error":..}).
std::vector<Json> poses_only(const std::vector<Json>& lines) {
  std::vector<Json> out;
  for (const Json& l : lines)
    if (!l.contains("error")) out.push_back(l);
  return out;
}

void expect_same_lines(const std::vector<Json>& got, std::size_t from, const std::vector<Json>& want,
                       std::size_t want_from, std::size_t count, const std::string& what) {
  ASSERT_GE(got.size(), from + count) << what;
  ASSERT_GE(want.size(), want_from + count) << what;
  for (std::size_t i = 0; i < count; ++i)
    expect_bitwise_equal(got[from + i], want[want_from + i], what + " line " + std::to_string(from + i));
}

/// `lines` with every seq renumbered from 1 (a restarted publisher: stamps go on, seq starts over).
std::vector<Json> renumbered(std::vector<Json> lines) {
  std::uint64_t seq = 1;
  for (Json& l : lines) l["seq"] = seq++;
  return lines;
}

Json set_pose_line(const std::string& body, std::int64_t stamp_ns, const Json& pose) {
  return Json{{"body", body}, {"stamp_ns", stamp_ns}, {"set_pose", pose}};
}

/// A pose object off the identity (position and a rotation about a tilted axis).
Json some_pose() {
  return Json::parse(R"({"position_quaternion":{"position":[1.5,-0.25,2.0],)"
                     R"("orientation":[0.8775825618903728,0.0,0.479425538604203,0.0]}})");
}

class State : public ProcessTest {
 protected:
  /// `dualpose integrate` over `lines`, whatever its exit status (rejected lines fail it): its pose lines.
  std::vector<Json> integrate(const std::vector<Json>& lines, const std::vector<std::string>& args = {},
                              const std::string& name = "integrate") {
    const std::string input = scratch_.path(name + ".jsonl");
    write_json_lines(input, lines);
    std::vector<std::string> full{"integrate", "--to", "dual_quaternion"};
    full.insert(full.end(), args.begin(), args.end());
    ChildProcess p = start_cli(full, name, input);
    wait_exit(p, 60s, "dualpose integrate");
    return poses_only(read_json_lines(scratch_.path(name + ".out")));
  }

  void send(const std::vector<Json>& lines, const std::string& name, const std::vector<std::string>& extra = {}) {
    const std::string input = scratch_.path(name + ".jsonl");
    write_json_lines(input, lines);
    std::vector<std::string> args{"send", "--wait-readers", "1", "--rate", "2000", "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    ChildProcess p = start_cli(args, name, input);
    EXPECT_EQ(wait_exit(p, 60s, "dualpose send"), 0) << read_text(scratch_.path(name + ".err"));
  }

  void set_pose(const std::string& body, std::int64_t stamp_ns, const Json& pose, const std::string& name,
                const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args{
        "set-pose", "--body", body, "--pose", pose.dump(), "--stamp-ns", std::to_string(stamp_ns)};
    args.insert(args.end(), extra.begin(), extra.end());
    ChildProcess p = start_cli(args, name);
    EXPECT_EQ(wait_exit(p, 30s, "dualpose set-pose"), 0) << read_text(scratch_.path(name + ".err"));
  }

  /// Waits until the echo's output has `n` lines.
  std::vector<Json> wait_lines(const std::string& name, std::size_t n, std::chrono::milliseconds timeout = 20s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::vector<Json> lines;
    while (std::chrono::steady_clock::now() < deadline) {
      lines = read_json_lines(scratch_.path(name + ".out"));
      if (lines.size() >= n) break;
      std::this_thread::sleep_for(20ms);
    }
    return lines;
  }

  /// The newest ServiceStatus2 that satisfies `done`, or the last one seen within 15 s.
  template <class Done>
  std::optional<dualpose_msg_ServiceStatus2> status2(Done&& done) {
    dds::Participant participant(static_cast<dds_domainid_t>(domain_));
    auto reader = dds::make_status2_reader(participant);
    std::optional<dualpose_msg_ServiceStatus2> last;
    const auto deadline = std::chrono::steady_clock::now() + 15s;
    while (std::chrono::steady_clock::now() < deadline) {
      if (const auto s = reader.wait(500ms)) last = s;
      if (last && done(*last)) break;
    }
    return last;
  }
};

// A publisher that restarts (a new `dualpose send`: a new DDS writer, seq from 1, stamps going on)
// starts a new session at its first sample: the body continues from its pose (it was frozen for
// good before: every sample seq_not_increasing). From its third sample on the poses are what
// `integrate` gives over the two runs' lines (there the take-over of an unknown writer: the same
// re-anchor at the first sample).
TEST_F(State, RestartedDdsSenderContinuesFromThePose) {
  const std::vector<Json> a = twist_stream({"r"}, 50, "space", 1);
  const std::vector<Json> b = renumbered(twist_stream({"r"}, 50, "space", 51));
  std::vector<Json> all = a;
  all.insert(all.end(), b.begin(), b.end());
  const std::vector<Json> expected = integrate(all);
  ASSERT_EQ(expected.size(), 98u);  // b's first two lines wait for the take-over there

  ChildProcess service = start_service();
  ChildProcess echo = start_echo("dual_quaternion", 100, "echo");
  send(a, "send1");
  send(b, "send2");
  ASSERT_EQ(wait_exit(echo, 30s, "echo"), 0) << read_text(scratch_.path("dualposed.log"));
  const std::vector<Json> got = read_json_lines(scratch_.path("echo.out"));
  expect_same_lines(got, 0, expected, 0, 50, "first run");
  // The new session's first sample keeps the pose (nothing integrated across the restart).
  EXPECT_EQ(got[50].at("seq"), 1);
  expect_bitwise_equal(got[50].at("dual_quaternion"), expected[49].at("dual_quaternion"), "kept pose");
  EXPECT_EQ(got[51].at("seq"), 2);
  expect_same_lines(got, 52, expected, 50, 48, "second run");
  const auto s = status2([](const auto& m) { return m.session_restarts >= 1 && m.twists_received == 100; });
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->session_restarts, 1u);
  EXPECT_EQ(s->twists_rejected, 0u);
  EXPECT_EQ(service.stop(10s), 0);
}

// The same over LCM: a restarted publisher's seq starts over while stamps move forward; its third
// sample takes over (the first two are counted rejected, then integrated), poses bit for bit as
// `integrate` over the same lines.
TEST_F(State, RestartedLcmSenderContinues) {
  const std::string url = "udpm://239.255.76.67:" + std::to_string(7460 + domain_ % 100) + "?ttl=0";
  const std::vector<Json> a = twist_stream({"l"}, 40, "space", 1);
  const std::vector<Json> b = renumbered(twist_stream({"l"}, 40, "space", 41));
  std::vector<Json> all = a;
  all.insert(all.end(), b.begin(), b.end());
  const std::vector<Json> expected = integrate(all);
  ASSERT_EQ(expected.size(), 78u);

  ChildProcess service = start_service({"--lcm", url});
  ChildProcess echo = start_echo("dual_quaternion", 78, "echo");
  send(a, "send1", {"--transport", "lcm", "--lcm-url", url});
  send(b, "send2", {"--transport", "lcm", "--lcm-url", url});
  ASSERT_EQ(wait_exit(echo, 30s, "echo"), 0) << read_text(scratch_.path("dualposed.log"));
  expect_same_lines(read_json_lines(scratch_.path("echo.out")), 0, expected, 0, 78, "lcm");
  const auto s = status2([](const auto& m) { return m.session_restarts >= 1 && m.twists_received == 80; });
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->session_restarts, 1u);
  EXPECT_EQ(s->clock_resets, 0u);
  EXPECT_EQ(s->twists_rejected, 2u);
  EXPECT_EQ(service.stop(10s), 0);
}

// One sample far in the future (a wrong clock, once) then the stream as before: the body re-anchors
// after three samples (it was frozen for good before: every later sample stamp_not_after_last),
// counts a clock reset and logs it once.
TEST_F(State, FarFutureStampDoesNotFreezeTheBody) {
  std::vector<Json> lines = twist_stream({"f"}, 60, "space", 1);
  Json wild = lines[20];
  wild["stamp_ns"] = wild.at("stamp_ns").get<std::int64_t>() + 3'600'000'000'000;  // an hour ahead
  for (std::size_t i = 20; i < lines.size(); ++i) lines[i]["seq"] = lines[i].at("seq").get<std::uint64_t>() + 1;
  lines.insert(lines.begin() + 20, wild);
  const std::vector<Json> expected = integrate(lines);
  ASSERT_EQ(expected.size(), 61u - 2u);

  ChildProcess service = start_service();
  ChildProcess echo = start_echo("dual_quaternion", expected.size(), "echo");
  send(lines, "send");
  ASSERT_EQ(wait_exit(echo, 30s, "echo"), 0) << read_text(scratch_.path("dualposed.log"));
  expect_same_lines(read_json_lines(scratch_.path("echo.out")), 0, expected, 0, expected.size(), "far future");
  const auto s = status2([](const auto& m) { return m.clock_resets >= 1 && m.twists_received == 61; });
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->clock_resets, 1u);
  EXPECT_EQ(s->twists_rejected, 2u);
  EXPECT_EQ(service.stop(10s), 0);
  EXPECT_TRUE(wait_for_text(scratch_.path("dualposed.log"), "went back (a clock or seq reset)", 1s));
}

// Set pose before the body's first twist, at a stamp after its last one, and inside its history
// (a rewind): every pose published equals `integrate` over the same lines with the same set-pose
// lines, bit for bit; the rewind also equals the set pose arriving on time. The twists go over LCM
// (one writer of unknown identity for both sends, as in `integrate`; two DDS senders would be two
// sessions), the set poses over LCM and DDS.
TEST_F(State, SetPoseStartLaterAndRewind) {
  const std::vector<Json> twists = twist_stream({"p"}, 90, "space", 1);
  const auto stamp = [&](std::size_t i) { return twists[i].at("stamp_ns").get<std::int64_t>(); };
  const Json start = some_pose();
  const Json later = Json::parse(R"({"matrix":[0,-1,0,0.5,1,0,0,0.25,0,0,1,-1,0,0,0,1]})");
  const Json rewind = Json::parse(R"({"dual_quaternion":{"real":[1,0,0,0],"dual":[0,0.5,0.5,0]}})");
  const std::int64_t later_ns = stamp(59) + 400'000, rewind_ns = stamp(79) + 300'000;

  std::vector<Json> lines{set_pose_line("p", 0, start)};
  lines.insert(lines.end(), twists.begin(), twists.begin() + 60);
  lines.push_back(set_pose_line("p", later_ns, later));
  lines.insert(lines.end(), twists.begin() + 60, twists.end());
  std::vector<Json> on_time = lines;
  lines.push_back(set_pose_line("p", rewind_ns, rewind));
  on_time.insert(on_time.begin() + 1 + 60 + 1 + 20, set_pose_line("p", rewind_ns, rewind));
  // 50 ms of history: the rewind 10 ms back is inside it, the body's first sample no longer.
  const std::vector<std::string> history{"--history-s", "0.05"};
  const std::vector<Json> expected = integrate(lines, history);
  ASSERT_EQ(expected.size(), 60u + 1 + 30 + 1);
  const std::vector<Json> in_order = integrate(on_time, history, "on_time");
  expect_bitwise_equal(expected.back(), in_order.back(), "rewind vs on time");

  const std::string url = "udpm://239.255.76.67:" + std::to_string(7460 + domain_ % 100) + "?ttl=0";
  const std::vector<std::string> lcm{"--transport", "lcm", "--lcm-url", url};
  std::vector<std::string> args = history;
  args.insert(args.end(), {"--lcm", url});
  ChildProcess service = start_service(args);
  ChildProcess echo = start_echo("dual_quaternion", expected.size(), "echo");
  ASSERT_TRUE(wait_for_text(scratch_.path("dualposed.log"), "lcm: bridge on", 10s));
  set_pose("p", 0, start, "set1", lcm);
  send(std::vector<Json>(twists.begin(), twists.begin() + 60), "send1", lcm);
  ASSERT_EQ(wait_lines("echo", 60).size(), 60u);
  set_pose("p", later_ns, later, "set2");
  ASSERT_EQ(wait_lines("echo", 61).size(), 61u);
  send(std::vector<Json>(twists.begin() + 60, twists.end()), "send2", lcm);
  ASSERT_EQ(wait_lines("echo", 91).size(), 91u);
  set_pose("p", rewind_ns, rewind, "set3");
  ASSERT_EQ(wait_exit(echo, 30s, "echo"), 0) << read_text(scratch_.path("dualposed.log"));
  expect_same_lines(read_json_lines(scratch_.path("echo.out")), 0, expected, 0, expected.size(), "set pose");

  // Too old (before the retained history) and not a pose: refused, counted, nothing published.
  set_pose("p", stamp(0) - 1'000'000'000, rewind, "set4", lcm);
  std::vector<std::string> bad{"set-pose", "--body", "p", "--pose", R"({"matrix":[[2,0,0,0]]})"};
  ChildProcess p = start_cli(bad, "set5");
  EXPECT_NE(wait_exit(p, 30s, "dualpose set-pose"), 0);
  EXPECT_NE(read_text(scratch_.path("set5.err")).find("--pose"), std::string::npos)
      << read_text(scratch_.path("set5.err"));
  const auto s = status2([](const auto& m) { return m.set_pose_too_old >= 1; });
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->set_pose_applied, 3u);
  EXPECT_EQ(s->set_pose_rewound, 1u);
  EXPECT_EQ(s->set_pose_too_old, 1u);
  EXPECT_EQ(s->set_pose_rejected, 0u);
  EXPECT_EQ(service.stop(10s), 0);
}

// A reorder window: samples that arrive late but inside it are put in stamp order; the final pose
// is bit for bit the in-order integration's (without the window they were rejected).
TEST_F(State, ReorderWindowGivesTheInOrderPoses) {
  const std::vector<Json> in_order = twist_stream({"o"}, 100, "space", 1);
  std::vector<Json> shuffled = in_order;
  for (std::size_t k : {10u, 31u, 52u, 73u}) std::swap(shuffled[k], shuffled[k + 1]);  // one late by 1 ms
  std::rotate(shuffled.begin() + 85, shuffled.begin() + 86, shuffled.begin() + 91);    // sample 86 late by 5 ms
  const std::vector<Json> expected = integrate(in_order);
  const std::vector<std::string> window{"--reorder-window-s", "0.01"};
  const std::vector<Json> offline = integrate(shuffled, window, "shuffled");
  ASSERT_EQ(offline.size(), 100u);
  expect_bitwise_equal(offline.back(), expected.back(), "integrate with the window");

  ChildProcess service = start_service(window);
  ChildProcess echo = start_echo("dual_quaternion", 100, "echo");
  send(shuffled, "send");
  ASSERT_EQ(wait_exit(echo, 30s, "echo"), 0) << read_text(scratch_.path("dualposed.log"));
  const std::vector<Json> got = read_json_lines(scratch_.path("echo.out"));
  expect_same_lines(got, 0, offline, 0, 100, "reordered");
  expect_bitwise_equal(got.back(), expected.back(), "in order");
  const auto s = status2([](const auto& m) { return m.reordered >= 5; });
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->reordered, 5u);
  EXPECT_EQ(s->twists_rejected, 0u);
  EXPECT_EQ(service.stop(10s), 0);
}

}  // namespace
}  // namespace dualpose::it
