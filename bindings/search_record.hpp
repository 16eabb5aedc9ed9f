#pragma once
// The record of a PSO search that PsoResult and Plan both carry, bound once: same names, same meaning.
#include <pybind11/pybind11.h>

#include "numpy.hpp"

namespace psofnn::python {

template <typename T>
void def_search_record(pybind11::class_<T>& c) {
  c.def_property_readonly("history", [](const T& r) { return to_array(r.history); }, "best cost after each iteration")
      .def_readonly("evaluations", &T::evaluations, "objective calls made")
      .def_readonly("iterations", &T::iterations, "iterations done")
      .def_readonly("converged_iteration", &T::converged_iteration,
                    "first iteration (1-based) whose best is within 1 % of the final best");
}

}  // namespace psofnn::python
