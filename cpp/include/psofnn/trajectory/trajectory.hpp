#pragma once
//! Joint-space reference trajectories sampled allocation-free at any time.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "psofnn/common.hpp"
#include "psofnn/model/robot_model.hpp"

namespace psofnn {

//! One sample of a joint trajectory.
struct TrajectorySample {
  VectorJ q;     //!< position [rad or m]
  VectorJ qd;    //!< velocity [rad/s]
  VectorJ qdd;   //!< acceleration [rad/s^2]
  VectorJ jerk;  //!< jerk [rad/s^3]
};

//! Base of every reference: a rest-to-rest move from start() to goal() over duration(). Before t = 0
//! it holds the start, after duration() the goal.
class Trajectory {
 public:
  virtual ~Trajectory() = default;
  int dof() const { return static_cast<int>(q0_.size()); }
  double duration() const { return duration_; }  //!< [s]
  //! "quintic", "bspline", "scurve" or "shaped" (the YAML `reference.type`).
  virtual std::string type() const = 0;
  //! The position held before t = 0 [rad or m].
  const VectorJ& start() const { return q0_; }
  //! The position held from duration() on [rad or m].
  const VectorJ& goal() const { return qf_; }
  //! Writes the sample at time t [s] into out (resized to dof, no heap use).
  virtual void sample(double t, TrajectorySample& out) const = 0;
  //! Independent copy, e.g. one per worker thread.
  virtual std::unique_ptr<Trajectory> clone() const = 0;
  //! Free interior points that reshape the move, e.g. for the planner's PSO: the B-spline's
  //! control points; every other reference has none.
  virtual int interior_count() const { return 0; }
  //! Replaces the interior points (interior_count() x dof) without allocating.
  virtual void set_interior(const Eigen::Ref<const Eigen::MatrixXd>& interior);

 protected:
  // Every reference is one move, so its ends and duration live here (set by each constructor).
  VectorJ q0_;
  VectorJ qf_;
  double duration_ = 0.0;
};

// Every trajectory below is rest-to-rest: outside the open interval (0, duration) sample() writes the
// start (t <= 0) or the goal (t >= duration) exactly, with zero velocity, acceleration and jerk.
// sample() throws InvalidInputError for a NaN time (the only input it can reject) and never allocates.

//! Quintic point-to-point move per joint: q = q0 + (qf - q0)(10s^3 - 15s^4 + 6s^5), s = t/T, so the
//! velocity and the acceleration are zero at both ends.
class QuinticTrajectory final : public Trajectory {
 public:
  //! q0, qf: start and goal [rad or m], 1..kMaxDof values; duration > 0 [s].
  QuinticTrajectory(const Eigen::Ref<const Eigen::VectorXd>& q0,
                    const Eigen::Ref<const Eigen::VectorXd>& qf, double duration);
  std::string type() const override { return "quintic"; }
  void sample(double t, TrajectorySample& out) const override;
  std::unique_ptr<Trajectory> clone() const override;
};

//! Clamped quintic (degree 5) B-spline per joint on a uniform clamped knot vector over [0, T].
//! Control points: q0 three times, the k free interior points, qf three times. The repeated end
//! points pin the end positions and make the velocity and the acceleration zero at both ends for any
//! interior points; with k = 0 the curve is exactly the quintic point-to-point move. Derivatives up
//! to jerk are analytic: whenever the control points change, each knot span's polynomial is stored as
//! its Taylor coefficients at the span start (from Piegl & Tiller's basis-function derivatives, The
//! NURBS Book A2.3), so sample() is one Horner evaluation.
class BSplineTrajectory final : public Trajectory {
 public:
  static constexpr int kDegree = 5;

  //! q0, qf: end positions [rad or m]; duration > 0 [s]; interior: k x dof free control points
  //! [rad or m], k >= 0 (a 0 x dof matrix gives the quintic move).
  BSplineTrajectory(const Eigen::Ref<const Eigen::VectorXd>& q0,
                    const Eigen::Ref<const Eigen::VectorXd>& qf, double duration,
                    const Eigen::Ref<const Eigen::MatrixXd>& interior);

