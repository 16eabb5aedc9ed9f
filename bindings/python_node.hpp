#pragma once
// The one converter from Python values to the in-memory tree the io readers take, so that a dict
// given to a binding is read by the same code, with the same checks and messages, as a file.
#include <pybind11/pybind11.h>

#include <string>

#include "psofnn/io/yaml.hpp"

namespace psofnn::python {

//! dict -> map (string keys), list / tuple / numpy array -> list, bool and numpy.bool_ -> true /
//! false, int, float and numpy numbers -> the number (written exactly), str -> text, None -> null.
//! Anything else throws InvalidInputError naming `where`.
YAML::Node to_node(const pybind11::handle& value, const std::string& where);

//! to_node(value) wrapped as the key `where` of a reader ("" for a file's top level).
io::Key to_key(const pybind11::handle& value, const std::string& where);

}  // namespace psofnn::python
