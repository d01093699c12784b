// Hot standby (docs/state-and-recovery.md §Hot standby): a standby started later syncs every body's
// state from the active dualposed over the state topic, publishes nothing while the active one is
// alive, and takes over within the liveliness lease after a kill -9; a contract subscriber sees
// poses equal to `dualpose integrate` over the samples sent, with no gap beyond the lease.
#include <signal.h>

#include <algorithm>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "recovery_support.hpp"
#include "service_counters.hpp"

namespace dualpose::it {
namespace {

constexpr double kLease = 0.2;
constexpr int kRate = 1000;

class Standby : public ProcessTest {
 protected:
  void SetUp() override {
    ProcessTest::SetUp();
    domain_ = domain_ - kFirstDomain + kFirstRecoveryDomain;
  }
  /// 500 samples of each of two bodies through `dualpose send` (matched with both instances' two
  /// twist readers): exactly one pose a sample reaches `watcher`, so only one instance publishes.
  void send_two_bodies_and_expect_one_pose_per_sample(PoseWatcher& watcher) {
    const std::string input = scratch_.path("twists.jsonl");
    write_json_lines(input, twist_stream({"a", "b"}, 500));
    ChildProcess send = start_cli({"send", "--wait-readers", "4", "--rate", "5000", "--quiet"}, "send", input);
    ASSERT_EQ(wait_exit(send, 60s, "send"), 0) << read_text(scratch_.path("send.err"));
    watcher.wait_quiet(500ms, 20s);
    EXPECT_EQ(watcher.total(), 1000u);
  }
};

TEST_F(Standby, TakesOverWithinTheLeaseAfterKillNine) {
  const dds::Participant participant(domain_);
  TwistRecorder recorder(participant);
  PoseWatcher watcher(participant, /*keep_every_pose=*/true);
  const std::string lease = std::to_string(kLease);
  ChildProcess primary =
      start_service({"--liveliness-lease", lease, "--topics", "dual_quaternion", "--instance", "primary"}, "primary");
  ASSERT_TRUE(wait_for_text(scratch_.path("primary.log"), "running:", 20s));
  ChildProcess send = start_cli({"send", "--motion", "coning", "--bodies", "10", "--rate", std::to_string(kRate),
                                 "--duration", "6", "--wait-readers", "3", "--quiet"},
                                "send");
  std::this_thread::sleep_for(1000ms);
  // Started later: it takes the bodies' states from the primary, not from a file.
  // Its checkpoint at shutdown is its final state, bit for bit what it last published.
  const std::string final_state = scratch_.path("standby.dpck");
  ChildProcess standby = start_service({"--standby", "--liveliness-lease", lease, "--topics", "dual_quaternion",
                                        "--instance", "standby", "--checkpoint", final_state},
                                       "standby");
  ASSERT_TRUE(wait_for_text(scratch_.path("standby.log"), "bodies synced from the active instance", 20s))
      << read_text(scratch_.path("standby.log"));
  std::mt19937 rng(std::random_device{}());
  std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(800, 2000)(rng)));
  const auto killed = std::chrono::steady_clock::now();
  primary.signal(SIGKILL);
  primary.wait_for(5s);
  ASSERT_EQ(wait_exit(send, 60s, "send"), 0) << read_text(scratch_.path("send.err"));
  watcher.wait_quiet(1000ms, 20s);
  EXPECT_EQ(standby.stop(10s), 0);
  const std::string log = read_text(scratch_.path("standby.log"));
  EXPECT_NE(log.find("taking over"), std::string::npos) << log;
  EXPECT_NE(log.find("standby: 10 bodies synced"), std::string::npos) << log;

  // The failover gap: from the kill to the first pose after it that is not the primary's last
  // in flight (a pose more than 5 ms after the kill).
  const auto first = watcher.first_after(killed + 5ms);
  ASSERT_TRUE(first.has_value());
  const double gap_ms = std::chrono::duration<double, std::milli>(*first - killed).count();
  std::cout << "failover_gap_ms=" << gap_ms << '\n';
  ::testing::Test::RecordProperty("failover_gap_ms", std::to_string(gap_ms));
  // The lease, a quarter lease of heartbeat phase at worst is within it; tolerance for a shared CI machine.
  EXPECT_LT(gap_ms, kLease * 1e3 + 60.0);

