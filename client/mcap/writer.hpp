#pragma once
/// @file mcap/writer.hpp
/// An MCAP writer (mcap.dev/spec) laid out for indexed readers and for crash safety:
///
///   <magic><Header> (<Schema>|<Channel>)* ... <Chunk><Message Index>* ... <Data End>
///   <Schema>* <Channel>* <Statistics> <Chunk Index>* <Summary Offset>* <Footer><magic>
///
/// Schemas and channels go to the data section as they are added, outside chunks, so that every
/// chunk after them can be decoded on its own; messages go into chunks (compressed with zstd, lz4
/// or not at all), each followed by one Message Index record per channel that has messages in it.
/// A chunk is written to the sink as soon as it is complete: a process killed while recording
/// leaves every earlier chunk readable (Reader::scan, `dualpose record --recover`). close() writes
/// the Data End record (with the CRC of the data section), the summary (every schema and channel,
/// one Statistics record, a Chunk Index per chunk), the summary offsets and the Footer (with the
/// summary's CRC). Every chunk carries the CRC of its uncompressed records.
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mcap/bytes.hpp"
#include "mcap/compression.hpp"
#include "mcap/crc32.hpp"
#include "mcap/format.hpp"
#include "mcap/sink.hpp"

namespace dualpose::mcap {

/// "dualpose <version>": the Header's library field of every file the project writes.
std::string library_name();

struct WriterOptions {
  std::string profile;                   ///< "" (dualpose's own topics) or "ros2"
  std::string library = library_name();  ///< the Header's library field
  Compression compression = Compression::Zstd;
  int zstd_level = 1;                      ///< libzstd's level (1: its fastest)
  std::uint64_t chunk_size = 1024 * 1024;  ///< a chunk is closed once its records reach this many bytes
};

class Writer {
 public:
  /// Writes the magic and the Header record at once (the sink may throw).
  Writer(std::unique_ptr<Sink> sink, WriterOptions options);
  /// Finishes the file if close() was not called (errors are swallowed there: call close()).
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Declares a schema (id != 0, not declared before). Written to the data section at once.
  void add_schema(const Schema& schema);
  /// Declares a channel (id not declared before; schema_id 0 or a declared schema).
  void add_channel(const Channel& channel);
  /// Adds a message to the open chunk (a declared channel); closes the chunk once it is full.
  void write(const MessageHeader& header, std::span<const std::uint8_t> data);
  /// Closes the open chunk now, if it holds a message: it and its message indexes reach the sink.
  void flush_chunk();
  /// Writes the data end, summary, summary offsets, footer and magic. Idempotent.
  void close();

  bool closed() const noexcept { return closed_; }
  /// Uncompressed bytes of the records in the open chunk (0: no chunk open).
  std::uint64_t open_chunk_bytes() const noexcept { return chunk_records_.size(); }
  /// An upper bound of the file's size were one more message of `data_bytes` on a declared
  /// channel written and the file then closed (the open chunk counted uncompressed).
  std::uint64_t size_if_closed_after(std::uint64_t data_bytes) const noexcept;
  /// The bytes of the file so far (handed to the sink or about to be).
  std::uint64_t size() const noexcept { return position_; }
  const Statistics& statistics() const noexcept { return statistics_; }
  const std::map<std::uint16_t, Schema>& schemas() const noexcept { return schemas_; }
  const std::map<std::uint16_t, Channel>& channels() const noexcept { return channels_; }

 private:
  /// Appends to the bytes bound for the sink (and to the data section's CRC before Data End).
  void emit(std::span<const std::uint8_t> bytes);
  void emit_record(const Bytes& record) { emit(record); }
  void flush_pending();
  void write_summary();
  std::uint64_t statistics_record_bytes() const noexcept;

  std::unique_ptr<Sink> sink_;
  WriterOptions options_;
  Compressor compressor_;
  Bytes pending_;
  Bytes scratch_;
  Bytes compressed_;
  std::uint64_t position_ = 0;
  Crc32 data_crc_;
  bool in_data_section_ = true;
  bool closed_ = false;

  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  Statistics statistics_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::uint64_t summary_schema_bytes_ = 0, summary_channel_bytes_ = 0, summary_chunk_index_bytes_ = 0;

  // The open chunk.
  Bytes chunk_records_;
  Timestamp chunk_start_ = 0, chunk_end_ = 0;
  std::uint64_t chunk_messages_ = 0;
  /// Per channel: (log_time, offset in the chunk's records) of each of its messages.
  std::map<std::uint16_t, std::vector<std::pair<Timestamp, std::uint64_t>>> chunk_index_entries_;
};

}  // namespace dualpose::mcap
