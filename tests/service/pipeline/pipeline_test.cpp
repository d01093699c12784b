// The receive pipeline without a network: registry, rejections by reason, publication to the
// sinks, no allocation per sample once a body is known, the latency histogram.
#include "pipeline/pipeline.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <new>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

// Counts heap allocations of the whole test binary, to check the hot path makes none. GCC's
// -Wmismatched-new-delete cannot see that this operator new is malloc-based.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
static std::atomic<std::size_t> g_allocations{0};
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace dualpose;
using namespace dualpose::service;

namespace {

/// Records the last update; preallocated, so recording allocates nothing.
struct FakeSink final : PoseSink {
  int calls = 0;
  std::string last_body;
  std::int64_t last_stamp = 0;
  std::uint64_t last_seq = 0;
  DualQuaternion last_pose{};
  std::vector<std::pair<std::string, Leave>> forgotten;
  FakeSink() { last_body.reserve(64); }
  void forget(const BodyName& body, Leave how) noexcept override { forgotten.emplace_back(body.view(), how); }
  PublishCount publish(const PoseUpdate& u) noexcept override {
    ++calls;
    last_body.assign(u.body.view());
    last_stamp = u.stamp_ns;
    last_seq = u.seq;
    last_pose = u.pose.dual_quaternion();
    return {3, 0};
  }
};

constexpr std::int64_t kSecond = 1'000'000'000;  // the reject log's interval, ns

TwistSample sample(std::int64_t k) {
  return TwistSample{1'000'000 * k, static_cast<std::uint64_t>(k), Frame::Space,
                     DualVector{Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(1, 0, 0)}};
}

// The registry (and so the pipeline) keeps a reference to the integrator configuration: a
// temporary does not compile.
static_assert(std::is_constructible_v<Registry, const IntegratorConfig&, const HistoryConfig&, std::uint32_t>);
static_assert(!std::is_constructible_v<Registry, IntegratorConfig, const HistoryConfig&, std::uint32_t>);
static_assert(!std::is_constructible_v<Registry, IntegratorConfig&&, const HistoryConfig&, std::uint32_t>);
static_assert(!std::is_constructible_v<Registry, const IntegratorConfig&&, const HistoryConfig&, std::uint32_t>);
static_assert(!std::is_constructible_v<Registry, const IntegratorConfig&, HistoryConfig, std::uint32_t>);
template <class Config, class History = const HistoryConfig&>
constexpr bool kPipelineFrom = std::is_constructible_v<Pipeline, Config, History, std::uint32_t, std::vector<PoseSink*>,
                                                       std::shared_ptr<spdlog::logger>, std::int64_t>;
static_assert(kPipelineFrom<const IntegratorConfig&>);
static_assert(!kPipelineFrom<IntegratorConfig>);
static_assert(!kPipelineFrom<IntegratorConfig&&>);
static_assert(!kPipelineFrom<const IntegratorConfig&&>);
static_assert(!kPipelineFrom<const IntegratorConfig&, HistoryConfig>);

struct PipelineTest : ::testing::Test {
  IntegratorConfig config;
  HistoryConfig history;
  FakeSink sink;
  Pipeline pipeline{config,
                    history,
                    2,
                    {&sink},
                    std::make_shared<spdlog::logger>("null", std::make_shared<spdlog::sinks::null_sink_mt>()),
                    kSecond};
  std::uint64_t rejected(std::size_t s) { return pipeline.stats().rejected[s].load(); }
};

TEST_F(PipelineTest, FirstSamplePublishesTheInitialPoseThenIntegrates) {
  pipeline.on_twist("arm", sample(1), steady_ns());
  EXPECT_EQ(sink.calls, 1);
  EXPECT_EQ(sink.last_body, "arm");
  EXPECT_EQ(sink.last_seq, 1u);
  EXPECT_EQ(sink.last_stamp, 1'000'000);
  EXPECT_EQ(sink.last_pose.real.w(), 1.0);
  BodyIntegrator offline(config);
  offline.push(sample(1));
  for (int k = 2; k <= 10; ++k) {
    pipeline.on_twist("arm", sample(k), steady_ns());
    offline.push(sample(k));
  }
  EXPECT_EQ(sink.calls, 10);
  EXPECT_EQ(sink.last_pose.real.coeffs(), offline.pose().dual_quaternion().real.coeffs());
  EXPECT_EQ(sink.last_pose.dual.coeffs(), offline.pose().dual_quaternion().dual.coeffs());
  EXPECT_EQ(pipeline.stats().poses_published.load(), 30u);
  EXPECT_EQ(pipeline.stats().twists_received.load(), 10u);
  EXPECT_EQ(pipeline.bodies(), 1u);
}

TEST_F(PipelineTest, RejectionsAreCountedByReasonAndPublishNothing) {
  pipeline.on_twist("arm", sample(5), steady_ns());
  pipeline.on_twist("arm", sample(4), steady_ns());  // stamp before the last
  pipeline.on_twist("", sample(6), steady_ns());
  TwistSample nan = sample(7);
  nan.twist.primal.x() = std::nan("");
  pipeline.on_twist("arm", nan, steady_ns());
  pipeline.on_undecodable("arm", 8, slot(Reject::BadFrame));
  EXPECT_EQ(sink.calls, 1);
  EXPECT_EQ(rejected(slot(SampleStatus::StampNotAfterLast)), 1u);
  EXPECT_EQ(rejected(slot(SampleStatus::NonFinite)), 1u);
  EXPECT_EQ(rejected(slot(Reject::EmptyBody)), 1u);
  EXPECT_EQ(rejected(slot(Reject::BadFrame)), 1u);
  EXPECT_EQ(pipeline.stats().twists_rejected.load(), 4u);
  EXPECT_EQ(pipeline.stats().twists_received.load(), 5u);
  EXPECT_STREQ(slot_name(slot(Reject::TooManyBodies)), "too_many_bodies");
  EXPECT_STREQ(slot_name(slot(SampleStatus::StampNotAfterLast)), "stamp_not_after_last");
}

TEST_F(PipelineTest, BodiesBeyondTheLimitAreRefused) {
  pipeline.on_twist("a", sample(1), steady_ns());
  pipeline.on_twist("b", sample(1), steady_ns());
  pipeline.on_twist("c", sample(1), steady_ns());
  EXPECT_EQ(pipeline.bodies(), 2u);
  EXPECT_EQ(rejected(slot(Reject::TooManyBodies)), 1u);
  std::vector<std::string> seen;
  pipeline.for_each_pose([&](const PoseUpdate& u) { seen.emplace_back(u.body.view()); });
  EXPECT_EQ(seen, (std::vector<std::string>{"a", "b"}));
}

// Regression: an over-long name was counted as too_many_bodies.
TEST_F(PipelineTest, AnOverLongBodyNameHasItsOwnReason) {
  const std::string longest(wire::kMaxNameBytes, 'n'), too_long(wire::kMaxNameBytes + 1, 'n');
  pipeline.on_twist(too_long, sample(1), steady_ns());
  pipeline.on_twist(std::string(1000, 'n'), sample(1), steady_ns());
  EXPECT_EQ(rejected(slot(Reject::BodyTooLong)), 2u);
  EXPECT_EQ(rejected(slot(Reject::TooManyBodies)), 0u);
  EXPECT_EQ(pipeline.bodies(), 0u);
  pipeline.on_twist(longest, sample(1), steady_ns());
  EXPECT_EQ(sink.calls, 1);
  EXPECT_EQ(sink.last_body, longest);
  EXPECT_EQ(pipeline.stats().twists_rejected.load(), 2u);
  EXPECT_STREQ(slot_name(slot(Reject::BodyTooLong)), "body_too_long");
}

TEST(RejectSlots, EveryReasonHasItsOwnSlotAndName) {
  std::set<std::string> names;
  for (std::size_t s = 0; s < kRejectSlots; ++s) EXPECT_TRUE(names.insert(slot_name(s)).second) << slot_name(s);
  EXPECT_EQ(names.count("?"), 0u);
  EXPECT_EQ(slot(SampleStatus::NonFinite), static_cast<std::size_t>(SampleStatus::NonFinite));
  EXPECT_EQ(slot(Reject::BadFrame), kEnumCount<SampleStatus>);
  EXPECT_EQ(slot(Reject::StampBeforeEpoch), kRejectSlots - 1);
}

// Regression: the status log printed "p50=nanus" for a period without samples.
TEST(StatusLog, ALatencyOfAnEmptyPeriodIsNotANumberPrintedAsNan) {
  EXPECT_EQ(latency_text(std::nan("")), "n/a");
  EXPECT_EQ(latency_text(LatencyHistogram::quantile({}, {}, 0.5) * 1e-3), "n/a");
  EXPECT_EQ(latency_text(12.34), "12.3us");
  EXPECT_EQ(latency_text(0.0), "0.0us");
}

TEST_F(PipelineTest, KnownBodyAllocatesNothingPerSample) {
  const std::string long_name(63, 'x');  // beyond any small-string buffer
  pipeline.on_twist(long_name, sample(1), steady_ns());
  pipeline.on_twist(long_name, sample(2), steady_ns());
  const std::size_t before = g_allocations.load();
  for (int k = 3; k < 1000; ++k) pipeline.on_twist(long_name, sample(k), steady_ns());
  EXPECT_EQ(g_allocations.load(), before);
  EXPECT_EQ(sink.calls, 999);
}

// A new DDS writer of a body (another source id, seq from 1, stamps forward) starts a new session
// at once; LCM's unknown writer with a seq that starts over takes over at its third sample.
TEST_F(PipelineTest, NewWriterStartsASessionAndUnknownWriterTakesOver) {
  for (int k = 1; k <= 5; ++k) pipeline.on_twist("w", sample(k), steady_ns(), 11);
  TwistSample again = sample(6);
  again.seq = 1;
  pipeline.on_twist("w", again, steady_ns(), 22);
  EXPECT_EQ(sink.calls, 6);
  EXPECT_EQ(sink.last_seq, 1u);
  EXPECT_EQ(pipeline.stats().session_restarts.load(), 1u);
  for (int k = 1; k <= 5; ++k) pipeline.on_twist("u", sample(k), steady_ns());
  for (int k = 6; k <= 8; ++k) {
    TwistSample s = sample(k);
    s.seq = static_cast<std::uint64_t>(k - 5);
    pipeline.on_twist("u", s, steady_ns());
  }
  EXPECT_EQ(rejected(slot(SampleStatus::SeqNotIncreasing)), 2u);
  EXPECT_EQ(pipeline.stats().session_restarts.load(), 2u);
  EXPECT_EQ(sink.last_seq, 3u);
  EXPECT_EQ(sink.calls, 6 + 5 + 1);
}

// Set pose: counted by outcome, the corrected pose published at once (not for a body not started).
TEST_F(PipelineTest, SetPoseIsCountedAndPublished) {
  const Pose p = Pose::from_rotation_position(Eigen::Quaterniond(0, 0, 1, 0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(pipeline.on_set_pose("s", 0, p), SetPoseStatus::Started);
  EXPECT_EQ(sink.calls, 0);
  pipeline.on_twist("s", sample(1), steady_ns());
  EXPECT_EQ(sink.last_pose.real.coeffs(), p.dual_quaternion().real.coeffs());
  for (int k = 2; k <= 20; ++k) pipeline.on_twist("s", sample(k), steady_ns());
  EXPECT_EQ(pipeline.on_set_pose("s", 25'000'000, p), SetPoseStatus::Applied);
  EXPECT_EQ(sink.calls, 21);
  EXPECT_EQ(sink.last_stamp, 25'000'000);
  EXPECT_EQ(pipeline.on_set_pose("s", 10'500'000, p), SetPoseStatus::Rewound);
  EXPECT_EQ(sink.calls, 22);
  for (int k = 26; k <= 800; ++k) pipeline.on_twist("s", sample(k), steady_ns());  // 0.5 s of history
  EXPECT_EQ(pipeline.on_set_pose("s", 2'000'000, p), SetPoseStatus::TooOld);
  DualQuaternion bad = p.dual_quaternion();
  bad.real.w() = 2.0;
  EXPECT_EQ(pipeline.on_set_pose("s", 900'000'000, bad), SetPoseStatus::NotUnit);
  bad.real.w() = std::nan("");
  EXPECT_EQ(pipeline.on_set_pose("s", 900'000'000, bad), SetPoseStatus::NonFinite);
  EXPECT_EQ(pipeline.on_set_pose("", 900'000'000, p), std::nullopt);
  EXPECT_EQ(sink.calls, 22 + 775);
  const auto n = [&](SetPoseStatus k) { return pipeline.stats().set_pose[static_cast<std::size_t>(k)].load(); };
  EXPECT_EQ(n(SetPoseStatus::Started), 1u);
  EXPECT_EQ(n(SetPoseStatus::Applied), 1u);
  EXPECT_EQ(n(SetPoseStatus::Rewound), 1u);
  EXPECT_EQ(n(SetPoseStatus::TooOld), 1u);
  EXPECT_EQ(n(SetPoseStatus::NotUnit), 1u);
  EXPECT_EQ(n(SetPoseStatus::NonFinite), 1u);
  EXPECT_EQ(pipeline.stats().set_pose_bad_input.load(), 1u);
}

/// Writes down what the pipeline taps, in order ("twist arm 3", "set_pose arm 25000000").
struct ListTap final : SampleTap {
  std::vector<std::string> seen;
  std::vector<DualQuaternion> poses;
  void twist(const BodyName& body, const TwistArrival& t) noexcept override {
    seen.push_back("twist " + std::string(body.view()) + " " + std::to_string(t.sample.seq));
  }
  void set_pose(const BodyName& body, std::int64_t stamp_ns, const Pose& pose) noexcept override {
    seen.push_back("set_pose " + std::string(body.view()) + " " + std::to_string(stamp_ns));
    poses.push_back(pose.raw());
  }
};

/// Skips every sample of body "elsewhere" (another shard's, say).
struct SkipElsewhere final : Admission {
  Verdict admit_twist(std::string_view body, const TwistArrival&, Body, BodySeed&) noexcept override {
    return body == "elsewhere" ? Verdict::Skip : Verdict::Integrate;
  }
  Verdict admit_set_pose(std::string_view body, Body, BodySeed&) noexcept override {
    return body == "elsewhere" ? Verdict::Skip : Verdict::Integrate;
  }
};

// The tap sees each sample handed to a body's timeline, in order, whatever the timeline says of
// it (a stale twist, a set pose too old: integrate over the tapped samples rejects them alike);
// not a sample refused before a timeline (a bad name, no room for a new body, a pose that is not
// a unit dual quaternion, an admission's skip), and the set pose as the sender sent it.
TEST_F(PipelineTest, TheTapSeesWhatReachesATimelineInOrder) {
  SkipElsewhere admission;
  Pipeline p(config, history, 2, {&sink},
             std::make_shared<spdlog::logger>("null", std::make_shared<spdlog::sinks::null_sink_mt>()), kSecond,
             &admission);
  ListTap tap;
  p.set_tap(&tap);
  p.on_twist("arm", sample(2), steady_ns());
  p.on_twist("arm", sample(1), steady_ns());  // stamp not after the last: rejected by the timeline
  p.on_twist("", sample(3), steady_ns());
  p.on_twist("elsewhere", sample(3), steady_ns());
  p.on_twist("tool", sample(3), steady_ns());
  p.on_twist("third", sample(3), steady_ns());  // a third body, two allowed
  // The sign as sent: the service takes a set pose as it is (Pose::raw), so must the recording.
  const Pose turned = Pose::from_rotation_position(Eigen::Quaterniond(-0.6, 0, 0.8, 0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(p.on_set_pose("arm", 25'000'000, turned.raw()), SetPoseStatus::Applied);
  DualQuaternion not_unit = turned.raw();
  not_unit.real.w() = 2.0;
  EXPECT_EQ(p.on_set_pose("arm", 26'000'000, not_unit), SetPoseStatus::NotUnit);
  EXPECT_EQ(p.on_set_pose("elsewhere", 26'000'000, turned), std::nullopt);
  p.on_twist("arm", sample(30), steady_ns());
  EXPECT_EQ(tap.seen, (std::vector<std::string>{"twist arm 2", "twist arm 1", "twist tool 3", "set_pose arm 25000000",
                                                "twist arm 30"}));
  ASSERT_EQ(tap.poses.size(), 1u);
  EXPECT_EQ(tap.poses[0].real.coeffs(), turned.raw().real.coeffs());
  EXPECT_EQ(tap.poses[0].dual.coeffs(), turned.raw().dual.coeffs());
}

// The shared API of checkpoints and state sync: every body's state out of one pipeline and into
// another; both then publish the same bits for the same samples.
TEST_F(PipelineTest, StatesRestoreIntoAnotherPipeline) {
  for (int k = 1; k <= 30; ++k) pipeline.on_twist(k % 2 ? "a" : "b", sample(k), steady_ns());
  FakeSink other_sink;
  Pipeline other{config,
                 history,
                 2,
                 {&other_sink},
                 std::make_shared<spdlog::logger>("null", std::make_shared<spdlog::sinks::null_sink_mt>()),
                 kSecond};
  const std::vector<NamedState> states = pipeline.snapshot();
  ASSERT_EQ(states.size(), 2u);
  for (const NamedState& s : states) EXPECT_EQ(other.restore(s.body, s.state), RestoreStatus::Restored);
  EXPECT_EQ(other.restore("c", TimelineSnapshot{}), std::nullopt);  // full: two bodies at most
  for (int k = 31; k <= 40; ++k) {
    pipeline.on_twist("a", sample(k), steady_ns());
    other.on_twist("a", sample(k), steady_ns());
    EXPECT_EQ(other_sink.last_pose.real.coeffs(), sink.last_pose.real.coeffs());
    EXPECT_EQ(other_sink.last_pose.dual.coeffs(), sink.last_pose.dual.coeffs());
  }
}

TEST(LatencyHistogram, BucketsAreWithin3Percent) {
  for (std::uint64_t ns : {0ull, 1ull, 31ull, 32ull, 33ull, 100ull, 1000ull, 36'000ull, 123'456'789ull, 1ull << 40}) {
    const double v = LatencyHistogram::value(LatencyHistogram::index(ns));
    EXPECT_NEAR(v, static_cast<double>(ns), 0.5 + 0.03 * static_cast<double>(ns)) << ns;
  }
  EXPECT_EQ(LatencyHistogram::index(~0ull), LatencyHistogram::kBuckets - 1);
  for (std::size_t i = 1; i < LatencyHistogram::kBuckets; ++i)
    EXPECT_LT(LatencyHistogram::value(i - 1), LatencyHistogram::value(i));
}

TEST(LatencyHistogram, QuantilesOfAWindow) {
  LatencyHistogram h;
  LatencyHistogram::Snapshot a{}, b{};
  h.snapshot(a);
  EXPECT_TRUE(std::isnan(LatencyHistogram::quantile(a, a, 0.5)));
  for (int i = 1; i <= 1000; ++i) h.record(static_cast<std::uint64_t>(i) * 1000);  // 1..1000 us
  h.snapshot(b);
  EXPECT_NEAR(LatencyHistogram::quantile(b, a, 0.50), 500e3, 0.03 * 500e3);
  EXPECT_NEAR(LatencyHistogram::quantile(b, a, 0.99), 990e3, 0.03 * 990e3);
}

}  // namespace

namespace {
struct RegistryTest : ::testing::Test {
  IntegratorConfig config;
  HistoryConfig history;  // 0.5 s of history: a started body holds pool blocks
  Registry registry{config, history, 4};
  /// Pushes a few samples so that the body has history in the pool.
  void start(BodyEntry& b) {
    for (int k = 1; k <= 3; ++k) ASSERT_TRUE(accepted(b.timeline.push(sample(k)).status));
  }
  std::vector<std::string> visited() {
    std::vector<std::string> names;
    registry.for_each([&](const BodyEntry& b) { names.emplace_back(b.name.view()); });
    return names;
  }
};
}  // namespace

TEST_F(RegistryTest, RemoveFreesTheSlotForTheNextBodyAndKeepsTheOthersInPlace) {
  BodyEntry* a = registry.find_or_add("a");
  BodyEntry* b = registry.find_or_add("b");
  BodyEntry* c = registry.find_or_add("c");
  start(*a), start(*b), start(*c);
  const std::uint32_t blocks = registry.history_pool().in_use();
  ASSERT_GT(blocks, 0u);
  ASSERT_EQ(blocks % 3, 0u);

  EXPECT_TRUE(registry.remove("b"));
  EXPECT_FALSE(registry.remove("b"));  // unknown now
  EXPECT_EQ(registry.find("b"), nullptr);
  EXPECT_EQ(registry.size(), 2u);
  EXPECT_EQ(registry.history_pool().in_use(), blocks / 3 * 2);  // b's blocks went back to the pool
  EXPECT_EQ(registry.find("a"), a);
  EXPECT_EQ(registry.find("c"), c);
  EXPECT_EQ(visited(), (std::vector<std::string>{"a", "c"}));  // iteration skips the free slot

  // The next body takes b's slot (no new one), starts afresh, and the others still have theirs.
  BodyEntry* d = registry.find_or_add("d");
  EXPECT_EQ(d, b);
  EXPECT_EQ(registry.slots(), 3u);
  EXPECT_FALSE(d->timeline.started());
  EXPECT_EQ(d->last_active_ns, 0);
  EXPECT_EQ(registry.find("a"), a);
  EXPECT_EQ(registry.find("c"), c);
  EXPECT_EQ(visited(), (std::vector<std::string>{"a", "d", "c"}));
  std::vector<std::string> states;
  registry.for_each_state([&](std::string_view name, const TimelineSnapshot&) { states.emplace_back(name); });
  EXPECT_EQ(states, visited());
}

TEST_F(RegistryTest, RemovedBodiesMakeRoomUnderTheLimit) {
  for (int round = 0; round < 100; ++round) {
    for (int i = 0; i < 4; ++i) {
      BodyEntry* b = registry.find_or_add(std::to_string(round * 4 + i));
      ASSERT_NE(b, nullptr) << round;
      start(*b);
    }
    EXPECT_EQ(registry.find_or_add("one-too-many"), nullptr);
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(registry.remove(std::to_string(round * 4 + i)));
  }
  EXPECT_EQ(registry.size(), 0u);
  EXPECT_EQ(registry.slots(), 4u);  // four slots, reused 100 times
  EXPECT_EQ(registry.history_pool().in_use(), 0u);
  EXPECT_EQ(visited(), std::vector<std::string>{});
}

TEST_F(RegistryTest, ALongNameIsFoundByItsOwnStorage) {
  // The index views the names in the entries: a name past std::string's small buffer must still match.
  const std::string long_name(wire::kMaxNameBytes, 'x');
  BodyEntry* b = registry.find_or_add(long_name);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(registry.find(std::string(long_name)), b);
  EXPECT_TRUE(registry.remove(long_name));
  EXPECT_EQ(registry.find(long_name), nullptr);
}

TEST_F(PipelineTest, ForgetTellsEverySinkWhyAndTheBodyStartsAfresh) {
  for (int k = 1; k <= 5; ++k) pipeline.on_twist("arm", sample(k), steady_ns());
  EXPECT_TRUE(pipeline.forget("arm", Leave::Gone));
  EXPECT_FALSE(pipeline.forget("arm", Leave::Gone));  // unknown: no sink hears of it again
  EXPECT_FALSE(pipeline.forget("never", Leave::Moved));
  pipeline.on_twist("leg", sample(1), steady_ns());
  EXPECT_TRUE(pipeline.forget("leg", Leave::Moved));
  EXPECT_EQ(sink.forgotten, (std::vector<std::pair<std::string, Leave>>{{"arm", Leave::Gone}, {"leg", Leave::Moved}}));
  EXPECT_EQ(pipeline.bodies(), 0u);

  // A returning body's first sample is like a new body's: the initial pose at its stamp, seq 10.
  pipeline.on_twist("arm", sample(10), steady_ns());
  EXPECT_EQ(sink.last_seq, 10u);
  EXPECT_EQ(sink.last_pose.real.w(), 1.0);
  EXPECT_EQ(sink.last_pose.dual.coeffs().norm(), 0.0);
  EXPECT_EQ(pipeline.stats().bodies_expired.load(), 0u);  // forget() is not expiry
}

TEST_F(PipelineTest, ExpiryForgetsOnlyBodiesIdleLongerThanTheLimitChunkByChunk) {
  pipeline.on_twist("old", sample(1), 1000);
  pipeline.on_twist("new", sample(1), 5000);
  const auto idle_before = [](std::int64_t t) { return [t](const BodyEntry& b) { return b.last_active_ns < t; }; };
  // A chunk of one slot: the first call sees only "old"'s slot.
  Pipeline::Chunk e = pipeline.forget_chunk(0, 1, Leave::Gone, idle_before(2000));
  EXPECT_EQ(e.visited, 1u);
  EXPECT_EQ(e.next, 1u);
  e = pipeline.forget_chunk(e.next, 1, Leave::Gone, idle_before(2000));
  EXPECT_EQ(e.visited, 0u);  // "new" was active at 5000, after 2000
  EXPECT_EQ(e.next, 0u);     // every slot visited
  EXPECT_EQ(sink.forgotten, (std::vector<std::pair<std::string, Leave>>{{"old", Leave::Gone}}));
  EXPECT_EQ(pipeline.stats().bodies_expired.load(), 1u);
  // A rejected twist is not activity: "new" expires by its last accepted one.
  pipeline.on_twist("new", sample(0), 9000);  // stamp before its last: rejected
  e = pipeline.forget_chunk(0, kBodiesPerChunk, Leave::Gone, idle_before(6000));
  EXPECT_EQ(e.visited, 1u);
  EXPECT_EQ(e.next, 0u);
  EXPECT_EQ(pipeline.bodies(), 0u);
  EXPECT_EQ(pipeline.stats().bodies_expired.load(), 2u);
}

TEST_F(PipelineTest, ChunkedCatchUpVisitsEveryStartedBodyOnceAndNoForgottenOne) {
  Pipeline big{config,
               history,
               3000,
               {&sink},
               std::make_shared<spdlog::logger>("null", std::make_shared<spdlog::sinks::null_sink_mt>()),
               kSecond};
  for (int i = 0; i < 2500; ++i) big.on_twist(std::to_string(i), sample(1), steady_ns());
  for (int i = 0; i < 2500; i += 7) ASSERT_TRUE(big.forget(std::to_string(i), Leave::Gone));
  struct Seen final : PoseSink {
    std::set<std::string> bodies;
    std::size_t calls = 0;
    PublishCount publish(const PoseUpdate& u) noexcept override {
      ++calls;
      bodies.emplace(u.body.view());
      return {1, 0};
    }
  } seen_sink;
  PoseSink* const sinks[] = {&seen_sink};
  std::size_t chunks = 0;
  Pipeline::Chunk c;
  do {
    c = big.catch_up_chunk(c.next, 100, sinks);
    ++chunks;
  } while (c.next != 0);
  const std::set<std::string>& seen = seen_sink.bodies;
  EXPECT_EQ(chunks, 25u);
  EXPECT_EQ(seen_sink.calls, seen.size());
  EXPECT_EQ(big.stats().catch_up_poses.load(), seen.size());
  EXPECT_EQ(seen.size(), big.bodies());
  for (int i = 0; i < 2500; ++i) EXPECT_EQ(seen.count(std::to_string(i)), i % 7 == 0 ? 0u : 1u) << i;
}

namespace {

// A sample that never came (lost, or overwritten in a keep-last reader that fell behind) is
// counted by seq: the poses after it are not those of every sample.
TEST_F(PipelineTest, SeqsMissingFromABodysStreamAreCounted) {
  pipeline.on_twist("arm", sample(1), steady_ns());
  pipeline.on_twist("arm", sample(2), steady_ns());
  pipeline.on_twist("arm", sample(5), steady_ns());  // 3 and 4 never came
  pipeline.on_twist("arm", sample(6), steady_ns());
  pipeline.on_twist("leg", sample(9), steady_ns());  // a body's first sample misses nothing
  EXPECT_EQ(pipeline.stats().seqs_missed.load(), 2u);
}

}  // namespace
