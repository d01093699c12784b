#include "json/twist_json.hpp"

#include <cstdint>
#include <limits>

#include "json/primitives.hpp"

namespace dualpose::json {

Frame frame_from_json(const Json& value, std::string_view where) {
  const std::string name = read_string(value, where);
  if (name == to_string(Frame::Space)) return Frame::Space;
  if (name == to_string(Frame::Body)) return Frame::Body;
  fail(where, "expected \"space\" or \"body\", got " + value.dump());
}

Json frame_to_json(Frame frame) { return to_string(frame); }

void check_body_name(std::string_view body, std::string_view where) {
  if (body.size() > wire::kMaxNameBytes)
    fail(where, "longer than " + std::to_string(wire::kMaxNameBytes) + " bytes (" + std::to_string(body.size()) + ")");
  // On the wire a body is a C string: a NUL would cut it short there (another body).
  if (body.find('\0') != std::string_view::npos) fail(where, "contains a NUL character (\\u0000)");
}

BodyTwistSample twist_sample_from_json(const Json& value) {
  expect_keys(value, {"body", "stamp_ns", "seq", "frame", "twist"}, "");
  BodyTwistSample out;
  out.body = read_string(member(value, "body", ""), "body");
  check_body_name(out.body);
  out.sample.stamp_ns = read_integer(member(value, "stamp_ns", ""), std::numeric_limits<std::int64_t>::min(),
                                     std::numeric_limits<std::int64_t>::max(), "stamp_ns");
  out.sample.seq = read_unsigned(member(value, "seq", ""), "seq");
  out.sample.frame = frame_from_json(member(value, "frame", ""), "frame");
  out.sample.twist = read_dual_vector(member(value, "twist", ""), "twist");
  return out;
}

Json twist_sample_to_json(std::string_view body, const TwistSample& sample) {
  return Json{{"body", body},
              {"stamp_ns", sample.stamp_ns},
              {"seq", sample.seq},
              {"frame", frame_to_json(sample.frame)},
              {"twist", write_dual_vector(sample.twist)}};
}

}  // namespace dualpose::json
