#pragma once
//! The PSO's decision vector (docs/design.md §7): the searched entries of the controller's parameter
//! vector, then the B-spline interior control points, and the box they are searched in. Both follow
//! from the blocks the controller declares (Controller::parameter_blocks()).
#include <Eigen/Core>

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

//! The controller's own box, with every gain in [0, gain_range x its block's scale] (integral gains:
//! integral_range x) and the network's output weights narrowed to fnn_weight_range of the
//! controller's box.
ParameterBounds search_box(const Controller& c, const PlannerOptions& options);

//! Writes decision x into the controller parameters p and the interior points, allocation-free.
void unpack(const DecisionLayout& layout, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXd& p,
            Eigen::MatrixXd& interior);

}  // namespace psofnn
