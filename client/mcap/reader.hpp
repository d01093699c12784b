#pragma once
/// @file mcap/reader.hpp
/// An indexed MCAP reader for complete files: the Footer, then the summary (schemas, channels,
/// statistics, chunk indexes), then messages in log-time order, chunk by chunk as the chunk
/// indexes place them, with only the chunks that overlap in time held in memory. A file without
/// chunk indexes is read by a linear scan instead (scan.hpp), in file order.
///
/// Nothing in the file is trusted: every length is checked against the bytes that hold it,
/// every offset against the file, every CRC that is not 0 against the bytes (summary on open,
/// each chunk when it is read); a failure throws FormatError naming the offset. A file that does
/// not end with a Footer and the magic (a recorder that was killed, a copy cut short) is refused
/// at open with a pointer to `dualpose record --recover`.
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mcap/format.hpp"
#include "mcap/scan.hpp"
#include "mcap/source.hpp"

namespace dualpose::mcap {

struct ReadOptions {
  Timestamp start = 0;           ///< messages with log_time >= start
  std::optional<Timestamp> end;  ///< ... and log_time < end (none: every later one)
  /// Which channels; empty: every channel.
  std::function<bool(const Channel&)> channel_filter;
};

class Reader {
 public:
  /// Opens and checks the file's framing and summary; throws FormatError or std::system_error.
  explicit Reader(const std::string& path);
  explicit Reader(std::unique_ptr<Source> source);

  const Header& header() const noexcept { return header_; }
  const Footer& footer() const noexcept { return footer_; }
  bool has_summary() const noexcept { return footer_.summary_start != 0; }
  /// Whether messages are read through chunk indexes (else by a linear scan).
  bool indexed() const noexcept { return !chunk_indexes_.empty(); }
  const std::map<std::uint16_t, Schema>& schemas() const noexcept { return schemas_; }
  const std::map<std::uint16_t, Channel>& channels() const noexcept { return channels_; }
  const std::optional<Statistics>& statistics() const noexcept { return statistics_; }
  const std::vector<ChunkIndex>& chunk_indexes() const noexcept { return chunk_indexes_; }
  std::uint64_t attachment_count() const noexcept { return attachment_indexes_; }
  std::uint64_t metadata_count() const noexcept { return metadata_indexes_; }
  std::uint64_t file_size() const noexcept { return source_->size(); }

  /// For a file whose summary lacks schemas, channels or statistics (or that has no summary):
  /// scans the whole file (checking every CRC) and fills them in, statistics counted from the
  /// messages. A no-op when the summary has all three.
  void complete_from_scan();

  /// Calls visit(message) for every message that `options` selects, in log-time order (equal
  /// times in file order); visit returns false to stop early.
  void read_messages(const ReadOptions& options, const std::function<bool(const MessageView&)>& visit);

 private:
  void open();
  void read_summary();
  void read_messages_indexed(const ReadOptions& options, const std::function<bool(const MessageView&)>& visit);
  void read_messages_scanned(const ReadOptions& options, const std::function<bool(const MessageView&)>& visit);
  bool selected(const ReadOptions& options, const Channel& channel, Timestamp log_time) const;

  std::unique_ptr<Source> source_;
  Header header_;
  Footer footer_;
  std::uint64_t data_start_ = 0;  ///< after the Header record
  std::uint64_t data_limit_ = 0;  ///< where the summary (or the footer) begins
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::optional<Statistics> statistics_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::uint64_t attachment_indexes_ = 0, metadata_indexes_ = 0;
};

}  // namespace dualpose::mcap
