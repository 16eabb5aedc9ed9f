// Robot file reading and writing, and URDF import.
#include "psofnn/io/robot_file.hpp"

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <map>
#include <set>

namespace psofnn::io {

namespace {

Eigen::Matrix3d read_matrix3(const Key& key) {
  key.sequence();
  if (key.size() != 3) key.fail("must be a 3x3 nested list, got " + std::to_string(key.size()) + " rows");
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i) m.row(i) = key.at(i).numbers(3).transpose();
  return m;
}

constexpr std::string_view kLimitKeys[] = {"q_min", "q_max", "qd_max", "qdd_max", "jerk_max", "tau_max"};
constexpr double JointLimits::*kLimitMembers[] = {&JointLimits::q_min,   &JointLimits::q_max,    &JointLimits::qd_max,
                                                  &JointLimits::qdd_max, &JointLimits::jerk_max, &JointLimits::tau_max};
constexpr std::string_view kFlexibilityKeys[] = {"stiffness", "damping", "rotor_inertia"};
constexpr double JointFlexibility::*kFlexibilityMembers[] = {
    &JointFlexibility::stiffness, &JointFlexibility::damping, &JointFlexibility::rotor_inertia};

// The keys of one link entry: its own, then the limits and the flexibility every form shares.
std::vector<std::string_view> link_keys(std::vector<std::string_view> own) {
  own.insert(own.end(), std::begin(kLimitKeys), std::end(kLimitKeys));
  own.insert(own.end(), std::begin(kFlexibilityKeys), std::end(kFlexibilityKeys));
  return own;
}

// Limits and flexibility present in the entry replace those of `link`.
void read_limits_and_flexibility(const Key& key, LinkSpec& link) {
  for (std::size_t i = 0; i < std::size(kLimitKeys); ++i) {
    link.limits.*kLimitMembers[i] = key.number_or(kLimitKeys[i], link.limits.*kLimitMembers[i]);
  }
  for (std::size_t i = 0; i < std::size(kFlexibilityKeys); ++i) {
    link.flexibility.*kFlexibilityMembers[i] = key.number_or(kFlexibilityKeys[i], link.flexibility.*kFlexibilityMembers[i]);
  }
}

void read_inertia(const Key& key, LinkSpec& link) {
  link.inertia.mass = key.required("mass").number();
  link.inertia.com = key.required("com").numbers(3);
  link.inertia.inertia = read_matrix3(key.required("inertia"));
}

LinkSpec read_dh_link(const Key& key) {
  key.map(link_keys({"name", "type", "a", "alpha", "d", "theta", "mass", "com", "inertia"}));
  LinkSpec link;
  if (key.has("name")) link.name = key["name"].text();
  if (key.has("type")) link.dh.type = key["type"].choice(kJointTypeNames);
  link.dh.a = key.required("a").number();
  link.dh.alpha = key.required("alpha").number();
  link.dh.d = key.required("d").number();
  link.dh.theta = key.number_or("theta", 0.0);
  read_inertia(key, link);
  read_limits_and_flexibility(key, link);
  return link;
}

// A link placed by its joint frame (the form write_robot gives every model not built from DH rows).
LinkSpec read_framed_link(const Key& key, JointGeometry& geometry) {
  key.map(link_keys({"name", "joint", "mass", "com", "inertia"}));
  LinkSpec link;
  if (key.has("name")) link.name = key["name"].text();
  const Key joint = key.required("joint");
  joint.map({"type", "pre_rotation", "pre_translation", "post_rotation", "post_translation", "offset"});
  if (joint.has("type")) geometry.type = joint["type"].choice(kJointTypeNames);
  link.dh.type = geometry.type;
  geometry.pre_rotation = read_matrix3(joint.required("pre_rotation"));
  geometry.pre_translation = joint.required("pre_translation").numbers(3);
  geometry.post_rotation = joint.has("post_rotation") ? read_matrix3(joint["post_rotation"]) : Eigen::Matrix3d::Identity();
  geometry.post_translation = joint.has("post_translation") ? Eigen::Vector3d(joint["post_translation"].numbers(3))
                                                            : Eigen::Vector3d::Zero();
  geometry.offset = joint.number_or("offset", 0.0);
  read_inertia(key, link);
  read_limits_and_flexibility(key, link);
  return link;
}

YAML::Node vector3_node(const Eigen::Vector3d& v) { return list_node(v); }

YAML::Node matrix3_node(const Eigen::Matrix3d& m) {
  YAML::Node rows(YAML::NodeType::Sequence);
  for (int r = 0; r < 3; ++r) rows.push_back(vector3_node(m.row(r).transpose()));
  rows.SetStyle(YAML::EmitterStyle::Flow);
  return rows;
}

// The links list of a robot file; at most kMaxDof entries.
Key links_of(const Key& key) {
  const Key links = key.required("links");
  links.sequence();
  if (links.size() > static_cast<std::size_t>(kMaxDof)) {
    links.fail("at most " + std::to_string(kMaxDof) + " joints are supported, got " + std::to_string(links.size()));
  }
  return links;
}

std::string name_or(const Key& key, const std::string& fallback) { return key.has("name") ? key["name"].text() : fallback; }
Eigen::Vector3d gravity_of(const Key& key) {
  return key.has("gravity") ? Eigen::Vector3d(key["gravity"].numbers(3)) : Eigen::Vector3d(0, 0, -9.81);
}

// `urdf: path` (relative to base_dir), `base`, `tip`, and per-link overlays of limits and flexibility.
RobotModel read_urdf_robot(const Key& key, const std::string& base_dir, std::vector<std::string>* dropped) {
  key.map({"name", "gravity", "tool", "urdf", "base", "tip", "links"});
  const std::string file = key["urdf"].text();
  std::filesystem::path path(file);
  if (path.is_relative() && !base_dir.empty()) path = std::filesystem::path(base_dir) / path;
  const std::string base = key.required("base").text(), tip = key.required("tip").text();
  const RobotModel urdf = located(key["urdf"].path(), [&] { return load_urdf(path.string(), base, tip, dropped); });
  std::vector<LinkSpec> links = urdf.links();
  if (key.has("links")) {
    const Key overlays = links_of(key);
    if (overlays.size() != links.size()) {
      overlays.fail("must hold one entry per movable joint of the URDF chain (" + std::to_string(links.size()) +
                    "), got " + std::to_string(overlays.size()));
    }
    for (std::size_t i = 0; i < links.size(); ++i) {
      const Key overlay = overlays.at(i);
      overlay.map(link_keys({"name"}));
      if (overlay.has("name") && overlay["name"].text() != links[i].name) {
        overlay["name"].fail("the URDF chain's link " + std::to_string(i) + " is '" + printable(links[i].name) + "'");
      }
      read_limits_and_flexibility(overlay, links[i]);
    }
  }
  const Eigen::Vector3d tool = key.has("tool") ? Eigen::Vector3d(key["tool"].numbers(3)) : urdf.tool();
  return RobotModel::from_joints(name_or(key, urdf.name()), urdf.joints(), links, tool, gravity_of(key));
}

RobotModel read_listed_robot(const Key& key) {
  key.map({"name", "convention", "gravity", "tool", "links"});
  const std::string name = name_or(key, "robot");
  const Eigen::Vector3d gravity = gravity_of(key);
  const Eigen::Vector3d tool = key.has("tool") ? Eigen::Vector3d(key["tool"].numbers(3)) : Eigen::Vector3d::Zero();
  const Key links = links_of(key);
  const bool framed = links.size() > 0 && links.at(0).is_map() && links.at(0).has("joint");
  if (framed && key.has("convention")) key["convention"].fail("applies to DH rows only, and these links give joint frames");
  std::vector<LinkSpec> specs;
  std::vector<JointGeometry> joints(links.size());
  for (std::size_t i = 0; i < links.size(); ++i) {
    specs.push_back(framed ? read_framed_link(links.at(i), joints[i]) : read_dh_link(links.at(i)));
  }
  if (framed) return RobotModel::from_joints(name, joints, specs, tool, gravity);
  const DhConvention convention = key.has("convention") ? key["convention"].choice(kDhConventionNames) : DhConvention::Standard;
  return RobotModel::from_dh(name, convention, specs, gravity, tool);
}

}  // namespace

