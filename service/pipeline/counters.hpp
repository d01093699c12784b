#pragma once
// Every counter of the service, by name, for the status a user reads: the counters topic
// (<prefix>status/counters), DUALPOSE_COUNTERS on LCM and the Foxglove status channel carry all of
// them (docs/protocol.md §Counters). Each part of the service adds its own at assembly, before the
// service runs; the status reporter reads them all once a period. The real-time paths only
// increment relaxed atomics: nothing here runs on them.
#include <atomic>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dualpose::service {

class Counters {
 public:
  using Read = std::function<std::uint64_t()>;
  /// The longest name a counter may have (the wire's limit, dualpose_msg_ServiceCounters).
  static constexpr std::size_t kMaxName = 47;

  /// `counter` must outlive this object. @throws std::logic_error for a name used already, empty or
  /// longer than kMaxName: a programming error of the assembly, found at start.
  void add(std::string name, const std::atomic<std::uint64_t>& counter) {
    add(std::move(name), [&counter] { return counter.load(std::memory_order_relaxed); });
  }
  /// A counter computed when read (a sum, or one kept by a library).
  void add(std::string name, Read read) {
    if (name.empty() || name.size() > kMaxName) throw std::logic_error("counter name \"" + name + "\": 1 to 47 bytes");
    for (const Entry& e : entries_)
      if (e.name == name) throw std::logic_error("counter \"" + name + "\" added twice");
    entries_.push_back(Entry{std::move(name), std::move(read)});
  }
  /// f(std::string_view name, std::uint64_t value) for every counter, in the order added.
  template <class F>
  void for_each(F&& f) const {
    for (const Entry& e : entries_) f(std::string_view(e.name), e.read());
  }
  std::size_t size() const noexcept { return entries_.size(); }

 private:
  struct Entry {
    std::string name;
    Read read;
  };
  std::vector<Entry> entries_;
};

}  // namespace dualpose::service
