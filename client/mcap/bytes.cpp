#include "mcap/bytes.hpp"

#include <limits>

namespace dualpose::mcap {

void RecordWriter::string(std::string_view s) {
  if (s.size() > std::numeric_limits<std::uint32_t>::max())
    throw std::length_error("mcap: a string field is longer than 4 GiB");
  u32(static_cast<std::uint32_t>(s.size()));
  raw(s);
}

void RecordWriter::bytes64(std::span<const std::uint8_t> bytes) {
  u64(bytes.size());
  raw(bytes);
}

void RecordWriter::string_map(const std::map<std::string, std::string>& m) {
  const std::size_t start = out_.size();
  u32(0);
  for (const auto& [key, value] : m) string(key), string(value);
  const std::uint64_t length = out_.size() - start - 4;
  for (int i = 0; i < 4; ++i) out_[start + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(length >> (8 * i));
}

void RecordWriter::u16_u64_map(const std::map<std::uint16_t, std::uint64_t>& m) {
  u32(static_cast<std::uint32_t>(m.size() * (2 + 8)));
  for (const auto& [key, value] : m) u16(key), u64(value);
}

std::size_t RecordWriter::begin_record(Opcode op) {
  const std::size_t start = out_.size();
  u8(static_cast<std::uint8_t>(op));
  u64(0);
  return start;
}

void RecordWriter::end_record(std::size_t start) {
  const std::uint64_t length = out_.size() - start - kRecordPrefixBytes;
  for (int i = 0; i < 8; ++i)
    out_[start + 1 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(length >> (8 * i));
}

std::uint8_t Cursor::u8() {
  if (remaining() < 1) fail("a uint8 does not fit in what is left");
  return data_[pos_++];
}

std::uint64_t Cursor::little_endian(int bytes, const char* type) {
  if (remaining() < static_cast<std::size_t>(bytes))
    fail(std::string("a ") + type + " does not fit in the " + std::to_string(remaining()) + " bytes left");
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(data_[pos_ + static_cast<std::size_t>(i)]) << (8 * i);
  pos_ += static_cast<std::size_t>(bytes);
  return v;
}

std::span<const std::uint8_t> Cursor::take(std::uint64_t n, const char* field) {
  if (n > remaining())
    fail(std::string(field) + " claims " + std::to_string(n) + " bytes, but only " + std::to_string(remaining()) +
         " are left");
  const std::span<const std::uint8_t> out = data_.subspan(pos_, static_cast<std::size_t>(n));
  pos_ += static_cast<std::size_t>(n);
  return out;
}

std::string Cursor::string(const char* field) {
  const std::uint64_t at = offset();
  if (remaining() < 4) fail_at(at, std::string(field) + ": its length does not fit in what is left");
  const std::uint32_t length = u32();
  if (length > remaining())
    fail_at(at, std::string(field) + " claims " + std::to_string(length) + " bytes, but only " +
                    std::to_string(remaining()) + " are left");
  const std::span<const std::uint8_t> bytes = take(length, field);
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

std::map<std::string, std::string> Cursor::string_map(const char* field) {
  const std::uint64_t at = offset();
  const std::uint32_t length = u32();
  if (length > remaining())
    fail_at(at, std::string(field) + " claims " + std::to_string(length) + " bytes, but only " +
                    std::to_string(remaining()) + " are left");
  Cursor entries(take(length, field), at + 4, context_);
  std::map<std::string, std::string> out;
  while (entries.remaining() > 0) {
    std::string key = entries.string(field);
    std::string value = entries.string(field);
    out.insert_or_assign(std::move(key), std::move(value));
  }
  return out;
}

std::map<std::uint16_t, std::uint64_t> Cursor::u16_u64_map(const char* field) {
  const std::uint64_t at = offset();
  const std::uint32_t length = u32();
  if (length > remaining())
    fail_at(at, std::string(field) + " claims " + std::to_string(length) + " bytes, but only " +
                    std::to_string(remaining()) + " are left");
  if (length % 10 != 0)
    fail_at(at, std::string(field) + ": " + std::to_string(length) + " bytes is not a whole number of entries");
  Cursor entries(take(length, field), at + 4, context_);
  std::map<std::uint16_t, std::uint64_t> out;
  while (entries.remaining() > 0) {
    const std::uint16_t key = entries.u16();
    out.insert_or_assign(key, entries.u64());
  }
  return out;
}

void Cursor::fail(const std::string& what) const { fail_at(offset(), what); }

void Cursor::fail_at(std::uint64_t offset, const std::string& what) const {
  throw FormatError(offset, std::string(context_) + ": " + what);
}

}  // namespace dualpose::mcap
