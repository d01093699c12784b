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
#include "service_counters.hpp"

namespace dualpose::it {
namespace {

class Shards : public ProcessTest {
 protected:
  void SetUp() override {
    ProcessTest::SetUp();
    domain_ = domain_ - kFirstDomain + kFirstRecoveryDomain;
    write_text(scratch_.path("shard.toml"),
               "[service]\ncheckpoint_period_s = 0.1\nstatus_period_s = 0.2\n[dds]\ntopics = [\"dual_quaternion\"]\n"
               "[log]\nlevel = \"debug\"\n");
  }
  /// A shard named `instance`, its log in <name>.log.
  ChildProcess start_shard(const std::string& instance, const std::string& name) {
    return start_service(
        {"--shard", "--liveliness-lease", "0.5", "--instance", instance, "--config", scratch_.path("shard.toml")},
        name);
  }
  ChildProcess start_shard(const std::string& name) { return start_shard(name, name); }
  /// The first counters of shard `instance` stamped after `since` with `members` members.
  static Counters with_members(CountersWatcher& counters, const std::string& instance, std::uint64_t members,
                               std::chrono::system_clock::time_point since = {}) {
    return counters.wait(
        instance, [members](const Counters& c) { return counter(c, "shard_members") == members; }, 30s, since);
  }
};

TEST_F(Shards, AJoiningShardTakesAboutHalfAndAStoppingOneHandsItsBodiesOver) {
  constexpr int kBodies = 200, kRate = 25, kCount = 8 * kRate;  // 8 s
  const dds::Participant participant(domain_);
  TwistRecorder recorder(participant);
  PosesByWriter poses(participant);
  CountersWatcher counters(participant);
  ChildProcess a = start_shard("shard-a");
  ASSERT_EQ(counter(with_members(counters, "shard-a", 1), "shard_members"), 1u)
      << read_text(scratch_.path("shard-a.log"));
  ChildProcess send =
      start_cli({"send", "--motion", "coning", "--bodies", std::to_string(kBodies), "--rate", std::to_string(kRate),
                 "--count", std::to_string(kCount), "--wait-readers", "3", "--quiet"},
                "send");
  // The second shard joins a running stream (some 1.5 s of it in).
  ASSERT_TRUE(poses.wait_for_seq(kBodies, 37, 30s)) << read_text(scratch_.path("shard-a.log"));
  ChildProcess b = start_shard("shard-b");
  ASSERT_EQ(counter(with_members(counters, "shard-b", 2), "shard_members"), 2u)
      << read_text(scratch_.path("shard-b.log"));
  const Counters a_shared = counters.wait(
      "shard-a",
      [](const Counters& c) { return counter(c, "shard_members") == 2u && counter(c, "shard_bodies_moved_out") > 0u; },
      30s);
  ASSERT_EQ(counter(a_shared, "shard_members"), 2u) << read_text(scratch_.path("shard-a.log"));
  const auto both = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(2500ms);  // the window in which both publish, each its own bodies
  const auto stopping_a = std::chrono::steady_clock::now();
  const auto stopping_a_wall = std::chrono::system_clock::now();
  EXPECT_EQ(a.stop(15s), 0);
  ASSERT_EQ(counter(with_members(counters, "shard-b", 1, stopping_a_wall), "shard_members"), 1u)
      << read_text(scratch_.path("shard-b.log"));
  const auto b_alone = std::chrono::steady_clock::now();
  ASSERT_EQ(wait_exit(send, 60s, "send"), 0) << read_text(scratch_.path("send.err"));
  EXPECT_TRUE(poses.wait_for_seq(kBodies, kCount, 60s)) << "not every body's last pose arrived";
  const auto done = std::chrono::steady_clock::now();
  const Counters b_done = counters.wait(
      "shard-b", [](const Counters&) { return true; }, 10s, std::chrono::system_clock::now());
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
  // shard-a gave bodies up to shard-b (and shard-b took the rest when shard-a stopped).
  EXPECT_GT(counter(a_shared, "shard_bodies_moved_out"), 0u);
  // After the clean stop: one writer, shard-b's, for every body.
  EXPECT_EQ(after.size(), static_cast<std::size_t>(kBodies));
  EXPECT_EQ(all_writers(after).size(), 1u);
  // A body that moves, or whose shard stops, has not left: no subscriber sees it disposed.
  EXPECT_EQ(poses.disposed(), 0u);

  std::size_t samples = 0;
  const std::string integrated = integrate_recorded(recorder, scratch_, child_env_, samples);
  EXPECT_EQ(samples, static_cast<std::size_t>(kBodies) * kCount);
  expect_every_pose_and_the_last(got, integrated, 1e-12);
  // Every body shard-b took over continued from a state record that reached its kept twists.
  EXPECT_EQ(counter(b_done, "shard_gaps"), 0u);
  EXPECT_EQ(counter(b_done, "shard_bodies_taken"), static_cast<std::uint64_t>(kBodies));
}

// A second shard started with the name of a live one (issue 19, defect 4: it logged that names
// must be unique and owned the same bodies, so every subscriber saw two publishers) does not join
// while the first lives: it counts the join put off and publishes nothing. Once the first stops,
// it joins and takes every body over, continuing each exactly where the first left it.
TEST_F(Shards, ASecondShardWithALiveNameJoinsOnlyOnceTheNameIsFree) {
  constexpr int kBodies = 20, kRate = 25, kCount = 12 * kRate;  // 12 s
  const dds::Participant participant(domain_);
  TwistRecorder recorder(participant);
  PosesByWriter poses(participant);
  CountersWatcher counters(participant);
  ChildProcess first = start_shard("twin", "first");
  with_members(counters, "twin", 1);
  ChildProcess send =
      start_cli({"send", "--motion", "coning", "--bodies", std::to_string(kBodies), "--rate", std::to_string(kRate),
                 "--count", std::to_string(kCount), "--wait-readers", "3", "--quiet"},
                "send");
  ASSERT_TRUE(poses.wait_for_seq(kBodies, 1, 30s)) << read_text(scratch_.path("first.log"));
  ChildProcess second = start_shard("twin", "second");
  // Only the second can have put its join off: both report under the one instance name. (8 s: a
  // shard listens 2 s before it tries to join; a build that lets it join has done so by then.)
  const Counters put_off = counters.wait(
      "twin", [](const Counters& c) { return counter(c, "shard_joins_put_off") > 0u; }, 8s);
  EXPECT_GT(counter(put_off, "shard_joins_put_off"), 0u) << read_text(scratch_.path("second.log"));
  const auto both = std::chrono::steady_clock::now();
  // Both run while the stream goes on, some 2 s of it.
  EXPECT_TRUE(poses.wait_for_seq(kBodies, poses.lowest_last_seq() + 2 * kRate, 30s));
  const auto stopping_first = std::chrono::steady_clock::now();
  const auto stopping_first_wall = std::chrono::system_clock::now();
  EXPECT_EQ(first.stop(15s), 0);
  const Counters joined = counters.wait(
      "twin",
      [](const Counters& c) {
        return counter(c, "shard_joins_put_off") > 0u && counter(c, "shard_members") == 1u &&
               counter(c, "shard_bodies_taken") == static_cast<std::uint64_t>(kBodies);
      },
      30s, stopping_first_wall);
  EXPECT_EQ(counter(joined, "shard_bodies_taken"), static_cast<std::uint64_t>(kBodies))
      << read_text(scratch_.path("second.log"));
  EXPECT_EQ(counter(joined, "shard_gaps"), 0u);
  const auto second_alone = std::chrono::steady_clock::now();
  ASSERT_EQ(wait_exit(send, 60s, "send"), 0) << read_text(scratch_.path("send.err"));
  EXPECT_TRUE(poses.wait_for_seq(kBodies, kCount, 60s)) << "not every body's last pose arrived";
  const auto done = std::chrono::steady_clock::now();
  EXPECT_EQ(second.stop(15s), 0);

  const std::vector<PosesByWriter::Pose> got = poses.poses();
  // While both ran: one publisher, the first, of every body.
  const auto shared = writers_by_body(got, both, stopping_first);
  EXPECT_EQ(shared.size(), static_cast<std::size_t>(kBodies));
  std::size_t two = 0;
  for (const auto& [body, w] : shared) two += w.size() != 1;
  EXPECT_EQ(two, 0u) << "bodies with two publishers while both shards named \"twin\" ran";
  const auto first_writer = all_writers(shared);
  EXPECT_EQ(first_writer.size(), 1u);
  // Then the second alone, for every body.
  const auto after = writers_by_body(got, second_alone + 300ms, done);
  EXPECT_EQ(after.size(), static_cast<std::size_t>(kBodies));
  const auto second_writer = all_writers(after);
  EXPECT_EQ(second_writer.size(), 1u);
  EXPECT_NE(second_writer, first_writer);

  std::size_t samples = 0;
  const std::string integrated = integrate_recorded(recorder, scratch_, child_env_, samples);
  EXPECT_EQ(samples, static_cast<std::size_t>(kBodies) * kCount);
  expect_every_pose_and_the_last(got, integrated, 1e-12);
}

}  // namespace
}  // namespace dualpose::it
