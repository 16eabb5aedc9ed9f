#pragma once
// The numpy side of every binding: the array type the bindings take, copies of C++ vectors into
// new arrays, row-major views of 2-D arrays, per-row results stacked into one array, and dicts of
// a struct's named fields.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <algorithm>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "psofnn/common.hpp"

namespace psofnn::python {

//! What bindings take for an array: float64, C order (a list or another dtype is converted).
using DoubleArray = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;
//! The memory layout of a C-order 2-D numpy array.
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

//! A new 1-D array holding a copy of v.
pybind11::array_t<double> to_array(const Eigen::Ref<const Eigen::VectorXd>& v);
pybind11::array_t<double> to_array(const std::vector<double>& values);

//! The 2-D array a as a row-major matrix, without a copy (a must be 2-D).
Eigen::Map<const RowMatrix> rows_of(const DoubleArray& a);

//! A 1-D joint vector of length n from Python, checked for size and finiteness.
VectorJ joint_vector(const DoubleArray& array, int n, const std::string& name);
//! As joint_vector, checked for size only: NaN and inf pass (an encoder's failed values).
VectorJ joint_values(const DoubleArray& array, int n, const std::string& name);

//! f(i) for i < count, each result r x c (c = 0: a vector of r; r = 0 too: a number), written
//! straight into one array of shape (count, r, c) without the zero sizes; without `batched` the
//! leading count is left out too (count is then 1). count may be 0.
template <typename F>
pybind11::array stack(Eigen::Index count, bool batched, Eigen::Index r, Eigen::Index c, F&& f) {
  std::vector<pybind11::ssize_t> shape;
  if (batched) shape.push_back(static_cast<pybind11::ssize_t>(count));
  if (r > 0) shape.push_back(static_cast<pybind11::ssize_t>(r));
  if (c > 0) shape.push_back(static_cast<pybind11::ssize_t>(c));
  pybind11::array_t<double> result(shape);
  const Eigen::Index rows = std::max<Eigen::Index>(r, 1), cols = std::max<Eigen::Index>(c, 1);
  double* dst = result.mutable_data();
  for (Eigen::Index i = 0; i < count; ++i) {
    Eigen::Map<RowMatrix> item(dst + i * rows * cols, rows, cols);
    if constexpr (std::is_arithmetic_v<std::decay_t<decltype(f(i))>>) {
      item(0, 0) = f(i);
    } else {
      item = f(i);
    }
  }
  return std::move(result);
}

//! A field of T and its name in Python.
template <typename T, typename V>
using Field = std::pair<const char*, V T::*>;

//! {name: object.*field} for every field of the table.
template <typename T, typename V, std::size_t N>
pybind11::dict fields_dict(const T& object, const Field<T, V> (&fields)[N]) {
  pybind11::dict d;
  for (const auto& [name, field] : fields) d[name] = object.*field;
  return d;
}

}  // namespace psofnn::python
