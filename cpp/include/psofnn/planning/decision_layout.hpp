#pragma once
//! The PSO's decision vector (docs/design.md §7): the searched entries of the controller's parameter
//! vector, then the B-spline interior control points, and the box they are searched in. Both follow
//! from the blocks the controller declares (Controller::parameter_blocks()).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "psofnn/control/controller.hpp"
#include "psofnn/planning/planner_options.hpp"

namespace psofnn {

//! The PSO moves the first `parameters` entries of the controller's parameter vector, then the
//! interior control points (row-major).
struct DecisionLayout {
  int parameters = 0;       //!< searched controller parameters (the head of parameters()) [-]
  int interior_points = 0;  //!< searched B-spline interior points (0: the reference is fixed) [-]
  int dof = 0;              //!< joints of each interior point [-]

  //! Decision entries [-].
  int size() const { return parameters + interior_points * dof; }
};

//! How many leading entries of c's parameter vector the PSO searches: its leading blocks up to the
//! first that `search` leaves out (it leaves out parts of a network only, never gains).
int searched_parameters(const Controller& c, FnnSearch search);

//! The PSO's search space: the box, the starting point and the names of the decision entries.
struct SearchSpace {
  Eigen::VectorXd lower;           //!< per decision entry [units of the entry]
  Eigen::VectorXd upper;           //!< per decision entry
  Eigen::VectorXd guess;           //!< the untuned controller (clipped to the box) and the quintic
  std::vector<std::string> names;  //!< "kp[0]", ..., "interior[r][j]"
};

//! The one place the planner's box is built, from the blocks c declares: a gain in
//! [0, gain_range x its scale] (an integral gain: integral_range x), the learning rate in
//! [0, 4 x its value] (at least [0, 0.1]), a membership centre within kMembershipReach widths and a
//! width within a factor kMembershipReach^2 (at least its floor), an output weight within
//! +-fnn_weight_range x its torque scale; then each interior point within interior_range x the
//! joint's travel |qf - q0| (at least 0.01 rad) of the quintic's (quintic_interior, row-major).
SearchSpace search_space(const Controller& c, const DecisionLayout& layout, const Eigen::VectorXd& q0,
                         const Eigen::VectorXd& qf, const Eigen::MatrixXd& quintic_interior,
                         const PlannerOptions& options);

//! Writes decision x into the controller parameters p and the interior points, allocation-free.
void unpack(const DecisionLayout& layout, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXd& p,
            Eigen::MatrixXd& interior);

}  // namespace psofnn
