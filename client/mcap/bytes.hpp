#pragma once
/// @file mcap/bytes.hpp
/// MCAP's serialization (spec §Serialization) in both directions: RecordWriter appends
/// little-endian fields and length-prefixed records to a byte buffer; Cursor reads them back from
/// a bounded span and checks every length against what is left, so that no length in a file is
/// ever trusted: a field that does not fit throws FormatError naming its file offset.
#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mcap/format.hpp"

namespace dualpose::mcap {

using Bytes = std::vector<std::uint8_t>;

/// Appends to a buffer it does not own.
class RecordWriter {
 public:
  explicit RecordWriter(Bytes& out) : out_(out) {}
  void u8(std::uint8_t v) { out_.push_back(v); }
  void u16(std::uint16_t v) { little_endian(v, 2); }
  void u32(std::uint32_t v) { little_endian(v, 4); }
  void u64(std::uint64_t v) { little_endian(v, 8); }
  void raw(std::span<const std::uint8_t> bytes) { out_.insert(out_.end(), bytes.begin(), bytes.end()); }
  void raw(std::string_view bytes) {
    raw(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
  }
  /// String and uint32 length-prefixed Bytes: <uint32 length><bytes>.
  void string(std::string_view s);
  /// uint64 length-prefixed Bytes.
  void bytes64(std::span<const std::uint8_t> bytes);
  void string_map(const std::map<std::string, std::string>& m);
  void u16_u64_map(const std::map<std::uint16_t, std::uint64_t>& m);

  /// Starts a record: writes the opcode and a length to be filled by end_record(); returns the
  /// record's position in the buffer.
  std::size_t begin_record(Opcode op);
  /// Fills in the length of the record begun at `start`.
  void end_record(std::size_t start);

  Bytes& buffer() noexcept { return out_; }

 private:
  void little_endian(std::uint64_t v, int bytes) {
    const std::size_t at = out_.size();
    out_.resize(at + static_cast<std::size_t>(bytes));
    for (int i = 0; i < bytes; ++i) out_[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  Bytes& out_;
};

/// Reads fields from `data`, whose first byte is at file offset `base`. Every read is bounds
/// checked; a failure throws FormatError at the offset of the field that did not fit, with
/// `context` (e.g. "Channel record") in the message.
class Cursor {
 public:
  Cursor(std::span<const std::uint8_t> data, std::uint64_t base, const char* context)
      : data_(data), base_(base), context_(context) {}

  std::uint8_t u8();
  std::uint16_t u16() { return static_cast<std::uint16_t>(little_endian(2, "uint16")); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(little_endian(4, "uint32")); }
  std::uint64_t u64() { return little_endian(8, "uint64"); }
  /// <uint32 length><bytes> as text (MCAP strings, schema data).
  std::string string(const char* field);
  /// The next `n` bytes, without copying.
  std::span<const std::uint8_t> take(std::uint64_t n, const char* field);
  std::map<std::string, std::string> string_map(const char* field);
  std::map<std::uint16_t, std::uint64_t> u16_u64_map(const char* field);

  std::size_t position() const noexcept { return pos_; }
  /// The bytes from position `from` up to the current position (already read).
  std::span<const std::uint8_t> read_since(std::size_t from) const noexcept { return data_.subspan(from, pos_ - from); }
  std::size_t remaining() const noexcept { return data_.size() - pos_; }
  /// The file offset of the next byte.
  std::uint64_t offset() const noexcept { return base_ + pos_; }
  [[noreturn]] void fail(const std::string& what) const;
  [[noreturn]] void fail_at(std::uint64_t offset, const std::string& what) const;

 private:
  std::uint64_t little_endian(int bytes, const char* type);
  std::span<const std::uint8_t> data_;
  std::uint64_t base_;
  const char* context_;
  std::size_t pos_ = 0;
};

}  // namespace dualpose::mcap
