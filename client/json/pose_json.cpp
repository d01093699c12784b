#include "json/pose_json.hpp"

#include <cmath>
#include <limits>

#include "dualpose/exponential.hpp"
#include "json/primitives.hpp"

namespace dualpose::json {

namespace {

std::string number(double x) { return Json(x).dump(); }
std::string tolerance_note() { return " (tolerance " + number(kInputTolerance) + ")"; }

/// The input quaternion divided by its norm, which must be within tolerance of 1.
Eigen::Quaterniond unit_quaternion(const Eigen::Quaterniond& q, std::string_view where) {
  const double norm = q.norm();
  if (!(std::abs(norm - 1.0) <= kInputTolerance))
    fail(where, "quaternion norm " + number(norm) + " is not 1" + tolerance_note());
  return Eigen::Quaterniond(q.coeffs() / norm);
}

/// The unit quaternion of a matrix that must be a rotation: R^T R = I and det R = +1.
Eigen::Quaterniond rotation_of(const Eigen::Matrix3d& r, std::string_view where) {
  const double off = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(off <= kInputTolerance)) fail(where, "not a rotation: max |R^T R - I| = " + number(off) + tolerance_note());
  const double det = r.determinant();
  if (!(det > 0.0)) fail(where, "not a rotation: det R = " + number(det) + " (a reflection)");
  return Eigen::Quaterniond(r).normalized();
}

/// max(1, x): the scale a tolerance on a length is relative to.
double scale(double x) { return std::max(1.0, x); }

const Json& the_vector(const Json& value, std::string_view where) { return member(value, "vector", where); }

/// Every pose decoder's result, checked last: finite, and every position coordinate within
/// kMaxPosition (so that every other form of it is finite too). A coordinate beyond it by at most
/// the input tolerance (a pose at the limit, rounded in another form) is moved onto it.
Pose checked(const Pose& pose, std::string_view where) {
  if (!pose.allFinite()) fail(where, "too large: the pose is not finite");
  const Eigen::Vector3d rho = pose.position();
  const double size = rho.cwiseAbs().maxCoeff();
  if (size <= kMaxPosition) return pose;
  if (!(size <= kMaxPosition * (1.0 + kInputTolerance)))
    fail(where, "position " + number(size) + " m is beyond the largest accepted, " + number(kMaxPosition) + " m");
  return Pose::from_rotation_position(pose.raw().real, rho.cwiseMax(-kMaxPosition).cwiseMin(kMaxPosition));
}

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
  const std::string real_path = field_path(where, "real"), dual_path = field_path(where, "dual");
  const Eigen::Quaterniond real = read_quaternion(member(value, "real", where), real_path);
  const Eigen::Quaterniond dual = read_quaternion(member(value, "dual", where), dual_path);
  unit_quaternion(real, real_path);
  const double dot = real.coeffs().dot(dual.coeffs());
  if (!(std::abs(dot) <= kInputTolerance * scale(dual.norm())))
    fail(where, "real and dual parts are not orthogonal: real . dual = " + number(dot) + " (tolerance " +
                    number(kInputTolerance) + " * max(1, |dual|))");
  Pose pose = Pose::from_dual_quaternion({real, dual});
  pose.normalize();  // |real| = 1 and real . dual = 0, exactly
  return checked(pose, where);
}

Pose pose_from_dual_tensor_json(const Json& value, std::string_view where) {
  const DualTensor t = dual_tensor_from_json(value, where);
  const Eigen::Quaterniond rotation = rotation_of(t.primal, field_path(where, "primal"));
  const Eigen::Matrix3d x = t.dual * t.primal.transpose();  // skew(rho)
  const double asym = (x + x.transpose()).cwiseAbs().maxCoeff();
  if (!(asym <= kInputTolerance * scale(t.dual.cwiseAbs().maxCoeff())))
    fail(field_path(where, "dual"), "not skew(rho) R: max |D R^T + (D R^T)^T| = " + number(asym) + " (tolerance " +
                                        number(kInputTolerance) + " * max(1, max |D|))");
  return checked(Pose::from_rotation_position(rotation, vect(x)), where);
}

