#pragma once
/// @file tests/mcap/mcap_support.hpp
/// Helpers of the MCAP library's tests: files written in memory, read back through a
/// MemorySource, a scratch directory, and random messages.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "mcap/reader.hpp"
#include "mcap/sink.hpp"
#include "mcap/writer.hpp"

namespace dualpose::mcap::test {

/// A message as a test remembers it.
struct Sent {
  MessageHeader header;
  Bytes data;
  bool operator==(const Sent& o) const {
    return header.channel_id == o.header.channel_id && header.sequence == o.header.sequence &&
           header.log_time == o.header.log_time && header.publish_time == o.header.publish_time && data == o.data;
  }
};

/// A Writer over memory; bytes() is the file so far (after close(): the whole file).
class MemoryFile {
 public:
  explicit MemoryFile(WriterOptions options = {}) {
    auto sink = std::make_unique<MemorySink>();
    sink_ = sink.get();
    writer = std::make_unique<Writer>(std::move(sink), std::move(options));
  }
  const Bytes& bytes() const { return sink_->data(); }
  std::unique_ptr<Writer> writer;

 private:
  MemorySink* sink_;
};

inline std::unique_ptr<Reader> read_memory(const Bytes& bytes) {
  return std::make_unique<Reader>(std::make_unique<MemorySource>(bytes));
}

/// Every message of the file in the reader's order.
inline std::vector<Sent> read_all(Reader& reader, const ReadOptions& options = {}) {
  std::vector<Sent> out;
  reader.read_messages(options, [&](const MessageView& m) {
    out.push_back({m.header, Bytes(m.data.begin(), m.data.end())});
    return true;
  });
  return out;
}

/// Declares schema 1 and channels 1..n on it ("topic/1", ...).
inline void declare_channels(Writer& w, int n) {
  w.add_schema({1, "test::Type", "omgidl", "module test { struct Type { long x; }; };"});
  for (int i = 1; i <= n; ++i)
    w.add_channel({static_cast<std::uint16_t>(i), 1, "topic/" + std::to_string(i), "cdr", {{"k", std::to_string(i)}}});
}

inline Bytes random_bytes(std::mt19937_64& rng, std::size_t max_size) {
  Bytes b(std::uniform_int_distribution<std::size_t>(0, max_size)(rng));
  // Compressible like real samples: a few distinct values.
  for (auto& x : b) x = static_cast<std::uint8_t>(rng() % 8);
  return b;
}

/// A fresh directory, removed with its contents by the destructor.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "dualpose-mcap-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::string path(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace dualpose::mcap::test