  //! The count x dof interior control points that make the spline coincide with the quintic move
  //! from q0 to qf (up to rounding): the quintic's polar form (blossom) at consecutive knots.
  static Eigen::MatrixXd quintic_interior(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                          const Eigen::Ref<const Eigen::VectorXd>& qf, int count);

  //! Replaces the interior control points (same k x dof shape) without allocating.
  void set_interior(const Eigen::Ref<const Eigen::MatrixXd>& interior) override;
  //! The current k x dof interior control points [rad or m].
  Eigen::MatrixXd interior() const;
  int interior_count() const override { return static_cast<int>(control_.cols()) - 6; }

  std::string type() const override { return "bspline"; }
  void sample(double t, TrajectorySample& out) const override;
  std::unique_ptr<Trajectory> clone() const override;

 private:
  void update_taylor();  // recomputes taylor_ from control_, allocation-free

  Eigen::MatrixXd control_;  // dof x (k + 6): one control point per column
  Eigen::VectorXd knots_;    // k + 12 knots on the normalized interval [0, 1]
  Eigen::MatrixXd taylor_;   // dof x 6 (k + 1): span s, power m in column 6 s + m (normalized time)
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
  std::string type() const override { return "scurve"; }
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

//! ZVD input shaping of a base trajectory: the convolution of the base with three impulses of
//! amplitudes 1/(1+K)^2, 2K/(1+K)^2, K^2/(1+K)^2 (K = exp(-zeta pi / sqrt(1 - zeta^2))) at
//! 0, Td/2 and Td, Td = 1 / (f sqrt(1 - zeta^2)) the damped period. It cancels the residual
//! vibration of a mode of natural frequency f and damping ratio zeta, and its first derivative with
//! respect to f, so it tolerates a model error. Duration = base duration + Td.
//! Shapers that may nest (one per mode): a sample of a shaped reference samples its base three
//! times, so the nesting bounds one control cycle's reference cost at 3^4 = 81 base samples.
constexpr int kMaxShapingDepth = 4;

class ShapedTrajectory final : public Trajectory {
 public:
  //! base: copied (cloned), itself shaped at most kMaxShapingDepth - 1 times; frequency_hz > 0:
  //! undamped natural frequency of the mode [Hz]; damping_ratio in [0, 1) [-].
  ShapedTrajectory(const Trajectory& base, double frequency_hz, double damping_ratio);

  //! Impulse amplitudes (sum 1) [-].
  const std::array<double, 3>& amplitudes() const { return amplitudes_; }
  //! Impulse times [s].
  const std::array<double, 3>& impulse_times() const { return times_; }
  //! The trajectory before shaping.
  const Trajectory& base() const { return *base_; }
  double frequency_hz() const { return frequency_hz_; }    //!< the mode's natural frequency [Hz]
  double damping_ratio() const { return damping_ratio_; }  //!< the mode's damping ratio [-]
  int depth() const { return depth_; }                     //!< shapers in this reference, itself included
  std::string type() const override { return "shaped"; }
  void sample(double t, TrajectorySample& out) const override;
  std::unique_ptr<Trajectory> clone() const override;

 private:
  std::unique_ptr<Trajectory> base_;
  double frequency_hz_;
  double damping_ratio_;
  int depth_;
  std::array<double, 3> amplitudes_{};
  std::array<double, 3> times_{};
};

//! A joint limit a trajectory exceeds.
struct LimitViolation {
  int joint = 0;         //!< joint index (0-based)
  double time = 0.0;     //!< first sample time at which the limit is exceeded [s]
  std::string quantity;  //!< "q", "qd", "qdd" or "jerk"
  double value = 0.0;    //!< the sampled value there [rad, rad/s, rad/s^2 or rad/s^3]
  double limit = 0.0;    //!< the bound it crosses (q_min or q_max; -max or +max for the others)
};

//! Samples traj at 0, dt, 2 dt, ... and at its duration and reports, for every joint and quantity
//! (q, qd, qdd, jerk), the first sample beyond the limit, ordered by joint then quantity. A value
//! counts as beyond when it exceeds the bound by more than 1e-9 max(1, |bound|) (rounding slack).
//! limits: one per joint (infinity = unlimited); dt > 0 [s].
std::vector<LimitViolation> check_limits(const Trajectory& traj, const std::vector<JointLimits>& limits,
                                         double dt);

}  // namespace psofnn
