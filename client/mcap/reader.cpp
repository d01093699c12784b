#include "mcap/reader.hpp"

#include <algorithm>
#include <array>
#include <queue>

#include "mcap/crc32.hpp"
#include "mcap/records.hpp"

namespace dualpose::mcap {
namespace {

const char* const kTruncatedHint =
    ": the file is truncated, or still being written (`dualpose record --recover FILE OUT` rescues every complete "
    "chunk of it)";

std::string range(std::uint64_t begin, std::uint64_t end) {
  return "[" + std::to_string(begin) + ", " + std::to_string(end) + ")";
}

/// One chunk's messages, decompressed, in log-time order.
struct LoadedChunk {
  struct Entry {
    MessageHeader header;
    std::size_t data_offset = 0;
    std::size_t data_size = 0;
  };
  Bytes records;
  std::vector<Entry> entries;
  std::size_t next = 0;
  std::uint64_t file_offset = 0;
};

/// Stops a scan from inside its visitor.
struct StopScan {};

}  // namespace

Reader::Reader(const std::string& path) : source_(std::make_unique<FileSource>(path)) { open(); }

Reader::Reader(std::unique_ptr<Source> source) : source_(std::move(source)) { open(); }

void Reader::open() {
  const std::uint64_t size = source_->size();
  std::array<std::uint8_t, kMagic.size() + kRecordPrefixBytes> start{};
  if (size < kMagic.size()) throw FormatError(0, "not an MCAP file: it is shorter than the MCAP magic");
  source_->read(0, std::span<std::uint8_t>(start).first(kMagic.size()));
  if (!std::equal(kMagic.begin(), kMagic.end(), start.begin()))
    throw FormatError(0, "not an MCAP file: it does not start with the MCAP magic");
  if (size < start.size())
    throw FormatError(kMagic.size(), std::string("the file ends inside its Header") + kTruncatedHint);
  source_->read(0, start);
  Cursor prefix(std::span<const std::uint8_t>(start).subspan(kMagic.size()), kMagic.size(), "Header record");
  if (prefix.u8() != static_cast<std::uint8_t>(Opcode::Header))
    throw FormatError(kMagic.size(), "the first record is a " + opcode_name(start[kMagic.size()]) + ", not a Header");
  const std::uint64_t header_length = prefix.u64();
  if (header_length > size - start.size())
    throw FormatError(kMagic.size(), "Header record claims " + std::to_string(header_length) +
                                         " bytes, but the file has only " + std::to_string(size - start.size()) +
                                         " after its length");
  Bytes header(static_cast<std::size_t>(header_length));
  source_->read(start.size(), header);
  Cursor hc(header, start.size(), "Header record");
  header_ = parse_header(hc);
  data_start_ = start.size() + header_length;

  if (size < data_start_ + kFooterAndMagicBytes)
    throw FormatError(size, std::string("no Footer after the Header") + kTruncatedHint);
  const std::uint64_t footer_at = size - kFooterAndMagicBytes;
  std::array<std::uint8_t, kFooterAndMagicBytes> end{};
  source_->read(footer_at, end);
  if (!std::equal(kMagic.begin(), kMagic.end(), end.end() - kMagic.size()))
    throw FormatError(size - kMagic.size(), std::string("the file does not end with the MCAP magic") + kTruncatedHint);
  Cursor fc(std::span<const std::uint8_t>(end).first(kFooterRecordBytes), footer_at, "Footer record");
  if (fc.u8() != static_cast<std::uint8_t>(Opcode::Footer))
    throw FormatError(footer_at, "the record before the closing magic is a " + opcode_name(end[0]) + ", not a Footer" +
                                     kTruncatedHint);
  if (const std::uint64_t length = fc.u64(); length != kFooterRecordBytes - kRecordPrefixBytes)
    throw FormatError(footer_at, "Footer record of " + std::to_string(length) + " bytes (a Footer has 20)");
  footer_ = parse_footer(fc);
  data_limit_ = footer_at;
  if (footer_.summary_start != 0) {
    if (footer_.summary_start < data_start_ || footer_.summary_start > footer_at)
      throw FormatError(footer_at, "Footer: summary_start " + std::to_string(footer_.summary_start) +
                                       " is outside the file's records " + range(data_start_, footer_at));
    if (footer_.summary_offset_start != 0 &&
        (footer_.summary_offset_start < footer_.summary_start || footer_.summary_offset_start > footer_at))
      throw FormatError(footer_at, "Footer: summary_offset_start " + std::to_string(footer_.summary_offset_start) +
                                       " is outside the summary " + range(footer_.summary_start, footer_at));
    data_limit_ = footer_.summary_start;
    read_summary();
  }
}

void Reader::read_summary() {
  const std::uint64_t footer_at = source_->size() - kFooterAndMagicBytes;
  const std::uint64_t begin = footer_.summary_start;
  const std::uint64_t records_end = footer_.summary_offset_start != 0 ? footer_.summary_offset_start : footer_at;
  // The summary, its offsets and the footer up to its summary_crc: what the summary CRC covers.
  Bytes summary(static_cast<std::size_t>(footer_at - begin + kRecordPrefixBytes + 16));
  source_->read(begin, summary);
  if (footer_.summary_crc != 0) {
    const std::uint32_t crc = crc32(summary);
    if (crc != footer_.summary_crc)
      throw FormatError(begin, "summary CRC mismatch (the Footer says " + std::to_string(footer_.summary_crc) +
                                   ", the summary gives " + std::to_string(crc) + "): the summary is corrupt");
  }
  std::map<std::uint16_t, std::uint64_t> channel_at;
  std::uint64_t pos = begin;
  while (pos < records_end) {
    Cursor prefix(std::span<const std::uint8_t>(summary).subspan(static_cast<std::size_t>(pos - begin)), pos,
                  "summary record");
    const std::uint8_t opcode = prefix.u8();
    const std::uint64_t length = prefix.u64();
    const std::string name = opcode_name(opcode) + " record";
    if (length > records_end - pos - kRecordPrefixBytes)
      throw FormatError(pos, name + " claims " + std::to_string(length) + " bytes, past the end of the summary at " +
                                 std::to_string(records_end));
    Cursor c(prefix.take(length, name.c_str()), pos + kRecordPrefixBytes, name.c_str());
    switch (static_cast<Opcode>(opcode)) {
      case Opcode::Schema: {
        Schema s = parse_schema(c);
        if (s.id == 0) break;
        const auto [it, added] = schemas_.emplace(s.id, s);
        if (!added && !same_schema(it->second, s))
          throw FormatError(pos, "Schema " + std::to_string(s.id) + " appears twice with different contents");
        break;
      }
      case Opcode::Channel: {
        Channel ch = parse_channel(c);
        const auto [it, added] = channels_.emplace(ch.id, ch);
        if (!added && !same_channel(it->second, ch))
          throw FormatError(pos, "Channel " + std::to_string(ch.id) + " appears twice with different contents");
        channel_at.emplace(ch.id, pos);
        break;
      }
      case Opcode::ChunkIndex: {
        ChunkIndex ci = parse_chunk_index(c);
        if (ci.chunk_start_offset < data_start_ || ci.chunk_start_offset >= data_limit_ ||
            ci.chunk_length < kRecordPrefixBytes || ci.chunk_length > data_limit_ - ci.chunk_start_offset)
          throw FormatError(pos, "Chunk Index: its chunk " +
                                     range(ci.chunk_start_offset, ci.chunk_start_offset + ci.chunk_length) +
                                     " is not inside the data section " + range(data_start_, data_limit_));
        chunk_indexes_.push_back(std::move(ci));
        break;
      }
      case Opcode::Statistics:
        if (statistics_) throw FormatError(pos, "a second Statistics record (a file has at most one)");
        statistics_ = parse_statistics(c);
        break;
      case Opcode::AttachmentIndex: (void)parse_attachment_index(c), ++attachment_indexes_; break;
      case Opcode::MetadataIndex: (void)parse_metadata_index(c), ++metadata_indexes_; break;
      default: break;  // anything else in the summary is not needed to read the file
    }
    pos += kRecordPrefixBytes + length;
  }
  for (const auto& [id, channel] : channels_)
    if (channel.schema_id != 0 && schemas_.count(channel.schema_id) == 0)
      throw FormatError(channel_at.at(id), "Channel " + std::to_string(id) + " (\"" + channel.topic +
                                               "\") names schema " + std::to_string(channel.schema_id) +
                                               ", which the file does not define");
}

void Reader::complete_from_scan() {
  if (has_summary() && statistics_ && (!channels_.empty() || statistics_->channel_count == 0)) return;
  struct Collect final : ScanVisitor {
    Reader& reader;
    Statistics stats;
    bool data = true;
    explicit Collect(Reader& r) : reader(r) {}
    void schema(const Schema& s) override { reader.schemas_.emplace(s.id, s); }
    void channel(const Channel& c) override { reader.channels_.emplace(c.id, c); }
    void message(const MessageView& m) override {
      const Timestamp t = m.header.log_time;
      stats.message_start_time = stats.message_count == 0 ? t : std::min(stats.message_start_time, t);
      stats.message_end_time = stats.message_count == 0 ? t : std::max(stats.message_end_time, t);
      ++stats.message_count;
      ++stats.channel_message_counts[m.header.channel_id];
    }
    void chunk(const ChunkHeader&, std::uint64_t) override {
      if (data) ++stats.chunk_count;
    }
    void attachment(const Attachment&) override { ++stats.attachment_count; }
    void metadata(const Metadata&) override { ++stats.metadata_count; }
    void data_end(std::uint32_t) override { data = false; }
  } collect(*this);
  (void)scan(*source_, collect);
  if (!statistics_) {
    collect.stats.schema_count = static_cast<std::uint16_t>(schemas_.size());
    collect.stats.channel_count = static_cast<std::uint32_t>(channels_.size());
    statistics_ = collect.stats;
  }
}

bool Reader::selected(const ReadOptions& options, const Channel& channel, Timestamp log_time) const {
  return log_time >= options.start && (!options.end || log_time < *options.end) &&
         (!options.channel_filter || options.channel_filter(channel));
}

void Reader::read_messages(const ReadOptions& options, const std::function<bool(const MessageView&)>& visit) {
  if (indexed())
    read_messages_indexed(options, visit);
  else
    read_messages_scanned(options, visit);
}

void Reader::read_messages_scanned(const ReadOptions& options, const std::function<bool(const MessageView&)>& visit) {
  struct Forward final : ScanVisitor {
    const Reader& reader;
    const ReadOptions& options;
    const std::function<bool(const MessageView&)>& visit;
    Forward(const Reader& r, const ReadOptions& o, const std::function<bool(const MessageView&)>& v)
        : reader(r), options(o), visit(v) {}
    void message(const MessageView& m) override {
      if (reader.selected(options, m.channel, m.header.log_time) && !visit(m)) throw StopScan{};
    }
  } forward(*this, options, visit);
  try {
    (void)scan(*source_, forward);
  } catch (const StopScan&) {  // the visitor asked to stop
  }
}

void Reader::read_messages_indexed(const ReadOptions& options, const std::function<bool(const MessageView&)>& visit) {
  // The chunks that may hold a selected message, by their first log time.
  std::vector<const ChunkIndex*> order;
  for (const ChunkIndex& ci : chunk_indexes_) {
    if (ci.message_end_time < options.start || (options.end && ci.message_start_time >= *options.end)) continue;
    if (options.channel_filter && !ci.message_index_offsets.empty()) {
      bool any = false;
      for (const auto& [id, offset] : ci.message_index_offsets) {
        const auto it = channels_.find(id);
        any = any || it == channels_.end() || options.channel_filter(it->second);
      }
      if (!any) continue;
    }
    order.push_back(&ci);
  }
  std::stable_sort(order.begin(), order.end(), [](const ChunkIndex* a, const ChunkIndex* b) {
    return a->message_start_time != b->message_start_time ? a->message_start_time < b->message_start_time
                                                          : a->chunk_start_offset < b->chunk_start_offset;
  });

  Decompressor decompressor;
  Bytes raw;
  auto load = [&](const ChunkIndex& ci) {
    auto chunk = std::make_unique<LoadedChunk>();
    chunk->file_offset = ci.chunk_start_offset;
    if (ci.chunk_length > kMaxChunkRecordsBytes + 4096)
      throw FormatError(ci.chunk_start_offset, "Chunk record of " + std::to_string(ci.chunk_length) +
                                                   " bytes, larger than this reader accepts");
    raw.resize(static_cast<std::size_t>(ci.chunk_length));
    source_->read(ci.chunk_start_offset, raw);
    Cursor prefix(raw, ci.chunk_start_offset, "Chunk record");
    if (const std::uint8_t op = prefix.u8(); op != static_cast<std::uint8_t>(Opcode::Chunk))
      throw FormatError(ci.chunk_start_offset, "a Chunk Index points here, at a " + opcode_name(op) + " record");
    if (const std::uint64_t length = prefix.u64(); length != ci.chunk_length - kRecordPrefixBytes)
      throw FormatError(ci.chunk_start_offset, "Chunk record of " + std::to_string(length) +
                                                   " bytes, but its Chunk Index says " +
                                                   std::to_string(ci.chunk_length - kRecordPrefixBytes));
    Cursor c(prefix.take(prefix.remaining(), "records"), ci.chunk_start_offset + kRecordPrefixBytes, "Chunk record");
    const ChunkHeader header = parse_chunk(c);
    open_chunk(header, ci.chunk_start_offset, decompressor, chunk->records);
    for_each_chunk_record(chunk->records, ci.chunk_start_offset, [&](std::uint8_t opcode, Cursor& content) {
      switch (static_cast<Opcode>(opcode)) {
        case Opcode::Schema: {
          Schema s = parse_schema(content);
          if (s.id != 0) schemas_.emplace(s.id, std::move(s));
          return;
        }
        case Opcode::Channel: {
          Channel ch = parse_channel(content);
          if (ch.schema_id != 0 && schemas_.count(ch.schema_id) == 0)
            content.fail("Channel " + std::to_string(ch.id) + " names schema " + std::to_string(ch.schema_id) +
                         ", which the file does not define");
          channels_.emplace(ch.id, std::move(ch));
          return;
        }
        case Opcode::Message: {
          const MessageHeader h = parse_message_header(content);
          const auto it = channels_.find(h.channel_id);
          if (it == channels_.end())
            content.fail("Message on channel " + std::to_string(h.channel_id) + ", which the file does not define");
          const std::span<const std::uint8_t> data = content.take(content.remaining(), "data");
          if (selected(options, it->second, h.log_time))
            chunk->entries.push_back({h, static_cast<std::size_t>(data.data() - chunk->records.data()), data.size()});
          return;
        }
        default: return;
      }
    });
    std::stable_sort(chunk->entries.begin(), chunk->entries.end(),
                     [](const auto& a, const auto& b) { return a.header.log_time < b.header.log_time; });
    return chunk;
  };

  // A k-way merge of the loaded chunks by their next message; a chunk is loaded once the merge
  // reaches its first log time, and freed once its last message is out.
  std::vector<std::unique_ptr<LoadedChunk>> loaded;
  auto later = [](const LoadedChunk* a, const LoadedChunk* b) {
    const Timestamp ta = a->entries[a->next].header.log_time, tb = b->entries[b->next].header.log_time;
    return ta != tb ? ta > tb : a->file_offset > b->file_offset;
  };
  std::priority_queue<LoadedChunk*, std::vector<LoadedChunk*>, decltype(later)> heap(later);
  std::size_t i = 0;
  for (;;) {
    while (i < order.size() &&
           (heap.empty() || order[i]->message_start_time <= heap.top()->entries[heap.top()->next].header.log_time)) {
      std::unique_ptr<LoadedChunk> chunk = load(*order[i++]);
      if (chunk->entries.empty()) continue;
      heap.push(chunk.get());
      loaded.push_back(std::move(chunk));
    }
    if (heap.empty()) return;
    LoadedChunk* top = heap.top();
    heap.pop();
    const LoadedChunk::Entry& e = top->entries[top->next];
    const Channel& channel = channels_.at(e.header.channel_id);
    const Schema* schema = channel.schema_id != 0 ? &schemas_.at(channel.schema_id) : nullptr;
    if (!visit(MessageView{channel, schema, e.header,
                           std::span<const std::uint8_t>(top->records).subspan(e.data_offset, e.data_size)}))
      return;
    if (++top->next < top->entries.size()) {
      heap.push(top);
    } else {
      std::erase_if(loaded, [top](const auto& c) { return c.get() == top; });
    }
  }
}

}  // namespace dualpose::mcap
