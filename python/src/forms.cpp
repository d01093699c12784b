#include "forms.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dualpose/cayley.hpp"
#include "dualpose/exponential.hpp"
#include "dualpose/screw.hpp"
#include "json/pose_check.hpp"
#include "json/primitives.hpp"

namespace dualpose::python {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<Layout> make_layouts() {
  using json::Form;
  std::vector<Layout> all;
  all.push_back({Form::DualQuaternion, {8}, 8, {{"real", 4}, {"dual", 4}}});
  all.push_back({Form::DualTensor, {2, 3, 3}, 18, {{"primal", 9}, {"dual", 9}}});
  all.push_back({Form::Matrix, {4, 4}, 16, {{"", 16}}});
  all.push_back({Form::PositionQuaternion, {7}, 7, {{"position", 3}, {"orientation", 4}}});
  all.push_back({Form::Rodrigues, {6}, 6, {{"vector.primal", 3}, {"vector.dual", 3}}});
  all.push_back(
      {Form::Screw,
       {12},
       12,
       {{"angle", 1}, {"displacement", 1}, {"axis.primal", 3}, {"axis.dual", 3}, {"point", 3}, {"pitch", 1}}});
  all.push_back({Form::Exponential, {6}, 6, {{"primal", 3}, {"dual", 3}}});
  return all;
}

bool all_nan(const double* x, int n) {
  return std::all_of(x, x + n, [](double v) { return std::isnan(v); });
}

/// Throws for the first number of [begin, end) of the row that is not finite.
void require_finite(json::Form form, const double* row, std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i)
    if (!std::isfinite(row[i])) json::fail(element_path(form, i), "not a finite number");
}

Eigen::Quaterniond quaternion(const double* x) { return {x[0], x[1], x[2], x[3]}; }
Eigen::Vector3d vector3(const double* x) { return {x[0], x[1], x[2]}; }
DualVector dual_vector(const double* x) { return {vector3(x), vector3(x + 3)}; }
Eigen::Matrix3d matrix3(const double* x) { return Eigen::Map<const RowMajor3>(x); }

void put(double* out, const Eigen::Quaterniond& q) { out[0] = q.w(), out[1] = q.x(), out[2] = q.y(), out[3] = q.z(); }
void put(double* out, const Eigen::Vector3d& v) { out[0] = v.x(), out[1] = v.y(), out[2] = v.z(); }
void put(double* out, const std::optional<Eigen::Vector3d>& v) {
  if (v) return put(out, *v);
  std::fill(out, out + 3, kNaN);
}
void put(double* out, const std::optional<DualVector>& v) {
  put(out, v ? std::optional<Eigen::Vector3d>(v->primal) : std::nullopt);
  put(out + 3, v ? std::optional<Eigen::Vector3d>(v->dual) : std::nullopt);
}
void put(double* out, const Eigen::Matrix3d& m) { row_major3(out) = m; }

}  // namespace

const Layout& layout(json::Form form) {
  static const std::vector<Layout> all = make_layouts();
  return all[static_cast<std::size_t>(form)];
}

json::Form form_named(std::string_view name) {
  if (const std::optional<json::Form> form = json::form_from_name(name)) return *form;
  throw std::invalid_argument("unknown form \"" + std::string(name) + "\" (expected one of " + json::form_names() +
                              ")");
}

std::string element_path(json::Form form, std::size_t index) {
  std::string path(json::form_name(form));
  for (const LayoutField& field : layout(form).fields) {
    if (index < static_cast<std::size_t>(field.count)) {
      if (!field.path.empty()) path = json::field_path(path, field.path);
      if (field.count > 1) path += "[" + std::to_string(index) + "]";
      return path;
    }
    index -= static_cast<std::size_t>(field.count);
  }
  return path;
}

Pose read_pose(json::Form form, const double* row, const CayleyOrder& order) {
  using json::Form;
  const std::string_view where = json::form_name(form);
  switch (form) {
    case Form::DualQuaternion:
      require_finite(form, row, 0, 8);
      return json::checked_dual_quaternion(quaternion(row), quaternion(row + 4), where);
    case Form::DualTensor:
      require_finite(form, row, 0, 18);
      return json::checked_dual_tensor(DualTensor{matrix3(row), matrix3(row + 9)}, where);
    case Form::Matrix: {
      require_finite(form, row, 0, 16);
      return json::checked_matrix(Eigen::Map<const RowMajor4>(row), where);
    }
    case Form::PositionQuaternion:
      require_finite(form, row, 0, 7);
      return json::checked_position_quaternion(vector3(row), quaternion(row + 3), where);
    case Form::Rodrigues: {
      RodriguesVector v{order.n(), 0, std::nullopt};
      if (!all_nan(row, 6)) {
        require_finite(form, row, 0, 6);
        v.vector = dual_vector(row);
      }
      return json::checked_rodrigues(v, where);
    }
    case Form::Screw: {
      require_finite(form, row, 0, 2);
      json::ScrewInput in;
      in.angle = row[0];
      in.displacement = row[1];
      if (!all_nan(row + 2, 6)) {
        require_finite(form, row, 2, 8);
        in.axis = dual_vector(row + 2);
      }
      in.point.emplace();
      if (!all_nan(row + 8, 3)) {
        require_finite(form, row, 8, 11);
        *in.point = vector3(row + 8);
      }
      in.pitch.emplace();
      if (!std::isnan(row[11])) {
        require_finite(form, row, 11, 12);
        *in.pitch = row[11];
      }
      return json::checked_screw_pose(in, where);
    }
    case Form::Exponential: require_finite(form, row, 0, 6); return json::checked_exponential(dual_vector(row), where);
  }
  json::fail(where, "unknown form");
}

void write_pose(json::Form form, const Pose& pose, const CayleyOrder& order, int branch, double* row) {
  using json::Form;
  switch (form) {
    case Form::DualQuaternion: {
      const DualQuaternion dq = pose.dual_quaternion();
      put(row, dq.real);
      put(row + 4, dq.dual);
      return;
    }
    case Form::DualTensor: {
      const DualTensor t = pose.dual_tensor();
      put(row, t.primal);
      put(row + 9, t.dual);
      return;
    }
    case Form::Matrix: row_major4(row) = pose.matrix(); return;
    case Form::PositionQuaternion:
      put(row, pose.position());
      put(row + 3, pose.rotation());
      return;
    case Form::Rodrigues: put(row, rodrigues(pose, order, branch).vector); return;
    case Form::Screw: {
      const Screw s = screw(pose);
      row[0] = s.angle;
      row[1] = s.displacement;
      put(row + 2, s.axis);
      put(row + 8, s.point);
      row[11] = s.pitch ? *s.pitch : kNaN;
      return;
    }
    case Form::Exponential: {
      const DualVector v = log(pose);
      put(row, v.primal);
      put(row + 3, v.dual);
      return;
    }
  }
}

}  // namespace dualpose::python
