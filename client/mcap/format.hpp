#pragma once
/// @file mcap/format.hpp
/// The records of the MCAP file format, major version 0 (mcap.dev/spec): opcodes, the fields of
/// each record this library reads or writes, and the error a reader raises for a malformed file.
/// Integers are little-endian on disk; a Timestamp is nanoseconds since an epoch the writer
/// chooses (dualpose: the Unix epoch).
#include <array>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace dualpose::mcap {

/// The 8 bytes that open and close every MCAP file: 0x89 "MCAP" '0' (major version) "\r\n".
inline constexpr std::array<std::uint8_t, 8> kMagic{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

/// A record on disk is <opcode: 1 byte><content length: uint64><content>.
inline constexpr std::uint64_t kRecordPrefixBytes = 1 + 8;

enum class Opcode : std::uint8_t {
  Header = 0x01,
  Footer = 0x02,
  Schema = 0x03,
  Channel = 0x04,
  Message = 0x05,
  Chunk = 0x06,
  MessageIndex = 0x07,
  ChunkIndex = 0x08,
  Attachment = 0x09,
  AttachmentIndex = 0x0A,
  Statistics = 0x0B,
  Metadata = 0x0C,
  MetadataIndex = 0x0D,
  SummaryOffset = 0x0E,
  DataEnd = 0x0F,
};
/// "Schema", "Chunk", ...; "opcode 0x42" for one this library does not know.
std::string opcode_name(std::uint8_t opcode);

using Timestamp = std::uint64_t;

/// The compression of a chunk's records: "" (none), "zstd" or "lz4" (the LZ4 frame format).
enum class Compression : std::uint8_t { None, Zstd, Lz4 };
/// The chunk field's text of a compression: "", "zstd", "lz4".
const char* compression_field(Compression c) noexcept;
/// The name users type (--compression): "none", "zstd", "lz4".
const char* compression_name(Compression c) noexcept;

struct Header {
  std::string profile;
  std::string library;
};

struct Footer {
  std::uint64_t summary_start = 0;         ///< 0: no summary section
  std::uint64_t summary_offset_start = 0;  ///< 0: no summary offset section
  std::uint32_t summary_crc = 0;           ///< 0: not computed
};
/// The Footer record's length on disk, prefix included, and the footer plus the closing magic.
inline constexpr std::uint64_t kFooterRecordBytes = kRecordPrefixBytes + 8 + 8 + 4;
inline constexpr std::uint64_t kFooterAndMagicBytes = kFooterRecordBytes + kMagic.size();

struct Schema {
  std::uint16_t id = 0;  ///< never 0 (0 means "no schema" in a Channel)
  std::string name;
  std::string encoding;  ///< "omgidl", "ros2msg", "jsonschema", ...; "" for none
  std::string data;      ///< the schema's bytes (text for every encoding dualpose writes)
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  ///< 0: no schema
  std::string topic;
  std::string message_encoding;  ///< "cdr", "json", ...
  std::map<std::string, std::string> metadata;
};

/// A Message record's fields other than its data.
struct MessageHeader {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  Timestamp log_time = 0;
  Timestamp publish_time = 0;
};
/// A Message record's fixed part: channel id, sequence, log time, publish time.
inline constexpr std::uint64_t kMessageFixedBytes = 2 + 4 + 8 + 8;

struct ChunkIndex {
  Timestamp message_start_time = 0;
  Timestamp message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;
  std::uint64_t chunk_length = 0;  ///< the whole Chunk record, prefix included
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  Timestamp message_start_time = 0;
  Timestamp message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct SummaryOffset {
  std::uint8_t group_opcode = 0;
  std::uint64_t group_start = 0;
  std::uint64_t group_length = 0;
};

/// Attachments and metadata: dualpose writes none, but reads past them (and reports them).
struct Attachment {
  Timestamp log_time = 0;
  Timestamp create_time = 0;
  std::string name;
  std::string media_type;
  std::string data;
  std::uint32_t crc = 0;  ///< of the fields before it; 0: not computed
};
struct AttachmentIndex {
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  Timestamp log_time = 0;
  Timestamp create_time = 0;
  std::uint64_t data_size = 0;
  std::string name;
  std::string media_type;
};
struct Metadata {
  std::string name;
  std::map<std::string, std::string> metadata;
};
struct MetadataIndex {
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  std::string name;
};

/// A malformed file: the message names the byte offset (from the start of the file) of what is
/// wrong, "offset 1234: ...". `offset()` gives it to code.
class FormatError : public std::runtime_error {
 public:
  FormatError(std::uint64_t offset, const std::string& what);
  std::uint64_t offset() const noexcept { return offset_; }
  /// The message without its "offset N: ".
  const std::string& detail() const noexcept { return detail_; }

 private:
  std::uint64_t offset_;
  std::string detail_;
};

}  // namespace dualpose::mcap
