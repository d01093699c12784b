// Idle expiry (service.body_idle_s, docs/scaling.md §Idle expiry): the real dualposed over real Cyclone DDS.
// A subscriber sees an idle body disposed, a returning body starts afresh, and a fleet whose body
// names churn keeps the service's RSS flat and is never refused a body.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "dds/convert.hpp"
#include "dds/pose_subscriber.hpp"
#include "dds/qos.hpp"
#include "dds/twist_publisher.hpp"
#include "harness.hpp"
#include "service_counters.hpp"

namespace dualpose::it {
namespace {

/// VmRSS of process `pid` in bytes (0 if unreadable).
std::uint64_t rss_bytes(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
  return 0;
}

/// A reader of <prefix>pose/dual_quaternion that also sees the samples without data: per body,
/// how many poses arrived and how often its instance became NOT_ALIVE_DISPOSED.
class PoseInstances {
 public:
  explicit PoseInstances(const dds::Participant& participant)
      : reader_(participant, dds::TopicNames{}.pose(wire::PoseKind::DualQuaternion), qos()) {
    for (std::size_t i = 0; i < kBatch; ++i) ptrs_[i] = &samples_[i];
  }
  /// Takes everything available.
  void drain() {
    for (;;) {
      const dds_return_t n = dds_take(reader_.handle(), ptrs_.data(), infos_.data(), kBatch, kBatch);
      ASSERT_GE(n, 0);
      for (dds_return_t i = 0; i < n; ++i) {
        // Cyclone fills the key fields of a sample without data: the body is known either way.
        Counts& c = bodies_[std::string(dds::key_view(samples_[i].body))];
        if (infos_[i].valid_data) ++c.poses, ++poses_;
        // A dispose is an invalid sample only if no unread sample can carry the new instance
        // state: a body counts as disposed once, by whichever sample shows it first.
        if (infos_[i].instance_state == DDS_IST_NOT_ALIVE_DISPOSED && c.disposed++ == 0) ++disposed_;
      }
      if (static_cast<std::size_t>(n) < kBatch) return;
    }
  }
  struct Counts {
    std::uint64_t poses = 0;
    std::uint64_t disposed = 0;  ///< samples taken in the disposed state (one at least, if disposed)
  };
  Counts of(const std::string& body) const {
    const auto it = bodies_.find(body);
    return it == bodies_.end() ? Counts{} : it->second;
  }
  std::uint64_t poses() const { return poses_; }
  std::uint64_t disposed() const { return disposed_; }
  bool matched() const {
    dds_subscription_matched_status_t s{};
    return dds_get_subscription_matched_status(reader_.handle(), &s) == DDS_RETCODE_OK && s.current_count > 0;
  }

