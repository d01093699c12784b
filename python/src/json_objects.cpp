#include "json_objects.hpp"

#include <cstdint>
#include <string>

namespace dualpose::python {

namespace {

json::Json integer(const py::handle& value) {
  int overflow = 0;
  const long long n = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
  if (overflow == 0) {
    if (n == -1 && PyErr_Occurred()) throw py::error_already_set();
    // As a JSON parser reads an integer: unsigned unless negative (the twist codec wants seq so).
    if (n >= 0) return json::Json(static_cast<std::uint64_t>(n));
    return json::Json(static_cast<std::int64_t>(n));
  }
  if (overflow > 0) {
    const unsigned long long u = PyLong_AsUnsignedLongLong(value.ptr());
    if (!PyErr_Occurred()) return json::Json(static_cast<std::uint64_t>(u));
    PyErr_Clear();
  }
  return json::Json(PyLong_AsDouble(value.ptr()));  // beyond 64 bits: a float, as a JSON parser reads it
}

}  // namespace

json::Json to_json(const py::handle& value) {
  if (value.is_none()) return nullptr;
  if (PyBool_Check(value.ptr())) return value.cast<bool>();
  if (PyLong_Check(value.ptr())) return integer(value);
  if (PyFloat_Check(value.ptr())) return PyFloat_AsDouble(value.ptr());
  if (PyUnicode_Check(value.ptr())) return value.cast<std::string>();
  if (PyDict_Check(value.ptr())) {
    json::Json out = json::Json::object();
    for (const auto& [key, item] : value.cast<py::dict>()) {
      if (!PyUnicode_Check(key.ptr()))
        throw py::type_error("a JSON object's keys are strings, got " + std::string(py::str(py::type::of(key))));
      out[key.cast<std::string>()] = to_json(item);
    }
    return out;
  }
  if (PyList_Check(value.ptr()) || PyTuple_Check(value.ptr())) {
    json::Json out = json::Json::array();
    for (const py::handle item : value) out.push_back(to_json(item));
    return out;
  }
  // numpy arrays and scalars (np.float64 is a float already; np.int64, np.bool_ and arrays are not).
  if (py::hasattr(value, "tolist") && py::hasattr(value, "dtype")) return to_json(value.attr("tolist")());
  throw py::type_error("not a JSON value: " + std::string(py::str(py::type::of(value))));
}

py::object from_json(const json::Json& value) {
  switch (value.type()) {
    case json::Json::value_t::null: return py::none();
    case json::Json::value_t::boolean: return py::bool_(value.get<bool>());
    case json::Json::value_t::number_integer: return py::int_(value.get<std::int64_t>());
    case json::Json::value_t::number_unsigned: return py::int_(value.get<std::uint64_t>());
    case json::Json::value_t::number_float: return py::float_(value.get<double>());
    case json::Json::value_t::string: return py::str(value.get_ref<const std::string&>());
    case json::Json::value_t::array: {
      py::list out(value.size());
      for (std::size_t i = 0; i < value.size(); ++i) out[i] = from_json(value[i]);
      return out;
    }
    case json::Json::value_t::object: {
      py::dict out;
      for (const auto& [key, item] : value.items()) out[py::str(key)] = from_json(item);
      return out;
    }
    case json::Json::value_t::binary:
    case json::Json::value_t::discarded: break;
  }
  throw py::type_error("not a JSON value");
}

}  // namespace dualpose::python
