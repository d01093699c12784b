// The core over arrays: convert, cayley, cayley_inverse, tangent (docs/python.md).
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "arrays.hpp"
#include "bindings.hpp"
#include "dualpose/integrator.hpp"
#include "dualpose/tangent.hpp"
#include "forms.hpp"
#include "json/json_fwd.hpp"
#include "json/primitives.hpp"
#include "wire/enum_text.hpp"

namespace dualpose::python {

namespace {

std::string form_description(json::Form form) {
  return std::string("a ") + std::string(json::form_name(form)) + " array";
}

}  // namespace

const CayleyOrder& checked_order(int order) {
  if (order < 1 || order > CayleyOrder::kMaxOrder)
    throw py::value_error("order must be in 1.." + std::to_string(CayleyOrder::kMaxOrder) + ", got " +
                          std::to_string(order));
  return cayley_order(order);
}

int checked_branch(int branch, const CayleyOrder& order) {
  if (branch < 0 || branch >= order.n())
    throw py::value_error("branch must be in 0.." + std::to_string(order.n() - 1) + " for order " +
                          std::to_string(order.n()) + ", got " + std::to_string(branch));
  return branch;
}

Array convert_array(const py::handle& x, json::Form src, json::Form dst, const CayleyOrder& order, int branch,
                    const char* argument) {
  const Layout& in = layout(src);
  const Layout& out = layout(dst);
  const Batch b = batch_of(x, in.shape, argument, form_description(src));
  Array result = output_array(b.shape, out.shape);
  double* o = result.mutable_data();
  for_each_row(b.shape, b.rows, [&](std::size_t i) {
    write_pose(dst, read_pose(src, b.row(i, in.width), order), order, branch, o + i * out.width);
  });
  return result;
}

namespace {

Array convert(const py::handle& x, const std::string& src, const std::string& dst, int order, int branch) {
  const CayleyOrder& n = checked_order(order);
  return convert_array(x, form_named(src), form_named(dst), n, checked_branch(branch, n), "x");
}

Array cayley_map(const py::handle& v, int order, const std::string& to) {
  const CayleyOrder& n = checked_order(order);
  return convert_array(v, json::Form::Rodrigues, form_named(to), n, 0, "v");
}

/// One branch, or all n of them ("all": shape (..., n, 6)).
Array cayley_inverse(const py::handle& pose, int order, const py::object& branch, const std::string& form) {
  const CayleyOrder& n = checked_order(order);
  const json::Form src = form_named(form);
  if (!py::isinstance<py::str>(branch))
    return convert_array(pose, src, json::Form::Rodrigues, n, checked_branch(branch.cast<int>(), n), "pose");
  if (branch.cast<std::string>() != "all") throw py::value_error("branch must be an integer or \"all\"");
  const Layout& in = layout(src);
  const Batch b = batch_of(pose, in.shape, "pose", form_description(src));
  const std::size_t branches = static_cast<std::size_t>(n.n());
  Array result = output_array(b.shape, {branches, 6});
  double* o = result.mutable_data();
  for_each_row(b.shape, b.rows, [&](std::size_t i) {
    const Pose p = read_pose(src, b.row(i, in.width), n);
    for (std::size_t k = 0; k < branches; ++k)
      write_pose(json::Form::Rodrigues, p, n, static_cast<int>(k), o + (i * branches + k) * 6);
  });
  return result;
}

void put_tensor(const DualTensor& t, double* out) {
  row_major3(out) = t.primal;
  row_major3(out + 9) = t.dual;
}

py::tuple tangent(const py::handle& v, int order) {
  const CayleyOrder& n = checked_order(order);
  const Batch b = batch_of(v, {6}, "v", "a Rodrigues dual vector (primal 3, dual 3)");
  Array s = output_array(b.shape, {2, 3, 3}), t = output_array(b.shape, {2, 3, 3});
  double* so = s.mutable_data();
  double* to = t.mutable_data();
  for_each_row(b.shape, b.rows, [&](std::size_t i) {
    const double* row = b.row(i, 6);
    for (std::size_t k = 0; k < 6; ++k)
      if (!std::isfinite(row[k])) json::fail(element_path(json::Form::Rodrigues, k), "not a finite number");
    const DualVector vec{{row[0], row[1], row[2]}, {row[3], row[4], row[5]}};
    if (const std::optional<DualTensor> st = tangent_s(vec, n)) {
      put_tensor(*st, so + i * 18);
    } else {
      std::fill(so + i * 18, so + (i + 1) * 18, std::numeric_limits<double>::quiet_NaN());
    }
    put_tensor(tangent_t(vec, n), to + i * 18);
  });
  return py::make_tuple(s, t);
}

}  // namespace

void bind_core(py::module_& m) {
  // help(dualpose.convert) states the layouts (pybind11 keeps the pointer: a static string).
  static const std::string convert_doc = std::string(docs::kConvert) + docs::kLayouts;
  m.def("convert", &convert, py::arg("x"), py::arg("src"), py::arg("dst"), py::kw_only(), py::arg("order") = 2,
        py::arg("branch") = 0, convert_doc.c_str());
  m.def("cayley", &cayley_map, py::arg("v"), py::arg("order"), py::kw_only(), py::arg("to") = "dual_quaternion",
        docs::kCayley);
  m.def("cayley_inverse", &cayley_inverse, py::arg("pose"), py::arg("order"), py::arg("branch") = 0, py::kw_only(),
        py::arg("form") = "dual_quaternion", docs::kCayleyInverse);
  m.def("tangent", &tangent, py::arg("v"), py::arg("order"), docs::kTangent);
  py::dict layouts;
  for (json::Form form : json::kAllForms) {
    py::tuple shape(layout(form).shape.size());
    for (std::size_t k = 0; k < layout(form).shape.size(); ++k) shape[k] = layout(form).shape[k];
    layouts[py::str(std::string(json::form_name(form)))] = shape;
  }
  m.attr("FORMS") = layouts;
  m.attr("METHODS") = py::cast(wire::enum_name_list<Method>());
  m.attr("HOLDS") = py::cast(wire::enum_name_list<Hold>());
  m.attr("GAP_POLICIES") = py::cast(wire::enum_name_list<GapPolicy>());
}

}  // namespace dualpose::python
