#pragma once
// The record of a PSO search that PsoResult and Plan both carry, bound once: same names, same meaning.
#include <pybind11/pybind11.h>

#include "numpy.hpp"

namespace psofnn::python {

// record(t): the PsoResult that t carries (t itself for a PsoResult).
template <typename T, typename Record>
void def_search_record(pybind11::class_<T>& c, Record record) {
  c.def_property_readonly("history", [record](const T& t) { return to_array(record(t).history); },
                          "best cost after each iteration")
      .def_property_readonly("evaluations", [record](const T& t) { return record(t).evaluations; },
                             "objective calls made")
      .def_property_readonly("iterations", [record](const T& t) { return record(t).iterations; }, "iterations done")
      .def_property_readonly("converged_iteration", [record](const T& t) { return record(t).converged_iteration; },
                             "first iteration (1-based) whose best is within 1 % of the final best");
}

}  // namespace psofnn::python
