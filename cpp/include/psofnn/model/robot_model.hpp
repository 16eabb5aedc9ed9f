#pragma once
//! Immutable description of a serial chain: geometry (a KDL::Chain), inertias, limits, flexibility.
#include <kdl/chain.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "psofnn/common.hpp"

namespace psofnn {

enum class JointType { Revolute, Prismatic };
inline constexpr Named<JointType> kJointTypeNames[] = {{"revolute", JointType::Revolute},
                                                       {"prismatic", JointType::Prismatic}};

//! Largest magnitudes a robot may use; larger values are rejected as input errors (no arm of this
//! library's scope comes near them, and beyond them the dynamics lose their precision).
constexpr double kMaxLength = 1e3;       //!< DH a and d, centres of mass, joint origins, tool [m]
constexpr double kMaxAngle = 100.0;      //!< DH alpha and theta, revolute joint offsets [rad]
constexpr double kMaxPosition = 1e6;     //!< finite joint limits q_min, q_max [rad or m]
constexpr double kMaxMass = 1e5;         //!< link mass [kg]
constexpr double kMaxInertia = 1e5;      //!< inertia tensor entries, rotor inertia [kg m^2]
constexpr double kMaxGravity = 1e3;      //!< each gravity component [m/s^2]
constexpr double kMaxStiffness = 1e12;   //!< joint stiffness [N m/rad]
constexpr double kMaxDamping = 1e9;      //!< joint damping [N m s/rad]
enum class DhConvention { Standard, Modified };
inline constexpr Named<DhConvention> kDhConventionNames[] = {{"standard", DhConvention::Standard},
                                                             {"modified", DhConvention::Modified}};

//! Slack of every joint-limit check, relative to the bound and at least kLimitTolerance itself: a
//! value computed to meet a bound exactly may land a rounding error beyond it.
inline constexpr double kLimitTolerance = 1e-9;

//! Per-joint limits; infinity means unlimited. Symmetric limits are magnitudes.
struct JointLimits {
  double q_min = -std::numeric_limits<double>::infinity();  //!< lower position limit [rad or m]
  double q_max = std::numeric_limits<double>::infinity();   //!< upper position limit [rad or m]
  double qd_max = std::numeric_limits<double>::infinity();  //!< speed limit [rad/s or m/s]
  double qdd_max = std::numeric_limits<double>::infinity();  //!< acceleration limit [rad/s^2]
  double jerk_max = std::numeric_limits<double>::infinity();  //!< jerk limit [rad/s^3]
  double tau_max = std::numeric_limits<double>::infinity();  //!< actuator effort limit [N m or N]

  //! Throws InvalidInputError naming `where` for NaN, negative magnitudes or q_min > q_max.
  void validate(const std::string& where) const;
  //! Whether q [rad or m] lies beyond [q_min - margin, q_max + margin] by more than the tolerance;
  //! NaN is not beyond.
  bool position_beyond(double q, double margin = 0.0) const {
    return q > q_max + margin + slack(q_max) || q < q_min - margin - slack(q_min);
  }
  //! Whether |value| exceeds the magnitude limit `max` (qd_max, qdd_max, ...) by more than the tolerance.
  static bool magnitude_beyond(double value, double max) { return std::abs(value) > max + slack(max); }

 private:
  static double slack(double bound) { return kLimitTolerance * std::max(1.0, std::abs(bound)); }
};

//! Series-elastic joint (Spong model). A stiffness of zero means the joint is rigid.
struct JointFlexibility {
  double stiffness = 0.0;      //!< spring constant between motor and link [N m/rad]
  double damping = 0.0;        //!< spring damping [N m s/rad]
  double rotor_inertia = 0.0;  //!< motor inertia reflected through the gear [kg m^2]

  bool is_flexible() const { return stiffness > 0.0; }
  void validate(const std::string& where) const;
};

//! Every joint's flexibility as per-joint vectors, for the loops that visit each joint every cycle.
struct JointSprings {
  VectorJ stiffness;      //!< [N m/rad]
  VectorJ damping;        //!< [N m s/rad]
  VectorJ rotor_inertia;  //!< [kg m^2]
  JointFlags flexible;     //!< JointFlexibility::is_flexible()
};

//! Rigid-body parameters of one link, in the link's own (distal DH) frame.
struct LinkInertia {
  double mass = 0.0;                                   //!< [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();       //!< centre of mass in the link frame [m]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();   //!< rotational inertia about the COM, link axes [kg m^2]

