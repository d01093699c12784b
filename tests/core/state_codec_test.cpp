/// @file state_codec_test.cpp
/// The state that survives (issue 9 item 4): a body restored from the bytes of its snapshot and
/// fed the same samples is the uninterrupted body bit for bit, after every sample, for every
/// method, hold and frame, cut anywhere (mid-candidate, after a session restart, a clock reset, a
/// set pose); with its history also for late samples and set poses reaching back before the cut.
/// The record's layout is little-endian and fixed (a golden record); every truncation and
/// corruption is refused with a reason, never a crash; restore under another configuration.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "dualpose/state_codec.hpp"
#include "timeline_support.hpp"

namespace dualpose::test {
namespace {

/// A sample of an event-rich stream: mostly in order, with writer changes, seq restarts, clock
/// steps back, stale samples and set poses, so that cuts land in every kind of state.
struct Event {
  enum Kind { Sample, SetPose } kind = Sample;
  TwistSample sample;
  SourceId source = kUnknownSource;
  Pose pose;
};

/// With `with_past`, also late samples (swapped neighbours) and fixes in the recent past, which
/// reach before a cut only with the history in the snapshot.
std::vector<Event> eventful_stream(Rng& rng, Frame frame, int count, bool with_past) {
  StreamMaker stream(rng(), frame);
  std::vector<Event> out;
  std::int64_t stamp = 0;
  std::uint64_t seq = 1;
  SourceId writer = 1;
  while (static_cast<int>(out.size()) < count) {
    const unsigned pick = rng() % 40;
    if (pick == 0) writer = writer == 1 ? 2 : 1;                              // a writer change
    if (pick == 1) seq = 1;                                                   // seq restart (stamps forward)
    if (pick == 2) stamp -= 3000 * kMsNs;                                     // clock back
    if (pick == 3) stamp += 2000 * kMsNs;                                     // a gap beyond max_gap
    if (pick == 4) out.push_back({Event::SetPose, {}, 0, random_pose(rng)});  // a fix now
    const int run = 1 + static_cast<int>(rng() % 15);
    std::vector<TwistSample> samples = stream.make(run, stamp, seq);
    if (with_past && run > 3 && rng() % 2) std::swap(samples[1], samples[2]);  // one late by one
    for (const TwistSample& s : samples) out.push_back({Event::Sample, s, writer, {}});
    if (pick == 5) {  // a stale sample, and (with_past) a fix in the past
      TwistSample stale = samples.front();
      stale.stamp_ns -= 7 * kMsNs;
      out.push_back({Event::Sample, stale, writer, {}});
      if (with_past) {
        Event fix{Event::SetPose, {}, 0, random_pose(rng)};
        fix.sample.stamp_ns = samples.front().stamp_ns + 1;
        out.push_back(fix);
      }
    }
    stamp = samples.back().stamp_ns + kMsNs;
    seq = samples.back().seq + 1;
  }
  return out;
}

/// Applies an event; a set pose with stamp 0 in its sample means "now" (the body's last stamp).
struct Outcome {
  SampleStatus status = SampleStatus::Accepted;
  TimelineEvent event = TimelineEvent::None;
  SetPoseStatus set = SetPoseStatus::Applied;
  bool operator==(const Outcome& o) const { return status == o.status && event == o.event && set == o.set; }
};
Outcome apply(BodyTimeline& body, const Event& e) {
  Outcome o;
  if (e.kind == Event::Sample) {
    const PushResult r = body.push(e.sample, e.source);
    o.status = r.status;
    o.event = r.event;
  } else {
    o.set = body.set_pose(e.sample.stamp_ns != 0 ? e.sample.stamp_ns : body.stamp_ns(), e.pose);
  }
  return o;
}

/// Snapshot -> bytes -> snapshot, checking the bytes re-encode identically.
TimelineSnapshot through_bytes(const TimelineSnapshot& s) {
  const std::vector<unsigned char> bytes = encode(s);
  EXPECT_EQ(bytes.size(), encoded_size(s));
  TimelineSnapshot back;
  const DecodeResult r = decode(bytes.data(), bytes.size(), back);
  EXPECT_EQ(r.status, DecodeStatus::Ok) << r.detail;
  EXPECT_EQ(r.consumed, bytes.size());
  EXPECT_EQ(encode(back), bytes);
  return back;
}

TEST(StateCodec, RestoredAndFedTheSameSamplesIsTheUninterruptedBodyBitForBit) {
  Rng rng(961);
  for (const Method method : kMethods)
    for (const Hold hold : kHolds)
      for (const Frame frame : kFrames)
        for (const bool with_history : {false, true}) {
          SCOPED_TRACE(describe(method, hold, 3, frame) + (with_history ? " with history" : ""));
          IntegratorConfig cfg = integrator_with(method, hold, 3, random_pose(rng));
          cfg.gap_policy = rng() % 2 ? GapPolicy::Reset : GapPolicy::Hold;
          const HistoryConfig history = history_with(0.2, with_history ? 0.01 : 0.0);
          const std::vector<Event> events = eventful_stream(rng, frame, 400, with_history);
          for (int cut_trial = 0; cut_trial < 4; ++cut_trial) {
            const std::size_t cut = rng() % events.size();
            BodyUnderTest original(cfg, history), restored(cfg, history);
            for (std::size_t k = 0; k < cut; ++k) apply(*original, events[k]);
            const TimelineSnapshot snap = through_bytes(original->snapshot(with_history));
            ASSERT_EQ(restored->restore(snap), RestoreStatus::Restored);
            ASSERT_TRUE(same_body(*restored, *original)) << "right after the restore, cut " << cut;
            for (std::size_t k = cut; k < events.size(); ++k) {
              const Outcome a = apply(*original, events[k]), b = apply(*restored, events[k]);
              ASSERT_TRUE(a == b) << "event " << k << " (cut " << cut << "): " << to_string(a.status) << " vs "
                                  << to_string(b.status) << ", " << to_string(a.set) << " vs " << to_string(b.set);
              ASSERT_TRUE(same_body(*restored, *original)) << "event " << k << " (cut " << cut << ")";
            }
          }
        }
}

// With the history in the snapshot, a late sample and a set pose that reach back before the cut
// do what they do in the uninterrupted body; without it they are refused.
TEST(StateCodec, HistoryInTheSnapshotLetsRewindsReachBeforeTheCut) {
  Rng rng(962);
  for (const Method method : kMethods) {
    const IntegratorConfig cfg = integrator_with(method, Hold::Cubic, 2, random_pose(rng));
    const HistoryConfig history = history_with(0.2, 0.02);
    StreamMaker stream(rng());
    const std::vector<TwistSample> samples = stream.make(200, 0, 1);
    BodyUnderTest original(cfg, history), with(cfg, history), without(cfg, history);
    for (std::size_t k = 0; k < samples.size(); ++k)
      if (k != 190) original->push(samples[k]);
    ASSERT_EQ(with->restore(through_bytes(original->snapshot(true))), RestoreStatus::Restored);
    ASSERT_EQ(without->restore(through_bytes(original->snapshot(false))), RestoreStatus::Restored);
    EXPECT_EQ(with->history().size(), original->history().size());
    const PushResult a = original->push(samples[190]), b = with->push(samples[190]), c = without->push(samples[190]);
    EXPECT_EQ(a.event, TimelineEvent::Reordered);
    EXPECT_EQ(b.event, TimelineEvent::Reordered);
    EXPECT_EQ(c.status, SampleStatus::StampNotAfterLast);
    const Pose fix = random_pose(rng);
    EXPECT_EQ(original->set_pose(samples[100].stamp_ns, fix), SetPoseStatus::Rewound);
    EXPECT_EQ(with->set_pose(samples[100].stamp_ns, fix), SetPoseStatus::Rewound);
    EXPECT_EQ(without->set_pose(samples[100].stamp_ns, fix), SetPoseStatus::TooOld);
    EXPECT_TRUE(same_body(*with, *original));
  }
}

TEST(StateCodec, GoldenRecordLayout) {
  TimelineSnapshot s;
  s.method = Method::RodriguesRk4;
  s.order = 3;
  s.core.pose =
      Pose::from_unchecked_dual_quaternion({Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0), Eigen::Quaterniond(-0.5, 0, 0, 0)});
  s.core.stamp_ns[0] = -2;
  s.core.stamp_ns[1] = 0x0102030405060708;
  s.core.seq = 0x1122334455667788u;
  s.core.history = 2;
  s.core.frame = Frame::Body;
  s.core.twist[1].dual.z() = 1.5;
  s.session.source = 0xAABBCCDDEEFF0011u;
  s.session.candidate_count = 1;
  s.session.candidate[0].stamp_ns = 7;
  const std::vector<unsigned char> b = encode(s);
  ASSERT_EQ(b.size(), kRecordBytes);
  ASSERT_EQ(kRecordBytes, 646u);
  auto bytes_at = [&](std::size_t offset, std::vector<unsigned char> want) {
    return std::vector<unsigned char>(b.begin() + static_cast<long>(offset),
                                      b.begin() + static_cast<long>(offset + want.size())) == want;
  };
  EXPECT_TRUE(bytes_at(0, {'D', 'P', 'B', 'S', 1, 0, 0, 0}));            // magic, version 1, flags 0
  EXPECT_TRUE(bytes_at(8, {0x7a, 0x02, 0, 0}));                          // 646 - 12 = 634 = 0x27a
  EXPECT_TRUE(bytes_at(12, {2, 3, 0, 0}));                               // rodrigues-rk4, n = 3
  EXPECT_TRUE(bytes_at(16, {0, 0, 0, 0, 0, 0, 0, 0}));                   // pose real w = 0.0
  EXPECT_TRUE(bytes_at(24, {0, 0, 0, 0, 0, 0, 0xf0, 0x3f}));             // pose real x = 1.0
  EXPECT_TRUE(bytes_at(48, {0, 0, 0, 0, 0, 0, 0xe0, 0xbf}));             // pose dual w = -0.5
  const std::size_t twist1_dual_z = 16 + 8 * (8 + 8 + 6 + 6 + 5);        // pose, chart, v, twist 0, 5 of twist 1
  EXPECT_TRUE(bytes_at(twist1_dual_z, {0, 0, 0, 0, 0, 0, 0xf8, 0x3f}));  // 1.5
  const std::size_t stamps = 16 + 8 * (8 + 8 + 6 + 24);
  EXPECT_TRUE(bytes_at(stamps, {0xfe, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff}));  // -2
  EXPECT_TRUE(bytes_at(stamps + 8, {8, 7, 6, 5, 4, 3, 2, 1}));
  EXPECT_TRUE(bytes_at(stamps + 32, {0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11}));  // seq
  EXPECT_TRUE(bytes_at(stamps + 40, {2, 1}));                                            // hold samples, frame body
  const std::size_t session = 16 + kBodyStateBytes;
  EXPECT_TRUE(bytes_at(session, {0x11, 0x00, 0xff, 0xee, 0xdd, 0xcc, 0xbb, 0xaa}));
  EXPECT_TRUE(bytes_at(session + 24, {1, 7, 0, 0, 0, 0, 0, 0, 0}));  // candidate count, its stamp
  TimelineSnapshot back;
  ASSERT_EQ(decode(b.data(), b.size(), back).status, DecodeStatus::Ok);
  EXPECT_TRUE(same_state(back.core, s.core));
  EXPECT_TRUE(same_session(back.session, s.session));
}

/// A valid record of a body with history, to corrupt.
std::vector<unsigned char> sample_record(bool with_history) {
  Rng rng(963);
  BodyUnderTest body(integrator_with(Method::CayleyRk4, Hold::Linear), history_with(0.1, 0.01));
  StreamMaker stream(964);
  for (const TwistSample& s : stream.make(40, 0, 1)) body->push(s, 5);
  body->set_pose(body->stamp_ns() - 3 * kMsNs, random_pose(rng));
  body->push(make_sample(0, 1, stream.w0), 5);  // a candidate pending
  return encode(body->snapshot(with_history));
}

TEST(StateCodec, EveryTruncationIsRefused) {
  for (const bool with_history : {false, true}) {
    const std::vector<unsigned char> full = sample_record(with_history);
    for (std::size_t n = 0; n < full.size(); ++n) {
      TimelineSnapshot out;
      const DecodeResult r = decode(full.data(), n, out);
      ASSERT_NE(r.status, DecodeStatus::Ok) << "length " << n;
      ASSERT_TRUE(r.status == DecodeStatus::Truncated) << "length " << n << ": " << to_string(r.status);
    }
    // A record followed by more bytes decodes, and says where it ended.
    std::vector<unsigned char> two = full;
    two.insert(two.end(), full.begin(), full.end());
    TimelineSnapshot out;
    const DecodeResult r = decode(two.data(), two.size(), out);
    EXPECT_EQ(r.status, DecodeStatus::Ok);
    EXPECT_EQ(r.consumed, full.size());
  }
}

TEST(StateCodec, CorruptRecordsAreRefusedWithAReason) {
  const std::vector<unsigned char> good = sample_record(true);
  struct Case {
    const char* what;
    std::size_t offset;
    std::vector<unsigned char> bytes;
    DecodeStatus want;
  };
  const std::size_t core = 16, session = 16 + kBodyStateBytes;
  const std::size_t history = kRecordBytes;
  const std::size_t entries = history + kBodyStateBytes + 4;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto f64 = [](double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, 8);
    std::vector<unsigned char> out;
    for (int i = 0; i < 8; ++i) out.push_back(static_cast<unsigned char>(bits >> (8 * i)));
    return out;
  };
  const Case cases[] = {
      {"magic", 0, {'X'}, DecodeStatus::BadMagic},
      {"version 2", 4, {2, 0}, DecodeStatus::UnsupportedVersion},
      {"unknown flag", 6, {3, 0}, DecodeStatus::BadValue},
      {"size beyond the bytes", 8, {0xff, 0xff, 0, 0}, DecodeStatus::Truncated},
      {"method 4 (one past cayley-magnus4)", 12, {4}, DecodeStatus::BadValue},
      {"order 0", 13, {0}, DecodeStatus::BadValue},
      {"order 17", 13, {17}, DecodeStatus::BadValue},
      {"reserved", 14, {1}, DecodeStatus::BadValue},
      {"pose NaN", core, f64(nan), DecodeStatus::BadValue},
      {"pose not unit", core, f64(3.0), DecodeStatus::BadValue},
      {"chart origin not unit", core + 64, f64(0.0), DecodeStatus::BadValue},
      {"rodrigues inf", core + 128, f64(std::numeric_limits<double>::infinity()), DecodeStatus::BadValue},
      {"twist NaN", core + 176 + 8, f64(nan), DecodeStatus::BadValue},
      {"hold count 5", core + kBodyStateBytes - 2, {5}, DecodeStatus::BadValue},
      {"frame 2", core + kBodyStateBytes - 1, {2}, DecodeStatus::BadValue},
      {"stamps not increasing", core + 368, {0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x7f}, DecodeStatus::BadValue},
      {"candidate complete", session + 24, {3}, DecodeStatus::BadValue},
      {"candidate frame", session + 25 + 16, {9}, DecodeStatus::BadValue},
      {"history count", entries - 4, {0xff, 0, 0, 0}, DecodeStatus::BadSize},
      {"entry kind 3", entries + 16, {3}, DecodeStatus::BadValue},
      {"entry frame 2", entries + 17, {2}, DecodeStatus::BadValue},
      {"entry NaN", entries + 18, f64(nan), DecodeStatus::BadValue},
      {"entries out of order", entries + kEntryBytes, {0, 0, 0, 0, 0, 0, 0, 0x80}, DecodeStatus::BadValue},
  };
  for (const Case& c : cases) {
    std::vector<unsigned char> bad = good;
    ASSERT_LE(c.offset + c.bytes.size(), bad.size()) << c.what;
    std::copy(c.bytes.begin(), c.bytes.end(), bad.begin() + static_cast<long>(c.offset));
    TimelineSnapshot out;
    out.order = 99;  // untouched on failure
    const DecodeResult r = decode(bad.data(), bad.size(), out);
    EXPECT_EQ(r.status, c.want) << c.what << ": " << to_string(r.status) << " (" << r.detail << ")";
    EXPECT_NE(std::string(r.detail), "") << c.what;
    EXPECT_EQ(out.order, 99) << c.what;
  }
}

