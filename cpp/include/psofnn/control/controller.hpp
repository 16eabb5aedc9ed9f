#pragma once
//! Joint torque controllers behind one interface: PID, computed-torque and the FNN controller.
//! Every compute() call is allocation-free; parameters form a flat vector for the PSO.
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/learning/fnn.hpp"
#include "psofnn/trajectory/trajectory.hpp"

namespace psofnn {

//! What the controller sees in one cycle (sensor values, not the true state).
struct Measurement {
  VectorJ q;       //!< link-side encoder angles [rad]
  VectorJ qd;      //!< link-side speed estimates [rad/s]
  VectorJ theta;   //!< motor-side encoder angles (= q for rigid joints) [rad]
  VectorJ thetad;  //!< motor-side speed estimates [rad/s]
};

//! A decision vector's box, as the planner's PSO uses it.
struct ParameterBounds {
  Eigen::VectorXd lower;  //!< per parameter, in the layout of parameters()
  Eigen::VectorXd upper;  //!< per parameter
};

//! What the entries of a parameter block are, so that a search over them can size its box.
enum class ParameterKind {
  Gain,          //!< a feedback gain (>= 0)
  IntegralGain,  //!< an integral gain (>= 0)
  LearningRate,  //!< the online learning rate (>= 0)
  Centre,        //!< membership centres of the network
  Width,         //!< membership widths of the network
  Weight,        //!< output weights (torques) of the network
};

//! A run of consecutive parameters() entries of one kind, e.g. the kp of every joint.
struct ParameterBlock {
  std::string name;                          //!< "kp", "network.centre", ...: the entries' names start so
  ParameterKind kind = ParameterKind::Gain;  //!< what the entries are
  int rows = 0;     //!< 0: one entry `name`; else entries name[r] (columns 0) or name[r][c], row-major [-]
  int columns = 0;  //!< see rows [-]
  //! Gains: the default magnitude of each entry, which a search range scales (a link-side gain, which
  //! starts at 0, takes its motor-side gain's) [units of the entries]; empty for the other kinds.
  Eigen::VectorXd scale;

  //! Entries [-].
  int size() const { return std::max(rows, 1) * std::max(columns, 1); }
};

//! One torque command per cycle from the reference and the measurements.
class Controller {
 public:
  virtual ~Controller() = default;
  virtual int dof() const = 0;
  //! "pid", "computed_torque" or "fnn" (the YAML `controller.type`).
  virtual std::string type() const = 0;
  //! Clears the internal state (integrators, filters, learned FNN parameters) back to the state
  //! after the last set_parameters(). Allocation-free.
  virtual void reset() = 0;
  //! Torque command [N m], within +-tau_max of the nominal model; dt: control period [s].
  virtual const VectorJ& compute(const TrajectorySample& reference, const Measurement& measured,
                                 double dt) = 0;
  //! The tunable numbers as one flat vector (see parameter_names()).
  virtual const Eigen::VectorXd& parameters() const = 0;
  //! Validates (size, finiteness, sign) and takes the values; allocation-free when valid.
  virtual void set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p) = 0;
  //! The parameters() layout, block by block.
  virtual std::vector<ParameterBlock> parameter_blocks() const = 0;
  //! One name per parameter, e.g. "kp[0]", "network.centre[2][5]" (from parameter_blocks()).
  std::vector<std::string> parameter_names() const;
  //! A sensible search box around the current values for the PSO.
  virtual ParameterBounds parameter_bounds() const = 0;
  virtual std::unique_ptr<Controller> clone() const = 0;
};

//! The parameters of a controller whose tunable numbers are per-joint gain vectors of its options:
//! the vectors in the order of its field table, each within [0, max(4 x its value, its floor)] for the PSO.
template <typename Options>
class GainController : public Controller {
 public:
  //! One gain vector of the options and what it is.
  struct Field {
    const char* name;         //!< "kp", ...
    VectorJ Options::*gains;  //!< the options' vector
    ParameterKind kind;       //!< Gain or IntegralGain
    VectorJ Options::*scale;  //!< the options' vector that scales its search range
    double floor;             //!< least upper bound of its box (units of the gain)
  };

  int dof() const override { return n_; }
  const Eigen::VectorXd& parameters() const override { return parameters_; }
  void set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p) override;
  std::vector<ParameterBlock> parameter_blocks() const override;
  ParameterBounds parameter_bounds() const override;
  const Options& options() const { return options_; }

 protected:
  //! Takes the gain vectors `table` names from the validated options as the parameters.
  GainController(int dof, const Options& options, std::vector<Field> table);

  int n_;
  Options options_;

 private:
  int fields() const { return static_cast<int>(fields_.size()); }

  std::vector<Field> fields_;
  Eigen::VectorXd parameters_;
};

