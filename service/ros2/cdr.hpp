#pragma once
// The bytes of one ROS 2 message exactly as dualposed puts it on the wire: the 4-byte
// encapsulation header CDR_LE (0x00 0x01, then the options, whose low two bits count the padding
// at the end) and the plain little-endian CDR body (XCDR1: primitives aligned to their size,
// 8-byte values to 8, relative to the end of the header), padded to a multiple of 4 as Cyclone's
// writer pads it. This is what ROS 2 tools call a "cdr" message (rosbag2, Foxglove's ros2msg
// channels); tests/ros2 checks it against the wire and against @foxglove/rosmsg2-serialization.
#include "ros2/types.hpp"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstddef>
#include <span>
#include <vector>

namespace dualpose::service::ros2 {

class CdrEncoder {
 public:
  CdrEncoder();
  ~CdrEncoder();
  CdrEncoder(const CdrEncoder&) = delete;
  CdrEncoder& operator=(const CdrEncoder&) = delete;

  /// The bytes of `sample`, a message of the type `descriptor` describes, valid until the next
  /// call. Allocates only for a message longer than every one before.
  std::span<const std::byte> encode(const dds_topic_descriptor_t& descriptor, const void* sample);
  template <class Msg>
  std::span<const std::byte> encode(const Msg& msg) {
    return encode(*dds::Wire<Msg>::descriptor(), &msg);
  }

 private:
  dds_ostreamLE_t stream_;
  std::vector<std::byte> bytes_;
};

}  // namespace dualpose::service::ros2
