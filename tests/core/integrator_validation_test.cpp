/// @file integrator_validation_test.cpp
/// Validation of each twist sample by BodyIntegrator::push (docs/protocol.md §Integration):
/// every SampleStatus reason, "a rejected sample changes nothing" (the state's bytes are identical
/// before and after), "accepted data is never lost" (after rejections the integrator is bit-for-bit
/// the twin that only saw the good samples), gap policies, config validation, int64 stamp edges.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "integrator_support.hpp"

namespace dualpose::test {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();

/// A smooth, non-constant twist (so that holds differ), rad/s and m/s.
DualVector wavy_twist(int k) {
  const double t = 0.01 * k;
  return {Eigen::Vector3d(0.7 * std::sin(3.0 * t) + 0.2, -0.4 + 0.3 * std::cos(5.0 * t), 0.9 * std::sin(2.0 * t + 1.0)),
          Eigen::Vector3d(0.5 + 0.1 * t, -1.2 * std::cos(t), 0.3 * std::sin(7.0 * t))};
}

/// The object representation of the state, padding included.
using StateBytes = std::array<unsigned char, sizeof(BodyState)>;
StateBytes bytes_of(const BodyIntegrator& body) {
  StateBytes out;
  std::memcpy(out.data(), static_cast<const void*>(&body.state()), sizeof(BodyState));
  return out;
}

/// Pushes a sample that must be rejected with `want`, and checks that nothing changed.
::testing::AssertionResult rejected_without_effect(BodyIntegrator& body, const TwistSample& s, SampleStatus want) {
  const StateBytes before = bytes_of(body);
  const bool started = body.started();
  const std::int64_t stamp = body.stamp_ns();
  const std::uint64_t seq = body.seq();
  const SampleStatus got = body.push(s);
  if (got != want)
    return ::testing::AssertionFailure() << "status " << to_string(got) << ", expected " << to_string(want)
                                         << " (stamp " << s.stamp_ns << ", seq " << s.seq << ")";
  if (bytes_of(body) != before) return ::testing::AssertionFailure() << to_string(want) << ": state bytes changed";
  if (body.started() != started || body.stamp_ns() != stamp || body.seq() != seq)
    return ::testing::AssertionFailure() << to_string(want) << ": observers changed";
  return ::testing::AssertionSuccess();
}

// ---- statuses -----------------------------------------------------------------------------------

TEST(IntegratorValidation, FirstSampleSetsStartAndKeepsInitialPose) {
  Rng rng(11);
  IntegratorConfig cfg;
  cfg.initial = random_pose(rng);
  BodyIntegrator body(cfg);
  EXPECT_FALSE(body.started());
  EXPECT_TRUE(same_bits(body.pose().raw(), cfg.initial.raw()));
  EXPECT_EQ(body.push(make_sample(123, 7, wavy_twist(0), Frame::Body)), SampleStatus::FirstSample);
  EXPECT_TRUE(body.started());
  EXPECT_EQ(body.stamp_ns(), 123);
  EXPECT_EQ(body.seq(), 7u);
  EXPECT_EQ(body.state().frame, Frame::Body);
  EXPECT_TRUE(same_bits(body.pose().raw(), cfg.initial.raw()));
  EXPECT_EQ(body.push(make_sample(123 + kMs, 8, wavy_twist(1), Frame::Body)), SampleStatus::Accepted);
  EXPECT_FALSE(same_bits(body.pose().raw(), cfg.initial.raw()));
}

TEST(IntegratorValidation, NonFiniteInEveryComponentIsRejected) {
  const IntegratorConfig cfg;
  for (const bool started : {false, true}) {
    for (int component = 0; component < 6; ++component) {
      for (const double bad : {kNaN, kInf, -kInf}) {
        BodyIntegrator body(cfg);
        if (started) {
          for (int k = 0; k < 3; ++k) ASSERT_TRUE(push_accepted(body, make_sample(k * kMs, k + 1, wavy_twist(k))));
        }
        DualVector w = wavy_twist(5);
        (component < 3 ? w.primal : w.dual)[component % 3] = bad;
        EXPECT_TRUE(rejected_without_effect(body, make_sample(10 * kMs, 10, w), SampleStatus::NonFinite))
            << "component " << component << " = " << bad << (started ? " (later sample)" : " (first sample)");
      }
    }
  }
}

TEST(IntegratorValidation, StampEqualOrOlderIsRejected) {
  const IntegratorConfig cfg;
  BodyIntegrator body(cfg);
  ASSERT_TRUE(push_accepted(body, make_sample(5 * kMs, 1, wavy_twist(0))));
  ASSERT_TRUE(push_accepted(body, make_sample(6 * kMs, 2, wavy_twist(1))));
  for (const std::int64_t stamp : {6 * kMs, 6 * kMs - 1, 5 * kMs, 5 * kMs + 1, std::int64_t{0}, -6 * kMs, kMin})
    EXPECT_TRUE(rejected_without_effect(body, make_sample(stamp, 3, wavy_twist(2)), SampleStatus::StampNotAfterLast))
        << "stamp " << stamp;
  EXPECT_EQ(body.push(make_sample(6 * kMs + 1, 3, wavy_twist(2))), SampleStatus::Accepted);  // 1 ns later is fine
}

TEST(IntegratorValidation, SeqEqualOrLowerIsRejected) {
  const IntegratorConfig cfg;
  BodyIntegrator body(cfg);
  ASSERT_TRUE(push_accepted(body, make_sample(0, 40, wavy_twist(0))));
  ASSERT_TRUE(push_accepted(body, make_sample(kMs, 41, wavy_twist(1))));
  for (const std::uint64_t seq : {41u, 40u, 1u, 0u})
    EXPECT_TRUE(rejected_without_effect(body, make_sample(2 * kMs, seq, wavy_twist(2)), SampleStatus::SeqNotIncreasing))
        << "seq " << seq;
  EXPECT_EQ(body.push(make_sample(2 * kMs, 1000, wavy_twist(2))), SampleStatus::Accepted);  // gaps in seq are fine
  EXPECT_EQ(body.seq(), 1000u);
}

TEST(IntegratorValidation, RatesBeyondBoundsAreRejected) {
  IntegratorConfig cfg;
  cfg.max_angular_rate = 10.0;
  cfg.max_linear_rate = 5.0;
  for (const bool started : {false, true}) {
    BodyIntegrator body(cfg);
    std::int64_t t = 0;
    std::uint64_t seq = 1;
    if (started) {
      ASSERT_TRUE(push_accepted(body, make_sample(t++, seq++, wavy_twist(0))));
    }
    // |w| = 10 and |v| = 5 exactly are within bounds ("above is rejected").
    const DualVector at_bounds{Eigen::Vector3d(6.0, 8.0, 0.0), Eigen::Vector3d(0.0, 3.0, -4.0)};
    DualVector fast_w = at_bounds, fast_v = at_bounds;
    fast_w.primal.z() = 1e-6;
    fast_v.dual.x() = -1e-6;
    EXPECT_TRUE(rejected_without_effect(body, make_sample(t, seq, fast_w), SampleStatus::AngularRateTooLarge));
    EXPECT_TRUE(rejected_without_effect(body, make_sample(t, seq, fast_v), SampleStatus::LinearRateTooLarge));
    const DualVector huge{Eigen::Vector3d(0.0, -1e6, 0.0), Eigen::Vector3d(1e6, 0.0, 0.0)};
    EXPECT_TRUE(rejected_without_effect(body, make_sample(t, seq, {huge.primal, at_bounds.dual}),
                                        SampleStatus::AngularRateTooLarge));
    EXPECT_TRUE(rejected_without_effect(body, make_sample(t, seq, {at_bounds.primal, huge.dual}),
                                        SampleStatus::LinearRateTooLarge));
    EXPECT_TRUE(accepted(body.push(make_sample(t, seq, at_bounds)))) << (started ? "later" : "first");
  }
}

TEST(IntegratorValidation, FrameChangeIsRejected) {
  const IntegratorConfig cfg;
  for (const Frame frame : kFrames) {
    const Frame other = frame == Frame::Space ? Frame::Body : Frame::Space;
    BodyIntegrator body(cfg);
    ASSERT_TRUE(push_accepted(body, make_sample(0, 1, wavy_twist(0), frame)));
    EXPECT_TRUE(rejected_without_effect(body, make_sample(kMs, 2, wavy_twist(1), other), SampleStatus::FrameChanged));
    ASSERT_TRUE(push_accepted(body, make_sample(kMs, 2, wavy_twist(1), frame)));
    EXPECT_TRUE(
        rejected_without_effect(body, make_sample(2 * kMs, 3, wavy_twist(2), other), SampleStatus::FrameChanged));
    EXPECT_EQ(body.state().frame, frame);
  }
}

// ---- gaps ---------------------------------------------------------------------------------------

TEST(IntegratorValidation, GapAtTheLimitIsAnOrdinaryInterval) {
  for (const GapPolicy policy : {GapPolicy::Reset, GapPolicy::Hold}) {
    IntegratorConfig cfg;
    cfg.max_gap_ns = 100 * kMs;
    cfg.gap_policy = policy;
    BodyIntegrator body(cfg);
    ASSERT_TRUE(push_accepted(body, make_sample(0, 1, wavy_twist(0))));
    EXPECT_EQ(body.push(make_sample(cfg.max_gap_ns, 2, wavy_twist(1))), SampleStatus::Accepted) << to_string(policy);
    EXPECT_EQ(body.push(make_sample(2 * cfg.max_gap_ns + 1, 3, wavy_twist(2))),
              policy == GapPolicy::Reset ? SampleStatus::AcceptedGapReset : SampleStatus::AcceptedGapHeld);
  }
}

// Reset: the pose is kept, nothing is integrated across the gap, and the body restarts at the new
// sample: afterwards it is the twin that started there with that pose (bitwise).
TEST(IntegratorValidation, GapResetKeepsPoseAndRestartsHold) {
  Rng rng(12);
  for (const Method method : {Method::CayleyRk4, Method::CayleyExact}) {
    for (const Hold hold : kHolds) {
      for (const Frame frame : kFrames) {
        SCOPED_TRACE(describe(method, hold, 2, frame));
        IntegratorConfig cfg = config_with(method, hold);
        cfg.max_gap_ns = 50 * kMs;
        cfg.gap_policy = GapPolicy::Reset;
        cfg.initial = random_pose(rng);
        BodyIntegrator body(cfg);
        std::uint64_t seq = 1;
        for (int k = 0; k < 6; ++k)
          ASSERT_TRUE(push_accepted(body, make_sample(k * 10 * kMs, seq++, wavy_twist(k), frame)));
        const Pose before = body.pose();
        const std::int64_t restart = body.stamp_ns() + cfg.max_gap_ns + 1;
        ASSERT_EQ(body.push(make_sample(restart, seq++, wavy_twist(20), frame)), SampleStatus::AcceptedGapReset);
        EXPECT_TRUE(same_bits(body.pose().raw(), before.raw()));
        EXPECT_EQ(body.stamp_ns(), restart);
        EXPECT_EQ(body.seq(), seq - 1);
        EXPECT_EQ(body.state().history, 1);

        IntegratorConfig twin_cfg = cfg;
        twin_cfg.initial = before;
        BodyIntegrator twin(twin_cfg);
        ASSERT_EQ(twin.push(make_sample(restart, seq - 1, wavy_twist(20), frame)), SampleStatus::FirstSample);
        for (int k = 21; k < 27; ++k) {
          const TwistSample s = make_sample(restart + (k - 20) * 10 * kMs, seq++, wavy_twist(k), frame);
          ASSERT_TRUE(push_accepted(body, s));
          ASSERT_TRUE(push_accepted(twin, s));
          ASSERT_TRUE(same_bits(body.pose().raw(), twin.pose().raw())) << "after the reset, sample " << k;
        }
      }
    }
  }
}

// Hold: the last twist is held constant across the gap (whatever the configured hold), then the
// configured hold resumes from the gap's sample: the twin that started there with that pose.
TEST(IntegratorValidation, GapHoldIntegratesLastTwistAcrossGap) {
  Rng rng(13);
  for (const Hold hold : kHolds) {
    for (const Frame frame : kFrames) {
      SCOPED_TRACE(describe(Method::CayleyExact, hold, 2, frame));
      IntegratorConfig cfg = config_with(Method::CayleyExact, hold);
      cfg.max_gap_ns = 50 * kMs;
      cfg.gap_policy = GapPolicy::Hold;
      cfg.initial = random_pose(rng);
      BodyIntegrator body(cfg);
      std::uint64_t seq = 1;
      for (int k = 0; k < 5; ++k)
        ASSERT_TRUE(push_accepted(body, make_sample(k * 10 * kMs, seq++, wavy_twist(k), frame)));
      const Pose before = body.pose();
      const DualVector last = wavy_twist(4);
      const std::int64_t gap = 750 * kMs + 3;
      const std::int64_t after_gap = body.stamp_ns() + gap;
      ASSERT_EQ(body.push(make_sample(after_gap, seq++, wavy_twist(30), frame)), SampleStatus::AcceptedGapHeld);
      EXPECT_TRUE(
          pose_near(body.pose(), constant_twist_pose(before, last, frame, static_cast<double>(gap) * 1e-9), 1e-13));
      EXPECT_EQ(body.stamp_ns(), after_gap);

      IntegratorConfig twin_cfg = cfg;
      twin_cfg.initial = body.pose();
      BodyIntegrator twin(twin_cfg);
      ASSERT_EQ(twin.push(make_sample(after_gap, seq - 1, wavy_twist(30), frame)), SampleStatus::FirstSample);
      // The held gap leaves two samples in the history (the synthetic held one and the new one), so
      // the cubic hold is still in its linear fallback for the next interval, like the twin.
      const TwistSample next = make_sample(after_gap + 10 * kMs, seq++, wavy_twist(31), frame);
      ASSERT_TRUE(push_accepted(body, next));
      ASSERT_TRUE(push_accepted(twin, next));
      EXPECT_TRUE(same_bits(body.pose().raw(), twin.pose().raw()));
    }
  }
}

// ---- rejections lose nothing ----------------------------------------------------------------------

// Interleaves every kind of bad sample with good ones, for every method, hold and frame; the
// integrator must end bit-for-bit equal to a twin fed only the good samples (after every good one).
TEST(IntegratorValidation, RejectedSamplesLoseNoAcceptedData) {
  Rng rng(14);
  for (const Method method : kMethods) {
    for (const Hold hold : kHolds) {
      for (const Frame frame : kFrames) {
        SCOPED_TRACE(describe(method, hold, 3, frame));
        IntegratorConfig cfg = config_with(method, hold, 3);
        cfg.max_angular_rate = 50.0;
        cfg.max_linear_rate = 20.0;
        cfg.initial = random_pose(rng);
        BodyIntegrator body(cfg), twin(cfg);
        const Frame other = frame == Frame::Space ? Frame::Body : Frame::Space;
        std::int64_t t = 1000;
        std::uint64_t seq = 5;
        for (int k = 0; k < 60; ++k) {
          const DualVector w = wavy_twist(k);
          if (k > 0) {
            // Bad samples relative to the last accepted one; each is otherwise plausible.
            const std::int64_t next_t = t + 7 * kMs;
            DualVector nan_w = w;
            nan_w.dual[k % 3] = kNaN;
            DualVector fast = w;
            fast.primal.x() += 60.0;  // |w| >= 58 > 50
            DualVector quick = w;
            quick.dual.z() += 25.0;  // |v| >= 23 > 20
            const std::array<std::pair<TwistSample, SampleStatus>, 8> bad{{
                {make_sample(next_t, seq + 1, nan_w, frame), SampleStatus::NonFinite},
                {make_sample(t, seq + 1, w, frame), SampleStatus::StampNotAfterLast},
                {make_sample(t - 3 * kMs, seq + 1, w, frame), SampleStatus::StampNotAfterLast},
                {make_sample(next_t, seq, w, frame), SampleStatus::SeqNotIncreasing},
                {make_sample(next_t, seq - 1, w, frame), SampleStatus::SeqNotIncreasing},
                {make_sample(next_t, seq + 1, fast, frame), SampleStatus::AngularRateTooLarge},
                {make_sample(next_t, seq + 1, quick, frame), SampleStatus::LinearRateTooLarge},
                {make_sample(next_t, seq + 1, w, other), SampleStatus::FrameChanged},
            }};
            for (int j = 0; j < 1 + k % 3; ++j) {
              const auto& [s, why] = bad[static_cast<std::size_t>((k + 5 * j) % 8)];
              ASSERT_TRUE(rejected_without_effect(body, s, why)) << "sample " << k;
            }
            t = next_t + (k % 4) * kMs;  // irregular spacing
            seq += 1 + k % 2;            // seq may skip
          }
          const TwistSample good = make_sample(t, seq, w, frame);
          const SampleStatus a = body.push(good), b = twin.push(good);
          ASSERT_TRUE(accepted(a)) << to_string(a);
          ASSERT_EQ(a, b);
          ASSERT_TRUE(same_state(body.state(), twin.state())) << "after good sample " << k;
        }
      }
    }
  }
}

// ---- configuration --------------------------------------------------------------------------------

TEST(IntegratorValidation, BadConfigurationThrowsNamingTheField) {
  struct Case {
    const char* field;  ///< must appear in the message
    void (*mutate)(IntegratorConfig&);
  };
  const Case cases[] = {
      {"order", [](IntegratorConfig& c) { c.order = 0; }},
      {"order", [](IntegratorConfig& c) { c.order = -1; }},
      {"order", [](IntegratorConfig& c) { c.order = CayleyOrder::kMaxOrder + 1; }},
      {"max_step_s", [](IntegratorConfig& c) { c.max_step_s = 0.0; }},
      {"max_step_s", [](IntegratorConfig& c) { c.max_step_s = -1e-3; }},
      {"max_step_s", [](IntegratorConfig& c) { c.max_step_s = kNaN; }},
      {"max_step_s", [](IntegratorConfig& c) { c.max_step_s = kInf; }},
      {"max_step_angle", [](IntegratorConfig& c) { c.max_step_angle = 0.0; }},
      {"max_step_angle", [](IntegratorConfig& c) { c.max_step_angle = kNaN; }},
      // Lower bounds: a tiny step would let one sample take ~10^12 substeps.
      {"max_step_s", [](IntegratorConfig& c) { c.max_step_s = 0.5 * kMinStepS; }},
      {"max_step_angle", [](IntegratorConfig& c) { c.max_step_angle = 0.5 * kMinStepAngle; }},
      // The worst case per sample (an interval of max_gap_ns at max_angular_rate) is bounded.
      {"max_step_s",
       [](IntegratorConfig& c) {
         c.max_step_s = 1e-5;
         c.max_gap_ns = 20'000'000'000;  // 2e6 substeps of 10 us
       }},
      {"max_step_angle", [](IntegratorConfig& c) { c.max_angular_rate = 1e6; }},  // 4e6 substeps of 0.25 rad
      {"max_angular_rate", [](IntegratorConfig& c) { c.max_angular_rate = -1.0; }},
      {"max_angular_rate", [](IntegratorConfig& c) { c.max_angular_rate = kInf; }},
      {"max_linear_rate", [](IntegratorConfig& c) { c.max_linear_rate = 0.0; }},
      {"max_linear_rate", [](IntegratorConfig& c) { c.max_linear_rate = kNaN; }},
      {"max_gap_ns", [](IntegratorConfig& c) { c.max_gap_ns = 0; }},
      {"max_gap_ns", [](IntegratorConfig& c) { c.max_gap_ns = -1; }},
      {"initial",
       [](IntegratorConfig& c) {
         c.initial = Pose::from_dual_quaternion({Eigen::Quaterniond(1, 0, 0, 0), Eigen::Quaterniond(0, kNaN, 0, 0)});
       }},
      {"initial",
       [](IntegratorConfig& c) {
         c.initial = Pose::from_dual_quaternion({Eigen::Quaterniond(kInf, 0, 0, 0), Eigen::Quaterniond(0, 0, 0, 0)});
       }},
  };
  for (const Case& c : cases) {
    IntegratorConfig cfg;
    c.mutate(cfg);
    for (const bool construct : {false, true}) {
      try {
        if (construct) {
          BodyIntegrator body(cfg);
        } else {
          cfg.validate();
        }
        ADD_FAILURE() << c.field << ": no exception (" << (construct ? "constructor" : "validate") << ")";
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(c.field), std::string::npos)
            << "message '" << e.what() << "' does not name " << c.field;
      } catch (...) {
        ADD_FAILURE() << c.field << ": not std::invalid_argument";
      }
    }
  }
  IntegratorConfig good;
  EXPECT_NO_THROW(good.validate());
  for (int n = 1; n <= CayleyOrder::kMaxOrder; ++n) {
    good.order = n;
    EXPECT_NO_THROW(BodyIntegrator body(good)) << "n = " << n;
  }
}