// Random single-byte and bit corruptions: decode never crashes (ASan in CI), and whatever it
// accepts is a state a body takes (restore() succeeds) and then integrates finite poses.
TEST(StateCodec, RandomCorruptionsNeverCrashAndWhatDecodesRestores) {
  Rng rng(965);
  const std::vector<unsigned char> good = sample_record(true);
  const IntegratorConfig cfg;
  const HistoryConfig history = history_with(0.1, 0.01);
  int accepted_count = 0;
  const int cases = std::max(1000, kRandomCases);
  for (int c = 0; c < cases; ++c) {
    std::vector<unsigned char> bad = good;
    const int flips = 1 + static_cast<int>(rng() % 3);
    for (int f = 0; f < flips; ++f) {
      const std::size_t at = rng() % bad.size();
      if (rng() % 2)
        bad[at] ^= static_cast<unsigned char>(1u << (rng() % 8));
      else
        bad[at] = static_cast<unsigned char>(rng());
    }
    TimelineSnapshot out;
    const DecodeResult r = decode(bad.data(), bad.size(), out);
    if (r.status != DecodeStatus::Ok) continue;
    ++accepted_count;
    BodyUnderTest body(cfg, history);
    const RestoreStatus rs = body->restore(out);
    ASSERT_NE(rs, RestoreStatus::Invalid) << "case " << c;
    StreamMaker stream(rng());
    for (const TwistSample& s : stream.make(20, 0, 1)) body->push(s);  // whatever it makes of them
    ASSERT_TRUE(body->pose().allFinite()) << "case " << c;
  }
  report("codec_random_corruptions_decoded", accepted_count);
}

