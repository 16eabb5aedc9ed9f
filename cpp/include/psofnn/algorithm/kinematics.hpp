#pragma once
//! Kinematics workspace over KDL: FK of every link frame and the tool, Jacobian, IK.
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jntarray.hpp>

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "psofnn/model/robot_model.hpp"

namespace psofnn {

//! Options of the IK search; the defaults suit arms up to 7 DOF.
struct IkOptions {
  int max_iterations = 500;        //!< per attempt
  int max_attempts = 20;           //!< the seed first, then seeded random restarts within limits
  double position_tolerance = 1e-6;     //!< [m]
  double orientation_tolerance = 1e-5;  //!< [rad]; ignored when position_only
  bool position_only = false;      //!< match the tool point only (chains with fewer than 6 DOF)
  std::uint64_t seed = 0;          //!< restarts' random stream
  //! Called before each attempt with its index; may throw to stop the search (e.g. on Ctrl-C).
  std::function<void(int)> before_attempt;

  void validate() const;
};

//! Workspace bound to one RobotModel (which must outlive it). Queries allocate nothing.
class Kinematics {
 public:
  explicit Kinematics(const RobotModel& model);
  ~Kinematics();
  Kinematics(const Kinematics&) = delete;
  Kinematics& operator=(const Kinematics&) = delete;

  //! Pose of the tool point frame in the base frame.
  const Eigen::Isometry3d& tool_pose(const Eigen::Ref<const VectorJ>& q);
  //! Pose of link frame i (1..dof) in the base frame; i = 0 is the base.
  Eigen::Isometry3d link_pose(const Eigen::Ref<const VectorJ>& q, int i);
  //! Origins of link frames 1..dof, one row each [m], in one pass that also fills `tool`; computed
  //! by the dynamics' own joint placements (bit-identical to Dynamics::frame_origins).
  const FrameOrigins& compute_link_positions(const Eigen::Ref<const VectorJ>& q);
  //! Geometric Jacobian of the tool point in the base frame, rows (v; omega). Fills `jacobian`.
  const Matrix6J& compute_jacobian(const Eigen::Ref<const VectorJ>& q);
  //! Joint values placing the tool at `target` (a pose in the base frame). Throws FailureError
  //! after options.max_attempts when no solution within the limits is found. Allocates.
  VectorJ inverse(const Eigen::Isometry3d& target, const Eigen::Ref<const VectorJ>& q_init,
                  const IkOptions& options = IkOptions());

  Eigen::Isometry3d tool;  //!< last tool_pose result
  FrameOrigins link_positions;  //!< [m]
  Matrix6J jacobian;  //!< last compute_jacobian result

 private:
  void load(const Eigen::Ref<const VectorJ>& q);

  const RobotModel& model_;
  KDL::ChainFkSolverPos_recursive fk_;
  KDL::ChainJntToJacSolver jac_;
  KDL::JntArray q_kdl_;
  KDL::Jacobian jac_kdl_;
  std::array<Eigen::Matrix3d, kMaxDof> rotation_;
  std::array<Eigen::Vector3d, kMaxDof> origin_;
  VectorJ links_q_;             // q of link_positions and tool
  bool links_current_ = false;  // no other query has changed `tool` since
};

//! Pose conversion helpers shared by the bindings and the planner.
Eigen::Isometry3d to_isometry(const Eigen::Matrix4d& matrix, const std::string& where);

}  // namespace psofnn
