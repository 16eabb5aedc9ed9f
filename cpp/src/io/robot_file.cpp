// Robot file reading and writing, and URDF import.
#include "psofnn/io/robot_file.hpp"

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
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

LinkSpec read_link(const Key& key) {
  key.map({"name", "type", "a", "alpha", "d", "theta", "mass", "com", "inertia", "q_min", "q_max", "qd_max",
           "qdd_max", "jerk_max", "tau_max", "stiffness", "damping", "rotor_inertia"});
  LinkSpec link;
  if (key.has("name")) link.name = key["name"].text();
  if (key.has("type")) link.dh.type = key["type"].choice(kJointTypeNames);
  link.dh.a = key.required("a").number();
  link.dh.alpha = key.required("alpha").number();
  link.dh.d = key.required("d").number();
  link.dh.theta = key.number_or("theta", 0.0);
  link.inertia.mass = key.required("mass").number();
  link.inertia.com = key.required("com").numbers(3);
  link.inertia.inertia = read_matrix3(key.required("inertia"));
  JointLimits& lim = link.limits;
  lim.q_min = key.number_or("q_min", lim.q_min);
  lim.q_max = key.number_or("q_max", lim.q_max);
  lim.qd_max = key.number_or("qd_max", lim.qd_max);
  lim.qdd_max = key.number_or("qdd_max", lim.qdd_max);
  lim.jerk_max = key.number_or("jerk_max", lim.jerk_max);
  lim.tau_max = key.number_or("tau_max", lim.tau_max);
  JointFlexibility& flex = link.flexibility;
  flex.stiffness = key.number_or("stiffness", 0.0);
  flex.damping = key.number_or("damping", 0.0);
  flex.rotor_inertia = key.number_or("rotor_inertia", 0.0);
  return link;
}

YAML::Node vector3_node(const Eigen::Vector3d& v) { return list_node(v); }

}  // namespace

RobotModel read_robot(const Key& key) {
  key.map({"name", "convention", "gravity", "tool", "links"});
  const std::string name = key.has("name") ? key["name"].text() : std::string("robot");
  const DhConvention convention = key.has("convention") ? key["convention"].choice(kDhConventionNames) : DhConvention::Standard;
  const Eigen::Vector3d gravity = key.has("gravity") ? Eigen::Vector3d(key["gravity"].numbers(3)) : Eigen::Vector3d(0, 0, -9.81);
  const Eigen::Vector3d tool = key.has("tool") ? Eigen::Vector3d(key["tool"].numbers(3)) : Eigen::Vector3d::Zero();
  const Key links = key.required("links");
  links.sequence();
  if (links.size() > static_cast<std::size_t>(kMaxDof)) {
    links.fail("at most " + std::to_string(kMaxDof) + " joints are supported, got " + std::to_string(links.size()));
  }
  std::vector<LinkSpec> specs;
  for (std::size_t i = 0; i < links.size(); ++i) specs.push_back(read_link(links.at(i)));
  if (key.path().empty()) return RobotModel::from_dh(name, convention, specs, gravity, tool);
  return located(key.path(), [&] { return RobotModel::from_dh(name, convention, specs, gravity, tool); });
}

RobotModel parse_robot(std::string_view text, std::string_view source) {
  const YAML::Node root = parse_yaml(text, source);
  return located(printable(source), [&] { return read_robot(Key(root, "")); });
}

RobotModel load_robot(const std::string& path) { return parse_robot(read_file(path, "robot file"), path); }

YAML::Node write_robot(const RobotModel& model) {
  if (!model.has_dh()) {
    throw FailureError("robot '" + printable(model.name()) + "': only DH-built robots can be written as a robot file");
  }
  YAML::Node root(YAML::NodeType::Map);
  root["name"] = model.name();
  root["convention"] = name_of(kDhConventionNames, model.convention());
  root["gravity"] = vector3_node(model.gravity());
  root["tool"] = vector3_node(model.tool());
  YAML::Node links(YAML::NodeType::Sequence);
  for (const LinkSpec& l : model.links()) {
    YAML::Node link(YAML::NodeType::Map);
    link["name"] = l.name;
    link["type"] = name_of(kJointTypeNames, l.dh.type);
    link["a"] = number_node(l.dh.a);
    link["alpha"] = number_node(l.dh.alpha);
    link["d"] = number_node(l.dh.d);
    link["theta"] = number_node(l.dh.theta);
    link["mass"] = number_node(l.inertia.mass);
    link["com"] = vector3_node(l.inertia.com);
    YAML::Node inertia(YAML::NodeType::Sequence);
    for (int r = 0; r < 3; ++r) inertia.push_back(vector3_node(l.inertia.inertia.row(r).transpose()));
    inertia.SetStyle(YAML::EmitterStyle::Flow);
    link["inertia"] = inertia;
    const std::pair<const char*, double> limits[] = {
        {"q_min", l.limits.q_min},     {"q_max", l.limits.q_max},       {"qd_max", l.limits.qd_max},
        {"qdd_max", l.limits.qdd_max}, {"jerk_max", l.limits.jerk_max}, {"tau_max", l.limits.tau_max}};
    for (const auto& [name, value] : limits) {
      if (!std::isinf(value)) link[name] = number_node(value);
    }
    if (l.flexibility.is_flexible()) {
      link["stiffness"] = number_node(l.flexibility.stiffness);
      link["damping"] = number_node(l.flexibility.damping);
      link["rotor_inertia"] = number_node(l.flexibility.rotor_inertia);
    }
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
