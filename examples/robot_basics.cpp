// Load the paper's 3-DOF arm, print its tool pose, Jacobian and dynamics at one state.
#include <iostream>

#include "psofnn/psofnn.hpp"

int main() {
  const psofnn::RobotModel robot = psofnn::io::load_robot(PSOFNN_DATA "/paper3.yaml");
  std::cout << robot.describe();

  psofnn::Kinematics kinematics(robot);
  psofnn::Dynamics dynamics(robot);
  psofnn::VectorJ q(3), qd(3), qdd(3);
  q << 0.0, 0.3, -0.6;
  qd << 0.5, -0.2, 0.1;
  qdd << 1.0, 0.0, -1.0;

  std::cout << "tool pose:\n" << kinematics.tool_pose(q).matrix() << "\n";
  std::cout << "jacobian:\n" << kinematics.compute_jacobian(q) << "\n";
  std::cout << "mass matrix:\n" << dynamics.mass_matrix(q) << "\n";
  std::cout << "inverse dynamics tau: " << dynamics.inverse_dynamics(q, qd, qdd).transpose() << "\n";
  std::cout << "forward dynamics qdd: " << dynamics.forward_dynamics(q, qd, dynamics.tau).transpose() << "\n";
  return 0;
}
