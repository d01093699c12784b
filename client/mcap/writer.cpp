#include "mcap/writer.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#ifndef DUALPOSE_VERSION
#error "DUALPOSE_VERSION must be defined by the build (client/CMakeLists.txt)"
#endif

namespace dualpose::mcap {
namespace {

constexpr std::uint64_t kChunkFixedBytes = kRecordPrefixBytes + 8 + 8 + 8 + 4 + 4 + 8;  // + compression + records
constexpr std::uint64_t kMessageIndexFixedBytes = kRecordPrefixBytes + 2 + 4;           // + 16 per message
constexpr std::uint64_t kChunkIndexFixedBytes = kRecordPrefixBytes + 8 + 8 + 8 + 8 + 4 + 8 + 4 + 8 + 8;
constexpr std::uint64_t kSummaryOffsetBytes = kRecordPrefixBytes + 1 + 8 + 8;
constexpr std::uint64_t kDataEndBytes = kRecordPrefixBytes + 4;

std::uint64_t chunk_index_record_bytes(std::size_t channels, std::size_t compression_bytes) {
  return kChunkIndexFixedBytes + 10 * channels + compression_bytes;
}

void write_schema(RecordWriter& w, const Schema& s) {
  const std::size_t start = w.begin_record(Opcode::Schema);
  w.u16(s.id);
  w.string(s.name);
  w.string(s.encoding);
  w.string(s.data);
  w.end_record(start);
}

void write_channel(RecordWriter& w, const Channel& c) {
  const std::size_t start = w.begin_record(Opcode::Channel);
  w.u16(c.id);
  w.u16(c.schema_id);
  w.string(c.topic);
  w.string(c.message_encoding);
  w.string_map(c.metadata);
  w.end_record(start);
}

}  // namespace

std::string library_name() { return std::string("dualpose ") + DUALPOSE_VERSION; }

Writer::Writer(std::unique_ptr<Sink> sink, WriterOptions options)
    : sink_(std::move(sink)), options_(std::move(options)), compressor_(options_.compression, options_.zstd_level) {
  if (options_.chunk_size == 0) throw std::invalid_argument("mcap: the chunk size must be positive");
  emit(kMagic);
  scratch_.clear();
  RecordWriter w(scratch_);
  const std::size_t start = w.begin_record(Opcode::Header);
  w.string(options_.profile);
  w.string(options_.library);
  w.end_record(start);
  emit_record(scratch_);
  flush_pending();
}

Writer::~Writer() {
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw; close() reports errors
  }
}

void Writer::add_schema(const Schema& schema) {
  if (closed_) throw std::logic_error("mcap: add_schema after close");
  if (schema.id == 0) throw std::invalid_argument("mcap: schema id 0 is reserved (no schema)");
  if (!schemas_.emplace(schema.id, schema).second)
    throw std::invalid_argument("mcap: schema id " + std::to_string(schema.id) + " declared twice");
  scratch_.clear();
  RecordWriter w(scratch_);
  write_schema(w, schema);
  emit_record(scratch_);
  summary_schema_bytes_ += scratch_.size();
  statistics_.schema_count = static_cast<std::uint16_t>(schemas_.size());
}

void Writer::add_channel(const Channel& channel) {
  if (closed_) throw std::logic_error("mcap: add_channel after close");
  if (channel.schema_id != 0 && schemas_.count(channel.schema_id) == 0)
    throw std::invalid_argument("mcap: channel " + channel.topic + " names undeclared schema " +
                                std::to_string(channel.schema_id));
  if (!channels_.emplace(channel.id, channel).second)
    throw std::invalid_argument("mcap: channel id " + std::to_string(channel.id) + " declared twice");
  scratch_.clear();
  RecordWriter w(scratch_);
  write_channel(w, channel);
  emit_record(scratch_);
  summary_channel_bytes_ += scratch_.size();
  statistics_.channel_count = static_cast<std::uint32_t>(channels_.size());
  statistics_.channel_message_counts.emplace(channel.id, 0);
}

