#include "mcap/sink.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>

namespace dualpose::mcap {

FileSink::FileSink(const std::string& path)
    : path_(path), fd_(::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)) {
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "cannot create " + path);
}

FileSink::~FileSink() { ::close(fd_); }

void FileSink::write(std::span<const std::uint8_t> bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::system_error(errno, std::generic_category(), "cannot write " + path_);
    bytes = bytes.subspan(static_cast<std::size_t>(n));
  }
}

void FileSink::sync() {
  if (::fdatasync(fd_) != 0) throw std::system_error(errno, std::generic_category(), "cannot sync " + path_);
}

}  // namespace dualpose::mcap
