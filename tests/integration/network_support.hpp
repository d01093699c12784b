#pragma once
/// @file integration/network_support.hpp
/// For the tests of hostile networks (tests/security, tests/hosts): a scoped change of how the
/// harness starts children (environment, launcher), every status message with its arrival time,
/// and small text helpers.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "dds/convert.hpp"
#include "dds/pose_subscriber.hpp"
#include "process/child_process.hpp"

namespace dualpose::it {

/// Sets (or replaces) one variable of a child's environment.
inline void set_env(process::ChildProcess::Options& o, const std::string& name, const std::string& value) {
  for (auto& [n, v] : o.env)
    if (n == name) {
      v = value;
      return;
    }
  o.env.emplace_back(name, value);
}

/// Saves the harness's child environment and launcher, and puts them back when it goes.
class ScopedLaunch {
 public:
  ScopedLaunch(process::ChildProcess::Options& env, std::vector<std::string>& launcher)
      : env_(env), launcher_(launcher), saved_env_(env), saved_launcher_(launcher) {}
  ~ScopedLaunch() {
    env_ = std::move(saved_env_);
    launcher_ = std::move(saved_launcher_);
  }
  ScopedLaunch(const ScopedLaunch&) = delete;
  ScopedLaunch& operator=(const ScopedLaunch&) = delete;

 private:
  process::ChildProcess::Options& env_;
  std::vector<std::string>& launcher_;
  process::ChildProcess::Options saved_env_;
  std::vector<std::string> saved_launcher_;
};

/// The non-empty lines of a text.
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}

/// How often `what` occurs in `text`.
inline std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

/// Every `<prefix>status` message of one service instance, with its arrival time, for tests
/// that check how the counters moved (or did not) over time.
class StatusWatch {
 public:
  using Clock = std::chrono::steady_clock;
  struct Entry {
    Clock::time_point at;
    dualpose_msg_ServiceStatus status;
  };

  StatusWatch(const dds::Participant& participant, std::string instance)
      : instance_(std::move(instance)),
        reader_(dds::make_status_reader(participant, {}, [this](const dualpose_msg_ServiceStatus& s) {
          if (dds::key_view(s.instance) != instance_) return;
          const std::lock_guard lock(mutex_);
          entries_.push_back({Clock::now(), s});
          changed_.notify_all();
        })) {}

  /// The first status (since the watch started) that satisfies `pred`, waiting at most `timeout`.
  std::optional<dualpose_msg_ServiceStatus> wait_for(const std::function<bool(const dualpose_msg_ServiceStatus&)>& pred,
                                                     std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    std::optional<dualpose_msg_ServiceStatus> found;
    changed_.wait_for(lock, timeout, [&] {
      for (const Entry& e : entries_)
        if (pred(e.status)) {
          found = e.status;
          return true;
        }
      return false;
    });
    return found;
  }
  /// Waits for `n` more statuses than have arrived so far; the last, or nothing after `timeout`.
  std::optional<dualpose_msg_ServiceStatus> next(std::size_t n, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    const std::size_t want = entries_.size() + n;
    if (!changed_.wait_for(lock, timeout, [&] { return entries_.size() >= want; })) return std::nullopt;
    return entries_.back().status;
  }
  std::vector<Entry> entries() {
    const std::lock_guard lock(mutex_);
    return entries_;
  }

 private:
  std::string instance_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Entry> entries_;
  dds::Reader<dualpose_msg_ServiceStatus> reader_;  // last: its listener goes before the rest
};

}  // namespace dualpose::it
