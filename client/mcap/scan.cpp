#include "mcap/scan.hpp"

#include <algorithm>
#include <array>

#include "mcap/crc32.hpp"

namespace dualpose::mcap {
namespace {

/// A record larger than this is refused before it is read into memory.
constexpr std::uint64_t kMaxRecordBytes = kMaxChunkRecordsBytes + 4096;

/// Thrown inside the scan when the file ends before a record does: strict scans turn it into a
/// FormatError, recovering scans stop there.
struct Truncated {
  std::uint64_t offset;
  std::string what;
};

class Scanner {
 public:
  Scanner(const Source& source, ScanVisitor& visitor, const ScanOptions& options)
      : source_(source), visitor_(visitor), options_(options) {}

  ScanReport run() {
    try {
      read_magic(0, "the file does not start with the MCAP magic: not an MCAP file");
      pos_ = kMagic.size();
      records();
    } catch (const Truncated& t) {
      if (!options_.recover) throw FormatError(t.offset, t.what);
      report_.problem = "offset " + std::to_string(t.offset) + ": " + t.what;
    }
    report_.stopped_at = pos_;
    return report_;
  }

 private:
  void read_magic(std::uint64_t at, const std::string& what) {
    std::array<std::uint8_t, kMagic.size()> magic{};
    if (source_.size() < at + magic.size()) {
      if (at == 0) throw FormatError(0, what);
      throw Truncated{at, "the file ends before its closing magic"};
    }
    source_.read(at, magic);
    if (magic != kMagic) throw FormatError(at, what);
  }

  void crc_data(std::span<const std::uint8_t> bytes) {
    if (in_data_) data_crc_.update(bytes);
    if (in_summary_) summary_crc_.update(bytes);
  }

  void records() {
    data_crc_.update(kMagic);
    bool first = true;
    for (;;) {
      const std::uint64_t at = pos_;
      const std::uint64_t left = source_.size() - pos_;
      if (left == 0) throw Truncated{at, "the file ends after " + std::to_string(at) + " bytes, without a Footer"};
      if (left < kRecordPrefixBytes) throw Truncated{at, "the file ends inside a record's opcode and length"};
      std::array<std::uint8_t, kRecordPrefixBytes> prefix{};
      source_.read(at, prefix);
      Cursor p(prefix, at, "record");
      const std::uint8_t opcode = p.u8();
      const std::uint64_t length = p.u64();
      const std::string name = opcode_name(opcode) + " record";
      if (length > left - kRecordPrefixBytes)
        throw Truncated{at, name + " claims " + std::to_string(length) + " bytes, but the file has only " +
                                std::to_string(left - kRecordPrefixBytes) + " after its length"};
      if (length > kMaxRecordBytes)
        throw FormatError(at, name + " of " + std::to_string(length) + " bytes is larger than this reader accepts");
      if (first && opcode != static_cast<std::uint8_t>(Opcode::Header))
        throw FormatError(at, "the first record is a " + name + ", not a Header");
      first = false;
      if (opcode == static_cast<std::uint8_t>(Opcode::DataEnd)) in_data_ = false;
      content_.resize(static_cast<std::size_t>(length));
      source_.read(at + kRecordPrefixBytes, content_);
      Cursor c(content_, at + kRecordPrefixBytes, name.c_str());
      const bool is_footer = opcode == static_cast<std::uint8_t>(Opcode::Footer);
      if (is_footer) {
        // The summary CRC ends with the footer's summary_offset_start field.
        crc_data(prefix);
        crc_data(std::span<const std::uint8_t>(content_).first(std::min<std::size_t>(content_.size(), 16)));
      } else {
        crc_data(prefix);
        crc_data(content_);
      }
      pos_ = at + kRecordPrefixBytes + length;
      if (opcode == static_cast<std::uint8_t>(Opcode::DataEnd)) in_summary_ = true;
      record(opcode, at, c);
      if (is_footer) {
        read_magic(pos_, "the Footer is not followed by the MCAP magic");
        pos_ += kMagic.size();
        if (pos_ != source_.size() && !options_.recover)
          throw FormatError(pos_, std::to_string(source_.size() - pos_) + " bytes after the closing magic");
        report_.complete = true;
        return;
      }
    }
  }

