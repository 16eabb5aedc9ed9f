#include "psofnn/algorithm/modes.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "psofnn/algorithm/dynamics.hpp"

namespace psofnn {

Mode first_mode(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q) {
  const int n = model.dof();
  require_size(q.size(), n, "first_mode: q");
  require_finite(q, "first_mode: q");
  std::vector<int> flexible;
  for (int j = 0; j < n; ++j) {
    if (model.links()[j].flexibility.is_flexible()) flexible.push_back(j);
  }
  if (flexible.empty()) throw InvalidInputError("first_mode: the model '" + model.name() + "' has no flexible joint");
  Dynamics dynamics(model);
  const MatrixJ& full = dynamics.mass_matrix(VectorJ(q));
  const auto m = static_cast<Eigen::Index>(flexible.size());
  Eigen::MatrixXd mass(m, m), stiffness = Eigen::MatrixXd::Zero(m, m), damping = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index a = 0; a < m; ++a) {
    for (Eigen::Index b = 0; b < m; ++b) mass(a, b) = full(flexible[a], flexible[b]);
    stiffness(a, a) = model.links()[flexible[a]].flexibility.stiffness;
    damping(a, a) = model.links()[flexible[a]].flexibility.damping;
  }
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(stiffness, mass);
  if (solver.info() != Eigen::Success) throw FailureError("first_mode: the generalized eigenproblem failed");
  const double omega = std::sqrt(solver.eigenvalues()[0]);
  const Eigen::VectorXd phi = solver.eigenvectors().col(0);
  Mode mode;
  mode.frequency_hz = omega / (2.0 * M_PI);
  mode.damping_ratio = phi.dot(damping * phi) / (2.0 * omega * phi.dot(mass * phi));
  return mode;
}

}  // namespace psofnn