//! Motor-side (collocated) PD with gravity and spring-deflection feed-forward, shared by the PID and
//! the FNN controller: theta_ref = q_ref + (g_nom(q_ref) + tau_extra) / K for a flexible joint
//! (q_ref for a rigid one), tau = g_nom(q_ref) + tau_extra + kp (theta_ref - theta) + kd (qd_ref - thetad).
class CollocatedPd {
 public:
  CollocatedPd(const RobotModel& nominal, bool gravity_feedforward);
  int dof() const { return static_cast<int>(stiffness_.size()); }
  //! Feed-forward gravity at q_ref [N m] and the PD feedback with `extra` [N m] fed forward.
  void compute(const TrajectorySample& reference, const Measurement& measured, const VectorJ& kp,
               const VectorJ& kd, const VectorJ& extra);
  VectorJ feedforward;  //!< g_nom(q_ref) [N m] (zero without gravity feed-forward)
  VectorJ feedback;     //!< kp (theta_ref - theta) + kd (qd_ref - thetad) [N m]
  VectorJ motor_error;  //!< theta_ref - theta [rad]

 private:
  Dynamics nominal_;
  bool gravity_feedforward_;
  VectorJ stiffness_;  // 0 for rigid joints
};

//! PID gains and options; vectors hold one value per joint.
struct PidOptions {
  VectorJ kp;  //!< motor-side proportional gain [N m/rad]
  VectorJ ki;  //!< integral gain on the link-side error [N m/(rad s)]
  VectorJ kd;  //!< motor-side derivative gain [N m s/rad]
  //! Link-side proportional gain on q_ref - q [N m/rad]; empty (with link_kd): no link-side PD.
  VectorJ link_kp;
  VectorJ link_kd;  //!< link-side derivative gain on qd_ref - qd [N m s/rad]; empty with link_kp
  double derivative_cutoff_hz = 100.0;  //!< first-order filter on the error derivative [Hz]
  bool gravity_feedforward = true;      //!< add g_nom(q_ref) and its spring deflection

  void validate(int dof, const std::string& where = "controller") const;
  //! Whether the link-side PD is configured (then it is part of the parameters).
  bool link_feedback() const { return link_kp.size() > 0; }
};

//! Per joint: tau = g_nom(q_ref) + kp e_m + kd D[e_m] + ki integral(q_ref - q) dt
//!                  [+ link_kp (q_ref - q) + link_kd (qd_ref - qd)], where
//! e_m = theta_ref - theta is the motor-side error (theta_ref = q_ref + g_nom(q_ref)/K on a
//! flexible joint, q_ref and theta = q on a rigid one) and D[.] the backward difference of e_m
//! through a first-order low-pass. Anti-windup by conditional integration: the integrator stops
//! while the output is saturated at tau_max and the error would drive it further out.
//! The optional link-side PD sees what the FNN controller sees (link-side error and rate).
//! parameters(): kp[0..n), ki[0..n), kd[0..n), then link_kp, link_kd when configured.
class Pid final : public GainController<PidOptions> {
 public:
  Pid(const RobotModel& nominal, const PidOptions& options);
  std::string type() const override { return "pid"; }
  void reset() override;
  const VectorJ& compute(const TrajectorySample& reference, const Measurement& measured, double dt) override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<Pid>(*this); }

 private:
  CollocatedPd pd_;
  VectorJ tau_max_, zero_, integral_, derivative_, previous_error_, tau_;
  bool first_ = true;
  double filter_dt_ = 0.0, filter_a_ = 0.0;  // derivative filter coefficient for the period filter_dt_
};

//! Computed-torque gains; vectors hold one value per joint.
struct ComputedTorqueOptions {
  VectorJ kp;        //!< outer-loop stiffness [1/s^2]
  VectorJ kd;        //!< outer-loop damping [1/s]
  VectorJ motor_kp;  //!< motor-side PD for flexible joints [N m/rad] (ignored when rigid)
  VectorJ motor_kd;  //!< [N m s/rad] (ignored when rigid)

  void validate(int dof, bool flexible, const std::string& where = "controller") const;
};

//! tau_l = M_nom(q) (qdd_ref + kd (qd_ref - qd) + kp (q_ref - q)) + C_nom(q, qd) qd + g_nom(q) on the
//! link side. Rigid joints apply tau_l. Flexible joints apply it through the motor with the spring
//! fed forward, tau = tau_l + B qdd_ref + motor_kp (theta_ref - theta) + motor_kd (qd_ref - thetad),
//! theta_ref = q_ref + tau_l / K: the approximation neglects the spring dynamics (the link follows
//! the motor quasi-statically), which holds well below the joint's elastic mode.
//! parameters(): kp, kd, then motor_kp, motor_kd when the nominal model is flexible.
class ComputedTorque final : public GainController<ComputedTorqueOptions> {
 public:
  ComputedTorque(const RobotModel& nominal, const ComputedTorqueOptions& options);
  std::string type() const override { return "computed_torque"; }
  void reset() override {}
  const VectorJ& compute(const TrajectorySample& reference, const Measurement& measured, double dt) override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<ComputedTorque>(*this); }

 private:
  Dynamics nominal_;
  VectorJ stiffness_, rotor_, tau_max_, qdd_, tau_;
};