TEST(IntegratorValidation, AFaultNamesTheOtherFieldsItInvolves) {
  IntegratorConfig gap;
  gap.max_gap_ns = 10'000'000'000'000;  // 1e4 s in 1 ms substeps
  const auto by_time = gap.fault();
  ASSERT_TRUE(by_time);
  EXPECT_STREQ(by_time->field, "max_step_s");
  EXPECT_STREQ(by_time->also[0], "max_gap_ns");
  EXPECT_EQ(by_time->also[1], nullptr);
  EXPECT_NE(by_time->message.find("takes 1e+07 substeps per sample, more than the 1e+06 allowed"), std::string::npos)
      << by_time->message;
  IntegratorConfig rate;
  rate.max_angular_rate = 1e7;
  const auto by_angle = rate.fault();
  ASSERT_TRUE(by_angle);
  EXPECT_STREQ(by_angle->field, "max_step_angle");
  EXPECT_STREQ(by_angle->also[0], "max_gap_ns");
  EXPECT_STREQ(by_angle->also[1], "max_angular_rate");
  // At the bound: 1e6 substeps of 1 us over a 1 s gap is allowed, and integrates.
  IntegratorConfig edge;
  edge.max_step_s = kMinStepS;
  edge.max_gap_ns = 999'999'999;
  edge.method = Method::CayleyExact;
  edge.hold = Hold::Forward;
  ASSERT_FALSE(edge.fault()) << edge.fault()->message;
  BodyIntegrator body(edge);
  const DualVector w{Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d(0.5, 0.0, 0.0)};
  ASSERT_TRUE(accepted(body.push(TwistSample{0, 1, Frame::Space, w})));
  ASSERT_EQ(body.push(TwistSample{999'999'999, 2, Frame::Space, w}), SampleStatus::Accepted);
  // A constant twist: the exact screw motion, to the rounding of 1e6 exact steps.
  const Pose exact = exp(0.999999999 * w);
  EXPECT_LT((body.pose().dual_quaternion().real.coeffs() - exact.dual_quaternion().real.coeffs()).norm(), 1e-9);
}

