#include "json/pose_json.hpp"

#include "dualpose/exponential.hpp"
#include "json/primitives.hpp"

namespace dualpose::json {

namespace {
const Json& the_vector(const Json& value, std::string_view where) { return member(value, "vector", where); }
}  // namespace

// ---- encoders -----------------------------------------------------------------------------------

Json dual_quaternion_to_json(const DualQuaternion& dq) {
  return Json{{"real", write_quaternion(dq.real)}, {"dual", write_quaternion(dq.dual)}};
}

Json dual_tensor_to_json(const DualTensor& t) {
  return Json{{"primal", write_matrix3(t.primal)}, {"dual", write_matrix3(t.dual)}};
}

Json matrix_to_json(const Eigen::Matrix4d& m) {
  Json out = Json::array();
  for (int i = 0; i < 16; ++i) out.push_back(m(i / 4, i % 4));
  return out;
}

Json position_quaternion_to_json(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation) {
  return Json{{"position", write_vector3(position)}, {"orientation", write_quaternion(orientation)}};
}

Json rodrigues_to_json(const RodriguesVector& v) {
  return Json{{"order", v.order},
              {"branch", v.branch},
              {"vector", v.vector ? write_dual_vector(*v.vector) : Json(nullptr)},
              {"singular", v.singular()}};
}

Json screw_to_json(const Screw& s) {
  return Json{{"angle", s.angle},
              {"displacement", s.displacement},
              {"axis", s.axis ? write_dual_vector(*s.axis) : Json(nullptr)},
              {"point", s.point ? write_vector3(*s.point) : Json(nullptr)},
              {"pitch", s.pitch ? Json(*s.pitch) : Json(nullptr)}};
}

Json exponential_to_json(const DualVector& log) { return write_dual_vector(log); }

Json pose_to_json(const Pose& pose, Form form, const CayleyOrder& order) {
  switch (form) {
    case Form::DualQuaternion: return dual_quaternion_to_json(pose.dual_quaternion());
    case Form::DualTensor: return dual_tensor_to_json(pose.dual_tensor());
    case Form::Matrix: return matrix_to_json(pose.matrix());
    case Form::PositionQuaternion: return position_quaternion_to_json(pose.position(), pose.rotation());
    case Form::Rodrigues: return rodrigues_to_json(rodrigues(pose, order));
    case Form::Screw: return screw_to_json(screw(pose));
    case Form::Exponential: return exponential_to_json(log(pose));
  }
  return nullptr;  // unreachable: every enumerator is handled above
}

Json rodrigues_branches_to_json(const Pose& pose, const CayleyOrder& order) {
  Json out = Json::array();
  for (int k = 0; k < order.n(); ++k) out.push_back(rodrigues_to_json(rodrigues(pose, order, k)));
  return out;
}

// ---- decoders -----------------------------------------------------------------------------------

Pose pose_from_dual_quaternion_json(const Json& value, std::string_view where) {
  expect_keys(value, {"real", "dual"}, where);
  const Eigen::Quaterniond real = read_quaternion(member(value, "real", where), field_path(where, "real"));
  const Eigen::Quaterniond dual = read_quaternion(member(value, "dual", where), field_path(where, "dual"));
  return checked_dual_quaternion(real, dual, where);
}

Pose pose_from_dual_tensor_json(const Json& value, std::string_view where) {
  return checked_dual_tensor(dual_tensor_from_json(value, where), where);
}

Pose pose_from_matrix_json(const Json& value, std::string_view where) {
  const auto a = read_array<16>(value, where);
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = a[static_cast<std::size_t>(i)];
  return checked_matrix(m, where);
}

Pose pose_from_position_quaternion_json(const Json& value, std::string_view where) {
  expect_keys(value, {"position", "orientation"}, where);
  const Eigen::Vector3d position = read_vector3(member(value, "position", where), field_path(where, "position"));
  const Eigen::Quaterniond orientation =
      read_quaternion(member(value, "orientation", where), field_path(where, "orientation"));
  return checked_position_quaternion(position, orientation, where);
}

RodriguesVector rodrigues_from_json(const Json& value, std::string_view where) {
  expect_keys(value, {"order", "branch", "vector", "singular"}, where);
  RodriguesVector out;
  out.order = static_cast<int>(
      read_integer(member(value, "order", where), 1, CayleyOrder::kMaxOrder, field_path(where, "order")));
  if (const Json* branch = optional_member(value, "branch"))
    out.branch = static_cast<int>(read_integer(*branch, 0, out.order - 1, field_path(where, "branch")));
  const Json& vector = the_vector(value, where);
  if (!vector.is_null()) out.vector = read_dual_vector(vector, field_path(where, "vector"));
  if (const Json* singular = optional_member(value, "singular")) {
    if (read_bool(*singular, field_path(where, "singular")) != out.singular())
      fail(where, out.singular() ? "vector is null but singular is false" : "singular is true but vector is not null");
  }
  return out;
}

Pose pose_from_rodrigues_json(const Json& value, std::string_view where) {
  return checked_rodrigues(rodrigues_from_json(value, where), where);
}

namespace {
/// A screw value's numbers as read, null and absent fields told apart (json/pose_check.hpp).
ScrewInput screw_input_from_json(const Json& value, std::string_view where) {
  expect_keys(value, {"angle", "displacement", "axis", "point", "pitch"}, where);
  ScrewInput in;
  in.angle = read_number(member(value, "angle", where), field_path(where, "angle"));
  in.displacement = read_number(member(value, "displacement", where), field_path(where, "displacement"));
  const Json& axis = member(value, "axis", where);
  if (!axis.is_null()) in.axis = read_dual_vector(axis, field_path(where, "axis"));
  if (const Json* point = optional_member(value, "point")) {
    in.point.emplace();
    if (!point->is_null()) *in.point = read_vector3(*point, field_path(where, "point"));
  }
  if (const Json* pitch = optional_member(value, "pitch")) {
    in.pitch.emplace();
    if (!pitch->is_null()) *in.pitch = read_number(*pitch, field_path(where, "pitch"));
  }
  return in;
}
}  // namespace

Screw screw_from_json(const Json& value, std::string_view where) {
  return checked_screw(screw_input_from_json(value, where), where);
}

Pose pose_from_screw_json(const Json& value, std::string_view where) {
  return checked_screw_pose(screw_input_from_json(value, where), where);
}

Pose pose_from_exponential_json(const Json& value, std::string_view where) {
  return checked_exponential(read_dual_vector(value, where), where);
}

DualTensor dual_tensor_from_json(const Json& value, std::string_view where) {
  expect_keys(value, {"primal", "dual"}, where);
  return {read_matrix3(member(value, "primal", where), field_path(where, "primal")),
          read_matrix3(member(value, "dual", where), field_path(where, "dual"))};
}

Pose pose_from_json(Form form, const Json& value, std::string_view where) {
  switch (form) {
    case Form::DualQuaternion: return pose_from_dual_quaternion_json(value, where);
    case Form::DualTensor: return pose_from_dual_tensor_json(value, where);
    case Form::Matrix: return pose_from_matrix_json(value, where);
    case Form::PositionQuaternion: return pose_from_position_quaternion_json(value, where);
    case Form::Rodrigues: return pose_from_rodrigues_json(value, where);
    case Form::Screw: return pose_from_screw_json(value, where);
    case Form::Exponential: return pose_from_exponential_json(value, where);
  }
  fail(where, "unknown form");
}

Pose pose_from_json(const Json& object) {
  if (!object.is_object()) fail("", std::string("expected a pose object, got ") + object.type_name());
  if (object.size() != 1) {
    std::string keys;
    for (const auto& item : object.items()) keys += (keys.empty() ? "" : ", ") + item.key();
    fail("", "expected exactly one parameterization key (one of " + form_names() + "), got " +
                 std::to_string(object.size()) + (keys.empty() ? "" : ": " + keys));
  }
  const auto entry = object.begin();
  const std::optional<Form> form = form_from_name(entry.key());
  if (!form) fail("", "unknown parameterization \"" + entry.key() + "\" (expected one of " + form_names() + ")");
  return pose_from_json(*form, entry.value(), entry.key());
}

}  // namespace dualpose::json
