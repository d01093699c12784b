#pragma once
/// @file json/pose_schema.hpp
/// JSON Schemas (draft 2020-12) of the JSON forms of docs/protocol.md §JSON forms, beside their encoders in
/// json/pose_json.hpp: what a schema-driven consumer (Foxglove's `json` channels, a validator)
/// needs to know of each form. Tests validate the encoders' output against them.

#include "json/json_fwd.hpp"
#include "json/pose_json.hpp"

namespace dualpose::json {

/// The schema of the value pose_to_json(pose, form, order) writes.
Json form_schema(Form form);
/// The schema of {"primal":[3],"dual":[3]}.
Json dual_vector_schema();
/// {"sec":s,"nsec":ns}: a stamp in the form of Foxglove's and ROS's `time` (sec >= 0 for stamps
/// after the epoch, 0 <= nsec < 10^9), exact in a JavaScript number where stamp_ns is not.
Json time_schema();
/// time_schema()'s value of a stamp in nanoseconds (floor division: nsec is never negative).
Json time_to_json(std::int64_t stamp_ns);

}  // namespace dualpose::json
