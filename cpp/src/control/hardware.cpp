#include "psofnn/control/hardware.hpp"

namespace psofnn {

void record_placements(Dynamics& dynamics, const Eigen::Ref<const VectorJ>& q, LoopLog& log, int k) {
  const FrameOrigins& links = dynamics.frame_origins(q);
  log.tool.row(k) = dynamics.tool_position.transpose();
  for (int i = 0; i < log.dof; ++i) log.links.block<1, 3>(k, 3 * i) = links.row(i);
}

}  // namespace psofnn
