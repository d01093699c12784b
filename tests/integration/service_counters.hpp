#pragma once
/// @file integration/service_counters.hpp
/// What a test reads of a running dualposed instead of its log: every counter of the service by
/// name, from `<prefix>status/counters` (docs/protocol.md §Counters), as a user reads them.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "dds/pubsub.hpp"

namespace dualpose::it {

/// One ServiceCounters message: every counter, by name.
using Counters = std::map<std::string, std::uint64_t>;
/// What a wait waits for.
using CountersDone = std::function<bool(const Counters&)>;

/// The counter `name` of `c`, nullopt where the message has none (so that a counter the service
/// does not export fails a test rather than reading as 0).
std::optional<std::uint64_t> counter(const Counters& c, const std::string& name);

/// Every counters message of every instance on the domain, from construction on (a transient-local
/// reader: a running service's latest message comes at once).
class CountersWatcher {
 public:
  explicit CountersWatcher(const dds::Participant& participant, const std::string& prefix = "dualpose/");
  CountersWatcher(const CountersWatcher&) = delete;
  CountersWatcher& operator=(const CountersWatcher&) = delete;

  /// Waits at most `timeout` for a message of `instance` stamped at `since` or later (the
  /// service's wall clock; the epoch: any) for which `done` holds, received since construction:
  /// the first such message; else the newest of the instance (empty if none came).
  Counters wait(const std::string& instance, const CountersDone& done, std::chrono::milliseconds timeout,
                std::chrono::system_clock::time_point since = {});
  /// The newest message of `instance` received so far (empty if none).
  Counters latest(const std::string& instance);

 private:
  struct Message {
    std::int64_t stamp_ns = 0;
    Counters values;
  };
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::map<std::string, std::vector<Message>> messages_;  // by instance, in arrival order
  dds::Reader<dualpose_msg_ServiceCounters> reader_;
};

/// CountersWatcher::wait() on a participant and reader of its own on DDS domain `domain`: for a
/// service that runs now (its latest message comes at once).
Counters counters_of(std::uint32_t domain, const std::string& instance, const CountersDone& done,
                     std::chrono::milliseconds timeout);

}  // namespace dualpose::it
