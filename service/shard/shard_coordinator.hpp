#pragma once
// `dualposed --shard` (docs/scaling.md §Shards; docs/protocol.md §Shards): several instances on one
// domain split the bodies between them, with nothing but DDS between them.
//
// - Members: every shard writes `<prefix>state` (the state topic of the hot standby) with a writer
//   whose discovery user data is "dualpose-shard:<instance>" and whose liveliness (manual by
//   topic, dds.liveliness_lease_s) it asserts from a thread of its own. The live members are the
//   alive writers of that kind; a kill -9 is noticed within the lease, a clean stop at once.
// - Owners: rendezvous hashing of the body name over the members' names (shard_map.hpp).
// - State: each shard writes the state of the bodies it owns every service.checkpoint_period_s;
//   every shard's reader keeps the latest record of every body (keep-last 1, transient-local:
//   the reader cache is the mirror, nothing is copied). It receives every twist too, and keeps the
//   others' recent twists (shard_backlog.hpp). A body it comes to own continues from the record
//   plus the twists after it: exactly where its last owner was.
// - Joining: a new instance first listens for a warm-up (its backlog must reach back past the
//   newest record of every body), then creates its writer: the others see it and give up its bodies.
//   An instance whose name a live member has already waits for the name to be free (a restart
//   before the lease of its old self ran out, or a second instance started with the same name).
#include "config/config.hpp"
#include "pipeline/periodic.hpp"
#include "pipeline/pipeline.hpp"
#include "shard/shard_admission.hpp"
#include "state/state_topic.hpp"

#include "dds/pubsub.hpp"

#include <spdlog/logger.h>

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace dualpose::service {

/// The discovery user data of a shard's state writer.
std::string shard_user_data(std::string_view instance);
/// The instance name in such user data; empty if it is not a shard's.
std::string shard_of_user_data(std::string_view user_data);

class ShardCoordinator final : public Periodic {
 public:
  /// Creates the state reader and adds the shard's admission to `admission` (before the twist
  /// readers exist). `fallback`: states from the checkpoint file, used where no shard published a
  /// newer one. `wake` wakes the main loop (from a Cyclone thread: it must not block).
  ShardCoordinator(const ServiceConfig& config, const dds::Participant& participant, const dds::TopicNames& names,
                   Pipeline& pipeline, AdmissionChain& admission, std::shared_ptr<spdlog::logger> log,
                   std::function<void()> wake, std::vector<NamedState> fallback = {});
  ~ShardCoordinator() override;
  ShardCoordinator(const ShardCoordinator&) = delete;
  ShardCoordinator& operator=(const ShardCoordinator&) = delete;

  /// Main loop: joins after the warm-up (once no live member has this instance's name), rebalances
  /// when the members change, writes the owned bodies' states each period, drops old kept twists.
  void tick(Clock::time_point now) noexcept override;
  Clock::time_point next_tick() const noexcept override { return next_; }
  /// The last states, after the twist readers have stopped: the shard that inherits these bodies
  /// starts from them.
  void shutdown();
  bool joined() const noexcept { return publisher_.has_value(); }
  /// The live members' names, this one's among them once joined.
  std::vector<std::string> members();
  void add_counters(Counters& counters) const;

 private:
  static void on_liveliness(dds_entity_t reader, dds_liveliness_changed_status_t status, void* arg);
  static void on_record(dds_entity_t reader, void* arg);
  std::optional<TimelineSnapshot> mirrored(std::string_view body);
  std::vector<std::string> mirrored_bodies();
  void rebalance(const char* why);
  /// Joins once the warm-up is over and no live member has this instance's name.
  void join_when_free(Clock::time_point now);
  /// Writes the state of the owned bodies: `all`, or those changed since the last write.
  void publish_states(bool all);
  /// Body `body`'s newest state record in the reader's cache; false if none.
  bool read_record(std::string_view body, dualpose_msg_BodyStateRecord& record);
  /// The seq of body `body`'s newest state record in the reader's cache.
  std::optional<std::uint64_t> recorded_seq(std::string_view body);
  /// Drops the kept twists the others' records hold, and those past the backlog's window.
  void prune_backlog();

  const ServiceConfig& config_;
  const dds::Participant& participant_;
  const dds::TopicNames& names_;
  Pipeline& pipeline_;
  std::shared_ptr<spdlog::logger> log_;
  std::function<void()> wake_;
  ShardAdmission admission_;
  std::unordered_map<std::string, TimelineSnapshot> fallback_;
  std::mutex alive_mutex_;                                     // the listener's writes against members()
  std::map<dds_instance_handle_t, bool> alive_;                // state writers seen, by publication handle
  std::map<dds_instance_handle_t, std::string> member_names_;  // main loop's cache of their user data
  std::atomic<bool> changed_{false};
  std::mutex recorded_mutex_;                 // the listener's writes against mirrored_bodies()
  std::unordered_set<std::string> recorded_;  // every body with a record on the topic
  dds::Entity topic_;
  dds::Entity reader_;        // the mirror: read, never taken; its listener: liveliness
  dds::Entity names_reader_;  // the same records, taken: the names of the bodies with one
  std::optional<StatePublisher> publisher_;
  std::vector<std::string> current_;          // the member set the admission's map was built from
  std::atomic<std::uint64_t> name_taken_{0};  // joins put off: a live member had this instance's name
  bool name_taken_logged_ = false;
  Clock::time_point join_at_;
  Clock::duration period_;
  Clock::time_point next_state_ = Clock::now(), next_ = Clock::now(), next_prune_ = Clock::now();
};

}  // namespace dualpose::service
