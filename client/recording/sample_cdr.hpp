#pragma once
/// @file recording/sample_cdr.hpp
/// A sample in memory (the idlc struct of its type) turned into the bytes Cyclone DDS puts on the
/// wire for it: the 4-byte encapsulation header CDR_LE (0x00 0x01, then the options, whose low two
/// bits count the padding at the end), the XCDR1 little-endian body from the type's descriptor
/// (dds_stream_writeLE), padded to a multiple of 4 as Cyclone's writer pads it. This is how a
/// process that holds samples rather than their bytes records them (the service's flight
/// recorder: it pushes the fixed-size struct, one copy, and the recorder's thread encodes it).
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstdint>
#include <span>

#include "mcap/bytes.hpp"
#include "mcap/recorder.hpp"

namespace dualpose::recording {

class SampleEncoder {
 public:
  SampleEncoder();
  ~SampleEncoder();
  SampleEncoder(const SampleEncoder&) = delete;
  SampleEncoder& operator=(const SampleEncoder&) = delete;
  /// The wire bytes of `sample` (a value of the type `descriptor` describes) into `out`.
  void encode(const dds_topic_descriptor_t& descriptor, const void* sample, mcap::Bytes& out);

 private:
  dds_ostreamLE_t stream_;
};

/// A recorder channel hook that encodes each pushed payload, the bytes of one fixed-size struct
/// of `descriptor`'s type (a dualpose wire type: trivially copyable), into its wire bytes.
mcap::ChannelHooks encode_on_write(const dds_topic_descriptor_t& descriptor);

}  // namespace dualpose::recording