//! FNN controller gains and learning options.
struct FnnControllerOptions {
  VectorJ kp;                  //!< motor-side PD [N m/rad]
  VectorJ kd;                  //!< [N m s/rad]
  double learning_rate = 0.0;  //!< feedback-error learning rate (0: no online learning) [-]
  bool gravity_feedforward = true;  //!< add g_nom(q_ref) and its spring deflection
  //! Leakage, normalized rate and dead zone of the online learning [-, -, N m] (defaults chosen by
  //! the hold and large-rate measurements of docs/decisions.md, "The online learning rule").
  LearningRule learning = [] {
    LearningRule r;
    r.leakage = 0.01;
    r.normalized = true;
    r.dead_zone = 0.0;
    r.memberships = false;
    return r;
  }();
  //! Project the learned network onto the box around its configured parameters: centres within two
  //! widths, widths within 1/4 to 4 times, each rule weight within projection_weight_range x tau_max
  //! (10 N m where unlimited) of its configured value.
  bool projection = true;
  double projection_weight_range = 0.2;  //!< [-]
  //! Link-side integral gains, integrated as the Pid's [N m/(rad s)]; empty: no integral action.
  VectorJ ki;

  void validate(int dof, const std::string& where = "controller") const;
  bool integral() const { return ki.size() > 0; }
};

//! The collocated PD of CollocatedPd plus the FNN's torque y(x), fed forward through the spring.
//! x = (q_ref - q, qd_ref - qd): link-side errors and rates of every joint (2 dof inputs), dof outputs.
//! Feedback-error learning: each cycle the network takes one step with dE/dy = -tau_feedback, so
//! y moves towards y + tau_feedback and takes over the feedback's job, under options().learning and
//! the projection (the same box the planner's PSO searches), so the network stays bounded whatever
//! the learning rate.
//! With options().ki the link-side integral of the Pid adds to the command: the network's torque
//! is a function of the current errors, and the leakage pulls it back to its tuned values, so
//! alone it leaves a static error under a load it was not tuned for.
//! parameters(): kp[0..n), kd[0..n), ki[0..n) when configured, learning_rate, then the network's.
class FnnController final : public Controller {
 public:
  //! The network needs 2 dof inputs and dof outputs; it is copied.
  FnnController(const RobotModel& nominal, const FuzzyNeuralNetwork& network, const FnnControllerOptions& options);
  int dof() const override { return n_; }
  std::string type() const override { return "fnn"; }
  void reset() override;
  const VectorJ& compute(const TrajectorySample& reference, const Measurement& measured, double dt) override;
  const Eigen::VectorXd& parameters() const override { return parameters_; }
  void set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p) override;
  std::vector<ParameterBlock> parameter_blocks() const override;
  ParameterBounds parameter_bounds() const override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<FnnController>(*this); }
  const FnnControllerOptions& options() const { return options_; }
  //! The live network (parameters change while learning).
  const FuzzyNeuralNetwork& network() const { return network_; }
  //! The network's last output [N m].
  const VectorJ& fnn_torque() const { return fnn_torque_; }

 private:
  // The network block of parameter_bounds() around the network parameters p.
  // weight_range > 0: weights within that fraction of tau_max of p's; 0: within +-tau_max.
  void network_box(const Eigen::Ref<const Eigen::VectorXd>& p, double weight_range, Eigen::Ref<Eigen::VectorXd> lower,
                   Eigen::Ref<Eigen::VectorXd> upper) const;
  void set_projection();
  // Entries of parameters() before the network's.
  int head() const { return (options_.integral() ? 3 : 2) * n_ + 1; }

  int n_;
  FnnControllerOptions options_;
  FuzzyNeuralNetwork network_;
  Eigen::VectorXd parameters_;
  CollocatedPd pd_;
  Eigen::VectorXd x_, output_error_, box_lower_, box_upper_;
  VectorJ tau_max_, fnn_torque_, tau_, integral_;
};

//! The FNN controller's network: 2 dof inputs (errors, rates), dof outputs, `rules` rules whose
//! centres fill the box |error| <= error_range [rad], |rate| <= rate_range [rad/s].
FuzzyNeuralNetwork make_controller_network(int dof, int rules, std::uint64_t seed, double error_range = 0.05,
                                           double rate_range = 0.5);

}  // namespace psofnn
