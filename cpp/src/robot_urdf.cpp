// URDF import: the chain from a base link to a tip link, fixed joints merged into their parent.
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <fstream>
#include <sstream>

#include "psofnn/robot_model.hpp"

namespace psofnn {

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

  void add(const Body& other) {
    if (other.mass <= 0.0) return;
    const double total = mass + other.mass;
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
Body link_body(const urdf::Link& link, const Eigen::Isometry3d& frame_from_link) {
  Body body;
  if (!link.inertial) return body;
  const urdf::Inertial& in = *link.inertial;
  const Eigen::Isometry3d t = frame_from_link * to_eigen(in.origin);
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  body.mass = in.mass;
  body.com = t.translation();
  body.inertia = t.linear() * I * t.linear().transpose();
  return body;
}

}  // namespace

RobotModel RobotModel::from_urdf_string(const std::string& xml, const std::string& base, const std::string& tip,
                                        const std::string& source) {
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml);
  if (!urdf) throw InvalidInputError(source + ": the URDF does not parse");
  if (!urdf->getLink(base)) throw InvalidInputError(source + ": base link '" + base + "' not found");
  urdf::LinkConstSharedPtr link = urdf->getLink(tip);
  if (!link) throw InvalidInputError(source + ": tip link '" + tip + "' not found");

  // Walk from the tip up to the base, then replay downwards.
  std::vector<urdf::LinkConstSharedPtr> path;
  while (link && link->name != base) {
    path.push_back(link);
    link = link->getParent();
  }
  if (!link) {
    throw InvalidInputError(source + ": tip link '" + tip + "' is not connected below base link '" + base + "'");
  }
  std::reverse(path.begin(), path.end());

  RobotModel model;
  model.name_ = urdf->getName();
  model.has_dh_ = false;
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();  // fixed offset since the last movable frame
  std::vector<Body> bodies;
  for (const auto& child : path) {
    const urdf::Joint& joint = *child->parent_joint;
    const Eigen::Isometry3d origin = to_eigen(joint.parent_to_joint_origin_transform);
    if (joint.type == urdf::Joint::FIXED) {
      pending = pending * origin;
      if (!bodies.empty()) bodies.back().add(link_body(*child, pending));
      continue;
    }
    JointType type;
    if (joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS) {
      type = JointType::Revolute;
    } else if (joint.type == urdf::Joint::PRISMATIC) {
      type = JointType::Prismatic;
    } else {
      throw InvalidInputError(source + ": joint '" + joint.name +
                              "' has an unsupported type (revolute, continuous, prismatic and fixed are supported)");
    }
    Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
    if (!(axis.norm() > 0.0)) throw InvalidInputError(source + ": joint '" + joint.name + "' has a zero axis");
    axis.normalize();
    const Eigen::Matrix3d align = align_z(axis);
    const Eigen::Isometry3d pre = pending * origin;
    JointGeometry g;
    g.type = type;
    g.pre_rotation = pre.linear() * align;
    g.pre_translation = pre.translation();
    g.post_rotation = align.transpose();
    model.joints_.push_back(g);

    LinkSpec spec;
    spec.name = child->name;
    spec.dh.type = type;
    if (joint.limits && joint.type != urdf::Joint::CONTINUOUS) {
      spec.limits.q_min = joint.limits->lower;
      spec.limits.q_max = joint.limits->upper;
    }
    if (joint.limits && joint.limits->velocity > 0.0) spec.limits.qd_max = joint.limits->velocity;
    if (joint.limits && joint.limits->effort > 0.0) spec.limits.tau_max = joint.limits->effort;
    model.links_.push_back(spec);
    bodies.push_back(link_body(*child, Eigen::Isometry3d::Identity()));
    pending = Eigen::Isometry3d::Identity();
  }
  if (model.joints_.empty()) throw InvalidInputError(source + ": no movable joint between '" + base + "' and '" + tip + "'");
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    if (!(bodies[i].mass > 0.0)) {
      throw InvalidInputError(source + ": link '" + model.links_[i].name + "' has no mass (a missing or zero <inertial>)");
    }
    model.links_[i].inertia = LinkInertia{bodies[i].mass, bodies[i].com, bodies[i].inertia};
  }
  // Fixed joints after the last movable one place the tool point (position only).
  model.tool_ = pending.translation();
  model.finalize();
  return model;
}

RobotModel RobotModel::from_urdf_file(const std::string& path, const std::string& base, const std::string& tip) {
  std::ifstream in(path);
  if (!in) throw InvalidInputError("URDF file '" + path + "': cannot be opened");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return from_urdf_string(buffer.str(), base, tip, path);
}

}  // namespace psofnn