 private:
  /// The pose topic's QoS, but every pose kept until taken (the contract's keep-last 1 would
  /// leave one pose a body between two drains).
  static dds::Qos qos() {
    dds::Qos q = dds::pose_qos();
    q.keep_last(1000);
    return q;
  }
  static constexpr std::size_t kBatch = 256;
  dds::Reader<dualpose_msg_DualQuaternionPose> reader_;
  std::array<dualpose_msg_DualQuaternionPose, kBatch> samples_{};
  std::array<void*, kBatch> ptrs_{};
  std::array<dds_sample_info_t, kBatch> infos_{};
  std::map<std::string, Counts> bodies_;
  std::uint64_t poses_ = 0, disposed_ = 0;
};

/// The last status, once `done` holds for it or `timeout` passes.
template <class Done>
std::optional<dualpose_msg_ServiceStatus> status_when(dds::Reader<dualpose_msg_ServiceStatus>& status, Done done,
                                                      std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::optional<dualpose_msg_ServiceStatus> last;
  while (std::chrono::steady_clock::now() < deadline) {
    if (const auto s = status.wait(200ms)) last = s;
    if (last && done(*last)) break;
  }
  return last;
}

class Expiry : public ProcessTest {
 protected:
  struct Churn {
    std::uint64_t rss_ref = 0, rss_end = 0;  ///< the service's VmRSS at `reference` bodies, at the end
    double send_s = 0;
  };
  /// Bodies come and go: `n` distinct names, each kSamples twists then its instance unregistered
  /// (so that the service's twist reader frees it too), at kBodiesPerSecond: with body_idle_s 0.5
  /// and a sweep every 0.125 s, some 7 500 alive at once; max_bodies 20 000. Before them a burst of
  /// 15 000 bodies at once sets the peak (the registry's slots, Cyclone's tables keep their
  /// largest size), so that RSS later measures what churn adds, not a new peak. `poses`, if given,
  /// is a subscriber of the pose topic. Asserts what holds with or without it: every twist
  /// accepted, no too_many_bodies, every body expired.
  Churn churn(std::uint64_t n, std::uint64_t reference, dds::Participant& participant, PoseInstances* poses) {
    constexpr int kSamples = 3;
    constexpr double kBodiesPerSecond = 12'000;
    constexpr std::uint64_t kBurst = 15'000;
    Churn r;
    auto status = dds::make_status_reader(participant);
    ChildProcess service = start_service(
        {"--body-idle-s", "0.5", "--max-bodies", "20000", "--topics", "dual_quaternion", "--instance", "churn"});
    dds::TwistPublisher twists(participant);
    EXPECT_TRUE(twists.wait_for_readers(1, 20s));
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (poses != nullptr && !poses->matched() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(10ms);
    char name[32];
    const auto body = [&](std::uint64_t b) {
      std::snprintf(name, sizeof name, "churn-%llu", static_cast<unsigned long long>(b));
      for (int k = 1; k <= kSamples; ++k)
        twists.publish(
            name, TwistSample{1'000'000'000 + 1'000'000 * std::int64_t{k}, static_cast<std::uint64_t>(k), Frame::Space,
                              DualVector{Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(1, 0, 0)}});
      twists.unregister(name);
    };
    for (std::uint64_t b = 0; b < kBurst; ++b) body(n + b);  // names after the churn's
    const std::uint64_t total = (n + kBurst) * kSamples;
    std::uint64_t seen = kBurst * kSamples;
    status_when(
        status, [&](const auto& s) { return s.twists_received == seen && s.bodies == 0; }, 30s);
    const auto start = std::chrono::steady_clock::now();
    for (std::uint64_t b = 0; b < n; ++b) {
      body(b);
      if (b % 128 == 127) {
        if (poses != nullptr) poses->drain();
        std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                  std::chrono::duration<double>((b + 1) / kBodiesPerSecond)));
      }
      if (b + 1 == reference) r.rss_ref = rss_bytes(service.pid());
    }
    r.send_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_TRUE(twists.wait_for_acks(30s));
    const auto last = status_when(
        status, [&](const auto& s) { return s.twists_received == total && s.bodies == 0; }, 30s);
    r.rss_end = rss_bytes(service.pid());
    const std::string log = read_text(scratch_.path("dualposed.log"));
    EXPECT_TRUE(last.has_value());
    if (last) {
      EXPECT_EQ(last->twists_received, total) << log.substr(log.size() > 4000 ? log.size() - 4000 : 0);
      EXPECT_EQ(last->twists_rejected, 0u);  // in particular no too_many_bodies
      EXPECT_EQ(last->bodies, 0u);           // every body expired
    }
    EXPECT_EQ(log.find("too_many_bodies"), std::string::npos);
    const double mib = 1024.0 * 1024.0;
    std::cout << "churn: " << n << " bodies in " << r.send_s << " s" << (poses ? ", pose subscriber" : "")
              << "; dualposed RSS after " << reference << " bodies " << static_cast<double>(r.rss_ref) / mib
              << " MiB, after " << n << " " << static_cast<double>(r.rss_end) / mib << " MiB\n";
    RecordProperty("rss_ref_bytes", std::to_string(r.rss_ref));
    RecordProperty("rss_end_bytes", std::to_string(r.rss_end));
    EXPECT_EQ(service.stop(10s), 0);
    return r;
  }
};

// An idle body's pose instance is disposed (a subscriber sees it leave); when it comes back its
// poses are those of `dualpose integrate` over its new samples alone, as for a body never seen.
TEST_F(Expiry, AnIdleBodyIsDisposedAndAReturningOneStartsAfresh) {
  dds::Participant participant(static_cast<dds_domainid_t>(domain_));
  PoseInstances poses(participant);
  auto status = dds::make_status_reader(participant);
  ChildProcess service = start_service({"--body-idle-s", "0.3"});
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (!poses.matched() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(poses.matched());

  const std::string first = scratch_.path("first.jsonl");
  write_json_lines(first, twist_stream({"comet"}, 50, "space"));
  send_file(first, 2000.0, "send1");
  while (poses.of("comet").disposed == 0 && std::chrono::steady_clock::now() < deadline) {
    poses.drain();
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(poses.of("comet").poses, 50u);
  ASSERT_GE(poses.of("comet").disposed, 1u) << read_text(scratch_.path("dualposed.log"));
  const auto gone = status_when(
      status, [](const auto& s) { return s.bodies == 0 && s.twists_received == 50; }, 10s);
  ASSERT_TRUE(gone.has_value());
  EXPECT_EQ(gone->bodies, 0u);
  EXPECT_EQ(gone->twists_rejected, 0u);

  // Fewer samples the second time, and the same stamps: had the service kept the body, the
  // returning stream would continue its old pose (a new writer's session) and differ.
  const std::string second = scratch_.path("second.jsonl");
  write_json_lines(second, twist_stream({"comet"}, 30, "space"));
  const std::vector<Json> expected = integrate_offline(second, {"--to", "dual_quaternion"});
  ChildProcess echo = start_echo("dual_quaternion", 30, "echo");
  send_file(second, 2000.0, "send2");
  ASSERT_EQ(wait_exit(echo, 30s, "echo"), 0) << read_text(scratch_.path("echo.err"));
  const std::vector<Json> received = read_json_lines(scratch_.path("echo.out"));
  ASSERT_EQ(received.size(), expected.size());
  for (std::size_t i = 0; i < received.size(); ++i)
    expect_bitwise_equal(received[i], expected[i], "returning comet line " + std::to_string(i));
  EXPECT_NE(read_text(scratch_.path("dualposed.log")).find("idle expiry: 1 bodies"), std::string::npos);
  EXPECT_EQ(service.stop(10s), 0);
}

// Bodies come and go: N distinct names over time, at most ~10^4 alive at once,
// max_bodies 20 000: no body is refused, every twist is accepted, and the service's RSS grows by at
// most 8 MiB + 32 bytes a body from N/2 bodies to N. Measured (BENCHMARKS.md "A million bodies"):
// some 9 MB over the second 10^5 bodies of a fresh service, then ever less (14 MB from 10^5 to
// 10^6 in all), the heap and Cyclone settling, not a per-body cost; a leak of 100 bytes a body
// fails by 10 MB at N = 3x10^5 (the default) and by 50 MB in the long form,
// DUALPOSE_EXPIRY_BODIES=1000000.
TEST_F(Expiry, ChurningBodyNamesKeepRssFlatAndAreNeverRefused) {
  const char* env = std::getenv("DUALPOSE_EXPIRY_BODIES");
  const std::uint64_t n = env != nullptr ? std::strtoull(env, nullptr, 10) : 300'000;
  ASSERT_GE(n, 20'000u);
  dds::Participant participant(static_cast<dds_domainid_t>(domain_));
  const Churn r = churn(n, n / 2, participant, nullptr);
  ASSERT_GT(r.rss_ref, 0u);
  const std::uint64_t allowed = 8 * 1024 * 1024 + 32 * (n - n / 2);
  EXPECT_LE(r.rss_end, r.rss_ref + allowed) << "RSS grew from " << r.rss_ref << " to " << r.rss_end << " bytes";
}

// The same churn with a subscriber of the pose topic: it receives every pose and sees every body
// disposed. (Its RSS is printed, not bounded: with a subscriber matched, dualposed's RSS still grows
// with the bodies churned, BENCHMARKS.md "A million bodies", an open finding.)
TEST_F(Expiry, ASubscriberSeesEveryChurnedBodyLeave) {
  constexpr std::uint64_t n = 50'000;
  dds::Participant participant(static_cast<dds_domainid_t>(domain_));
  PoseInstances poses(participant);
  CountersWatcher counters(participant);
  churn(n, n / 2, participant, &poses);
  const std::uint64_t bodies = n + 15'000;  // and the burst's
  const auto drained = std::chrono::steady_clock::now() + 30s;
  while (poses.disposed() < bodies && std::chrono::steady_clock::now() < drained) {
    poses.drain();
    std::this_thread::sleep_for(20ms);
  }
  // Pose topics keep the last pose of a body: a subscriber that falls behind may skip a body's
  // earlier poses (the contract's QoS), so at least one of each body's three, and at most all, and
  // the latest poses the service republished when it matched this subscriber's reader (its
  // catch-up: bodies of the burst already there if the match reached it after they came).
  const std::optional<std::uint64_t> caught_up = counter(counters.latest("churn"), "catch_up_poses");
  ASSERT_TRUE(caught_up.has_value());
  EXPECT_GE(poses.poses(), bodies);
  EXPECT_LE(poses.poses(), bodies * 3 + *caught_up);
  EXPECT_EQ(poses.disposed(), bodies);  // every body left it
}

}  // namespace
}  // namespace dualpose::it
