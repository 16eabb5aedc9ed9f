#include "robots.hpp"
#include "psofnn/io/robot_file.hpp"

#include <Eigen/Geometry>

#include "support.hpp"

namespace psofnn::testing {

RobotModel paper3() { return io::load_robot(preset_path("paper3")); }
RobotModel arm7() { return io::load_robot(preset_path("arm7")); }

VectorJ vec(std::initializer_list<double> values) {
  VectorJ v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double x : values) v[i++] = x;
  return v;
}

VectorJ random_vector(std::mt19937_64& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  VectorJ v(n);
  for (int i = 0; i < n; ++i) v(i) = u(rng);
  return v;
}

Eigen::VectorXd uniform_vector(std::mt19937_64& rng, Eigen::Index n, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

RobotModel random_chain(std::mt19937_64& rng, int dof, DhConvention convention, bool allow_prismatic) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.05, 1.0);
  std::vector<LinkSpec> links(dof);
  for (int i = 0; i < dof; ++i) {
    LinkSpec& l = links[i];
    l.dh.a = 0.5 * u(rng);
    l.dh.alpha = M_PI * u(rng);
    l.dh.d = 0.5 * u(rng);
    l.dh.theta = M_PI * u(rng);
    l.dh.type = (allow_prismatic && u(rng) > 0.6) ? JointType::Prismatic : JointType::Revolute;
    l.inertia.mass = 0.2 + 3.0 * pos(rng);
    l.inertia.com = Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng));
    // Principal moments from a random box: the triangle inequality holds by construction.
    const double x = pos(rng), y = pos(rng), z = pos(rng);
    const double m = l.inertia.mass;
    const Eigen::Vector3d moments(m * (y * y + z * z) / 12.0, m * (x * x + z * z) / 12.0, m * (x * x + y * y) / 12.0);
    const Eigen::Matrix3d rot = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    Eigen::Matrix3d inertia = rot * moments.asDiagonal() * rot.transpose();
    l.inertia.inertia = 0.5 * (inertia + inertia.transpose());
  }
  return RobotModel::from_dh("random", convention, links, Eigen::Vector3d(u(rng), u(rng), -9.81),
                             Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)));
}

void for_random_chains(std::mt19937_64& rng, int trials, int first_dof, int dof_count,
                       const std::function<void(const RobotModel&)>& check) {
  for (int trial = 0; trial < trials; ++trial) {
    const DhConvention convention = trial % 2 ? DhConvention::Modified : DhConvention::Standard;
    check(random_chain(rng, first_dof + trial % dof_count, convention));
  }
}

}  // namespace psofnn::testing
