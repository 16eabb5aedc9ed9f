#pragma once
//! Rigid-body dynamics workspace (Eigen): RNEA, CRBA, gravity, nonlinear effects, forward
//! dynamics and energies. Every query writes a named member and allocates nothing.
#include <Eigen/Geometry>
#include <Eigen/Core>
#include <array>

#include "psofnn/model/robot_model.hpp"

namespace psofnn {

class Dynamics {
 public:
  //! Copies what it needs from the model; the model may be destroyed afterwards.
  explicit Dynamics(const RobotModel& model);

  int dof() const { return n_; }

  //! tau = M(q) qdd + C(q, qd) qd + g(q). Fills `tau`.
  const VectorJ& inverse_dynamics(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
                                  const Eigen::Ref<const VectorJ>& qdd);
  //! Joint-space mass matrix (CRBA), symmetric. Fills `mass`.
  const MatrixJ& mass_matrix(const Eigen::Ref<const VectorJ>& q);
  //! g(q). Fills `gravity`.
  const VectorJ& gravity_torques(const Eigen::Ref<const VectorJ>& q);
  //! C(q, qd) qd + g(q). Fills `nonlinear`.
  const VectorJ& nonlinear_effects(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd);
  //! qdd = M^-1 (tau - C qd - g): RNEA and CRBA on one set of joint placements, then an LDL^T
  //! solve. Fills `qdd` (and `mass`, `nonlinear`).
  const VectorJ& forward_dynamics(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
                                  const Eigen::Ref<const VectorJ>& tau);
  //! The same with a per-joint armature [kg m^2 or kg] (rotor inertia reflected through the gear)
  //! added to M's diagonal: qdd = (M + diag(armature))^-1 (tau - C qd - g). `mass` stays M(q).
  const VectorJ& forward_dynamics(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
                                  const Eigen::Ref<const VectorJ>& tau, const Eigen::Ref<const VectorJ>& armature);
  //! 1/2 qd' M qd [J].
  double kinetic_energy(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd);
  //! -sum m_i g . c_i (zero at the base height) [J].
  double potential_energy(const Eigen::Ref<const VectorJ>& q);
  //! Origins of link frames 1..dof in the base frame, from the placements the dynamics computes
  //! (so a query at the q of the next dynamics call costs only the chaining). Fills `origins` and
  //! `tool_position`.
  const FrameOrigins& frame_origins(const Eigen::Ref<const VectorJ>& q);

  VectorJ tau;        //!< inverse_dynamics result [N m]
  MatrixJ mass;       //!< mass_matrix result [kg m^2]
  VectorJ gravity;    //!< gravity_torques result [N m]
  VectorJ nonlinear;  //!< nonlinear_effects result [N m]
  VectorJ qdd;        //!< forward_dynamics result [rad/s^2]
  FrameOrigins origins;            //!< frame_origins result [m]
  Eigen::Vector3d tool_position;   //!< tool point in the base frame after frame_origins [m]

 private:
  struct Body {
    JointGeometry geometry;
    Eigen::Vector3d axis;      // joint axis in the body frame
    Eigen::Vector3d axis_lin;  // linear part of the motion subspace in the body frame
    double mass;
    Eigen::Vector3d com;
    Eigen::Matrix3d inertia_origin;  // rotational inertia about the frame origin
  };

  void compute_placements(const Eigen::Ref<const VectorJ>& q);
  // Kernels; N > 0 is the chain length known at compile time, 0 the run-time n_.
  template <int N, bool Velocity, bool Acceleration>
  void rnea(const double* qd, const double* qdd, const Eigen::Vector3d& base_linear_acceleration, double* out);
  template <int N>
  void crba();
  template <int N>
  void solve(const double* armature, double* x);
  template <int N>
  void forward(const double* qd, const double* tau, const double* armature);
  // forward_dynamics after the checks of q, qd and tau; armature null for none.
  const VectorJ& checked_forward(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
                                 const Eigen::Ref<const VectorJ>& tau, const double* armature);
  void check(const Eigen::Ref<const VectorJ>& v, const char* what) const;

  int n_;
  Eigen::Vector3d gravity_vector_;
  Eigen::Vector3d tool_;
  std::array<Body, kMaxDof> bodies_;
  // Per-body placement parent->child: rotation R (child axes in parent) and child origin p in parent.
  std::array<Eigen::Matrix3d, kMaxDof> rot_;
  std::array<Eigen::Vector3d, kMaxDof> pos_;
  std::array<Eigen::Vector3d, kMaxDof> f_, n_torque_;
  std::array<double, kMaxDof> comp_mass_;
  std::array<Eigen::Vector3d, kMaxDof> comp_moment_;
  std::array<Eigen::Matrix3d, kMaxDof> comp_inertia_;
  MatrixJ factor_;                 // unit lower triangle of the LDL^T factor
  std::array<double, kMaxDof> diag_;  // its diagonal D
  VectorJ placed_q_;     // q of the cached placements
  bool placed_ = false;
  bool gravity_current_ = false;  // `gravity` holds g(placed_q_)
};

}  // namespace psofnn
