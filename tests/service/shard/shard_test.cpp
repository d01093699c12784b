// Shards without a network: the owner function (rendezvous hashing: deterministic,
// balanced, ~1/N of the bodies move when a member comes or goes), the backlog of the others'
// twists, and the pipeline's take-over: a body restored from its last owner's state record plus
// the twists kept after it poses exactly as if one instance had integrated every sample.
#include "pipeline/pipeline.hpp"
#include "shard/shard_admission.hpp"
#include "state/state_topic.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>

#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

using namespace dualpose;
using namespace dualpose::service;

namespace {

std::vector<std::string> body_names(int n) {
  std::vector<std::string> out;
  for (int i = 0; i < n; ++i) out.push_back("body-" + std::to_string(i));
  return out;
}

TEST(ShardMap, EveryInstanceComputesTheSameOwnerWhateverTheOrderOfMembers) {
  const ShardMap a("x", {"x", "y", "z"}), b("y", {"z", "y", "x"}), c("z", {"y", "x", "z", "x"});
  for (const std::string& body : body_names(5000)) {
    ASSERT_EQ(a.owner_of(body), b.owner_of(body)) << body;
    ASSERT_EQ(a.owner_of(body), c.owner_of(body)) << body;
    // exactly one of them owns it
    ASSERT_EQ(int(a.owns(body)) + int(b.owns(body)) + int(c.owns(body)), 1) << body;
  }
  EXPECT_EQ(c.size(), 3u);
}

TEST(ShardMap, NoMemberOwnsNothingAndANonMemberOwnsNothing) {
  EXPECT_FALSE(ShardMap("x", {}).owns("b"));
  EXPECT_EQ(ShardMap("x", {}).owner_of("b"), "");
  EXPECT_FALSE(ShardMap("x", {"y", "z"}).owns("b"));  // before it joins
  EXPECT_TRUE(ShardMap("x", {"x"}).owns("anything"));
}

TEST(ShardMap, BodiesSpreadEvenlyAndOnlyAboutOneNthMoveWhenAMemberComesOrGoes) {
  constexpr int kBodies = 30000;
  const auto bodies = body_names(kBodies);
  std::vector<std::string> members;
  for (int i = 1; i <= 8; ++i) members.push_back("dualposed@host" + std::to_string(i));
  for (std::size_t n = 2; n <= members.size(); ++n) {
    const ShardMap before("", std::vector<std::string>(members.begin(), members.begin() + static_cast<long>(n) - 1));
    const ShardMap after("", std::vector<std::string>(members.begin(), members.begin() + static_cast<long>(n)));
    std::map<std::string, int> load;
    int moved = 0;
    for (const std::string& body : bodies) {
      const std::string owner(after.owner_of(body));
      ++load[owner];
      if (owner != before.owner_of(body)) {
        ++moved;
        // a body moves only to the newcomer, never between the others
        ASSERT_EQ(owner, members[n - 1]) << body;
      }
    }
    const double share = 1.0 / static_cast<double>(n);
    EXPECT_NEAR(moved / double(kBodies), share, 0.2 * share) << n << " members";
    for (const auto& [m, count] : load) EXPECT_NEAR(count / double(kBodies), share, 0.2 * share) << m;
  }
}

TEST(ShardBacklog, KeepsAWindowOfArrivalsBoundedPerBody) {
  ShardBacklog backlog(/*window_ns=*/1000, /*max_per_body=*/3);
  const auto twist = [](std::uint64_t seq, std::int64_t arrival) {
    return TwistArrival{TwistSample{static_cast<std::int64_t>(seq), seq, Frame::Space, DualVector{}}, kUnknownSource,
                        arrival};
  };
  for (std::uint64_t k = 1; k <= 5; ++k) backlog.keep("a", twist(k, 100 * static_cast<std::int64_t>(k)));
  backlog.keep("b", twist(1, 100));
  EXPECT_EQ(backlog.bodies(), 2u);
  EXPECT_EQ(backlog.kept(), 4u);
  EXPECT_EQ(backlog.dropped(), 2u);  // a's 1 and 2: beyond three a body
  backlog.expire("a", 1150);
  backlog.expire("b", 1150);  // b's only twist (arrival 100) is older than the window
  EXPECT_EQ(backlog.bodies(), 1u);
  const auto a = backlog.take("a");
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a.front().sample.seq, 3u);
  EXPECT_EQ(a.back().sample.seq, 5u);
  EXPECT_EQ(backlog.kept(), 0u);
  EXPECT_TRUE(backlog.take("a").empty());
}