void Writer::write(const MessageHeader& header, std::span<const std::uint8_t> data) {
  if (closed_) throw std::logic_error("mcap: write after close");
  if (channels_.count(header.channel_id) == 0)
    throw std::invalid_argument("mcap: message on undeclared channel " + std::to_string(header.channel_id));
  const std::uint64_t offset = chunk_records_.size();
  RecordWriter w(chunk_records_);
  const std::size_t start = w.begin_record(Opcode::Message);
  w.u16(header.channel_id);
  w.u32(header.sequence);
  w.u64(header.log_time);
  w.u64(header.publish_time);
  w.raw(data);
  w.end_record(start);
  chunk_index_entries_[header.channel_id].emplace_back(header.log_time, offset);
  if (chunk_messages_++ == 0) {
    chunk_start_ = chunk_end_ = header.log_time;
  } else {
    chunk_start_ = std::min(chunk_start_, header.log_time);
    chunk_end_ = std::max(chunk_end_, header.log_time);
  }
  if (statistics_.message_count++ == 0) {
    statistics_.message_start_time = statistics_.message_end_time = header.log_time;
  } else {
    statistics_.message_start_time = std::min(statistics_.message_start_time, header.log_time);
    statistics_.message_end_time = std::max(statistics_.message_end_time, header.log_time);
  }
  ++statistics_.channel_message_counts[header.channel_id];
  if (chunk_records_.size() >= options_.chunk_size) flush_chunk();
}

void Writer::flush_chunk() {
  if (chunk_messages_ == 0) return;
  const std::uint32_t crc = crc32(chunk_records_);
  if (options_.compression != Compression::None) compressor_.compress(chunk_records_, compressed_);
  // A chunk that does not shrink is stored as it is: never larger than its records plus the header.
  const bool keep = options_.compression != Compression::None && compressed_.size() < chunk_records_.size();
  const std::string compression = keep ? compression_field(options_.compression) : "";
  const Bytes& payload = keep ? compressed_ : chunk_records_;

  ChunkIndex index;
  index.message_start_time = chunk_start_;
  index.message_end_time = chunk_end_;
  index.chunk_start_offset = position_;
  index.compression = compression;
  index.compressed_size = payload.size();
  index.uncompressed_size = chunk_records_.size();

  scratch_.clear();
  RecordWriter w(scratch_);
  w.u8(static_cast<std::uint8_t>(Opcode::Chunk));
  w.u64(8 + 8 + 8 + 4 + 4 + compression.size() + 8 + payload.size());
  w.u64(chunk_start_);
  w.u64(chunk_end_);
  w.u64(chunk_records_.size());
  w.u32(crc);
  w.string(compression);
  w.u64(payload.size());
  emit_record(scratch_);
  emit(payload);
  index.chunk_length = position_ - index.chunk_start_offset;

  const std::uint64_t indexes_start = position_;
  for (auto& [channel, entries] : chunk_index_entries_) {
    if (entries.empty()) continue;
    // Readers binary-search an index by log time: in time order, ties in file order.
    std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    index.message_index_offsets.emplace(channel, position_);
    scratch_.clear();
    RecordWriter iw(scratch_);
    const std::size_t start = iw.begin_record(Opcode::MessageIndex);
    iw.u16(channel);
    iw.u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, offset] : entries) iw.u64(time), iw.u64(offset);
    iw.end_record(start);
    emit_record(scratch_);
    entries.clear();
  }
  index.message_index_length = position_ - indexes_start;
  summary_chunk_index_bytes_ += chunk_index_record_bytes(index.message_index_offsets.size(), compression.size());
  chunk_indexes_.push_back(std::move(index));
  ++statistics_.chunk_count;

  chunk_records_.clear();
  chunk_messages_ = 0;
  flush_pending();
}

std::uint64_t Writer::statistics_record_bytes() const noexcept {
  return kRecordPrefixBytes + 8 + 2 + 4 + 4 + 4 + 4 + 8 + 8 + 4 + 10 * statistics_.channel_message_counts.size();
}

std::uint64_t Writer::size_if_closed_after(std::uint64_t data_bytes) const noexcept {
  const std::uint64_t message = kRecordPrefixBytes + kMessageFixedBytes + data_bytes;
  std::size_t channels = 1;  // the new message may be the first of its channel in the chunk
  std::uint64_t message_indexes = kMessageIndexFixedBytes + 16;
  for (const auto& [channel, entries] : chunk_index_entries_)
    if (!entries.empty()) ++channels, message_indexes += kMessageIndexFixedBytes + 16 * entries.size();
  const std::uint64_t longest_compression = 4;  // "zstd"
  const std::uint64_t chunk = kChunkFixedBytes + longest_compression + chunk_records_.size() + message;
  const std::uint64_t summary = summary_schema_bytes_ + summary_channel_bytes_ + statistics_record_bytes() +
                                summary_chunk_index_bytes_ + chunk_index_record_bytes(channels, longest_compression) +
                                4 * kSummaryOffsetBytes;
  return position_ + chunk + message_indexes + kDataEndBytes + summary + kFooterAndMagicBytes;
}

