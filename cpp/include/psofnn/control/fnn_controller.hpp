#pragma once
//! The paper's controller: a collocated PD plus a fuzzy neural network's torque, learning online.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "psofnn/control/collocated_pd.hpp"
#include "psofnn/control/controller.hpp"
#include "psofnn/control/option_fields.hpp"
#include "psofnn/learning/fnn.hpp"

namespace psofnn {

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
  //! Project the learned network onto the box around its configured parameters: centres within
  //! kMembershipReach widths, widths within 1/kMembershipReach^2 to kMembershipReach^2 times, each
  //! rule weight within projection_weight_range x tau_max (10 N m where unlimited) of its configured value.
  bool projection = true;
  double projection_weight_range = 0.2;  //!< [-]
  //! Link-side integral gains, integrated as the Pid's [N m/(rad s)]; empty: no integral action.
  VectorJ ki;
  CollocatedOptions collocated;  //!< flatness feed-forward, joint-torque feedback, payload estimate
  //! Cut-off of a first-order low-pass on the network's rate inputs qd_ref - qd, against encoder
  //! noise (docs/decisions.md, "The FNN on seven joints"), in [0, kMaxRateCutoff]; 0: unfiltered [Hz]
  double rate_cutoff_hz = 0.0;

  void validate(int dof, const std::string& where = "controller") const;
  bool integral() const { return ki.size() > 0; }
  //! The options' keys, in the order a loop config writes them (the network is written after them).
  static const std::vector<OptionField<FnnControllerOptions>>& fields();
};

//! An FNN controller's options and its configured networks: one coupled network of every joint's
//! errors (2 dof inputs, dof outputs: the paper's), or one per joint (2 inputs, 1 output each).
struct FnnControllerSpec {
  static constexpr const char* kType = "fnn";  //!< the spec's name (controller.type)

  FnnControllerOptions options;              //!< gains and learning
  std::vector<FuzzyNeuralNetwork> networks;  //!< the networks before online learning

  //! Throws InvalidInputError naming where + ".<key>" unless options and network suit the nominal model.
  void validate(const RobotModel& nominal, const std::string& where = "controller") const;
};

//! Highest rate-input cut-off a controller accepts [Hz].
inline constexpr double kMaxRateCutoff = 1e6;

//! Torque scale of an output weight whose joint has no torque limit [N m].
inline constexpr double kUnlimitedWeightScale = 10.0;

