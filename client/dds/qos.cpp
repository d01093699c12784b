#include "dds/qos.hpp"

#include <stdexcept>
#include <string>

namespace dualpose::dds {

Qos::Qos() : qos_(dds_create_qos()) {
  if (qos_ == nullptr) throw std::runtime_error("dds_create_qos: out of memory");
}
Qos::~Qos() {
  if (qos_ != nullptr) dds_delete_qos(qos_);
}
Qos::Qos(Qos&& other) noexcept : qos_(other.qos_) { other.qos_ = nullptr; }

Qos& Qos::reliable(dds_duration_t max_blocking) {
  dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, max_blocking);
  return *this;
}

Qos& Qos::keep_last(std::int32_t depth) {
  if (depth < 1) throw std::invalid_argument("keep-last depth must be >= 1, got " + std::to_string(depth));
  dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}

Qos& Qos::keep_all() {
  dds_qset_history(qos_, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  return *this;
}

Qos& Qos::durability(Durability d) {
  dds_qset_durability(qos_, d == Durability::Volatile ? DDS_DURABILITY_VOLATILE : DDS_DURABILITY_TRANSIENT_LOCAL);
  return *this;
}

Qos& Qos::autodispose(bool on) {
  dds_qset_writer_data_lifecycle(qos_, on);
  return *this;
}

Qos& Qos::user_data(std::string_view bytes) {
  dds_qset_userdata(qos_, bytes.data(), bytes.size());
  return *this;
}

namespace {
dds_duration_t lease_of(double lease_s) {
  if (!(lease_s > 0.0 && lease_s <= 3600.0))
    throw std::invalid_argument("liveliness lease must be in (0, 3600] s, got " + std::to_string(lease_s));
  return static_cast<dds_duration_t>(lease_s * 1e9);
}
}  // namespace

Qos& Qos::liveliness_manual_by_topic(double lease_s) {
  dds_qset_liveliness(qos_, DDS_LIVELINESS_MANUAL_BY_TOPIC, lease_of(lease_s));
  return *this;
}

Qos& Qos::liveliness_automatic(double lease_s) {
  dds_qset_liveliness(qos_, DDS_LIVELINESS_AUTOMATIC, lease_of(lease_s));
  return *this;
}

Qos& Qos::xcdr1() {
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos_, 1, &xcdr1);
  return *this;
}

Qos pose_qos() {
  Qos q;
  q.reliable().keep_last(1).durability(Durability::TransientLocal);
  return q;
}

Qos status_qos() { return pose_qos(); }

Qos state_qos(double lease_s) {
  Qos q = pose_qos();
  q.liveliness_manual_by_topic(lease_s);
  return q;
}

Qos participant_qos(double lease_s) {
  Qos q;
  q.liveliness_automatic(lease_s);
  return q;
}

Qos set_pose_qos() {
  Qos q;
  q.reliable().keep_last(16).durability(Durability::Volatile);
  return q;
}

Qos twist_qos(std::int32_t depth, Durability durability, History history) {
  Qos q;
  q.reliable().durability(durability);
  if (history == History::KeepAll)
    q.keep_all();
  else
    q.keep_last(depth);
  // What a transient-local writer keeps for a reader that joins later is the durability service's
  // history (default keep-last 1): the same depth, so that a restarted dualposed gets all of it.
  if (durability == Durability::TransientLocal)
    dds_qset_durability_service(q.raw(), 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED);
  return q;
}

}  // namespace dualpose::dds
