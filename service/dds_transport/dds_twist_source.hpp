#pragma once
// `<prefix>twist` -> Pipeline, inside a data-available listener on Cyclone's receive thread
// (docs/design.md §Threads: the lowest-latency handoff; the whole path is well under a microsecond plus the
// writes); and `<prefix>set_pose` -> Pipeline the same way.
#include "pipeline/pipeline.hpp"

#include "dds/pubsub.hpp"

#include <spdlog/logger.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <unordered_map>

namespace dualpose::service {

/// Which writers a reader takes samples from. A transient-local reader matches only
/// transient-local writers (DDS's request-offer rule), so dds.twist_durability = transient-local
/// runs two sources: a transient-local one (Writers::All: every writer it matches) and a volatile
/// one for the volatile writers only (Writers::VolatileOnly: a transient-local writer's samples
/// come through the other reader), so that no sample is delivered twice.
enum class Writers : std::uint8_t { All, VolatileOnly };

/// A 64-bit identity of a writer's GUID (FNV-1a of its 16 bytes, never kUnknownSource): the same
/// in every process that sees the writer, so a checkpoint or a standby keeps meaning it.
SourceId writer_id(const dds_guid_t& guid) noexcept;

/// The writer of a received sample, from its sample info's publication_handle: looked up once per
/// writer (dds_get_matched_publication_data allocates) and kept in a small cache, so the receive
/// path allocates nothing for a writer seen recently. kUnknownSource if the writer is gone already.
class WriterIds {
 public:
  SourceId of(dds_entity_t reader, dds_instance_handle_t publication) noexcept;

 private:
  struct Entry {
    dds_instance_handle_t handle = 0;
    SourceId id = kUnknownSource;
  };
  static constexpr std::size_t kCached = 16;
  std::array<Entry, kCached> cache_{};
  std::size_t next_ = 0;  // the entry a new writer replaces (round robin)
};

class DdsTwistSource {
 public:
  /// Starts delivering at once; `pipeline` must outlive this object (or stop()). `log` gets a
  /// line each time a twist publisher is matched or goes away (docs/deployment.md §When the network
  /// fails).
  DdsTwistSource(const dds::Participant& participant, const dds::TopicNames& names, const dds::Qos& qos,
                 Pipeline& pipeline, std::shared_ptr<spdlog::logger> log, Writers writers = Writers::All);
  /// Deletes the reader; Cyclone waits for a listener call in progress, so after stop() the
  /// pipeline receives nothing more.
  void stop() noexcept;

 private:
  static void on_data(dds_entity_t reader, void* arg);
  static void on_matched(dds_entity_t reader, dds_subscription_matched_status_t status, void* arg);
  /// Writers::VolatileOnly: whether the writer of a sample offers transient-local (looked up once
  /// per writer, in discovery data).
  bool transient_local_writer(dds_entity_t reader, dds_instance_handle_t writer);

  Pipeline& pipeline_;
  std::shared_ptr<spdlog::logger> log_;
  // Publishers that went away while matched: left by themselves or, on a network, lost when
  // their participant's lease expired (a cut longer than the lease).
  std::atomic<std::uint32_t> publishers_gone_{0};
  Writers accepted_writers_;
  std::mutex durability_mutex_;
  std::unordered_map<dds_instance_handle_t, bool> writer_is_transient_local_;
  WriterIds writers_;  // the listener's only (Cyclone serialises one reader's listener calls)
  dds::Entity topic_;
  dds::Entity reader_;
};

/// `<prefix>set_pose` (docs/protocol.md §Set pose): each sample is Pipeline::on_set_pose, on
/// Cyclone's receive thread as the twists (the pipeline's lock orders them).
class DdsSetPoseSource {
 public:
  DdsSetPoseSource(const dds::Participant& participant, const dds::TopicNames& names, Pipeline& pipeline);
  /// Deletes the reader (Cyclone waits for a listener call in progress).
  void stop() noexcept { reader_.reset(); }

 private:
  std::optional<dds::Reader<dualpose_msg_DualQuaternionPose>> reader_;
};

}  // namespace dualpose::service
