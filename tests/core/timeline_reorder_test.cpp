/// @file timeline_reorder_test.cpp
/// Late data and the retained history (issue 9 item 3): a late sample inside the reorder window is
/// put in its place and the body is bit for bit the integration of the same samples in stamp order
/// (random permutations within the window, every method, hold and frame, gaps included); outside
/// the window, a duplicate, a seq that does not fit, another frame or session: rejected without
/// effect. The history stays within its span and cap, allocates nothing per sample, and survives
/// an exhausted pool. SampleHistory's block operations on their own.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include "alloc_counter.hpp"
#include "timeline_support.hpp"

namespace dualpose::test {
namespace {

/// `samples` (in stamp order) in the order they arrive when each is delayed by a random amount
/// up to `max_delay_ns`.
std::vector<TwistSample> delivered(const std::vector<TwistSample>& samples, std::int64_t max_delay_ns, Rng& rng) {
  std::vector<std::pair<std::int64_t, std::size_t>> arrival;
  for (std::size_t k = 0; k < samples.size(); ++k)
    arrival.emplace_back(
        samples[k].stamp_ns + static_cast<std::int64_t>(rng() % static_cast<std::uint64_t>(max_delay_ns + 1)), k);
  std::sort(arrival.begin(), arrival.end());
  std::vector<TwistSample> out;
  for (const auto& a : arrival) out.push_back(samples[a.second]);
  return out;
}

/// Pushes `arrivals` into `body`; after each, the body must equal the in-order integration of the
/// samples received so far (checked every `check_every` arrivals, and at the end).
void expect_in_order_equivalent(BodyTimeline& body, const IntegratorConfig& cfg,
                                const std::vector<TwistSample>& arrivals, int check_every, int* reordered) {
  std::vector<TwistSample> received;
  for (std::size_t k = 0; k < arrivals.size(); ++k) {
    const PushResult r = body.push(arrivals[k]);
    ASSERT_TRUE(accepted(r.status)) << "arrival " << k << ": " << to_string(r.status);
    if (r.event == TimelineEvent::Reordered) ++*reordered;
    received.push_back(arrivals[k]);
    if ((check_every > 0 && k % static_cast<std::size_t>(check_every) == 0) || k + 1 == arrivals.size()) {
      std::vector<TwistSample> sorted = received;
      std::sort(sorted.begin(), sorted.end(),
                [](const TwistSample& a, const TwistSample& b) { return a.stamp_ns < b.stamp_ns; });
      BodyIntegrator in_order(cfg);
      for (const TwistSample& s : sorted) ASSERT_TRUE(push_accepted(in_order, s));
      ASSERT_TRUE(same_state(body.integrator().state(), in_order.state())) << "after arrival " << k;
    }
  }
}

TEST(TimelineReorder, PermutationsWithinTheWindowAreBitIdenticalToInOrder) {
  Rng rng(941);
  for (const Method method : kMethods)
    for (const Hold hold : kHolds)
      for (const Frame frame : kFrames) {
        SCOPED_TRACE(describe(method, hold, 3, frame));
        IntegratorConfig cfg = integrator_with(method, hold, 3, random_pose(rng));
        cfg.max_gap_ns = 8 * kMsNs;
        cfg.gap_policy = rng() % 2 ? GapPolicy::Reset : GapPolicy::Hold;
        StreamMaker stream(rng(), frame);
        std::vector<TwistSample> samples = stream.make(400, 0, 1);
        for (std::size_t j = 150; j < samples.size(); ++j) samples[j].stamp_ns += 9 * kMsNs;  // a gap
        for (std::size_t j = 300; j < samples.size(); ++j) samples[j].stamp_ns += 20 * kMsNs;
        BodyUnderTest body(cfg, history_with(0.1, 0.02));
        int reordered = 0;
        expect_in_order_equivalent(*body, cfg, delivered(samples, 12 * kMsNs, rng), 7, &reordered);
        EXPECT_GT(reordered, 100);
      }
}

// Property: thousands of random configurations, streams and delays (up to the window; the first
// sample may come late too), only the final state checked.
TEST(TimelineReorder, RandomPermutationsProperty) {
  Rng rng(942);
  const int cases = std::max(200, kRandomCases / 5);
  for (int c = 0; c < cases; ++c) {
    IntegratorConfig cfg = integrator_with(kMethods[rng() % kMethods.size()], kHolds[rng() % 4],
                                           1 + static_cast<int>(rng() % 4), random_pose(rng));
    cfg.max_gap_ns = (2 + static_cast<std::int64_t>(rng() % 10)) * kMsNs;
    cfg.gap_policy = rng() % 2 ? GapPolicy::Reset : GapPolicy::Hold;
    StreamMaker stream(rng(), kFrames[rng() % 2]);
    stream.period_ns = (1 + static_cast<std::int64_t>(rng() % 5)) * kMsNs;
    stream.jitter_ns = stream.period_ns / 3;
    const std::vector<TwistSample> samples = stream.make(20 + static_cast<int>(rng() % 60), 0, 1);
    const double window_s = 1e-3 * static_cast<double>(1 + rng() % 30);
    BodyUnderTest body(cfg, history_with(std::max(0.1, 2 * window_s), window_s));
    int reordered = 0;
    expect_in_order_equivalent(*body, cfg, delivered(samples, static_cast<std::int64_t>(window_s * 1e9), rng), 0,
                               &reordered);
    if (::testing::Test::HasFatalFailure()) {
      ADD_FAILURE() << "case " << c;
      return;
    }
  }
}

/// Pushes and expects a rejection without effect.
::testing::AssertionResult rejected_unchanged(BodyTimeline& body, const TwistSample& s, SourceId source,
                                              SampleStatus want) {
  const BodyState before = body.integrator().state();
  const std::size_t entries = body.history().size();
  const PushResult r = body.push(s, source);
  if (r.status != want)
    return ::testing::AssertionFailure() << to_string(r.status) << "/" << to_string(r.event) << ", expected "
                                         << to_string(want);
  if (!same_state(before, body.integrator().state())) return ::testing::AssertionFailure() << "state changed";
  if (body.history().size() != entries) return ::testing::AssertionFailure() << "history changed";
  return ::testing::AssertionSuccess();
}

TEST(TimelineReorder, WhatIsNotReorderedIsRejectedWithoutEffect) {
  const IntegratorConfig cfg;
  StreamMaker stream(943);
  const std::vector<TwistSample> samples = stream.make(100, 0, 10);
  BodyUnderTest body(cfg, history_with(0.5, 0.01));
  for (std::size_t k = 0; k < samples.size(); ++k)
    if (k != 95 && k != 80) {
      ASSERT_TRUE(accepted(body->push(samples[k], 7).status));
    }
  // Beyond the window (sample 80 is ~19 ms late, the window 10 ms).
  EXPECT_TRUE(rejected_unchanged(*body, samples[80], 7, SampleStatus::StampNotAfterLast));
  // A duplicate; a sample with a stamp held but another seq.
  EXPECT_TRUE(rejected_unchanged(*body, samples[96], 7, SampleStatus::StampNotAfterLast));
  TwistSample other_seq = samples[96];
  other_seq.seq = samples[95].seq;
  EXPECT_TRUE(rejected_unchanged(*body, other_seq, 7, SampleStatus::StampNotAfterLast));
  // Sample 95 with a seq that does not fit between its neighbours' (below, above, equal).
  for (const std::uint64_t seq : {samples[94].seq, samples[96].seq, samples[99].seq + 5, std::uint64_t{1}}) {
    TwistSample s = samples[95];
    s.seq = seq;
    EXPECT_TRUE(rejected_unchanged(*body, s, 7, SampleStatus::StampNotAfterLast)) << "seq " << seq;
  }
  // In the other frame; from the writer a newer one replaced; from a new writer (stamps back).
  TwistSample other_frame = samples[95];
  other_frame.frame = Frame::Body;
  EXPECT_TRUE(rejected_unchanged(*body, other_frame, 7, SampleStatus::StampNotAfterLast));
  EXPECT_TRUE(rejected_unchanged(*body, samples[95], 8, SampleStatus::StampNotAfterLast));
  // Then the right one is reordered.
  const PushResult r = body->push(samples[95], 7);
  EXPECT_EQ(r.status, SampleStatus::Accepted);
  EXPECT_EQ(r.event, TimelineEvent::Reordered);
  // Without a window (the default) a late sample is rejected as before.
  BodyUnderTest plain(cfg, HistoryConfig{});
  for (std::size_t k = 0; k < samples.size(); ++k)
    if (k != 95) {
      ASSERT_TRUE(accepted(plain->push(samples[k]).status));
    }
  EXPECT_TRUE(rejected_unchanged(*plain, samples[95], kUnknownSource, SampleStatus::StampNotAfterLast));
}

TEST(TimelineReorder, ALateSampleOfAnEarlierSessionIsNotPlaced) {
  const IntegratorConfig cfg;
  StreamMaker a(944), b(945);
  const std::vector<TwistSample> first = a.make(40, 0, 10);
  const std::vector<TwistSample> second = b.make(10, first.back().stamp_ns + 2 * kMsNs, 1);
  BodyUnderTest body(cfg, history_with(0.5, 0.05));
  for (std::size_t k = 0; k + 1 < first.size(); ++k) ASSERT_TRUE(accepted(body->push(first[k], 1).status));
  for (const TwistSample& s : second) ASSERT_TRUE(accepted(body->push(s, 2).status));
  // The old writer's last sample, late: from the replaced writer.
  EXPECT_TRUE(rejected_unchanged(*body, first.back(), 1, SampleStatus::WriterReplaced));
  // The same on a transport without writers: before the session's first sample, not placed.
  EXPECT_TRUE(rejected_unchanged(*body, first.back(), kUnknownSource, SampleStatus::StampNotAfterLast));
}

TEST(TimelineReorder, ALateSetPoseAndALateSampleTogether) {
  // A sample late past a set pose: the set pose's hold restarts from that sample then.
  Rng rng(946);
  for (const Method method : kMethods) {
    const IntegratorConfig cfg = integrator_with(method, Hold::Cubic);
    StreamMaker stream(rng());
    const std::vector<TwistSample> samples = stream.make(60, 0, 1);
    const Pose fix = random_pose(rng);
    const std::int64_t t = samples[40].stamp_ns + 300'000;
    BodyUnderTest late(cfg, history_with(0.5, 0.05)), on_time(cfg, history_with(0.5, 0.05));
    for (std::size_t k = 0; k < samples.size(); ++k) {
      if (k == 41) on_time->set_pose(t, fix);
      ASSERT_TRUE(accepted(on_time->push(samples[k]).status));
      if (k == 40) continue;  // arrives later
      ASSERT_TRUE(accepted(late->push(samples[k]).status));
      if (k == 39) {
        ASSERT_EQ(late->set_pose(t, fix), SetPoseStatus::Applied);  // before sample 40 came
      }
    }
    const PushResult r = late->push(samples[40]);
    ASSERT_EQ(r.event, TimelineEvent::Reordered) << to_string(r.status);
    EXPECT_TRUE(same_body(*late, *on_time)) << to_string(method);
  }
}

// ---- the history's bounds -----------------------------------------------------------------------------

TEST(TimelineHistory, StaysWithinItsSpanAndCap) {
  const IntegratorConfig cfg;
  StreamMaker stream(947);
  stream.jitter_ns = 0;
  const std::vector<TwistSample> samples = stream.make(5000, 0, 1);
  BodyUnderTest spanned(cfg, history_with(0.5));
  BodyUnderTest capped(cfg, history_with(10.0, 0.0, 64));
  for (const TwistSample& s : samples) {
    ASSERT_TRUE(accepted(spanned->push(s).status));
    ASSERT_TRUE(accepted(capped->push(s).status));
    EXPECT_LE(capped->history().size(), 64u);
  }
  // 0.5 s at 1 kHz: 500 samples kept at least, at most one block more (and the last block's).
  EXPECT_GE(spanned->history().size(), 500u);
  EXPECT_LE(spanned->history().size(), 500u + 2 * kBlockEntries);
  EXPECT_LE(spanned->history().blocks(), 500u / kBlockEntries + 3);
  EXPECT_GE(capped->history().size(), 64u - kBlockEntries);
  EXPECT_EQ(spanned.pool->in_use(), spanned->history().blocks());
  report("history_entries_0.5s_1kHz", static_cast<double>(spanned->history().size()));
  report("history_bytes_0.5s_1kHz", static_cast<double>(spanned->history().blocks() * sizeof(HistoryBlock)));
  report("sizeof_BodyTimeline", static_cast<double>(sizeof(BodyTimeline)));
  report("sizeof_HistoryBlock", static_cast<double>(sizeof(HistoryBlock)));
}

TEST(TimelineHistory, NoAllocationPerSampleOnceWarm) {
  for (const double window : {0.0, 0.02}) {
    const IntegratorConfig cfg;
    BodyUnderTest body(cfg, history_with(0.5, window));
    StreamMaker stream(948);
    const std::vector<TwistSample> warm = stream.make(2000, 0, 1);
    std::vector<TwistSample> run = stream.make(5000, warm.back().stamp_ns + kMsNs, 5000);
    int swapped = 0;
    for (std::size_t k = 1; k + 1 < run.size(); k += 10, ++swapped) std::swap(run[k], run[k + 1]);  // late by one
    for (const TwistSample& s : warm) ASSERT_TRUE(accepted(body->push(s).status));
    int accepted_count = 0;
    std::uint64_t allocations = 0;
    {
      CountAllocations count;
      for (const TwistSample& s : run) accepted_count += accepted(body->push(s).status);
      for (int k = 0; k < 100; ++k) body->set_pose(run.back().stamp_ns - 100 * kMsNs, Pose::identity());
      allocations = count.allocations();
    }
    EXPECT_EQ(allocations, 0u) << "window " << window;
    EXPECT_EQ(accepted_count, window > 0 ? 5000 : 5000 - swapped) << "window " << window;
  }
}

TEST(TimelineHistory, AnExhaustedPoolShortensHistoriesAndLosesNothing) {
  const IntegratorConfig cfg;
  const HistoryConfig history = history_with(0.5, 0.01);
  HistoryPool pool(HistoryPool::kChunkBlocks);  // 64 blocks for three bodies wanting ~33 each
  std::vector<std::unique_ptr<BodyTimeline>> bodies;
  std::vector<BodyIntegrator> references;
  for (int b = 0; b < 3; ++b) {
    bodies.push_back(std::make_unique<BodyTimeline>(cfg, history, pool));
    references.emplace_back(cfg);
  }
  StreamMaker streams[] = {StreamMaker(949), StreamMaker(950), StreamMaker(951)};
  std::vector<std::vector<TwistSample>> samples;
  for (auto& s : streams) samples.push_back(s.make(3000, 0, 1));
  for (std::size_t k = 0; k < 3000; ++k)
    for (std::size_t b = 0; b < 3; ++b) {
      ASSERT_TRUE(accepted(bodies[b]->push(samples[b][k]).status));
      references[b].push(samples[b][k]);
      ASSERT_TRUE(same_state(bodies[b]->integrator().state(), references[b].state()));
    }
  EXPECT_GT(pool.exhausted(), 0u);
  EXPECT_LE(pool.in_use(), pool.max_blocks());
  // Late samples and set poses still work inside what each body kept.
  for (std::size_t b = 0; b < 3; ++b) {
    const std::vector<TwistSample> more = streams[b].make(3, samples[b].back().stamp_ns + kMsNs, 10'000);
    ASSERT_TRUE(accepted(bodies[b]->push(more[1]).status));
    const PushResult r = bodies[b]->push(more[0]);
    EXPECT_EQ(r.event, TimelineEvent::Reordered);
    references[b].push(more[0]);
    references[b].push(more[1]);
    EXPECT_TRUE(same_state(bodies[b]->integrator().state(), references[b].state()));
  }
  bodies.clear();
  EXPECT_EQ(pool.in_use(), 0u);  // every block given back
}

// ---- SampleHistory's block operations ------------------------------------------------------------------

TEST(SampleHistory, InsertAndEraseAcrossBlocksKeepOrderAndCount) {
  Rng rng(952);
  for (int trial = 0; trial < 200; ++trial) {
    HistoryPool pool(64);
    SampleHistory h(pool);
    std::vector<std::int64_t> model;
    BodyState state;
    const int n = 1 + static_cast<int>(rng() % 80);
    for (int k = 0; k < n; ++k) {
      ASSERT_TRUE(h.make_room(state));
      h.append(HistoryEntry::of_sample(EntryKind::Sample, make_sample(10 * (k + 1), k, DualVector::zero())));
      model.push_back(10 * (k + 1));
    }
    for (int op = 0; op < 20; ++op) {
      const std::int64_t stamp = static_cast<std::int64_t>(rng() % static_cast<std::uint64_t>(10 * n + 20));
      const SampleHistory::Position p = h.first_after(stamp, true);
      const auto it = std::lower_bound(model.begin(), model.end(), stamp);
      if (it == model.end()) {
        ASSERT_TRUE(h.at_end(p)) << "stamp " << stamp;
        continue;
      }
      ASSERT_FALSE(h.at_end(p));
      ASSERT_EQ(h.at(p).stamp_ns, *it);
      if (*it == stamp || rng() % 3 == 0) {
        if (*it == stamp) {
          h.erase(p);
          model.erase(it);
        }
        continue;
      }
      ASSERT_TRUE(h.insert(p, HistoryEntry::of_sample(EntryKind::Sample, make_sample(stamp, 0, DualVector::zero()))));
      model.insert(it, stamp);
      ASSERT_EQ(h.at(p).stamp_ns, stamp);
    }
    std::vector<std::int64_t> got;
    h.for_each([&](const HistoryEntry& e) { got.push_back(e.stamp_ns); });
    ASSERT_EQ(got, model) << "trial " << trial;
    ASSERT_EQ(h.size(), model.size());
    for (const std::int64_t s : model) EXPECT_TRUE(h.holds_sample(s, 0) || s % 10 == 0);
    // Walking back from the end visits every entry.
    std::size_t walked = 0;
    for (SampleHistory::Position q = h.end(); h.prev(q);) ++walked;
    EXPECT_EQ(walked, model.size());
  }
}

TEST(SampleHistory, EntriesKeepTheirValuesBitForBit) {
  Rng rng(953);
  for (int k = 0; k < 1000; ++k) {
    const TwistSample s =
        make_sample(static_cast<std::int64_t>(rng()), rng(), random_dual_vector(rng, 1e3, 1e-3), kFrames[rng() % 2]);
    const HistoryEntry e = HistoryEntry::of_sample(EntryKind::Anchor, s);
    EXPECT_TRUE(same_sample(e.sample(), s));
    const Pose p = random_pose(rng, 1e4);
    EXPECT_TRUE(same_bits(HistoryEntry::of_set_pose(5, p).pose().raw(), p.raw()));
  }
}

}  // namespace
}  // namespace dualpose::test
