/// @file session_rule_test.cpp
/// The session rule's state machine alone (session_rule.hpp; docs/state-and-recovery.md §Sessions): every row of its
/// table, the candidate (extend, restart, complete), and how a take-over is classified.

#include <gtest/gtest.h>

#include <cstdint>

#include "dualpose/session_rule.hpp"
#include "timeline_support.hpp"

namespace dualpose::test {
namespace {

constexpr SourceId kA = 0xA, kB = 0xB, kC = 0xC;
constexpr std::int64_t kLast = 1'000 * kMsNs;
constexpr std::uint64_t kLastSeq = 500;

TwistSample at(std::int64_t stamp, std::uint64_t seq, Frame frame = Frame::Space) {
  return make_sample(stamp, seq, DualVector{Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(1, 2, 3)}, frame);
}

/// A rule whose session is from `source` and which `replaced` replaced.
SessionRule rule_of(SourceId source, SourceId replaced = kUnknownSource) {
  SessionRule rule;
  if (replaced != kUnknownSource) rule.begin(replaced);
  rule.begin(source);
  return rule;
}

void expect_decision(const SessionRule& rule, const TwistSample& s, SourceId source, SessionVerdict verdict,
                     SampleStatus reason = SampleStatus::Accepted) {
  const SessionDecision d = rule.classify(s, source, kLast, kLastSeq);
  EXPECT_EQ(d.verdict, verdict) << "stamp " << s.stamp_ns << " seq " << s.seq << " source " << source;
  EXPECT_EQ(d.reason, reason) << to_string(d.reason) << " vs " << to_string(reason);
}

// ---- the table, row by row -------------------------------------------------------------------

TEST(SessionRule, ReplacedWriterIsRejectedWhateverItsStamps) {
  const SessionRule rule = rule_of(kB, kA);
  ASSERT_EQ(rule.source(), kB);
  ASSERT_EQ(rule.replaced(), kA);
  for (const std::int64_t stamp : {kLast - 5, kLast, kLast + 1, kLast + 10'000 * kMsNs})
    for (const std::uint64_t seq : {std::uint64_t{1}, kLastSeq, kLastSeq + 1})
      expect_decision(rule, at(stamp, seq), kA, SessionVerdict::Rejected, SampleStatus::WriterReplaced);
}

TEST(SessionRule, NewWriterWithStampsForwardStartsASessionNow) {
  const SessionRule rule = rule_of(kB, kA);
  for (const std::uint64_t seq : {std::uint64_t{1}, kLastSeq, kLastSeq + 1})
    expect_decision(rule, at(kLast + 1, seq), kC, SessionVerdict::NewWriter);
}

TEST(SessionRule, NewWriterWithStampsNotForwardIsACandidate) {
  const SessionRule rule = rule_of(kB, kA);
  for (const std::int64_t stamp : {kLast, kLast - 1, std::int64_t{0}, -kLast})
    expect_decision(rule, at(stamp, kLastSeq + 1), kC, SessionVerdict::Rejected, SampleStatus::StampNotAfterLast);
}

TEST(SessionRule, SameOrUnknownWriterLateIsLate) {
  for (const SourceId session : {kUnknownSource, kB}) {
    const SessionRule rule = rule_of(session);
    for (const SourceId source : {kUnknownSource, session})
      for (const std::int64_t stamp : {kLast, kLast - 1, std::int64_t{0}})
        for (const std::uint64_t seq : {std::uint64_t{1}, kLastSeq + 7})
          expect_decision(rule, at(stamp, seq), source, SessionVerdict::Late, SampleStatus::StampNotAfterLast);
  }
}

TEST(SessionRule, SameOrUnknownWriterSeqNotIncreasingIsACandidate) {
  for (const SourceId session : {kUnknownSource, kB}) {
    const SessionRule rule = rule_of(session);
    for (const SourceId source : {kUnknownSource, session})
      for (const std::uint64_t seq : {std::uint64_t{0}, std::uint64_t{1}, kLastSeq})
        expect_decision(rule, at(kLast + 1, seq), source, SessionVerdict::Rejected, SampleStatus::SeqNotIncreasing);
  }
}

TEST(SessionRule, InOrderContinues) {
  for (const SourceId session : {kUnknownSource, kB}) {
    const SessionRule rule = rule_of(session);
    for (const SourceId source : {kUnknownSource, session})
      expect_decision(rule, at(kLast + 1, kLastSeq + 1), source, SessionVerdict::Continue);
  }
  // A known writer on a session whose writer is unknown never differs from it.
  expect_decision(rule_of(kUnknownSource), at(kLast + 1, kLastSeq + 1), kC, SessionVerdict::Continue);
}

// ---- transitions -------------------------------------------------------------------------------

TEST(SessionRule, ContinuedAdoptsAnUnknownWriterAndClearsTheCandidate) {
  SessionRule rule;
  EXPECT_FALSE(rule.offer(at(5, 5), kUnknownSource));
  EXPECT_EQ(rule.candidate_count(), 1);
  rule.continued(kA);
  EXPECT_EQ(rule.source(), kA);
  EXPECT_EQ(rule.candidate_count(), 0);
  rule.continued(kB);  // a known writer is never overwritten by continued()
  EXPECT_EQ(rule.source(), kA);
  rule.continued(kUnknownSource);
  EXPECT_EQ(rule.source(), kA);
}

TEST(SessionRule, BeginRecordsTheReplacedWriter) {
  SessionRule rule;
  rule.begin(kA);
  EXPECT_EQ(rule.source(), kA);
  EXPECT_EQ(rule.replaced(), kUnknownSource);
  rule.begin(kB);
  EXPECT_EQ(rule.source(), kB);
  EXPECT_EQ(rule.replaced(), kA);
  rule.begin(kB);  // the same writer again (a seq restart): the replaced one stays
  EXPECT_EQ(rule.replaced(), kA);
  EXPECT_FALSE(rule.offer(at(1, 1), kC));
  rule.begin(kA);  // back to A: B is now the replaced one
  EXPECT_EQ(rule.replaced(), kB);
  EXPECT_EQ(rule.candidate_count(), 0);
}

TEST(SessionRule, CandidateCompletesAfterConsistentSamples) {
  SessionRule rule;
  for (int k = 0; k < kTakeoverSamples - 1; ++k) EXPECT_FALSE(rule.offer(at(10 + k, 3 + k), kB)) << k;
  EXPECT_TRUE(rule.offer(at(10 + kTakeoverSamples, 3 + kTakeoverSamples), kB));
  EXPECT_EQ(rule.candidate_count(), kTakeoverSamples);
  EXPECT_EQ(rule.candidate_source(), kB);
  EXPECT_EQ(rule.candidate()[0].stamp_ns, 10);
}

TEST(SessionRule, CandidateRestartsAtAnInconsistentSample) {
  struct Case {
    const char* why;
    TwistSample sample;
    SourceId source;
  };
  const Case cases[] = {
      {"another writer", at(30, 30), kC},
      {"stamp not increasing", at(20, 30), kB},
      {"stamp going back", at(19, 30), kB},
      {"seq not increasing", at(30, 20), kB},
      {"another frame", at(30, 30, Frame::Body), kB},
  };
  for (const Case& c : cases) {
    SessionRule rule;
    ASSERT_FALSE(rule.offer(at(10, 10), kB));
    ASSERT_FALSE(rule.offer(at(20, 20), kB));
    EXPECT_FALSE(rule.offer(c.sample, c.source)) << c.why;
    EXPECT_EQ(rule.candidate_count(), 1) << c.why;
    EXPECT_TRUE(same_sample(rule.candidate()[0], c.sample)) << c.why;
    EXPECT_EQ(rule.candidate_source(), c.source) << c.why;
  }
}

TEST(SessionRule, ExtendsCandidateSaysWhetherOfferAppends) {
  SessionRule rule;
  EXPECT_FALSE(rule.extends_candidate(at(10, 10), kB));  // no candidate
  ASSERT_FALSE(rule.offer(at(10, 10), kB));
  EXPECT_TRUE(rule.extends_candidate(at(11, 11), kB));
  EXPECT_FALSE(rule.extends_candidate(at(11, 11), kC));
  EXPECT_FALSE(rule.extends_candidate(at(10, 11), kB));
  EXPECT_FALSE(rule.extends_candidate(at(11, 10), kB));
  EXPECT_FALSE(rule.extends_candidate(at(11, 11, Frame::Body), kB));
  ASSERT_FALSE(rule.offer(at(11, 11), kB));
  EXPECT_EQ(rule.candidate_count(), 2);
}

TEST(SessionRule, TakeOverIsANewSessionForAnotherWriterOrStampsForward) {
  struct Case {
    const char* why;
    SourceId session, candidate;
    std::int64_t first_stamp;
    bool new_session;
  };
  const Case cases[] = {
      {"another known writer, stamps back", kA, kB, kLast - 100, true},
      {"another known writer, stamps forward", kA, kB, kLast + 1, true},
      {"same writer, stamps forward (seq restart)", kA, kA, kLast + 1, true},
      {"same writer, stamps back (clock reset)", kA, kA, kLast - 100, false},
      {"same writer, the same stamp", kA, kA, kLast, false},
      {"unknown writer on a known session, stamps back", kA, kUnknownSource, kLast - 100, false},
      {"unknown writers, stamps forward", kUnknownSource, kUnknownSource, kLast + 1, true},
      {"unknown writers, stamps back", kUnknownSource, kUnknownSource, kLast - 1, false},
      {"known writer on an unknown session, stamps back", kUnknownSource, kB, kLast - 1, false},
  };
  for (const Case& c : cases) {
    SessionRule rule = rule_of(c.session);
    bool complete = false;
    for (int k = 0; k < kTakeoverSamples; ++k) complete = rule.offer(at(c.first_stamp + k, 1 + k), c.candidate);
    ASSERT_TRUE(complete) << c.why;
    EXPECT_EQ(rule.take_over_is_new_session(kLast), c.new_session) << c.why;
  }
}

}  // namespace
}  // namespace dualpose::test