TEST(ShardBacklog, ABoundOfZeroKeepsNothing) {
  ShardBacklog backlog(/*window_ns=*/1000, /*max_per_body=*/0);
  backlog.keep("a", TwistArrival{TwistSample{1, 1, Frame::Space, DualVector{}}, kUnknownSource, 100});
  EXPECT_EQ(backlog.kept(), 0u);
  EXPECT_EQ(backlog.dropped(), 1u);
  EXPECT_EQ(backlog.bodies(), 0u);
  EXPECT_EQ(backlog.find("a"), nullptr);
}

struct LastPose final : PoseSink {
  std::map<std::string, std::pair<std::uint64_t, DualQuaternion>> last;
  std::vector<std::pair<std::string, Leave>> forgotten;
  PublishCount publish(const PoseUpdate& u) noexcept override {
    last[std::string(u.body.view())] = {u.seq, u.pose.dual_quaternion()};
    return {1, 0};
  }
  void forget(const BodyName& body, Leave how) noexcept override { forgotten.emplace_back(body.view(), how); }
};

TwistSample coning(std::uint64_t k) {
  const double t = 0.01 * static_cast<double>(k);
  return TwistSample{static_cast<std::int64_t>(10'000'000 * k), k, Frame::Body,
                     DualVector{Eigen::Vector3d(0.3, std::cos(3 * t), std::sin(3 * t)), Eigen::Vector3d(0.5, 0, 0.1)}};
}

constexpr std::int64_t kSecond = 1'000'000'000;
constexpr std::int64_t kForever = 1'000'000'000'000;  // a backlog window no test reaches

struct ShardedPipelines : ::testing::Test {
  IntegratorConfig config;
  HistoryConfig history;
  std::shared_ptr<spdlog::logger> log =
      std::make_shared<spdlog::logger>("null", std::make_shared<spdlog::sinks::null_sink_mt>());
  std::map<std::string, NamedState> records;  // what the dead one wrote on the state topic
  /// The state record, through its wire form (to_wire/from_wire), as a shard's reader gets it.
  ShardAdmission::Mirror mirror = [this](std::string_view body) -> std::optional<TimelineSnapshot> {
    const auto it = records.find(std::string(body));
    if (it == records.end()) return std::nullopt;
    dualpose_msg_BodyStateRecord msg{};
    EXPECT_TRUE(to_wire(it->second, msg));
    NamedState back;
    EXPECT_EQ(from_wire(msg, back), nullptr);
    return back.state;
  };
  ShardAdmission dead_shard{ShardMap("dead", {"dead", "heir"}), ShardBacklog(kForever, 1 << 16), 0, {}, log};
  ShardAdmission heir_shard{ShardMap("heir", {"dead", "heir"}), ShardBacklog(kForever, 1 << 16), 0, mirror, log};
  LastPose alone_sink, dead_sink, heir_sink;
  Pipeline alone{config, history, 100, {&alone_sink}, log, kSecond};             // one instance, every sample
  Pipeline dead{config, history, 100, {&dead_sink}, log, kSecond, &dead_shard};  // the owner that is killed
  Pipeline heir{config, history, 100, {&heir_sink}, log, kSecond, &heir_shard};  // the one that inherits

