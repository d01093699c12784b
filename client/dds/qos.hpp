#pragma once
// QoS objects and the QoS of each dualpose topic (docs/protocol.md §QoS). Created, set and handed to
// dds_create_* at once, like Cyclone's examples; the owner deletes them.
#include <dds/dds.h>

#include <dualpose/enum_names.hpp>

#include <array>
#include <cstdint>
#include <string_view>

namespace dualpose::dds {
enum class Durability : std::uint8_t { Volatile, TransientLocal };
/// What a twist writer keeps per body until every reader acknowledged it.
enum class History : std::uint8_t { KeepLast, KeepAll };
}  // namespace dualpose::dds

template <>
struct dualpose::EnumTable<dualpose::dds::Durability> {
  static constexpr std::array<EnumEntry<dds::Durability>, 2> entries{{
      {dds::Durability::Volatile, "volatile", "only samples written after matching"},
      {dds::Durability::TransientLocal, "transient-local", "a late reader also gets the writer's history"},
  }};
};

template <>
struct dualpose::EnumTable<dualpose::dds::History> {
  static constexpr std::array<EnumEntry<dds::History>, 2> entries{{
      {dds::History::KeepLast, "keep-last",
       "the last --depth samples of each body: a reader that lags loses the older ones"},
      {dds::History::KeepAll, "keep-all",
       "every sample until each reader acknowledged it: a write waits while a reader lags, or has died and its "
       "participant's lease has not ended"},
  }};
};

namespace dualpose::dds {

inline const char* to_string(Durability d) noexcept { return enum_name(d); }
inline const char* to_string(History h) noexcept { return enum_name(h); }

/// Owns a dds_qos_t; the setters chain.
class Qos {
 public:
  Qos();
  ~Qos();
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  Qos(Qos&& other) noexcept;
  Qos& operator=(Qos&&) = delete;
  const dds_qos_t* get() const noexcept { return qos_; }
  dds_qos_t* raw() noexcept { return qos_; }  ///< for the policies without a setter here

  /// Reliable; a write blocks at most `max_blocking` when the history would overflow (only a
  /// keep-all or resource-limited writer ever does).
  Qos& reliable(dds_duration_t max_blocking = DDS_MSECS(100));
  /// Keep the last `depth` samples per instance (depth >= 1).
  Qos& keep_last(std::int32_t depth);
  /// Keep every sample until each reliable reader acknowledged it (a write blocks while the
  /// writer's history is full, at most the reliability's max blocking time).
  Qos& keep_all();
  Qos& durability(Durability d);
  /// Whether deleting a writer disposes its instances (DDS's default: yes; ROS 2's writers: no).
  Qos& autodispose(bool on);
  /// Liveliness asserted by the writer itself (dds_assert_liveliness() or a write) at least every
  /// `lease_s`; a reader sees the writer's liveliness lost within the lease after it stops.
  Qos& liveliness_manual_by_topic(double lease_s);
  /// Liveliness asserted by Cyclone itself while the process runs; on a participant (a Cyclone
  /// extension) this is the participant's lease, the SPDP lease duration its peers hold it to.
  Qos& liveliness_automatic(double lease_s);
  /// Discovery's user data of the entity: bytes any matched peer reads (shards name themselves with it).
  Qos& user_data(std::string_view bytes);
  /// Plain CDR (XCDR1) only: what ROS 2 writes and reads; writers then announce it in discovery.
  Qos& xcdr1();

 private:
  dds_qos_t* qos_;
};

/// Every `dualpose/pose/...` topic: reliable, keep-last 1, transient-local (a late reader gets
/// the latest pose of every body at once).
Qos pose_qos();
/// `dualpose/status`: as the poses.
Qos status_qos();
/// `dualpose/state`: as the poses, with the writer's liveliness (manual by topic) leased for
/// `lease_s` (the standby's signal that the active instance is gone).
Qos state_qos(double lease_s);
/// A participant whose peers drop it, and every reader and writer of it, `lease_s` after its
/// process dies (Cyclone's participant lease; the default is Discovery/LeaseDuration, 10 s): a
/// reliable writer matched with a killed process's readers stops waiting for their acknowledgements
/// then.
Qos participant_qos(double lease_s);
/// `dualpose/set_pose`: reliable, volatile, keep-last 16 (per body).
Qos set_pose_qos();
/// `dualpose/twist`: reliable, keep-last `depth` (per body) or keep-all, volatile or
/// transient-local (a late reader gets the last `depth` samples of each body, either way).
Qos twist_qos(std::int32_t depth, Durability durability, History history = History::KeepLast);

}  // namespace dualpose::dds
