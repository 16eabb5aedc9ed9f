// The safe state's joint observer: its exact discretization against a fine RK4 step of the
// continuous joint, its poles where the design puts them, and an unbiased estimate under a load
// the nominal model does not know.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>

#include "psofnn/control/joint_observer.hpp"

namespace psofnn {
namespace {

using Vector5d = JointObserver::Vector5d;

struct Joint {
  double b, m, k, d;
};
// paper3's joint 3 (rotor heavier than link) and arm7_flex's joint 5 (a stiff spring on a light link).
constexpr Joint kJoints[] = {{0.004, 0.00227, 8.0, 0.005}, {0.1, 0.00954, 6500.0, 1.0}};
constexpr double kPeriod = 1e-3;

Vector5d derivative(const Joint& j, const Vector5d& x, double u) {
  const double spring = j.k * (x[0] - x[2]) + j.d * (x[1] - x[3]);
  Vector5d dx;
  dx << x[1], (u - spring) / j.b, x[3], (spring - x[4]) / j.m, 0.0;
  return dx;
}

Vector5d rk4(const Joint& j, Vector5d x, double u, double period, int steps) {
  const double h = period / steps;
  for (int i = 0; i < steps; ++i) {
    const Vector5d k1 = derivative(j, x, u), k2 = derivative(j, x + 0.5 * h * k1, u);
    const Vector5d k3 = derivative(j, x + 0.5 * h * k2, u), k4 = derivative(j, x + h * k3, u);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

JointObserver designed(const Joint& j) {
  JointObserver o;
  o.design(j.b, j.m, j.k, j.d, kPeriod);
  return o;
}

TEST(JointObserver, DiscretizationIsExact) {
  for (const Joint& j : kJoints) {
    const JointObserver o = designed(j);
    Vector5d x;
    x << 0.01, -0.2, 0.004, 0.3, 0.05;
    const Vector5d fine = rk4(j, x, 0.7, kPeriod, 2000);
    const Vector5d exact = o.transition * x + o.input * 0.7;
    EXPECT_LT((exact - fine).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + fine.cwiseAbs().maxCoeff())) << j.k;
  }
}

TEST(JointObserver, ErrorPolesAreTheDesignedOnes) {
  for (const Joint& j : kJoints) {
    const JointObserver o = designed(j);
    JointObserver::Matrix5d error = o.transition;
    error.col(2) -= o.gain;  // A - L c, c picking q
    Eigen::Matrix<double, 5, 1> moduli = error.eigenvalues().cwiseAbs();
    std::sort(moduli.data(), moduli.data() + 5);
    const double w = std::sqrt(j.k * (j.b + j.m) / (j.b * j.m));
    const double zeta = JointObserver::kDamping;
    const double expected[] = {std::exp(-zeta * w * kPeriod), std::exp(-zeta * w * kPeriod),
                               std::exp(-0.5 * zeta * w * kPeriod), std::exp(-0.5 * zeta * w * kPeriod),
                               std::exp(-0.25 * w * kPeriod)};
    std::vector<double> sorted(expected, expected + 5);
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(moduli[i], sorted[i], 1e-9) << j.k << " pole " << i;
  }
}

// At rest under a load w the model does not know (the motor pushing u = w against it), the estimate
// of the motor angle converges to the true one, theta = q + w / K; without the load state it would
// stay off by w / K.
TEST(JointObserver, ConvergesUnbiasedUnderAnUnknownLoad) {
  for (const Joint& j : kJoints) {
    JointObserver o = designed(j);
    const double load = 0.2;
    Vector5d plant;
    plant << load / j.k, 0.0, 0.0, 0.0, load;
    o.start(Vector5d::Zero());
    for (int i = 0; i < 2000; ++i) {
      o.update(load, plant[2]);
      plant = o.transition * plant + o.input * load;
    }
    EXPECT_NEAR(o.state[0], load / j.k, 1e-9) << j.k;
    EXPECT_NEAR(o.state[1], 0.0, 1e-9) << j.k;
    EXPECT_NEAR(o.state[4], load, 1e-7) << j.k;
  }
}

}  // namespace
}  // namespace psofnn