void Writer::close() {
  if (closed_) return;
  flush_chunk();
  scratch_.clear();
  RecordWriter w(scratch_);
  const std::size_t start = w.begin_record(Opcode::DataEnd);
  w.u32(data_crc_.value());
  w.end_record(start);
  emit_record(scratch_);
  in_data_section_ = false;
  write_summary();
  flush_pending();
  sink_->sync();
  closed_ = true;
}

void Writer::write_summary() {
  const std::uint64_t summary_start = position_;
  Crc32 summary_crc;
  std::vector<SummaryOffset> groups;
  // One group of records of one opcode, made by `fill` into scratch_.
  auto group = [&](Opcode op, const auto& fill) {
    scratch_.clear();
    RecordWriter w(scratch_);
    fill(w);
    if (scratch_.empty()) return;
    groups.push_back({static_cast<std::uint8_t>(op), position_, scratch_.size()});
    summary_crc.update(scratch_);
    emit_record(scratch_);
  };
  group(Opcode::Schema, [&](RecordWriter& w) {
    for (const auto& [id, schema] : schemas_) write_schema(w, schema);
  });
  group(Opcode::Channel, [&](RecordWriter& w) {
    for (const auto& [id, channel] : channels_) write_channel(w, channel);
  });
  group(Opcode::Statistics, [&](RecordWriter& w) {
    const std::size_t start = w.begin_record(Opcode::Statistics);
    w.u64(statistics_.message_count);
    w.u16(statistics_.schema_count);
    w.u32(statistics_.channel_count);
    w.u32(statistics_.attachment_count);
    w.u32(statistics_.metadata_count);
    w.u32(statistics_.chunk_count);
    w.u64(statistics_.message_start_time);
    w.u64(statistics_.message_end_time);
    w.u16_u64_map(statistics_.channel_message_counts);
    w.end_record(start);
  });
  group(Opcode::ChunkIndex, [&](RecordWriter& w) {
    for (const ChunkIndex& c : chunk_indexes_) {
      const std::size_t start = w.begin_record(Opcode::ChunkIndex);
      w.u64(c.message_start_time);
      w.u64(c.message_end_time);
      w.u64(c.chunk_start_offset);
      w.u64(c.chunk_length);
      w.u16_u64_map(c.message_index_offsets);
      w.u64(c.message_index_length);
      w.string(c.compression);
      w.u64(c.compressed_size);
      w.u64(c.uncompressed_size);
      w.end_record(start);
    }
  });
  const std::uint64_t summary_offset_start = position_;
  scratch_.clear();
  RecordWriter w(scratch_);
  for (const SummaryOffset& g : groups) {
    const std::size_t start = w.begin_record(Opcode::SummaryOffset);
    w.u8(g.group_opcode);
    w.u64(g.group_start);
    w.u64(g.group_length);
    w.end_record(start);
  }
  // The summary CRC runs from the summary's first byte through the footer's summary_offset_start.
  w.u8(static_cast<std::uint8_t>(Opcode::Footer));
  w.u64(8 + 8 + 4);
  w.u64(summary_start);
  w.u64(summary_offset_start);
  summary_crc.update(scratch_);
  w.u32(summary_crc.value());
  w.raw(std::span<const std::uint8_t>(kMagic));
  emit_record(scratch_);
}

void Writer::emit(std::span<const std::uint8_t> bytes) {
  if (in_data_section_) data_crc_.update(bytes);
  position_ += bytes.size();
  if (bytes.size() >= 64 * 1024) {  // a chunk's payload: straight to the sink, not through pending_
    flush_pending();
    sink_->write(bytes);
  } else {
    pending_.insert(pending_.end(), bytes.begin(), bytes.end());
  }
}

void Writer::flush_pending() {
  if (pending_.empty()) return;
  sink_->write(pending_);
  pending_.clear();
}

}  // namespace dualpose::mcap
