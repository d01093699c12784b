#pragma once
/// @file mcap/compression.hpp
/// Chunk compression with Debian's libzstd and liblz4: zstd frames, and LZ4 *frames* (lz4frame.h,
/// what MCAP's "lz4" means), each with a reusable context.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>

#include "mcap/bytes.hpp"
#include "mcap/format.hpp"

namespace dualpose::mcap {

/// The Compression of a chunk's compression field ("", "zstd", "lz4"), or nullopt for any other.
std::optional<Compression> compression_from_field(std::string_view field) noexcept;
/// The Compression of a name users type: "none", "zstd", "lz4".
std::optional<Compression> compression_from_name(std::string_view name) noexcept;

/// Compresses chunks; one per writer (not thread-safe).
class Compressor {
 public:
  /// `zstd_level`: libzstd's level (1 fastest .. 19; 3 is zstd's default).
  explicit Compressor(Compression c, int zstd_level = 3);
  ~Compressor();
  Compressor(const Compressor&) = delete;
  Compressor& operator=(const Compressor&) = delete;
  Compression kind() const noexcept { return kind_; }
  /// Replaces `out` with the compressed form of `in`. Throws std::runtime_error on a library error.
  void compress(std::span<const std::uint8_t> in, Bytes& out);

 private:
  struct Contexts;
  Compression kind_;
  int level_;
  std::unique_ptr<Contexts> contexts_;
};

/// Decompresses chunks; one per reader (not thread-safe).
class Decompressor {
 public:
  Decompressor();
  ~Decompressor();
  Decompressor(const Decompressor&) = delete;
  Decompressor& operator=(const Decompressor&) = delete;
  /// Replaces `out` with the `expected_size` bytes `in` decompresses to. Throws FormatError at
  /// `offset` when `in` is not a valid stream of that kind or does not give exactly that size.
  void decompress(Compression c, std::span<const std::uint8_t> in, std::uint64_t expected_size, Bytes& out,
                  std::uint64_t offset);

 private:
  struct Contexts;
  std::unique_ptr<Contexts> contexts_;
};

}  // namespace dualpose::mcap
