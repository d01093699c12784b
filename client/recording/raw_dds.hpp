#pragma once
/// @file recording/raw_dds.hpp
/// DDS samples as bytes: what a recorder reads and a player writes, with Cyclone DDS's C API.
///
/// RawReader takes each sample as Cyclone holds it (dds_takecdr: a serdata), and hands its
/// serialized form, the 4-byte encapsulation header and the body exactly as they came off the
/// wire, to a callback by reference (ddsi_serdata_to_ser_ref: no copy), with the DDS source
/// timestamp.
///
/// RawWriter publishes recorded bytes as they are. Cyclone 0.10 has no call that gives the
/// application a topic's sertype, so the bytes travel in a serdata of a minimal "carrier" type
/// of our own; dds_writecdr sees that it is not the writer's type and converts it the way
/// Cyclone converts samples between domains (ddsi_serdata_ref_as_type: the writer's type reads
/// the bytes with its own from_ser, which checks them against the type): what goes on the wire is
/// the recorded header and body, and bytes that are not a valid sample are refused, not sent.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>

#include "dds/entity.hpp"
#include "dds/pubsub.hpp"
#include "recording/topics.hpp"

namespace dualpose::recording {

class RawReader {
 public:
  /// Called on Cyclone's thread for each valid sample; must not throw (exceptions are counted).
  using Callback = std::function<void(std::span<const std::uint8_t> cdr, std::int64_t source_timestamp_ns)>;
  /// Which writers' samples a reader takes: every writer it matches, or only the volatile ones
  /// (the second reader of a topic whose first, transient-local, reader takes the others).
  enum class Writers : std::uint8_t { All, VolatileOnly };
  RawReader(const dds::Participant& participant, const TopicSpec& spec, const dds::Qos& qos, Callback callback,
            Writers writers = Writers::All);
  std::int32_t matched_writers() const { return dds::detail::subscription_matched(reader_.get()); }
  std::uint64_t callback_errors() const noexcept { return state_->errors.load(std::memory_order_relaxed); }

 private:
  struct State {
    Callback callback;
    Writers writers = Writers::All;
    std::atomic<std::uint64_t> errors{0};
    std::map<dds_instance_handle_t, bool> transient_local;  // by writer, looked up once (receive thread only)
  };
  static void on_data(dds_entity_t reader, void* arg);
  std::unique_ptr<State> state_;
  dds::Entity topic_;
  dds::Entity reader_;
};

class RawWriter {
 public:
  RawWriter(const dds::Participant& participant, const TopicSpec& spec);
  /// Publishes `cdr` (encapsulation header and body). Throws std::runtime_error if Cyclone
  /// refuses it (bytes that are not a sample of the topic's type, a write that times out).
  void write(std::span<const std::uint8_t> cdr);
  std::int32_t matched() const noexcept { return state_->current.load(std::memory_order_relaxed); }
  bool wait_for_readers(std::int32_t n, std::chrono::nanoseconds timeout) const {
    return dds::detail::wait_until_count([this] { return matched(); }, n, timeout);
  }
  /// True once every matched reader acknowledged every sample written.
  bool wait_for_acks(std::chrono::nanoseconds timeout) const {
    return dds_wait_for_acks(writer_.get(), timeout.count()) == DDS_RETCODE_OK;
  }

 private:
  std::unique_ptr<dds::detail::MatchState> state_;
  dds::Entity topic_;
  dds::Entity writer_;
};

}  // namespace dualpose::recording
