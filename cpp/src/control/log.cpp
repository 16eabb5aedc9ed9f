#include "psofnn/control/log.hpp"

namespace psofnn {

LoopLog::LoopLog(int dof_, int capacity, double period_) : dof(dof_), period(period_) {
  require(capacity >= 1, "steps", "must be >= 1", capacity);
  t.setZero(capacity);
  for (Rows* m : {&q_ref, &qd_ref, &q, &qd, &theta, &tau}) m->setZero(capacity, dof);
  tool.setZero(capacity, 3);
  links.setZero(capacity, 3 * dof);
  faults.setZero(capacity);
}

double LoopLog::bytes(int dof, int capacity) {
  // t, the 6 per-joint rows, links, tool; faults are 32-bit.
  return static_cast<double>(capacity) * (8.0 * (1.0 + 9.0 * dof + 3.0) + 4.0);
}

void LoopLog::clear() {
  size = 0;
  faults.setZero();
  first_fault = FaultCode::None;
  fault_cycle = -1;
}

}  // namespace psofnn
