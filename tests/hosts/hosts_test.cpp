// Several hosts (docs/deployment.md): network namespaces h1, h2, h3 joined through a bridge
// namespace (tools/hosts.sh; no uplink), deploy/cyclonedds-lan.xml on each host's eth0. This
// binary runs on h1 beside dualposed (tools/hosts.sh run --on h1, as ctest does); publishers run
// on h2, subscribers on h3. A subscriber on h1 records everything the service published.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include <signal.h>

#include "harness.hpp"
#include "network_support.hpp"
#include "recovery_support.hpp"

namespace dualpose::it {
namespace {

constexpr const char* kInstance = "hosts-it";
constexpr int kPublisherHost = 2, kSubscriberHost = 3;

using Key = std::pair<std::string, std::uint64_t>;  // (body, seq)
Key key_of(const Json& line) { return {line.at("body").get<std::string>(), line.at("seq").get<std::uint64_t>()}; }

/// Lines by (body, seq).
std::map<Key, Json> by_key(const std::vector<Json>& lines) {
  std::map<Key, Json> out;
  for (const Json& line : lines) out.emplace(key_of(line), line);
  return out;
}

/// Every received line equals, bit for bit, the offline line of its (body, seq); the seqs
/// received per body, in arrival order.
std::map<std::string, std::vector<std::uint64_t>> expect_each_exact(const std::vector<Json>& received,
                                                                    const std::map<Key, Json>& expected,
                                                                    const std::string& what) {
  std::map<std::string, std::vector<std::uint64_t>> seqs;
  for (const Json& line : received) {
    const Key k = key_of(line);
    const auto it = expected.find(k);
    if (it == expected.end()) {
      ADD_FAILURE() << what << ": " << k.first << " seq " << k.second << " was never sent";
      continue;
    }
    expect_bitwise_equal(line, it->second, what + " " + k.first + " seq " + std::to_string(k.second));
    seqs[k.first].push_back(k.second);
  }
  return seqs;
}

/// Each body's poses end with the one of its last sample, `count`; how many of 1..count were
/// not received (the seqs of `seqs` are those of exact poses, see expect_each_exact).
std::size_t skipped_before_the_last(const std::map<std::string, std::vector<std::uint64_t>>& seqs,
                                    const std::vector<std::string>& bodies, std::uint64_t count,
                                    const std::string& what) {
  std::size_t skipped = 0;
  for (const std::string& body : bodies) {
    const auto it = seqs.find(body);
    if (it == seqs.end() || it->second.empty()) {
      ADD_FAILURE() << what << " " << body << ": no pose";
      continue;
    }
    EXPECT_EQ(it->second.back(), count) << what << " " << body << ": not the pose of the last sample";
    const std::set<std::uint64_t> distinct(it->second.begin(), it->second.end());
    skipped += count - distinct.size();
    std::cout << "[ " << what << " ] " << body << ": " << distinct.size() << " of " << count << " poses\n";
  }
  return skipped;
}

/// 1, 2, ..., n.
std::vector<std::uint64_t> one_to(std::uint64_t n) {
  std::vector<std::uint64_t> v(n);
  for (std::uint64_t i = 0; i < n; ++i) v[i] = i + 1;
  return v;
}

/// The lines of `lines` whose (body, seq) is in `keep`.
std::vector<Json> only(const std::vector<Json>& lines, const std::set<Key>& keep) {
  std::vector<Json> out;
  for (const Json& line : lines)
    if (keep.count(key_of(line))) out.push_back(line);
  return out;
}

class Hosts : public ProcessTest {
 protected:
  void SetUp() override {
    ProcessTest::SetUp();
    if (IsSkipped()) return;
    const char* tag = std::getenv("DUALPOSE_HOSTS_TAG");
    if (tag == nullptr) GTEST_SKIP() << "run inside `bash tools/hosts.sh run --on h1 -- ...` (ctest -L hosts does)";
    tag_ = tag;
    lan_ = "file://" + std::string(DUALPOSE_SOURCE_DIR) + "/deploy/cyclonedds-lan.xml";
    use_cyclone_config(lan_);
    write_text(scratch_.path("service.toml"), "[service]\nstatus_period_s = 0.5\n");
  }

