#pragma once
/// @file codec.hpp
/// Encoding and checked decoding of the dualpose LCM messages. Nothing here throws or allocates
/// beyond a message's own body string: a truncated, corrupted or foreign message yields a
/// WireError that the caller counts.
///
/// lcm-gen's C++ decoder trusts the string length prefix (a length of 0 or below makes it call
/// std::string::assign with a huge size, which throws); so decode() checks the fingerprint and the
/// length prefix itself before handing the bytes to the generated code, and validates the values
/// after it (bounded name, finite numbers, frame 0/1, NaN only where a flag says null).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "lcm/channels.hpp"

namespace dualpose::lcm {

/// Why a message was refused (on receive) or not sent.
enum class WireError : std::uint8_t {
  kNone = 0,
  kTruncated,      ///< fewer bytes than the type needs
  kFingerprint,    ///< the first 8 bytes are another type's fingerprint
  kBadString,      ///< the name's length prefix or terminator is malformed
  kNameTooLong,    ///< body/instance longer than wire::kMaxNameBytes
  kTrailingBytes,  ///< bytes left over after the message
  kNonFinite,      ///< NaN or Inf where a number is required (or a null without its flag)
  kBadFrame,       ///< frame other than 0 (space) or 1 (body)
  kBadField,       ///< another out-of-range field (order, branch, negative count)
  kEncodeFailed,   ///< the message did not fit the encode buffer
  kPublishFailed,  ///< liblcm refused to send
};
inline constexpr std::size_t kWireErrorCount = static_cast<std::size_t>(WireError::kPublishFailed) + 1;

/// A short stable name ("truncated", "fingerprint", ...), for logs and status.
std::string_view to_string(WireError e) noexcept;

/// Large enough for every dualpose message with the longest name (the largest, dual_tensor_pose_t,
/// takes 8 + 68 + 16 + 144 = 236 bytes; a test checks every type).
inline constexpr std::size_t kMaxEncodedSize = 256;
using EncodeBuffer = std::array<std::uint8_t, kMaxEncodedSize>;

/// Range checks of a decoded (or to be encoded) message.
WireError validate(const twist_t& m) noexcept;
WireError validate(const dual_quaternion_pose_t& m) noexcept;
WireError validate(const dual_tensor_pose_t& m) noexcept;
WireError validate(const position_quaternion_pose_t& m) noexcept;
WireError validate(const rodrigues_pose_t& m) noexcept;
WireError validate(const screw_pose_t& m) noexcept;
WireError validate(const service_status_t& m) noexcept;
WireError validate(const service_status2_t& m) noexcept;

namespace detail {
/// Checks what the generated decoder takes on trust: size, fingerprint, and the name string that
/// every top-level dualpose message starts with.
WireError check_envelope(std::span<const std::uint8_t> bytes, std::int64_t fingerprint) noexcept;
}  // namespace detail

/// Decodes `bytes` into `out` (whose string capacity is reused) and validates it.
template <TopLevelMessage Msg>
WireError decode(std::span<const std::uint8_t> bytes, Msg& out) noexcept {
  if (WireError e = detail::check_envelope(bytes, Msg::getHash()); e != WireError::kNone) return e;
  int n;
  try {  // cannot throw after check_envelope; the guard keeps that a local argument
    n = out.decode(bytes.data(), 0, static_cast<int>(bytes.size()));
  } catch (...) {
    return WireError::kBadString;
  }
  if (n < 0) return WireError::kTruncated;
  if (static_cast<std::size_t>(n) != bytes.size()) return WireError::kTrailingBytes;
  return validate(out);
}

/// Validates and encodes `m` into `buf`; returns the number of bytes, or 0 with `*error` set.
template <TopLevelMessage Msg>
std::size_t encode(const Msg& m, std::span<std::uint8_t> buf, WireError* error = nullptr) noexcept {
  WireError e = validate(m);
  int n = 0;
  if (e == WireError::kNone) {
    n = m.encode(buf.data(), 0, static_cast<int>(buf.size()));
    if (n < 0) e = WireError::kEncodeFailed;
  }
  if (error) *error = e;
  return e == WireError::kNone ? static_cast<std::size_t>(n) : 0;
}

}  // namespace dualpose::lcm