  std::size_t samples = 0;
  const std::map<std::string, Json> expected =
      last_pose_per_body(integrate_recorded(recorder, scratch_, child_env_, samples));
  ASSERT_EQ(expected.size(), 10u);
  expect_checkpointed_poses(final_state, expected, 1e-12);
  // Every pose the subscriber received, the primary's and the standby's, is integrate's for its seq.
  expect_every_pose(watcher.every_pose(), scratch_.path("integrate.out"), 1e-12);
  const auto watched = watcher.bodies();
  EXPECT_EQ(watched.size(), 10u);
  const auto max_gap = static_cast<std::uint64_t>((kLease + 0.06) * kRate);
  for (const auto& [body, b] : watched) {
    EXPECT_EQ(b.identity, 0u) << body;
    EXPECT_LE(b.max_seq_gap, max_gap) << body << ": seqs missed beyond the lease";
  }
}

// Before the primary is gone the standby publishes nothing: with the primary alive, the pose
// count of a subscriber equals one per sample (not two).
TEST_F(Standby, PublishesNothingWhileTheActiveInstanceIsAlive) {
  const dds::Participant participant(domain_);
  PoseWatcher watcher(participant);
  const std::string lease = std::to_string(kLease);
  ChildProcess primary = start_service({"--liveliness-lease", lease, "--topics", "dual_quaternion"}, "primary");
  ChildProcess standby =
      start_service({"--standby", "--liveliness-lease", lease, "--topics", "dual_quaternion"}, "standby");
  ASSERT_TRUE(wait_for_text(scratch_.path("standby.log"), "bodies synced from the active instance", 20s))
      << read_text(scratch_.path("standby.log"));
  send_two_bodies_and_expect_one_pose_per_sample(watcher);
  EXPECT_EQ(primary.stop(10s), 0);
  // Stopped cleanly, the primary's writer goes: the standby takes over and republishes.
  ASSERT_TRUE(wait_for_text(scratch_.path("standby.log"), "taking over", 5s))
      << read_text(scratch_.path("standby.log"));
  watcher.wait_quiet(500ms, 20s);
  EXPECT_EQ(watcher.total(), 1002u);
  EXPECT_EQ(standby.stop(10s), 0);
}

// A primary restarted after a failover (no --standby) finds the instance that took over alive: it
// stands by rather than publish a second pose for every body, and takes over in turn.
TEST_F(Standby, APrimaryStartedBesideAnActiveInstanceStandsBy) {
  const dds::Participant participant(domain_);
  PoseWatcher watcher(participant);
  const std::string lease = std::to_string(kLease);
  ChildProcess first = start_service({"--liveliness-lease", lease, "--topics", "dual_quaternion"}, "first");
  ASSERT_TRUE(wait_for_text(scratch_.path("first.log"), "running:", 20s)) << read_text(scratch_.path("first.log"));
  ChildProcess second = start_service({"--liveliness-lease", lease, "--topics", "dual_quaternion"}, "second");
  ASSERT_TRUE(wait_for_text(scratch_.path("second.log"), "starting as a standby", 20s))
      << read_text(scratch_.path("second.log"));
  send_two_bodies_and_expect_one_pose_per_sample(watcher);
  first.signal(SIGKILL);
  first.wait_for(5s);
  ASSERT_TRUE(wait_for_text(scratch_.path("second.log"), "taking over", 5s)) << read_text(scratch_.path("second.log"));
  watcher.wait_quiet(500ms, 20s);
  EXPECT_EQ(watcher.total(), 1002u);
  EXPECT_EQ(second.stop(10s), 0);
}

