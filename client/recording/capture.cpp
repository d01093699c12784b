#include "recording/capture.hpp"

#include <array>
#include <chrono>
#include <string_view>

#include "recording/frames.hpp"
#include "recording/sample_cdr.hpp"
#include "recording/schemas.hpp"

namespace dualpose::recording {
namespace {

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::span<const std::uint8_t> text_bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

}  // namespace

const TopicSpec* frames_source(const std::vector<TopicSpec>& topics) {
  for (wire::PoseKind k :
       {wire::PoseKind::PositionQuaternion, wire::PoseKind::DualQuaternion, wire::PoseKind::DualTensor})
    for (const TopicSpec& s : topics)
      if (s.kind == TopicKind::Pose && s.pose_kind == k) return &s;
  return nullptr;
}

std::uint16_t declare_frames_channel(mcap::Recorder& recorder) {
  const std::uint16_t schema =
      recorder.add_schema({0, std::string(kFramesSchemaName), "jsonschema", frame_transforms_schema()});
  return recorder.add_channel({0, schema, std::string(kFramesTopic), "json", {}});
}

std::uint16_t declare_channel(mcap::Recorder& recorder, const TopicSpec& spec, std::uint16_t frames_channel,
                              const std::string& world_frame, Payload payload) {
  const std::uint16_t schema = recorder.add_schema({0, spec.schema_name, spec.schema_encoding, spec.schema_data()});
  mcap::ChannelHooks hooks;
  if (payload == Payload::Sample) hooks = encode_on_write(*spec.descriptor);
  if (frames_channel != 0) {
    std::string (*frames)(std::string_view, std::span<const std::uint8_t>) = nullptr;
    switch (spec.pose_kind) {
      case wire::PoseKind::PositionQuaternion: frames = &frames_of<dualpose_msg_PositionQuaternionPose>; break;
      case wire::PoseKind::DualQuaternion: frames = &frames_of<dualpose_msg_DualQuaternionPose>; break;
      case wire::PoseKind::DualTensor: frames = &frames_of<dualpose_msg_DualTensorPose>; break;
      default: break;
    }
    if (frames != nullptr)
      hooks.derive = [frames, frames_channel, world_frame](
                         const mcap::MessageHeader& h, std::span<const std::uint8_t> data, mcap::DerivedOutput& out) {
        out.write({frames_channel, h.sequence, h.log_time, h.publish_time}, text_bytes(frames(world_frame, data)));
      };
  }
  return recorder.add_channel({0, schema, spec.channel_topic, "cdr", spec.channel_metadata()}, std::move(hooks));
}

Capture::Capture(const dds::Participant& participant, mcap::Recorder& recorder, CaptureOptions options)
    : participant_(participant), recorder_(recorder), options_(std::move(options)) {
  const TopicSpec* source = options_.frames ? frames_source(options_.topics) : nullptr;
  if (source != nullptr) frames_channel_ = declare_frames_channel(recorder_);
  {
    const std::lock_guard lock(mutex_);
    for (const TopicSpec& spec : options_.topics) add(spec, &spec == source ? frames_channel_ : 0);
  }
  if (options_.ros2_odometry)
    publications_ =
        dds::Entity(dds_create_reader(participant_.get(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
                    "dds_create_reader DCPSPublication");
  discover();
}

Capture::~Capture() {
  const std::lock_guard lock(mutex_);
  readers_.clear();  // no callback runs once its reader is deleted
}

void Capture::add(const TopicSpec& spec, std::uint16_t frames_channel) {
  if (!recorded_.insert(spec.dds_topic).second) return;
  const std::uint16_t channel = declare_channel(recorder_, spec, frames_channel, options_.world_frame);
  const RawReader::Callback push = [this, channel, spec](std::span<const std::uint8_t> cdr, std::int64_t source_ns) {
    std::uint32_t sequence = 0;
    try {
      sequence = spec.sequence_of(cdr);
    } catch (const std::exception&) {  // recorded as received all the same; play refuses it
    }
    const auto log_time = static_cast<mcap::Timestamp>(now_ns());
    recorder_.push(channel, sequence, log_time, source_ns > 0 ? static_cast<mcap::Timestamp>(source_ns) : log_time,
                   cdr);
    received_.fetch_add(1, std::memory_order_relaxed);
  };
  readers_.push_back(std::make_unique<RawReader>(participant_, spec, spec.reader_qos(), push));
  // A transient-local reader does not match volatile writers: a second reader takes theirs.
  if (spec.kind == TopicKind::Twist)
    readers_.push_back(std::make_unique<RawReader>(participant_, spec, spec.reader_qos(dds::Durability::Volatile), push,
                                                   RawReader::Writers::VolatileOnly));
}

void Capture::discover() {
  if (!publications_) return;
  constexpr std::size_t kBatch = 16;
  for (;;) {
    std::array<void*, kBatch> samples{};
    std::array<dds_sample_info_t, kBatch> infos{};
    const dds_return_t n = dds_take(publications_.get(), samples.data(), infos.data(), kBatch, kBatch);
    if (n <= 0) return;
    std::vector<std::string> found;
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[static_cast<std::size_t>(i)].valid_data) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[static_cast<std::size_t>(i)]);
      if (e->topic_name != nullptr && odom_body(options_.ros2_namespace, e->topic_name))
        found.emplace_back(e->topic_name);
    }
    dds_return_loan(publications_.get(), samples.data(), n);
    const std::lock_guard lock(mutex_);
    for (const std::string& topic : found) add(ros2_odom_topic(options_.ros2_namespace, topic), 0);
    if (static_cast<std::size_t>(n) < kBatch) return;
  }
}

std::size_t Capture::topics() const {
  const std::lock_guard lock(mutex_);
  return recorded_.size();
}

std::int32_t Capture::matched_writers() const {
  const std::lock_guard lock(mutex_);
  std::int32_t n = 0;
  for (const auto& r : readers_) n += r->matched_writers();
  return n;
}

}  // namespace dualpose::recording