  //! Throws for non-positive mass, non-finite values, an asymmetric, indefinite or
  //! triangle-inequality-violating inertia.
  void validate(const std::string& where) const;
};

//! One DH row. Standard: Rz(q+theta) Tz(d) Tx(a) Rx(alpha). Modified (Craig): row i holds
//! (a_{i-1}, alpha_{i-1}, d_i, theta_i) and T = Rx(alpha) Tx(a) Rz(q+theta) Tz(d).
struct DhRow {
  double a = 0.0;       //!< link length [m]
  double alpha = 0.0;   //!< link twist [rad]
  double d = 0.0;       //!< link offset [m] (joint offset for prismatic joints)
  double theta = 0.0;   //!< joint angle offset [rad]
  JointType type = JointType::Revolute;
};

//! Everything known about one link and the joint that moves it.
struct LinkSpec {
  std::string name;          //!< link name (defaults to "link<i>")
  DhRow dh;                  //!< geometry (DH construction only)
  LinkInertia inertia;       //!< rigid-body parameters
  JointLimits limits;        //!< joint limits
  JointFlexibility flexibility;  //!< optional series elasticity
};

//! The joint motion of link i as used by the dynamics: T_{i-1,i}(q) = pre * J(q) * post, where
//! J(q) rotates about (revolute) or translates along (prismatic) the local z axis.
struct JointGeometry {
  JointType type = JointType::Revolute;
  Eigen::Matrix3d pre_rotation = Eigen::Matrix3d::Identity();   //!< fixed part before the joint
  Eigen::Vector3d pre_translation = Eigen::Vector3d::Zero();    //!< [m]
  Eigen::Matrix3d post_rotation = Eigen::Matrix3d::Identity();  //!< fixed part after the joint
  Eigen::Vector3d post_translation = Eigen::Vector3d::Zero();   //!< [m]
  double offset = 0.0;  //!< added to q inside J(q) [rad or m]
  bool pre_identity = false;  //!< pre is the identity (standard DH: the joint acts at the parent's origin); set by RobotModel

  //! The link frame in its parent frame at joint value q: `rotation` (child axes in the parent) and
  //! `origin` [m]. The one placement routine of the dynamics and the kinematics.
  void place(double q, Eigen::Matrix3d& rotation, Eigen::Vector3d& origin) const;
};

//! Rows of frame origins (x, y, z) [m], one per link.
using FrameOrigins = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxDof, 3>;

//! Chains n placements (rotation[i], origin[i] of frame i+1 in frame i) from the base: fills the
//! base-frame origins of frames 1..n (rows of `origins`, sized n x 3 by the caller) and the last
//! frame's base-frame rotation and origin.
void chain_placements(int n, const Eigen::Matrix3d* rotation, const Eigen::Vector3d* origin, FrameOrigins& origins,
                      Eigen::Matrix3d& last_rotation, Eigen::Vector3d& last_origin);

class RobotModel {
 public:
  //! Builds from DH rows; throws InvalidInputError on any invalid value.
  static RobotModel from_dh(const std::string& name, DhConvention convention,
                            const std::vector<LinkSpec>& links,
                            const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81),
                            const Eigen::Vector3d& tool = Eigen::Vector3d::Zero());
  //! Builds from one joint geometry per link (a URDF chain, for instance); throws InvalidInputError
  //! on any invalid value. Files are read by psofnn/io/robot_file.hpp.
  static RobotModel from_joints(const std::string& name, const std::vector<JointGeometry>& joints,
                                const std::vector<LinkSpec>& links, const Eigen::Vector3d& tool = Eigen::Vector3d::Zero(),
                                const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81));

  const std::string& name() const { return name_; }
  int dof() const { return static_cast<int>(links_.size()); }
  const std::vector<LinkSpec>& links() const { return links_; }
  const std::vector<JointGeometry>& joints() const { return joints_; }
  const Eigen::Vector3d& gravity() const { return gravity_; }  //!< [m/s^2] in the base frame
  const Eigen::Vector3d& tool() const { return tool_; }        //!< tool point in the last frame [m]
  bool is_flexible() const;  //!< true when any joint has a positive stiffness
  //! KDL chain: one segment per joint (tip = link frame i), then a fixed tool segment.
  const KDL::Chain& chain() const { return chain_; }

  //! Each joint's limits, in joint order.
  std::vector<JointLimits> limits() const;
  //! One limit per joint, e.g. limit(&JointLimits::qd_max).
  VectorJ limit(double JointLimits::*which) const;
  VectorJ q_min() const { return limit(&JointLimits::q_min); }
  VectorJ q_max() const { return limit(&JointLimits::q_max); }
  VectorJ tau_max() const { return limit(&JointLimits::tau_max); }
  JointSprings springs() const;

  //! A copy with a point mass added at the tool point (an unmodelled payload, for instance).
  RobotModel with_tool_payload(double mass) const;
  //! A copy with every joint's flexibility removed.
  RobotModel rigid() const;
  //! A copy with new per-joint flexibility (size dof).
  RobotModel with_flexibility(const std::vector<JointFlexibility>& flexibility) const;
  //! A copy with new per-joint limits (size dof).
  RobotModel with_limits(const std::vector<JointLimits>& limits) const;

  //! True when built from DH rows (robot files write these as DH rows, any other model as joint frames).
  bool has_dh() const { return has_dh_; }
  DhConvention convention() const { return convention_; }
  //! Human-readable multi-line summary.
  std::string describe() const;

 private:
  RobotModel() = default;
  void finalize();  // validates and builds chain_ from joints_ and links_
  // A copy with each link's `part` replaced by values[i] (size dof, `what` names them).
  template <typename Part>
  RobotModel with_each(Part LinkSpec::*part, const std::vector<Part>& values, const char* what) const;

  std::string name_;
  std::vector<LinkSpec> links_;
  std::vector<JointGeometry> joints_;
  Eigen::Vector3d gravity_ = Eigen::Vector3d(0, 0, -9.81);
  Eigen::Vector3d tool_ = Eigen::Vector3d::Zero();
  bool has_dh_ = false;
  DhConvention convention_ = DhConvention::Standard;
  KDL::Chain chain_;
};

}  // namespace psofnn
