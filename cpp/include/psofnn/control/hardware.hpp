#pragma once
//! The boundary between the loop (controller and safety supervision) and the robot, real or
//! simulated: each cycle the loop reads the encoders, then writes the command.
#include <cstdint>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/control/encoder_filter.hpp"
#include "psofnn/control/log.hpp"

namespace psofnn {

//! What the loop sends the robot each cycle.
struct HardwareCommand {
  VectorJ tau;       //!< motor torques for the next period [N m]
  JointFlags brake;  //!< engage the joint's holding brake; a robot keeps it engaged until reset

  //! Sized for n joints: no torque, no brake.
  explicit HardwareCommand(int n = 0) : tau(VectorJ::Zero(n)), brake(JointFlags::Constant(n, false)) {}
};

//! Outcome of Hardware::write.
enum class HardwareStatus {
  Ok,        //!< the command was applied
  Diverged,  //!< a simulated robot's state left the finite range: nothing is integrated any more
  Lost,      //!< the robot did not confirm the command (a link to another process failed)
};

//! A robot behind the loop. read() and write() alternate, one of each per cycle; both are
//! allocation-free and never throw (what went wrong is in the sample or the status).
class Hardware {
 public:
  virtual ~Hardware() = default;
  virtual int dof() const = 0;
  //! Starts a run at rest at link angles `q_start` [rad] (a simulated robot is put there; a real one
  //! must be there); returns in q and theta the link and motor angles it starts at [rad].
  virtual void reset(const VectorJ& q_start, VectorJ& q, VectorJ& theta) = 0;
  //! The encoders' sample of the cycle at time t [s].
  virtual void read(double t, EncoderSample& sample) noexcept = 0;
  //! Applies the command from t [s] for `period` [s].
  virtual HardwareStatus write(double t, double period, const HardwareCommand& command) noexcept = 0;
  //! Fills the joint state and placement columns of the log's row k (q, qd, theta, tool, links)
  //! with what the robot's state was at the last read: a simulated robot's truth.
  virtual void record(LoopLog& log, int k) noexcept = 0;
};

//! Row k of the log's tool point and link origins at link angles q, from `dynamics`' placements
//! (which its next dynamics call at q reuses). Allocation-free: what every Hardware's record() and a
//! recorded run's log share.
void record_placements(Dynamics& dynamics, const Eigen::Ref<const VectorJ>& q, LoopLog& log, int k);

}  // namespace psofnn
