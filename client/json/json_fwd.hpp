#pragma once
/// @file json/json_fwd.hpp
/// The JSON type of the client codecs and the error every decoder throws.

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace dualpose::json {

/// The JSON value type of every codec: insertion-ordered, so that output objects keep the field
/// order of docs/protocol.md §JSON forms (e.g. "real" before "dual").
using Json = nlohmann::ordered_json;

/// Thrown by every decoder for input that is not a valid value of its form. what() names the
/// offending field as a path (e.g. "position_quaternion.orientation[2]: not a finite number").
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace dualpose::json