  /// CYCLONEDDS_URI of this process and of every child, here and on the other hosts.
  void use_cyclone_config(const std::string& uri) {
    set_env(child_env_, "CYCLONEDDS_URI", uri);
    set_env(child_env_, "DUALPOSE_HOSTS_CYCLONEDDS_URI", uri);  // tools/hosts.sh exec passes it on
    ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  }
  static std::string script() { return std::string(DUALPOSE_SOURCE_DIR) + "/tools/hosts.sh"; }
  static std::string host(int k) { return std::string(1, 'h').append(std::to_string(k)); }

  /// Runs `start` (start_cli, start_echo, ...) with its children on host k instead of h1.
  template <class Start>
  auto on(int k, Start start) {
    const ScopedLaunch restore(child_env_, launcher_);
    launcher_ = {"/bin/bash", script(), "exec", tag_, host(k)};
    return start();
  }
  /// tools/hosts.sh ARGS...; its stdout.
  std::string hosts_sh(const std::vector<std::string>& args) {
    std::vector<std::string> argv{"/bin/bash", script()};
    argv.insert(argv.end(), args.begin(), args.end());
    ChildProcess p(argv, {"/dev/null", scratch_.path("hosts.out"), scratch_.path("hosts.err"), {}});
    EXPECT_EQ(wait_exit(p, 30s, "tools/hosts.sh"), 0) << read_text(scratch_.path("hosts.err"));
    return read_text(scratch_.path("hosts.out"));
  }
  void link(int k, bool up) { hosts_sh({"link", tag_, host(k), up ? "up" : "down"}); }
  void loss(int k, int percent) { hosts_sh({"loss", tag_, host(k), std::to_string(percent)}); }
  std::uint64_t dropped(int k) { return std::stoull(hosts_sh({"dropped", tag_, host(k)})); }

