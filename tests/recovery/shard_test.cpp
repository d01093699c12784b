// Scale out (docs/scaling.md §Shards): shards on one machine's loopback (inside tools/netns.sh). A shard
// that joins a running one takes about half of the bodies, the other gives exactly those up; one
// that stops hands its bodies over at once. Through both, every body has one publisher once the
// members agree, and every pose a contract subscriber gets equals `dualpose integrate`'s for its
// seq (1e-12). The kill -9 of a shard on another host is tests/hosts (ThreeShards...).
#include <algorithm>
#include <iostream>
#include <thread>

#include <gtest/gtest.h>

#include "recovery_support.hpp"

namespace dualpose::it {
namespace {

class Shards : public ProcessTest {
 protected:
  void SetUp() override {
    ProcessTest::SetUp();
    domain_ = domain_ - kFirstDomain + kFirstRecoveryDomain;
    write_text(
        scratch_.path("shard.toml"),
        "[service]\ncheckpoint_period_s = 0.1\n[dds]\ntopics = [\"dual_quaternion\"]\n[log]\nlevel = \"debug\"\n");
  }
  ChildProcess start_shard(const std::string& name) {
    return start_service(
        {"--shard", "--liveliness-lease", "0.5", "--instance", name, "--config", scratch_.path("shard.toml")}, name);
  }
  bool wait_log(const std::string& name, const std::string& text) {
    return wait_for_text(scratch_.path(name + ".log"), text, 30s);
  }
};

TEST_F(Shards, AJoiningShardTakesAboutHalfAndAStoppingOneHandsItsBodiesOver) {
  constexpr int kBodies = 200, kRate = 25, kCount = 8 * kRate;  // 8 s
  const dds::Participant participant(domain_);
  TwistRecorder recorder(participant);
  PosesByWriter poses(participant);
  ChildProcess a = start_shard("shard-a");
  ASSERT_TRUE(wait_log("shard-a", "joined: members [shard-a]")) << read_text(scratch_.path("shard-a.log"));
  ChildProcess send =
      start_cli({"send", "--motion", "coning", "--bodies", std::to_string(kBodies), "--rate", std::to_string(kRate),
                 "--count", std::to_string(kCount), "--wait-readers", "3", "--quiet"},
                "send");
  std::this_thread::sleep_for(1500ms);
  ChildProcess b = start_shard("shard-b");
  ASSERT_TRUE(wait_log("shard-b", "joined: members [shard-a,shard-b]")) << read_text(scratch_.path("shard-b.log"));
  ASSERT_TRUE(wait_log("shard-a", "members [shard-a,shard-b]")) << read_text(scratch_.path("shard-a.log"));
  const auto both = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(2500ms);
  const auto stopping_a = std::chrono::steady_clock::now();
  EXPECT_EQ(a.stop(15s), 0);
  ASSERT_TRUE(wait_log("shard-b", "members [shard-b]")) << read_text(scratch_.path("shard-b.log"));
  const auto b_alone = std::chrono::steady_clock::now();
  ASSERT_EQ(wait_exit(send, 60s, "send"), 0) << read_text(scratch_.path("send.err"));
  EXPECT_TRUE(poses.wait_for_seq(kBodies, kCount, 60s)) << "not every body's last pose arrived";
  const auto done = std::chrono::steady_clock::now();
  EXPECT_EQ(b.stop(15s), 0);

  const std::vector<PosesByWriter::Pose> got = poses.poses();
  const auto settle = 300ms;  // the members' views agree within discovery, well under this
  const auto shared = writers_by_body(got, both + settle, stopping_a);
  const auto after = writers_by_body(got, b_alone + settle, done);
  ASSERT_EQ(all_writers(shared).size(), 2u);
  std::size_t two = 0;
  std::map<dds_instance_handle_t, std::size_t> per_writer;
  for (const auto& [body, w] : shared) {
    two += w.size() != 1;
    ++per_writer[*w.begin()];
  }
  EXPECT_EQ(two, 0u) << "bodies with two publishers while both shards ran";
  EXPECT_EQ(shared.size(), static_cast<std::size_t>(kBodies));
  for (const auto& [writer, n] : per_writer) {
    std::cout << "writer " << writer << " published " << n << " of " << kBodies << " bodies\n";
    EXPECT_GT(n, kBodies * 3 / 10);
    EXPECT_LT(n, kBodies * 7 / 10);
  }
  // After the clean stop: one writer, shard-b's, for every body.
  EXPECT_EQ(after.size(), static_cast<std::size_t>(kBodies));
  EXPECT_EQ(all_writers(after).size(), 1u);
  // A body that moves, or whose shard stops, has not left: no subscriber sees it disposed.
  EXPECT_EQ(poses.disposed(), 0u);
  const std::string log_a = read_text(scratch_.path("shard-a.log"));
  EXPECT_NE(log_a.find("bodies given up"), std::string::npos) << log_a;

  std::size_t samples = 0;
  const std::string integrated = integrate_recorded(recorder, scratch_, child_env_, samples);
  EXPECT_EQ(samples, static_cast<std::size_t>(kBodies) * kCount);
  expect_every_pose_and_the_last(got, integrated, 1e-12);
  const std::string log_b = read_text(scratch_.path("shard-b.log"));
  EXPECT_EQ(log_b.find("missing"), std::string::npos) << log_b;
}

}  // namespace
}  // namespace dualpose::it
