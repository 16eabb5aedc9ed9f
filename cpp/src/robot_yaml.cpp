// Robot file (docs/design.md §4) reading and writing.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "psofnn/robot_model.hpp"

namespace psofnn {

namespace {

const std::set<std::string> kTopKeys = {"name", "convention", "gravity", "tool", "links"};
const std::set<std::string> kLinkKeys = {"name", "type", "a", "alpha", "d", "theta", "mass", "com", "inertia",
                                         "q_min", "q_max", "qd_max", "qdd_max", "jerk_max", "tau_max",
                                         "stiffness", "damping", "rotor_inertia"};

void reject_unknown(const YAML::Node& node, const std::set<std::string>& known, const std::string& where) {
  for (const auto& item : node) {
    const std::string key = item.first.as<std::string>();
    if (!known.count(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InvalidInputError(where + key + ": unknown key (known: " + list + ")");
    }
  }
}

double read_number(const YAML::Node& node, const std::string& where) {
  if (!node.IsScalar()) throw InvalidInputError(where + ": must be a number");
  const std::string text = node.Scalar();
  // YAML spells infinity .inf; accept the plain spellings too.
  if (text == "inf" || text == ".inf" || text == "+inf" || text == "Infinity") return std::numeric_limits<double>::infinity();
  if (text == "-inf" || text == "-.inf" || text == "-Infinity") return -std::numeric_limits<double>::infinity();
  if (text == "nan" || text == ".nan" || text == "NaN") return std::numeric_limits<double>::quiet_NaN();
  try {
    return node.as<double>();
  } catch (const YAML::Exception&) {
    throw InvalidInputError(where + ": must be a number, got '" + text + "'");
  }
}

double read_optional(const YAML::Node& map, const std::string& key, double fallback, const std::string& where) {
  const YAML::Node node = map[key];
  return node ? read_number(node, where + key) : fallback;
}

double read_required(const YAML::Node& map, const std::string& key, const std::string& where) {
  const YAML::Node node = map[key];
  if (!node) throw InvalidInputError(where + key + ": missing required key");
  return read_number(node, where + key);
}

Eigen::Vector3d read_vector3(const YAML::Node& node, const std::string& where) {
  if (!node.IsSequence() || node.size() != 3) {
    throw InvalidInputError(where + ": must be a list of 3 numbers, got " +
                            (node.IsSequence() ? std::to_string(node.size()) + " entries" : "a non-list"));
  }
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v(i) = read_number(node[i], where + "[" + std::to_string(i) + "]");
  return v;
}

Eigen::Matrix3d read_matrix3(const YAML::Node& node, const std::string& where) {
  if (!node.IsSequence() || node.size() != 3) {
    throw InvalidInputError(where + ": must be a 3x3 nested list, got " +
                            (node.IsSequence() ? std::to_string(node.size()) + " rows" : "a non-list"));
  }
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i) m.row(i) = read_vector3(node[i], where + "[" + std::to_string(i) + "]").transpose();
  return m;
}

LinkSpec read_link(const YAML::Node& node, std::size_t index) {
  const std::string where = "links[" + std::to_string(index) + "].";
  if (!node.IsMap()) throw InvalidInputError("links[" + std::to_string(index) + "]: must be a mapping");
  reject_unknown(node, kLinkKeys, where);
  LinkSpec link;
  if (node["name"]) link.name = node["name"].as<std::string>();
  if (node["type"]) {
    const std::string type = node["type"].as<std::string>();
    if (type == "revolute") {
      link.dh.type = JointType::Revolute;
    } else if (type == "prismatic") {
      link.dh.type = JointType::Prismatic;
    } else {
      throw InvalidInputError(where + "type: unknown joint type '" + type + "' (revolute or prismatic)");
    }
  }
  link.dh.a = read_required(node, "a", where);
  link.dh.alpha = read_required(node, "alpha", where);
  link.dh.d = read_required(node, "d", where);
  link.dh.theta = read_optional(node, "theta", 0.0, where);
  link.inertia.mass = read_required(node, "mass", where);
  if (!node["com"]) throw InvalidInputError(where + "com: missing required key");
  link.inertia.com = read_vector3(node["com"], where + "com");
  if (!node["inertia"]) throw InvalidInputError(where + "inertia: missing required key");
  link.inertia.inertia = read_matrix3(node["inertia"], where + "inertia");
  JointLimits& lim = link.limits;
  lim.q_min = read_optional(node, "q_min", lim.q_min, where);
  lim.q_max = read_optional(node, "q_max", lim.q_max, where);
  lim.qd_max = read_optional(node, "qd_max", lim.qd_max, where);
  lim.qdd_max = read_optional(node, "qdd_max", lim.qdd_max, where);
  lim.jerk_max = read_optional(node, "jerk_max", lim.jerk_max, where);
  lim.tau_max = read_optional(node, "tau_max", lim.tau_max, where);
  JointFlexibility& flex = link.flexibility;
  flex.stiffness = read_optional(node, "stiffness", 0.0, where);
  flex.damping = read_optional(node, "damping", 0.0, where);
  flex.rotor_inertia = read_optional(node, "rotor_inertia", 0.0, where);
  return link;
}

RobotModel read_robot(const YAML::Node& root) {
  if (!root.IsMap()) throw InvalidInputError("robot file: the top level must be a mapping");
  reject_unknown(root, kTopKeys, "");
  const std::string name = root["name"] ? root["name"].as<std::string>() : std::string("robot");
  DhConvention convention = DhConvention::Standard;
  if (root["convention"]) {
    const std::string c = root["convention"].as<std::string>();
    if (c == "modified") {
      convention = DhConvention::Modified;
    } else if (c != "standard") {
      throw InvalidInputError("convention: unknown DH convention '" + c + "' (standard or modified)");
    }
  }
  const Eigen::Vector3d gravity = root["gravity"] ? read_vector3(root["gravity"], "gravity") : Eigen::Vector3d(0, 0, -9.81);
  const Eigen::Vector3d tool = root["tool"] ? read_vector3(root["tool"], "tool") : Eigen::Vector3d::Zero();
  const YAML::Node links = root["links"];
  if (!links) throw InvalidInputError("links: missing required key");
  if (!links.IsSequence()) throw InvalidInputError("links: must be a list of link mappings");
  std::vector<LinkSpec> specs;
  for (std::size_t i = 0; i < links.size(); ++i) specs.push_back(read_link(links[i], i));
  return RobotModel::from_dh(name, convention, specs, gravity, tool);
}

void emit_number(YAML::Emitter& out, double v) {
  if (std::isinf(v)) {
    out << (v > 0 ? ".inf" : "-.inf");
  } else {
    out << v;
  }
}

void emit_vector(YAML::Emitter& out, const Eigen::Vector3d& v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i) emit_number(out, v(i));
  out << YAML::EndSeq;
}

}  // namespace

