#pragma once
// A Python enum made from an enum's one name table, so the Python members follow the C++ names.
#include <pybind11/pybind11.h>

#include <cctype>
#include <string>

#include "psofnn/common.hpp"

namespace psofnn::python {

//! py::enum_ `name` with one member per entry of `names`, upper case ("sensor_nan" -> SENSOR_NAN).
template <typename E, std::size_t N>
pybind11::enum_<E> expose_enum(pybind11::module_& m, const char* name, const char* doc, const Named<E> (&names)[N]) {
  pybind11::enum_<E> e(m, name, doc);
  for (const auto& [text, value] : names) {
    std::string member(text);
    for (char& c : member) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    e.value(member.c_str(), value);
  }
  return e;
}

}  // namespace psofnn::python
