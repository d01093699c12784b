#pragma once
/// @file mcap/records.hpp
/// Parsing of each record's content (after its opcode and length) from a bounds-checked Cursor,
/// and of chunks: shared by the linear scan (scan.hpp) and the indexed reader (reader.hpp). A
/// record may carry fields after the ones the spec names (a later minor version): they are
/// ignored, as the spec asks.
#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "mcap/bytes.hpp"
#include "mcap/compression.hpp"
#include "mcap/format.hpp"

namespace dualpose::mcap {

/// A chunk's uncompressed records are at most this long: a larger claimed size is refused before
/// anything is allocated for it (a corrupt or hostile length never costs more memory).
inline constexpr std::uint64_t kMaxChunkRecordsBytes = std::uint64_t{1} << 31;

Header parse_header(Cursor& c);
Footer parse_footer(Cursor& c);
Schema parse_schema(Cursor& c);
Channel parse_channel(Cursor& c);
/// The fixed fields; the message's data is what is left in `c`.
MessageHeader parse_message_header(Cursor& c);
ChunkIndex parse_chunk_index(Cursor& c);
Statistics parse_statistics(Cursor& c);
SummaryOffset parse_summary_offset(Cursor& c);
/// Also checks the attachment's CRC (when not 0).
Attachment parse_attachment(Cursor& c);
AttachmentIndex parse_attachment_index(Cursor& c);
Metadata parse_metadata(Cursor& c);
MetadataIndex parse_metadata_index(Cursor& c);
std::uint32_t parse_data_end(Cursor& c);

/// A Chunk record's header, and its records as stored (compressed or not).
struct ChunkHeader {
  Timestamp message_start_time = 0;
  Timestamp message_end_time = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t uncompressed_crc = 0;
  std::string compression;
  std::span<const std::uint8_t> records;
};
ChunkHeader parse_chunk(Cursor& c);

/// The chunk's records, uncompressed, into `out`; checks the compression is known, the size and
/// the CRC (when not 0). Errors name `chunk_offset`, the Chunk record's offset in the file.
void open_chunk(const ChunkHeader& chunk, std::uint64_t chunk_offset, Decompressor& decompressor, Bytes& out);

/// Calls visit(opcode, content, offset_in_records) for each record of a chunk's uncompressed
/// records. An error in one (a length past the end, a bad field) is rethrown as a FormatError at
/// `chunk_offset` that names the byte of the records where it is.
void for_each_chunk_record(std::span<const std::uint8_t> records, std::uint64_t chunk_offset,
                           const std::function<void(std::uint8_t opcode, Cursor& content)>& visit);

/// The identity of two records that share an id: the spec requires them to be identical.
bool same_schema(const Schema& a, const Schema& b) noexcept;
bool same_channel(const Channel& a, const Channel& b) noexcept;

}  // namespace dualpose::mcap