RobotModel RobotModel::from_yaml_string(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InvalidInputError(source + ": not valid YAML: " + e.what());
  }
  try {
    return read_robot(root);
  } catch (const InvalidInputError& e) {
    throw InvalidInputError(source + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw InvalidInputError(source + ": " + e.what());
  }
}

RobotModel RobotModel::from_yaml_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidInputError("robot file '" + path + "': cannot be opened");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return from_yaml_string(buffer.str(), path);
}

std::string RobotModel::to_yaml() const {
  if (!has_dh_) throw FailureError("robot '" + name_ + "': only DH-built robots can be written as a robot file");
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << name_;
  out << YAML::Key << "convention" << YAML::Value << (convention_ == DhConvention::Standard ? "standard" : "modified");
  out << YAML::Key << "gravity" << YAML::Value;
  emit_vector(out, gravity_);
  out << YAML::Key << "tool" << YAML::Value;
  emit_vector(out, tool_);
  out << YAML::Key << "links" << YAML::Value << YAML::BeginSeq;
  for (const LinkSpec& l : links_) {
    out << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << l.name;
    out << YAML::Key << "type" << YAML::Value << (l.dh.type == JointType::Revolute ? "revolute" : "prismatic");
    const std::pair<const char*, double> numbers[] = {
        {"a", l.dh.a}, {"alpha", l.dh.alpha}, {"d", l.dh.d}, {"theta", l.dh.theta}, {"mass", l.inertia.mass}};
    for (const auto& [key, value] : numbers) {
      out << YAML::Key << key << YAML::Value;
      emit_number(out, value);
    }
    out << YAML::Key << "com" << YAML::Value;
    emit_vector(out, l.inertia.com);
    out << YAML::Key << "inertia" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int r = 0; r < 3; ++r) emit_vector(out, l.inertia.inertia.row(r).transpose());
    out << YAML::EndSeq;
    const std::pair<const char*, double> limits[] = {
        {"q_min", l.limits.q_min}, {"q_max", l.limits.q_max}, {"qd_max", l.limits.qd_max},
        {"qdd_max", l.limits.qdd_max}, {"jerk_max", l.limits.jerk_max}, {"tau_max", l.limits.tau_max}};
    for (const auto& [key, value] : limits) {
      if (std::isinf(value)) continue;
      out << YAML::Key << key << YAML::Value;
      emit_number(out, value);
    }
    if (l.flexibility.is_flexible()) {
      out << YAML::Key << "stiffness" << YAML::Value << l.flexibility.stiffness;
      out << YAML::Key << "damping" << YAML::Value << l.flexibility.damping;
      out << YAML::Key << "rotor_inertia" << YAML::Value << l.flexibility.rotor_inertia;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace psofnn
