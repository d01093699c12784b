#include "ros2/cdr.hpp"

#include <dds/ddsi/q_protocol.h>  // CDR_ENC_VERSION_1

#include <cstring>

namespace dualpose::service::ros2 {

CdrEncoder::CdrEncoder() { dds_ostreamLE_init(&stream_, 0, CDR_ENC_VERSION_1); }

CdrEncoder::~CdrEncoder() { dds_ostreamLE_fini(&stream_); }

std::span<const std::byte> CdrEncoder::encode(const dds_topic_descriptor_t& descriptor, const void* sample) {
  // The body is written from offset 0 of the stream, where CDR alignment counts from; the header
  // goes in front of it in the output.
  stream_.x.m_index = 0;
  dds_stream_writeLE(&stream_, static_cast<const char*>(sample), descriptor.m_ops);
  const std::size_t body = stream_.x.m_index;
  const std::size_t padding = (4 - body % 4) % 4;
  bytes_.resize(4 + body + padding);
  bytes_[0] = std::byte{0x00};  // CDR_LE: the encapsulation identifier, big-endian 0x0001
  bytes_[1] = std::byte{0x01};
  bytes_[2] = std::byte{0x00};  // options, big-endian: the padding count in the low two bits
  bytes_[3] = static_cast<std::byte>(padding);
  std::memcpy(bytes_.data() + 4, stream_.x.m_buffer, body);
  std::memset(bytes_.data() + 4 + body, 0, padding);
  return {bytes_.data(), bytes_.size()};
}

}  // namespace dualpose::service::ros2
