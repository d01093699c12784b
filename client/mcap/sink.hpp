#pragma once
/// @file mcap/sink.hpp
/// Where a Writer's bytes go: a file (written with write(2) as each chunk completes, so that
/// what was written survives the writer's process being killed) or memory (tests, fuzzing).
#include <cstdint>
#include <span>
#include <string>

#include "mcap/bytes.hpp"

namespace dualpose::mcap {

class Sink {
 public:
  virtual ~Sink() = default;
  /// Appends `bytes`; throws std::system_error (with the path) when it cannot.
  virtual void write(std::span<const std::uint8_t> bytes) = 0;
  /// Makes what was written durable where that means something (fsync); no-op by default.
  virtual void sync() {}
};

/// A new file (created, or truncated), closed by the destructor.
class FileSink final : public Sink {
 public:
  explicit FileSink(const std::string& path);
  ~FileSink() override;
  FileSink(const FileSink&) = delete;
  FileSink& operator=(const FileSink&) = delete;
  void write(std::span<const std::uint8_t> bytes) override;
  void sync() override;
  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
  int fd_;
};

/// Bytes in memory.
class MemorySink final : public Sink {
 public:
  void write(std::span<const std::uint8_t> bytes) override { data_.insert(data_.end(), bytes.begin(), bytes.end()); }
  const Bytes& data() const noexcept { return data_; }

 private:
  Bytes data_;
};

}  // namespace dualpose::mcap
