#include "ros2/twist_stamped_source.hpp"

#include "ros2/convert.hpp"
#include "ros2/qos.hpp"
#include "ros2/types.hpp"

#include "dds/topics.hpp"
#include "wire/limits.hpp"

#include <array>
#include <cstring>
#include <string_view>

namespace dualpose::service::ros2 {

TwistStampedSource::TwistStampedSource(const dds::Participant& participant, const wire::ros2::TopicNames& names,
                                       std::int32_t depth, Pipeline& pipeline)
    : pipeline_(pipeline),
      topic_(dds::detail::create_topic(participant, dds::Wire<TwistStamped>::descriptor(), names.twist())),
      reader_(dds::detail::create_reader(participant, topic_, default_qos(depth), &TwistStampedSource::on_data, this)) {
}

void TwistStampedSource::on_data(dds_entity_t reader, void* arg) {
  auto& self = *static_cast<TwistStampedSource*>(arg);
  const std::int64_t arrival = steady_ns();
  constexpr std::size_t kBatch = 16;
  // Loaned samples: the frame_id strings are Cyclone's, returned with the loan.
  std::array<void*, kBatch> ptrs{};
  std::array<dds_sample_info_t, kBatch> infos;
  for (;;) {
    ptrs.fill(nullptr);
    const dds_return_t n = dds_take(reader, ptrs.data(), infos.data(), kBatch, kBatch);
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto& msg = *static_cast<const TwistStamped*>(ptrs[i]);
      const char* frame_id = msg.header.frame_id != nullptr ? msg.header.frame_id : "";
      const std::string_view body(frame_id, ::strnlen(frame_id, wire::kMaxNameBytes + 1));
      TwistSample sample;
      if (body.size() > wire::kMaxNameBytes)  // the log shows the name's first 63 bytes
        self.pipeline_.on_undecodable(body.substr(0, wire::kMaxNameBytes), 0, slot(Reject::BodyTooLong));
      else if (!to_core(msg, sample))
        self.pipeline_.on_undecodable(body, 0, slot(Reject::Malformed));
      else if (sample.stamp_ns < 0)
        self.pipeline_.on_undecodable(body, 0, slot(Reject::StampBeforeEpoch));
      else
        self.pipeline_.on_twist(body, TwistArrival{sample, kUnknownSource, arrival, /*seq_counts=*/false});
    }
    (void)dds_return_loan(reader, ptrs.data(), n);
    if (static_cast<std::size_t>(n) < kBatch) break;
  }
  self.pipeline_.end_of_writes(steady_ns());
}

}  // namespace dualpose::service::ros2