RobotModel read_robot(const Key& key, const std::string& base_dir, std::vector<std::string>* dropped) {
  const auto read = [&] { return key.has("urdf") ? read_urdf_robot(key, base_dir, dropped) : read_listed_robot(key); };
  if (key.path().empty()) return read();
  return located(key.path(), read);
}

RobotModel parse_robot(std::string_view text, std::string_view source, const std::string& base_dir,
                       std::vector<std::string>* dropped) {
  const std::string_view start = text.substr(std::min(text.find_first_not_of(" \t\r\n"), text.size()));
  if (start.substr(0, 5) == "<?xml" || start.substr(0, 7) == "<robot ") {
    throw InvalidInputError(printable(source) +
                            ": this is a URDF, not a robot file; a robot file refers to it with the keys urdf (its "
                            "path), base and tip (docs/file-formats.md)");
  }
  const YAML::Node root = parse_yaml(text, source);
  return located(printable(source), [&] { return read_robot(Key(root, ""), base_dir, dropped); });
}

RobotModel load_robot(const std::string& path, std::vector<std::string>* dropped) {
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return parse_robot(read_file(path, "robot file"), path, dir.empty() ? "." : dir, dropped);
}

namespace {

// The limits that are finite and, on a flexible joint, its flexibility.
void write_limits_and_flexibility(const LinkSpec& l, YAML::Node& link) {
  for (std::size_t i = 0; i < std::size(kLimitKeys); ++i) {
    const double value = l.limits.*kLimitMembers[i];
    if (!std::isinf(value)) link[std::string(kLimitKeys[i])] = number_node(value);
  }
  if (!l.flexibility.is_flexible()) return;
  for (std::size_t i = 0; i < std::size(kFlexibilityKeys); ++i) {
    link[std::string(kFlexibilityKeys[i])] = number_node(l.flexibility.*kFlexibilityMembers[i]);
  }
}

YAML::Node joint_node(const JointGeometry& g) {
  YAML::Node joint(YAML::NodeType::Map);
  joint["type"] = name_of(kJointTypeNames, g.type);
  joint["pre_rotation"] = matrix3_node(g.pre_rotation);
  joint["pre_translation"] = vector3_node(g.pre_translation);
  joint["post_rotation"] = matrix3_node(g.post_rotation);
  joint["post_translation"] = vector3_node(g.post_translation);
  joint["offset"] = number_node(g.offset);
  return joint;
}

}  // namespace

