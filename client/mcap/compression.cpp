#include "mcap/compression.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <stdexcept>
#include <string>

namespace dualpose::mcap {
namespace {
// A chunk gets no more output memory than its compressed bytes could fill: an LZ4 block expands
// at most 255-fold; a zstd block of 128 KiB takes at least a few bytes (an RLE block), so zstd
// stays far below 2^16-fold. A size claimed beyond that is a lie, refused before it is allocated.
constexpr std::uint64_t kLz4MaxRatio = 255;
constexpr std::uint64_t kZstdMaxRatio = 1u << 16;
}  // namespace

std::optional<Compression> compression_from_field(std::string_view field) noexcept {
  if (field.empty()) return Compression::None;
  if (field == "zstd") return Compression::Zstd;
  if (field == "lz4") return Compression::Lz4;
  return std::nullopt;
}

std::optional<Compression> compression_from_name(std::string_view name) noexcept {
  if (name == "none") return Compression::None;
  if (name == "zstd" || name == "lz4") return compression_from_field(name);
  return std::nullopt;
}

struct Compressor::Contexts {
  ZSTD_CCtx* zstd = nullptr;
  ~Contexts() { ZSTD_freeCCtx(zstd); }
};

Compressor::Compressor(Compression c, int zstd_level)
    : kind_(c), level_(zstd_level), contexts_(std::make_unique<Contexts>()) {
  if (c == Compression::Zstd) {
    contexts_->zstd = ZSTD_createCCtx();
    if (contexts_->zstd == nullptr) throw std::runtime_error("ZSTD_createCCtx: out of memory");
  }
}

Compressor::~Compressor() = default;

void Compressor::compress(std::span<const std::uint8_t> in, Bytes& out) {
  switch (kind_) {
    case Compression::None: out.assign(in.begin(), in.end()); return;
    case Compression::Zstd: {
      out.resize(ZSTD_compressBound(in.size()));
      const std::size_t n = ZSTD_compressCCtx(contexts_->zstd, out.data(), out.size(), in.data(), in.size(), level_);
      if (ZSTD_isError(n) != 0u) throw std::runtime_error(std::string("zstd compression: ") + ZSTD_getErrorName(n));
      out.resize(n);
      return;
    }
    case Compression::Lz4: {
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = in.size();  // lets a reader check the size before it decompresses
      out.resize(LZ4F_compressFrameBound(in.size(), &prefs));
      const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
      if (LZ4F_isError(n) != 0u) throw std::runtime_error(std::string("lz4 compression: ") + LZ4F_getErrorName(n));
      out.resize(n);
      return;
    }
  }
}

struct Decompressor::Contexts {
  ZSTD_DCtx* zstd = nullptr;
  LZ4F_dctx* lz4 = nullptr;
  ~Contexts() {
    ZSTD_freeDCtx(zstd);
    if (lz4 != nullptr) LZ4F_freeDecompressionContext(lz4);
  }
};

Decompressor::Decompressor() : contexts_(std::make_unique<Contexts>()) {}

Decompressor::~Decompressor() = default;

void Decompressor::decompress(Compression c, std::span<const std::uint8_t> in, std::uint64_t expected_size, Bytes& out,
                              std::uint64_t offset) {
  switch (c) {
    case Compression::None:
      if (in.size() != expected_size)
        throw FormatError(offset, "uncompressed chunk of " + std::to_string(in.size()) +
                                      " bytes, but its header says " + std::to_string(expected_size));
      out.assign(in.begin(), in.end());
      return;
    case Compression::Zstd: {
      if (contexts_->zstd == nullptr && (contexts_->zstd = ZSTD_createDCtx()) == nullptr)
        throw std::runtime_error("ZSTD_createDCtx: out of memory");
      // A frame that states its size must state the chunk's: checked before the output is allocated.
      if (const unsigned long long framed = ZSTD_getFrameContentSize(in.data(), in.size());
          framed != ZSTD_CONTENTSIZE_UNKNOWN && framed != expected_size)
        throw FormatError(offset, framed == ZSTD_CONTENTSIZE_ERROR
                                      ? std::string("zstd chunk does not start with a zstd frame header")
                                      : "zstd chunk holds a frame of " + std::to_string(framed) +
                                            " bytes, but its header says " + std::to_string(expected_size));
      if (expected_size > kZstdMaxRatio * in.size() + (1u << 20))
        throw FormatError(offset, "zstd chunk of " + std::to_string(in.size()) + " bytes claims " +
                                      std::to_string(expected_size) + " uncompressed, more than zstd can expand to");
      out.resize(static_cast<std::size_t>(expected_size));
      const std::size_t n = ZSTD_decompressDCtx(contexts_->zstd, out.data(), out.size(), in.data(), in.size());
      if (ZSTD_isError(n) != 0u)
        throw FormatError(offset, std::string("zstd chunk does not decompress to the ") +
                                      std::to_string(expected_size) +
                                      " bytes its header says: " + ZSTD_getErrorName(n));
      if (n != expected_size)
        throw FormatError(offset, "zstd chunk decompresses to " + std::to_string(n) + " bytes, but its header says " +
                                      std::to_string(expected_size));
      return;
    }
    case Compression::Lz4: {
      if (contexts_->lz4 == nullptr && LZ4F_isError(LZ4F_createDecompressionContext(&contexts_->lz4, LZ4F_VERSION)))
        throw std::runtime_error("LZ4F_createDecompressionContext: out of memory");
      LZ4F_resetDecompressionContext(contexts_->lz4);
      std::size_t in_pos = 0, out_pos = 0, hint = 1;
      {
        LZ4F_frameInfo_t info{};
        std::size_t header = in.size();
        const std::size_t r = LZ4F_getFrameInfo(contexts_->lz4, &info, in.data(), &header);
        if (LZ4F_isError(r) != 0u)
          throw FormatError(offset, std::string("lz4 chunk does not start with an LZ4 frame: ") + LZ4F_getErrorName(r));
        if (info.contentSize == 0 && expected_size > kLz4MaxRatio * in.size() + (1u << 16))
          throw FormatError(offset, "lz4 chunk of " + std::to_string(in.size()) + " bytes claims " +
                                        std::to_string(expected_size) + " uncompressed, more than LZ4 can expand to");
        if (info.contentSize != 0 && info.contentSize != expected_size)
          throw FormatError(offset, "lz4 chunk holds a frame of " + std::to_string(info.contentSize) +
                                        " bytes, but its header says " + std::to_string(expected_size));
        in_pos = header;  // the frame header is consumed
      }
      out.resize(static_cast<std::size_t>(expected_size));
      while (in_pos < in.size()) {
        std::size_t src = in.size() - in_pos, dst = out.size() - out_pos;
        hint = LZ4F_decompress(contexts_->lz4, out.data() + out_pos, &dst, in.data() + in_pos, &src, nullptr);
        if (LZ4F_isError(hint) != 0u) {
          LZ4F_resetDecompressionContext(contexts_->lz4);
          throw FormatError(offset, std::string("lz4 chunk does not decompress: ") + LZ4F_getErrorName(hint));
        }
        in_pos += src, out_pos += dst;
        if (src == 0 && dst == 0) break;  // no progress: the output is full
      }
      if (hint != 0 || in_pos != in.size() || out_pos != expected_size) {
        LZ4F_resetDecompressionContext(contexts_->lz4);
        throw FormatError(offset,
                          "lz4 chunk decompresses to " + std::string(hint != 0 ? "an unfinished frame of " : "") +
                              std::to_string(out_pos) + " bytes, but its header says " + std::to_string(expected_size));
      }
      return;
    }
  }
}

}  // namespace dualpose::mcap
