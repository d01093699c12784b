// The MCAP writer and the indexed reader of client/mcap, against each other: every message back
// in log-time order (ties in file order), the summary and its statistics, filters, and the
// layout the spec asks for (chunks, message indexes, summary offsets, CRCs).
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <map>
#include <random>

#include "mcap/records.hpp"
#include "mcap/scan.hpp"
#include "mcap_support.hpp"

namespace dualpose::mcap {
namespace {

using test::MemoryFile;
using test::read_all;
using test::Sent;

/// Writes `count` random messages on `channels` channels, log times shuffled within windows.
std::vector<Sent> write_random(Writer& w, std::mt19937_64& rng, int count, int channels) {
  test::declare_channels(w, channels);
  std::vector<Sent> sent;
  Timestamp t = 1'700'000'000'000'000'000ull;
  for (int i = 0; i < count; ++i) {
    t += rng() % 1000;
    Sent s;
    s.header.channel_id = static_cast<std::uint16_t>(1 + rng() % static_cast<unsigned>(channels));
    s.header.sequence = static_cast<std::uint32_t>(i);
    s.header.log_time = t - rng() % 3000;  // out of order by up to a few messages
    s.header.publish_time = s.header.log_time - 17;
    s.data = test::random_bytes(rng, 300);
    w.write(s.header, s.data);
    sent.push_back(std::move(s));
  }
  return sent;
}

/// A closed file of `count` random messages on `channels` channels, chunks of `chunk_size` bytes.
struct RandomFile {
  MemoryFile file;
  std::vector<Sent> sent;
};
RandomFile random_file(std::uint64_t seed, std::uint64_t chunk_size, int count, int channels,
                       Compression c = Compression::Zstd) {
  std::mt19937_64 rng(seed);
  WriterOptions options;
  options.chunk_size = chunk_size;
  options.compression = c;
  RandomFile out{MemoryFile(options), {}};
  out.sent = write_random(*out.file.writer, rng, count, channels);
  out.file.writer->close();
  return out;
}

std::vector<Sent> in_log_time_order(std::vector<Sent> v) {
  std::stable_sort(v.begin(), v.end(),
                   [](const Sent& a, const Sent& b) { return a.header.log_time < b.header.log_time; });
  return v;
}

// The core property: any mix of chunk sizes, compressions and channels reads back exactly, in
// log-time order, with statistics that count it.
TEST(WriterReader, RandomFilesReadBackInLogTimeOrderWithMatchingStatistics) {
  std::mt19937_64 rng(2024);
  for (int trial = 0; trial < 60; ++trial) {
    WriterOptions options;
    options.compression = static_cast<Compression>(trial % 3);
    options.chunk_size = std::uint64_t{64} << (trial % 12);  // 64 B .. 128 KiB
    MemoryFile file(options);
    const int channels = 1 + trial % 5;
    const std::vector<Sent> sent = write_random(*file.writer, rng, 1 + static_cast<int>(rng() % 800), channels);
    file.writer->close();

    auto reader = test::read_memory(file.bytes());
    ASSERT_TRUE(reader->has_summary());
    ASSERT_TRUE(reader->indexed());
    ASSERT_EQ(read_all(*reader), in_log_time_order(sent)) << "trial " << trial;
    const Statistics& st = *reader->statistics();
    EXPECT_EQ(st.message_count, sent.size());
    EXPECT_EQ(st.channel_count, static_cast<std::uint32_t>(channels));
    EXPECT_EQ(st.schema_count, 1);
    EXPECT_EQ(st.chunk_count, reader->chunk_indexes().size());
    std::map<std::uint16_t, std::uint64_t> counts;
    for (int c = 1; c <= channels; ++c) counts[static_cast<std::uint16_t>(c)] = 0;
    Timestamp first = sent[0].header.log_time, last = first;
    for (const Sent& s : sent) {
      ++counts[s.header.channel_id];
      first = std::min(first, s.header.log_time);
      last = std::max(last, s.header.log_time);
    }
    EXPECT_EQ(st.channel_message_counts, counts);
    EXPECT_EQ(st.message_start_time, first);
    EXPECT_EQ(st.message_end_time, last);
    for (const ChunkIndex& ci : reader->chunk_indexes())
      EXPECT_EQ(ci.compression,
                ci.compressed_size < ci.uncompressed_size ? compression_field(options.compression) : "");
  }
}

// A strict linear scan of the same files sees every message in file order and every CRC right.
TEST(WriterReader, AStrictScanSeesEveryMessageInFileOrderAndEveryCrcHolds) {
  for (Compression c : {Compression::None, Compression::Zstd, Compression::Lz4}) {
    const RandomFile f = random_file(5, 4096, 2000, 3, c);
    const MemoryFile& file = f.file;
    const std::vector<Sent>& sent = f.sent;
    struct Collect final : ScanVisitor {
      std::vector<Sent> messages;
      int footers = 0, data_ends = 0;
      void message(const MessageView& m) override {
        messages.push_back({m.header, Bytes(m.data.begin(), m.data.end())});
      }
      void footer(const Footer&) override { ++footers; }
      void data_end(std::uint32_t crc) override { data_ends += crc != 0 ? 1 : 0; }
    } collect;
    const MemorySource source(file.bytes());
    const ScanReport report = scan(source, collect);
    EXPECT_TRUE(report.complete);
    EXPECT_EQ(collect.messages, sent);
    EXPECT_EQ(collect.footers, 1);
    EXPECT_EQ(collect.data_ends, 1);  // a CRC was written, and it held
  }
}

TEST(WriterReader, TheSummaryHasEveryGroupWithSummaryOffsetsAndACrc) {
  const RandomFile f = random_file(9, 1000, 100, 2);
  const MemoryFile& file = f.file;
  struct Summary final : ScanVisitor {
    bool after_data_end = false;
    std::map<std::uint8_t, SummaryOffset> offsets;
    int schemas = 0, channels = 0, chunk_indexes = 0, stats = 0;
    void data_end(std::uint32_t) override { after_data_end = true; }
    void schema(const Schema&) override { schemas += after_data_end; }
    void channel(const Channel&) override { channels += after_data_end; }
    void chunk_index(const ChunkIndex&) override { ++chunk_indexes; }
    void statistics(const Statistics&) override { ++stats; }
    void summary_offset(const SummaryOffset& o) override { offsets[o.group_opcode] = o; }
  } summary;
  const MemorySource source(file.bytes());
  scan(source, summary);
  EXPECT_EQ(summary.schemas, 1);
  EXPECT_EQ(summary.channels, 2);
  EXPECT_EQ(summary.stats, 1);
  auto reader = test::read_memory(file.bytes());
  EXPECT_EQ(summary.chunk_indexes, static_cast<int>(reader->chunk_indexes().size()));
  EXPECT_GT(summary.chunk_indexes, 1);
  for (Opcode op : {Opcode::Schema, Opcode::Channel, Opcode::Statistics, Opcode::ChunkIndex})
    EXPECT_EQ(summary.offsets.count(static_cast<std::uint8_t>(op)), 1u) << opcode_name(static_cast<std::uint8_t>(op));
  EXPECT_NE(reader->footer().summary_crc, 0u);
  // Each group's offset points at a record of its opcode.
  for (const auto& [op, o] : summary.offsets) EXPECT_EQ(file.bytes()[o.group_start], op);
}

TEST(WriterReader, EveryChunkIsFollowedByOneMessageIndexPerChannelInIt) {
  const RandomFile f = random_file(11, 2000, 500, 4);
  const MemoryFile& file = f.file;
  auto reader = test::read_memory(file.bytes());
  const Bytes& b = file.bytes();
  for (const ChunkIndex& ci : reader->chunk_indexes()) {
    ASSERT_EQ(b[ci.chunk_start_offset], static_cast<std::uint8_t>(Opcode::Chunk));
    std::uint64_t at = ci.chunk_start_offset + ci.chunk_length;
    for (const auto& [channel, offset] : ci.message_index_offsets) {
      EXPECT_EQ(offset, at);  // back to back, right after the chunk
      ASSERT_EQ(b[offset], static_cast<std::uint8_t>(Opcode::MessageIndex));
      Cursor c(std::span<const std::uint8_t>(b).subspan(offset + 1), offset + 1, "test");
      at = offset + kRecordPrefixBytes + c.u64();
      EXPECT_EQ(c.u16(), channel);
    }
    EXPECT_EQ(at - ci.chunk_start_offset - ci.chunk_length, ci.message_index_length);
  }
}

TEST(WriterReader, TimeRangeAndChannelFilterSelectExactlyTheirMessages) {
  const RandomFile f = random_file(13, 3000, 1500, 3);
  const MemoryFile& file = f.file;
  const std::vector<Sent> sent = in_log_time_order(f.sent);
  auto reader = test::read_memory(file.bytes());
  ReadOptions o;
  o.start = sent[300].header.log_time;
  o.end = sent[900].header.log_time;
  o.channel_filter = [](const Channel& c) { return c.topic != "topic/2"; };
  std::vector<Sent> expected;
  for (const Sent& s : sent)
    if (s.header.log_time >= o.start && s.header.log_time < *o.end && s.header.channel_id != 2) expected.push_back(s);
  EXPECT_EQ(read_all(*reader, o), expected);
}

TEST(WriterReader, AVisitorThatReturnsFalseStopsTheRead) {
  const RandomFile f = random_file(17, WriterOptions{}.chunk_size, 100, 1);
  const MemoryFile& file = f.file;
  auto reader = test::read_memory(file.bytes());
  int seen = 0;
  reader->read_messages({}, [&](const MessageView&) { return ++seen < 10; });
  EXPECT_EQ(seen, 10);
}

// Fuzzing found it (tests/fuzz/corpus/mcap/crash-max-log-time-excluded-by-default-end): a read
// with no end must not stop short of the largest timestamp.
TEST(WriterReader, AMessageAtTheLargestLogTimeIsRead) {
  MemoryFile file;
  test::declare_channels(*file.writer, 1);
  const Timestamp last = std::numeric_limits<Timestamp>::max();
  file.writer->write({1, 0, last, last}, Bytes{1});
  file.writer->write({1, 1, 5, 5}, Bytes{2});
  file.writer->close();
  auto reader = test::read_memory(file.bytes());
  const std::vector<Sent> got = read_all(*reader);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].header.log_time, last);
}

