// Fuzzes the JSON twist codec (client/json/twist_json.hpp) with one input line, as `dualpose send`
// and `integrate` read it. Invariants: a line is either refused with InputError (or, before the
// codec, a JSON parse error) or decodes to a sample with a body the wire can carry (at most 63
// bytes, no NUL), a valid frame and a finite twist; and an accepted sample, encoded and decoded
// again, is the same sample bit for bit.
#include <cstdint>
#include <cstring>
#include <string>

#include "fuzz_support.hpp"
#include "json/twist_json.hpp"
#include "wire/limits.hpp"

using namespace dualpose;
using json::Json;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_twist(const DualVector& a, const DualVector& b) {
  for (int i = 0; i < 3; ++i)
    if (!same_bits(a.primal[i], b.primal[i]) || !same_bits(a.dual[i], b.dual[i])) return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Json value;
  try {
    value = Json::parse(data, data + size);
  } catch (const Json::exception&) {
    return 0;  // not JSON: the line loop reports it before the codec sees it
  }
  json::BodyTwistSample decoded;
  try {
    decoded = json::twist_sample_from_json(value);
  } catch (const json::InputError&) {
    return 0;  // refused, with a message: what bad input must get
  }
  FUZZ_CHECK(decoded.body.size() <= wire::kMaxNameBytes, "body of %zu bytes", decoded.body.size());
  // The wire's body is a C string (DDS string<63>, LCM's NUL-terminated string): a NUL inside
  // would cut it short there, and `integrate` and the service would see two different bodies.
  FUZZ_CHECK(decoded.body.find('\0') == std::string::npos, "a body with a NUL byte was accepted");
  FUZZ_CHECK(decoded.sample.frame == Frame::Space || decoded.sample.frame == Frame::Body, "frame %d",
             static_cast<int>(decoded.sample.frame));
  FUZZ_CHECK(decoded.sample.twist.allFinite(), "a non-finite twist was accepted");

  const std::string line = json::twist_sample_to_json(decoded.body, decoded.sample).dump();
  json::BodyTwistSample again;
  try {
    again = json::twist_sample_from_json(Json::parse(line));
  } catch (const std::exception& e) {
    FUZZ_CHECK(false, "the encoder's own line %s is refused: %s", line.c_str(), e.what());
  }
  FUZZ_CHECK(again.body == decoded.body, "body changed in %s", line.c_str());
  FUZZ_CHECK(again.sample.stamp_ns == decoded.sample.stamp_ns, "stamp_ns changed in %s", line.c_str());
  FUZZ_CHECK(again.sample.seq == decoded.sample.seq, "seq changed in %s", line.c_str());
  FUZZ_CHECK(again.sample.frame == decoded.sample.frame, "frame changed in %s", line.c_str());
  FUZZ_CHECK(same_twist(again.sample.twist, decoded.sample.twist), "twist changed in %s", line.c_str());
  return 0;
}
