#pragma once
/// @file arrays.hpp
/// numpy arrays of poses with any leading batch shape: the checks of a trailing shape, the output
/// array of the same batch, a row's name in messages, and the loop over rows that runs without
/// the GIL and turns a row's fault into ValueError("row <index>: <fault>").

#include <cstddef>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace dualpose::python {

namespace py = pybind11;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// A C-contiguous float64 view of `x` whose shape ends in `trailing`, and its batch.
struct Batch {
  Array array;
  std::vector<py::ssize_t> shape;  ///< the leading (batch) shape
  std::size_t rows = 1;            ///< product of `shape`
  const double* row(std::size_t i, std::size_t width) const { return array.data() + i * width; }
};

/// @throws TypeError when `x` is not convertible to float64, ValueError when its shape does not
/// end in `trailing` (the message names `argument` and `what` the array holds)
Batch batch_of(const py::handle& x, const std::vector<std::size_t>& trailing, const char* argument,
               const std::string& what);

/// A new float64 array of shape batch + trailing.
Array output_array(const std::vector<py::ssize_t>& batch, const std::vector<std::size_t>& trailing);

/// "row 3: " for a 1-d batch, "row (1, 2): " for more dimensions, "" for a single pose.
std::string row_prefix(const std::vector<py::ssize_t>& batch, std::size_t flat);

/// Calls `each(i)` for i = 0..rows-1 with the GIL released. The first row whose call throws a
/// std::exception stops the loop: ValueError("<row prefix><what()>") once the GIL is back.
template <class Each>
void for_each_row(const std::vector<py::ssize_t>& batch, std::size_t rows, Each&& each) {
  std::optional<std::size_t> failed;
  std::string message;
  {
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < rows; ++i) {
      try {
        each(i);
      } catch (const std::exception& e) {
        failed = i;
        message = e.what();
        break;
      }
    }
  }
  if (failed) throw py::value_error(row_prefix(batch, *failed) + message);
}

/// The shape (a, b, ...) as text, for messages.
std::string shape_text(const std::vector<py::ssize_t>& shape);

}  // namespace dualpose::python
