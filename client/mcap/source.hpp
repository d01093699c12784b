#pragma once
/// @file mcap/source.hpp
/// Where a Reader's bytes come from: random access to a file (pread(2): a file that another
/// process truncates or is still writing gives short reads, reported as errors, never SIGBUS as a
/// mapping would) or to bytes in memory (tests, the fuzz harness).
#include <cstdint>
#include <span>
#include <string>

namespace dualpose::mcap {

class Source {
 public:
  virtual ~Source() = default;
  virtual std::uint64_t size() const noexcept = 0;
  /// Fills `out` with the bytes at `offset`; the caller keeps offset + out.size() <= size().
  /// Throws std::system_error when the read fails or comes back short.
  virtual void read(std::uint64_t offset, std::span<std::uint8_t> out) const = 0;
};

class FileSource final : public Source {
 public:
  /// Throws std::system_error when the file cannot be opened.
  explicit FileSource(const std::string& path);
  ~FileSource() override;
  FileSource(const FileSource&) = delete;
  FileSource& operator=(const FileSource&) = delete;
  std::uint64_t size() const noexcept override { return size_; }
  void read(std::uint64_t offset, std::span<std::uint8_t> out) const override;

 private:
  std::string path_;
  int fd_;
  std::uint64_t size_ = 0;
};

/// A view of bytes the caller keeps alive.
class MemorySource final : public Source {
 public:
  explicit MemorySource(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  std::uint64_t size() const noexcept override { return bytes_.size(); }
  void read(std::uint64_t offset, std::span<std::uint8_t> out) const override;

 private:
  std::span<const std::uint8_t> bytes_;
};

}  // namespace dualpose::mcap
