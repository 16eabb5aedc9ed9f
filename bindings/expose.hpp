#pragma once
// One function per concept header; module.cpp calls them in dependency order.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <string>
#include <variant>

#include <string>
#include <vector>

namespace psofnn::python {
//! A file path from Python: a str (kept as given, so the file reader names a NUL byte) or any
//! os.PathLike (pathlib.Path).
using Path = std::variant<std::string, std::filesystem::path>;
//! The path as the io layer's readers and writers take it.
inline std::string path_string(const Path& path) {
  return std::visit([](const auto& p) { return std::string(p); }, path);
}
//! The robot preset folders the package searches: `first`, $PSOFNN_DATA_DIR, the package's data/.
std::vector<std::string> preset_dirs(const std::vector<std::string>& first);
//! warnings.warn(message, psofnn.<category>) for the Python line that called into the module;
//! raises (error_already_set) when the warning filters turn it into an error.
void warn(const char* category, const std::string& message);
void expose_common(pybind11::module_& m);
void expose_robot(pybind11::module_& m);
void expose_trajectory(pybind11::module_& m);
void expose_planner(pybind11::module_& m);
void expose_control(pybind11::module_& m);
void expose_fnn(pybind11::module_& m);
void expose_pso(pybind11::module_& m);
}  // namespace psofnn::python
