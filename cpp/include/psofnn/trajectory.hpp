#pragma once
//! Joint-space reference trajectories sampled allocation-free at any time.
#include <memory>

#include "psofnn/common.hpp"

namespace psofnn {

//! One sample of a joint trajectory.
struct TrajectorySample {
  VectorJ q;     //!< position [rad or m]
  VectorJ qd;    //!< velocity [rad/s]
  VectorJ qdd;   //!< acceleration [rad/s^2]
  VectorJ jerk;  //!< jerk [rad/s^3]
};

//! Base of every reference. Before t = 0 it holds the start, after duration() the goal.
class Trajectory {
 public:
  virtual ~Trajectory() = default;
  virtual int dof() const = 0;
  virtual double duration() const = 0;  //!< [s]
  //! Writes the sample at time t [s] into out (resized to dof, no heap use).
  virtual void sample(double t, TrajectorySample& out) const = 0;
  //! Independent copy, e.g. one per worker thread.
  virtual std::unique_ptr<Trajectory> clone() const = 0;
};

}  // namespace psofnn
