#include "lcm/codec.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace dualpose::lcm {

std::string_view to_string(WireError e) noexcept {
  switch (e) {
    case WireError::kNone: return "none";
    case WireError::kTruncated: return "truncated";
    case WireError::kFingerprint: return "fingerprint";
    case WireError::kBadString: return "bad_string";
    case WireError::kNameTooLong: return "name_too_long";
    case WireError::kTrailingBytes: return "trailing_bytes";
    case WireError::kNonFinite: return "non_finite";
    case WireError::kBadFrame: return "bad_frame";
    case WireError::kBadField: return "bad_field";
    case WireError::kEncodeFailed: return "encode_failed";
    case WireError::kPublishFailed: return "publish_failed";
  }
  return "unknown";
}

namespace detail {

namespace {
// LCM integers are big-endian on the wire.
std::uint64_t load_be(const std::uint8_t* p, int bytes) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}
}  // namespace

WireError check_envelope(std::span<const std::uint8_t> bytes, std::int64_t fingerprint) noexcept {
  constexpr std::size_t kHash = 8, kLen = 4;
  if (bytes.size() < kHash) return WireError::kTruncated;
  if (load_be(bytes.data(), 8) != static_cast<std::uint64_t>(fingerprint)) return WireError::kFingerprint;
  if (bytes.size() < kHash + kLen) return WireError::kTruncated;
  // The length prefix counts the terminating NUL.
  const auto len = static_cast<std::int32_t>(static_cast<std::uint32_t>(load_be(bytes.data() + kHash, 4)));
  if (len < 1) return WireError::kBadString;
  const std::size_t text = static_cast<std::size_t>(len) - 1;
  if (bytes.size() - kHash - kLen < static_cast<std::size_t>(len))
    return text > wire::kMaxNameBytes ? WireError::kNameTooLong : WireError::kTruncated;
  const std::uint8_t* s = bytes.data() + kHash + kLen;
  if (s[text] != 0 || std::memchr(s, 0, text) != nullptr) return WireError::kBadString;
  if (text > wire::kMaxNameBytes) return WireError::kNameTooLong;
  // No valid message is longer (and so the size fits the int the generated decoder takes).
  if (bytes.size() > kMaxEncodedSize) return WireError::kTrailingBytes;
  return WireError::kNone;
}

}  // namespace detail

namespace {

bool finite(double x) noexcept { return std::isfinite(x); }
bool finite(const vector3_t& v) noexcept { return finite(v.x) && finite(v.y) && finite(v.z); }
bool finite(const dual_vector3_t& v) noexcept { return finite(v.primal) && finite(v.dual); }
bool finite(const quaternion_t& q) noexcept { return finite(q.w) && finite(q.x) && finite(q.y) && finite(q.z); }
bool finite(const dual_quaternion_t& q) noexcept { return finite(q.real) && finite(q.dual); }
template <std::size_t N>
bool finite(const double (&a)[N]) noexcept {
  return std::all_of(a, a + N, [](double x) { return std::isfinite(x); });
}

bool nan(const vector3_t& v) noexcept { return std::isnan(v.x) && std::isnan(v.y) && std::isnan(v.z); }
bool nan(const dual_vector3_t& v) noexcept { return nan(v.primal) && nan(v.dual); }

// A field the contract lets be null: NaN exactly when its flag says so, finite otherwise.
template <class T>
bool nullable_ok(const T& v, bool is_null) noexcept {
  if constexpr (std::is_same_v<T, double>)
    return is_null ? std::isnan(v) : std::isfinite(v);
  else
    return is_null ? nan(v) : finite(v);
}

// Names are checked by check_envelope on receive; this covers messages built locally.
WireError check_name(const std::string& name) noexcept {
  if (name.size() > wire::kMaxNameBytes) return WireError::kNameTooLong;
  if (name.find('\0') != std::string::npos) return WireError::kBadString;
  return WireError::kNone;
}

}  // namespace

WireError validate(const twist_t& m) noexcept {
  if (auto e = check_name(m.body); e != WireError::kNone) return e;
  if (m.frame != 0 && m.frame != 1) return WireError::kBadFrame;
  return finite(m.velocity) ? WireError::kNone : WireError::kNonFinite;
}

WireError validate(const dual_quaternion_pose_t& m) noexcept {
  if (auto e = check_name(m.body); e != WireError::kNone) return e;
  return finite(m.pose) ? WireError::kNone : WireError::kNonFinite;
}

WireError validate(const dual_tensor_pose_t& m) noexcept {
  if (auto e = check_name(m.body); e != WireError::kNone) return e;
  return finite(m.primal) && finite(m.dual) ? WireError::kNone : WireError::kNonFinite;
}

WireError validate(const position_quaternion_pose_t& m) noexcept {
  if (auto e = check_name(m.body); e != WireError::kNone) return e;
  return finite(m.position) && finite(m.orientation) ? WireError::kNone : WireError::kNonFinite;
}

WireError validate(const rodrigues_pose_t& m) noexcept {
  if (auto e = check_name(m.body); e != WireError::kNone) return e;
  if (m.order < 1 || m.branch < 0 || m.branch >= m.order) return WireError::kBadField;
  return nullable_ok(m.vector, m.singular != 0) ? WireError::kNone : WireError::kNonFinite;
}

WireError validate(const screw_pose_t& m) noexcept {
  if (auto e = check_name(m.body); e != WireError::kNone) return e;
  const bool identity = m.identity != 0;
  const bool translation = m.pure_translation != 0;
  if (identity && translation) return WireError::kBadField;
  if (!finite(m.angle) || !finite(m.displacement)) return WireError::kNonFinite;
  // docs/protocol.md §JSON forms: identity -> axis, point, pitch null; pure translation -> pitch null.
  const bool ok =
      nullable_ok(m.axis, identity) && nullable_ok(m.point, identity) && nullable_ok(m.pitch, identity || translation);
  return ok ? WireError::kNone : WireError::kNonFinite;
}

namespace {
template <class Status>
WireError validate_status(const Status& m) noexcept {
  if (auto e = check_name(m.instance); e != WireError::kNone) return e;
  // Latencies are NaN until the first pose; never infinite or negative.
  for (double x : {m.latency_p50_us, m.latency_p99_us})
    if (std::isinf(x) || x < 0.0) return WireError::kNonFinite;
  return WireError::kNone;
}
}  // namespace

WireError validate(const service_status_t& m) noexcept { return validate_status(m); }
WireError validate(const service_status2_t& m) noexcept { return validate_status(m); }

}  // namespace dualpose::lcm
