#pragma once
/// @file state_codec.hpp
/// The bytes of a body's surviving state (TimelineSnapshot, body_timeline.hpp): a versioned,
/// self-delimiting record, every number little-endian whatever the host (integers by shifts,
/// doubles as their IEEE-754 bits), so that a checkpoint file or a state message written on one
/// machine restores bit for bit on another. No I/O: bytes in, bytes out.
///
/// Record, format version 1 (offsets in bytes; u/i = unsigned/signed integer, f64 = double):
///
///   0  "DPBS"                4 bytes, the magic
///   4  version               u16 = kStateFormatVersion
///   6  flags                 u16, bit 0: a history follows; other bits 0
///   8  size                  u32, bytes of the record after this field (a reader can skip it)
///  12  method, order         u8 (0 cayley-rk4, 1 cayley-exact, 2 rodrigues-rk4, 3 cayley-magnus4),
///                            u8 (n, 1..16)
///  14  reserved              u16 = 0
///  16  body state            kBodyStateBytes (below)
///      session               source u64, replaced u64, candidate source u64, candidate count u8,
///                            then kTakeoverSamples samples (every slot, used or not)
///      [history]             checkpoint (a body state), count u32, count entries
///
///   body state (410 bytes):  pose, chart origin (each real w x y z, dual w x y z: 8 f64, as stored,
///                            sign included), Rodrigues vector (primal x y z, dual x y z), the
///                            hold's 4 twists (6 f64 each, every slot), 4 stamps i64, seq u64,
///                            samples in the hold u8, frame u8 (0 space, 1 body)
///   sample (65 bytes):       stamp i64, seq u64, frame u8, twist 6 f64
///   entry (82 bytes):        stamp i64, seq u64, kind u8 (0 sample, 1 anchor, 2 set pose),
///                            frame u8, payload 8 f64 (a twist's 6 then 0 0, or a pose w x y z x2)
///
/// Every slot is written, used or not, so that a restored state is the saved one field for field
/// and a record without history has one size (kRecordBytes). decode() checks the format and then
/// the values (snapshot_problem()): a record it accepts is a state a body can be in.

#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "dualpose/body_timeline.hpp"

namespace dualpose {

inline constexpr std::uint16_t kStateFormatVersion = 1;
inline constexpr unsigned char kStateMagic[4] = {'D', 'P', 'B', 'S'};
inline constexpr std::size_t kBodyStateBytes =
    (8 + 8 + 6 + 6 * BodyState::kHistory) * 8 + 8 * BodyState::kHistory + 8 + 2;
inline constexpr std::size_t kSampleBytes = 8 + 8 + 1 + 6 * 8;
inline constexpr std::size_t kEntryBytes = 8 + 8 + 1 + 1 + 8 * 8;
inline constexpr std::size_t kRecordHeaderBytes = 12;  ///< magic, version, flags, size
inline constexpr std::size_t kRecordBytes =            ///< a record without history
    kRecordHeaderBytes + 4 + kBodyStateBytes + 3 * 8 + 1 + kTakeoverSamples * kSampleBytes;

enum class DecodeStatus : std::uint8_t { Ok, Truncated, BadMagic, UnsupportedVersion, BadSize, BadValue };
inline const char* to_string(DecodeStatus s) noexcept {
  switch (s) {
    case DecodeStatus::Ok: return "ok";
    case DecodeStatus::Truncated: return "truncated";
    case DecodeStatus::BadMagic: return "bad_magic";
    case DecodeStatus::UnsupportedVersion: return "unsupported_version";
    case DecodeStatus::BadSize: return "bad_size";
    case DecodeStatus::BadValue: return "bad_value";
  }
  return "?";
}

struct DecodeResult {
  DecodeStatus status = DecodeStatus::Ok;
  const char* detail = "";   ///< what was wrong, for the error message
  std::size_t consumed = 0;  ///< the record's length when Ok
};

namespace detail {

class StateWriter {
 public:
  explicit StateWriter(unsigned char* out) noexcept : out_(out) {}
  void u8(std::uint8_t v) noexcept { *out_++ = v; }
  void u16(std::uint16_t v) noexcept { little(v, 2); }
  void u32(std::uint32_t v) noexcept { little(v, 4); }
  void u64(std::uint64_t v) noexcept { little(v, 8); }
  void i64(std::int64_t v) noexcept { little(static_cast<std::uint64_t>(v), 8); }
  void f64(double v) noexcept {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    little(bits, 8);
  }
  void quaternion(const Eigen::Quaterniond& q) noexcept {
    for (double v : {q.w(), q.x(), q.y(), q.z()}) f64(v);
  }
  void pose(const Pose& p) noexcept {
    quaternion(p.raw().real);
    quaternion(p.raw().dual);
  }
  void vector(const DualVector& v) noexcept {
    for (int i = 0; i < 3; ++i) f64(v.primal[i]);
    for (int i = 0; i < 3; ++i) f64(v.dual[i]);
  }
  void body_state(const BodyState& s) noexcept {
    pose(s.pose);
    pose(s.chart_origin);
    vector(s.rodrigues);
    for (const DualVector& w : s.twist) vector(w);
    for (std::int64_t t : s.stamp_ns) i64(t);
    u64(s.seq);
    u8(s.history);
    u8(static_cast<std::uint8_t>(s.frame));
  }
  void sample(const TwistSample& s) noexcept {
    i64(s.stamp_ns);
    u64(s.seq);
    u8(static_cast<std::uint8_t>(s.frame));
    vector(s.twist);
  }
  void entry(const HistoryEntry& e) noexcept {
    i64(e.stamp_ns);
    u64(e.seq);
    u8(static_cast<std::uint8_t>(e.kind));
    u8(static_cast<std::uint8_t>(e.frame));
    for (double v : e.payload) f64(v);
  }
  unsigned char* position() const noexcept { return out_; }

