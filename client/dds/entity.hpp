#pragma once
// RAII over Cyclone DDS C handles, in the style of cyclonedds-cxx: one owner per dds_entity_t
// (move-only, dds_delete in the destructor) and every C return code through one check().
#include <dds/dds.h>

#include <utility>

namespace dualpose::dds {

/// Returns `rc` when it is not an error (>= 0; entity handles are positive); otherwise throws
/// std::runtime_error("<what>: <dds_strretcode(rc)>"). The single choke point for C return codes;
/// used at setup only, never on a listener path.
dds_return_t check(dds_return_t rc, const char* what);

/// Owns one entity handle. Deleting an entity deletes its children, so an owner of a parent must
/// outlive the owners of its children (declare them after it); deleting an already deleted child
/// is harmless (the error is ignored in the destructor).
class Entity {
 public:
  Entity() = default;
  /// Takes ownership of the result of a dds_create_*; throws (via check) if it is an error.
  Entity(dds_entity_t handle, const char* what) : handle_(check(handle, what)) {}
  ~Entity() { reset(); }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      reset();
      handle_ = std::exchange(other.handle_, 0);
    }
    return *this;
  }
  dds_entity_t get() const noexcept { return handle_; }
  explicit operator bool() const noexcept { return handle_ > 0; }
  void reset() noexcept {
    if (handle_ > 0) (void)dds_delete(handle_);
    handle_ = 0;
  }

 private:
  dds_entity_t handle_ = 0;
};

/// A domain participant. DDS_DOMAIN_DEFAULT (the default) means "the domain of CYCLONEDDS_URI's
/// configuration, else 0", which is what docs/protocol.md §Service asks of `dualposed` with no arguments.
class Participant {
 public:
  /// `qos`: the participant's QoS (e.g. participant_qos(lease) of dds/qos.hpp), or null for the
  /// configuration's defaults.
  explicit Participant(dds_domainid_t domain = DDS_DOMAIN_DEFAULT, const dds_qos_t* qos = nullptr);
  dds_entity_t get() const noexcept { return entity_.get(); }

 private:
  Entity entity_;
};

/// Owns a dds_listener_t (dds_create_listener / dds_delete_listener).
class Listener {
 public:
  explicit Listener(void* arg);
  ~Listener();
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;
  dds_listener_t* get() const noexcept { return listener_; }

 private:
  dds_listener_t* listener_;
};

}  // namespace dualpose::dds
