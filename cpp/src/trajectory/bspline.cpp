#include "psofnn/trajectory/bspline.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "psofnn/trajectory/reference_spec.hpp"
#include "sampling.hpp"

namespace psofnn {

using namespace trajectory_detail;

namespace {

constexpr int kDegree = BSplineTrajectory::kDegree;
constexpr int kDerivatives = kDegree;  // all of them: they give each span's Taylor polynomial
using BasisDerivatives = std::array<std::array<double, kDegree + 1>, kDerivatives + 1>;

// Knot i of the uniform clamped knot vector on [0, 1] with `interior` inner knots.
double clamped_knot(int i, int interior) {
  return std::clamp(static_cast<double>(i - kDegree) / (interior + 1), 0.0, 1.0);
}

// Knot span holding u in [0, 1) on the uniform clamped knot vector with `interior` inner knots.
int knot_span(double u, int interior) {
  const int inner = static_cast<int>(std::floor(u * (interior + 1)));
  return kDegree + std::clamp(inner, 0, interior);
}

// The kDegree + 1 nonzero basis functions at u in `span` and all their derivatives with respect to u (Piegl & Tiller, The NURBS Book, algorithm A2.3), on the stack.
BasisDerivatives basis_derivatives(const Eigen::VectorXd& knots, int span, double u) {
  constexpr int p = kDegree;
  double ndu[p + 1][p + 1];
  double left[p + 1];
  double right[p + 1];
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[j] = u - knots[span + 1 - j];
    right[j] = knots[span + j] - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  BasisDerivatives ders{};
  for (int j = 0; j <= p; ++j) ders[0][j] = ndu[j][p];
  double a[2][p + 1];
  for (int r = 0; r <= p; ++r) {
    int s1 = 0;
    int s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= kDerivatives; ++k) {
      double d = 0.0;
      const int rk = r - k;
      const int pk = p - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = r - 1 <= pk ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        d += a[s2][k] * ndu[r][pk];
      }
      ders[k][r] = d;
      std::swap(s1, s2);
    }
  }
  double factor = p;
  for (int k = 1; k <= kDerivatives; ++k) {
    for (int j = 0; j <= p; ++j) ders[k][j] *= factor;
    factor *= p - k;
  }
  return ders;
}

// Elementary symmetric polynomial e_m of five values.
double elementary_symmetric(const std::array<double, kDegree>& x, int m) {
  std::array<double, kDegree + 1> e{};
  e[0] = 1.0;
  for (double v : x) {
    for (int k = kDegree; k >= 1; --k) e[k] += v * e[k - 1];
  }
  return e[m];
}

}  // namespace

BSplineTrajectory::BSplineTrajectory(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                     const Eigen::Ref<const Eigen::VectorXd>& qf, double duration,
                                     const Eigen::Ref<const Eigen::MatrixXd>& interior) {
  q0_ = joint_vector(q0, "BSplineTrajectory: q0");
  qf_ = joint_vector(qf, "BSplineTrajectory: qf");
  duration_ = duration;
  require_size(qf.size(), q0.size(), "BSplineTrajectory: qf (same size as q0)");
  check_duration(duration, "BSplineTrajectory");
  require_size(interior.cols(), q0.size(), "BSplineTrajectory: interior columns (one per joint)");
  const auto k = static_cast<int>(interior.rows());
  control_.resize(q0.size(), k + 6);
  for (int i = 0; i < 3; ++i) {
    control_.col(i) = q0_;
    control_.col(k + 3 + i) = qf_;
  }
  knots_.resize(k + 12);
  for (int i = 0; i < knots_.size(); ++i) knots_[i] = clamped_knot(i, k);
  taylor_.resize(q0.size(), (kDegree + 1) * (k + 1));
  set_interior(interior);
}

