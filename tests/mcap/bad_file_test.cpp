// Bad MCAP files: every one is refused with a FormatError that names the offset of what is wrong,
// never a crash, never a wrong message. Cut at every byte, a byte flipped in each chunk, an
// unknown compression, a channel whose schema is missing, records longer than the file.
#include <gtest/gtest.h>

#include <random>

#include "mcap/bytes.hpp"
#include "mcap/crc32.hpp"
#include "mcap/recover.hpp"
#include "mcap/scan.hpp"
#include "mcap_support.hpp"

namespace dualpose::mcap {
namespace {

using test::MemoryFile;

/// Builds a file record by record, so that a test can get any field wrong on purpose.
class FileBuilder {
 public:
  FileBuilder() : bytes_(kMagic.begin(), kMagic.end()), w_(bytes_) {
    const std::size_t s = w_.begin_record(Opcode::Header);
    w_.string("");
    w_.string("test");
    w_.end_record(s);
  }
  std::uint64_t schema(std::uint16_t id) {
    const std::size_t s = w_.begin_record(Opcode::Schema);
    w_.u16(id);
    w_.string("test::Type");
    w_.string("omgidl");
    w_.string("module test { struct Type { long x; }; };");
    w_.end_record(s);
    return s;
  }
  std::uint64_t channel(std::uint16_t id, std::uint16_t schema_id) {
    const std::size_t s = w_.begin_record(Opcode::Channel);
    w_.u16(id);
    w_.u16(schema_id);
    w_.string("topic");
    w_.string("cdr");
    w_.string_map({});
    w_.end_record(s);
    return s;
  }
  /// A chunk of one message on channel 1 whose compression field says `compression` (stored
  /// uncompressed); returns its chunk index.
  ChunkIndex chunk(const std::string& compression) {
    Bytes records;
    RecordWriter r(records);
    const std::size_t m = r.begin_record(Opcode::Message);
    r.u16(1), r.u32(0), r.u64(10), r.u64(10), r.u32(0xDEADBEEF);
    r.end_record(m);
    ChunkIndex ci;
    ci.message_start_time = ci.message_end_time = 10;
    ci.chunk_start_offset = bytes_.size();
    const std::size_t s = w_.begin_record(Opcode::Chunk);
    w_.u64(10), w_.u64(10), w_.u64(records.size()), w_.u32(crc32(records));
    w_.string(compression);
    w_.bytes64(records);
    w_.end_record(s);
    ci.chunk_length = bytes_.size() - ci.chunk_start_offset;
    ci.compression = compression;
    ci.compressed_size = ci.uncompressed_size = records.size();
    return ci;
  }
  /// Data End, a summary of the given records (no CRCs), the footer and the magic.
  Bytes finish(const std::vector<ChunkIndex>& chunks, bool summary_channel, std::uint16_t summary_schema_id) {
    const std::size_t de = w_.begin_record(Opcode::DataEnd);
    w_.u32(0);
    w_.end_record(de);
    const std::uint64_t summary_start = bytes_.size();
    if (summary_channel) {
      schema(1);
      summary_channel_at = channel(1, summary_schema_id);
    }
    for (const ChunkIndex& c : chunks) {
      const std::size_t s = w_.begin_record(Opcode::ChunkIndex);
      w_.u64(c.message_start_time), w_.u64(c.message_end_time), w_.u64(c.chunk_start_offset), w_.u64(c.chunk_length);
      w_.u16_u64_map({});
      w_.u64(0);
      w_.string(c.compression);
      w_.u64(c.compressed_size), w_.u64(c.uncompressed_size);
      w_.end_record(s);
    }
    const std::size_t f = w_.begin_record(Opcode::Footer);
    w_.u64(summary_start), w_.u64(0), w_.u32(0);
    w_.end_record(f);
    w_.raw(std::span<const std::uint8_t>(kMagic));
    return bytes_;
  }
  Bytes& bytes() { return bytes_; }
  std::uint64_t summary_channel_at = 0;

