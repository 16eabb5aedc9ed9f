#pragma once
//! Rigid-body dynamics workspace (Eigen): RNEA, CRBA, gravity, nonlinear effects, forward
//! dynamics and energies. Every query writes a named member and allocates nothing.
#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/Core>
#include <array>

#include "psofnn/robot_model.hpp"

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
  //! qdd = M^-1 (tau - C qd - g) by a Cholesky solve. Fills `qdd` (and `mass`, `nonlinear`).
  const VectorJ& forward_dynamics(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
                                  const Eigen::Ref<const VectorJ>& tau);
  //! Computes `mass` at q and its Cholesky factor `cholesky` (for repeated solves).
  void factorize(const Eigen::Ref<const VectorJ>& q);
  //! 1/2 qd' M qd [J].
  double kinetic_energy(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd);
  //! -sum m_i g . c_i (zero at the base height) [J].
  double potential_energy(const Eigen::Ref<const VectorJ>& q);

  VectorJ tau;        //!< inverse_dynamics result [N m]
  MatrixJ mass;       //!< mass_matrix result [kg m^2]
  VectorJ gravity;    //!< gravity_torques result [N m]
  VectorJ nonlinear;  //!< nonlinear_effects result [N m]
  VectorJ qdd;        //!< forward_dynamics result [rad/s^2]
  Eigen::LLT<MatrixJ> cholesky;  //!< factor of `mass` after forward_dynamics/factorize

 private:
  struct Body {
    JointType type;
    Eigen::Matrix3d pre_rotation, post_rotation;
    Eigen::Vector3d pre_translation, post_translation;
    double offset;
    bool pre_identity;         // standard DH: the joint acts at the parent frame's origin
    Eigen::Vector3d axis;      // joint axis in the body frame
    Eigen::Vector3d axis_lin;  // linear part of the motion subspace in the body frame
    double mass;
    Eigen::Vector3d com;
    Eigen::Matrix3d inertia_origin;  // rotational inertia about the frame origin
  };

  void compute_placements(const Eigen::Ref<const VectorJ>& q);
  void rnea(const Eigen::Ref<const VectorJ>& qd, const Eigen::Ref<const VectorJ>& qdd, bool with_velocity,
            const Eigen::Vector3d& base_linear_acceleration, VectorJ& out);
  void check(const Eigen::Ref<const VectorJ>& v, const char* what) const;

  int n_;
  Eigen::Vector3d gravity_vector_;
  std::array<Body, kMaxDof> bodies_;
  // Per-body placement parent->child: rotation R (child axes in parent) and child origin p in parent.
  std::array<Eigen::Matrix3d, kMaxDof> rot_;
  std::array<Eigen::Vector3d, kMaxDof> pos_;
  std::array<Eigen::Vector3d, kMaxDof> f_, n_torque_;
  std::array<double, kMaxDof> comp_mass_;
  std::array<Eigen::Vector3d, kMaxDof> comp_moment_;
  std::array<Eigen::Matrix3d, kMaxDof> comp_inertia_;
  VectorJ zero_;
  VectorJ placed_q_;     // q of the cached placements
  bool placed_ = false;
};

}  // namespace psofnn
