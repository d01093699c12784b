// Checked decoding: every valid message round-trips; truncated, corrupted, foreign and out-of-range
// messages give a WireError (never a crash or an exception).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "lcm/codec.hpp"

namespace dl = dualpose::lcm;
using dl::WireError;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::string kLongest(dualpose::wire::kMaxNameBytes, 'b');

dualpose::twist_t twist(std::string body = "arm") {
  dualpose::twist_t m{};
  m.body = std::move(body);
  m.stamp_ns = 1'000'000;
  m.seq = 7;
  m.frame = 1;
  m.velocity.primal = {0.1, 0.2, 0.3};
  m.velocity.dual = {1.0, 2.0, 3.0};
  return m;
}

template <class Msg>
std::vector<std::uint8_t> bytes_of(const Msg& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(b.data(), 0, static_cast<int>(b.size())), static_cast<int>(b.size()));
  return b;
}

template <class Msg>
WireError roundtrip(const Msg& m) {
  dl::EncodeBuffer buf;
  WireError e{};
  const std::size_t n = dl::encode(m, buf, &e);
  if (e != WireError::kNone) return e;
  Msg out{};
  e = dl::decode(std::span(buf.data(), n), out);
  if (e == WireError::kNone) {
    EXPECT_EQ(bytes_of(out), bytes_of(m));
  }
  return e;
}

void put_be32(std::vector<std::uint8_t>& b, std::size_t at, std::int32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(static_cast<std::uint32_t>(v) >> (24 - 8 * i));
}

TEST(LcmCodec, EveryTypeRoundTripsWithTheLongestNameWithinTheBuffer) {
  EXPECT_EQ(roundtrip(twist(kLongest)), WireError::kNone);
  dualpose::dual_quaternion_pose_t dq{};
  dq.body = kLongest;
  dq.pose.real.w = 1;
  EXPECT_EQ(roundtrip(dq), WireError::kNone);
  dualpose::dual_tensor_pose_t dt{};
  dt.body = kLongest;
  EXPECT_EQ(roundtrip(dt), WireError::kNone);
  EXPECT_LE(dt.getEncodedSize(), static_cast<int>(dl::kMaxEncodedSize));
  dualpose::position_quaternion_pose_t pq{};
  pq.body = kLongest;
  EXPECT_EQ(roundtrip(pq), WireError::kNone);
  dualpose::rodrigues_pose_t r{};
  r.body = kLongest;
  r.order = 16;
  r.branch = 15;
  EXPECT_EQ(roundtrip(r), WireError::kNone);
  dualpose::screw_pose_t s{};
  s.body = kLongest;
  EXPECT_EQ(roundtrip(s), WireError::kNone);
  dualpose::service_status_t st{};
  st.instance = kLongest;
  st.latency_p50_us = kNaN;  // not measured yet
  EXPECT_EQ(roundtrip(st), WireError::kNone);
}

TEST(LcmCodec, EveryTruncationIsRefused) {
  const auto b = bytes_of(twist(kLongest));
  dualpose::twist_t out;
  for (std::size_t n = 0; n < b.size(); ++n) {
    const WireError e = dl::decode(std::span(b.data(), n), out);
    EXPECT_TRUE(e == WireError::kTruncated || e == WireError::kNameTooLong) << n << " " << dl::to_string(e);
  }
  auto longer = b;
  longer.push_back(0);
  EXPECT_EQ(dl::decode(std::span(longer), out), WireError::kTrailingBytes);
}

TEST(LcmCodec, ForeignFingerprintIsRefused) {
  dualpose::dual_quaternion_pose_t other{};
  other.body = "arm";
  const auto b = bytes_of(other);
  dualpose::twist_t out;
  EXPECT_EQ(dl::decode(std::span(b), out), WireError::kFingerprint);
}

TEST(LcmCodec, MalformedNameLengthsAreRefused) {
  const auto good = bytes_of(twist("arm"));
  dualpose::twist_t out;
  for (std::int32_t len : {0, -1, -1000, std::numeric_limits<std::int32_t>::min(), 2, 1000, 65,
                           std::numeric_limits<std::int32_t>::max()}) {
    auto b = good;
    put_be32(b, 8, len);
    EXPECT_NE(dl::decode(std::span(b), out), WireError::kNone) << len;
  }
  auto no_nul = good;
  no_nul[8 + 4 + 3] = 'x';  // the terminator of "arm"
  EXPECT_EQ(dl::decode(std::span(no_nul), out), WireError::kBadString);
  auto inner_nul = good;
  inner_nul[8 + 4 + 1] = 0;
  EXPECT_EQ(dl::decode(std::span(inner_nul), out), WireError::kBadString);
  EXPECT_EQ(roundtrip(twist(kLongest + "x")), WireError::kNameTooLong);
}

TEST(LcmCodec, RandomCorruptionNeverCrashes) {
  const auto good = bytes_of(twist(kLongest));
  std::mt19937_64 rng(5);
  dualpose::twist_t out;
  int refused = 0;
  for (int i = 0; i < 20000; ++i) {
    auto b = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) b[rng() % b.size()] ^= static_cast<std::uint8_t>(1 + rng() % 255);
    b.resize(rng() % 8 == 0 ? rng() % (b.size() + 1) : b.size());
    refused += dl::decode(std::span(b), out) != WireError::kNone;
  }
  EXPECT_GT(refused, 0);
}

TEST(LcmCodec, ValuesAreValidated) {
  auto t = twist();
  t.frame = 2;
  EXPECT_EQ(roundtrip(t), WireError::kBadFrame);
  t = twist();
  t.velocity.dual.y = kNaN;
  EXPECT_EQ(dl::validate(t), WireError::kNonFinite);
  t.velocity.dual.y = std::numeric_limits<double>::infinity();
  EXPECT_EQ(dl::validate(t), WireError::kNonFinite);

  dualpose::rodrigues_pose_t r{};
  r.order = 2;
  r.branch = 2;
  EXPECT_EQ(dl::validate(r), WireError::kBadField);
  r.branch = 0;
  r.order = 0;
  EXPECT_EQ(dl::validate(r), WireError::kBadField);
  r.order = 1;
  r.singular = true;  // a null vector must be NaN ...
  EXPECT_EQ(dl::validate(r), WireError::kNonFinite);
  r.vector.primal = {kNaN, kNaN, kNaN};
  r.vector.dual = {kNaN, kNaN, kNaN};
  EXPECT_EQ(dl::validate(r), WireError::kNone);
  r.singular = false;  // ... and NaN only when null
  EXPECT_EQ(dl::validate(r), WireError::kNonFinite);

  dualpose::screw_pose_t s{};
  s.pure_translation = true;  // pitch must be NaN
  EXPECT_EQ(dl::validate(s), WireError::kNonFinite);
  s.pitch = kNaN;
  EXPECT_EQ(dl::validate(s), WireError::kNone);
  s.identity = true;
  EXPECT_EQ(dl::validate(s), WireError::kBadField);

  dualpose::service_status_t st{};
  st.latency_p99_us = -1;
  EXPECT_EQ(dl::validate(st), WireError::kNonFinite);
}

TEST(LcmCodec, ErrorNamesAreDistinct) {
  std::set<std::string_view> names;
  for (std::size_t i = 0; i < dl::kWireErrorCount; ++i) names.insert(dl::to_string(static_cast<WireError>(i)));
  EXPECT_EQ(names.size(), dl::kWireErrorCount);
}

}  // namespace
