#pragma once
// `<prefix>twist` -> Pipeline, inside a data-available listener on Cyclone's receive thread
// (docs/design.md §Threads: the lowest-latency handoff; the whole path is well under a microsecond plus the
// writes).
#include "pipeline.hpp"

#include "dds/pubsub.hpp"

namespace dualpose::service {

class DdsTwistSource {
 public:
  /// Starts delivering at once; `pipeline` must outlive this object (or stop()).
  DdsTwistSource(const dds::Participant& participant, const dds::TopicNames& names, const dds::Qos& qos,
                 Pipeline& pipeline);
  /// Deletes the reader; Cyclone waits for a listener call in progress, so after stop() the
  /// pipeline receives nothing more.
  void stop() noexcept { reader_.reset(); }

 private:
  static void on_data(dds_entity_t reader, void* arg);

  Pipeline& pipeline_;
  dds::Entity topic_;
  dds::Entity reader_;
};

}  // namespace dualpose::service