Pose pose_from_matrix_json(const Json& value, std::string_view where) {
  const auto a = read_array<16>(value, where);
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = a[static_cast<std::size_t>(i)];
  const double last_row = (m.row(3) - Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)).cwiseAbs().maxCoeff();
  if (!(last_row <= kInputTolerance))
    fail(where, "not a rigid transform: the last row is not 0 0 0 1" + tolerance_note());
  const Eigen::Quaterniond rotation = rotation_of(m.topLeftCorner<3, 3>(), where);
  return checked(Pose::from_rotation_position(rotation, m.topRightCorner<3, 1>()), where);
}

Pose pose_from_position_quaternion_json(const Json& value, std::string_view where) {
  expect_keys(value, {"position", "orientation"}, where);
  const Eigen::Vector3d position = read_vector3(member(value, "position", where), field_path(where, "position"));
  const std::string orientation_path = field_path(where, "orientation");
  const Eigen::Quaterniond orientation =
      unit_quaternion(read_quaternion(member(value, "orientation", where), orientation_path), orientation_path);
  return checked(Pose::from_rotation_position(orientation, position), where);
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
  const RodriguesVector v = rodrigues_from_json(value, where);
  if (v.singular()) fail(where, "a singular Rodrigues vector (vector null) does not determine a pose");
  return checked(cayley(*v.vector, CayleyOrder(v.order)), where);
}

Screw screw_from_json(const Json& value, std::string_view where) {
  expect_keys(value, {"angle", "displacement", "axis", "point", "pitch"}, where);
  Screw out;
  out.angle = read_number(member(value, "angle", where), field_path(where, "angle"));
  out.displacement = read_number(member(value, "displacement", where), field_path(where, "displacement"));
  const Json* point = optional_member(value, "point");
  const Json* pitch = optional_member(value, "pitch");
  const std::string axis_path = field_path(where, "axis");
  const Json& axis = member(value, "axis", where);
  if (axis.is_null()) {  // the identity
    if (!(std::abs(out.angle) <= kInputTolerance && std::abs(out.displacement) <= kInputTolerance))
      fail(axis_path, "null (the identity) but angle or displacement is not 0" + tolerance_note());
    if ((point && !point->is_null()) || (pitch && !pitch->is_null()))
      fail(where, "axis is null (the identity): point and pitch must be null too");
    out.angle = out.displacement = 0.0;
    out.identity = true;
    return out;
  }
  DualVector line = read_dual_vector(axis, axis_path);
  const double norm = line.primal.norm();
  if (!(std::abs(norm - 1.0) <= kInputTolerance))
    fail(field_path(axis_path, "primal"), "not a unit vector: norm " + number(norm) + tolerance_note());
  line = (1.0 / norm) * line;
  const double dot = line.primal.dot(line.dual);
  if (!(std::abs(dot) <= kInputTolerance * scale(line.dual.norm())))
    fail(axis_path, "not a line: primal . dual = " + number(dot) + " (tolerance " + number(kInputTolerance) +
                        " * max(1, |dual|))");
  line.dual -= dot * line.primal;  // Plücker condition, exactly
  out.axis = line;
  out.point = line.primal.cross(line.dual);  // p* = u x (p* x u) for unit u, p* . u = 0
  if (point && !point->is_null()) {
    const std::string point_path = field_path(where, "point");
    const Eigen::Vector3d p = read_vector3(*point, point_path);
    const double off = (p - *out.point).norm();
    if (!(off <= kInputTolerance * scale(p.norm())))
      fail(point_path, "not the axis point closest to the origin (u x moment): off by " + number(off));
  } else if (point) {
    fail(field_path(where, "point"), "null, but the axis is not (only the identity has no point)");
  }
  out.pure_translation = out.angle == 0.0;
  if (!out.pure_translation) out.pitch = out.displacement / out.angle;
  if (pitch) {
    const std::string pitch_path = field_path(where, "pitch");
    if (pitch->is_null() != out.pure_translation)
      fail(pitch_path, out.pure_translation ? "must be null for a pure translation (angle 0)"
                                            : "null, but the angle is not 0 (pitch = displacement / angle)");
    if (out.pitch) {
      const double given = read_number(*pitch, pitch_path);
      if (!(std::abs(given - *out.pitch) <= kInputTolerance * scale(std::abs(given))))
        fail(pitch_path, number(given) + " is not displacement / angle = " + number(*out.pitch));
    }
  }
  return out;
}

Pose pose_from_screw_json(const Json& value, std::string_view where) {
  return checked(pose_from_screw(screw_from_json(value, where)), where);
}

Pose pose_from_exponential_json(const Json& value, std::string_view where) {
  return checked(exp(read_dual_vector(value, where)), where);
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
