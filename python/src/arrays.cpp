#include "arrays.hpp"

namespace dualpose::python {

std::string shape_text(const std::vector<py::ssize_t>& shape) {
  std::string out = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) out += (i ? ", " : "") + std::to_string(shape[i]);
  return out + (shape.size() == 1 ? ",)" : ")");
}

namespace {
std::string trailing_text(const std::vector<std::size_t>& trailing) {
  std::string out = "(...";
  for (std::size_t n : trailing) out += ", " + std::to_string(n);
  return out + ")";
}
}  // namespace

Batch batch_of(const py::handle& x, const std::vector<std::size_t>& trailing, const char* argument,
               const std::string& what) {
  Batch b;
  b.array = Array::ensure(x);
  if (!b.array) {
    PyErr_Clear();
    throw py::type_error(std::string(argument) + ": expected an array of numbers (" + what + ")");
  }
  const std::size_t ndim = static_cast<std::size_t>(b.array.ndim());
  std::vector<py::ssize_t> shape(b.array.shape(), b.array.shape() + ndim);
  bool fits = ndim >= trailing.size();
  for (std::size_t k = 0; fits && k < trailing.size(); ++k)
    fits = shape[ndim - trailing.size() + k] == static_cast<py::ssize_t>(trailing[k]);
  if (!fits)
    throw py::value_error(std::string(argument) + ": " + what + " has shape " + trailing_text(trailing) + ", got " +
                          shape_text(shape));
  b.shape.assign(shape.begin(), shape.end() - static_cast<std::ptrdiff_t>(trailing.size()));
  for (py::ssize_t n : b.shape) b.rows *= static_cast<std::size_t>(n);
  return b;
}

Array output_array(const std::vector<py::ssize_t>& batch, const std::vector<std::size_t>& trailing) {
  std::vector<py::ssize_t> shape(batch);
  for (std::size_t n : trailing) shape.push_back(static_cast<py::ssize_t>(n));
  return Array(shape);
}

std::string row_prefix(const std::vector<py::ssize_t>& batch, std::size_t flat) {
  if (batch.empty()) return "";
  if (batch.size() == 1) return "row " + std::to_string(flat) + ": ";
  std::vector<py::ssize_t> index(batch.size());
  for (std::size_t k = batch.size(); k-- > 0;) {
    index[k] = static_cast<py::ssize_t>(flat % static_cast<std::size_t>(batch[k]));
    flat /= static_cast<std::size_t>(batch[k]);
  }
  return "row " + shape_text(index) + ": ";
}

}  // namespace dualpose::python
