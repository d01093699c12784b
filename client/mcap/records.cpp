#include "mcap/records.hpp"

#include "mcap/crc32.hpp"

namespace dualpose::mcap {

Header parse_header(Cursor& c) {
  Header h;
  h.profile = c.string("profile");
  h.library = c.string("library");
  return h;
}

Footer parse_footer(Cursor& c) {
  Footer f;
  f.summary_start = c.u64();
  f.summary_offset_start = c.u64();
  f.summary_crc = c.u32();
  return f;
}

Schema parse_schema(Cursor& c) {
  Schema s;
  s.id = c.u16();
  s.name = c.string("name");
  s.encoding = c.string("encoding");
  s.data = c.string("data");
  return s;
}

Channel parse_channel(Cursor& c) {
  Channel ch;
  ch.id = c.u16();
  ch.schema_id = c.u16();
  ch.topic = c.string("topic");
  ch.message_encoding = c.string("message_encoding");
  ch.metadata = c.string_map("metadata");
  return ch;
}

MessageHeader parse_message_header(Cursor& c) {
  MessageHeader m;
  m.channel_id = c.u16();
  m.sequence = c.u32();
  m.log_time = c.u64();
  m.publish_time = c.u64();
  return m;
}

ChunkIndex parse_chunk_index(Cursor& c) {
  ChunkIndex i;
  i.message_start_time = c.u64();
  i.message_end_time = c.u64();
  i.chunk_start_offset = c.u64();
  i.chunk_length = c.u64();
  i.message_index_offsets = c.u16_u64_map("message_index_offsets");
  i.message_index_length = c.u64();
  i.compression = c.string("compression");
  i.compressed_size = c.u64();
  i.uncompressed_size = c.u64();
  return i;
}

Statistics parse_statistics(Cursor& c) {
  Statistics s;
  s.message_count = c.u64();
  s.schema_count = c.u16();
  s.channel_count = c.u32();
  s.attachment_count = c.u32();
  s.metadata_count = c.u32();
  s.chunk_count = c.u32();
  s.message_start_time = c.u64();
  s.message_end_time = c.u64();
  s.channel_message_counts = c.u16_u64_map("channel_message_counts");
  return s;
}

SummaryOffset parse_summary_offset(Cursor& c) {
  SummaryOffset o;
  o.group_opcode = c.u8();
  o.group_start = c.u64();
  o.group_length = c.u64();
  return o;
}

Attachment parse_attachment(Cursor& c) {
  const std::size_t start = c.position();
  const std::uint64_t start_offset = c.offset();
  Attachment a;
  a.log_time = c.u64();
  a.create_time = c.u64();
  a.name = c.string("name");
  a.media_type = c.string("media_type");
  const std::uint64_t size = c.u64();
  const std::span<const std::uint8_t> data = c.take(size, "data");
  a.data.assign(reinterpret_cast<const char*>(data.data()), data.size());
  const std::uint32_t computed = crc32(c.read_since(start));  // every field before the CRC
  a.crc = c.u32();
  if (a.crc != 0) {
    if (computed != a.crc)
      throw FormatError(start_offset, "Attachment \"" + a.name + "\": CRC mismatch (the record says " +
                                          std::to_string(a.crc) + ", its bytes give " + std::to_string(computed) + ")");
  }
  return a;
}

AttachmentIndex parse_attachment_index(Cursor& c) {
  AttachmentIndex i;
  i.offset = c.u64();
  i.length = c.u64();
  i.log_time = c.u64();
  i.create_time = c.u64();
  i.data_size = c.u64();
  i.name = c.string("name");
  i.media_type = c.string("media_type");
  return i;
}

Metadata parse_metadata(Cursor& c) {
  Metadata m;
  m.name = c.string("name");
  m.metadata = c.string_map("metadata");
  return m;
}

MetadataIndex parse_metadata_index(Cursor& c) {
  MetadataIndex i;
  i.offset = c.u64();
  i.length = c.u64();
  i.name = c.string("name");
  return i;
}

std::uint32_t parse_data_end(Cursor& c) { return c.u32(); }

ChunkHeader parse_chunk(Cursor& c) {
  ChunkHeader h;
  h.message_start_time = c.u64();
  h.message_end_time = c.u64();
  h.uncompressed_size = c.u64();
  h.uncompressed_crc = c.u32();
  h.compression = c.string("compression");
  const std::uint64_t at = c.offset();
  const std::uint64_t size = c.u64();
  if (size > c.remaining())
    c.fail_at(at, "records claim " + std::to_string(size) + " bytes, but only " + std::to_string(c.remaining()) +
                      " are left in the record");
  h.records = c.take(size, "records");
  return h;
}

void open_chunk(const ChunkHeader& chunk, std::uint64_t chunk_offset, Decompressor& decompressor, Bytes& out) {
  const std::optional<Compression> compression = compression_from_field(chunk.compression);
  if (!compression)
    throw FormatError(chunk_offset, "Chunk: compressed with \"" + chunk.compression +
                                        "\", which this reader does not know (it reads zstd, lz4 and uncompressed)");
  if (chunk.uncompressed_size > kMaxChunkRecordsBytes)
    throw FormatError(chunk_offset, "Chunk: claims " + std::to_string(chunk.uncompressed_size) +
                                        " bytes uncompressed, more than the " + std::to_string(kMaxChunkRecordsBytes) +
                                        " this reader accepts");
  decompressor.decompress(*compression, chunk.records, chunk.uncompressed_size, out, chunk_offset);
  if (chunk.uncompressed_crc != 0) {
    const std::uint32_t crc = crc32(out);
    if (crc != chunk.uncompressed_crc)
      throw FormatError(chunk_offset, "Chunk: CRC mismatch (the chunk says " + std::to_string(chunk.uncompressed_crc) +
                                          ", its records give " + std::to_string(crc) + "): the chunk is corrupt");
  }
}

void for_each_chunk_record(std::span<const std::uint8_t> records, std::uint64_t chunk_offset,
                           const std::function<void(std::uint8_t opcode, Cursor& content)>& visit) {
  std::size_t pos = 0;
  try {
    while (pos < records.size()) {
      Cursor prefix(records.subspan(pos), pos, "record in a chunk");
      const std::uint8_t opcode = prefix.u8();
      const std::uint64_t length = prefix.u64();
      Cursor content(prefix.take(length, (opcode_name(opcode) + " record").c_str()), pos + kRecordPrefixBytes,
                     "record in a chunk");
      visit(opcode, content);
      pos += static_cast<std::size_t>(kRecordPrefixBytes + length);
    }
  } catch (const FormatError& e) {
    throw FormatError(chunk_offset, "Chunk: at byte " + std::to_string(e.offset()) + " of its records: " + e.detail());
  }
}

bool same_schema(const Schema& a, const Schema& b) noexcept {
  return a.id == b.id && a.name == b.name && a.encoding == b.encoding && a.data == b.data;
}

bool same_channel(const Channel& a, const Channel& b) noexcept {
  return a.id == b.id && a.schema_id == b.schema_id && a.topic == b.topic && a.message_encoding == b.message_encoding &&
         a.metadata == b.metadata;
}

}  // namespace dualpose::mcap
