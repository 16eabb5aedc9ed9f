#include "psofnn/model/robot_model.hpp"

#include <kdl/frames.hpp>
#include <kdl/joint.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/segment.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "psofnn/model/kdl_frames.hpp"

namespace psofnn {

namespace {

void require_magnitude(double value, const std::string& where) {
  if (std::isnan(value)) throw InvalidInputError(where + ": must be a number, got nan");
  require(value > 0.0, where, "must be positive", value);
}

// Finite and at most `limit` in magnitude; `unit` names the range in the message.
void require_within(double value, double limit, const std::string& where, const char* unit) {
  require_finite(value, where);
  require(std::abs(value) <= limit, where, "magnitude must be at most " + format_value(limit) + " " + unit, value);
}

// A joint frame's fixed rotation: finite, orthonormal and right-handed to well within what a file's
// 17 digits or a normalized quaternion leave.
void require_rotation(const Eigen::Matrix3d& r, const std::string& where) {
  if (!r.allFinite()) throw InvalidInputError(where + ": must be finite");
  const double error = (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (error > 1e-9 || !(r.determinant() > 0.0)) {
    throw InvalidInputError(where + ": must be a rotation matrix (orthonormal, determinant +1), |R R^T - I| = " +
                            format_value(error) + ", det " + format_value(r.determinant()));
  }
}

void require_within(const Eigen::Ref<const Eigen::MatrixXd>& values, double limit, const std::string& where,
                    const char* unit) {
  if (!values.allFinite()) require_finite(values, where);
  for (Eigen::Index j = 0; j < values.cols(); ++j) {
    for (Eigen::Index i = 0; i < values.rows(); ++i) {
      const std::string at = values.cols() == 1 ? "[" + std::to_string(i) + "]"
                                                : "[" + std::to_string(i) + "][" + std::to_string(j) + "]";
      require_within(values(i, j), limit, where + at, unit);
    }
  }
}

Eigen::Matrix3d rot_x(double angle) { return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d rot_z(double angle) { return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

JointGeometry dh_geometry(const DhRow& row, DhConvention convention) {
  JointGeometry g;
  g.type = row.type;
  const bool revolute = row.type == JointType::Revolute;
  if (convention == DhConvention::Standard) {
    // Rz(q + theta) Tz(d) Tx(a) Rx(alpha); Rz and Tz commute, so the joint sits at the start.
    if (revolute) {
      g.offset = row.theta;
    } else {
      g.pre_rotation = rot_z(row.theta);
    }
    g.post_rotation = rot_x(row.alpha);
    g.post_translation = Eigen::Vector3d(row.a, 0.0, row.d);
  } else {
    // Rx(alpha) Tx(a) Rz(q + theta) Tz(d).
    g.pre_rotation = rot_x(row.alpha);
    g.pre_translation = Eigen::Vector3d(row.a, 0.0, 0.0);
    if (revolute) {
      g.offset = row.theta;
    } else {
      g.pre_rotation = g.pre_rotation * rot_z(row.theta);
    }
    g.post_translation = Eigen::Vector3d(0.0, 0.0, row.d);
  }
  return g;
}

KDL::Segment make_segment(const JointGeometry& g, const LinkSpec& link) {
  const bool at_origin = g.pre_rotation.isIdentity(0.0) && g.pre_translation.isZero(0.0);
  const bool revolute = g.type == JointType::Revolute;
  KDL::Joint joint;
  if (at_origin) {
    joint = KDL::Joint(link.name, revolute ? KDL::Joint::RotZ : KDL::Joint::TransZ, 1.0, g.offset);
  } else {
    const Eigen::Vector3d axis = g.pre_rotation.col(2);
    const Eigen::Vector3d& origin = g.pre_translation;
    joint = KDL::Joint(link.name, KDL::Vector(origin.x(), origin.y(), origin.z()),
                       KDL::Vector(axis.x(), axis.y(), axis.z()),
                       revolute ? KDL::Joint::RotAxis : KDL::Joint::TransAxis, 1.0, g.offset);
  }
  // KDL applies the joint about an axis through `origin` in the root frame (pre J(q) pre^-1)
  // and takes the segment's root-to-tip frame at q = 0, offset included: pre J(0) post.
  const Eigen::Matrix3d j0 = revolute ? rot_z(g.offset) : Eigen::Matrix3d::Identity();
  const KDL::Frame tip = to_kdl(g.pre_rotation * j0 * g.post_rotation,
                                g.pre_rotation * j0 * g.post_translation + g.pre_translation);
  const Eigen::Matrix3d& I = link.inertia.inertia;
  const KDL::RigidBodyInertia inertia(
      link.inertia.mass, KDL::Vector(link.inertia.com.x(), link.inertia.com.y(), link.inertia.com.z()),
      KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
  return KDL::Segment(link.name, joint, tip, inertia);
}

}  // namespace

void JointGeometry::place(double q, Eigen::Matrix3d& rotation, Eigen::Vector3d& origin) const {
  const bool at_origin = pre_identity;
  if (type == JointType::Revolute) {
    const double angle = q + offset;
    const double c = std::cos(angle), s = std::sin(angle);
    // Rz(angle) * post, row by row: the z row is unchanged.
    const Eigen::Matrix3d& P = post_rotation;
    const Eigen::Vector3d& t = post_translation;
    Eigen::Matrix3d rz_post;
    rz_post.row(0) = c * P.row(0) - s * P.row(1);
    rz_post.row(1) = s * P.row(0) + c * P.row(1);
    rz_post.row(2) = P.row(2);
    const Eigen::Vector3d rz_t(c * t.x() - s * t.y(), s * t.x() + c * t.y(), t.z());
    if (at_origin) {
      rotation = rz_post;
      origin = rz_t;
    } else {
      rotation.noalias() = pre_rotation * rz_post;
      origin.noalias() = pre_rotation * rz_t;
      origin += pre_translation;
    }
  } else {
    rotation.noalias() = pre_rotation * post_rotation;
    origin.noalias() = pre_rotation * (post_translation + Eigen::Vector3d(0.0, 0.0, q));
    origin += pre_translation;
  }
}

void chain_placements(int n, const Eigen::Matrix3d* rotation, const Eigen::Vector3d* origin, FrameOrigins& origins,
                      Eigen::Matrix3d& last_rotation, Eigen::Vector3d& last_origin) {
  last_rotation.setIdentity();
  last_origin.setZero();
  for (int i = 0; i < n; ++i) {
    last_origin += last_rotation * origin[i];
    last_rotation = last_rotation * rotation[i];
    origins.row(i) = last_origin.transpose();
  }
}

void JointLimits::validate(const std::string& where) const {
  if (std::isnan(q_min)) throw InvalidInputError(where + ".q_min: must be a number, got nan");
  if (std::isnan(q_max)) throw InvalidInputError(where + ".q_max: must be a number, got nan");
  // Unlimited is -inf / +inf; a limit at the wrong infinity leaves no position at all.
  if (!std::isinf(q_min) || q_min > 0) require_within(q_min, kMaxPosition, where + ".q_min", "(or -inf)");
  if (!std::isinf(q_max) || q_max < 0) require_within(q_max, kMaxPosition, where + ".q_max", "(or inf)");
  if (q_min > q_max) {
    throw InvalidInputError(where + ".q_min: must not exceed q_max (" + format_value(q_max) + "), got " +
                            format_value(q_min));
  }
  require_magnitude(qd_max, where + ".qd_max");
  require_magnitude(qdd_max, where + ".qdd_max");
  require_magnitude(jerk_max, where + ".jerk_max");
  require_magnitude(tau_max, where + ".tau_max");
}

void JointFlexibility::validate(const std::string& where) const {
  require_finite(stiffness, where + ".stiffness");
  require_finite(damping, where + ".damping");
  require_finite(rotor_inertia, where + ".rotor_inertia");
  require(stiffness >= 0.0, where + ".stiffness", "must be >= 0", stiffness);
  require(damping >= 0.0, where + ".damping", "must be >= 0", damping);
  require(rotor_inertia >= 0.0, where + ".rotor_inertia", "must be >= 0", rotor_inertia);
  require_within(stiffness, kMaxStiffness, where + ".stiffness", "N m/rad");
  require_within(damping, kMaxDamping, where + ".damping", "N m s/rad");
  require_within(rotor_inertia, kMaxInertia, where + ".rotor_inertia", "kg m^2");
  if (stiffness > 0.0) {
    require(rotor_inertia > 0.0, where + ".rotor_inertia", "must be positive for a flexible joint", rotor_inertia);
  }
}

void LinkInertia::validate(const std::string& where) const {
  require_finite(mass, where + ".mass");
  require(mass > 0.0, where + ".mass", "must be positive", mass);
  require_within(mass, kMaxMass, where + ".mass", "kg");
  require_within(com, kMaxLength, where + ".com", "m");
  require_within(inertia, kMaxInertia, where + ".inertia", "kg m^2");
  const double scale = inertia.cwiseAbs().maxCoeff();
  const double asym = (inertia - inertia.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-12 * std::max(scale, 1e-300)) {
    throw InvalidInputError(where + ".inertia: must be symmetric, asymmetry " + format_value(asym));
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia);
  const Eigen::Vector3d l = eig.eigenvalues();  // ascending
  if (!(l(0) > 0.0)) {
    throw InvalidInputError(where + ".inertia: must be positive definite, smallest principal moment " +
                            format_value(l(0)));
  }
  if (l(0) + l(1) < l(2) * (1.0 - 1e-9)) {
    throw InvalidInputError(where + ".inertia: principal moments violate the triangle inequality (" +
                            format_value(l(0)) + " + " + format_value(l(1)) + " < " + format_value(l(2)) + ")");
  }
}

RobotModel RobotModel::from_dh(const std::string& name, DhConvention convention, const std::vector<LinkSpec>& links,
                               const Eigen::Vector3d& gravity, const Eigen::Vector3d& tool) {
  std::vector<JointGeometry> joints;
  for (std::size_t i = 0; i < links.size(); ++i) {
    const DhRow& row = links[i].dh;
    const std::string where = "links[" + std::to_string(i) + "]";
    require_within(row.a, kMaxLength, where + ".a", "m");
    require_within(row.alpha, kMaxAngle, where + ".alpha", "rad");
    require_within(row.d, kMaxLength, where + ".d", "m");
    require_within(row.theta, kMaxAngle, where + ".theta", "rad");
    joints.push_back(dh_geometry(row, convention));
  }
  RobotModel model = from_joints(name, joints, links, tool, gravity);
  model.has_dh_ = true;
  model.convention_ = convention;
  return model;
}

RobotModel RobotModel::from_joints(const std::string& name, const std::vector<JointGeometry>& joints,
                                   const std::vector<LinkSpec>& links, const Eigen::Vector3d& tool,
                                   const Eigen::Vector3d& gravity) {
  require_size(static_cast<Eigen::Index>(joints.size()), static_cast<Eigen::Index>(links.size()), "joints");
  RobotModel model;
  model.name_ = name;
  model.links_ = links;
  model.joints_ = joints;
  model.gravity_ = gravity;
  model.tool_ = tool;
  model.finalize();
  return model;
}

void RobotModel::finalize() {
  if (links_.empty()) throw InvalidInputError("links: a robot needs at least one link");
  if (dof() > kMaxDof) {
    throw InvalidInputError("links: at most " + std::to_string(kMaxDof) + " joints are supported, got " +
                            std::to_string(dof()));
  }
  require_within(gravity_, kMaxGravity, "gravity", "m/s^2");
  require_within(tool_, kMaxLength, "tool", "m");
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const std::string where = "links[" + std::to_string(i) + "] (" + links_[i].name + ")";
    require_within(joints_[i].pre_translation, kMaxLength, where + ".pre_translation", "m");
    require_within(joints_[i].post_translation, kMaxLength, where + ".post_translation", "m");
    const bool revolute = joints_[i].type == JointType::Revolute;
    require_within(joints_[i].offset, revolute ? kMaxAngle : kMaxLength, where + ".offset", revolute ? "rad" : "m");
    require_rotation(joints_[i].pre_rotation, where + ".pre_rotation");
    require_rotation(joints_[i].post_rotation, where + ".post_rotation");
  }
  chain_ = KDL::Chain();
  for (std::size_t i = 0; i < links_.size(); ++i) {
    LinkSpec& link = links_[i];
    if (link.name.empty()) link.name = "link" + std::to_string(i + 1);
    const std::string where = "links[" + std::to_string(i) + "] (" + link.name + ")";
    link.inertia.validate(where);
    link.limits.validate(where);
    link.flexibility.validate(where);
    joints_[i].pre_identity = joints_[i].pre_rotation.isIdentity(0.0) && joints_[i].pre_translation.isZero(0.0);
    chain_.addSegment(make_segment(joints_[i], link));
  }
  chain_.addSegment(KDL::Segment("tool", KDL::Joint(KDL::Joint::Fixed),
                                 KDL::Frame(KDL::Vector(tool_.x(), tool_.y(), tool_.z()))));
}

bool RobotModel::is_flexible() const {
  for (const auto& link : links_) {
    if (link.flexibility.is_flexible()) return true;
  }
  return false;
}

std::vector<JointLimits> RobotModel::limits() const {
  std::vector<JointLimits> out;
  for (const LinkSpec& link : links_) out.push_back(link.limits);
  return out;
}

VectorJ RobotModel::limit(double JointLimits::*which) const {
  VectorJ v(dof());
  for (int i = 0; i < dof(); ++i) v(i) = links_[i].limits.*which;
  return v;
}

JointSprings RobotModel::springs() const {
  JointSprings s;
  for (VectorJ* v : {&s.stiffness, &s.damping, &s.rotor_inertia}) v->resize(dof());
  s.flexible.resize(dof());
  for (int i = 0; i < dof(); ++i) {
    const JointFlexibility& f = links_[i].flexibility;
    s.stiffness[i] = f.stiffness;
    s.damping[i] = f.damping;
    s.rotor_inertia[i] = f.rotor_inertia;
    s.flexible[i] = f.is_flexible();
  }
  return s;
}

RobotModel RobotModel::with_tool_payload(double mass) const {
  require_nonnegative(mass, "payload mass");
  RobotModel copy = *this;
  if (mass == 0.0) return copy;
  LinkInertia& last = copy.links_.back().inertia;
  const double total = last.mass + mass;
  const Eigen::Vector3d com = (last.mass * last.com + mass * tool_) / total;
  // Parallel-axis theorem: both bodies' inertia moved to the combined centre of mass.
  auto shift = [](double m, const Eigen::Vector3d& r) {
    return m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  };
  last.inertia = last.inertia + shift(last.mass, last.com - com) + shift(mass, tool_ - com);
  last.com = com;
  last.mass = total;
  copy.finalize();
  return copy;
}

RobotModel RobotModel::rigid() const {
  return with_flexibility(std::vector<JointFlexibility>(links_.size()));
}

template <typename Part>
RobotModel RobotModel::with_each(Part LinkSpec::*part, const std::vector<Part>& values, const char* what) const {
  require_size(static_cast<Eigen::Index>(values.size()), dof(), what);
  RobotModel copy = *this;
  for (int i = 0; i < dof(); ++i) copy.links_[i].*part = values[i];
  copy.finalize();
  return copy;
}

RobotModel RobotModel::with_flexibility(const std::vector<JointFlexibility>& flexibility) const {
  return with_each(&LinkSpec::flexibility, flexibility, "flexibility");
}

RobotModel RobotModel::with_limits(const std::vector<JointLimits>& limits) const {
  return with_each(&LinkSpec::limits, limits, "limits");
}

std::string RobotModel::describe() const {
  std::ostringstream out;
  out.precision(6);
  out << "Robot '" << name_ << "': " << dof() << " DOF, "
      << (has_dh_ ? std::string(name_of(kDhConventionNames, convention_)) + " DH" : "URDF")
      << ", gravity (" << gravity_.transpose() << "), tool (" << tool_.transpose() << ")"
      << (is_flexible() ? ", flexible joints" : ", rigid joints") << "\n";
  for (int i = 0; i < dof(); ++i) {
    const LinkSpec& l = links_[i];
    out << "  " << l.name << ": " << name_of(kJointTypeNames, joints_[i].type);
    if (has_dh_) out << " a=" << l.dh.a << " alpha=" << l.dh.alpha << " d=" << l.dh.d << " theta=" << l.dh.theta;
    out << " mass=" << l.inertia.mass << " com=(" << l.inertia.com.transpose() << ")"
        << " q=[" << l.limits.q_min << ", " << l.limits.q_max << "] tau_max=" << l.limits.tau_max;
    if (l.flexibility.is_flexible()) {
      out << " K=" << l.flexibility.stiffness << " D=" << l.flexibility.damping << " B=" << l.flexibility.rotor_inertia;
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace psofnn
