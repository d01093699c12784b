#pragma once
// `<prefix>twist` -> Pipeline, inside a data-available listener on Cyclone's receive thread
// (docs/design.md §Threads: the lowest-latency handoff; the whole path is well under a microsecond plus the
// writes).
#include "pipeline.hpp"

#include "dds/pubsub.hpp"

#include <spdlog/logger.h>

#include <atomic>
#include <cstdint>
#include <memory>

namespace dualpose::service {

class DdsTwistSource {
 public:
  /// Starts delivering at once; `pipeline` must outlive this object (or stop()). `log` gets a
  /// line each time a twist publisher is matched or goes away (README "Several hosts").
  DdsTwistSource(const dds::Participant& participant, const dds::TopicNames& names, const dds::Qos& qos,
                 Pipeline& pipeline, std::shared_ptr<spdlog::logger> log);
  /// Deletes the reader; Cyclone waits for a listener call in progress, so after stop() the
  /// pipeline receives nothing more.
  void stop() noexcept;

 private:
  static void on_data(dds_entity_t reader, void* arg);
  static void on_matched(dds_entity_t reader, dds_subscription_matched_status_t status, void* arg);

  Pipeline& pipeline_;
  std::shared_ptr<spdlog::logger> log_;
  // Publishers that went away while matched: left by themselves or, on a network, lost when
  // their participant's lease expired (a cut longer than the lease).
  std::atomic<std::uint32_t> publishers_gone_{0};
  dds::Entity topic_;
  dds::Entity reader_;
};

}  // namespace dualpose::service
