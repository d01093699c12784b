// Fuzzes the checked LCM decoder (client/lcm/codec.hpp) with one datagram payload, as the bridge's
// DUALPOSE_TWIST subscription hands it over; every other message type decodes the same bytes too
// (their fingerprints keep them apart). Invariants: decode() never crashes, throws or reads past
// the bytes (ASan); a message it accepts validates, re-encodes to exactly the same bytes, and, for
// a twist, converts to a core sample with a bounded body, a valid frame and a finite twist.
#include <cstdint>
#include <cstring>
#include <span>
#include <string>

#include "fuzz_support.hpp"
#include "lcm/codec.hpp"
#include "lcm/convert.hpp"
#include "wire/limits.hpp"

using namespace dualpose;

namespace {

template <lcm::TopLevelMessage Msg>
void decode_as(std::span<const std::uint8_t> bytes) {
  Msg msg{};
  const lcm::WireError error = lcm::decode(bytes, msg);
  if (error != lcm::WireError::kNone) return;
  FUZZ_CHECK(lcm::validate(msg) == lcm::WireError::kNone, "accepted but invalid %s",
             std::string(lcm::default_channel<Msg>()).c_str());
  lcm::EncodeBuffer buffer{};
  lcm::WireError encode_error = lcm::WireError::kNone;
  const std::size_t n = lcm::encode(msg, buffer, &encode_error);
  FUZZ_CHECK(encode_error == lcm::WireError::kNone, "an accepted %s does not encode: %s",
             std::string(lcm::default_channel<Msg>()).c_str(), std::string(lcm::to_string(encode_error)).c_str());
  FUZZ_CHECK(n == bytes.size() && std::memcmp(buffer.data(), bytes.data(), n) == 0,
             "an accepted %s of %zu bytes re-encodes to %zu other bytes",
             std::string(lcm::default_channel<Msg>()).c_str(), bytes.size(), n);
  if constexpr (std::is_same_v<Msg, twist_t>) {
    const TwistSample sample = lcm::to_core(msg);
    FUZZ_CHECK(msg.body.size() <= wire::kMaxNameBytes, "body of %zu bytes", msg.body.size());
    FUZZ_CHECK(sample.frame == Frame::Space || sample.frame == Frame::Body, "frame %d", static_cast<int>(sample.frame));
    FUZZ_CHECK(sample.twist.allFinite(), "a non-finite twist was accepted");
    FUZZ_CHECK(sample.stamp_ns == msg.stamp_ns && static_cast<std::int64_t>(sample.seq) == msg.seq,
               "stamp or seq changed in the conversion");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  decode_as<twist_t>(bytes);
  decode_as<dual_quaternion_pose_t>(bytes);
  decode_as<dual_tensor_pose_t>(bytes);
  decode_as<position_quaternion_pose_t>(bytes);
  decode_as<rodrigues_pose_t>(bytes);
  decode_as<screw_pose_t>(bytes);
  decode_as<service_status_t>(bytes);
  return 0;
}
