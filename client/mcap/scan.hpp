#pragma once
/// @file mcap/scan.hpp
/// A linear pass over an MCAP file from its first byte, every record in file order, chunks opened
/// and their records visited in place: what a streaming reader does, what `dualpose mcap info`
/// does for a file without a summary, and what recovery does with a file whose writer was killed.
///
/// Strict (the default): the first malformed thing throws FormatError at its offset; the data
/// section's CRC (Data End) and the summary's CRC (Footer) are checked when they are not 0.
/// Recovering (`ScanOptions::recover`): a chunk that does not open (CRC, compression) is skipped
/// and counted, and the scan stops, without throwing, at the first record the file does not hold
/// whole: the ScanReport says where and why.
#include <cstdint>
#include <map>
#include <span>
#include <string>

#include "mcap/format.hpp"
#include "mcap/records.hpp"
#include "mcap/source.hpp"

namespace dualpose::mcap {

/// One message, as a reader hands it out: its channel and schema (nullptr: the channel has
/// none), its header and its data (valid during the callback only).
struct MessageView {
  const Channel& channel;
  const Schema* schema;
  MessageHeader header;
  std::span<const std::uint8_t> data;
};

/// The callbacks of scan(), in file order (records of the summary section too: Schema and
/// Channel records come twice in a file with a summary). Each default does nothing.
class ScanVisitor {
 public:
  virtual ~ScanVisitor() = default;
  virtual void header(const Header&) {}
  virtual void schema(const Schema&) {}
  virtual void channel(const Channel&) {}
  virtual void message(const MessageView&) {}
  /// Before the records of the chunk at `offset`.
  virtual void chunk(const ChunkHeader&, std::uint64_t /*offset*/) {}
  virtual void attachment(const Attachment&) {}
  virtual void metadata(const Metadata&) {}
  virtual void data_end(std::uint32_t /*data_section_crc*/) {}
  virtual void statistics(const Statistics&) {}
  virtual void chunk_index(const ChunkIndex&) {}
  virtual void attachment_index(const AttachmentIndex&) {}
  virtual void metadata_index(const MetadataIndex&) {}
  virtual void summary_offset(const SummaryOffset&) {}
  virtual void footer(const Footer&) {}
};

struct ScanOptions {
  bool recover = false;
};

struct ScanReport {
  bool complete = false;         ///< reached the Footer and the closing magic
  std::uint64_t stopped_at = 0;  ///< the offset after the last record read whole
  std::string problem;           ///< why the scan stopped early, or the first chunk skipped ("" if none)
  std::uint64_t chunks = 0;      ///< chunks whose records were visited
  std::uint64_t chunks_skipped = 0;
  std::uint64_t messages = 0;
};

/// Scans `source`; see the file comment. Throws FormatError (strict) or std::system_error (I/O).
ScanReport scan(const Source& source, ScanVisitor& visitor, const ScanOptions& options = {});

}  // namespace dualpose::mcap
