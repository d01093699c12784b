#include "recording/sample_cdr.hpp"

#include <dds/ddsi/q_protocol.h>  // CDR_ENC_VERSION_1

#include <cstring>
#include <memory>
#include <stdexcept>

namespace dualpose::recording {

SampleEncoder::SampleEncoder() { dds_ostreamLE_init(&stream_, 0, CDR_ENC_VERSION_1); }

SampleEncoder::~SampleEncoder() { dds_ostreamLE_fini(&stream_); }

void SampleEncoder::encode(const dds_topic_descriptor_t& descriptor, const void* sample, mcap::Bytes& out) {
  // Alignment counts from the body's first byte: the stream starts there, the header goes before.
  stream_.x.m_index = 0;
  dds_stream_writeLE(&stream_, static_cast<const char*>(sample), descriptor.m_ops);
  const std::size_t body = stream_.x.m_index;
  const std::size_t padding = (4 - body % 4) % 4;
  out.resize(4 + body + padding);
  out[0] = 0x00;  // CDR_LE, big-endian 0x0001
  out[1] = 0x01;
  out[2] = 0x00;  // options, big-endian: the padding count in the low two bits
  out[3] = static_cast<std::uint8_t>(padding);
  std::memcpy(out.data() + 4, stream_.x.m_buffer, body);
  std::memset(out.data() + 4 + body, 0, padding);
}

mcap::ChannelHooks encode_on_write(const dds_topic_descriptor_t& descriptor) {
  mcap::ChannelHooks hooks;
  // The writer thread's own encoder and sample buffer (the hook runs there only).
  auto encoder = std::make_shared<SampleEncoder>();
  auto sample = std::make_shared<mcap::Bytes>();
  hooks.transcode = [encoder, sample, &descriptor](std::span<const std::uint8_t> payload, mcap::Bytes& data) {
    if (payload.size() != descriptor.m_size) throw std::invalid_argument("a payload that is not one sample");
    // Copied to storage aligned for the struct (the queue's payloads are 8-byte aligned, but a
    // hook does not rely on where its payload lies).
    sample->assign(payload.begin(), payload.end());
    encoder->encode(descriptor, sample->data(), data);
  };
  return hooks;
}

}  // namespace dualpose::recording
