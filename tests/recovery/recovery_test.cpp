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
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "recovery_support.hpp"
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
};

std::uint64_t number_after(const std::string& text, const std::string& key) {
  const auto at = text.rfind(key);
  if (at == std::string::npos) return 0;
  return std::stoull(text.substr(at + key.size()));
}

// kill -9 at a random instant of a 10 s run of `dualpose send --bodies N --rate R` (its defaults:
// transient-local, depth 1000), restart within 1 s with the same checkpoint: every body's final
// state equals `dualpose integrate` over every sample sent, to 1e-12; no pose at the identity; no
// sample rejected. `replayed` is the number of samples the restarted service skipped as integrated
// already (its writer's history replayed to the new reader).
void Recovery::kill_nine_and_restart(int bodies, int rate, std::uint64_t& replayed) {
  const dds::Participant participant(domain_);
  TwistRecorder recorder(participant);
  PoseWatcher watcher(participant);
  const std::string checkpoint = scratch_.path("state.dpck");
  const std::vector<std::string> args{"--checkpoint", checkpoint, "--topics", "dual_quaternion"};
  ChildProcess service = start_service(args, "dualposed-1");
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
  ChildProcess restarted = start_service(args, "dualposed-2");
  ASSERT_EQ(wait_exit(send, 60s, "send"), 0) << read_text(scratch_.path("send.err"));
  watcher.wait_quiet(1500ms, 30s);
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
  EXPECT_NE(log.find(" 0 rejected"), std::string::npos) << log;
  replayed = number_after(log, "poses published, ");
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
  ASSERT_TRUE(wait_for_text(scratch_.path("dualposed-1.log"), "twist publisher matched", 20s));
  std::this_thread::sleep_for(1500ms);
  service.signal(SIGKILL);
  service.wait_for(5s);
  std::this_thread::sleep_for(300ms);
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
  ChildProcess service = start_service({"--checkpoint", checkpoint});
  ASSERT_TRUE(wait_for_text(scratch_.path("dualposed.log"), "no file yet, starting with no bodies", 20s));
  const std::string input = scratch_.path("twists.jsonl");
  write_json_lines(input, twist_stream({"a", "b"}, 50));
  send_file(input);
  std::this_thread::sleep_for(300ms);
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

}  // namespace
}  // namespace dualpose::it
