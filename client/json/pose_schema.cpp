#include "json/pose_schema.hpp"

namespace dualpose::json {
namespace {

Json numbers(int n) {
  return Json{{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", n}, {"maxItems", n}};
}

Json object_of(Json properties) {
  Json required = Json::array();
  for (const auto& item : properties.items()) required.push_back(item.key());
  return Json{{"type", "object"}, {"properties", std::move(properties)}, {"required", std::move(required)}};
}

Json or_null(Json schema) { return Json{{"anyOf", Json::array({std::move(schema), Json{{"type", "null"}}})}}; }

}  // namespace

Json dual_vector_schema() { return object_of(Json{{"primal", numbers(3)}, {"dual", numbers(3)}}); }

Json time_schema() {
  return object_of(
      Json{{"sec", {{"type", "integer"}}}, {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}});
}

Json time_to_json(std::int64_t stamp_ns) {
  constexpr std::int64_t kNs = 1000000000;
  std::int64_t sec = stamp_ns / kNs, nsec = stamp_ns % kNs;
  if (nsec < 0) nsec += kNs, --sec;
  return Json{{"sec", sec}, {"nsec", nsec}};
}

Json form_schema(Form form) {
  switch (form) {
    case Form::DualQuaternion: return object_of(Json{{"real", numbers(4)}, {"dual", numbers(4)}});
    case Form::DualTensor: return object_of(Json{{"primal", numbers(9)}, {"dual", numbers(9)}});
    case Form::Matrix: return numbers(16);
    case Form::PositionQuaternion: return object_of(Json{{"position", numbers(3)}, {"orientation", numbers(4)}});
    case Form::Rodrigues:
      return object_of(Json{{"order", {{"type", "integer"}, {"minimum", 1}, {"maximum", CayleyOrder::kMaxOrder}}},
                            {"branch", {{"type", "integer"}, {"minimum", 0}}},
                            {"vector", or_null(dual_vector_schema())},
                            {"singular", {{"type", "boolean"}}}});
    case Form::Screw:
      return object_of(Json{{"angle", {{"type", "number"}}},
                            {"displacement", {{"type", "number"}}},
                            {"axis", or_null(dual_vector_schema())},
                            {"point", or_null(numbers(3))},
                            {"pitch", {{"type", Json::array({"number", "null"})}}}});
    case Form::Exponential: return dual_vector_schema();
  }
  return nullptr;  // unreachable: every enumerator is handled above
}

}  // namespace dualpose::json
