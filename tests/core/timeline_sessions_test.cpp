/// @file timeline_sessions_test.cpp
/// Sessions through BodyTimeline::push (docs/state-and-recovery.md §Sessions): in order it is BodyIntegrator bit for
/// bit; a restarted publisher (new DDS writer, LCM seq starting over), a clock reset and a single
/// far-future stamp resume the body with its pose kept and nothing lost; isolated out-of-order
/// samples and duplicates are still rejected without effect; two live writers do not flap; and,
/// over random adversarial histories, a body is never frozen.

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "timeline_support.hpp"

namespace dualpose::test {
namespace {

constexpr SourceId kWriterA = 101, kWriterB = 202;

/// The body after a session start at `samples[0]` from `pose`: a fresh integrator started there.
BodyIntegrator twin_from(const IntegratorConfig& cfg_in, IntegratorConfig& storage, const Pose& pose,
                         const std::vector<TwistSample>& samples) {
  storage = cfg_in;
  storage.initial = pose;
  BodyIntegrator twin(storage);
  for (const TwistSample& s : samples) EXPECT_TRUE(push_accepted(twin, s));
  return twin;
}

/// Pushes and expects `status` with `event`, and (for a rejection) no change at all.
::testing::AssertionResult pushes(BodyTimeline& body, const TwistSample& s, SourceId source, SampleStatus status,
                                  TimelineEvent event = TimelineEvent::None) {
  const BodyState before = body.integrator().state();
  const PushResult r = body.push(s, source);
  if (r.status != status || r.event != event)
    return ::testing::AssertionFailure() << "got " << to_string(r.status) << "/" << to_string(r.event) << ", expected "
                                         << to_string(status) << "/" << to_string(event) << " (stamp " << s.stamp_ns
                                         << ", seq " << s.seq << ", source " << source << ")";
  if (!accepted(r.status) && !same_state(before, body.integrator().state()))
    return ::testing::AssertionFailure() << "a rejected sample changed the state";
  return ::testing::AssertionSuccess();
}

// ---- in order: the integrator, bit for bit ----------------------------------------------------------

TEST(TimelineSessions, InOrderIsBodyIntegratorBitForBit) {
  Rng rng(901);
  for (const Method method : kMethods)
    for (const Hold hold : kHolds)
      for (const Frame frame : kFrames)
        for (const bool history : {false, true}) {
          SCOPED_TRACE(describe(method, hold, 3, frame) + (history ? " history" : ""));
          IntegratorConfig cfg = integrator_with(method, hold, 3, random_pose(rng));
          cfg.max_gap_ns = 20 * kMsNs;
          cfg.gap_policy = rng() % 2 ? GapPolicy::Hold : GapPolicy::Reset;
          BodyUnderTest body(cfg, history ? history_with(0.05) : history_off());
          BodyIntegrator reference(cfg);
          StreamMaker stream(rng(), frame);
          std::vector<TwistSample> samples = stream.make(300, -5 * kMsNs, 7);
          for (std::size_t k = 40; k < samples.size(); k += 97)  // gaps beyond max_gap_ns
            for (std::size_t j = k; j < samples.size(); ++j) samples[j].stamp_ns += 35 * kMsNs;
          for (const TwistSample& s : samples) {
            const PushResult r = body->push(s, kWriterA);
            ASSERT_EQ(r.status, reference.push(s));
            ASSERT_EQ(r.event, TimelineEvent::None);
            ASSERT_TRUE(same_state(body->integrator().state(), reference.state()));
          }
        }
}

// ---- a restarted publisher ------------------------------------------------------------------------

TEST(TimelineSessions, NewDdsWriterStartsASessionAtOnceKeepingThePose) {
  Rng rng(902);
  for (const Method method : kMethods)
    for (const Hold hold : kHolds) {
      SCOPED_TRACE(describe(method, hold, 2, Frame::Body));
      const IntegratorConfig cfg = integrator_with(method, hold, 2, random_pose(rng));
      BodyUnderTest body(cfg, history_with(0.1));
      StreamMaker stream(rng(), Frame::Body);
      for (const TwistSample& s : stream.make(50, 0, 100)) ASSERT_TRUE(accepted(body->push(s, kWriterA).status));
      const Pose kept = body->pose();
      // The publisher restarts: a new writer, seq from 1, stamps moving on (0.3 s later).
      const std::vector<TwistSample> restarted = stream.make(40, body->stamp_ns() + 300 * kMsNs, 1);
      ASSERT_TRUE(pushes(*body, restarted[0], kWriterB, SampleStatus::FirstSample, TimelineEvent::SessionRestart));
      EXPECT_TRUE(same_bits(body->pose().raw(), kept.raw()));
      EXPECT_EQ(body->session().source(), kWriterB);
      EXPECT_EQ(body->session().replaced(), kWriterA);
      for (std::size_t k = 1; k < restarted.size(); ++k)
        ASSERT_TRUE(pushes(*body, restarted[k], kWriterB, SampleStatus::Accepted));
      IntegratorConfig storage;
      const BodyIntegrator twin = twin_from(cfg, storage, kept, restarted);
      EXPECT_TRUE(same_state(body->integrator().state(), twin.state()));
    }
}

TEST(TimelineSessions, ANewWriterSlightlyBehindStartsAtItsFirstSample) {
  // The new writer's clock is 1.5 ms behind: its first samples are not after the old writer's
  // last; they are held as a candidate and its session starts at the first of them.
  const IntegratorConfig cfg = integrator_with(Method::RodriguesRk4, Hold::Cubic);
  for (const bool history : {false, true}) {
    BodyUnderTest body(cfg, history ? history_with(0.5) : history_off());
    StreamMaker a(915), b(916);
    for (const TwistSample& s : a.make(50, 0, 1)) ASSERT_TRUE(accepted(body->push(s, kWriterA).status));
    const Pose kept = body->pose();
    const std::vector<TwistSample> restarted = b.make(20, body->stamp_ns() - 1'500'000, 1);
    ASSERT_LT(restarted[1].stamp_ns, body->stamp_ns());
    ASSERT_GT(restarted[2].stamp_ns, body->stamp_ns());
    ASSERT_TRUE(pushes(*body, restarted[0], kWriterB, SampleStatus::StampNotAfterLast));
    ASSERT_TRUE(pushes(*body, restarted[1], kWriterB, SampleStatus::StampNotAfterLast));
    ASSERT_TRUE(pushes(*body, restarted[2], kWriterB, SampleStatus::Accepted, TimelineEvent::SessionRestart));
    for (std::size_t k = 3; k < restarted.size(); ++k)
      ASSERT_TRUE(pushes(*body, restarted[k], kWriterB, SampleStatus::Accepted));
    IntegratorConfig storage;
    EXPECT_TRUE(same_state(body->integrator().state(), twin_from(cfg, storage, kept, restarted).state()));
  }
}

TEST(TimelineSessions, ReplacedWriterIsRejectedUntilItAloneSendsAgain) {
  const IntegratorConfig cfg;
  BodyUnderTest body(cfg, history_with(0.1));
  StreamMaker a_stream(903), b_stream(904);
  std::vector<TwistSample> a = a_stream.make(200, 0, 1000);
  std::vector<TwistSample> b = b_stream.make(101, 50 * kMsNs + 300'000, 1);
  for (int k = 0; k < 50; ++k) ASSERT_TRUE(accepted(body->push(a[k], kWriterA).status));
  // Both writers live, interleaved: B takes over once, A's samples are rejected from then on.
  int restarts = 0;
  for (int k = 0; k < 100; ++k) {
    const PushResult rb = body->push(b[k], kWriterB);
    ASSERT_TRUE(accepted(rb.status)) << k;
    restarts += rb.event == TimelineEvent::SessionRestart;
    ASSERT_TRUE(pushes(*body, a[50 + k], kWriterA, SampleStatus::WriterReplaced)) << k;
  }
  EXPECT_EQ(restarts, 1);
  ASSERT_TRUE(accepted(body->push(b[100], kWriterB).status));  // clears A's candidate of one
  // B stops; A alone: after kTakeoverSamples consistent samples A takes the body back, and the
  // candidate's samples are all integrated (the body equals A's restart at the first of them).
  const Pose kept = body->pose();
  for (int k = 0; k < kTakeoverSamples - 1; ++k)
    ASSERT_TRUE(pushes(*body, a[150 + k], kWriterA, SampleStatus::WriterReplaced));
  ASSERT_TRUE(
      pushes(*body, a[150 + kTakeoverSamples - 1], kWriterA, SampleStatus::Accepted, TimelineEvent::SessionRestart));
  EXPECT_EQ(body->session().source(), kWriterA);
  EXPECT_EQ(body->session().replaced(), kWriterB);
  for (int k = 150 + kTakeoverSamples; k < 200; ++k) ASSERT_TRUE(pushes(*body, a[k], kWriterA, SampleStatus::Accepted));
  IntegratorConfig storage;
  const BodyIntegrator twin = twin_from(cfg, storage, kept, std::vector<TwistSample>(a.begin() + 150, a.end()));
  EXPECT_TRUE(same_state(body->integrator().state(), twin.state()));
}

TEST(TimelineSessions, LcmSeqStartingOverWithStampsForwardIsASession) {
  Rng rng(905);
  for (const Method method : kMethods)
    for (const bool history : {false, true}) {
      const IntegratorConfig cfg = integrator_with(method, Hold::Cubic, 2, random_pose(rng));
      BodyUnderTest body(cfg, history ? history_with(0.2) : history_off());
      StreamMaker stream(rng());
      for (const TwistSample& s : stream.make(30, 10 * kMsNs, 5000)) ASSERT_TRUE(accepted(body->push(s).status));
      const Pose kept = body->pose();
      const std::vector<TwistSample> restarted = stream.make(30, body->stamp_ns() + 2 * kMsNs, 1);
      for (int k = 0; k < kTakeoverSamples - 1; ++k)
        ASSERT_TRUE(pushes(*body, restarted[k], kUnknownSource, SampleStatus::SeqNotIncreasing));
      ASSERT_TRUE(pushes(*body, restarted[kTakeoverSamples - 1], kUnknownSource, SampleStatus::Accepted,
                         TimelineEvent::SessionRestart));
      for (std::size_t k = kTakeoverSamples; k < restarted.size(); ++k)
        ASSERT_TRUE(pushes(*body, restarted[k], kUnknownSource, SampleStatus::Accepted));
      IntegratorConfig storage;
      const BodyIntegrator twin = twin_from(cfg, storage, kept, restarted);
      EXPECT_TRUE(same_state(body->integrator().state(), twin.state())) << to_string(method);
    }
}

// ---- clock resets ---------------------------------------------------------------------------------

TEST(TimelineSessions, ClockSteppedBackReanchorsKeepingThePose) {
  Rng rng(906);
  for (const Method method : kMethods)
    for (const SourceId source : {kUnknownSource, kWriterA}) {
      const IntegratorConfig cfg = integrator_with(method, Hold::Linear, 2, random_pose(rng));
      BodyUnderTest body(cfg, history_with(0.5));
      StreamMaker stream(rng());
      for (const TwistSample& s : stream.make(100, 0, 1)) ASSERT_TRUE(accepted(body->push(s, source).status));
      const Pose kept = body->pose();
      // The same publisher, its clock stepped back 10 s; seq goes on.
      const std::vector<TwistSample> after = stream.make(20, body->stamp_ns() - 10'000 * kMsNs, body->seq() + 1);
      for (int k = 0; k < kTakeoverSamples - 1; ++k)
        ASSERT_TRUE(pushes(*body, after[k], source, SampleStatus::StampNotAfterLast));
      ASSERT_TRUE(
          pushes(*body, after[kTakeoverSamples - 1], source, SampleStatus::Accepted, TimelineEvent::ClockReset));
      for (std::size_t k = kTakeoverSamples; k < after.size(); ++k)
        ASSERT_TRUE(pushes(*body, after[k], source, SampleStatus::Accepted));
      IntegratorConfig storage;
      const BodyIntegrator twin = twin_from(cfg, storage, kept, after);
      EXPECT_TRUE(same_state(body->integrator().state(), twin.state()));
      // The history before the reset is on another clock: dropped, so nothing rewinds into it.
      EXPECT_EQ(body->history().size(), after.size());
      EXPECT_EQ(body->session().source(), source);
    }
}

TEST(TimelineSessions, SingleFarFutureStampDoesNotFreezeTheBody) {
  for (const GapPolicy policy : {GapPolicy::Reset, GapPolicy::Hold}) {
    IntegratorConfig cfg;
    cfg.gap_policy = policy;
    BodyUnderTest body(cfg, history_with(0.5));
    StreamMaker stream(907);
    std::vector<TwistSample> samples = stream.make(200, 0, 1);
    for (int k = 0; k < 100; ++k) ASSERT_TRUE(accepted(body->push(samples[k]).status));
    const Pose before_glitch = body->pose();
    TwistSample glitch = samples[100];
    glitch.stamp_ns += 86'400'000 * kMsNs;  // a day ahead, once
    const PushResult g = body->push(glitch);
    ASSERT_EQ(g.status, policy == GapPolicy::Reset ? SampleStatus::AcceptedGapReset : SampleStatus::AcceptedGapHeld);
    for (int k = 101; k < 101 + kTakeoverSamples - 1; ++k)
      ASSERT_TRUE(pushes(*body, samples[k], kUnknownSource, SampleStatus::StampNotAfterLast));
    ASSERT_TRUE(pushes(*body, samples[100 + kTakeoverSamples], kUnknownSource, SampleStatus::Accepted,
                       TimelineEvent::ClockReset));
    for (int k = 101 + kTakeoverSamples; k < 200; ++k)
      ASSERT_TRUE(pushes(*body, samples[k], kUnknownSource, SampleStatus::Accepted)) << to_string(policy);
    EXPECT_EQ(body->stamp_ns(), samples.back().stamp_ns);
    if (policy == GapPolicy::Reset) {
      // Nothing was integrated across the glitch: the body re-anchored with the pose it had.
      IntegratorConfig storage;
      const BodyIntegrator twin =
          twin_from(cfg, storage, before_glitch, std::vector<TwistSample>(samples.begin() + 101, samples.end()));
      EXPECT_TRUE(same_state(body->integrator().state(), twin.state()));
    }
  }
}

// ---- what is still rejected ---------------------------------------------------------------------------

TEST(TimelineSessions, IsolatedOutOfOrderSamplesAreRejectedWithoutEffect) {
  Rng rng(908);
  for (const bool history : {false, true}) {
    const IntegratorConfig cfg;
    BodyUnderTest body(cfg, history ? history_with(0.5) : history_off());
    BodyIntegrator reference(cfg);
    StreamMaker stream(rng());
    const std::vector<TwistSample> samples = stream.make(600, 0, 1);
    // Stale samples (older stamps, seqs of their own increasing) between good ones, in runs of up
    // to kTakeoverSamples - 1 or alternating with good ones forever: never a take-over.
    std::uint64_t stale_seq = 1;
    for (std::size_t k = 0; k < samples.size(); ++k) {
      ASSERT_EQ(body->push(samples[k], kWriterA).status, reference.push(samples[k]));
      if (k < 10) continue;
      const int run = k % 50 == 0 ? kTakeoverSamples - 1 : 1;
      for (int j = 0; j < run; ++j) {
        TwistSample stale = samples[k - 5 + static_cast<std::size_t>(j)];
        stale.seq = stale_seq++;
        stale.twist.primal.x() += 1.0;
        ASSERT_TRUE(pushes(*body, stale, kWriterA, SampleStatus::StampNotAfterLast)) << k;
      }
      ASSERT_TRUE(same_state(body->integrator().state(), reference.state())) << k;
    }
  }
}

TEST(TimelineSessions, DuplicatesAreNeverACandidate) {
  const IntegratorConfig cfg;
  BodyUnderTest body(cfg, history_with(0.5));
  BodyIntegrator reference(cfg);
  StreamMaker stream(909);
  const std::vector<TwistSample> samples = stream.make(300, 0, 1);
  for (int k = 0; k < 200; ++k) {
    ASSERT_TRUE(accepted(body->push(samples[k]).status));
    reference.push(samples[k]);
  }
  // A second path delivers the last 100 samples again, in a burst: all duplicates, none a reset.
  for (int k = 100; k < 200; ++k)
    ASSERT_TRUE(pushes(*body, samples[k], kUnknownSource, SampleStatus::StampNotAfterLast));
  EXPECT_EQ(body->session().candidate_count(), 0);
  for (int k = 200; k < 300; ++k) {
    ASSERT_TRUE(pushes(*body, samples[k], kUnknownSource, SampleStatus::Accepted));
    reference.push(samples[k]);
  }
  EXPECT_TRUE(same_state(body->integrator().state(), reference.state()));
  // Without a history only the last sample is known: its duplicate is never a candidate either.
  BodyUnderTest plain(cfg, history_off());
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(accepted(plain->push(samples[k]).status));
  for (int k = 0; k < 3 * kTakeoverSamples; ++k)
    ASSERT_TRUE(pushes(*plain, samples[9], kUnknownSource, SampleStatus::StampNotAfterLast));
  EXPECT_EQ(plain->session().candidate_count(), 0);
}

TEST(TimelineSessions, NonFiniteAndTooFastSamplesAreNeverCandidates) {
  IntegratorConfig cfg;
  cfg.max_angular_rate = 10.0;
  BodyUnderTest body(cfg, history_with(0.5));
  StreamMaker stream(910);
  const std::vector<TwistSample> samples = stream.make(20, 0, 100);
  for (const TwistSample& s : samples) ASSERT_TRUE(accepted(body->push(s).status));
  for (int k = 0; k < 10; ++k) {
    TwistSample bad = make_sample(k * kMsNs, 1 + k, samples[0].twist);  // stale, consistent among themselves
    if (k % 2) {
      bad.twist.dual.y() = std::numeric_limits<double>::quiet_NaN();
      ASSERT_TRUE(pushes(*body, bad, kUnknownSource, SampleStatus::NonFinite));
    } else {
      bad.twist.primal.z() = 50.0;
      ASSERT_TRUE(pushes(*body, bad, kUnknownSource, SampleStatus::AngularRateTooLarge));
    }
  }
  EXPECT_EQ(body->session().candidate_count(), 0);
}

TEST(TimelineSessions, AFrameChangeThatPersistsIsANewSession) {
  const IntegratorConfig cfg;
  BodyUnderTest body(cfg, history_with(0.5));
  StreamMaker space(911, Frame::Space), bodyframe(912, Frame::Body);
  for (const TwistSample& s : space.make(20, 0, 1)) ASSERT_TRUE(accepted(body->push(s, kWriterA).status));
  const Pose kept = body->pose();
  const std::vector<TwistSample> after = bodyframe.make(10, body->stamp_ns() + kMsNs, body->seq() + 1);
  // Rejected until kTakeoverSamples of them say that the stream is in the other frame now.
  ASSERT_TRUE(pushes(*body, after[0], kWriterA, SampleStatus::FrameChanged));
  for (int k = 0; k < kTakeoverSamples - 2; ++k)
    ASSERT_TRUE(pushes(*body, after[1 + k], kWriterA, SampleStatus::FrameChanged));
  ASSERT_TRUE(
      pushes(*body, after[kTakeoverSamples - 1], kWriterA, SampleStatus::Accepted, TimelineEvent::SessionRestart));
  EXPECT_EQ(body->integrator().state().frame, Frame::Body);
  for (std::size_t k = kTakeoverSamples; k < after.size(); ++k)
    ASSERT_TRUE(pushes(*body, after[k], kWriterA, SampleStatus::Accepted));
  IntegratorConfig storage;
  EXPECT_TRUE(same_state(body->integrator().state(), twin_from(cfg, storage, kept, after).state()));
}

TEST(TimelineSessions, AnAcceptedSampleClearsTheCandidate) {
  const IntegratorConfig cfg;
  BodyUnderTest body(cfg, history_off());
  StreamMaker stream(913);
  const std::vector<TwistSample> samples = stream.make(100, 0, 1000);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(accepted(body->push(samples[k]).status));
  // A restarted stream (seq from 1), interrupted by the old stream each kTakeoverSamples - 1
  // samples, never takes over; once the old one is silent, it does.
  const std::vector<TwistSample> restarted = stream.make(40, samples[99].stamp_ns + kMsNs, 1);
  std::size_t old_k = 10, new_k = 0;
  for (int round = 0; round < 5; ++round) {
    for (int j = 0; j < kTakeoverSamples - 1; ++j)
      ASSERT_TRUE(pushes(*body, restarted[new_k++], kUnknownSource, SampleStatus::SeqNotIncreasing));
    ASSERT_TRUE(pushes(*body, samples[old_k++], kUnknownSource, SampleStatus::Accepted));
  }
  // The old stream's stamps are behind the restarted one's: they stay accepted only because they
  // continue the old session; now the new one sends alone.
  for (int j = 0; j < kTakeoverSamples - 1; ++j)
    ASSERT_TRUE(pushes(*body, restarted[new_k++], kUnknownSource, SampleStatus::SeqNotIncreasing));
  ASSERT_TRUE(pushes(*body, restarted[new_k++], kUnknownSource, SampleStatus::Accepted, TimelineEvent::SessionRestart));
}

// ---- never frozen -----------------------------------------------------------------------------------

// Random adversarial histories (restarts, clock steps both ways, far-future stamps, duplicates,
// stale bursts, NaN, new and replaced writers, frame flips, set poses), then a fresh stream (seq
// from 1, stamps anywhere, a new writer or none): at most kTakeoverSamples - 1 of its samples are
// rejected, every later one is integrated, and the body is the fresh stream integrated from the
// pose it had: nothing of it lost.
TEST(TimelineSessions, NeverFrozenWhateverTheHistory) {
  Rng rng(914);
  const int cases = std::max(200, kRandomCases / 5);
  for (int c = 0; c < cases; ++c) {
    const Method method = kMethods[rng() % kMethods.size()];
    IntegratorConfig cfg = integrator_with(method, kHolds[rng() % kHolds.size()], 1 + static_cast<int>(rng() % 4));
    cfg.gap_policy = rng() % 2 ? GapPolicy::Reset : GapPolicy::Hold;
    cfg.max_gap_ns = 50 * kMsNs;
    const bool history = rng() % 2;
    BodyUnderTest body(cfg, history ? history_with(0.05, rng() % 2 ? 0.01 : 0.0) : history_off());
    StreamMaker stream(rng(), rng() % 2 ? Frame::Space : Frame::Body);
    std::int64_t stamp = static_cast<std::int64_t>(rng() % 1000) * kMsNs;
    std::uint64_t seq = 100 + rng() % 100;
    const SourceId writers[] = {kUnknownSource, 11, 12, 13};
    SourceId writer = writers[rng() % 4];
    // A body older than its history, so that the fresh stream cannot be the body's first sample.
    for (const TwistSample& s : stream.make(100, stamp, seq)) body->push(s, writer);
    stamp += 101 * kMsNs;
    seq += 101;
    const int events = 5 + static_cast<int>(rng() % 20);
    for (int e = 0; e < events; ++e) {
      switch (rng() % 9) {
        case 0: stamp += 86'400'000 * kMsNs; break;                                 // far future
        case 1: stamp -= static_cast<std::int64_t>(rng() % 20'000) * kMsNs; break;  // clock back
        case 2: seq = 100 + rng() % 50; break;                                      // seq restart
        case 3: writer = writers[rng() % 4]; break;                                 // another writer
        case 4: stream.frame = stream.frame == Frame::Space ? Frame::Body : Frame::Space; break;
        case 5: body->set_pose(stamp - static_cast<std::int64_t>(rng() % 100) * kMsNs, random_pose(rng)); break;
        case 6: {  // a stale burst, a duplicate and a NaN
          TwistSample bad = make_sample(stamp - 30 * kMsNs, seq - 10, stream.w0, stream.frame);
          body->push(bad, writer);
          body->push(bad, writer);
          bad.twist.primal.x() = std::numeric_limits<double>::quiet_NaN();
          body->push(bad, writer);
          break;
        }
        default: break;
      }
      const int run = 1 + static_cast<int>(rng() % 12);
      for (const TwistSample& s : stream.make(run, stamp, seq)) body->push(s, writer);
      stamp += run * kMsNs + 1;
      seq += static_cast<std::uint64_t>(run) + 1;
    }
    // The fresh stream.
    const Pose kept = body->pose();
    const SourceId fresh_writer = rng() % 2 ? kUnknownSource : SourceId{9999};
    stream.frame = rng() % 2 ? Frame::Space : Frame::Body;
    const std::int64_t fresh_start = body->stamp_ns() + (static_cast<std::int64_t>(rng() % 4001) - 2000) * kMsNs;
    const std::vector<TwistSample> fresh = stream.make(30, fresh_start, 1);
    int rejected = 0;
    bool resumed = false;
    for (const TwistSample& s : fresh) {
      const PushResult r = body->push(s, fresh_writer);
      if (!accepted(r.status)) {
        ASSERT_FALSE(resumed) << "case " << c << ": rejected " << to_string(r.status) << " after resuming";
        ++rejected;
      } else {
        resumed = true;
      }
    }
    ASSERT_LE(rejected, kTakeoverSamples - 1) << "case " << c;
    IntegratorConfig storage;
    const BodyIntegrator twin = twin_from(cfg, storage, kept, fresh);
    ASSERT_TRUE(same_state(body->integrator().state(), twin.state())) << "case " << c;
  }
}

}  // namespace
}  // namespace dualpose::test