// A standby publishes nothing, whatever the moment a reader matches (issue 19, defect 1: its
// catch-up for a new reader was consumed after the gate was checked and went out through the
// ungated sink). Pose readers come and go, five at a time, a hundred in all, while the primary
// publishes a stream: every pose any of them received is the primary's.
TEST_F(Standby, NeverPublishesWhateverTheMomentReadersMatch) {
  constexpr int kBursts = 20, kPerBurst = 5;
  const dds::Participant participant(domain_);
  PosesByWriter all(participant);
  const std::string lease = std::to_string(kLease);
  ChildProcess primary =
      start_service({"--liveliness-lease", lease, "--topics", "dual_quaternion", "--instance", "primary"}, "primary");
  // Long enough for every burst; stopped once they are done.
  ChildProcess send = start_cli({"send", "--motion", "coning", "--bodies", "5", "--rate", "200", "--duration", "120",
                                 "--wait-readers", "2", "--quiet"},
                                "send");
  ASSERT_TRUE(all.wait_for_seq(5, 1, 30s)) << read_text(scratch_.path("primary.log"));
  const std::set<dds_instance_handle_t> primary_writer =
      all_writers(writers_by_body(all.poses(), {}, std::chrono::steady_clock::now()));
  ASSERT_EQ(primary_writer.size(), 1u);
  ChildProcess standby = start_service(
      {"--standby", "--liveliness-lease", lease, "--topics", "dual_quaternion", "--instance", "standby"}, "standby");
  ASSERT_TRUE(wait_for_text(scratch_.path("standby.log"), "bodies synced from the active instance", 20s))
      << read_text(scratch_.path("standby.log"));

  std::map<dds_instance_handle_t, std::uint64_t> poses_by_writer;
  int readers_with_a_pose = 0;
  for (int burst = 0; burst < kBursts; ++burst) {
    std::vector<std::unique_ptr<dds::Reader<dualpose_msg_DualQuaternionPose>>> readers;
    for (int i = 0; i < kPerBurst; ++i)
      readers.push_back(std::make_unique<dds::Reader<dualpose_msg_DualQuaternionPose>>(
          participant, dds::TopicNames{}.pose(wire::PoseKind::DualQuaternion), dds::pose_reader_qos(100)));
    // Each reader lives until it has both writers matched and a pose of the stream after its
    // first one: by then the primary has seen it, and so, as discovery goes, has the standby.
    for (auto& reader : readers) {
      ASSERT_TRUE(reader->wait_for_writers(2, 20s)) << "burst " << burst;
      std::uint64_t first_seq = 0;
      bool later = false;
      const auto deadline = std::chrono::steady_clock::now() + 20s;
      while (!later && std::chrono::steady_clock::now() < deadline) {
        dualpose_msg_DualQuaternionPose sample{};
        dds_sample_info_t info{};
        void* ptr = &sample;
        const dds_return_t n = dds_take(reader->handle(), &ptr, &info, 1, 1);
        if (n <= 0) {
          std::this_thread::sleep_for(1ms);
          continue;
        }
        if (!info.valid_data) continue;
        ++poses_by_writer[info.publication_handle];
        if (first_seq == 0) first_seq = sample.seq, ++readers_with_a_pose;
        later = sample.seq > first_seq;
      }
      EXPECT_TRUE(later) << "burst " << burst << ": no pose of the stream";
    }
  }
  const auto readers_done = std::chrono::steady_clock::now();
  EXPECT_EQ(send.stop(10s), 0) << read_text(scratch_.path("send.err"));
  EXPECT_EQ(readers_with_a_pose, kBursts * kPerBurst);
  std::uint64_t primary_poses = 0;
  for (const auto& [writer, n] : poses_by_writer) {
    EXPECT_EQ(primary_writer.count(writer), 1u) << n << " poses from writer " << writer << ", not the primary's";
    if (primary_writer.count(writer) != 0) primary_poses += n;
  }
  std::cout << primary_poses << " poses from the primary to " << kBursts * kPerBurst << " short-lived readers\n";
  // The long-lived reader too saw one writer only, and the standby counts nothing published.
  EXPECT_EQ(all_writers(writers_by_body(all.poses(), {}, readers_done)), primary_writer);
  const Counters c = counters_of(
      domain_, "standby", [](const Counters& k) { return counter(k, "standby") == 1u; }, 10s);
  EXPECT_EQ(counter(c, "standby"), 1u);
  EXPECT_EQ(counter(c, "poses_published"), 0u);
  EXPECT_EQ(counter(c, "catch_up_poses"), 0u);
  EXPECT_EQ(standby.stop(10s), 0);
  EXPECT_EQ(primary.stop(10s), 0);
}

}  // namespace
}  // namespace dualpose::it
