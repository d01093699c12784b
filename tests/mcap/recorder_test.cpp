// The recorder of client/mcap: a bounded queue filled by any number of threads, one writer thread,
// rotation by size with keep-last-N, the overflow policies, the chunk interval that bounds what a
// killed recorder loses, per-channel transcoding and derived messages, and write errors.
#include <gtest/gtest.h>

#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include "mcap/reader.hpp"
#include "mcap/recorder.hpp"
#include "mcap/scan.hpp"
#include "mcap_support.hpp"

namespace dualpose::mcap {
namespace {

using namespace std::chrono_literals;

Bytes payload(std::uint32_t i, std::size_t size = 40) {
  Bytes b(size);
  for (std::size_t k = 0; k < size; ++k) b[k] = static_cast<std::uint8_t>((i * 31 + k) % 7);
  return b;
}

/// Declares schema 1 and `n` channels.
std::vector<std::uint16_t> declare(Recorder& r, int n) {
  const std::uint16_t schema = r.add_schema({0, "test::Type", "omgidl", "module test { struct Type { long x; }; };"});
  std::vector<std::uint16_t> ids;
  for (int i = 0; i < n; ++i) ids.push_back(r.add_channel({0, schema, "topic/" + std::to_string(i), "cdr", {}}));
  return ids;
}

/// Per channel, the sequences of its messages in the order read (files in order).
std::map<std::uint16_t, std::vector<std::uint32_t>> sequences(const std::vector<std::string>& files) {
  std::map<std::uint16_t, std::vector<std::uint32_t>> out;
  for (const std::string& f : files) {
    Reader reader(f);
    reader.read_messages({}, [&](const MessageView& m) {
      out[m.header.channel_id].push_back(m.header.sequence);
      return true;
    });
  }
  return out;
}

/// A gate the writer thread waits at (through a derive hook) until the test opens it.
struct Gate {
  std::mutex m;
  std::condition_variable cv;
  bool open = false;
  bool reached = false;
  void wait() {
    std::unique_lock lock(m);
    reached = true;
    cv.notify_all();
    cv.wait(lock, [&] { return open; });
  }
  void wait_reached() {
    std::unique_lock lock(m);
    cv.wait(lock, [&] { return reached; });
  }
  void release() {
    const std::lock_guard lock(m);
    open = true;
    cv.notify_all();
  }
};

TEST(Recorder, MessagesFromManyThreadsArriveInEachThreadsOrder) {
  test::ScratchDir dir;
  RecorderOptions o;
  o.path = dir.path("run.mcap");
  o.queue_bytes = 1 << 16;  // small: the producers wait for the writer now and then
  Recorder r(o);
  const std::vector<std::uint16_t> channels = declare(r, 4);
  constexpr std::uint32_t kPerThread = 5000;
  std::vector<std::thread> threads;
  for (std::uint16_t c : channels)
    threads.emplace_back([&r, c] {
      for (std::uint32_t i = 0; i < kPerThread; ++i) ASSERT_TRUE(r.push(c, i, 1000 + i, 999 + i, payload(i)));
    });
  for (auto& t : threads) t.join();
  r.close();
  EXPECT_EQ(r.stats().messages, 4 * kPerThread);
  EXPECT_EQ(r.stats().dropped, 0u);
  const auto seqs = sequences({o.path});
  ASSERT_EQ(seqs.size(), 4u);
  for (const auto& [channel, s] : seqs) {
    ASSERT_EQ(s.size(), kPerThread);
    for (std::uint32_t i = 0; i < kPerThread; ++i) ASSERT_EQ(s[i], i) << "channel " << channel;
  }
  EXPECT_EQ(r.stats().bytes, std::filesystem::file_size(o.path));
}

TEST(Recorder, RotationKeepsEachFileUnderMaxBytesCompleteAndLosesNothing) {
  for (Compression c : {Compression::None, Compression::Zstd}) {
    test::ScratchDir dir;
    RecorderOptions o;
    o.path = dir.path("run.mcap");
    o.max_bytes = 64 * 1024;
    o.writer.chunk_size = 8 * 1024;
    o.writer.compression = c;
    Recorder r(o);
    const std::vector<std::uint16_t> channels = declare(r, 3);
    constexpr std::uint32_t kCount = 30000;
    for (std::uint32_t i = 0; i < kCount; ++i) r.push(channels[i % 3], i, i, i, payload(i, 30 + i % 50));
    r.close();
    const std::vector<std::string> files = r.files();
    ASSERT_GT(files.size(), 3u) << compression_name(c);
    EXPECT_EQ(files.front(), dir.path("run_0001.mcap"));
    std::uint64_t total = 0;
    for (const std::string& f : files) {
      EXPECT_LE(std::filesystem::file_size(f), o.max_bytes) << f;
      Reader reader(f);
      EXPECT_EQ(reader.channels().size(), 3u) << f;  // every file declares every channel
      total += reader.statistics()->message_count;
    }
    EXPECT_EQ(total, kCount);
    for (const auto& [channel, s] : sequences(files))
      for (std::size_t k = 1; k < s.size(); ++k) ASSERT_EQ(s[k], s[k - 1] + 3) << "channel " << channel;
  }
}

TEST(Recorder, KeepFilesKeepsTheNewestOnly) {
  test::ScratchDir dir;
  RecorderOptions o;
  o.path = dir.path("flight.mcap");
  o.max_bytes = 16 * 1024;
  o.keep_files = 3;
  o.writer.chunk_size = 4096;
  o.writer.compression = Compression::None;
  Recorder r(o);
  const std::uint16_t channel = declare(r, 1)[0];
  constexpr std::uint32_t kCount = 20000;
  for (std::uint32_t i = 0; i < kCount; ++i) r.push(channel, i, i, i, payload(i));
  r.close();
  const std::vector<std::string> files = r.files();
  ASSERT_EQ(files.size(), 3u);
  EXPECT_GT(r.stats().files, 3u);
  std::size_t on_disk = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path(""))) on_disk += e.is_regular_file();
  EXPECT_EQ(on_disk, 3u);
  const auto seqs = sequences(files);
  EXPECT_EQ(seqs.at(channel).back(), kCount - 1);  // the newest messages are the ones kept
}

