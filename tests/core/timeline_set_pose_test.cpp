/// @file timeline_set_pose_test.cpp
/// BodyTimeline::set_pose (issue 9 item 2): a body not started starts there; a stamp at or after
/// the last applies at that instant (the next twist integrates from it, the hold restarted); a
/// stamp inside the history rewinds, and the result is bit for bit the set pose arriving on time;
/// older than the history, or a bad pose: rejected, nothing changed.

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <vector>

#include "timeline_support.hpp"

namespace dualpose::test {
namespace {

/// The state is unchanged by a rejected set pose.
::testing::AssertionResult set_pose_rejected(BodyTimeline& body, std::int64_t stamp, const Pose& pose,
                                             SetPoseStatus want) {
  const BodyState before = body.integrator().state();
  const std::size_t entries = body.history().size();
  const SetPoseStatus got = body.set_pose(stamp, pose);
  if (got != want) return ::testing::AssertionFailure() << to_string(got) << ", expected " << to_string(want);
  if (!same_state(before, body.integrator().state())) return ::testing::AssertionFailure() << "state changed";
  if (body.history().size() != entries) return ::testing::AssertionFailure() << "history changed";
  return ::testing::AssertionSuccess();
}

TEST(TimelineSetPose, ABodyNotStartedStartsThere) {
  Rng rng(921);
  for (const Method method : kMethods)
    for (const bool history : {false, true}) {
      const IntegratorConfig cfg = integrator_with(method, Hold::Linear);
      BodyUnderTest body(cfg, history ? history_with(0.5) : history_off());
      const Pose start = random_pose(rng);
      EXPECT_EQ(body->set_pose(123, random_pose(rng)), SetPoseStatus::Started);
      EXPECT_EQ(body->set_pose(-5, start), SetPoseStatus::Started);  // the last one given wins
      EXPECT_FALSE(body->started());
      EXPECT_TRUE(same_bits(body->pose().raw(), start.raw()));
      // Its first twist starts from that pose as a first sample does, whatever its stamp.
      IntegratorConfig from_start = cfg;
      from_start.initial = start;
      BodyIntegrator reference(from_start);
      StreamMaker stream(rng());
      for (const TwistSample& s : stream.make(50, -1000 * kMsNs, 1)) {
        ASSERT_EQ(body->push(s).status, reference.push(s));
        ASSERT_TRUE(same_state(body->integrator().state(), reference.state()));
      }
    }
}

TEST(TimelineSetPose, AtOrAfterTheLastStampItIsThePoseThen) {
  Rng rng(922);
  // A constant twist, cayley-exact and the forward hold: exact, so the closed form checks it.
  const DualVector w{Eigen::Vector3d(0.3, -0.5, 0.8), Eigen::Vector3d(0.2, 0.1, -0.4)};
  for (const Frame frame : kFrames)
    for (const std::int64_t delay : {std::int64_t{0}, 400'000 * std::int64_t{1}, 3 * kMsNs}) {
      const IntegratorConfig cfg = integrator_with(Method::CayleyExact, Hold::Forward);
      BodyUnderTest body(cfg, history_with(0.5));
      for (int k = 0; k < 20; ++k) ASSERT_TRUE(accepted(body->push(make_sample(k * kMsNs, k + 1, w, frame)).status));
      const Pose fix = random_pose(rng);
      const std::int64_t t = body->stamp_ns() + delay;
      ASSERT_EQ(body->set_pose(t, fix), SetPoseStatus::Applied);
      EXPECT_TRUE(same_bits(body->pose().raw(), fix.raw()));
      EXPECT_EQ(body->stamp_ns(), t);
      EXPECT_EQ(body->seq(), 20u);
      EXPECT_EQ(body->integrator().state().history, 1);  // the hold restarted at t
      const std::int64_t next = t + 2 * kMsNs + 17;
      ASSERT_TRUE(accepted(body->push(make_sample(next, 21, w, frame)).status));
      EXPECT_TRUE(
          pose_near(body->pose(), constant_twist_pose(fix, w, frame, static_cast<double>(next - t) * 1e-9), 1e-14));
    }
}

// A set pose that arrives late (after later samples) rewinds: the body ends exactly as if it had
// arrived on time, for every method, hold and frame, at stamps between samples, on a sample, and
// before the first sample (then it is the start pose).
TEST(TimelineSetPose, RewindIsTheSetPoseOnTimeBitForBit) {
  Rng rng(923);
  for (const Method method : kMethods)
    for (const Hold hold : kHolds)
      for (const Frame frame : kFrames) {
        SCOPED_TRACE(describe(method, hold, 2, frame));
        IntegratorConfig cfg = integrator_with(method, hold, 2, random_pose(rng));
        cfg.max_gap_ns = 10 * kMsNs;
        StreamMaker stream(rng(), frame);
        std::vector<TwistSample> samples = stream.make(120, 0, 1);
        for (std::size_t j = 70; j < samples.size(); ++j) samples[j].stamp_ns += 15 * kMsNs;  // a gap in it
        const int trials = 12;
        for (int trial = 0; trial < trials; ++trial) {
          const Pose fix = random_pose(rng);
          std::int64_t t;
          if (trial == 0) {
            t = samples[0].stamp_ns - 5;  // before the first sample
          } else if (trial % 3 == 0) {
            t = samples[static_cast<std::size_t>(rng() % 119)].stamp_ns;  // on a sample
          } else {
            const std::size_t k = rng() % 119;
            t = samples[k].stamp_ns + 1 +
                static_cast<std::int64_t>(
                    rng() % static_cast<std::uint64_t>(samples[k + 1].stamp_ns - samples[k].stamp_ns - 1));
          }
          BodyUnderTest late(cfg, history_with(0.5)), on_time(cfg, history_with(0.5));
          bool given = false;
          for (const TwistSample& s : samples) {
            if (!given && s.stamp_ns > t) {
              const SetPoseStatus st = on_time->set_pose(t, fix);
              ASSERT_TRUE(st == SetPoseStatus::Applied || st == SetPoseStatus::Started) << to_string(st);
              given = true;
            }
            ASSERT_TRUE(accepted(late->push(s).status));
            ASSERT_TRUE(accepted(on_time->push(s).status));
          }
          ASSERT_EQ(late->set_pose(t, fix), SetPoseStatus::Rewound) << "trial " << trial;
          ASSERT_TRUE(same_body(*late, *on_time)) << "trial " << trial << " t " << t;
          // Both go on alike.
          for (const TwistSample& s : stream.make(10, samples.back().stamp_ns + kMsNs, 500)) {
            ASSERT_TRUE(accepted(late->push(s).status));
            ASSERT_TRUE(accepted(on_time->push(s).status));
          }
          ASSERT_TRUE(same_body(*late, *on_time));
        }
      }
}

// Property: random streams, several set poses arriving in random order and late by random
// amounts (each inside the history), ends equal to the same set poses applied on time.
TEST(TimelineSetPose, ManyLateSetPosesInAnyOrderEqualThemOnTime) {
  Rng rng(924);
  const int cases = std::max(100, kRandomCases / 20);
  for (int c = 0; c < cases; ++c) {
    IntegratorConfig cfg = integrator_with(kMethods[rng() % kMethods.size()], kHolds[rng() % 4],
                                           1 + static_cast<int>(rng() % 3), random_pose(rng));
    StreamMaker stream(rng(), kFrames[rng() % 2]);
    const std::vector<TwistSample> samples = stream.make(150, static_cast<std::int64_t>(rng() % 100) * kMsNs, 1);
    struct Fix {
      std::int64_t t;
      Pose pose;
      std::size_t arrives_after;  ///< sample index after which it arrives (late)
    };
    std::vector<Fix> fixes;
    for (int f = 0; f < 4; ++f) {
      const std::size_t k = rng() % samples.size();
      const std::int64_t t = samples[k].stamp_ns + static_cast<std::int64_t>(rng() % 3) * 300'000;
      fixes.push_back({t, random_pose(rng), std::min(samples.size() - 1, k + rng() % 100)});
    }
    BodyUnderTest late(cfg, history_with(0.5)), on_time(cfg, history_with(0.5));
    std::vector<bool> given(fixes.size(), false);
    for (std::size_t k = 0; k < samples.size(); ++k) {
      // On time: every fix at or before this sample's stamp, in stamp order, before the sample
      // (a fix sharing a sample's stamp goes after it: it is the pose at that stamp).
      for (;;) {
        int best = -1;
        for (std::size_t f = 0; f < fixes.size(); ++f)
          if (!given[f] && fixes[f].t < samples[k].stamp_ns && (best < 0 || fixes[f].t < fixes[best].t))
            best = static_cast<int>(f);
        if (best < 0) break;
        given[best] = true;
        on_time->set_pose(fixes[best].t, fixes[best].pose);
      }
      ASSERT_TRUE(accepted(on_time->push(samples[k]).status));
      ASSERT_TRUE(accepted(late->push(samples[k]).status));
      for (const Fix& f : fixes)
        if (f.arrives_after == k) {
          ASSERT_TRUE(applied(late->set_pose(f.t, f.pose))) << "case " << c;
        }
    }
    for (std::size_t f = 0; f < fixes.size(); ++f)  // fixes at or after the last stamp
      if (!given[f]) on_time->set_pose(fixes[f].t, fixes[f].pose);
    // Same-stamp fixes: the later arrival wins in both only if they arrived in the same order;
    // skip the rare case of two fixes at one stamp.
    bool tie = false;
    for (std::size_t a = 0; a < fixes.size(); ++a)
      for (std::size_t b = a + 1; b < fixes.size(); ++b) tie = tie || fixes[a].t == fixes[b].t;
    if (tie) continue;
    ASSERT_TRUE(same_body(*late, *on_time)) << "case " << c;
  }
}

TEST(TimelineSetPose, OlderThanTheHistoryIsRejected) {
  Rng rng(925);
  const IntegratorConfig cfg;
  BodyUnderTest body(cfg, history_with(0.1));
  StreamMaker stream(rng());
  for (const TwistSample& s : stream.make(1000, 0, 1)) ASSERT_TRUE(accepted(body->push(s).status));
  const std::int64_t last = body->stamp_ns();
  // The history keeps at least 0.1 s (and at most a block more).
  const BodyState& oldest = *body->history().first_checkpoint();
  const std::int64_t oldest_stamp = oldest.stamp_ns[oldest.history - 1];
  EXPECT_LE(oldest_stamp, last - 100 * kMsNs);
  EXPECT_GE(oldest_stamp, last - 100 * kMsNs - 2 * kBlockEntries * kMsNs);
  EXPECT_TRUE(set_pose_rejected(*body, oldest_stamp - 1, random_pose(rng), SetPoseStatus::TooOld));
  EXPECT_TRUE(
      set_pose_rejected(*body, std::numeric_limits<std::int64_t>::min(), random_pose(rng), SetPoseStatus::TooOld));
  EXPECT_EQ(body->set_pose(last - 100 * kMsNs, random_pose(rng)), SetPoseStatus::Rewound);
  // Without a history, anything before the last stamp is too old; at it, it applies.
  BodyUnderTest plain(cfg, history_off());
  for (const TwistSample& s : stream.make(10, 0, 1)) ASSERT_TRUE(accepted(plain->push(s).status));
  EXPECT_TRUE(set_pose_rejected(*plain, plain->stamp_ns() - 1, random_pose(rng), SetPoseStatus::TooOld));
  EXPECT_EQ(plain->set_pose(plain->stamp_ns(), random_pose(rng)), SetPoseStatus::Applied);
}

TEST(TimelineSetPose, ABadPoseIsRejected) {
  Rng rng(926);
  const IntegratorConfig cfg;
  for (const bool started : {false, true}) {
    BodyUnderTest body(cfg, history_with(0.5));
    if (started) {
      StreamMaker stream(rng());
      for (const TwistSample& s : stream.make(10, 0, 1)) ASSERT_TRUE(accepted(body->push(s).status));
    }
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    const Pose bad[] = {
        Pose::from_unchecked_dual_quaternion({Eigen::Quaterniond(1, 0, 0, 0), Eigen::Quaterniond(0, nan, 0, 0)}),
        Pose::from_unchecked_dual_quaternion({Eigen::Quaterniond(inf, 0, 0, 0), Eigen::Quaterniond(0, 0, 0, 0)}),
    };
    for (const Pose& p : bad) EXPECT_TRUE(set_pose_rejected(*body, body->stamp_ns(), p, SetPoseStatus::NonFinite));
    const Pose not_unit[] = {
        Pose::from_unchecked_dual_quaternion({Eigen::Quaterniond(1.01, 0, 0, 0), Eigen::Quaterniond(0, 0, 0, 0)}),
        Pose::from_unchecked_dual_quaternion(
            {Eigen::Quaterniond(1, 0, 0, 0), Eigen::Quaterniond(0.1, 0, 0, 0)}),  // q_r . q_d
        Pose::from_unchecked_dual_quaternion({Eigen::Quaterniond(0, 0, 0, 0), Eigen::Quaterniond(0, 0, 0, 0)}),
    };
    for (const Pose& p : not_unit) EXPECT_TRUE(set_pose_rejected(*body, body->stamp_ns(), p, SetPoseStatus::NotUnit));
  }
}

TEST(TimelineSetPose, ASetPoseBeforeANewSessionCarriesAcrossIt) {
  // The pose is kept across a session boundary, so a fix before it moves the session after it.
  Rng rng(927);
  const IntegratorConfig cfg;
  StreamMaker a(rng()), b(rng());
  const std::vector<TwistSample> first = a.make(50, 0, 100);
  const std::vector<TwistSample> second = b.make(50, first.back().stamp_ns + 5 * kMsNs, 1);
  const Pose fix = random_pose(rng);
  const std::int64_t t = first[30].stamp_ns + 1;
  BodyUnderTest late(cfg, history_with(0.5)), on_time(cfg, history_with(0.5));
  for (std::size_t k = 0; k < first.size(); ++k) {
    if (k == 31) on_time->set_pose(t, fix);
    late->push(first[k], 1);
    on_time->push(first[k], 1);
  }
  for (const TwistSample& s : second) {
    late->push(s, 2);
    on_time->push(s, 2);
  }
  ASSERT_EQ(late->set_pose(t, fix), SetPoseStatus::Rewound);
  EXPECT_TRUE(same_body(*late, *on_time));
}

TEST(TimelineSetPose, ASetPoseBeforeAClockResetIsTooOld) {
  Rng rng(928);
  const IntegratorConfig cfg;
  BodyUnderTest body(cfg, history_with(0.5));
  StreamMaker stream(rng());
  for (const TwistSample& s : stream.make(50, 1000 * kMsNs, 1)) ASSERT_TRUE(accepted(body->push(s).status));
  const std::vector<TwistSample> after = stream.make(20, 0, 100);  // the clock stepped back a second
  for (const TwistSample& s : after) body->push(s);
  ASSERT_EQ(body->stamp_ns(), after.back().stamp_ns);
  // Before the re-anchor the stamps are on the old clock: nothing there to rewind into. (A stamp of
  // the old clock now reads as the future: it applies now.)
  EXPECT_TRUE(set_pose_rejected(*body, after[0].stamp_ns - 1, random_pose(rng), SetPoseStatus::TooOld));
  EXPECT_EQ(body->set_pose(after[5].stamp_ns, random_pose(rng)), SetPoseStatus::Rewound);
  EXPECT_EQ(body->set_pose(1000 * kMsNs, random_pose(rng)), SetPoseStatus::Applied);
}

}  // namespace
}  // namespace dualpose::test