 private:
  void little(std::uint64_t v, int bytes) noexcept {
    for (int i = 0; i < bytes; ++i) *out_++ = static_cast<unsigned char>(v >> (8 * i));
  }
  unsigned char* out_;
};

/// Reads within [begin, end); past the end every read gives 0 and ok() turns false.
class StateReader {
 public:
  StateReader(const unsigned char* begin, const unsigned char* end) noexcept : in_(begin), end_(end) {}
  bool ok() const noexcept { return ok_; }
  std::size_t left() const noexcept { return static_cast<std::size_t>(end_ - in_); }
  std::uint8_t u8() noexcept { return static_cast<std::uint8_t>(little(1)); }
  std::uint16_t u16() noexcept { return static_cast<std::uint16_t>(little(2)); }
  std::uint32_t u32() noexcept { return static_cast<std::uint32_t>(little(4)); }
  std::uint64_t u64() noexcept { return little(8); }
  std::int64_t i64() noexcept { return static_cast<std::int64_t>(little(8)); }
  double f64() noexcept {
    const std::uint64_t bits = little(8);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  Eigen::Quaterniond quaternion() noexcept {
    const double w = f64(), x = f64(), y = f64(), z = f64();
    return Eigen::Quaterniond(w, x, y, z);
  }
  Pose pose() noexcept {
    const Eigen::Quaterniond real = quaternion();
    const Eigen::Quaterniond dual = quaternion();
    return Pose::from_unchecked_dual_quaternion({real, dual});  // validated by the caller
  }
  DualVector vector() noexcept {
    DualVector v;
    for (int i = 0; i < 3; ++i) v.primal[i] = f64();
    for (int i = 0; i < 3; ++i) v.dual[i] = f64();
    return v;
  }
  void body_state(BodyState& s) noexcept {
    s.pose = pose();
    s.chart_origin = pose();
    s.rodrigues = vector();
    for (DualVector& w : s.twist) w = vector();
    for (std::int64_t& t : s.stamp_ns) t = i64();
    s.seq = u64();
    s.history = u8();
    s.frame = static_cast<Frame>(u8());
  }
  void sample(TwistSample& s) noexcept {
    s.stamp_ns = i64();
    s.seq = u64();
    s.frame = static_cast<Frame>(u8());
    s.twist = vector();
  }
  void entry(HistoryEntry& e) noexcept {
    e.stamp_ns = i64();
    e.seq = u64();
    e.kind = static_cast<EntryKind>(u8());
    e.frame = static_cast<Frame>(u8());
    for (double& v : e.payload) v = f64();
  }

 private:
  std::uint64_t little(int bytes) noexcept {
    if (left() < static_cast<std::size_t>(bytes)) {
      ok_ = false;
      in_ = end_;
      return 0;
    }
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(*in_++) << (8 * i);
    return v;
  }
  const unsigned char* in_;
  const unsigned char* end_;
  bool ok_ = true;
};

}  // namespace detail

/// The record's length in bytes.
inline std::size_t encoded_size(const TimelineSnapshot& s) noexcept {
  return kRecordBytes + (s.has_history ? kBodyStateBytes + 4 + s.history.size() * kEntryBytes : 0);
}

/// Writes the record into `out`; returns its length, or 0 (nothing written) if `capacity` is
/// short or the history is too long for a record (more than 2^24 entries).
inline std::size_t encode(const TimelineSnapshot& s, unsigned char* out, std::size_t capacity) noexcept {
  const std::size_t size = encoded_size(s);
  if (size > capacity || s.history.size() > (std::size_t{1} << 24)) return 0;
  detail::StateWriter w(out);
  for (unsigned char c : kStateMagic) w.u8(c);
  w.u16(kStateFormatVersion);
  w.u16(s.has_history ? 1 : 0);
  w.u32(static_cast<std::uint32_t>(size - kRecordHeaderBytes));
  w.u8(static_cast<std::uint8_t>(s.method));
  w.u8(s.order);
  w.u16(0);
  w.body_state(s.core);
  w.u64(s.session.source);
  w.u64(s.session.replaced);
  w.u64(s.session.candidate_source);
  w.u8(s.session.candidate_count);
  for (const TwistSample& c : s.session.candidate) w.sample(c);
  if (s.has_history) {
    w.body_state(s.history_checkpoint);
    w.u32(static_cast<std::uint32_t>(s.history.size()));
    for (const HistoryEntry& e : s.history) w.entry(e);
  }
  return size;
}

inline std::vector<unsigned char> encode(const TimelineSnapshot& s) {
  std::vector<unsigned char> bytes(encoded_size(s));
  bytes.resize(encode(s, bytes.data(), bytes.size()));
  return bytes;
}

/// Reads one record from the start of [data, data + size) into `out` (allocates for a history).
/// On any error `out` is left as it was.
inline DecodeResult decode(const unsigned char* data, std::size_t size, TimelineSnapshot& out) {
  if (size < kRecordHeaderBytes) return {DecodeStatus::Truncated, "shorter than a record header"};
  if (std::memcmp(data, kStateMagic, sizeof kStateMagic) != 0)
    return {DecodeStatus::BadMagic, "not a body state record"};
  detail::StateReader header(data + 4, data + kRecordHeaderBytes);
  const std::uint16_t version = header.u16();
  const std::uint16_t flags = header.u16();
  const std::uint32_t length = header.u32();
  if (version != kStateFormatVersion) return {DecodeStatus::UnsupportedVersion, "format version is not 1"};
  if ((flags & ~1u) != 0) return {DecodeStatus::BadValue, "unknown flags"};
  if (length > size - kRecordHeaderBytes) return {DecodeStatus::Truncated, "record longer than the bytes given"};
  const std::size_t total = kRecordHeaderBytes + length;

  detail::StateReader r(data + kRecordHeaderBytes, data + total);
  TimelineSnapshot s;
  const std::uint8_t method = r.u8();
  s.order = r.u8();
  const std::uint16_t reserved = r.u16();
  if (method >= kEnumCount<Method>) return {DecodeStatus::BadValue, "unknown method"};
  if (reserved != 0) return {DecodeStatus::BadValue, "reserved bytes not zero"};
  s.method = static_cast<Method>(method);
  r.body_state(s.core);
  s.session.source = r.u64();
  s.session.replaced = r.u64();
  s.session.candidate_source = r.u64();
  s.session.candidate_count = r.u8();
  for (TwistSample& c : s.session.candidate) r.sample(c);
  s.has_history = (flags & 1u) != 0;
  if (s.has_history) {
    r.body_state(s.history_checkpoint);
    const std::uint32_t count = r.u32();
    if (!r.ok() || r.left() != static_cast<std::size_t>(count) * kEntryBytes)
      return {DecodeStatus::BadSize, "history entry count does not match the record size"};
    s.history.resize(count);
    for (HistoryEntry& e : s.history) r.entry(e);
  }
  if (!r.ok()) return {DecodeStatus::BadSize, "record shorter than its content"};
  if (r.left() != 0) return {DecodeStatus::BadSize, "record longer than its content"};
  if (const char* problem = snapshot_problem(s)) return {DecodeStatus::BadValue, problem};
  out = std::move(s);
  return {DecodeStatus::Ok, "", total};
}

}  // namespace dualpose