YAML::Node write_robot(const RobotModel& model) {
  YAML::Node root(YAML::NodeType::Map);
  root["name"] = model.name();
  if (model.has_dh()) root["convention"] = name_of(kDhConventionNames, model.convention());
  root["gravity"] = vector3_node(model.gravity());
  root["tool"] = vector3_node(model.tool());
  YAML::Node links(YAML::NodeType::Sequence);
  for (int i = 0; i < model.dof(); ++i) {
    const LinkSpec& l = model.links()[i];
    YAML::Node link(YAML::NodeType::Map);
    link["name"] = l.name;
    if (model.has_dh()) {
      link["type"] = name_of(kJointTypeNames, l.dh.type);
      link["a"] = number_node(l.dh.a);
      link["alpha"] = number_node(l.dh.alpha);
      link["d"] = number_node(l.dh.d);
      link["theta"] = number_node(l.dh.theta);
    } else {
      link["joint"] = joint_node(model.joints()[i]);
    }
    link["mass"] = number_node(l.inertia.mass);
    link["com"] = vector3_node(l.inertia.com);
    link["inertia"] = matrix3_node(l.inertia.inertia);
    write_limits_and_flexibility(l, link);
    links.push_back(link);
  }
  root["links"] = links;
  return root;
}

std::string robot_to_yaml(const RobotModel& model) { return emit_yaml(write_robot(model)); }

// ---- URDF ---------------------------------------------------------------------------------------

