#include "psofnn/control/joint_observer.hpp"

#include <cmath>
#include <complex>

#include <Eigen/LU>

namespace psofnn {

namespace {

using Matrix5d = JointObserver::Matrix5d;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// exp(X) by scaling and squaring of a Taylor series: X is one period of a joint's dynamics, whose
// norm scaled by 2^-s stays below 0.5, where 16 terms are exact to round-off.
Matrix6d exponential(const Matrix6d& x) {
  const double norm = x.cwiseAbs().rowwise().sum().maxCoeff();
  int squarings = 0;
  while (norm / std::ldexp(1.0, squarings) > 0.5 && squarings < 60) ++squarings;
  const Matrix6d y = x / std::ldexp(1.0, squarings);
  Matrix6d term = Matrix6d::Identity(), sum = Matrix6d::Identity();
  for (int k = 1; k <= 16; ++k) {
    term = term * y / static_cast<double>(k);
    sum += term;
  }
  for (int i = 0; i < squarings; ++i) sum = sum * sum;
  return sum;
}

// (A - z I)(A - conj(z) I) for the discrete pole z of a continuous pair at frequency w, damping zeta.
Matrix5d pole_pair(const Matrix5d& a, double w, double zeta, double period) {
  const std::complex<double> s(-zeta * w, w * std::sqrt(1.0 - zeta * zeta));
  const std::complex<double> z = std::exp(s * period);
  return a * a - 2.0 * z.real() * a + std::norm(z) * Matrix5d::Identity();
}

}  // namespace

void JointObserver::design(double rotor_inertia, double link_inertia, double stiffness, double damping,
                           double period) {
  const double b = rotor_inertia, m = link_inertia, k = stiffness, d = damping;
  Matrix6d x = Matrix6d::Zero();
  x.block<5, 5>(0, 0) << 0, 1, 0, 0, 0,    //
      -k / b, -d / b, k / b, d / b, 0,     //
      0, 0, 0, 1, 0,                       //
      k / m, d / m, -k / m, -d / m, -1 / m,  //
      0, 0, 0, 0, 0;
  x(1, 5) = 1.0 / b;
  const Matrix6d e = exponential(x * period);
  transition = e.block<5, 5>(0, 0);
  input = e.block<5, 1>(0, 5);
  // Ackermann's formula on the dual system: L = phi(A) O^-1 e5, O the observability matrix of q.
  Matrix5d observability;
  Eigen::Matrix<double, 1, 5> row = Eigen::Matrix<double, 1, 5>::Unit(2);
  for (int i = 0; i < 5; ++i) {
    observability.row(i) = row;
    row = row * transition;
  }
  const double free_free = std::sqrt(k * (b + m) / (b * m));
  const double load_pole = std::exp(-0.25 * free_free * period);
  const Matrix5d phi = pole_pair(transition, free_free, kDamping, period) *
                       pole_pair(transition, 0.5 * free_free, kDamping, period) *
                       (transition - load_pole * Matrix5d::Identity());
  gain = phi * observability.inverse() * Vector5d::Unit(4);
  state.setZero();
}

}  // namespace psofnn
