#pragma once
/// @file json/pose_json.hpp
/// The JSON forms of a pose (docs/protocol.md §JSON forms), both directions, one encoder and one
/// validating decoder per parameterization. Used by `dualpose convert`, `integrate`, `echo` and
/// the tests; nothing else in the project formats or parses a pose.
///
/// Encoders take core values and never fail. Decoders check the input and throw InputError
/// naming the field; a value within kInputTolerance of a valid pose is accepted and projected
/// exactly onto SE(3) (README, "Input tolerances"; the checks are json/pose_check.hpp's).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dualpose/cayley.hpp"
#include "dualpose/cayley_order.hpp"
#include "dualpose/dual_quaternion.hpp"
#include "dualpose/dual_tensor.hpp"
#include "dualpose/dual_vector.hpp"
#include "dualpose/pose.hpp"
#include "dualpose/screw.hpp"
#include "json/json_fwd.hpp"
#include "json/pose_check.hpp"
#include "wire/enum_text.hpp"
#include "wire/pose_kinds.hpp"

namespace dualpose::json {

/// The parameterizations of docs/protocol.md §JSON forms.
enum class Form : std::uint8_t {
  DualQuaternion,
  DualTensor,
  Matrix,
  PositionQuaternion,
  Rodrigues,
  Screw,
  Exponential,
};
}  // namespace dualpose::json

/// The published pose kinds are forms by the same names.
template <>
struct dualpose::EnumTable<dualpose::json::Form> {
  using F = json::Form;
  using K = wire::PoseKind;
  static constexpr std::array<EnumEntry<F>, 7> entries{{
      {F::DualQuaternion, enum_name(K::DualQuaternion), enum_help(K::DualQuaternion)},
      {F::DualTensor, enum_name(K::DualTensor), enum_help(K::DualTensor)},
      {F::Matrix, "matrix", "the 4x4 homogeneous matrix, row-major"},
      {F::PositionQuaternion, enum_name(K::PositionQuaternion), enum_help(K::PositionQuaternion)},
      {F::Rodrigues, enum_name(K::Rodrigues), "the Rodrigues vector of order n, branch k"},
      {F::Screw, enum_name(K::Screw), enum_help(K::Screw)},
      {F::Exponential, "exponential", "the dual vector whose exponential is the pose"},
  }};
};

namespace dualpose::json {

inline constexpr std::array<Form, kEnumCount<Form>> kAllForms = enum_values<Form>();

/// The contract's name of a form ("dual_quaternion", ...).
constexpr std::string_view form_name(Form form) noexcept { return enum_name(form); }
/// The form of a name; empty for an unknown name.
constexpr std::optional<Form> form_from_name(std::string_view name) noexcept { return parse_enum<Form>(name); }
/// "dual_quaternion, dual_tensor, ..." (for messages).
inline std::string form_names() { return wire::joined_enum_names<Form>(); }

// ---- encoders: core value -> JSON value of one form --------------------------------------------

/// {"real":[w,x,y,z],"dual":[w,x,y,z]}, as given (Pose::dual_quaternion() is already canonical).
Json dual_quaternion_to_json(const DualQuaternion& dq);
/// {"primal":[9],"dual":[9]}, row-major. Also the form of any dual tensor (S and T of `tangent`).
Json dual_tensor_to_json(const DualTensor& t);
/// [16], row-major.
Json matrix_to_json(const Eigen::Matrix4d& m);
/// {"position":[3],"orientation":[w,x,y,z]}.
Json position_quaternion_to_json(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation);
/// {"order":n,"branch":k,"vector":{..}|null,"singular":bool}.
Json rodrigues_to_json(const RodriguesVector& v);
/// {"angle","displacement","axis":{..}|null,"point":[3]|null,"pitch":p|null}.
Json screw_to_json(const Screw& s);
/// {"primal":[3],"dual":[3]}.
Json exponential_to_json(const DualVector& log);

/// The JSON value of `pose` in `form` (`order` is used by Form::Rodrigues only, branch 0).
Json pose_to_json(const Pose& pose, Form form, const CayleyOrder& order);
/// [v_0, ..., v_{n-1}], each in the rodrigues form (`convert --all-branches`).
Json rodrigues_branches_to_json(const Pose& pose, const CayleyOrder& order);

// ---- decoders: JSON value of one form -> validated core value ----------------------------------
// `where` is the path of the value in the input, used in messages.

Pose pose_from_dual_quaternion_json(const Json& value, std::string_view where = form_name(Form::DualQuaternion));
Pose pose_from_dual_tensor_json(const Json& value, std::string_view where = form_name(Form::DualTensor));
Pose pose_from_matrix_json(const Json& value, std::string_view where = form_name(Form::Matrix));
Pose pose_from_position_quaternion_json(const Json& value,
                                        std::string_view where = form_name(Form::PositionQuaternion));
Pose pose_from_rodrigues_json(const Json& value, std::string_view where = form_name(Form::Rodrigues));
Pose pose_from_screw_json(const Json& value, std::string_view where = form_name(Form::Screw));
Pose pose_from_exponential_json(const Json& value, std::string_view where = form_name(Form::Exponential));

/// A rodrigues value as a RodriguesVector (may be singular: vector null); "branch" defaults to
/// 0 and "singular" to whether vector is null. The branch is checked to be in 0..n-1 only.
RodriguesVector rodrigues_from_json(const Json& value, std::string_view where = form_name(Form::Rodrigues));
/// A screw value, axis normalized and made Plücker (u . m = 0); "point" and "pitch" may be
/// omitted and, when given, must agree with axis and angle.
Screw screw_from_json(const Json& value, std::string_view where = form_name(Form::Screw));
/// Any dual tensor {"primal":[9],"dual":[9]} (no orthogonality check).
DualTensor dual_tensor_from_json(const Json& value, std::string_view where);

/// The pose of a value of `form`.
Pose pose_from_json(Form form, const Json& value, std::string_view where);
/// The pose of a pose object {"<form name>": value} with exactly one parameterization key.
Pose pose_from_json(const Json& object);

}  // namespace dualpose::json