// ---- stamps at the ends of the int64 range ----------------------------------------------------------

// Only stamp differences matter: a run near INT64_MIN, one across zero and one ending at INT64_MAX
// are bit-for-bit the run near zero.
TEST(IntegratorValidation, StampsNearTheEndsOfTheInt64Range) {
  Rng rng(15);
  for (const Method method : kMethods) {
    for (const Hold hold : kHolds) {
      SCOPED_TRACE(describe(method, hold, 2, Frame::Space));
      IntegratorConfig cfg = config_with(method, hold);
      cfg.initial = random_pose(rng);
      const int count = 12;
      const std::int64_t spacing = 3 * kMs + 17;
      const std::int64_t span = (count - 1) * spacing;
      BodyIntegrator reference(cfg);
      for (int k = 0; k < count; ++k) ASSERT_TRUE(push_accepted(reference, make_sample(k * spacing, k, wavy_twist(k))));
      for (const std::int64_t start : {kMin, kMin + 1, -span / 2, kMax - span}) {
        BodyIntegrator body(cfg);
        for (int k = 0; k < count; ++k)
          ASSERT_TRUE(push_accepted(body, make_sample(start + k * spacing, k, wavy_twist(k)))) << "start " << start;
        EXPECT_TRUE(same_bits(body.pose().raw(), reference.pose().raw())) << "start " << start;
        EXPECT_EQ(body.stamp_ns(), start + span);
      }
    }
  }
  // After INT64_MAX nothing can follow; before INT64_MIN nothing can precede.
  const IntegratorConfig cfg;
  BodyIntegrator at_max(cfg);
  ASSERT_TRUE(push_accepted(at_max, make_sample(kMax - kMs, 1, wavy_twist(0))));
  ASSERT_TRUE(push_accepted(at_max, make_sample(kMax, 2, wavy_twist(1))));
  EXPECT_TRUE(rejected_without_effect(at_max, make_sample(kMin, 3, wavy_twist(2)), SampleStatus::StampNotAfterLast));
  EXPECT_TRUE(rejected_without_effect(at_max, make_sample(kMax, 3, wavy_twist(2)), SampleStatus::StampNotAfterLast));
  // The whole range as one gap: far beyond max_gap_ns, so a reset (the pose is kept).
  IntegratorConfig reset_cfg;
  reset_cfg.gap_policy = GapPolicy::Reset;
  BodyIntegrator across(reset_cfg);
  ASSERT_TRUE(push_accepted(across, make_sample(kMin, 1, wavy_twist(0))));
  const Pose before = across.pose();
  EXPECT_EQ(across.push(make_sample(kMax, 2, wavy_twist(1))), SampleStatus::AcceptedGapReset);
  EXPECT_TRUE(same_bits(across.pose().raw(), before.raw()));
  EXPECT_EQ(across.stamp_ns(), kMax);
}

// An integrator keeps a pointer to its configuration, so it takes only one that outlives it: a
// temporary (any rvalue) does not compile.
static_assert(std::is_constructible_v<BodyIntegrator, IntegratorConfig&>);
static_assert(std::is_constructible_v<BodyIntegrator, const IntegratorConfig&>);
static_assert(!std::is_constructible_v<BodyIntegrator, IntegratorConfig>);
static_assert(!std::is_constructible_v<BodyIntegrator, IntegratorConfig&&>);
static_assert(!std::is_constructible_v<BodyIntegrator, const IntegratorConfig&&>);

}  // namespace
}  // namespace dualpose::test
