// No stall behind a dead reader (docs/scaling.md §Shards, docs/state-and-recovery.md §Hot standby):
// a KEEP_ALL twist writer (`dualpose send --history keep-all`) keeps every sample until each
// reader acknowledged it, so a dualposed killed with -9 holds its writes until the peers drop the
// dead participant. A dualposed with a liveliness lease leases its participant for the same time:
// the longest write stays under the lease + 0.5 s across a shard kill and a standby take-over
// (with Cyclone's default participant lease it is ~10 s), and every pose is still
// `dualpose integrate`'s over the samples sent (1e-12). And what makes it so: the peers see the
// service's participant lease.
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "recovery_support.hpp"

namespace dualpose::it {
namespace {

/// This binary's DDS domains, 150..159 (harness.hpp lists every binary's range; ids above 232 give
/// Cyclone port numbers over 65535).
constexpr std::uint32_t kFirstDeadReaderDomain = 150;
constexpr double kLease = 0.5;  // s: the shard tests' lease, above the stalls of this load on 2 cores
// 10 000 twists/s: the writer's history (Cyclone's WhcHigh, 500 kB) fills with what a dead reader
// did not acknowledge in well under the lease.
constexpr int kBodies = 100, kRate = 100, kCount = 6 * kRate;  // 6 s
const std::string kLeaseText = std::to_string(kLease);

/// The participant lease (liveliness of the DCPSParticipant sample's QoS, Cyclone's SPDP lease
/// duration) of every other participant `participant` has discovered, in seconds, sorted.
std::vector<double> peer_participant_leases_s(const dds::Participant& participant) {
  const dds::Entity reader(dds_create_reader(participant.get(), DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr),
                           "dds_create_reader(DCPSParticipant)");
  dds_guid_t own{};
  dds::check(dds_get_guid(participant.get(), &own), "dds_get_guid");
  constexpr std::size_t kMax = 16;
  void* samples[kMax] = {};
  dds_sample_info_t info[kMax];
  const dds_return_t n = dds::check(dds_read(reader.get(), samples, info, kMax, kMax), "dds_read");
  std::vector<double> leases;
  for (dds_return_t i = 0; i < n; ++i) {
    const auto* p = static_cast<const dds_builtintopic_participant_t*>(samples[i]);
    dds_liveliness_kind_t kind{};
    dds_duration_t lease = 0;
    if (!info[i].valid_data || std::memcmp(&p->key, &own, sizeof own) == 0 ||
        !dds_qget_liveliness(p->qos, &kind, &lease))
      continue;
    leases.push_back(static_cast<double>(lease) * 1e-9);
  }
  if (n > 0) dds_return_loan(reader.get(), samples, n);
  std::sort(leases.begin(), leases.end());
  return leases;
}

class DeadReader : public ProcessTest {
 protected:
  void SetUp() override {
    ProcessTest::SetUp();
    domain_ = domain_ - kFirstDomain + kFirstDeadReaderDomain;
  }
  /// The KEEP_ALL sender: kBodies x kRate Hz for kCount samples a body, once `readers` twist
  /// readers are matched. Not --quiet: its last line is the longest write.
  ChildProcess start_keep_all_sender(int readers) {
    return start_cli(
        {"send", "--history", "keep-all", "--motion", "coning", "--bodies", std::to_string(kBodies), "--rate",
         std::to_string(kRate), "--count", std::to_string(kCount), "--wait-readers", std::to_string(readers)},
        "send");
  }
  /// The sender's report "... N writes waited for room in the history, S s in all": S, the time
  /// its writes waited (NaN, and the test failed, without one). Not its longest write: a throttled
  /// keep-all writer times out after 100 ms and its next try gets through, write after write, for
  /// as long as the dead reader is matched. Nor how far it fell behind its schedule, which also
  /// counts what a loaded machine's scheduler costs.
  double write_waits_s() {
    const std::string err = read_text(scratch_.path("send.err"));
    const std::string key = "waited for room in the history, ";
    const std::size_t at = err.rfind(key);
    if (at == std::string::npos) {
      ADD_FAILURE() << "no \"" << key << "\" line from dualpose send:\n" << err;
      return std::numeric_limits<double>::quiet_NaN();
    }
    const std::size_t line = err.rfind('\n', at);
    std::cout << err.substr(line + 1, err.find('\n', at) - line - 1) << '\n';
    return std::stod(err.substr(at + key.size()));
  }
  /// Expects the sender's writes to have waited less than the lease + 0.5 s, and records it.
  void expect_no_stall_beyond_the_lease() {
    const double waited = write_waits_s();
    ::testing::Test::RecordProperty("write_waits_s", std::to_string(waited));
    EXPECT_LT(waited, kLease + 0.5) << "the writes waited for a dead reader beyond the lease";
  }
  /// Every pose received is `dualpose integrate`'s for its body and seq, each body's last pose that
  /// of its last sample, and every sample sent was recorded.
  void expect_the_poses_of_integrate(TwistRecorder& recorder, PosesByWriter& poses) {
    std::size_t samples = 0;
    const std::string integrated = integrate_recorded(recorder, scratch_, child_env_, samples);
    EXPECT_EQ(samples, static_cast<std::size_t>(kBodies) * kCount);
    expect_every_pose_and_the_last(poses.poses(), integrated, 1e-12);
  }
  /// Kills `victim` with -9 some 2 s into the stream (once every body has a pose of seq 2 s x rate).
  void kill_mid_stream(ChildProcess& victim, PosesByWriter& poses) {
    ASSERT_TRUE(poses.wait_for_seq(kBodies, 2 * kRate, 30s)) << "the stream did not start";
    victim.signal(SIGKILL);
    victim.wait_for(5s);
  }
};

// What the peers hold a dualposed to: with --liveliness-lease, that lease; without, Cyclone's
// participant lease (Discovery/LeaseDuration, as this test's own participant has it).
TEST_F(DeadReader, AServiceWithALivelinessLeaseAnnouncesItAsItsParticipantLease) {
  const dds::Participant participant(domain_);
  dds::Qos own;
  dds::check(dds_get_qos(participant.get(), own.raw()), "dds_get_qos");
  dds_liveliness_kind_t kind{};
  dds_duration_t cyclone_lease = 0;
  ASSERT_TRUE(dds_qget_liveliness(own.get(), &kind, &cyclone_lease));
  ChildProcess leased = start_service({"--liveliness-lease", "0.3", "--instance", "leased"}, "leased");
  ChildProcess plain = start_service({"--instance", "plain"}, "plain");
  for (const char* name : {"leased", "plain"})
    ASSERT_TRUE(wait_for_text(scratch_.path(std::string(name) + ".log"), "running:", 20s)) << name;
  std::vector<double> leases;
  for (const auto deadline = std::chrono::steady_clock::now() + 10s;
       leases.size() < 2 && std::chrono::steady_clock::now() < deadline; std::this_thread::sleep_for(50ms))
    leases = peer_participant_leases_s(participant);
  ASSERT_EQ(leases.size(), 2u) << "the two services' participants were not discovered";
  EXPECT_DOUBLE_EQ(leases[0], 0.3);
  EXPECT_DOUBLE_EQ(leases[1], static_cast<double>(cyclone_lease) * 1e-9);
  EXPECT_GT(leases[1], 0.3);
  EXPECT_EQ(leased.stop(10s), 0);
  EXPECT_EQ(plain.stop(10s), 0);
}

TEST_F(DeadReader, AKeepAllWriterWaitsNoLongerThanTheLeaseAfterAShardIsKilled) {
  const dds::Participant participant(domain_);
  TwistRecorder recorder(participant);
  PosesByWriter poses(participant);
  write_text(scratch_.path("shard.toml"),
             "[service]\ncheckpoint_period_s = 0.2\n[dds]\ntopics = [\"dual_quaternion\"]\n[log]\nlevel = \"debug\"\n");
  std::vector<ChildProcess> shards;
  for (const char* name : {"shard-1", "shard-2", "shard-3"})
    shards.push_back(start_service(
        {"--shard", "--liveliness-lease", kLeaseText, "--instance", name, "--config", scratch_.path("shard.toml")},
        name));
  // The three agree before a twist is sent (else bodies have two owners for a moment).
  for (const char* name : {"shard-1", "shard-2", "shard-3"}) {
    const std::string log = scratch_.path(std::string(name) + ".log");
    ASSERT_TRUE(wait_for_text(log, "members [shard-1,shard-2,shard-3]", 30s)) << read_text(log);
  }
  ChildProcess send = start_keep_all_sender(3 * 2 + 1);  // two twist readers a shard, and the recorder
  kill_mid_stream(shards[1], poses);
  ASSERT_EQ(wait_exit(send, 60s, "send"), 0) << read_text(scratch_.path("send.err"));
  EXPECT_TRUE(poses.wait_for_seq(kBodies, kCount, 60s)) << "not every body's last pose arrived";
  for (std::size_t k : {0u, 2u}) EXPECT_EQ(shards[k].stop(15s), 0);

  expect_no_stall_beyond_the_lease();
  expect_the_poses_of_integrate(recorder, poses);
}

TEST_F(DeadReader, AKeepAllWriterWaitsNoLongerThanTheLeaseWhenTheStandbyTakesOver) {
  const dds::Participant participant(domain_);
  TwistRecorder recorder(participant);
  PosesByWriter poses(participant);
  ChildProcess primary = start_service(
      {"--liveliness-lease", kLeaseText, "--topics", "dual_quaternion", "--instance", "primary"}, "primary");
  ASSERT_TRUE(wait_for_text(scratch_.path("primary.log"), "running:", 20s)) << read_text(scratch_.path("primary.log"));
  ChildProcess standby = start_service(
      {"--standby", "--liveliness-lease", kLeaseText, "--topics", "dual_quaternion", "--instance", "standby"},
      "standby");
  ASSERT_TRUE(wait_for_text(scratch_.path("standby.log"), "bodies synced from the active instance", 20s))
      << read_text(scratch_.path("standby.log"));
  ChildProcess send = start_keep_all_sender(2 * 2 + 1);
  kill_mid_stream(primary, poses);
  ASSERT_EQ(wait_exit(send, 60s, "send"), 0) << read_text(scratch_.path("send.err"));
  EXPECT_TRUE(poses.wait_for_seq(kBodies, kCount, 60s)) << "not every body's last pose arrived";
  EXPECT_EQ(standby.stop(15s), 0);
  const std::string log = read_text(scratch_.path("standby.log"));
  EXPECT_NE(log.find("taking over"), std::string::npos) << log;

  expect_no_stall_beyond_the_lease();
  expect_the_poses_of_integrate(recorder, poses);
}

}  // namespace
}  // namespace dualpose::it
