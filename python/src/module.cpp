// dualpose._dualpose: the extension module behind `import dualpose` (docs/python.md).
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "json/json_fwd.hpp"

PYBIND11_MODULE(_dualpose, m) {
  namespace py = pybind11;
  m.doc() = std::string(
                "dualpose: rigid-body poses in seven forms, the higher-order Cayley transform, the "
                "integrator of `dualpose integrate` and a live DDS client.\n\n") +
            dualpose::python::docs::kLayouts;
  m.attr("__version__") = DUALPOSE_VERSION;
  // A pose or a line the codecs refuse is the caller's bad value.
  py::register_exception<dualpose::json::InputError>(m, "InputError", PyExc_ValueError);
  dualpose::python::bind_core(m);
  dualpose::python::bind_integrate(m);
  dualpose::python::bind_live(m);
}
