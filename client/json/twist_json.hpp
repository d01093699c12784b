#pragma once
/// @file json/twist_json.hpp
/// The JSON form of a twist sample (docs/protocol.md §Twist samples), both directions:
///   {"body":"arm","stamp_ns":1000000,"seq":1,"frame":"space","twist":{"primal":[3],"dual":[3]}}
/// The decoder checks every field (body a string of at most wire::kMaxNameBytes without NUL, stamp_ns an int64, seq an
/// unsigned 64-bit integer, frame "space" or "body", finite numbers) and throws InputError naming
/// the field. Ordering rules (seq increasing, stamps) are the integrator's, not checked here.

#include <cstddef>
#include <string>
#include <string_view>

#include "dualpose/integrator.hpp"
#include "json/json_fwd.hpp"
#include "wire/limits.hpp"

namespace dualpose::json {

/// A twist sample with the body it belongs to.
struct BodyTwistSample {
  std::string body;
  TwistSample sample;
};

BodyTwistSample twist_sample_from_json(const Json& value);
/// Throws InputError("<where>: ...") unless `body` is a body name the wire can carry: at most
/// wire::kMaxNameBytes bytes, no NUL.
void check_body_name(std::string_view body, std::string_view where = "body");
Json twist_sample_to_json(std::string_view body, const TwistSample& sample);

/// "space" / "body" and back; frame_from_json throws InputError for anything else.
Frame frame_from_json(const Json& value, std::string_view where = "frame");
Json frame_to_json(Frame frame);

}  // namespace dualpose::json
