#pragma once
/// @file json_objects.hpp
/// Python objects <-> JSON values, for the dicts of `dualpose integrate`'s lines: what json.loads
/// of a line gives and what json.dumps of a dict would write, number for number.

#include <pybind11/pybind11.h>

#include "json/json_fwd.hpp"

namespace dualpose::python {

namespace py = pybind11;

/// None, bool, int, float, str, dict (str keys), list, tuple, numpy arrays and scalars.
/// An int beyond 64 bits becomes a float, as a JSON parser reads it. @throws TypeError otherwise
json::Json to_json(const py::handle& value);
/// The Python value of a JSON value (dict, list, str, int, float, bool, None).
py::object from_json(const json::Json& value);

}  // namespace dualpose::python