Eigen::MatrixXd BSplineTrajectory::quintic_interior(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                                    const Eigen::Ref<const Eigen::VectorXd>& qf,
                                                    int count) {
  const VectorJ start = joint_vector(q0, "BSplineTrajectory::quintic_interior: q0");
  const VectorJ goal = joint_vector(qf, "BSplineTrajectory::quintic_interior: qf");
  require_size(qf.size(), q0.size(), "BSplineTrajectory::quintic_interior: qf (same size as q0)");
  require(count >= 0, "BSplineTrajectory::quintic_interior", "count must be >= 0", count);
  // Control point i of a degree-5 polynomial is its polar form at knots u_{i+1}..u_{i+5}; for
  // 10u^3 - 15u^4 + 6u^5 that is e3 - 3 e4 + 6 e5 of those knots.
  Eigen::MatrixXd points(count, q0.size());
  for (int row = 0; row < count; ++row) {
    const int i = row + 3;
    std::array<double, kDegree> u{};
    for (int m = 0; m < kDegree; ++m) u[m] = clamped_knot(i + 1 + m, count);
    const double shape = elementary_symmetric(u, 3) - 3.0 * elementary_symmetric(u, 4) +
                         6.0 * elementary_symmetric(u, 5);
    points.row(row) = (start + shape * (goal - start)).transpose();
  }
  return points;
}

void BSplineTrajectory::set_interior(const Eigen::Ref<const Eigen::MatrixXd>& interior) {
  const int k = interior_count();
  // Checked before any message string is built: the planner calls this per particle.
  if (interior.rows() != k || interior.cols() != dof()) {
    require_size(interior.rows(), k, "BSplineTrajectory::set_interior: rows (interior points)");
    require_size(interior.cols(), dof(), "BSplineTrajectory::set_interior: columns (one per joint)");
  }
  if (!interior.allFinite()) require_finite(interior, "BSplineTrajectory: interior");
  control_.middleCols(3, k) = interior.transpose();
  update_taylor();
}

Eigen::MatrixXd BSplineTrajectory::interior() const {
  return control_.middleCols(3, interior_count()).transpose();
}

void BSplineTrajectory::update_taylor() {
  const int k = interior_count();
  for (int span = 0; span <= k; ++span) {
    const int s = span + kDegree;
    const BasisDerivatives ders = basis_derivatives(knots_, s, knots_[s]);
    double factorial = 1.0;
    for (int m = 0; m <= kDegree; ++m) {
      if (m > 0) factorial *= m;
      auto c = taylor_.col((kDegree + 1) * span + m);
      c.setZero();
      for (int j = 0; j <= kDegree; ++j) c += (ders[m][j] / factorial) * control_.col(span + j);
    }
  }
}

void BSplineTrajectory::sample(double t, TrajectorySample& out) const {
  if (sample_hold(t, duration_, control_.col(0), control_.col(control_.cols() - 1), out)) return;
  const double u = t / duration_;
  const int span = knot_span(u, interior_count());
  const double x = u - knots_[span];
  const auto c = taylor_.middleCols((kDegree + 1) * (span - kDegree), kDegree + 1);
  // Horner on the span's polynomial and on its derivatives.
  out.q = c.col(kDegree);
  out.qd = kDegree * c.col(kDegree);
  out.qdd = (kDegree * (kDegree - 1)) * c.col(kDegree);
  out.jerk = (kDegree * (kDegree - 1) * (kDegree - 2)) * c.col(kDegree);
  out.snap = (kDegree * (kDegree - 1) * (kDegree - 2) * (kDegree - 3)) * c.col(kDegree);
  for (int m = kDegree - 1; m >= 0; --m) {
    out.q = out.q * x + c.col(m);
    if (m >= 1) out.qd = out.qd * x + m * c.col(m);
    if (m >= 2) out.qdd = out.qdd * x + (m * (m - 1)) * c.col(m);
    if (m >= 3) out.jerk = out.jerk * x + (m * (m - 1) * (m - 2)) * c.col(m);
    if (m >= 4) out.snap = out.snap * x + (m * (m - 1) * (m - 2) * (m - 3)) * c.col(m);
  }
  const double inv_t = 1.0 / duration_;
  out.qd *= inv_t;
  out.qdd *= inv_t * inv_t;
  out.jerk *= inv_t * inv_t * inv_t;
  out.snap *= inv_t * inv_t * inv_t * inv_t;
}

std::unique_ptr<Trajectory> BSplineTrajectory::clone() const {
  return std::make_unique<BSplineTrajectory>(*this);
}

ReferenceSpec BSplineTrajectory::spec() const { return BSplineSpec{q0_, qf_, duration_, interior()}; }

std::unique_ptr<Trajectory> make_reference(const BSplineSpec& spec) {
  return std::make_unique<BSplineTrajectory>(spec.q0, spec.qf, spec.duration, spec.interior);
}

}  // namespace psofnn
