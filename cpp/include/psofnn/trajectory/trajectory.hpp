#pragma once
//! The interface of every joint-space reference, sampled allocation-free at any time (one concept
//! per header: quintic.hpp, bspline.hpp, scurve.hpp, shaped.hpp; reference_spec.hpp names them all).
//! Every reference is rest-to-rest: outside the open interval (0, duration) sample() writes the
//! start (t <= 0) or the goal (t >= duration) exactly, with zero velocity, acceleration and jerk.
//! sample() throws InvalidInputError for a NaN time (the only input it can reject) and never allocates.
#include <memory>
#include <string>

#include "psofnn/common.hpp"
#include "psofnn/model/robot_model.hpp"

namespace psofnn {

struct ReferenceSpec;

//! One sample of a joint trajectory.
struct TrajectorySample {
  VectorJ q;     //!< position [rad or m]
  VectorJ qd;    //!< velocity [rad/s]
  VectorJ qdd;   //!< acceleration [rad/s^2]
  VectorJ jerk;  //!< jerk [rad/s^3]
  VectorJ snap;  //!< snap, the fourth derivative (0 where the jerk is piecewise constant) [rad/s^4]
};

//! Base of every reference: a rest-to-rest move from start() to goal() over duration(). Before t = 0
//! it holds the start, after duration() the goal.
class Trajectory {
 public:
  virtual ~Trajectory() = default;
  int dof() const { return static_cast<int>(q0_.size()); }
  double duration() const { return duration_; }  //!< [s]
  //! The position held before t = 0 [rad or m].
  const VectorJ& start() const { return q0_; }
  //! The position held from duration() on [rad or m].
  const VectorJ& goal() const { return qf_; }
  //! Writes the sample at time t [s] into out (resized to dof, no heap use).
  virtual void sample(double t, TrajectorySample& out) const = 0;
  //! Independent copy, e.g. one per worker thread.
  virtual std::unique_ptr<Trajectory> clone() const = 0;
  //! The spec this reference was built from: make_reference of it builds an equal reference. A
  //! reference outside ReferenceSpec (a user's own) can be tracked but not written: the default
  //! throws FailureError.
  virtual ReferenceSpec spec() const;

 protected:
  // Every reference is one move, so its ends and duration live here (set by each constructor).
  VectorJ q0_;
  VectorJ qf_;
  double duration_ = 0.0;
};

}  // namespace psofnn