/// A channel whose first message (sequence 0) stops the writer thread at `gate`.
std::uint16_t gated_channel(Recorder& r, Gate& gate) {
  ChannelHooks hooks;
  hooks.derive = [&gate](const MessageHeader& h, std::span<const std::uint8_t>, DerivedOutput&) {
    if (h.sequence == 0) gate.wait();
  };
  return r.add_channel({0, r.add_schema({0, "s", "", ""}), "t", "cdr", {}}, std::move(hooks));
}

TEST(Recorder, DropOverflowRefusesAndCountsWhatDoesNotFit) {
  test::ScratchDir dir;
  RecorderOptions o;
  o.path = dir.path("run.mcap");
  o.queue_bytes = 4096;
  o.overflow = Overflow::Drop;
  Recorder r(o);
  Gate gate;
  const std::uint16_t channel = gated_channel(r, gate);
  ASSERT_TRUE(r.push(channel, 0, 0, 0, payload(0)));
  gate.wait_reached();  // the writer thread is stuck: the queue can only fill
  std::uint64_t accepted = 1, refused = 0;
  for (std::uint32_t i = 1; i < 1000; ++i) (r.push(channel, i, i, i, payload(i)) ? accepted : refused)++;
  EXPECT_GT(refused, 0u);
  EXPECT_EQ(r.stats().dropped, refused);
  gate.release();
  r.close();
  EXPECT_EQ(r.stats().messages, accepted);
  Reader reader(o.path);
  EXPECT_EQ(reader.statistics()->message_count, accepted);
}

TEST(Recorder, BlockOverflowWaitsAndLosesNothing) {
  test::ScratchDir dir;
  RecorderOptions o;
  o.path = dir.path("run.mcap");
  o.queue_bytes = 4096;
  Recorder r(o);
  Gate gate;
  const std::uint16_t channel = gated_channel(r, gate);
  std::atomic<std::uint32_t> pushed{0};
  std::thread producer([&] {
    for (std::uint32_t i = 0; i < 2000; ++i) r.push(channel, i, i, i, payload(i)), ++pushed;
  });
  gate.wait_reached();
  std::this_thread::sleep_for(50ms);
  EXPECT_LT(pushed.load(), 2000u);  // the producer waits for room
  gate.release();
  producer.join();
  r.close();
  EXPECT_EQ(r.stats().dropped, 0u);
  EXPECT_EQ(sequences({o.path}).at(channel).size(), 2000u);
}

