// CRC32 and chunk compression of client/mcap: known values, any split of the input, every
// compression round trip, and bad compressed data refused with the chunk's offset.
#include <gtest/gtest.h>

#include <random>
#include <string_view>

#include "mcap/compression.hpp"
#include "mcap/crc32.hpp"
#include "mcap_support.hpp"

namespace dualpose::mcap {
namespace {

std::span<const std::uint8_t> as_bytes(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(Crc32, MatchesTheIeeeCheckValue) {
  EXPECT_EQ(crc32(as_bytes("123456789")), 0xCBF43926u);
  EXPECT_EQ(crc32(as_bytes("")), 0u);
  EXPECT_EQ(crc32(as_bytes("The quick brown fox jumps over the lazy dog")), 0x414FA339u);
}

// Slicing-by-8 against the bitwise definition, over thousands of random inputs split anywhere.
TEST(Crc32, AnySplitOfRandomInputEqualsTheBitwiseDefinition) {
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 3000; ++trial) {
    Bytes data(rng() % 300);
    for (auto& b : data) b = static_cast<std::uint8_t>(rng());
    std::uint32_t bitwise = 0xFFFFFFFFu;
    for (std::uint8_t b : data) {
      bitwise ^= b;
      for (int k = 0; k < 8; ++k) bitwise = (bitwise & 1u) ? (bitwise >> 1) ^ 0xEDB88320u : bitwise >> 1;
    }
    const std::size_t cut = data.empty() ? 0 : rng() % data.size();
    Crc32 split;
    split.update(std::span<const std::uint8_t>(data).first(cut));
    split.update(std::span<const std::uint8_t>(data).subspan(cut));
    ASSERT_EQ(split.value(), ~bitwise) << "trial " << trial;
  }
}

TEST(Compression, NamesAndFieldsRoundTrip) {
  for (Compression c : {Compression::None, Compression::Zstd, Compression::Lz4}) {
    EXPECT_EQ(compression_from_name(compression_name(c)), c);
    EXPECT_EQ(compression_from_field(compression_field(c)), c);
  }
  EXPECT_FALSE(compression_from_field("brotli"));
  EXPECT_FALSE(compression_from_name(""));
}

TEST(Compression, EveryKindRoundTripsRandomChunks) {
  std::mt19937_64 rng(7);
  Decompressor decompressor;
  for (Compression c : {Compression::None, Compression::Zstd, Compression::Lz4}) {
    Compressor compressor(c);
    for (int trial = 0; trial < 200; ++trial) {
      const Bytes in = test::random_bytes(rng, trial < 100 ? 64 : 200000);
      Bytes packed, out;
      compressor.compress(in, packed);
      decompressor.decompress(c, packed, in.size(), out, 1234);
      ASSERT_EQ(out, in) << compression_name(c) << " trial " << trial;
    }
  }
}

TEST(Compression, AWrongSizeOrGarbageIsAFormatErrorAtTheChunk) {
  std::mt19937_64 rng(3);
  const Bytes in = test::random_bytes(rng, 5000);
  Decompressor decompressor;
  for (Compression c : {Compression::None, Compression::Zstd, Compression::Lz4}) {
    Compressor compressor(c);
    Bytes packed, out;
    compressor.compress(in, packed);
    try {
      decompressor.decompress(c, packed, in.size() + 1, out, 777);
      ADD_FAILURE() << compression_name(c) << ": a wrong size was accepted";
    } catch (const FormatError& e) {
      EXPECT_EQ(e.offset(), 777u);
    }
    if (c == Compression::None) continue;
    Bytes garbage(packed.size());
    for (auto& b : garbage) b = static_cast<std::uint8_t>(rng());
    EXPECT_THROW(decompressor.decompress(c, garbage, in.size(), out, 777), FormatError) << compression_name(c);
    // The context is usable again after an error.
    decompressor.decompress(c, packed, in.size(), out, 777);
    EXPECT_EQ(out, in);
  }
}

}  // namespace
}  // namespace dualpose::mcap
