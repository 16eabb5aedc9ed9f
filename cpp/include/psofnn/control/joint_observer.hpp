#pragma once
//! A flexible joint's state seen from its link encoder alone: the observer the safe state holds a
//! joint on when its motor encoder has failed.
#include <Eigen/Core>

namespace psofnn {

//! The joint on its own about a held point, x = [theta, thetad, q, qd, w] (deviations of the motor and
//! link angles and speeds from the hold, and a constant load w on the link), with
//! B thetadd = u - K (theta - q) - D (thetad - qd) and M qdd = K (theta - q) + D (thetad - qd) - w,
//! u the torque beyond the hold's gravity feed-forward. The load takes what the nominal model misses
//! (a payload, the gravity's change); without it the estimate of theta is biased by w / K at rest,
//! and a hold on it moves the joint. The other joints' pull on the link is left to the correction. Discretized exactly over one period
//! (the input held), and corrected by the link encoder's innovation in predictor form:
//! x <- A x + b u + L (q_measured - x_q). Without the correction, a model driven by the link encoder
//! (what tracks the motor before a fault) keeps its initial error ringing at the rotor's lightly
//! damped mode, and a hold on that model cannot see the rotor ring.
//! The estimation error's poles sit at the joint's free-free mode w_f = sqrt(K (B + M) / (B M)) and at
//! half of it, both with damping ratio kDamping, and the load's at w_f / 4.
class JointObserver {
 public:
  using Vector5d = Eigen::Matrix<double, 5, 1>;
  using Matrix5d = Eigen::Matrix<double, 5, 5>;
  static constexpr double kDamping = 0.7;

  //! Designs for one joint; every argument > 0 but damping >= 0. Allocation-free.
  void design(double rotor_inertia, double link_inertia, double stiffness, double damping, double period);
  //! Starts the estimate from a state about the hold.
  void start(const Vector5d& x) { state = x; }
  //! One period: u the torque applied beyond the hold's gravity [N m], q the link encoder's deviation
  //! from the hold [rad].
  void update(double u, double q) { state = transition * state + input * u + gain * (q - state[2]); }

  Matrix5d transition = Matrix5d::Identity();  //!< A over one period [-, s, 1/s, ...]
  Vector5d input = Vector5d::Zero();           //!< b [rad/(N m), rad/(N m s), ..., 0]
  Vector5d gain = Vector5d::Zero();            //!< L [-, 1/s, -, 1/s, N m/rad]
  Vector5d state = Vector5d::Zero();           //!< x [rad, rad/s, rad, rad/s, N m]
};

}  // namespace psofnn
