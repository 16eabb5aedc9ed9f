#pragma once
// Metrics of docs/design.md §6 as the Python dict that pf.evaluate, ControlLoop.evaluate and Plan share.
#include <pybind11/pybind11.h>

#include "psofnn/control/metrics.hpp"

namespace psofnn::python {
pybind11::dict metrics_dict(const Metrics& m);
}  // namespace psofnn::python
