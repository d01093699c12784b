// Restart without loss and hot standby (docs/state-and-recovery.md): the
// real dualposed and dualpose processes over real Cyclone DDS, inside tools/netns.sh. The poses a
// contract subscriber gets are checked against `dualpose integrate` over the very samples sent
// (recorded off the wire by this process), and never at the identity once a body has moved.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <optional>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "dds/twist_publisher.hpp"
#include "json/twist_json.hpp"
#include "recovery_support.hpp"
#include "service_counters.hpp"
#include "state/checkpoint.hpp"

#include <dualpose/state_codec.hpp>

namespace dualpose::it {
namespace {

namespace svc = dualpose::service;

/// Domains 160 and up: apart from tests/integration's (20 and up), ROS 2's (180), security's (190).

class Recovery : public ProcessTest {
 protected:
  void SetUp() override {
    ProcessTest::SetUp();
    domain_ = domain_ - kFirstDomain + kFirstRecoveryDomain;
  }
  /// Runs `dualpose integrate --to dual_quaternion` over the recorded samples; the last pose of
  /// each body.
  std::map<std::string, Json> integrate_recorded(TwistRecorder& recorder) {
    std::size_t n = 0;
    const std::string out = it::integrate_recorded(recorder, scratch_, child_env_, n);
    EXPECT_GT(n, 0u);
    return last_pose_per_body(out);
  }
  std::string log_of(const std::string& name) { return read_text(scratch_.path(name + ".log")); }
  void kill_nine_and_restart(int bodies, int rate, std::uint64_t& replayed);
  /// A configuration file whose status (and counters) comes every 0.2 s: its path.
  std::string fast_status() {
    const std::string path = scratch_.path("fast-status.toml");
    write_text(path, "[service]\nstatus_period_s = 0.2\n");
    return path;
  }
  static std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more) {
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }
};

// kill -9 at a random instant of a 10 s run of `dualpose send --bodies N --rate R` (its defaults:
// transient-local, depth 1000), restart within 1 s with the same checkpoint: every body's final
// state equals `dualpose integrate` over every sample sent, to 1e-12; no pose at the identity; no
// sample rejected. `replayed` is the number of samples the restarted service skipped as integrated
// already (its writer's history replayed to the new reader).
void Recovery::kill_nine_and_restart(int bodies, int rate, std::uint64_t& replayed) {
  const dds::Participant participant(domain_);
  TwistRecorder recorder(participant);
  PoseWatcher watcher(participant);
  CountersWatcher counters(participant);
  const std::string checkpoint = scratch_.path("state.dpck");
  const std::vector<std::string> args{"--checkpoint",    checkpoint, "--topics",
                                      "dual_quaternion", "--config", fast_status()};
  ChildProcess service = start_service(with(args, {"--instance", "first"}), "dualposed-1");
  ASSERT_TRUE(wait_for_text(scratch_.path("dualposed-1.log"), "running:", 20s));
  // dualposed's two twist readers (transient-local and volatile) and the recorder.
  ChildProcess send = start_cli({"send", "--motion", "screw", "--bodies", std::to_string(bodies), "--rate",
                                 std::to_string(rate), "--duration", "10", "--wait-readers", "3", "--quiet"},
                                "send");
  std::mt19937 rng(std::random_device{}());
  // The instant is within the stream: timed from its first sample (send's 10 s), and send must
  // still be running at the kill (on a loaded machine the stream starts late).
  const auto kill_at = std::chrono::milliseconds(std::uniform_int_distribution<int>(1500, 8500)(rng));
  const auto down_for = std::chrono::milliseconds(std::uniform_int_distribution<int>(100, 900)(rng));
  const auto waiting = std::chrono::steady_clock::now();
  while (recorder.count() == 0) {
    ASSERT_LT(std::chrono::steady_clock::now() - waiting, 30s) << "no sample from send";
    std::this_thread::sleep_for(2ms);
  }
  std::this_thread::sleep_for(kill_at);
  ASSERT_TRUE(send.running()) << "the stream ended before the kill";
  service.signal(SIGKILL);
  service.wait_for(5s);
  std::this_thread::sleep_for(down_for);
  ChildProcess restarted = start_service(with(args, {"--instance", "restarted"}), "dualposed-2");
  ASSERT_EQ(wait_exit(send, 60s, "send"), 0) << read_text(scratch_.path("send.err"));
  watcher.wait_quiet(1500ms, 30s);
  // Its counters once every sample is in (the first report after the stream went quiet).
  const Counters c = counters.wait(
      "restarted", [](const Counters&) { return true; }, 10s, std::chrono::system_clock::now());
  EXPECT_EQ(restarted.stop(10s), 0);
  const std::string log = log_of("dualposed-2");
  EXPECT_NE(log.find(std::to_string(bodies) + " bodies restored"), std::string::npos) << log;
  std::cout << "kill at " << kill_at.count() << " ms of the stream, down " << down_for.count() << " ms\n";

  const std::map<std::string, Json> expected = integrate_recorded(recorder);
  ASSERT_EQ(expected.size(), static_cast<std::size_t>(bodies));
  // The service's final state (its checkpoint at shutdown, bit for bit what it last published).
  expect_checkpointed_poses(checkpoint, expected, 1e-12);
  const auto watched = watcher.bodies();
  EXPECT_EQ(watched.size(), static_cast<std::size_t>(bodies));
  for (const auto& [body, b] : watched) EXPECT_EQ(b.identity, 0u) << body << " published at the identity";
  // No sample was rejected: the replayed ones were recognised as integrated already.
  EXPECT_EQ(counter(c, "twists_rejected"), 0u) << log;
  ASSERT_TRUE(counter(c, "replayed_skipped").has_value());
  replayed = *counter(c, "replayed_skipped");
  ::testing::Test::RecordProperty("kill_at_ms", static_cast<int>(kill_at.count()));
  ::testing::Test::RecordProperty("down_ms", static_cast<int>(down_for.count()));
}

// Item 4's test: 100 bodies at 1 kHz. Whether the writer's history overlaps the checkpoint depends
// on the machine: `send` at full load may block on the killed reader's missing acks (reliable), so
// that nothing was sent in the outage and nothing needs replaying.
TEST_F(Recovery, KillNineAndRestartLosesNoSample) {
  std::uint64_t replayed = 0;
  kill_nine_and_restart(100, 1000, replayed);
  std::cout << replayed << " replayed samples skipped\n";
}

// The replay itself: at 2 bodies and 100 Hz `send` never blocks, its history (1000 samples, 5 s)
// spans the checkpoint, and the restarted service must skip the samples it had integrated.
TEST_F(Recovery, ReplayedHistoryIsSkippedNotRejected) {
  std::uint64_t replayed = 0;
  kill_nine_and_restart(2, 100, replayed);
  EXPECT_GT(replayed, 0u) << "the writer's history was not replayed";
}

// A volatile publisher still works: nothing to replay, the outage's samples are lost (the body
// re-anchors after the gap as after any gap), and nothing is published at the identity.
TEST_F(Recovery, VolatilePublisherStillWorksAcrossARestart) {
  const dds::Participant participant(domain_);
  PoseWatcher watcher(participant);
  const std::string checkpoint = scratch_.path("state.dpck");
  const std::vector<std::string> args{"--checkpoint", checkpoint, "--topics", "dual_quaternion"};
  ChildProcess service = start_service(args, "dualposed-1");
  ChildProcess send = start_cli({"send", "--motion", "screw", "--bodies", "3", "--rate", "500", "--duration", "4",
                                 "--wait-readers", "1", "--durability", "volatile", "--quiet"},
                                "send");
  // Killed mid-stream: once every body is some 600 samples in (of 2000).
  const auto streaming = std::chrono::steady_clock::now() + 30s;
  const auto far_enough = [&] {
    const auto watched = watcher.bodies();
    return watched.size() == 3 &&
           std::all_of(watched.begin(), watched.end(), [](const auto& b) { return b.second.last_seq >= 600; });
  };
  while (!far_enough() && std::chrono::steady_clock::now() < streaming) std::this_thread::sleep_for(5ms);
  ASSERT_TRUE(far_enough()) << read_text(scratch_.path("dualposed-1.log"));
  service.signal(SIGKILL);
  service.wait_for(5s);
  std::this_thread::sleep_for(300ms);  // the outage itself: its samples are lost (volatile)
  ChildProcess restarted = start_service(args, "dualposed-2");
  ASSERT_EQ(wait_exit(send, 60s, "send"), 0) << read_text(scratch_.path("send.err"));
  watcher.wait_quiet(1000ms, 20s);
  EXPECT_EQ(restarted.stop(10s), 0);
  const auto watched = watcher.bodies();
  ASSERT_EQ(watched.size(), 3u);
  for (const auto& [body, b] : watched) {
    EXPECT_EQ(b.identity, 0u) << body;
    EXPECT_GT(b.max_seq_gap, 1u) << body << ": the outage's samples are lost, and seen as a gap";
    EXPECT_GE(b.last.seq, 1990u) << body;
  }
  EXPECT_NE(log_of("dualposed-2").find("3 bodies restored"), std::string::npos) << log_of("dualposed-2");
}

// A missing checkpoint file is a first start; the file is then written at shutdown.
TEST_F(Recovery, MissingCheckpointIsAFirstStart) {
  const std::string checkpoint = scratch_.path("absent.dpck");
  ChildProcess service = start_service({"--checkpoint", checkpoint, "--instance", "first-start"});
  ASSERT_TRUE(wait_for_text(scratch_.path("dualposed.log"), "no file yet, starting with no bodies", 20s));
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream({"a", "b"}, 50));
  send_file(input);
  const Counters c = counters_of(
      domain_, "first-start", [](const Counters& k) { return counter(k, "twists_received") == 100u; }, 10s);
  EXPECT_EQ(counter(c, "twists_received"), 100u);
  EXPECT_EQ(service.stop(10s), 0);
  const auto bodies = svc::read_checkpoint(checkpoint);
  ASSERT_TRUE(bodies.has_value());
  ASSERT_EQ(bodies->size(), 2u);
  for (const auto& b : *bodies) EXPECT_EQ(b.state.core.seq, 50u) << b.body;
}