  void record(std::uint8_t opcode, std::uint64_t at, Cursor& c) {
    switch (static_cast<Opcode>(opcode)) {
      case Opcode::Header: visitor_.header(parse_header(c)); return;
      case Opcode::Footer: {
        const Footer f = parse_footer(c);
        if (f.summary_crc != 0 && f.summary_start != 0 && summary_crc_.value() != f.summary_crc && !options_.recover)
          throw FormatError(at, "Footer: summary CRC mismatch (the footer says " + std::to_string(f.summary_crc) +
                                    ", the summary gives " + std::to_string(summary_crc_.value()) + ")");
        visitor_.footer(f);
        return;
      }
      case Opcode::Schema: schema(parse_schema(c), at); return;
      case Opcode::Channel: channel(parse_channel(c), at); return;
      case Opcode::Message: message(c, at); return;
      case Opcode::Chunk: chunk(c, at); return;
      case Opcode::Attachment: visitor_.attachment(parse_attachment(c)); return;
      case Opcode::Metadata: visitor_.metadata(parse_metadata(c)); return;
      case Opcode::DataEnd: {
        const std::uint32_t crc = parse_data_end(c);
        if (crc != 0 && crc != data_crc_.value() && !options_.recover)
          throw FormatError(at, "Data End: data section CRC mismatch (the record says " + std::to_string(crc) +
                                    ", the data section gives " + std::to_string(data_crc_.value()) + ")");
        visitor_.data_end(crc);
        return;
      }
      case Opcode::Statistics: visitor_.statistics(parse_statistics(c)); return;
      case Opcode::ChunkIndex: visitor_.chunk_index(parse_chunk_index(c)); return;
      case Opcode::AttachmentIndex: visitor_.attachment_index(parse_attachment_index(c)); return;
      case Opcode::MetadataIndex: visitor_.metadata_index(parse_metadata_index(c)); return;
      case Opcode::SummaryOffset: visitor_.summary_offset(parse_summary_offset(c)); return;
      case Opcode::MessageIndex: return;  // an index: the scan reads the chunk itself
    }
    // Private and future records: skipped, as the spec asks.
  }

  void schema(Schema s, std::uint64_t at) {
    if (s.id == 0) return;  // invalid: readers ignore it (spec)
    const auto [it, added] = schemas_.emplace(s.id, s);
    if (!added && !same_schema(it->second, s))
      throw FormatError(at, "Schema " + std::to_string(s.id) + " differs from an earlier Schema record of that id");
    visitor_.schema(s);
  }

  void channel(Channel ch, std::uint64_t at) {
    if (ch.schema_id != 0 && schemas_.count(ch.schema_id) == 0)
      throw FormatError(at, "Channel " + std::to_string(ch.id) + " (\"" + ch.topic + "\") names schema " +
                                std::to_string(ch.schema_id) + ", which no earlier Schema record defines");
    const auto [it, added] = channels_.emplace(ch.id, ch);
    if (!added && !same_channel(it->second, ch))
      throw FormatError(at, "Channel " + std::to_string(ch.id) + " differs from an earlier Channel record of that id");
    visitor_.channel(ch);
  }

  void message(Cursor& c, std::uint64_t at) {
    const MessageHeader h = parse_message_header(c);
    const auto it = channels_.find(h.channel_id);
    if (it == channels_.end())
      throw FormatError(
          at, "Message on channel " + std::to_string(h.channel_id) + ", which no earlier Channel record defines");
    const Schema* schema = nullptr;
    if (it->second.schema_id != 0) schema = &schemas_.at(it->second.schema_id);
    ++report_.messages;
    visitor_.message(MessageView{it->second, schema, h, c.take(c.remaining(), "data")});
  }

  void chunk(Cursor& c, std::uint64_t at) {
    try {
      const ChunkHeader h = parse_chunk(c);
      open_chunk(h, at, decompressor_, records_);
      visitor_.chunk(h, at);
      for_each_chunk_record(records_, at, [&](std::uint8_t opcode, Cursor& content) {
        switch (static_cast<Opcode>(opcode)) {
          case Opcode::Schema: schema(parse_schema(content), at); return;
          case Opcode::Channel: channel(parse_channel(content), at); return;
          case Opcode::Message: message(content, at); return;
          default: return;  // other records in a chunk: skipped
        }
      });
      ++report_.chunks;
    } catch (const FormatError& e) {
      if (!options_.recover) throw;
      if (report_.chunks_skipped++ == 0) report_.problem = std::string("skipped: ") + e.what();
    }
  }

  const Source& source_;
  ScanVisitor& visitor_;
  const ScanOptions& options_;
  ScanReport report_;
  std::uint64_t pos_ = 0;
  Bytes content_, records_;
  Decompressor decompressor_;
  Crc32 data_crc_, summary_crc_;
  bool in_data_ = true, in_summary_ = false;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
};

}  // namespace

ScanReport scan(const Source& source, ScanVisitor& visitor, const ScanOptions& options) {
  return Scanner(source, visitor, options).run();
}

}  // namespace dualpose::mcap