//! The collocated PD of CollocatedPd plus the FNN's torque y(x), fed forward through the spring.
//! x = (q_ref - q, qd_ref - qd): link-side errors and rates of every joint, the rates low-passed
//! (y += (1 - exp(-2 pi f dt)) (u - y), from 0 at reset) when options().rate_cutoff_hz = f > 0;
//! the PD and the integral see the unfiltered measurement. The paper's coupled
//! network maps all of x to every joint's torque (2 dof inputs, dof outputs); a per-joint network j
//! maps (x_j, x_{dof+j}) to joint j's torque, so M rules cover each joint's plane as densely on
//! seven joints as on one, and the parameters grow linearly with the joints at a fixed density.
//! Feedback-error learning: each cycle the network takes one step with dE/dy = -tau_feedback, so
//! y moves towards y + tau_feedback and takes over the feedback's job, under options().learning and
//! the projection, so the network stays bounded whatever the learning rate.
//! With options().ki the link-side integral of the Pid adds to the command: the network's torque
//! is a function of the current errors, and the leakage pulls it back to its tuned values, so
//! alone it leaves a static error under a load it was not tuned for.
//! options().collocated adds what CollocatedPd describes.
//! parameters(): kp[0..n), kd[0..n), ki[0..n) when configured, CollocatedPd's (torque_kp,
//! torque_kd, payload_rate) when configured, learning_rate, then the networks' centres (network 0's,
//! network 1's, ...), their widths, their weights: each kind in one run, so a search that stops at a
//! kind (FnnSearch) takes it from every network. With one network that is its parameters() layout.
class FnnController final : public Controller {
 public:
  //! One network of 2 dof inputs and dof outputs, or dof networks of 2 inputs and 1 output; copied.
  FnnController(const RobotModel& nominal, std::vector<FuzzyNeuralNetwork> networks,
                const FnnControllerOptions& options);
  //! The paper's controller: one coupled network.
  FnnController(const RobotModel& nominal, const FuzzyNeuralNetwork& network, const FnnControllerOptions& options)
      : FnnController(nominal, std::vector<FuzzyNeuralNetwork>{network}, options) {}
  int dof() const override { return n_; }
  void reset() override;
  const VectorJ& compute(const TrajectorySample& reference, const Measurement& measured, double dt) override;
  const Eigen::VectorXd& parameters() const override { return parameters_; }
  void set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p) override;
  std::vector<ParameterBlock> parameter_blocks() const override;
  ControllerSpec spec() const override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<FnnController>(*this); }
  const FnnControllerOptions& options() const { return options_; }
  //! The live networks (parameters change while learning).
  const std::vector<FuzzyNeuralNetwork>& networks() const { return networks_; }
  //! The live networks' parameters in the layout of parameters()' network part.
  Eigen::VectorXd network_parameters() const;
  //! The network's last output [N m].
  const VectorJ& fnn_torque() const { return fnn_torque_; }
  //! The payload estimate [kg] (0 without an estimator).
  double payload() const { return pd_.payload(); }

 private:
  // Where network k's centres, widths and weights start in the network part of parameters().
  struct Offsets {
    int centre, width, weight;
  };
  bool per_joint() const { return networks_.size() > 1; }
  void set_projection();
  void configure_networks();
  void learn();
  // Network k's own parameters() from the network part p of parameters(), and back.
  void gather(int k, const Eigen::Ref<const Eigen::VectorXd>& p, Eigen::Ref<Eigen::VectorXd> own) const;
  void scatter(int k, const Eigen::Ref<const Eigen::VectorXd>& own, Eigen::Ref<Eigen::VectorXd> p) const;
  // Entries of parameters() before CollocatedPd's, and before the networks'.
  int gains() const { return (options_.integral() ? 3 : 2) * n_; }
  int head() const { return gains() + pd_.parameter_count() + 1; }
  // Torque scale of joint j's weights [N m].
  double weight_scale(int j) const;
  // The block name of network k's parameters of this kind.
  std::string block_name(int k, const char* kind) const;

  int n_;
  FnnControllerOptions options_;
  std::vector<FuzzyNeuralNetwork> networks_;
  std::vector<Offsets> offsets_;
  int network_size_;  // entries of the network part of parameters()
  Eigen::VectorXd parameters_;
  CollocatedPd pd_;
  std::vector<Eigen::VectorXd> inputs_, errors_, own_, box_lower_, box_upper_;  // per network
  Eigen::VectorXd x_;
  VectorJ tau_max_, fnn_torque_, tau_, integral_;
  VectorJ rate_;  // the network's rate inputs, low-passed when rate_cutoff_hz > 0
};

//! The controller of a spec (make_controller of controller_spec.hpp dispatches here).
std::unique_ptr<Controller> make_controller(const FnnControllerSpec& spec, const RobotModel& nominal);

//! How the FNN controller's networks start: `rules` rules per network whose centres fill the box
//! |error| <= error_range, |rate| <= rate_range by a Latin hypercube of this seed (per-joint network
//! j: of seed x dof + j, distinct for every seed and joint).
struct FnnNetworkOptions {
  int rules = 15;              //!< fuzzy rules per network, in [1, 10000] [-]
  std::uint64_t seed = 0;      //!< the Latin hypercube's stream [-]
  double error_range = 0.05;   //!< centres span +-error_range on the angle errors [rad]
  double rate_range = 0.5;     //!< and +-rate_range on the rate errors [rad/s]
  bool per_joint = false;      //!< one network per joint; false: the paper's coupled network

  //! Throws InvalidInputError naming where + ".<key>" for a value out of range.
  void validate(const std::string& where = "network") const;
};

//! The FNN controller's networks, initialized as `options` say: one of 2 dof inputs (errors, rates)
//! and dof outputs, or (per_joint) dof of 2 inputs and 1 output.
std::vector<FuzzyNeuralNetwork> make_controller_networks(int dof, const FnnNetworkOptions& options = {});

}  // namespace psofnn