  /// A body the dead instance owns under {dead, heir}.
  std::string dead_body() const {
    for (const std::string& b : body_names(100))
      if (ShardMap("dead", {"dead", "heir"}).owns(b)) return b;
    return {};
  }
  void write_records() {
    for (const NamedState& s : dead.snapshot()) records[s.body] = s;
  }
  void send(const std::string& body, std::uint64_t k, bool dead_alive = true) {
    // One writer, the same SourceId in every process (writer_id of its GUID).
    constexpr SourceId kWriter = 0x5eed;
    alone.on_twist(body, coning(k), steady_ns(), kWriter);
    if (dead_alive) dead.on_twist(body, coning(k), steady_ns(), kWriter);
    heir.on_twist(body, coning(k), steady_ns(), kWriter);
  }
};

TEST_F(ShardedPipelines, AnHeirContinuesFromTheRecordAndTheTwistsAfterItBitForBit) {
  const std::string body = dead_body();
  ASSERT_FALSE(body.empty());
  for (std::uint64_t k = 1; k <= 40; ++k) {
    send(body, k);
    if (k % 7 == 0) write_records();  // a state period
  }
  EXPECT_TRUE(heir_sink.last.empty());  // not its body: kept, not integrated, not published
  EXPECT_EQ(heir_shard.stats().twists_kept.load(), 40u);
  // The dead one's last record is at seq 35; 36..40 are only in the heir's backlog.
  const Rebalance r = rebalance(heir, heir_shard, ShardMap("heir", {"heir"}));
  EXPECT_EQ(r.taken, 1u);
  EXPECT_EQ(heir_shard.stats().bodies_restored.load(), 1u);
  ASSERT_EQ(heir_sink.last.count(body), 1u);
  EXPECT_EQ(heir_sink.last[body].first, 40u);  // published at once, at the last seq
  EXPECT_EQ(heir_sink.last[body].second.real.coeffs(), alone_sink.last[body].second.real.coeffs());
  EXPECT_EQ(heir_sink.last[body].second.dual.coeffs(), alone_sink.last[body].second.dual.coeffs());
  for (std::uint64_t k = 41; k <= 60; ++k) {
    send(body, k, /*dead_alive=*/false);
    ASSERT_EQ(heir_sink.last[body].first, k);
    ASSERT_EQ(heir_sink.last[body].second.real.coeffs(), alone_sink.last[body].second.real.coeffs()) << k;
    ASSERT_EQ(heir_sink.last[body].second.dual.coeffs(), alone_sink.last[body].second.dual.coeffs()) << k;
  }
}

TEST_F(ShardedPipelines, AMemberThatLosesABodyForgetsItAsMoved) {
  const std::string body = dead_body();
  for (std::uint64_t k = 1; k <= 5; ++k) send(body, k);
  EXPECT_EQ(dead.bodies(), 1u);
  // A newcomer that wins the body: pick a member name under which "dead" no longer owns it.
  std::string winner;
  for (int i = 0; i < 1000 && winner.empty(); ++i) {
    const std::string name = "new-" + std::to_string(i);
    if (ShardMap("dead", {"dead", "heir", name}).owner_of(body) == name) winner = name;
  }
  ASSERT_FALSE(winner.empty());
  const Rebalance r = rebalance(dead, dead_shard, ShardMap("dead", {"dead", "heir", winner}));
  EXPECT_EQ(r.moved_out, 1u);
  EXPECT_EQ(dead.bodies(), 0u);
  ASSERT_EQ(dead_sink.forgotten.size(), 1u);
  EXPECT_EQ(dead_sink.forgotten[0].first, body);
  EXPECT_EQ(dead_sink.forgotten[0].second, Leave::Moved);
  // Its twists are kept from now on (it may inherit the body again).
  send(body, 6);
  EXPECT_EQ(dead_shard.stats().twists_kept.load(), 1u);
}

TEST_F(ShardedPipelines, BeforeJoiningAnInstanceOwnsNothingAndReplaysItsBacklogWhenItJoinsAlone) {
  ShardAdmission joining{ShardMap("solo", {}), ShardBacklog(kForever, 1 << 16), 0, {}, log};
  LastPose sink;
  Pipeline solo{config, history, 100, {&sink}, log, kSecond, &joining};
  for (std::uint64_t k = 1; k <= 12; ++k) {
    alone.on_twist("x", coning(k), steady_ns());
    solo.on_twist("x", coning(k), steady_ns());
  }
  EXPECT_TRUE(sink.last.empty());
  EXPECT_EQ(rebalance(solo, joining, ShardMap("solo", {"solo"})).taken, 1u);
  EXPECT_EQ(sink.last["x"].first, 12u);
  EXPECT_EQ(sink.last["x"].second.real.coeffs(), alone_sink.last["x"].second.real.coeffs());
  EXPECT_EQ(sink.last["x"].second.dual.coeffs(), alone_sink.last["x"].second.dual.coeffs());
}