// What a `kill -9` of the recording process leaves: every chunk the interval closed is in the
// file already, and a recovering scan reads it while the recorder is still running.
TEST(Recorder, TheChunkIntervalPutsQuietMessagesOnDiskSoon) {
  test::ScratchDir dir;
  RecorderOptions o;
  o.path = dir.path("run.mcap");
  o.chunk_interval = 50ms;
  Recorder r(o);
  const std::uint16_t channel = declare(r, 1)[0];
  for (std::uint32_t i = 0; i < 3; ++i) r.push(channel, i, i, i, payload(i));
  std::uint64_t seen = 0;
  for (int attempt = 0; attempt < 100 && seen < 3; ++attempt) {
    std::this_thread::sleep_for(20ms);
    struct Count final : ScanVisitor {
      std::uint64_t n = 0;
      void message(const MessageView&) override { ++n; }
    } count;
    ScanOptions recover;
    recover.recover = true;
    const FileSource source(o.path);
    scan(source, count, recover);
    seen = count.n;
  }
  EXPECT_EQ(seen, 3u);
  r.close();
}

TEST(Recorder, TranscodeShapesTheDataAndDeriveAddsMessages) {
  test::ScratchDir dir;
  RecorderOptions o;
  o.path = dir.path("run.mcap");
  Recorder r(o);
  const std::uint16_t schema = r.add_schema({0, "s", "", ""});
  const std::uint16_t derived = r.add_channel({0, 0, "derived", "json", {}});
  ChannelHooks hooks;
  hooks.transcode = [](std::span<const std::uint8_t> in, Bytes& out) { out.assign(in.rbegin(), in.rend()); };
  hooks.derive = [derived](const MessageHeader& h, std::span<const std::uint8_t> data, DerivedOutput& out) {
    const std::string text = "{\"first\":" + std::to_string(data[0]) + "}";
    out.write({derived, h.sequence, h.log_time, h.publish_time},
              std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  };
  const std::uint16_t source = r.add_channel({0, schema, "source", "cdr", {}}, std::move(hooks));
  r.push(source, 7, 100, 90, Bytes{1, 2, 3});
  r.close();
  Reader reader(o.path);
  std::vector<std::string> got;
  reader.read_messages({}, [&](const MessageView& m) {
    got.push_back(m.channel.topic + ":" + std::string(m.data.begin(), m.data.end()));
    return true;
  });
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], std::string("source:") + "\x03\x02\x01");
  EXPECT_EQ(got[1], "derived:{\"first\":3}");
}

TEST(Recorder, SchemasAreDeclaredOncePerContent) {
  test::ScratchDir dir;
  RecorderOptions o;
  o.path = dir.path("run.mcap");
  Recorder r(o);
  const std::uint16_t a = r.add_schema({0, "s", "omgidl", "x"});
  EXPECT_EQ(r.add_schema({0, "s", "omgidl", "x"}), a);
  EXPECT_NE(r.add_schema({0, "s", "omgidl", "y"}), a);
  EXPECT_THROW(r.add_channel({0, 99, "t", "cdr", {}}), std::invalid_argument);
}

TEST(Recorder, AFileThatCannotBeCreatedThrowsAtOnce) {
  RecorderOptions o;
  o.path = "/nonexistent-dir/run.mcap";
  EXPECT_THROW(Recorder{o}, std::system_error);
}

// A write error on the writer thread (here: the next file of a rotation cannot be created)
// stops the recording, refuses further pushes, and close() reports it.
TEST(Recorder, AWriteErrorIsReportedByClose) {
  test::ScratchDir dir;
  const std::string sub = dir.path("sub");
  std::filesystem::create_directory(sub);
  RecorderOptions o;
  o.path = sub + "/run.mcap";
  o.max_bytes = 8 * 1024;
  o.writer.chunk_size = 1024;
  o.writer.compression = Compression::None;
  Recorder r(o);
  const std::uint16_t channel = declare(r, 1)[0];
  std::filesystem::remove_all(sub);
  for (std::uint32_t i = 0; i < 2000; ++i) r.push(channel, i, i, i, payload(i));
  EXPECT_THROW(r.close(), std::runtime_error);
  EXPECT_FALSE(r.push(channel, 0, 0, 0, payload(0)));
}

TEST(Recorder, NumberedPathsKeepTheExtension) {
  EXPECT_EQ(Recorder::numbered_path("/tmp/run.mcap", 1), "/tmp/run_0001.mcap");
  EXPECT_EQ(Recorder::numbered_path("run.mcap", 12345), "run_12345.mcap");
  EXPECT_EQ(Recorder::numbered_path("run", 2), "run_0002");
}

}  // namespace
}  // namespace dualpose::mcap
