#include "state/checkpoint.hpp"

#include <dualpose/state_codec.hpp>

#include "wire/limits.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>

namespace dualpose::service {
namespace {

constexpr unsigned char kMagic[4] = {'D', 'P', 'C', 'K'};
constexpr std::size_t kHeaderBytes = 4 + 2 + 2 + 8 + 4;
constexpr std::size_t kChecksumBytes = 8;

std::uint64_t fnv1a64(const unsigned char* data, std::size_t size) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < size; ++i) h = (h ^ data[i]) * 0x100000001b3ULL;
  return h;
}

[[noreturn]] void fail(std::string_view source, const std::string& problem) {
  throw CheckpointError(std::string(source) + ": not a usable checkpoint: " + problem);
}

/// An fd closed by its destructor; every call checked.
class File {
 public:
  File(const std::string& path, int flags, const char* what) : fd_(::open(path.c_str(), flags | O_CLOEXEC, 0644)) {
    if (fd_ < 0) throw std::system_error(errno, std::generic_category(), std::string(what) + " " + path);
  }
  ~File() {
    if (fd_ >= 0) ::close(fd_);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  void write_all(const unsigned char* data, std::size_t size, const std::string& path) const {
    while (size > 0) {
      const ssize_t n = ::write(fd_, data, size);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) throw std::system_error(errno, std::generic_category(), "write " + path);
      data += n, size -= static_cast<std::size_t>(n);
    }
  }
  void sync(const std::string& path) const {
    if (::fsync(fd_) != 0) throw std::system_error(errno, std::generic_category(), "fsync " + path);
  }
  void close(const std::string& path) {
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) throw std::system_error(errno, std::generic_category(), "close " + path);
  }

 private:
  int fd_;
};

std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

std::vector<unsigned char> encode_checkpoint(const std::vector<NamedState>& bodies, std::int64_t written_ns) {
  std::size_t size = kHeaderBytes + kChecksumBytes;
  for (const NamedState& b : bodies) {
    if (b.body.empty() || b.body.size() > wire::kMaxNameBytes)
      throw std::invalid_argument("checkpoint: body name of " + std::to_string(b.body.size()) + " bytes");
    size += 1 + b.body.size() + 4 + encoded_size(b.state);
  }
  std::vector<unsigned char> out(size);
  detail::StateWriter w(out.data());
  for (unsigned char c : kMagic) w.u8(c);
  w.u16(kCheckpointVersion);
  w.u16(0);
  w.i64(written_ns);
  w.u32(static_cast<std::uint32_t>(bodies.size()));
  for (const NamedState& b : bodies) {
    w.u8(static_cast<std::uint8_t>(b.body.size()));
    for (char c : b.body) w.u8(static_cast<std::uint8_t>(c));
    const std::size_t length = encoded_size(b.state);
    w.u32(static_cast<std::uint32_t>(length));
    unsigned char* record = w.position();
    if (encode(b.state, record, length) != length)
      throw std::invalid_argument("checkpoint: body \"" + b.body + "\": state too large for a record");
    w = detail::StateWriter(record + length);
  }
  const std::size_t body_bytes = static_cast<std::size_t>(w.position() - out.data());
  w.u64(fnv1a64(out.data(), body_bytes));
  return out;
}

std::vector<NamedState> decode_checkpoint(const unsigned char* data, std::size_t size, std::string_view source) {
  if (size < kHeaderBytes + kChecksumBytes)
    fail(source, "shorter than a checkpoint header (" + std::to_string(size) + " bytes)");
  if (std::memcmp(data, kMagic, sizeof kMagic) != 0) fail(source, "no \"DPCK\" magic");
  detail::StateReader trailer(data + size - kChecksumBytes, data + size);
  if (trailer.u64() != fnv1a64(data, size - kChecksumBytes)) fail(source, "checksum mismatch (truncated or damaged)");
  detail::StateReader r(data + 4, data + size - kChecksumBytes);
  if (const std::uint16_t version = r.u16(); version != kCheckpointVersion)
    fail(source,
         "format version " + std::to_string(version) + ", this dualposed reads " + std::to_string(kCheckpointVersion));
  if (r.u16() != 0) fail(source, "reserved bytes not zero");
  (void)r.i64();  // when it was written: for people reading the file
  const std::uint32_t count = r.u32();
  std::vector<NamedState> bodies;
  bodies.reserve(std::min<std::size_t>(count, r.left() / kRecordBytes));
  const unsigned char* end = data + size - kChecksumBytes;
  for (std::uint32_t i = 0; i < count; ++i) {
    NamedState b;
    const std::uint8_t name_length = r.u8();
    if (name_length == 0 || name_length > wire::kMaxNameBytes || r.left() < name_length + 4u)
      fail(source, "body " + std::to_string(i) + ": bad name length");
    for (std::uint8_t k = 0; k < name_length; ++k) b.body.push_back(static_cast<char>(r.u8()));
    const std::uint32_t length = r.u32();
    if (!r.ok() || r.left() < length) fail(source, "body \"" + b.body + "\": record runs past the end");
    const unsigned char* record = end - r.left();
    const DecodeResult d = decode(record, length, b.state);
    if (d.status != DecodeStatus::Ok || d.consumed != length)
      fail(source, "body \"" + b.body + "\": " + to_string(d.status) + ": " + d.detail);
    r = detail::StateReader(record + length, end);
    bodies.push_back(std::move(b));
  }
  if (r.left() != 0) fail(source, std::to_string(r.left()) + " bytes after the last body");
  return bodies;
}

void write_file_atomically(const std::string& path, const std::vector<unsigned char>& bytes) {
  const std::string temporary = path + ".tmp";
  {
    File f(temporary, O_WRONLY | O_CREAT | O_TRUNC, "open");
    f.write_all(bytes.data(), bytes.size(), temporary);
    f.sync(temporary);
    f.close(temporary);
  }
  if (::rename(temporary.c_str(), path.c_str()) != 0)
    throw std::system_error(errno, std::generic_category(), "rename " + temporary + " to " + path);
  const std::string dir = directory_of(path);
  File d(dir, O_RDONLY | O_DIRECTORY, "open directory");
  d.sync(dir);
}

std::optional<std::vector<NamedState>> read_checkpoint(const std::string& path) {
  std::error_code missing;
  if (!std::filesystem::exists(path, missing) && !missing) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path + ": cannot be opened: " + std::strerror(errno));
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw CheckpointError(path + ": read error");
  return decode_checkpoint(bytes.data(), bytes.size(), path);
}

}  // namespace dualpose::service
