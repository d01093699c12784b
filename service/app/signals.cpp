#include "app/signals.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace dualpose::service {

Waker::Waker() : fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
  if (fd_ < 0) throw std::runtime_error(std::string("eventfd: ") + std::strerror(errno));
}

Waker::~Waker() { ::close(fd_); }

void Waker::wake() const noexcept {
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(fd_, &one, sizeof(one));
}

bool Waker::wait(int timeout_ms) const noexcept {
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0) return false;
  std::uint64_t count;
  return ::read(fd_, &count, sizeof(count)) == static_cast<ssize_t>(sizeof(count));
}

namespace {

volatile std::sig_atomic_t g_stop = 0;
const Waker* volatile g_waker = nullptr;

extern "C" void on_stop_signal(int) {
  g_stop = 1;
  if (const Waker* w = g_waker) w->wake();
}

}  // namespace

StopSignals::StopSignals(const Waker& waker) {
  if (g_waker != nullptr) throw std::logic_error("StopSignals: another instance is installed");
  g_stop = 0;
  g_waker = &waker;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  if (::sigaction(SIGINT, &sa, &previous_int_) != 0) {
    const int e = errno;
    g_waker = nullptr;
    throw std::runtime_error(std::string("sigaction(SIGINT): ") + std::strerror(e));
  }
  if (::sigaction(SIGTERM, &sa, &previous_term_) != 0) {
    const int e = errno;
    ::sigaction(SIGINT, &previous_int_, nullptr);
    g_waker = nullptr;
    throw std::runtime_error(std::string("sigaction(SIGTERM): ") + std::strerror(e));
  }
}

StopSignals::~StopSignals() {
  ::sigaction(SIGTERM, &previous_term_, nullptr);
  ::sigaction(SIGINT, &previous_int_, nullptr);
  g_waker = nullptr;  // only now: a signal that came before the restore still finds the Waker
}

bool StopSignals::stop_requested() const noexcept { return g_stop != 0; }

}  // namespace dualpose::service