// A checkpoint that is there but damaged: dualposed refuses to start, says why and what to do.
TEST_F(Recovery, CorruptCheckpointIsAClearError) {
  const std::string checkpoint = scratch_.path("bad.dpck");
  const std::vector<svc::NamedState> one{{"arm", TimelineSnapshot{}}};
  std::vector<unsigned char> bytes = svc::encode_checkpoint(one, 0);
  bytes[bytes.size() / 2] ^= 0x40;
  std::ofstream(checkpoint, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  ChildProcess service = start_service({"--checkpoint", checkpoint});
  EXPECT_EQ(wait_exit(service, 20s, "dualposed"), 1);
  const std::string log = log_of("dualposed");
  EXPECT_NE(log.find(checkpoint + ": not a usable checkpoint: checksum mismatch"), std::string::npos) << log;
}

/// The pose of `body` a watcher last received, once it has one of seq `seq` or later.
std::optional<dualpose_msg_DualQuaternionPose> wait_for_pose(PoseWatcher& watcher, const std::string& body,
                                                             std::uint64_t seq, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  do {
    const auto watched = watcher.bodies();
    if (const auto it = watched.find(body); it != watched.end() && it->second.last.seq >= seq) return it->second.last;
    std::this_thread::sleep_for(5ms);
  } while (std::chrono::steady_clock::now() < deadline);
  return std::nullopt;
}

TwistSample sample_of(const Json& line) { return json::twist_sample_from_json(line).sample; }

// A pose set on an idle body is in the next checkpoint (issue 19, defect 2: only twists and
// expiries counted as changes, so a kill -9 before the body's next twist lost the set pose): the
// restarted service publishes it as the body's pose (its catch-up for a new reader) and integrates
// the body's next twist from it, as `dualpose integrate` does with the set-pose line. One twist
// writer throughout (this process's), so that the restart keeps its session.
TEST_F(Recovery, ASetPoseOnAnIdleBodySurvivesKillNine) {
  const dds::Participant participant(domain_);
  dds::TwistPublisher twists(participant);
  PoseWatcher watcher(participant);
  const std::string checkpoint = scratch_.path("state.dpck");
  const std::vector<std::string> args{"--checkpoint", checkpoint, "--topics", "dual_quaternion"};
  const std::vector<Json> stream = twist_stream({"idle"}, 51);
  const std::int64_t set_at = stream[49].at("stamp_ns").get<std::int64_t>() + 400'000;  // between twists 50 and 51
  const Json pose = Json::parse(R"({"position_quaternion":{"position":[1.5,-0.25,2.0],)"
                                R"("orientation":[0.8775825618903728,0.0,0.479425538604203,0.0]}})");
  std::vector<Json> lines(stream.begin(), stream.begin() + 50);
  lines.push_back(Json{{"body", "idle"}, {"stamp_ns", set_at}, {"set_pose", pose}});
  lines.push_back(stream[50]);
  const std::string input = scratch_.path("lines.jsonl");
  write_json_lines(input, lines);
  const std::vector<Json> expected = integrate_offline(input, {"--to", "dual_quaternion"});
  ASSERT_EQ(expected.size(), 52u);  // 50 twists, the set pose, the next twist

  ChildProcess first = start_service(with(args, {"--instance", "first"}), "first");
  ASSERT_TRUE(twists.wait_for_readers(2, 20s)) << log_of("first");  // its two twist readers
  for (std::size_t i = 0; i < 50; ++i) twists.publish("idle", sample_of(stream[i]));
  ASSERT_TRUE(wait_for_pose(watcher, "idle", 50, 20s).has_value()) << log_of("first");
  ChildProcess set = start_cli(
      {"set-pose", "--body", "idle", "--pose", pose.dump(), "--stamp-ns", std::to_string(set_at)}, "set-pose");
  ASSERT_EQ(wait_exit(set, 30s, "dualpose set-pose"), 0) << read_text(scratch_.path("set-pose.err"));
  // The twists are over: only the set pose can bring the checkpoint there.
  const auto holds_the_set_pose = [&] {
    const auto states = svc::read_checkpoint(checkpoint);
    if (!states || states->size() != 1) return false;
    const DualQuaternion q = states->front().state.core.pose.dual_quaternion();
    const Json& want = expected[50].at("dual_quaternion");
    return q.real.w() == want["real"][0] && q.real.x() == want["real"][1] && q.real.y() == want["real"][2] &&
           q.real.z() == want["real"][3] && q.dual.w() == want["dual"][0] && q.dual.x() == want["dual"][1] &&
           q.dual.y() == want["dual"][2] && q.dual.z() == want["dual"][3];
  };
  const auto deadline = std::chrono::steady_clock::now() + 5s;  // 50 checkpoint periods
  while (!holds_the_set_pose() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(20ms);
  EXPECT_TRUE(holds_the_set_pose()) << "no checkpoint with the set pose in 5 s";
  first.signal(SIGKILL);
  first.wait_for(5s);

  ChildProcess restarted = start_service(with(args, {"--instance", "restarted"}), "restarted");
  PoseWatcher late(participant);  // a new reader: the restarted service's catch-up
  const auto caught_up = wait_for_pose(late, "idle", 1, 20s);
  ASSERT_TRUE(caught_up.has_value()) << log_of("restarted");
  EXPECT_EQ(caught_up->seq, expected[50].at("seq").get<std::uint64_t>());
  expect_pose_near(caught_up->pose, expected[50], 0.0, "the restarted service's pose of idle");
  // Its transient-local twist reader gets this sample with the writer's history, whenever it matches.
  twists.publish("idle", sample_of(stream[50]));
  const auto next = wait_for_pose(late, "idle", 51, 20s);
  ASSERT_TRUE(next.has_value()) << log_of("restarted");
  expect_pose_near(next->pose, expected[51], 0.0, "idle after its next twist");
  EXPECT_EQ(restarted.stop(10s), 0);
}

// A checkpointed body with no hold history (core.history 0: a start pose set, or only refused
// samples) but a seq and finite garbage in its hold arrays, as any checkpoint file or state-topic
// writer may hold (issue 19, defect 3: the replay horizon was read from stamp_ns[-1], here the
// bits of 1e300, so that the body's first samples were skipped as replayed): its first samples are
// integrated, a pose published for each, as `dualpose integrate` gives them.
TEST_F(Recovery, ABodyRestoredWithoutHoldHistoryIntegratesItsFirstSamples) {
  TimelineSnapshot record;
  record.core.seq = 1000;
  record.core.history = 0;
  for (int k = 0; k < BodyState::kHistory; ++k) {
    record.core.twist[k] = DualVector{Eigen::Vector3d(0.5 * k, -1.0, 2.0), Eigen::Vector3d(3.0, 0.25 * k, -4.0)};
    record.core.stamp_ns[k] = 123'456'789 * (k + 1);
  }
  record.core.twist[BodyState::kHistory - 1].dual.z() = 1e300;  // the 8 bytes before stamp_ns
  const std::string checkpoint = scratch_.path("state.dpck");
  svc::write_file_atomically(checkpoint, svc::encode_checkpoint({{"fresh", record}}, 0));
  ASSERT_EQ(svc::read_checkpoint(checkpoint)->size(), 1u) << "the record is a valid one";

  const dds::Participant participant(domain_);
  PoseWatcher watcher(participant, /*keep_every_pose=*/true);
  CountersWatcher counters(participant);
  ChildProcess service = start_service(
      {"--checkpoint", checkpoint, "--topics", "dual_quaternion", "--instance", "restored", "--config", fast_status()});
  // The service has seen the watcher (a new reader's catch-up) before the first sample: a pose for each.
  counters.wait(
      "restored", [](const Counters& c) { return counter(c, "catch_ups") >= 1u; }, 20s);
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream({"fresh"}, 10));
  const std::vector<Json> expected = integrate_offline(input, {"--to", "dual_quaternion"});
  ASSERT_EQ(expected.size(), 10u);
  send_file(input);
  const Counters c = counters.wait(
      "restored", [](const Counters& k) { return counter(k, "twists_received") == 10u; }, 10s);
  watcher.wait_quiet(300ms, 10s);
  EXPECT_EQ(counter(c, "replayed_skipped"), 0u);
  EXPECT_EQ(counter(c, "twists_rejected"), 0u);
  const std::vector<dualpose_msg_DualQuaternionPose> poses = watcher.every_pose();
  ASSERT_EQ(poses.size(), 10u) << log_of("dualposed");
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(poses[i].seq, i + 1);
    expect_pose_near(poses[i].pose, expected[i], 0.0, "fresh seq " + std::to_string(i + 1));
  }
  EXPECT_EQ(service.stop(10s), 0);
}

}  // namespace
}  // namespace dualpose::it
