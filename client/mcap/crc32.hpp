#pragma once
/// @file mcap/crc32.hpp
/// The CRC32 of MCAP (spec: "CRC32"): the IEEE 802.3 / zlib checksum, reflected polynomial
/// 0xEDB88320, initial value and final xor 0xFFFFFFFF; crc32("123456789") == 0xCBF43926.
#include <cstddef>
#include <cstdint>
#include <span>

namespace dualpose::mcap {

/// A running CRC32: feed bytes in any number of pieces, value() is the checksum of all of them.
class Crc32 {
 public:
  void update(std::span<const std::uint8_t> bytes) noexcept;
  std::uint32_t value() const noexcept { return ~state_; }

 private:
  std::uint32_t state_ = 0xFFFFFFFFu;
};

inline std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept {
  Crc32 c;
  c.update(bytes);
  return c.value();
}

}  // namespace dualpose::mcap
