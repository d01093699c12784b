#pragma once
// Typed writer and reader over one topic, for the fixed-size wire types of dualpose.idl (bounded
// strings only, so a sample is a plain struct: no dds_sample_free, no allocation per take).
#include "dds/entity.hpp"
#include "dds/qos.hpp"
#include "dds/topics.hpp"

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace dualpose::dds {

namespace detail {
/// Publication-matched bookkeeping, heap-allocated so that the listener's pointer survives moves.
struct MatchState {
  std::atomic<std::int32_t> current{0};
  /// Called on Cyclone's thread with the new reader count and the change; must not throw or block.
  std::function<void(std::int32_t current, std::int32_t change)> on_change;
};
Entity create_topic(const Participant&, const dds_topic_descriptor_t*, const std::string& name);
/// A writer whose publication-matched listener keeps `state->current` up to date.
Entity create_writer(const Participant&, const Entity& topic, const Qos&, MatchState* state);
/// A reader; with `on_data` non-null, a data-available listener calls on_data(reader, arg).
Entity create_reader(const Participant&, const Entity& topic, const Qos&, dds_on_data_available_fn on_data, void* arg);
/// Polls `count()` every millisecond until it is >= n or `timeout` passes.
bool wait_until_count(const std::function<std::int32_t()>& count, std::int32_t n, std::chrono::nanoseconds timeout);
std::int32_t subscription_matched(dds_entity_t reader);
/// The read condition and waitset behind Reader::wait().
struct WaitSet {
  WaitSet(const Participant&, const Entity& reader);
  bool wait(std::chrono::nanoseconds timeout) const;  // true if data may be available
  Entity waitset, condition;
};
}  // namespace detail

/// How a writer lets go of an instance it no longer writes.
enum class Release : std::uint8_t {
  Dispose,     ///< the instance is gone: readers see NOT_ALIVE_DISPOSED, then it is unregistered
  Unregister,  ///< another writer carries it on: unregistered only
};
/// Makes `writer` let go of the instance whose key `key_sample` holds. An instance the writer never
/// wrote is left alone (a dispose would register it first). The first failing return code, or
/// DDS_RETCODE_OK. Never throws: for the receive path.
dds_return_t release_instance(dds_entity_t writer, const void* key_sample, Release how) noexcept;

/// Writes one wire type on one topic. The matched-reader count is kept by a listener, so
/// matched() is a relaxed atomic load, cheap enough for a hot path.
template <class Msg>
class Writer {
  static_assert(std::is_trivially_copyable_v<Msg>, "dualpose wire types are fixed-size");

 public:
  using Message = Msg;
  using MatchCallback = std::function<void(std::int32_t current, std::int32_t change)>;
  Writer(const Participant& participant, const std::string& topic, const Qos& qos, MatchCallback on_match = {})
      : state_(std::make_unique<detail::MatchState>()),
        topic_(detail::create_topic(participant, Wire<Msg>::descriptor(), topic)),
        writer_(
            (state_->on_change = std::move(on_match), detail::create_writer(participant, topic_, qos, state_.get()))) {}

  /// The raw return code, for callers that must not throw (the service's listener).
  dds_return_t write(const Msg& msg) noexcept { return dds_write(writer_.get(), &msg); }
  /// Throws on error (clients).
  void write_or_throw(const Msg& msg) { check(write(msg), "dds_write"); }
  std::int32_t matched() const noexcept { return state_->current.load(std::memory_order_relaxed); }
  bool wait_for_readers(std::int32_t n, std::chrono::nanoseconds timeout) const {
    return detail::wait_until_count([this] { return matched(); }, n, timeout);
  }
  dds_entity_t handle() const noexcept { return writer_.get(); }

 private:
  // Declaration order is destruction order reversed: the writer (and its listener) goes first.
  std::unique_ptr<detail::MatchState> state_;
  Entity topic_;
  Entity writer_;
};

/// Reads one wire type on one topic, either with a callback (called on Cyclone's receive thread
/// by a data-available listener; exceptions from it are swallowed and counted) or by polling
/// with take() / wait(). Samples without valid data (dispose, unregister) are skipped.
template <class Msg>
class Reader {
  static_assert(std::is_trivially_copyable_v<Msg>, "dualpose wire types are fixed-size");

 public:
  using Message = Msg;
  using Callback = std::function<void(const Msg&)>;
  Reader(const Participant& participant, const std::string& topic, const Qos& qos, Callback callback = {})
      : state_(std::make_unique<State>()),
        topic_(detail::create_topic(participant, Wire<Msg>::descriptor(), topic)),
        reader_((state_->callback = std::move(callback),
                 detail::create_reader(participant, topic_, qos, state_->callback ? &Reader::on_data : nullptr,
                                       state_.get()))),
        waitset_(participant, reader_) {}

  /// Takes every available sample (appended to `out`); returns how many.
  std::size_t take(std::vector<Msg>& out) {
    std::size_t total = 0;
    Batch batch;
    while (const std::size_t n = take_batch(reader_.get(), batch)) {
      for (std::size_t i = 0; i < n; ++i)
        if (batch.info[i].valid_data) out.push_back(batch.samples[i]), ++total;
      if (n < batch.samples.size()) break;
    }
    return total;
  }
  /// The next sample, waiting at most `timeout`; nullopt on timeout.
  std::optional<Msg> wait(std::chrono::nanoseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      Msg msg;
      void* ptr = &msg;
      dds_sample_info_t info;
      const dds_return_t n = dds_take(reader_.get(), &ptr, &info, 1, 1);
      check(n, "dds_take");
      if (n == 1 && info.valid_data) return msg;
      if (n == 1) continue;  // an invalid sample (instance state change): look again at once
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) return std::nullopt;
      waitset_.wait(left);
    }
  }
  std::int32_t matched_writers() const { return detail::subscription_matched(reader_.get()); }
  bool wait_for_writers(std::int32_t n, std::chrono::nanoseconds timeout) const {
    return detail::wait_until_count([this] { return matched_writers(); }, n, timeout);
  }
  /// Exceptions the callback threw (each swallowed, so that none crosses Cyclone's C stack).
  std::uint64_t callback_errors() const noexcept { return state_->errors.load(std::memory_order_relaxed); }
  dds_entity_t handle() const noexcept { return reader_.get(); }

 private:
  struct State {
    Callback callback;
    std::atomic<std::uint64_t> errors{0};
  };
  struct Batch {
    std::array<Msg, 16> samples;
    std::array<dds_sample_info_t, 16> info;
  };
  static std::size_t take_batch(dds_entity_t reader, Batch& b) {
    std::array<void*, 16> ptrs;
    for (std::size_t i = 0; i < ptrs.size(); ++i) ptrs[i] = &b.samples[i];
    const dds_return_t n =
        dds_take(reader, ptrs.data(), b.info.data(), ptrs.size(), static_cast<std::uint32_t>(ptrs.size()));
    return n > 0 ? static_cast<std::size_t>(n) : 0;
  }
  static void on_data(dds_entity_t reader, void* arg) {
    auto* state = static_cast<State*>(arg);
    Batch batch;
    while (const std::size_t n = take_batch(reader, batch)) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!batch.info[i].valid_data) continue;
        try {
          state->callback(batch.samples[i]);
        } catch (...) {
          state->errors.fetch_add(1, std::memory_order_relaxed);
        }
      }
      if (n < batch.samples.size()) break;
    }
  }

  std::unique_ptr<State> state_;
  Entity topic_;
  Entity reader_;
  detail::WaitSet waitset_;
};

}  // namespace dualpose::dds