namespace {

Eigen::Isometry3d to_eigen(const urdf::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

// Rotation taking the local z axis onto `axis` (unit), so every joint turns about its own z.
Eigen::Matrix3d align_z(const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
}

// Rigid body as mass, centre of mass and inertia about it, all in one frame.
struct Body {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();

  // A massless body still carries its rotational inertia (a flange or a rotor, for instance).
  void add(const Body& other) {
    const double total = mass + other.mass;
    if (!(total > 0.0)) {
      inertia += other.inertia;
      return;
    }
    const Eigen::Vector3d c = (mass * com + other.mass * other.com) / total;
    auto shift = [](double m, const Eigen::Vector3d& r) {
      return m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    };
    inertia = inertia + shift(mass, com - c) + other.inertia + shift(other.mass, other.com - c);
    com = c;
    mass = total;
  }
};

// The link's own inertial, expressed in `frame_from_link` coordinates.
Body link_body(const urdf::Link& link, const Eigen::Isometry3d& frame_from_link, const std::string& where) {
  Body body;
  if (!link.inertial) return body;
  const urdf::Inertial& in = *link.inertial;
  if (!std::isfinite(in.mass) || in.mass < 0.0) {
    throw InvalidInputError(where + ": link '" + printable(link.name) + "' <mass>: must be finite and >= 0, got " +
                            format_value(in.mass));
  }
  const double values[] = {in.ixx, in.ixy, in.ixz, in.iyy, in.iyz, in.izz};
  for (double v : values) {
    if (!std::isfinite(v)) {
      throw InvalidInputError(where + ": link '" + printable(link.name) + "' <inertia>: must be finite, got " +
                              format_value(v));
    }
  }
  const Eigen::Isometry3d t = frame_from_link * to_eigen(in.origin);
  if (!t.matrix().allFinite()) {
    throw InvalidInputError(where + ": link '" + printable(link.name) + "' <inertial><origin>: must be finite");
  }
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  body.mass = in.mass;
  body.com = t.translation();
  body.inertia = t.linear() * I * t.linear().transpose();
  return body;
}

// Deepest element nesting of an XML text (comments, declarations, CDATA and quoted attribute
// values skipped), so that a hostile file cannot exhaust the XML parser's stack.
int xml_depth(std::string_view xml) {
  int depth = 0, deepest = 0;
  for (std::size_t i = 0; i < xml.size(); ++i) {
    if (xml[i] != '<') continue;
    const auto skip_to = [&](std::string_view end) {
      const std::size_t at = xml.find(end, i);
      i = at == std::string_view::npos ? xml.size() : at + end.size() - 1;
    };
    const std::string_view rest = xml.substr(i);
    if (rest.substr(0, 4) == "<!--") {
      skip_to("-->");
    } else if (rest.substr(0, 9) == "<![CDATA[") {
      skip_to("]]>");
    } else if (rest.substr(0, 2) == "<?" || rest.substr(0, 2) == "<!") {
      skip_to(">");
    } else if (rest.substr(0, 2) == "</") {
      --depth;
      skip_to(">");
    } else {
      char quote = 0;
      std::size_t k = i + 1;
      for (; k < xml.size(); ++k) {
        if (quote) {
          if (xml[k] == quote) quote = 0;
        } else if (xml[k] == '"' || xml[k] == '\'') {
          quote = xml[k];
        } else if (xml[k] == '>') {
          break;
        }
      }
      const bool self_closing = k < xml.size() && xml[k - 1] == '/';
      if (!self_closing) deepest = std::max(deepest, ++depth);
      i = k;
    }
  }
  return deepest;
}

// Fails for a link reached by two joints and for a joint chain that loops back on itself.
void require_tree(const urdf::ModelInterface& model, const std::string& where) {
  std::map<std::string, std::string> parent_joint;
  for (const auto& [name, joint] : model.joints_) {
    if (!joint) continue;
    const auto [it, fresh] = parent_joint.emplace(joint->child_link_name, name);
    if (!fresh) {
      throw InvalidInputError(where + ": link '" + printable(joint->child_link_name) + "' has two parents (joints '" +
                              printable(it->second) + "' and '" + printable(name) + "')");
    }
    if (joint->child_link_name == joint->parent_link_name) {
      throw InvalidInputError(where + ": joint '" + printable(name) + "' has link '" +
                              printable(joint->child_link_name) + "' as both parent and child");
    }
  }
  // Follow parents from every link; a link met again on the current walk closes a cycle.
  std::map<std::string, int> state;  // 1: on the current walk, 2: known to reach a root
  for (const auto& start : parent_joint) {
    std::vector<std::string> walk;
    for (std::string link = start.first;;) {
      int& s = state[link];
      if (s == 2) break;
      if (s == 1) throw InvalidInputError(where + ": the joints form a cycle through link '" + printable(link) + "'");
      s = 1;
      walk.push_back(link);
      const auto up = parent_joint.find(link);
      if (up == parent_joint.end()) break;
      link = model.joints_.at(up->second)->parent_link_name;
    }
    for (const std::string& link : walk) state[link] = 2;
  }
}

// The URDF parser silently drops a link's <inertial> when a value does not parse (a NaN mass, an
// infinite moment), so every <mass> and <inertia> value is checked on the text first.
void require_finite_inertials(std::string_view xml, const std::string& where) {
  const auto link_at = [&](std::size_t pos) {
    const std::size_t at = xml.rfind("<link", pos);
    if (at == std::string_view::npos) return std::string("?");
    const std::size_t name = xml.find("name=", at);
    if (name == std::string_view::npos || name + 6 > xml.size()) return std::string("?");
    const char quote = xml[name + 5];
    const std::size_t end = xml.find(quote, name + 6);
    return printable(xml.substr(name + 6, end == std::string_view::npos ? 0 : end - name - 6));
  };
  const auto attribute = [&](std::string_view element, std::string_view name) -> std::optional<std::string_view> {
    for (std::size_t at = element.find(name); at != std::string_view::npos; at = element.find(name, at + 1)) {
      const std::size_t eq = at + name.size();
      const bool starts = at > 0 && std::isspace(static_cast<unsigned char>(element[at - 1]));
      if (!starts || eq + 1 >= element.size() || element[eq] != '=') continue;
      const char quote = element[eq + 1];
      const std::size_t end = element.find(quote, eq + 2);
      if (end == std::string_view::npos) return std::nullopt;
      return element.substr(eq + 2, end - eq - 2);
    }
    return std::nullopt;
  };
  for (const auto& [tag, names] : {std::pair<std::string_view, std::vector<std::string_view>>{"<mass", {"value"}},
                                   {"<inertia", {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}}}) {
    for (std::size_t at = xml.find(tag); at != std::string_view::npos; at = xml.find(tag, at + 1)) {
      const std::size_t after = at + tag.size();
      if (after < xml.size() && !std::isspace(static_cast<unsigned char>(xml[after])) && xml[after] != '/') continue;
      const std::size_t end = xml.find('>', at);
      const std::string_view element = xml.substr(at, end == std::string_view::npos ? std::string_view::npos : end - at);
      for (std::string_view name : names) {
        const auto text = attribute(element, name);
        if (!text) continue;
        const std::optional<double> value = parse_number(*text);
        const bool mass = tag == "<mass";
        if (!value || !std::isfinite(*value) || (mass && *value < 0.0)) {
          throw InvalidInputError(where + ": link '" + link_at(at) + "' <" + std::string(tag.substr(1)) + " " +
                                  std::string(name) + ">: must be " + (mass ? "finite and >= 0" : "finite") +
                                  ", got '" + printable(*text) + "'");
        }
      }
    }
  }
}

}  // namespace

namespace {

// The links below the chain's moving links that are not on it: each branch's root, then its subtree.
std::vector<std::string> off_chain(const std::vector<urdf::LinkConstSharedPtr>& path) {
  std::set<std::string> on_chain;
  for (const auto& link : path) on_chain.insert(link->name);
  std::vector<urdf::LinkConstSharedPtr> branches;
  for (const auto& link : path) {
    for (const auto& child : link->child_links) {
      if (child && !on_chain.count(child->name)) branches.push_back(child);
    }
  }
  std::vector<std::string> dropped;
  for (const auto& root : branches) {
    std::vector<urdf::LinkConstSharedPtr> subtree{root};  // grows while it is walked
    for (std::size_t i = 0; i < subtree.size(); ++i) {
      dropped.push_back(subtree[i]->name);
      for (const auto& child : subtree[i]->child_links) {
        if (child) subtree.push_back(child);
      }
    }
  }
  return dropped;
}

}  // namespace

RobotModel parse_urdf(std::string_view xml, const std::string& base, const std::string& tip, std::string_view source,
                      std::vector<std::string>* dropped) {
  const std::string where = printable(source);
  if (xml_depth(xml) > kMaxUrdfDepth) {
    throw InvalidInputError(where + ": XML elements nested deeper than " + std::to_string(kMaxUrdfDepth) + " levels");
  }
  require_finite_inertials(xml, where);
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(std::string(xml));
  if (!urdf) throw InvalidInputError(where + ": the URDF does not parse");
  require_tree(*urdf, where);
  if (!urdf->getLink(base)) throw InvalidInputError(where + ": base link '" + printable(base) + "' not found");
  urdf::LinkConstSharedPtr link = urdf->getLink(tip);
  if (!link) throw InvalidInputError(where + ": tip link '" + printable(tip) + "' not found");

  // Walk from the tip up to the base, then replay downwards.
  std::vector<urdf::LinkConstSharedPtr> path;
  while (link && link->name != base) {
    path.push_back(link);
    link = link->getParent();
  }
  if (!link) {
    throw InvalidInputError(where + ": tip link '" + printable(tip) + "' is not connected below base link '" +
                            printable(base) + "'");
  }
  std::reverse(path.begin(), path.end());
  if (dropped) *dropped = off_chain(path);

  std::vector<JointGeometry> joints;
  std::vector<LinkSpec> links;
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();  // fixed offset since the last movable frame
  std::vector<Body> bodies;
  for (const auto& child : path) {
    const urdf::Joint& joint = *child->parent_joint;
    const std::string joint_name = "joint '" + printable(joint.name) + "'";
    const Eigen::Isometry3d origin = to_eigen(joint.parent_to_joint_origin_transform);
    if (!origin.matrix().allFinite()) throw InvalidInputError(where + ": " + joint_name + " <origin>: must be finite");
    if (joint.type == urdf::Joint::FIXED) {
      pending = pending * origin;
      const Body body = link_body(*child, pending, where);
      if (!bodies.empty()) bodies.back().add(body);
      continue;
    }
    JointType type;
    if (joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS) {
      type = JointType::Revolute;
    } else if (joint.type == urdf::Joint::PRISMATIC) {
      type = JointType::Prismatic;
    } else {
      throw InvalidInputError(where + ": " + joint_name +
                              " has an unsupported type (revolute, continuous, prismatic and fixed are supported)");
    }
    if (joints.size() == static_cast<std::size_t>(kMaxDof)) {
      throw InvalidInputError(where + ": more than " + std::to_string(kMaxDof) + " movable joints between '" +
                              printable(base) + "' and '" + printable(tip) + "'");
    }
    Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
    if (!axis.allFinite() || !(axis.norm() > 0.0)) {
      throw InvalidInputError(where + ": " + joint_name + " <axis>: must be a finite, non-zero vector");
    }
    axis.normalize();
    const Eigen::Matrix3d align = align_z(axis);
    const Eigen::Isometry3d pre = pending * origin;
    JointGeometry g;
    g.type = type;
    g.pre_rotation = pre.linear() * align;
    g.pre_translation = pre.translation();
    g.post_rotation = align.transpose();
    joints.push_back(g);

    LinkSpec spec;
    spec.name = child->name;
    spec.dh.type = type;
    if (joint.limits && joint.type != urdf::Joint::CONTINUOUS) {
      spec.limits.q_min = joint.limits->lower;
      spec.limits.q_max = joint.limits->upper;
    }
    if (joint.limits && joint.limits->velocity > 0.0) spec.limits.qd_max = joint.limits->velocity;
    if (joint.limits && joint.limits->effort > 0.0) spec.limits.tau_max = joint.limits->effort;
    links.push_back(spec);
    bodies.push_back(link_body(*child, Eigen::Isometry3d::Identity(), where));
    pending = Eigen::Isometry3d::Identity();
  }
  if (joints.empty()) {
    throw InvalidInputError(where + ": no movable joint between '" + printable(base) + "' and '" + printable(tip) + "'");
  }
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    if (!(bodies[i].mass > 0.0)) {
      throw InvalidInputError(where + ": link '" + printable(links[i].name) +
                              "' has no mass (a missing <inertial> or a zero <mass>, fixed children included)");
    }
    links[i].inertia = LinkInertia{bodies[i].mass, bodies[i].com, bodies[i].inertia};
  }
  // Fixed joints after the last movable one place the tool point (position only).
  return located(where, [&] { return RobotModel::from_joints(urdf->getName(), joints, links, pending.translation()); });
}

RobotModel load_urdf(const std::string& path, const std::string& base, const std::string& tip,
                     std::vector<std::string>* dropped) {
  return parse_urdf(read_file(path, "URDF file"), base, tip, path, dropped);
}

}  // namespace psofnn::io