TEST_F(ShardedPipelines, AnHeirWaitsForAStateRecordThatReachesBackToItsOldestKeptTwist) {
  // An heir that kept only the last 5 twists of the body, and no record has come yet.
  ShardAdmission short_memory{ShardMap("heir", {"dead", "heir"}), ShardBacklog(kForever, 5),
                              /*adopt_wait_ns=*/60'000'000'000, mirror, log};
  LastPose sink;
  Pipeline late{config, history, 100, {&sink}, log, kSecond, &short_memory};
  const std::string body = dead_body();
  for (std::uint64_t k = 1; k <= 20; ++k) {
    send(body, k);
    late.on_twist(body, coning(k), steady_ns());
  }
  const Rebalance r = rebalance(late, short_memory, ShardMap("heir", {"heir"}));
  EXPECT_EQ(r.taken, 0u);
  EXPECT_EQ(r.waiting, 1u);
  // A twist meanwhile is kept, not integrated from a wrong start.
  alone.on_twist(body, coning(21), steady_ns());
  late.on_twist(body, coning(21), steady_ns());
  EXPECT_TRUE(sink.last.empty());
  EXPECT_EQ(late.take_over(short_memory.waiting(), steady_ns()), 0u);
  write_records();  // the dead one's record at seq 20 comes: 21 is kept
  EXPECT_EQ(late.take_over(short_memory.waiting(), steady_ns()), 1u);
  EXPECT_EQ(short_memory.stats().gaps.load(), 0u);
  ASSERT_EQ(sink.last[body].first, 21u);
  EXPECT_EQ(sink.last[body].second.real.coeffs(), alone_sink.last[body].second.real.coeffs());
  EXPECT_EQ(sink.last[body].second.dual.coeffs(), alone_sink.last[body].second.dual.coeffs());
}

TEST_F(ShardedPipelines, AnHeirWhoseRecordNeverComesStartsFromWhatItKeptAfterTheWaitAndCountsTheGap) {
  // Joined alone, but the twists it kept start at seq 6 (it keeps 5): a body that lived elsewhere.
  ShardAdmission short_memory{ShardMap("heir", {"dead"}), ShardBacklog(kForever, 5), /*adopt_wait_ns=*/0,
                              [](std::string_view) { return std::optional<TimelineSnapshot>{}; }, log};
  LastPose sink;
  Pipeline late{config, history, 100, {&sink}, log, kSecond, &short_memory};
  for (std::uint64_t k = 1; k <= 10; ++k) late.on_twist("b", coning(k), steady_ns());
  const Rebalance r = rebalance(late, short_memory, ShardMap("heir", {"heir"}));
  EXPECT_EQ(r.taken, 1u);
  EXPECT_EQ(short_memory.stats().gaps.load(), 1u);
  EXPECT_EQ(sink.last["b"].first, 10u);
}

TEST_F(ShardedPipelines, AFullRegistryRefusesAnOwnedBodyItDoesNotWaitFor) {
  ShardAdmission owner{ShardMap("me", {"me"}), ShardBacklog(kForever, 1 << 16), 0, {}, log};
  LastPose sink;
  Pipeline full{config, history, 1, {&sink}, log, kSecond, &owner};  // room for one body
  full.on_twist("a", coning(1), steady_ns());
  full.on_twist("b", coning(1), steady_ns());
  EXPECT_EQ(full.stats().rejected[slot(Reject::TooManyBodies)].load(), 1u);
  EXPECT_EQ(owner.stats().twists_kept.load(), 0u);  // refused, not kept
}

}  // namespace
