#pragma once
//! The jerk-limited double-S move.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "psofnn/trajectory/trajectory.hpp"

namespace psofnn {

//! A double-S move's spec.
struct SCurveSpec {
  static constexpr const char* kType = "scurve";  //!< the spec's name (reference.type)

  Eigen::VectorXd q0;       //!< start [rad or m]
  Eigen::VectorXd qf;       //!< goal [rad or m]
  Eigen::VectorXd qd_max;   //!< speed limit per joint [rad/s]
  Eigen::VectorXd qdd_max;  //!< acceleration limit per joint [rad/s^2]
  Eigen::VectorXd jerk_max;  //!< jerk limit per joint [rad/s^3]
  std::optional<double> duration;  //!< stretched to this duration [s]; unset: the minimum time
};

//! Jerk-limited (double-S, seven-phase) rest-to-rest move per joint, all joints synchronized.
//! Each joint gets Biagiotti & Melchiorri's minimum-time double-S profile for its own
//! {qd_max, qdd_max, jerk_max} ("Trajectory Planning for Automatic Machines and Robots", §3.4, with
//! zero boundary velocities: phases jerk+, constant acceleration, jerk-, cruise and their mirror,
//! the acceleration or the cruise phase vanishing when the move is too short to reach the limit).
//! The common duration is the slowest joint's minimum time or a longer one given by the caller; a
//! joint whose minimum time T_i is shorter is slowed down by the time scaling q_i(t T_i / T), which
//! scales its peak speed, acceleration and jerk by T_i/T, (T_i/T)^2 and (T_i/T)^3: the limits stay
//! respected and every joint starts and stops together.
class SCurveTrajectory final : public Trajectory {
 public:
  //! Minimum-time move; q0, qf [rad or m]; the limits are positive and finite, one per joint
  //! [rad/s, rad/s^2, rad/s^3]. Throws when q0 == qf on every joint (no motion, zero duration).
  SCurveTrajectory(const Eigen::Ref<const Eigen::VectorXd>& q0,
                   const Eigen::Ref<const Eigen::VectorXd>& qf,
                   const Eigen::Ref<const Eigen::VectorXd>& qd_max,
                   const Eigen::Ref<const Eigen::VectorXd>& qdd_max,
                   const Eigen::Ref<const Eigen::VectorXd>& jerk_max);
  //! The same move stretched to duration [s], which must be >= the minimum time.
  SCurveTrajectory(const Eigen::Ref<const Eigen::VectorXd>& q0,
                   const Eigen::Ref<const Eigen::VectorXd>& qf,
                   const Eigen::Ref<const Eigen::VectorXd>& qd_max,
                   const Eigen::Ref<const Eigen::VectorXd>& qdd_max,
                   const Eigen::Ref<const Eigen::VectorXd>& jerk_max, double duration);

  //! Shortest duration the limits allow [s].
  double minimum_duration() const { return minimum_duration_; }
  const VectorJ& qd_max() const { return qd_max_; }      //!< speed limit per joint [rad/s]
  const VectorJ& qdd_max() const { return qdd_max_; }    //!< acceleration limit per joint [rad/s^2]
  const VectorJ& jerk_max() const { return jerk_max_; }  //!< jerk limit per joint [rad/s^3]
  ReferenceSpec spec() const override;
  void sample(double t, TrajectorySample& out) const override;
  std::unique_ptr<Trajectory> clone() const override;

  //! One joint's minimum-time double-S profile, in its own time tau = t * time_scale.
  struct Profile {
    double direction = 0.0;   //!< sign of qf - q0
    double jerk = 0.0;        //!< jerk during the jerk phases [rad/s^3]
    double peak_acc = 0.0;    //!< acceleration reached [rad/s^2]
    double peak_vel = 0.0;    //!< velocity reached [rad/s]
    double t_jerk = 0.0;      //!< length of one jerk phase [s]
    double t_acc = 0.0;       //!< length of the whole acceleration part [s]
    double t_cruise = 0.0;    //!< length of the constant-velocity part [s]
    double total = 0.0;       //!< minimum time of this joint [s]
    double time_scale = 1.0;  //!< total / common duration (<= 1)
  };

 private:
  // Validates and keeps the limits, and builds every joint's minimum-time profile.
  void plan(const Eigen::Ref<const Eigen::VectorXd>& qd_max,
            const Eigen::Ref<const Eigen::VectorXd>& qdd_max,
            const Eigen::Ref<const Eigen::VectorXd>& jerk_max);
  // Sets the common duration and slows every joint down to it.
  void stretch(double duration);

  VectorJ qd_max_, qdd_max_, jerk_max_;
  std::vector<Profile> profiles_;
  double minimum_duration_ = 0.0;
};

//! The reference of a spec (make_reference of reference_spec.hpp dispatches here).
std::unique_ptr<Trajectory> make_reference(const SCurveSpec& spec);

}  // namespace psofnn