TEST(WriterReader, AnEmptyFileHasASummaryAndNoMessages) {
  MemoryFile file;
  file.writer->close();
  auto reader = test::read_memory(file.bytes());
  EXPECT_TRUE(reader->has_summary());
  EXPECT_EQ(reader->statistics()->message_count, 0u);
  EXPECT_TRUE(read_all(*reader).empty());
  EXPECT_EQ(reader->header().library, library_name());
}

TEST(WriterReader, ProfileAndLibraryAreTheHeaders) {
  WriterOptions options;
  options.profile = "ros2";
  MemoryFile file(options);
  file.writer->close();
  auto reader = test::read_memory(file.bytes());
  EXPECT_EQ(reader->header().profile, "ros2");
  EXPECT_EQ(reader->header().library.rfind("dualpose ", 0), 0u);
}

// A file's size never exceeds what size_if_closed_after promised before each write.
TEST(WriterReader, SizeIfClosedAfterBoundsTheFinalSize) {
  std::mt19937_64 rng(19);
  for (Compression c : {Compression::None, Compression::Zstd}) {
    WriterOptions options;
    options.compression = c;
    options.chunk_size = 5000;
    MemoryFile file(options);
    test::declare_channels(*file.writer, 3);
    std::uint64_t bound = 0;
    for (int i = 0; i < 400; ++i) {
      const Bytes data = test::random_bytes(rng, 200);
      bound = file.writer->size_if_closed_after(data.size());
      file.writer->write({static_cast<std::uint16_t>(1 + i % 3), 0, static_cast<Timestamp>(i), 0}, data);
    }
    file.writer->close();
    EXPECT_LE(file.bytes().size(), bound) << compression_name(c);
  }
}

TEST(WriterReader, MisuseIsRefused) {
  MemoryFile file;
  test::declare_channels(*file.writer, 1);
  EXPECT_THROW(file.writer->add_schema({0, "x", "omgidl", ""}), std::invalid_argument);
  EXPECT_THROW(file.writer->add_schema({1, "again", "omgidl", ""}), std::invalid_argument);
  EXPECT_THROW(file.writer->add_channel({2, 9, "t", "cdr", {}}), std::invalid_argument);
  EXPECT_THROW(file.writer->write({5, 0, 0, 0}, {}), std::invalid_argument);
  file.writer->close();
  EXPECT_THROW(file.writer->write({1, 0, 0, 0}, {}), std::logic_error);
}

}  // namespace
}  // namespace dualpose::mcap
