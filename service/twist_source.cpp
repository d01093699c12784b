#include "twist_source.hpp"

#include "dds/convert.hpp"

#include <array>

namespace dualpose::service {

DdsTwistSource::DdsTwistSource(const dds::Participant& participant, const dds::TopicNames& names, const dds::Qos& qos,
                               Pipeline& pipeline)
    : pipeline_(pipeline),
      topic_(dds::detail::create_topic(participant, dds::Wire<dualpose_msg_Twist>::descriptor(), names.twist())),
      reader_(dds::detail::create_reader(participant, topic_, qos, &DdsTwistSource::on_data, this)) {}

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
      const dualpose_msg_Twist& msg = samples[i];
      const std::string_view body = dds::key_view(msg.body);
      TwistSample sample;
      if (dds::to_core(msg, sample))
        self.pipeline_.on_twist(body, sample, arrival);
      else
        self.pipeline_.on_undecodable(body, msg.seq, slot(Reject::BadFrame));
    }
    if (static_cast<std::size_t>(n) < kBatch) break;
  }
  self.pipeline_.end_of_writes(steady_ns());
}

}  // namespace dualpose::service