TEST(StateCodec, RestoreUnderAnotherConfiguration) {
  Rng rng(966);
  StreamMaker stream(rng());
  const std::vector<TwistSample> samples = stream.make(100, 0, 1);
  const IntegratorConfig rk4 = integrator_with(Method::CayleyRk4, Hold::Linear, 2, random_pose(rng));
  BodyUnderTest body(rk4, history_with(0.5));
  for (const TwistSample& s : samples) body->push(s);
  const TimelineSnapshot snap = through_bytes(body->snapshot(true));
  // Another method: the pose, stamps and seq carry over, the chart is derived afresh.
  BodyUnderTest other_method(integrator_with(Method::RodriguesRk4, Hold::Linear, 2), history_with(0.5));
  EXPECT_EQ(other_method->restore(snap), RestoreStatus::Recharted);
  EXPECT_TRUE(same_bits(other_method->pose().raw(), body->pose().raw()));
  EXPECT_EQ(other_method->stamp_ns(), body->stamp_ns());
  EXPECT_EQ(other_method->history().size(), 0u);
  IntegratorConfig fresh_cfg = integrator_with(Method::RodriguesRk4, Hold::Linear, 2, body->pose());
  BodyIntegrator fresh(fresh_cfg);
  fresh.restore_rechart(body->integrator().state());
  const std::vector<TwistSample> more = stream.make(50, body->stamp_ns() + kMsNs, 1000);
  for (const TwistSample& s : more) {
    ASSERT_TRUE(accepted(other_method->push(s).status));
    fresh.push(s);
  }
  EXPECT_TRUE(same_state(other_method->integrator().state(), fresh.state()));
  // The same method, another hold: the history does not replay to the state, so it is dropped.
  BodyUnderTest cubic(integrator_with(Method::CayleyRk4, Hold::Cubic, 2), history_with(0.5));
  EXPECT_EQ(cubic->restore(snap), RestoreStatus::HistoryDropped);
  EXPECT_TRUE(same_state(cubic->integrator().state(), body->integrator().state()));
  EXPECT_EQ(cubic->history().size(), 0u);
  // An invalid snapshot changes nothing.
  TimelineSnapshot broken = snap;
  broken.core.history = 9;
  const BodyState before = cubic->integrator().state();
  EXPECT_EQ(cubic->restore(broken), RestoreStatus::Invalid);
  EXPECT_TRUE(same_state(cubic->integrator().state(), before));
}

TEST(StateCodec, SizesAreAsDocumented) {
  EXPECT_EQ(kBodyStateBytes, 410u);
  EXPECT_EQ(kSampleBytes, 65u);
  EXPECT_EQ(kEntryBytes, 82u);
  TimelineSnapshot s;
  EXPECT_EQ(encoded_size(s), kRecordBytes);
  s.has_history = true;
  s.history.resize(3);
  EXPECT_EQ(encoded_size(s), kRecordBytes + kBodyStateBytes + 4 + 3 * kEntryBytes);
  std::vector<unsigned char> small(kRecordBytes);
  EXPECT_EQ(encode(s, small.data(), small.size()), 0u);  // too small: nothing written
  report("state_record_bytes", static_cast<double>(kRecordBytes));
}

}  // namespace
}  // namespace dualpose::test
