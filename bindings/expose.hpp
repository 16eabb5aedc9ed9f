#pragma once
// One function per concept header; module.cpp calls them in dependency order.
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

namespace psofnn::python {
//! The robot preset folders the package searches: `first`, $PSOFNN_DATA_DIR, the package's data/.
std::vector<std::string> preset_dirs(const std::vector<std::string>& first);
void expose_common(pybind11::module_& m);
void expose_robot(pybind11::module_& m);
void expose_trajectory(pybind11::module_& m);
void expose_planner(pybind11::module_& m);
void expose_control(pybind11::module_& m);
void expose_fnn(pybind11::module_& m);
void expose_pso(pybind11::module_& m);
}  // namespace psofnn::python
