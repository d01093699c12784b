#pragma once
/// @file fuzz/fuzz_support.hpp
/// What every harness in tests/fuzz shares: the libFuzzer entry point's declaration, an invariant
/// check that aborts (libFuzzer then saves the input as a crash; the gcc replay test fails), a
/// reader of typed values from the fuzzer's bytes, and the SE(3) test of a pose.
///
/// The harnesses compile with clang (-fsanitize=fuzzer, DUALPOSE_BUILD_FUZZ) and with the normal
/// compiler (replay_main.cpp runs them over the committed corpus), so they use nothing of clang's.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <type_traits>

#include "dualpose/pose.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

/// An invariant of the code under test: on failure, prints where and what, then aborts.
#define FUZZ_CHECK(condition, ...)                                                           \
  do {                                                                                       \
    if (!(condition)) {                                                                      \
      std::fprintf(stderr, "%s:%d: invariant failed: %s: ", __FILE__, __LINE__, #condition); \
      std::fprintf(stderr, __VA_ARGS__);                                                     \
      std::fputc('\n', stderr);                                                              \
      std::abort();                                                                          \
    }                                                                                        \
  } while (0)

namespace dualpose::fuzz {

/// Typed values taken from the front of the fuzzer's bytes; past the end every read gives zeros,
/// so that any input, however short, is a complete test case.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) noexcept : data_(data), size_(size) {}

  bool empty() const noexcept { return size_ == 0; }

  template <class T>
  T take() noexcept {
    static_assert(std::is_trivially_copyable_v<T>);
    T out{};
    const std::size_t n = std::min(sizeof(T), size_);
    if (n > 0) std::memcpy(&out, data_, n);
    data_ += n;
    size_ -= n;
    return out;
  }
  std::uint8_t byte() noexcept { return take<std::uint8_t>(); }
  bool flag() noexcept { return (byte() & 1) != 0; }
  /// An integer in [lo, hi].
  std::int64_t in_range(std::int64_t lo, std::int64_t hi) noexcept {
    const auto span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo);
    const std::uint64_t r = take<std::uint64_t>();
    return static_cast<std::int64_t>(static_cast<std::uint64_t>(lo) + (span == UINT64_MAX ? r : r % (span + 1)));
  }
  /// Any double, NaN and infinities included (the raw 8 bytes).
  double any_double() noexcept { return take<double>(); }
  /// A finite double in [-bound, bound] with 16 bits of resolution, so that small inputs reach
  /// the ordinary, accepted values quickly.
  double scaled(double bound) noexcept { return bound * (static_cast<double>(take<std::uint16_t>()) / 32767.5 - 1.0); }
  /// Either any double (tag bit set) or scaled(bound): the first byte decides.
  double number(double bound) noexcept { return flag() ? any_double() : scaled(bound); }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
};

/// How far a pose is from SE(3): max(| |q_r| - 1 |, |q_r . q_d| / max(1, |q_d|)). The dual part's
/// size is the position's (|q_d| = |rho| / 2), so its orthogonality is judged relative to it.
inline double off_se3(const Pose& pose) noexcept {
  const DualQuaternion& dq = pose.raw();
  const double unit = std::abs(dq.real.norm() - 1.0);
  const double orthogonal = std::abs(dq.real.coeffs().dot(dq.dual.coeffs())) / std::max(1.0, dq.dual.norm());
  return std::max(unit, orthogonal);
}

/// "[w, x, y, z] + eps [w, x, y, z]" for messages.
inline std::string describe(const Pose& pose) {
  const DualQuaternion& dq = pose.raw();
  char text[320];
  std::snprintf(text, sizeof text, "[%.17g, %.17g, %.17g, %.17g] + eps [%.17g, %.17g, %.17g, %.17g]", dq.real.w(),
                dq.real.x(), dq.real.y(), dq.real.z(), dq.dual.w(), dq.dual.x(), dq.dual.y(), dq.dual.z());
  return text;
}

}  // namespace dualpose::fuzz
