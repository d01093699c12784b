// dualposed as a process, over Cyclone DDS on loopback: poses on every topic equal the
// integrator's offline result bit for bit, a late subscriber gets the latest pose, status
// arrives, SIGTERM exits 0.
#include "dds/convert.hpp"
#include "dds/pose_subscriber.hpp"
#include "dds/twist_publisher.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

using namespace dualpose;
using namespace std::chrono_literals;

namespace {

/// Skips unless inside tools/netns.sh, and points Cyclone at the loopback config.
bool network_allowed() {
  const char* ns = std::getenv("DUALPOSE_IN_NETNS");
  if (ns == nullptr || std::string(ns) != "1") return false;
  ::setenv("CYCLONEDDS_URI", "file://" DUALPOSE_SOURCE_DIR "/deploy/cyclonedds-loopback.xml", 0);
  return true;
}

class Service {
 public:
  explicit Service(std::vector<std::string> args) {
    args.insert(args.begin(), DUALPOSED_PATH);
    pid_ = ::fork();
    if (pid_ == 0) {
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }
  ~Service() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  /// SIGTERM, then the exit status.
  int stop() {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

 private:
  pid_t pid_ = -1;
};

TwistSample sample(std::int64_t k) {
  TwistSample s;
  s.stamp_ns = 1'000'000 * k;
  s.seq = static_cast<std::uint64_t>(k);
  s.frame = Frame::Space;
  s.twist =
      DualVector{Eigen::Vector3d(0.3, -0.2, 0.5 + 0.01 * static_cast<double>(k)), Eigen::Vector3d(1.0, 0.5, -0.25)};
  return s;
}

TEST(Loopback, PosesMatchOfflineIntegrationAndLateSubscriberAndShutdown) {
  if (!network_allowed()) GTEST_SKIP() << "networked: run inside tools/netns.sh";
  const std::string domain = "17";
  Service service({"--domain", domain, "--instance", "loopback-test", "--log-level", "warn"});
  const dds::Participant participant(17);
  dds::TwistPublisher pub(participant);
  dds::PoseSubscriber dq(participant, wire::PoseKind::DualQuaternion);
  dds::PoseSubscriber rod(participant, wire::PoseKind::Rodrigues);
  ASSERT_TRUE(pub.wait_for_readers(1, 10s));
  ASSERT_TRUE(dq.wait_for_writers(1, 10s));
  ASSERT_TRUE(rod.wait_for_writers(1, 10s));

  const IntegratorConfig config;  // the service's defaults
  BodyIntegrator offline(config);
  constexpr int kSamples = 50;
  for (int k = 1; k <= kSamples; ++k) {
    pub.publish("arm", sample(k));
    ASSERT_TRUE(accepted(offline.push(sample(k))));
    // When the service sees a reader matched only after a pose went out, it republishes the latest
    // pose of every body for that reader (the catch-up), which the readers matched before get too:
    // a repeat of the previous pose, never an older one.
    auto m = dq.wait(5s);
    while (m && k > 1 && dds::seq_of(*m) == static_cast<std::uint64_t>(k - 1)) m = dq.wait(5s);
    ASSERT_TRUE(m.has_value()) << "no pose for sample " << k;
    const auto& msg = std::get<dualpose_msg_DualQuaternionPose>(*m);
    EXPECT_EQ(dds::key_view(msg.body), "arm");
    EXPECT_EQ(msg.seq, static_cast<std::uint64_t>(k));
    EXPECT_EQ(msg.stamp_ns, sample(k).stamp_ns);
    const DualQuaternion want = offline.pose().dual_quaternion();
    const DualQuaternion got = dds::to_core(msg.pose);
    EXPECT_EQ(got.real.coeffs(), want.real.coeffs()) << "sample " << k;
    EXPECT_EQ(got.dual.coeffs(), want.dual.coeffs()) << "sample " << k;
  }
  // Rodrigues: orders 1 and 2, one instance each per pose (a catch-up may repeat the latest ones).
  std::vector<dds::PoseMessage> r;
  while (auto m = rod.wait(r.size() < 2u * kSamples ? 5s : 500ms)) r.push_back(*m);
  ASSERT_GE(r.size(), 2u * kSamples);
  ASSERT_LE(r.size(), 2u * kSamples + 2);
  EXPECT_EQ(std::get<dualpose_msg_RodriguesPose>(r.back()).seq, static_cast<std::uint64_t>(kSamples));

  // A late subscriber to a topic nobody read so far gets the latest pose at once.
  dds::PoseSubscriber late(participant, wire::PoseKind::Screw);
  const auto latest = late.wait(5s);
  ASSERT_TRUE(latest.has_value());
  EXPECT_EQ(dds::seq_of(*latest), static_cast<std::uint64_t>(kSamples));
  EXPECT_EQ(dds::body_of(*latest), "arm");

  // A rejected sample (seq not increasing) publishes nothing and is counted in the status.
  pub.publish("arm", TwistSample{sample(kSamples + 1).stamp_ns, 3, Frame::Space, sample(1).twist});
  auto status = dds::make_status_reader(participant);
  bool seen = false;
  for (int i = 0; i < 40 && !seen; ++i)
    if (auto s = status.wait(200ms))
      seen = dds::key_view(s->instance) == "loopback-test" && s->twists_rejected == 1 &&
             s->twists_received == kSamples + 1 && s->bodies == 1;
  EXPECT_TRUE(seen) << "status with the counts";
  EXPECT_FALSE(dq.wait(200ms).has_value());

  EXPECT_EQ(service.stop(), 0);
}

TEST(Loopback, BadConfigExitsNonZero) {
  // No network needed: the configuration is checked before DDS starts.
  const std::string cmd = std::string(DUALPOSED_PATH) + " --order 99 2>/dev/null";
  const int rc = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2);
}

}  // namespace
