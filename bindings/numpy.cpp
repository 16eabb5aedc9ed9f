#include "numpy.hpp"

namespace py = pybind11;

namespace psofnn::python {

py::array_t<double> to_array(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return py::array_t<double>(v.size(), v.data());
}

py::array_t<double> to_array(const std::vector<double>& values) {
  return py::array_t<double>(static_cast<py::ssize_t>(values.size()), values.data());
}

Eigen::Map<const RowMatrix> rows_of(const DoubleArray& a) { return {a.data(), a.shape(0), a.shape(1)}; }

VectorJ joint_values(const DoubleArray& array, int n, const std::string& name) {
  if (array.ndim() != 1) {
    throw InvalidInputError(name + ": expected a 1-D array of " + std::to_string(n) + " values, got " +
                            std::to_string(array.ndim()) + " dimensions");
  }
  require_size(array.shape(0), n, name);
  VectorJ v(n);
  std::copy(array.data(), array.data() + n, v.data());
  return v;
}

VectorJ joint_vector(const DoubleArray& array, int n, const std::string& name) {
  VectorJ v = joint_values(array, n, name);
  require_finite(v, name);
  return v;
}

}  // namespace psofnn::python
