#pragma once
/// @file recording/cdr.hpp
/// Reading a recorded message's CDR (the DDS wire form: a 4-byte encapsulation header, then the
/// body): XCDR1 (CDR_LE / CDR_BE, what Cyclone DDS writes for dualpose's @final types and what
/// ROS 2 writes) and plain XCDR2 (PLAIN_CDR2_LE / _BE, where 8-byte values align to 4). Every
/// read is bounds-checked; a message that does not decode throws CdrError naming the byte.
/// Decoding fills the idlc structs of client/dds/topics.hpp, so that a recorded sample goes on
/// through the same conversions (client/dds/convert.hpp) as a live one.
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>

#include "dds/topics.hpp"

namespace dualpose::recording {

class CdrError : public std::runtime_error {
 public:
  CdrError(std::size_t offset, const std::string& what);
  /// The byte of the message (encapsulation header included) where decoding failed.
  std::size_t offset() const noexcept { return offset_; }

 private:
  std::size_t offset_;
};

class CdrReader {
 public:
  /// Checks the encapsulation header; throws CdrError for one this reader does not know.
  explicit CdrReader(std::span<const std::uint8_t> message);
  std::uint8_t u8();
  bool boolean();
  std::uint32_t u32();
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  std::uint64_t u64();
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  double f64();
  /// A string<N> into a char[N + 1] (NUL-terminated, the rest zeroed).
  template <std::size_t N>
  void bounded_string(char (&out)[N]) {
    bounded_string(out, N);
  }
  /// An unbounded string of at most `max` bytes.
  std::string string(std::size_t max = 1u << 20);

 private:
  void bounded_string(char* out, std::size_t capacity);
  const std::uint8_t* take(std::size_t n, std::size_t align);
  std::span<const std::uint8_t> body_;
  std::size_t pos_ = 0;  // from the start of the body, where alignment counts from
  bool little_ = true;
  std::size_t max_align_ = 8;
};

/// Each dualpose wire type from its recorded bytes.
template <class Msg>
Msg decode(std::span<const std::uint8_t> cdr);

/// The fields of a geometry_msgs/msg/TwistStamped that a twist sample needs.
struct RosTwistStamped {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  std::string frame_id;
  double linear[3] = {0, 0, 0};
  double angular[3] = {0, 0, 0};
};
RosTwistStamped decode_ros_twist_stamped(std::span<const std::uint8_t> cdr);

}  // namespace dualpose::recording
