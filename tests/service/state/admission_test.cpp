// The state's admissions in front of a pipeline, without a network: a standby integrates every
// sample and publishes nothing, whatever the moment a reader comes, catch-ups included, until it
// takes over and catches every sink up (the gate used to be checked, then the catch-up published
// through ungated sinks: a reader that matched between the two made a standby publish); the replay
// filter skips what a restored state holds for every transport alike.
#include "pipeline/catch_up.hpp"
#include "pipeline/pipeline.hpp"
#include "state/replay_filter.hpp"
#include "state/standby_gate.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>

#include <atomic>
#include <memory>
#include <string>
#include <vector>

using namespace dualpose;
using namespace dualpose::service;

namespace {

constexpr std::int64_t kSecond = 1'000'000'000;

std::shared_ptr<spdlog::logger> null_log() {
  return std::make_shared<spdlog::logger>("null", std::make_shared<spdlog::sinks::null_sink_mt>());
}

TwistSample sample(std::int64_t k) {
  return TwistSample{1'000'000 * k, static_cast<std::uint64_t>(k), Frame::Space,
                     DualVector{Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(1, 0, 0)}};
}

/// A sink whose reader joins when the test says so; it counts what reaches it by path.
struct ReaderJoins final : PoseSink {
  std::atomic<bool> joined{false};
  int published = 0, caught_up = 0, begun = 0;
  std::vector<CatchUpFor> reasons;
  PublishCount publish(const PoseUpdate&) noexcept override {
    ++published;
    return {1, 0};
  }
  bool wants_catch_up() const noexcept override { return joined.load(); }
  void begin_catch_up(CatchUpFor why) noexcept override {
    joined = false;
    ++begun;
    reasons.push_back(why);
  }
  PublishCount catch_up(const PoseUpdate&) noexcept override {
    ++caught_up;
    return {1, 0};
  }
};

struct Standby : ::testing::Test {
  IntegratorConfig config;
  HistoryConfig history;
  ReaderJoins sink;
  StandbyGate gate{/*open=*/false};
  Pipeline pipeline{config, history, 100, {&sink}, null_log(), kSecond, &gate};
  CatchUp catch_up{pipeline, {&sink}};
};

TEST_F(Standby, IntegratesEverySampleAndPublishesNothing) {
  for (int k = 1; k <= 20; ++k) pipeline.on_twist(k % 2 ? "a" : "b", sample(k), steady_ns());
  EXPECT_EQ(sink.published, 0);
  EXPECT_EQ(pipeline.bodies(), 2u);
  EXPECT_EQ(pipeline.stats().poses_published.load(), 0u);
  EXPECT_EQ(pipeline.snapshot().size(), 2u);  // the state is there, for a take-over
}

TEST_F(Standby, AReaderThatJoinsGetsNoCatchUpFromAStandby) {
  for (int k = 1; k <= 10; ++k) pipeline.on_twist("a", sample(k), steady_ns());
  sink.joined = true;  // a reader matched while standing by
  catch_up.tick(Periodic::Clock::now());
  EXPECT_EQ(sink.caught_up, 0);
  EXPECT_EQ(sink.published, 0);
  EXPECT_FALSE(sink.wants_catch_up());  // let go: the take-over catches everyone up
  // Even a walk asked for directly publishes nothing while the gate is closed.
  PoseSink* const sinks[] = {&sink};
  EXPECT_EQ(pipeline.catch_up_chunk(0, kBodiesPerChunk, sinks).visited, 0u);
  EXPECT_EQ(sink.caught_up, 0);
}

TEST_F(Standby, ATakeOverCatchesEverySinkUpWithEveryBodyAndThenPublishes) {
  for (int k = 1; k <= 30; ++k) pipeline.on_twist(std::to_string(k % 3), sample(k), steady_ns());
  gate.open();
  catch_up.request_all();
  const Periodic::Clock::time_point due = catch_up.next_tick();  // before the now it is compared with
  EXPECT_LE(due, Periodic::Clock::now());                        // due at once
  catch_up.tick(Periodic::Clock::now());
  EXPECT_EQ(sink.caught_up, 3);
  ASSERT_EQ(sink.reasons.size(), 1u);
  EXPECT_EQ(sink.reasons[0], PoseSink::CatchUpFor::TakeOver);
  EXPECT_EQ(pipeline.stats().catch_up_poses.load(), 3u);
  pipeline.on_twist("1", sample(31), steady_ns());
  EXPECT_EQ(sink.published, 1);
  EXPECT_EQ(catch_up.next_tick(), Periodic::Clock::time_point::max());  // nothing more to do
}

TEST_F(Standby, ForgettingABodyTellsNoSinkOfAStandby) {
  struct Leaves final : PoseSink {
    int forgotten = 0;
    PublishCount publish(const PoseUpdate&) noexcept override { return {}; }
    void forget(const BodyName&, Leave) noexcept override { ++forgotten; }
  } leaves;
  StandbyGate closed{false};
  Pipeline p{config, history, 10, {&leaves}, null_log(), kSecond, &closed};
  p.on_twist("a", sample(1), steady_ns());
  EXPECT_TRUE(p.forget("a", Leave::Gone));
  EXPECT_EQ(leaves.forgotten, 0);  // it published nothing of the body
}

TEST(ReplayFilter, SkipsWhatTheRestoredStateHoldsThenLetsTheStreamOn) {
  IntegratorConfig config;
  HistoryConfig history;
  ReaderJoins sink;
  ReplayFilter replay;
  Pipeline pipeline{config, history, 10, {&sink}, null_log(), kSecond, &replay};
  replay.expect("arm", sample(5).stamp_ns, 5);
  for (int k = 1; k <= 8; ++k) pipeline.on_twist("arm", sample(k), steady_ns());
  EXPECT_EQ(replay.skipped(), 5u);
  EXPECT_EQ(replay.pending(), 0u);
  EXPECT_EQ(sink.published, 3);  // 6, 7, 8: not rejected, not integrated twice
  EXPECT_EQ(pipeline.stats().twists_rejected.load(), 0u);
  // Past its horizon a stream going back meets the session rule as any other.
  pipeline.on_twist("arm", sample(2), steady_ns());
  EXPECT_EQ(replay.skipped(), 5u);
  EXPECT_EQ(pipeline.stats().twists_rejected.load(), 1u);
}

TEST(AdmissionChain, TheFirstRefusalWinsAndPosesLeaveOnlyWhenEveryLinkSaysSo) {
  ReplayFilter replay;
  StandbyGate gate{true};
  AdmissionChain chain{&replay, &gate};
  replay.expect("a", 100, 3);
  BodySeed seed;
  const TwistArrival old{TwistSample{50, 2, Frame::Space, DualVector{}}, kUnknownSource, 0};
  EXPECT_EQ(chain.admit_twist("a", old, Admission::Body::Known, seed), Admission::Verdict::Skip);
  EXPECT_EQ(chain.admit_twist("b", old, Admission::Body::New, seed), Admission::Verdict::Integrate);
  EXPECT_TRUE(chain.publishing());
  gate.close();
  EXPECT_FALSE(chain.publishing());
}

}  // namespace
