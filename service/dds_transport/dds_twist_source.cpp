#include "dds_transport/dds_twist_source.hpp"

#include "dds/convert.hpp"

#include <array>

namespace dualpose::service {

SourceId writer_id(const dds_guid_t& guid) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a, 64 bits
  for (const std::uint8_t byte : guid.v) {
    h ^= byte;
    h *= 0x100000001b3ull;
  }
  return h == kUnknownSource ? 1 : h;
}

SourceId WriterIds::of(dds_entity_t reader, dds_instance_handle_t publication) noexcept {
  for (const Entry& e : cache_)
    if (e.handle == publication && e.id != kUnknownSource) return e.id;
  dds_builtintopic_endpoint_t* endpoint = dds_get_matched_publication_data(reader, publication);
  if (endpoint == nullptr) return kUnknownSource;
  const SourceId id = writer_id(endpoint->key);
  dds_builtintopic_free_endpoint(endpoint);
  cache_[next_] = Entry{publication, id};
  next_ = (next_ + 1) % kCached;
  return id;
}

namespace {
dds::Entity create_twist_reader(const dds::Participant& participant, const dds::Entity& topic, const dds::Qos& qos,
                                dds_on_data_available_fn on_data, dds_on_subscription_matched_fn on_matched,
                                void* arg) {
  const dds::Listener listener(arg);  // dds_create_reader copies it
  dds_lset_data_available(listener.get(), on_data);
  dds_lset_subscription_matched(listener.get(), on_matched);
  return dds::Entity(dds_create_reader(participant.get(), topic.get(), qos.get(), listener.get()), "dds_create_reader");
}
}  // namespace

DdsTwistSource::DdsTwistSource(const dds::Participant& participant, const dds::TopicNames& names, const dds::Qos& qos,
                               Pipeline& pipeline, std::shared_ptr<spdlog::logger> log, Writers writers)
    : pipeline_(pipeline),
      log_(std::move(log)),
      accepted_writers_(writers),
      topic_(dds::detail::create_topic(participant, dds::Wire<dualpose_msg_Twist>::descriptor(), names.twist())),
      reader_(
          create_twist_reader(participant, topic_, qos, &DdsTwistSource::on_data, &DdsTwistSource::on_matched, this)) {}

void DdsTwistSource::stop() noexcept {
  reader_.reset();
  if (const auto gone = publishers_gone_.load(std::memory_order_relaxed))
    log_->info("twist publishers gone while running: {}", gone);
}

bool DdsTwistSource::transient_local_writer(dds_entity_t reader, dds_instance_handle_t writer) {
  std::lock_guard lock(durability_mutex_);
  if (const auto it = writer_is_transient_local_.find(writer); it != writer_is_transient_local_.end())
    return it->second;
  bool transient_local = false;
  if (dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader, writer)) {
    dds_durability_kind_t kind = DDS_DURABILITY_VOLATILE;
    transient_local = dds_qget_durability(e->qos, &kind) && kind != DDS_DURABILITY_VOLATILE;
    dds_builtintopic_free_endpoint(e);
  }
  try {
    writer_is_transient_local_.emplace(writer, transient_local);  // once per writer
    log_->debug("twist writer {:x}: {}", writer, transient_local ? "transient-local" : "volatile");
  } catch (...) {
  }
  return transient_local;
}

void DdsTwistSource::on_matched(dds_entity_t reader, const dds_subscription_matched_status_t status, void* arg) {
  auto& self = *static_cast<DdsTwistSource*>(arg);
  // A transient-local writer matches both readers; only the transient-local one speaks of it (the
  // durability is looked up once, while the writer is matched, and remembered for its unmatching).
  if (self.accepted_writers_ == Writers::VolatileOnly &&
      self.transient_local_writer(reader, status.last_publication_handle))
    return;
  // The receive path never waits on logging: the async logger drops rather than blocks.
  if (status.current_count_change > 0) {
    self.log_->info("twist publisher matched ({} now)", status.current_count);
  } else if (status.current_count_change < 0) {
    const auto gone = self.publishers_gone_.fetch_add(1, std::memory_order_relaxed) + 1;
    self.log_->warn(
        "twist publisher gone ({} left, {} so far): it stopped, or was unreachable for longer than the participant "
        "lease; its bodies keep their poses",
        status.current_count, gone);
  }
}

void DdsTwistSource::on_data(dds_entity_t reader, void* arg) {
  auto& self = *static_cast<DdsTwistSource*>(arg);
  // Arrival = entry into the listener; every sample of a batch shares it, so queueing inside
  // the batch counts as latency, as it should.
  const std::int64_t arrival = steady_ns();
  constexpr std::size_t kBatch = 16;
  std::array<dualpose_msg_Twist, kBatch> samples;  // fixed-size type: plain buffers, no loan
  std::array<dds_sample_info_t, kBatch> infos;
  std::array<void*, kBatch> ptrs;
  for (std::size_t i = 0; i < kBatch; ++i) ptrs[i] = &samples[i];
  for (;;) {
    const dds_return_t n = dds_take(reader, ptrs.data(), infos.data(), kBatch, kBatch);
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;  // instance state change, not a sample
      if (self.accepted_writers_ == Writers::VolatileOnly &&
          self.transient_local_writer(reader, infos[i].publication_handle))
        continue;  // the transient-local reader has it
      const dualpose_msg_Twist& msg = samples[i];
      const std::string_view body = dds::key_view(msg.body);
      TwistSample sample;
      if (dds::to_core(msg, sample))
        self.pipeline_.on_twist(body, sample, arrival, self.writers_.of(reader, infos[i].publication_handle));
      else
        self.pipeline_.on_undecodable(body, msg.seq, slot(Reject::BadFrame));
    }
    if (static_cast<std::size_t>(n) < kBatch) break;
  }
  self.pipeline_.end_of_writes(steady_ns());
}

DdsSetPoseSource::DdsSetPoseSource(const dds::Participant& participant, const dds::TopicNames& names,
                                   Pipeline& pipeline) {
  reader_.emplace(participant, names.set_pose(), dds::set_pose_qos(),
                  [&pipeline](const dualpose_msg_DualQuaternionPose& m) {
                    pipeline.on_set_pose(dds::key_view(m.body), m.stamp_ns, dds::to_core(m.pose));
                    pipeline.end_of_writes(steady_ns());
                  });
}

}  // namespace dualpose::service
