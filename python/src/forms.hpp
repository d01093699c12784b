#pragma once
/// @file forms.hpp
/// The array layout of each form (docs/python.md, the contract's §Python): the numbers of its
/// JSON form in the order the form lists them, a JSON null as NaN. Reading a row checks it with
/// the CLI's tolerances (json/pose_check.hpp); writing a row uses the very core calls the JSON
/// encoders use (json/pose_json.hpp), so an array holds the numbers `dualpose convert` prints.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "dualpose/cayley_order.hpp"
#include "dualpose/pose.hpp"
#include "json/pose_json.hpp"

namespace dualpose::python {

/// One field of a form's layout: its JSON path below the form and its count of numbers.
struct LayoutField {
  std::string_view path;  ///< "real", "axis.primal", "" (the form's value itself)
  int count;
};

/// The layout of one form.
struct Layout {
  json::Form form;
  std::vector<std::size_t> shape;  ///< the trailing shape, e.g. {4, 4}
  std::size_t width;               ///< numbers per row
  std::vector<LayoutField> fields;
};

/// Row-major views of a row's numbers (the layouts' matrices are row-major).
using RowMajor3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
using RowMajor4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;
inline Eigen::Map<RowMajor3> row_major3(double* x) { return Eigen::Map<RowMajor3>(x); }
inline Eigen::Map<RowMajor4> row_major4(double* x) { return Eigen::Map<RowMajor4>(x); }

/// The layout of `form`.
const Layout& layout(json::Form form);
/// The form of a name; throws std::invalid_argument naming the forms for an unknown one.
json::Form form_named(std::string_view name);

/// The JSON path of number `index` of a row of `form`, e.g. "dual_quaternion.dual[1]".
std::string element_path(json::Form form, std::size_t index);

/// The pose of one row of `form` (`order` for rodrigues), checked with the CLI's tolerances.
/// NaN is a JSON null where the form has one (a whole field), else an error.
/// @throws json::InputError naming the field and the fault
Pose read_pose(json::Form form, const double* row, const CayleyOrder& order);

/// Writes `pose` as one row of `form` (`order` and `branch` for rodrigues; NaN where singular).
void write_pose(json::Form form, const Pose& pose, const CayleyOrder& order, int branch, double* row);

}  // namespace dualpose::python