  ChildProcess start_host_service() {
    return start_service({"--instance", kInstance, "--config", scratch_.path("service.toml")});
  }
  /// `dualpose send` of a file on the publisher host, paced at `rate_hz`, keep-last `depth`.
  ChildProcess start_sender(const std::string& input, double rate_hz, int depth, const std::string& name) {
    return on(kPublisherHost, [&] {
      return start_cli({"send", "--wait-readers", "1", "--rate", std::to_string(rate_hz), "--depth",
                        std::to_string(depth), "--quiet"},
                       name, input);
    });
  }
  /// `dualpose echo` of dual_quaternion on host k (1: here), every pose until stopped.
  ChildProcess start_subscriber(int k, const std::string& name) {
    if (k == 1) return start_echo("dual_quaternion", 0, name);
    return on(k, [&] { return start_echo("dual_quaternion", 0, name); });
  }
  /// Waits until the echo `name` printed `body`'s pose of `seq`.
  bool wait_for_pose(const std::string& name, const std::string& body, std::uint64_t seq,
                     std::chrono::milliseconds timeout) {
    return wait_for_text(scratch_.path(name + ".out"),
                         "{\"body\":\"" + body + "\",\"stamp_ns\":" + std::to_string(1'000'000'000 + 1'000'000 * seq) +
                             ",\"seq\":" + std::to_string(seq) + ",",
                         timeout);
  }
  std::vector<Json> stop_subscriber(ChildProcess& echo, const std::string& name) {
    EXPECT_EQ(echo.stop(10s), 0) << read_text(scratch_.path(name + ".err"));
    return read_json_lines(scratch_.path(name + ".out"));
  }
  /// Writes the stream to a file and returns its offline integration by (body, seq).
  std::map<Key, Json> offline(const std::string& input, const std::vector<Json>& twists) {
    write_json_lines(input, twists);
    return by_key(integrate_offline(input, {"--to", "dual_quaternion"}));
  }

  std::string tag_, lan_;
};

// The service on h1, the publisher on h2, the subscriber on h3: every pose equals `dualpose
// integrate` over the same samples, bit for bit.
TEST_F(Hosts, PosesEqualOfflineIntegrateAcrossHosts) {
  ChildProcess service = start_host_service();
  const std::string input = scratch_.path("twists.jsonl");
  const auto expected = offline(input, twist_stream({"a", "b", "c"}, 400, "space"));
  ChildProcess echo = start_subscriber(kSubscriberHost, "echo-h3");
  ChildProcess send = start_sender(input, 3000.0, 1000, "send");
  ASSERT_EQ(wait_exit(send, 60s, "send"), 0) << read_text(scratch_.path("send.err"));
  for (const char* body : {"a", "b", "c"}) EXPECT_TRUE(wait_for_pose("echo-h3", body, 400, 20s)) << body;
  const auto seqs = expect_each_exact(stop_subscriber(echo, "echo-h3"), expected, "h3");
  for (const char* body : {"a", "b", "c"}) EXPECT_EQ(seqs.at(body), one_to(400)) << body;
  EXPECT_EQ(service.stop(10s), 0) << read_text(scratch_.path("dualposed.log"));
}

// The service host's cable is pulled for 3 s mid-stream and put back. The twist writer is
// reliable and keeps enough history per body for the whole cut (500 Hz x (3 s + 2 s of margin)):
// every twist reaches the service after the cut (its count, and each body's last pose equal to
// the offline integration of all of its samples), and every pose a subscriber gets is exact. A
// writer that keeps 100 samples per body must lose twists across the same cut: the depth is what
// matters (docs/deployment.md §When the network fails). The poses of the backlog go out in a burst;
// pose topics keep the last pose only, so a subscriber that falls behind may skip some (counted,
// not failed).
TEST_F(Hosts, ShortCutLosesNothingWithEnoughWriterHistory) {
  constexpr int kCount = 3000;  // per body, 6 s at 500 Hz a body
  constexpr auto kCut = 3s;
  constexpr int kDeepDepth = 500 * (3 + 2), kShallowDepth = 100, kShallowCount = 2000;
  ChildProcess service = start_host_service();
  dds::Participant participant(static_cast<dds_domainid_t>(domain_));
  StatusWatch watch(participant, kInstance);
  const std::vector<std::string> bodies{"deep0", "deep1"};
  const std::string deep_in = scratch_.path("deep.jsonl");
  const auto deep = offline(deep_in, twist_stream(bodies, kCount, "body"));
  ChildProcess here = start_subscriber(1, "echo-h1");
  ChildProcess there = start_subscriber(kSubscriberHost, "echo-h3");

  ChildProcess send_deep = start_sender(deep_in, 1000.0, kDeepDepth, "send-deep");
  ASSERT_TRUE(wait_for_pose("echo-h1", "deep0", 1000, 30s)) << "the stream did not start";
  const auto cut_at = std::chrono::steady_clock::now();
  link(1, false);
  std::this_thread::sleep_for(kCut);
  link(1, true);
  const auto cut = std::chrono::duration<double>(std::chrono::steady_clock::now() - cut_at).count();
  EXPECT_EQ(wait_exit(send_deep, 60s, "deep send"), 0) << read_text(scratch_.path("send-deep.err"));
  const auto all_in = watch.wait_for([&](const auto& st) { return st.twists_received >= 2u * kCount; }, 30s);
  ASSERT_TRUE(all_in.has_value()) << "twists lost across a " << cut << " s cut";
  EXPECT_EQ(all_in->twists_received, 2u * kCount);
  EXPECT_EQ(all_in->twists_rejected, 0u);
  for (const std::string& body : bodies) EXPECT_TRUE(wait_for_pose("echo-h3", body, kCount, 30s)) << body;
  for (const auto& [what, name, echo] : {std::tuple{"h1", "echo-h1", &here}, std::tuple{"h3", "echo-h3", &there}})
    skipped_before_the_last(expect_each_exact(stop_subscriber(*echo, name), deep, what), bodies, kCount,
                            std::string(what) + " after a " + std::to_string(cut) + " s cut");

  // The same cut with a writer 100 deep.
  const std::string shallow_in = scratch_.path("shallow.jsonl");
  write_json_lines(shallow_in, twist_stream({"shallow"}, kShallowCount, "body"));
  ChildProcess watch_shallow = start_subscriber(1, "echo-shallow");
  ChildProcess send_shallow = start_sender(shallow_in, 500.0, kShallowDepth, "send-shallow");
  ASSERT_TRUE(wait_for_pose("echo-shallow", "shallow", 300, 30s)) << "the stream did not start";
  link(1, false);
  std::this_thread::sleep_for(kCut);
  link(1, true);
  EXPECT_EQ(wait_exit(send_shallow, 60s, "shallow send"), 0) << read_text(scratch_.path("send-shallow.err"));
  EXPECT_TRUE(wait_for_pose("echo-shallow", "shallow", kShallowCount, 30s));
  const auto after = watch.next(2, 10s);
  ASSERT_TRUE(after.has_value());
  EXPECT_LT(after->twists_received - 2u * kCount, kShallowCount - 1000u)
      << "a 100-deep writer kept a 3 s cut at 500 Hz?";
  stop_subscriber(watch_shallow, "echo-shallow");
  EXPECT_EQ(service.stop(10s), 0) << read_text(scratch_.path("dualposed.log"));
}

// The publisher's and the subscriber's cables are pulled for longer than the participant lease
// (3 s here; 10 s by default), then put back. The service's log says the publisher went and came
// back; its status shows the outage (no twist counted, no latency); both streams resume by
// themselves, and the body continues from its pose (the twists of the outage are lost: the
// writer's reader was gone), every pose equal to `dualpose integrate` over the twists that came.
TEST_F(Hosts, CutLongerThanTheLeaseIsReportedAndStreamsResume) {
  const std::string lease = scratch_.path("lease.xml");
  write_text(lease,
             "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain id=\"any\"><Discovery>"
             "<LeaseDuration>3s</LeaseDuration></Discovery></Domain></CycloneDDS>\n");
  use_cyclone_config(lan_ + ",file://" + lease);
  constexpr int kCount = 7000;  // 14 s at 500 Hz: 6 s left after the cut, for rediscovery
  constexpr auto kCut = 6s;
  ChildProcess service = start_host_service();
  dds::Participant participant(static_cast<dds_domainid_t>(domain_));
  StatusWatch watch(participant, kInstance);
  const std::string input = scratch_.path("rover.jsonl");
  const std::vector<Json> twists = twist_stream({"rover"}, kCount, "body");
  write_json_lines(input, twists);

  ChildProcess here = start_subscriber(1, "echo-h1");
  ChildProcess there = start_subscriber(kSubscriberHost, "echo-h3");
  ChildProcess send = start_sender(input, 500.0, 1000, "send");
  ASSERT_TRUE(wait_for_pose("echo-h1", "rover", 1000, 30s)) << "the stream did not start";
  link(kPublisherHost, false);
  link(kSubscriberHost, false);
  const auto cut_at = StatusWatch::Clock::now();
  std::this_thread::sleep_for(kCut);
  link(kPublisherHost, true);
  link(kSubscriberHost, true);
  const auto restored_at = StatusWatch::Clock::now();
  EXPECT_EQ(wait_exit(send, 60s, "send"), 0) << read_text(scratch_.path("send.err"));
  EXPECT_TRUE(wait_for_pose("echo-h1", "rover", kCount, 30s));
  EXPECT_TRUE(wait_for_pose("echo-h3", "rover", kCount, 30s)) << "the subscriber's stream did not resume";
  const std::vector<Json> published = stop_subscriber(here, "echo-h1");
  const std::vector<Json> seen = stop_subscriber(there, "echo-h3");
  const auto final_status = watch.next(2, 10s);
  EXPECT_EQ(service.stop(10s), 0);

  // What the service published: the samples before the cut, a gap, the samples after.
  std::set<Key> arrived;
  for (const Json& l : published) arrived.insert(key_of(l));
  const auto expected = offline(scratch_.path("arrived.jsonl"), only(twists, arrived));
  std::vector<std::uint64_t> seqs = expect_each_exact(published, expected, "h1")["rover"];
  // The subscriber's return makes the service send the latest pose once more (same seq).
  seqs.erase(std::unique(seqs.begin(), seqs.end()), seqs.end());
  ASSERT_GT(seqs.size(), 2u);
  std::size_t gap = 0;
  for (std::size_t i = 1; i < seqs.size(); ++i) {
    ASSERT_GT(seqs[i], seqs[i - 1]) << "h1 sees every pose in order";
    if (seqs[i] != seqs[i - 1] + 1) {
      EXPECT_EQ(gap, 0u) << "one gap only";
      gap = i;
    }
  }
  ASSERT_NE(gap, 0u) << "no twist was lost across a cut longer than the lease?";
  EXPECT_EQ(seqs.back(), static_cast<std::uint64_t>(kCount));
  // The body continues from its pose: the first pose after the gap is the last one before it
  // (gap_policy reset keeps the pose), and that is not the identity.
  const Json& before = expected.at({"rover", seqs[gap - 1]}).at("dual_quaternion");
  const Json& after = expected.at({"rover", seqs[gap]}).at("dual_quaternion");
  expect_bitwise_equal(after, before, "pose across the outage");
  EXPECT_NE(before.at("real")[0].get<double>(), 1.0) << "the body was back at the identity";
  // The subscriber on h3 missed what was published while it was cut off, nothing else, and
  // every pose it got is exact (after reconnecting it also gets the latest pose once more).
  const auto seen_seqs = expect_each_exact(seen, expected, "h3");
  ASSERT_TRUE(seen_seqs.count("rover"));
  EXPECT_EQ(seen_seqs.at("rover").back(), static_cast<std::uint64_t>(kCount));

  // The log: gone during the outage, matched again after it.
  const std::string log = read_text(scratch_.path("dualposed.log"));
  const auto gone = log.find("twist publisher gone");
  ASSERT_NE(gone, std::string::npos) << log;
  EXPECT_NE(log.find("twist publisher matched", gone), std::string::npos) << log;
  // The status: while the publisher was away, periods without a twist (twists_received still,
  // latency null); at the end, every twist that arrived counted.
  std::size_t quiet = 0;
  std::optional<std::uint64_t> previous;
  for (const StatusWatch::Entry& e : watch.entries()) {
    if (e.at > cut_at && e.at < restored_at && previous == e.status.twists_received &&
        std::isnan(e.status.latency_p50_us))
      ++quiet;
    previous = e.status.twists_received;
  }
  EXPECT_GE(quiet, 4u) << "the status did not show the outage";
  ASSERT_TRUE(final_status.has_value());
  EXPECT_EQ(final_status->twists_received, arrived.size());
  EXPECT_EQ(final_status->twists_rejected, 0u);
}

// 5% of UDP packets dropped at random (nftables; no netem on this kernel), on the publisher's
// host, then on the service's (twists in and poses out): every twist is resent until it arrives
// (the service counts them all, and each body's last pose is that of all its samples), and every
// pose the subscriber gets is exact. A pose lost on the wire is resent unless a newer pose of its
// body replaced it first (pose topics keep the last pose only, docs/protocol.md §QoS), so with loss
// on the service's host the subscriber may skip one (counted, not failed), never the latest.
TEST_F(Hosts, RandomLossLosesNoTwistAndEveryPoseIsExact) {
  constexpr int kCount = 2500;  // per body, 5 s at 500 Hz a body
  ChildProcess service = start_host_service();
  dds::Participant participant(static_cast<dds_domainid_t>(domain_));
  StatusWatch watch(participant, kInstance);
  ChildProcess there = start_subscriber(kSubscriberHost, "echo-h3");

  struct Phase {
    int lossy_host;
    std::vector<std::string> bodies;
  };
  std::uint64_t sent = 0;
  for (const Phase& phase : {Phase{kPublisherHost, {"p0", "p1"}}, Phase{1, {"s0", "s1"}}}) {
    SCOPED_TRACE("loss on " + host(phase.lossy_host));
    loss(phase.lossy_host, 5);
    const std::string input = scratch_.path("loss-" + host(phase.lossy_host) + ".jsonl");
    const auto expected = offline(input, twist_stream(phase.bodies, kCount, "space"));
    ChildProcess send = start_sender(input, 1000.0, 1000, "send-" + host(phase.lossy_host));
    EXPECT_EQ(wait_exit(send, 60s, "send"), 0);
    sent += phase.bodies.size() * kCount;
    const auto all_in = watch.wait_for([&](const auto& s) { return s.twists_received == sent; }, 30s);
    EXPECT_TRUE(all_in.has_value()) << "twists lost with 5% loss on " << host(phase.lossy_host);
    for (const std::string& body : phase.bodies) EXPECT_TRUE(wait_for_pose("echo-h3", body, kCount, 30s)) << body;
    const std::uint64_t drops = dropped(phase.lossy_host);
    EXPECT_GT(drops, 0u) << "the nftables rule dropped nothing";
    loss(phase.lossy_host, 0);

    std::vector<Json> lines;
    for (const Json& l : read_json_lines(scratch_.path("echo-h3.out")))
      if (expected.count(key_of(l))) lines.push_back(l);
    skipped_before_the_last(expect_each_exact(lines, expected, "h3"), phase.bodies, kCount,
                            "h3, 5% loss on " + host(phase.lossy_host) + ", " + std::to_string(drops) + " dropped");
  }
  stop_subscriber(there, "echo-h3");
  EXPECT_EQ(service.stop(10s), 0);
}

// Scale out (docs/scaling.md §Shards): three shards, one per host, split 3000 bodies; the one on h2 is
// killed with SIGKILL mid-stream. Before the kill and from one lease after it, every body has
// exactly one publisher; the killed shard's bodies continue on the survivors from its last state
// plus the twists after it: every pose a subscriber gets, before and after, equals `dualpose
// integrate`'s for its seq (1e-12), so none restarts at the identity, and the last ones are the
// offline integration of every sample.
TEST_F(Hosts, ThreeShardsKeepOneOwnerPerBodyThroughAKillNine) {
  constexpr int kBodies = 3000, kRate = 4;  // per body: 12 000 twists/s in all
  constexpr int kCount = 9 * kRate;         // 9 s
  constexpr double kLease = 0.5;            // s: well above the stalls of 3 shards, a sender and this test on 2 cores
  write_text(scratch_.path("shard.toml"),
             "[service]\nstatus_period_s = 0.5\ncheckpoint_period_s = 0.2\n[dds]\ntopics = "
             "[\"dual_quaternion\"]\n[log]\nlevel = \"debug\"\n");
  const auto shard_args = [&](int k) {
    return std::vector<std::string>{
        "--shard",  "--liveliness-lease",       std::to_string(kLease), "--instance", "shard-h" + std::to_string(k),
        "--config", scratch_.path("shard.toml")};
  };
  const dds::Participant participant(static_cast<dds_domainid_t>(domain_));
  TwistRecorder recorder(participant);
  PosesByWriter poses(participant);
  std::vector<ChildProcess> shards;
  shards.push_back(start_service(shard_args(1), "shard-h1"));
  for (int k : {2, 3})
    shards.push_back(on(k, [&] { return start_service(shard_args(k), "shard-h" + std::to_string(k)); }));
  for (int k : {1, 2, 3}) {
    const std::string log = scratch_.path("shard-h" + std::to_string(k) + ".log");
    ASSERT_TRUE(wait_for_text(log, "joined: members [", 30s)) << read_text(log);
  }
  // The three see each other before a twist is sent.
  for (int k : {1, 2, 3}) {
    const std::string log = scratch_.path("shard-h" + std::to_string(k) + ".log");
    ASSERT_TRUE(wait_for_text(log, "members [shard-h1,shard-h2,shard-h3]", 20s)) << read_text(log);
  }
  ChildProcess send =
      start_cli({"send", "--motion", "coning", "--bodies", std::to_string(kBodies), "--rate", std::to_string(kRate),
                 "--count", std::to_string(kCount), "--wait-readers", "7", "--quiet"},
                "send");
  std::this_thread::sleep_for(4s);
  const auto killed = std::chrono::steady_clock::now();
  shards[1].signal(SIGKILL);
  shards[1].wait_for(5s);
  ASSERT_EQ(wait_exit(send, 60s, "send"), 0) << read_text(scratch_.path("send.err"));
  // The last poses in: the shards may still be working through what the sender wrote last.
  EXPECT_TRUE(poses.wait_for_seq(kBodies, kCount, 60s)) << "not every body's last pose arrived";
  // A shard that stops hands its bodies over to the others at once: not the kill's doing.
  const auto stopping = std::chrono::steady_clock::now();
  for (int k : {0, 2}) EXPECT_EQ(shards[static_cast<std::size_t>(k)].stop(15s), 0);
  for (int k : {1, 3}) {
    const std::string log = read_text(scratch_.path("shard-h" + std::to_string(k) + ".log"));
    EXPECT_NE(log.find("members [shard-h1,shard-h3]"), std::string::npos) << log;
  }

  const std::vector<PosesByWriter::Pose> got = poses.poses();
  ASSERT_FALSE(got.empty());
  {  // what was received, by writer, for a failure's post-mortem (DUALPOSE_KEEP_SCRATCH=1)
    std::ofstream out(scratch_.path("received.txt"));
    for (const auto& p : got)
      out << dds::key_view(p.msg.body) << ' ' << p.msg.seq << ' ' << p.writer << ' '
          << std::chrono::duration<double>(p.arrival - killed).count() << ' ' << p.msg.pose.real.w << '\n';
  }
  // Exactly one publisher per body: before the kill, and from a lease (and a margin for a shared
  // 2-core machine) after it. In between the killed shard's bodies may have none.
  const auto settled = killed + std::chrono::milliseconds(static_cast<int>(kLease * 1e3) + 400);
  const auto before = writers_by_body(got, {}, killed), after = writers_by_body(got, settled, stopping);
  EXPECT_EQ(all_writers(before).size(), 3u);
  EXPECT_EQ(all_writers(after).size(), 2u);
  EXPECT_EQ(before.size(), static_cast<std::size_t>(kBodies));
  EXPECT_EQ(after.size(), static_cast<std::size_t>(kBodies));
  std::size_t two_before = 0, two_after = 0, moved = 0;
  for (const auto& [body, w] : before) two_before += w.size() != 1;
  for (const auto& [body, w] : after) {
    two_after += w.size() != 1;
    const auto b = before.find(body);
    moved += b != before.end() && b->second != w;
  }
  EXPECT_EQ(two_before, 0u) << "bodies with more than one publisher before the kill";
  EXPECT_EQ(two_after, 0u) << "bodies with more than one publisher after the lease";
  // The killed shard's third moved, and only it (rendezvous hashing: the survivors keep theirs).
  EXPECT_GT(moved, static_cast<std::size_t>(kBodies) / 5);
  EXPECT_LT(moved, static_cast<std::size_t>(kBodies) / 2);
  std::cout << "bodies moved by the kill: " << moved << " of " << kBodies << '\n';
  // The failover gap: from the kill to the first pose of a moved body from its new owner.
  std::optional<std::chrono::steady_clock::time_point> first_heir_pose;
  for (const auto& p : got) {
    if (p.arrival < killed) continue;
    const auto b = before.find(std::string(dds::key_view(p.msg.body)));
    if (b != before.end() && b->second.count(p.writer) == 0 && (!first_heir_pose || p.arrival < *first_heir_pose))
      first_heir_pose = p.arrival;
  }
  ASSERT_TRUE(first_heir_pose.has_value());
  const double gap_ms = std::chrono::duration<double, std::milli>(*first_heir_pose - killed).count();
  std::cout << "shard_failover_gap_ms=" << gap_ms << '\n';
  ::testing::Test::RecordProperty("shard_failover_gap_ms", std::to_string(gap_ms));
  // Detection takes up to the lease after the last assertion; then the survivors' main loops, on
  // a machine shared with a sender, this test and (in CI) other tests: a second of margin.
  EXPECT_LT(gap_ms, kLease * 1e3 + 1000.0);

  std::size_t samples = 0;
  const std::string integrated = integrate_recorded(recorder, scratch_, child_env_, samples);
  ASSERT_EQ(samples, static_cast<std::size_t>(kBodies) * kCount);
  expect_every_pose_and_the_last(got, integrated, 1e-12);
}

}  // namespace
}  // namespace dualpose::it
