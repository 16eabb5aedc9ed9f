#include "python_node.hpp"

namespace py = pybind11;

namespace psofnn::python {

namespace {

constexpr int kMaxNesting = 64;

YAML::Node convert(const py::handle& value, const std::string& where, int depth) {
  if (depth > kMaxNesting) {
    throw InvalidInputError(where + ": nested deeper than " + std::to_string(kMaxNesting) + " levels");
  }
  const py::module_ numpy = py::module_::import("numpy");
  if (value.is_none()) return YAML::Node(YAML::NodeType::Null);
  if (py::isinstance<py::bool_>(value) || py::isinstance(value, numpy.attr("bool_"))) {
    return YAML::Node(value.cast<bool>() ? "true" : "false");
  }
  if (py::isinstance<py::int_>(value) || py::isinstance(value, numpy.attr("integer"))) {
    return YAML::Node(py::str(py::int_(py::reinterpret_borrow<py::object>(value))).cast<std::string>());
  }
  if (py::isinstance<py::float_>(value) || py::isinstance(value, numpy.attr("floating"))) {
    return io::number_node(value.cast<double>());
  }
  if (py::isinstance<py::str>(value)) return YAML::Node(value.cast<std::string>());
  if (py::isinstance(value, numpy.attr("ndarray"))) return convert(value.attr("tolist")(), where, depth);
  if (py::isinstance<py::dict>(value)) {
    YAML::Node map(YAML::NodeType::Map);
    for (const auto& [key, item] : py::reinterpret_borrow<py::dict>(value)) {
      if (!py::isinstance<py::str>(key)) {
        throw InvalidInputError((where.empty() ? std::string("<top level>") : where) + ": keys must be strings, got " +
                                py::repr(key).cast<std::string>());
      }
      const std::string name = key.cast<std::string>();
      map[name] = convert(item, where.empty() ? name : where + "." + name, depth + 1);
    }
    return map;
  }
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    YAML::Node list(YAML::NodeType::Sequence);
    std::size_t i = 0;
    for (const auto& item : value) list.push_back(convert(item, where + "[" + std::to_string(i++) + "]", depth + 1));
    return list;
  }
  throw InvalidInputError((where.empty() ? std::string("<top level>") : where) + ": a value of type " +
                          py::type::of(value).attr("__name__").cast<std::string>() +
                          " is not a number, string, list or dict");
}

}  // namespace

YAML::Node to_node(const py::handle& value, const std::string& where) { return convert(value, where, 0); }

io::Key to_key(const py::handle& value, const std::string& where) { return io::Key(to_node(value, where), where); }

}  // namespace psofnn::python
