#include "service_counters.hpp"

#include <algorithm>
#include <cstring>
#include <iterator>

#include "dds/convert.hpp"
#include "dds/pose_subscriber.hpp"

namespace dualpose::it {

std::optional<std::uint64_t> counter(const Counters& c, const std::string& name) {
  const auto it = c.find(name);
  if (it == c.end()) return std::nullopt;
  return it->second;
}

CountersWatcher::CountersWatcher(const dds::Participant& participant, const std::string& prefix)
    : reader_(dds::make_counters_reader(
          participant, dds::TopicNames{prefix}, [this](const dualpose_msg_ServiceCounters& m) {
            Message message{m.stamp_ns, {}};
            const std::uint32_t n = std::min<std::uint32_t>(m.count, std::size(m.counters));
            for (std::uint32_t i = 0; i < n; ++i) {
              const dualpose_msg_Counter& c = m.counters[i];
              message.values[std::string(c.name, ::strnlen(c.name, sizeof c.name))] = c.value;
            }
            {
              std::lock_guard lock(mutex_);
              messages_[std::string(dds::key_view(m.instance))].push_back(std::move(message));
            }
            arrived_.notify_all();
          })) {}

Counters CountersWatcher::wait(const std::string& instance, const CountersDone& done, std::chrono::milliseconds timeout,
                               std::chrono::system_clock::time_point since) {
  const std::int64_t since_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(since.time_since_epoch()).count();
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::unique_lock lock(mutex_);
  std::size_t checked = 0;
  for (;;) {
    const std::vector<Message>& of = messages_[instance];
    for (; checked < of.size(); ++checked)
      if (of[checked].stamp_ns >= since_ns && done(of[checked].values)) return of[checked].values;
    if (arrived_.wait_until(lock, deadline) == std::cv_status::timeout && messages_[instance].size() == checked)
      return of.empty() ? Counters{} : of.back().values;
  }
}

Counters CountersWatcher::latest(const std::string& instance) {
  std::lock_guard lock(mutex_);
  const auto it = messages_.find(instance);
  return it == messages_.end() || it->second.empty() ? Counters{} : it->second.back().values;
}

Counters counters_of(std::uint32_t domain, const std::string& instance, const CountersDone& done,
                     std::chrono::milliseconds timeout) {
  const dds::Participant participant(static_cast<dds_domainid_t>(domain));
  CountersWatcher watcher(participant);
  return watcher.wait(instance, done, timeout);
}

}  // namespace dualpose::it