 private:
  Bytes bytes_;
  RecordWriter w_;
};

/// Runs `f`, expects a FormatError; returns it (for its offset and text).
template <class F>
FormatError expect_format_error(F&& f, const std::string& what) {
  try {
    f();
  } catch (const FormatError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": threw something else: " << e.what();
    return FormatError(~0ull, "");
  }
  ADD_FAILURE() << what << ": no error";
  return FormatError(~0ull, "");
}

struct NullVisitor final : ScanVisitor {};

/// A file of 4 small chunks, uncompressed or zstd.
Bytes four_chunks(Compression c, std::vector<std::uint64_t>* messages_per_chunk = nullptr) {
  WriterOptions options;
  options.compression = c;
  options.chunk_size = 600;
  MemoryFile file(options);
  test::declare_channels(*file.writer, 2);
  std::mt19937_64 rng(1);
  for (int i = 0; i < 40; ++i) {
    const Bytes data = test::random_bytes(rng, 100);
    file.writer->write({static_cast<std::uint16_t>(1 + i % 2), 0, static_cast<Timestamp>(i), 0}, data);
  }
  file.writer->close();
  if (messages_per_chunk != nullptr) {
    auto reader = test::read_memory(file.bytes());
    for (const ChunkIndex& ci : reader->chunk_indexes()) {
      std::uint64_t n = 0;
      ReadOptions o;
      o.start = ci.message_start_time;
      o.end = ci.message_end_time + 1;
      n = test::read_all(*reader, o).size();
      messages_per_chunk->push_back(n);
    }
  }
  return file.bytes();
}

// A file cut at any byte: the indexed reader refuses it at open (no footer), a strict scan
// throws, a recovering scan returns every message of the chunks the cut left whole, and recovery
// writes exactly those to a complete file.
TEST(BadFiles, CutAtEveryByteIsRefusedAndRecoversEveryWholeChunk) {
  std::vector<std::uint64_t> per_chunk;
  const Bytes whole = four_chunks(Compression::None, &per_chunk);
  auto reader = test::read_memory(whole);
  const std::vector<ChunkIndex> chunks = reader->chunk_indexes();
  ASSERT_GE(chunks.size(), 4u);
  Cursor header_length(std::span<const std::uint8_t>(whole).subspan(kMagic.size() + 1, 8), 0, "test");
  const std::uint64_t header_end = kMagic.size() + kRecordPrefixBytes + header_length.u64();
  for (std::size_t cut = 0; cut < whole.size(); ++cut) {
    const Bytes part(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(cut));
    const FormatError open = expect_format_error([&] { test::read_memory(part); }, "open at " + std::to_string(cut));
    EXPECT_LE(open.offset(), cut);
    const MemorySource source(part);
    NullVisitor none;
    expect_format_error([&] { scan(source, none); }, "strict scan at " + std::to_string(cut));
    if (cut < kMagic.size()) continue;  // not even the magic: not an MCAP file
    struct Count final : ScanVisitor {
      std::uint64_t messages = 0;
      void message(const MessageView&) override { ++messages; }
    } count;
    ScanOptions recovering;
    recovering.recover = true;
    const ScanReport report = scan(source, count, recovering);
    std::uint64_t expected = 0;
    for (std::size_t i = 0; i < chunks.size(); ++i)
      if (chunks[i].chunk_start_offset + chunks[i].chunk_length <= cut) expected += per_chunk[i];
    ASSERT_EQ(count.messages, expected) << "cut at " << cut;
    EXPECT_FALSE(report.complete);
    EXPECT_FALSE(report.problem.empty());
    EXPECT_LE(report.stopped_at, cut);
    // And recovery writes them to a complete, indexed file (given a whole Header to start from).
    if (cut < header_end) {
      MemorySink nowhere;
      expect_format_error([&] { recover(source, nowhere, WriterOptions{}); }, "recover");
      continue;
    }
    MemorySink rescued;
    const RecoverReport r = recover(source, rescued, WriterOptions{});
    EXPECT_EQ(r.messages, expected);
    auto reader_of_rescued = test::read_memory(rescued.data());
    ASSERT_EQ(reader_of_rescued->statistics()->message_count, expected) << "cut at " << cut;
    ASSERT_EQ(test::read_all(*reader_of_rescued).size(), expected);
  }
}

// One flipped bit anywhere in a chunk past its framing: the chunk is refused with an error that
// names it (or its field that is wrong), or, where the flip leaves the compressed stream decoding
// to the very same records (an unused bit of a zstd or lz4 frame), every message reads back as
// written: never a wrong message. An uncompressed chunk's CRC catches every flip.
TEST(BadFiles, AFlippedBitInAChunkIsRefusedAtThatChunkOrHarmless) {
  for (Compression c : {Compression::None, Compression::Zstd, Compression::Lz4}) {
    const Bytes whole = four_chunks(c);
    auto reader = test::read_memory(whole);
    const std::vector<test::Sent> original = test::read_all(*reader);
    std::size_t flips = 0, refused = 0;
    for (const ChunkIndex& ci : reader->chunk_indexes()) {
      // From the CRC field on: the times before it are the index's business, not the data's.
      for (std::uint64_t at = ci.chunk_start_offset + kRecordPrefixBytes + 8 * 3;
           at < ci.chunk_start_offset + ci.chunk_length; ++at) {
        Bytes bad = whole;
        bad[at] ^= 0x20;
        auto r = test::read_memory(bad);
        ++flips;
        try {
          ASSERT_EQ(test::read_all(*r), original) << compression_name(c) << " flip at " << at;
        } catch (const FormatError& e) {
          ++refused;
          ASSERT_GE(e.offset(), ci.chunk_start_offset) << e.what();
          ASSERT_LT(e.offset(), ci.chunk_start_offset + ci.chunk_length) << e.what();
        }
      }
    }
    if (c == Compression::None) {
      EXPECT_EQ(refused, flips);
    }
    EXPECT_GT(refused, flips * 9 / 10) << compression_name(c);
  }
}

TEST(BadFiles, AFlippedByteInTheSummaryFailsItsCrcAtOpen) {
  const Bytes whole = four_chunks(Compression::Zstd);
  auto reader = test::read_memory(whole);
  const std::uint64_t start = reader->footer().summary_start;
  for (std::uint64_t at = start; at < whole.size() - kFooterAndMagicBytes; at += 7) {
    Bytes bad = whole;
    bad[at] ^= 0x01;
    const FormatError e = expect_format_error([&] { test::read_memory(bad); }, "flip at " + std::to_string(at));
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
    EXPECT_EQ(e.offset(), start);
  }
}

TEST(BadFiles, AFlippedByteInTheDataSectionFailsAStrictScan) {
  const Bytes whole = four_chunks(Compression::None);
  auto reader = test::read_memory(whole);
  Bytes bad = whole;
  const std::uint64_t at = reader->chunk_indexes()[0].chunk_start_offset - 3;  // in a Channel record
  bad[at] ^= 0x01;
  const MemorySource source(bad);
  NullVisitor none;
  expect_format_error([&] { scan(source, none); }, "strict scan");
}

TEST(BadFiles, AnUnknownCompressionIsNamedWithTheChunkOffset) {
  FileBuilder b;
  b.schema(1);
  b.channel(1, 1);
  const ChunkIndex ci = b.chunk("brotli");
  const Bytes file = b.finish({ci}, true, 1);
  auto reader = test::read_memory(file);
  const FormatError e = expect_format_error([&] { test::read_all(*reader); }, "indexed read");
  EXPECT_EQ(e.offset(), ci.chunk_start_offset);
  EXPECT_NE(std::string(e.what()).find("\"brotli\""), std::string::npos) << e.what();
  const MemorySource source(file);
  NullVisitor none;
  EXPECT_EQ(expect_format_error([&] { scan(source, none); }, "scan").offset(), ci.chunk_start_offset);
}

TEST(BadFiles, AKnownCompressionStillReads) {  // the builder itself is sound
  FileBuilder b;
  b.schema(1);
  b.channel(1, 1);
  const Bytes file = b.finish({b.chunk("")}, true, 1);
  auto reader = test::read_memory(file);
  ASSERT_EQ(test::read_all(*reader).size(), 1u);
}

TEST(BadFiles, AChannelWhoseSchemaIsMissingIsRefusedAtItsRecord) {
  FileBuilder b;
  b.schema(1);
  const std::uint64_t data_channel = b.channel(1, 7);  // schema 7 is never defined
  const Bytes file = b.finish({}, true, 7);
  const FormatError open = expect_format_error([&] { test::read_memory(file); }, "open");
  EXPECT_EQ(open.offset(), b.summary_channel_at);
  EXPECT_NE(std::string(open.what()).find("schema 7"), std::string::npos) << open.what();
  const MemorySource source(file);
  NullVisitor none;
  EXPECT_EQ(expect_format_error([&] { scan(source, none); }, "scan").offset(), data_channel);
}

TEST(BadFiles, AMessageOnAnUndefinedChannelIsRefused) {
  FileBuilder b;
  b.schema(1);
  const ChunkIndex ci = b.chunk("");  // its message is on channel 1, never defined
  const Bytes file = b.finish({ci}, false, 0);
  auto reader = test::read_memory(file);
  EXPECT_EQ(expect_format_error([&] { test::read_all(*reader); }, "read").offset(), ci.chunk_start_offset);
}

TEST(BadFiles, ARecordLongerThanTheFileIsRefusedAtItsOffset) {
  const Bytes whole = four_chunks(Compression::None);
  auto reader = test::read_memory(whole);
  const ChunkIndex ci = reader->chunk_indexes()[1];
  Bytes bad = whole;
  // The chunk's length field: 2^40, far past the end.
  for (int i = 0; i < 8; ++i) bad[ci.chunk_start_offset + 1 + static_cast<std::size_t>(i)] = i == 5 ? 1 : 0;
  const MemorySource source(bad);
  NullVisitor none;
  const FormatError e = expect_format_error([&] { scan(source, none); }, "scan");
  EXPECT_EQ(e.offset(), ci.chunk_start_offset);
  EXPECT_NE(std::string(e.what()).find("claims 1099511627776 bytes"), std::string::npos) << e.what();
  auto r = test::read_memory(bad);  // the summary is intact: the index finds the lie when it reads
  EXPECT_EQ(expect_format_error([&] { test::read_all(*r); }, "read").offset(), ci.chunk_start_offset);
}

TEST(BadFiles, AChunkIndexPointingOutsideTheFileIsRefusedAtOpen) {
  FileBuilder b;
  b.schema(1);
  b.channel(1, 1);
  ChunkIndex ci = b.chunk("");
  ci.chunk_length = 1u << 30;
  const Bytes file = b.finish({ci}, true, 1);
  const FormatError e = expect_format_error([&] { test::read_memory(file); }, "open");
  EXPECT_NE(std::string(e.what()).find("not inside the data section"), std::string::npos) << e.what();
}

TEST(BadFiles, AStringLongerThanItsRecordIsRefused) {
  FileBuilder b;
  const std::uint64_t at = b.schema(1);
  // The schema's name (after the record's prefix and its id) claims 0x130A bytes: its record holds far fewer.
  b.bytes()[at + kRecordPrefixBytes + 2 + 1] = 0x13;
  const Bytes file = b.finish({}, false, 0);
  const MemorySource source(file);
  NullVisitor none;
  const FormatError e = expect_format_error([&] { scan(source, none); }, "scan");
  EXPECT_NE(std::string(e.what()).find("name claims"), std::string::npos) << e.what();
}

TEST(BadFiles, NotAnMcapFileIsSaidSoAtOffsetZero) {
  for (const Bytes& b : {Bytes{}, Bytes{1, 2, 3}, Bytes(100, 0x42)}) {
    EXPECT_EQ(expect_format_error([&] { test::read_memory(b); }, "open").offset(), 0u);
    const MemorySource source(b);
    NullVisitor none;
    ScanOptions recover;
    recover.recover = true;
    EXPECT_EQ(expect_format_error([&] { scan(source, none, recover); }, "scan").offset(), 0u);
  }
}

TEST(BadFiles, ATruncatedFileSaysHowToRecoverIt) {
  const Bytes whole = four_chunks(Compression::Zstd);
  const Bytes part(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(whole.size() / 2));
  const FormatError e = expect_format_error([&] { test::read_memory(part); }, "open");
  EXPECT_NE(std::string(e.what()).find("--recover"), std::string::npos) << e.what();
}

}  // namespace
}  // namespace dualpose::mcap
