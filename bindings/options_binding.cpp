#include "options_binding.hpp"

#include "python_node.hpp"
#include "psofnn/io/loop_config.hpp"

namespace py = pybind11;

namespace psofnn::python {

LoopOptions loop_key_from(const char* key, const py::object& value, int dof) {
  YAML::Node options(YAML::NodeType::Map);
  options[key] = to_node(value, key);
  return io::read_loop_options(io::Key(options, ""), dof);
}

void set_keywords(py::object self, const py::kwargs& kwargs) {
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    if (!py::hasattr(self, name.c_str()) || name.rfind("_", 0) == 0) {
      throw InvalidInputError(std::string(py::str(py::type::of(self).attr("__name__"))) + ": unknown option '" + name + "'");
    }
    self.attr(name.c_str()) = value;
  }
}

std::string properties_repr(const py::object& self) {
  const py::object property = py::module_::import("builtins").attr("property");
  std::string out = py::str(py::type::of(self).attr("__name__"));
  const char* separator = "(";
  for (const auto& [name, value] : py::dict(py::type::of(self).attr("__dict__"))) {
    if (!py::isinstance(value, property)) continue;
    const std::string key = py::str(name);
    out += separator + key + "=" + std::string(py::repr(self.attr(key.c_str())));
    separator = ", ";
  }
  return out + ")";
}

std::optional<VectorJ> optional_vector(const VectorJ& v) {
  if (v.size() == 0) return std::nullopt;
  return v;
}

VectorJ vector_from(const std::optional<Eigen::VectorXd>& v, const std::string& name) {
  if (!v) return VectorJ();
  require(v->size() >= 1 && v->size() <= kMaxDof, name, "must have 1 to 12 entries (one per joint)",
          static_cast<double>(v->size()));
  return *v;
}

py::list torques_list(const std::vector<TorqueDisturbance>& torques) {
  py::list out;
  for (const TorqueDisturbance& t : torques) {
    py::dict d;
    d["type"] = name_of(kDisturbanceKindNames, t.kind);
    d["amplitude"] = t.amplitude;
    d["frequency_hz"] = t.frequency_hz;
    d["phase"] = t.phase;
    d["joint"] = t.joint < 0 ? py::object(py::str("all")) : py::object(py::int_(t.joint));
    d["start"] = t.start;
    d["stop"] = t.stop;
    d["side"] = name_of(kDisturbanceSideNames, t.side);
    out.append(d);
  }
  return out;
}

DisturbanceOptions disturbances_from(const py::object& value, int dof) {
  return loop_key_from("disturbances", value, dof).disturbances;
}

}  // namespace psofnn::python
