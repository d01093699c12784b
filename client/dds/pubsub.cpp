#include "dds/pubsub.hpp"

#include <thread>

namespace dualpose::dds::detail {
namespace {

void on_publication_matched(dds_entity_t, const dds_publication_matched_status_t status, void* arg) {
  auto* state = static_cast<MatchState*>(arg);
  state->current.store(status.current_count, std::memory_order_relaxed);
  if (state->on_change) state->on_change(status.current_count, status.current_count_change);
}

}  // namespace

Entity create_topic(const Participant& participant, const dds_topic_descriptor_t* descriptor, const std::string& name) {
  return Entity(dds_create_topic(participant.get(), descriptor, name.c_str(), nullptr, nullptr),
                ("dds_create_topic " + name).c_str());
}

Entity create_writer(const Participant& participant, const Entity& topic, const Qos& qos, MatchState* state) {
  Listener listener(state);  // dds_create_writer copies it
  dds_lset_publication_matched(listener.get(), on_publication_matched);
  return Entity(dds_create_writer(participant.get(), topic.get(), qos.get(), listener.get()), "dds_create_writer");
}

Entity create_reader(const Participant& participant, const Entity& topic, const Qos& qos,
                     dds_on_data_available_fn on_data, void* arg) {
  if (on_data == nullptr)
    return Entity(dds_create_reader(participant.get(), topic.get(), qos.get(), nullptr), "dds_create_reader");
  Listener listener(arg);
  dds_lset_data_available(listener.get(), on_data);
  return Entity(dds_create_reader(participant.get(), topic.get(), qos.get(), listener.get()), "dds_create_reader");
}

bool wait_until_count(const std::function<std::int32_t()>& count, std::int32_t n, std::chrono::nanoseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (count() < n) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

std::int32_t subscription_matched(dds_entity_t reader) {
  dds_subscription_matched_status_t status;
  check(dds_get_subscription_matched_status(reader, &status), "dds_get_subscription_matched_status");
  return static_cast<std::int32_t>(status.current_count);
}

WaitSet::WaitSet(const Participant& participant, const Entity& reader)
    : waitset(dds_create_waitset(participant.get()), "dds_create_waitset"),
      condition(dds_create_readcondition(reader.get(), DDS_ANY_STATE), "dds_create_readcondition") {
  check(dds_waitset_attach(waitset.get(), condition.get(), 0), "dds_waitset_attach");
}

bool WaitSet::wait(std::chrono::nanoseconds timeout) const {
  const dds_return_t n = dds_waitset_wait(waitset.get(), nullptr, 0, static_cast<dds_duration_t>(timeout.count()));
  return check(n, "dds_waitset_wait") > 0;
}

}  // namespace dualpose::dds::detail

namespace dualpose::dds {

dds_return_t release_instance(dds_entity_t writer, const void* key_sample, Release how) noexcept {
  if (dds_lookup_instance(writer, key_sample) == DDS_HANDLE_NIL) return DDS_RETCODE_OK;
  // By key, not by instance handle: Cyclone 0.10 finds a handle by walking every instance of the
  // process (ddsi_tkmap_find_by_id), milliseconds each with 10^5 bodies; a key is a hash lookup.
  if (how == Release::Dispose)
    if (const dds_return_t rc = dds_dispose(writer, key_sample); rc < 0) return rc;
  return dds_unregister_instance(writer, key_sample);
}

}  // namespace dualpose::dds
