#pragma once
// Client API: publish twist samples on `<prefix>twist` (docs/protocol.md §Twist samples, §DDS).
#include "dds/pubsub.hpp"

#include <dualpose/integrator.hpp>

#include <chrono>
#include <cstdint>
#include <string_view>

namespace dualpose::dds {

/// Per body: 1 s at 1 kHz, what a restarted dualposed can replay (docs/state-and-recovery.md
/// §Restart without loss).
inline constexpr std::int32_t kDefaultTwistDepth = 1000;

struct TwistPublisherOptions {
  TopicNames names{};
  std::int32_t depth = kDefaultTwistDepth;  // keep-last depth per body
  /// Transient-local: the last `depth` samples of each body stay with the writer, for a reader
  /// that (re)joins, e.g. a restarted dualposed.
  Durability durability = Durability::TransientLocal;
  /// KeepAll: no sample is replaced before every reader acknowledged it; a write waits while the
  /// unacknowledged ones fill the writer's history (try_publish()).
  History history = History::KeepLast;
};

class TwistPublisher {
 public:
  explicit TwistPublisher(const Participant& participant, const TwistPublisherOptions& options = {});
  /// Publishes one sample for `body`. Throws std::invalid_argument for a body longer than
  /// wire::kMaxNameBytes, std::runtime_error if the write fails.
  void publish(std::string_view body, const TwistSample& sample);
  /// As publish(), but false (nothing written) when the write timed out: a keep-all writer whose
  /// history stayed full of unacknowledged samples for the reliability's max blocking time (100 ms).
  /// The caller may try again.
  bool try_publish(std::string_view body, const TwistSample& sample);
  /// Done with `body`: unregisters its instance, so that this writer and every reader that has no
  /// other writer of it free it (a publisher whose body names churn). Throws as publish() does.
  void unregister(std::string_view body);
  std::int32_t matched_readers() const noexcept { return writer_.matched(); }
  /// True once at least `n` readers (e.g. a started dualposed) are matched.
  bool wait_for_readers(std::int32_t n, std::chrono::nanoseconds timeout) const {
    return writer_.wait_for_readers(n, timeout);
  }
  /// True once every matched reader acknowledged every sample written, false after `timeout`.
  bool wait_for_acks(std::chrono::nanoseconds timeout) const {
    return dds_wait_for_acks(writer_.handle(), timeout.count()) == DDS_RETCODE_OK;
  }

 private:
  Writer<dualpose_msg_Twist> writer_;
};

}  // namespace dualpose::dds
