#pragma once
//! The interface every joint torque controller implements (one concept per header: pid.hpp,
//! computed_torque.hpp, fnn_controller.hpp; controller_spec.hpp names them all). Every compute()
//! call is allocation-free; parameters form a flat vector for the planner's PSO.
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "psofnn/trajectory/trajectory.hpp"

namespace psofnn {

struct ControllerSpec;

//! What the controller sees in one cycle (sensor values, not the true state).
struct Measurement {
  VectorJ q;       //!< link-side encoder angles [rad]
  VectorJ qd;      //!< link-side speed estimates [rad/s]
  VectorJ theta;   //!< motor-side encoder angles (= q for rigid joints) [rad]
  VectorJ thetad;  //!< motor-side speed estimates [rad/s]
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

//! How far a membership may move from its configured (centre, width), while learning and in a
//! search: the centre within kMembershipReach widths, the width within a factor kMembershipReach^2
//! either way [-].
inline constexpr double kMembershipReach = 2.0;

//! A run of consecutive parameters() entries of one kind, e.g. the kp of every joint.
struct ParameterBlock {
  std::string name;                          //!< "kp", "network.centre", ...: the entries' names start so
  ParameterKind kind = ParameterKind::Gain;  //!< what the entries are
  int rows = 0;     //!< 0: one entry `name`; else entries name[r] (columns 0) or name[r][c], row-major [-]
  int columns = 0;  //!< see rows [-]
  //! Per entry, the magnitude a search box is sized by (empty for a learning rate): a gain's default
  //! (a link-side gain, which starts at 0, takes its motor-side gain's); a centre's membership width;
  //! a width's floor; a weight's torque limit (tau_max of its output) [units of the entries].
  Eigen::VectorXd scale;

  //! Entries [-].
  int size() const { return std::max(rows, 1) * std::max(columns, 1); }
};

//! One torque command per cycle from the reference and the measurements.
class Controller {
 public:
  virtual ~Controller() = default;
  virtual int dof() const = 0;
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
  //! The options this controller was built from, with the current parameters: make_controller of it
  //! builds an equal controller. A controller outside ControllerSpec (a user's own) runs in a loop
  //! but cannot be written: the default throws FailureError.
  virtual ControllerSpec spec() const;
  virtual std::unique_ptr<Controller> clone() const = 0;

 protected:
  //! Throws InvalidInputError naming the entry unless p has parameters().size() finite entries, the
  //! first `nonnegative` of them >= 0; allocation-free when valid.
  void check_parameters(const Eigen::Ref<const Eigen::VectorXd>& p, Eigen::Index nonnegative) const;
};

//! A controller whose tunable numbers are per-joint gain vectors of its options, in the order of
//! its field table.
template <typename Options>
class GainController : public Controller {
 public:
  //! One gain vector of the options and what it is.
  struct Field {
    const char* name;         //!< "kp", ...
    VectorJ Options::*gains;  //!< the options' vector
    ParameterKind kind;       //!< Gain or IntegralGain
    VectorJ Options::*scale;  //!< the options' vector that sizes its search box
  };

  int dof() const override { return n_; }
  const Eigen::VectorXd& parameters() const override { return parameters_; }
  void set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p) override {
    check_parameters(p, parameters_.size());
    parameters_ = p;
    for (int i = 0; i < fields(); ++i) options_.*fields_[i].gains = p.segment(i * n_, n_);
  }
  std::vector<ParameterBlock> parameter_blocks() const override {
    std::vector<ParameterBlock> blocks;
    for (const Field& f : fields_) blocks.push_back({f.name, f.kind, n_, 0, options_.*f.scale});
    return blocks;
  }
  const Options& options() const { return options_; }

 protected:
  //! Takes the gain vectors `table` names from the validated options as the parameters.
  GainController(int dof, const Options& options, std::vector<Field> table)
      : n_(dof), options_(options), fields_(std::move(table)) {
    parameters_.resize(fields() * n_);
    for (int i = 0; i < fields(); ++i) parameters_.segment(i * n_, n_) = options_.*fields_[i].gains;
  }

  int n_;
  Options options_;

 private:
  int fields() const { return static_cast<int>(fields_.size()); }

  std::vector<Field> fields_;
  Eigen::VectorXd parameters_;
};

}  // namespace psofnn
