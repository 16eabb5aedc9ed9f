#include "psofnn/trajectory/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

namespace psofnn {

namespace {

// Start and goal of a joint-space move: 1..kMaxDof finite values of matching size.
VectorJ joint_vector(const Eigen::Ref<const Eigen::VectorXd>& values, const std::string& where) {
  require(values.size() >= 1 && values.size() <= kMaxDof, where,
          "needs between 1 and " + std::to_string(kMaxDof) + " joint values",
          static_cast<double>(values.size()));
  require_finite(values, where);
  return values;
}

void check_duration(double duration, const std::string& where) {
  require(std::isfinite(duration) && duration > 0.0, where, "duration must be positive and finite [s]",
          duration);
}

void set_zero_derivatives(TrajectorySample& out, int dof) {
  out.qd.setZero(dof);
  out.qdd.setZero(dof);
  out.jerk.setZero(dof);
}

// Writes the held end point outside (0, duration); returns whether t lies there.
bool sample_hold(double t, double duration, const VectorJ& q0, const VectorJ& qf,
                 TrajectorySample& out) {
  if (std::isnan(t)) throw InvalidInputError("Trajectory::sample: time must not be NaN");
  if (t > 0.0 && t < duration) return false;
  out.q = t <= 0.0 ? q0 : qf;
  set_zero_derivatives(out, static_cast<int>(q0.size()));
  return true;
}

void resize_sample(TrajectorySample& out, int dof) {
  out.q.resize(dof);
  out.qd.resize(dof);
  out.qdd.resize(dof);
  out.jerk.resize(dof);
}

constexpr double kPi = 3.14159265358979323846;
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

// One joint's minimum-time double-S move over distance h > 0 (Biagiotti & Melchiorri §3.4, zero
// boundary velocities, so the acceleration and deceleration parts are mirror images).
SCurveTrajectory::Profile double_s_profile(double h, double v_max, double a_max, double j_max) {
  SCurveTrajectory::Profile p;
  p.jerk = j_max;
  // Does the move reach v_max? Acceleration part that reaches it, with or without hitting a_max.
  if (v_max * j_max >= a_max * a_max) {
    p.t_jerk = a_max / j_max;
    p.t_acc = p.t_jerk + v_max / a_max;
  } else {
    p.t_jerk = std::sqrt(v_max / j_max);
    p.t_acc = 2.0 * p.t_jerk;
  }
  p.t_cruise = h / v_max - p.t_acc;
  if (p.t_cruise < 0.0) {
    // Too short to cruise: h = a (t_acc - t_jerk) t_acc with a = a_max, or a triangular
    // acceleration (t_acc = 2 t_jerk) when even a_max is out of reach.
    p.t_cruise = 0.0;
    p.t_jerk = a_max / j_max;
    p.t_acc = 0.5 * (p.t_jerk + std::sqrt(p.t_jerk * p.t_jerk + 4.0 * h / a_max));
    if (p.t_acc < 2.0 * p.t_jerk) {
      p.t_jerk = std::cbrt(h / (2.0 * j_max));
      p.t_acc = 2.0 * p.t_jerk;
    }
  }
  p.peak_acc = j_max * p.t_jerk;
  p.peak_vel = p.peak_acc * (p.t_acc - p.t_jerk);
  p.total = 2.0 * p.t_acc + p.t_cruise;
  return p;
}

struct ScalarSample {
  double q, qd, qdd, jerk;
};

// Distance, velocity, acceleration and jerk at time s in [0, t_acc] of the acceleration part.
ScalarSample acceleration_part(const SCurveTrajectory::Profile& p, double s) {
  const double j = p.jerk;
  if (s < p.t_jerk) return {j * s * s * s / 6.0, 0.5 * j * s * s, j * s, j};
  if (s < p.t_acc - p.t_jerk) {
    const double a = p.peak_acc;
    return {a / 6.0 * (3.0 * s * s - 3.0 * p.t_jerk * s + p.t_jerk * p.t_jerk),
            a * (s - 0.5 * p.t_jerk), a, 0.0};
  }
  const double r = p.t_acc - s;
  return {0.5 * p.peak_vel * p.t_acc - p.peak_vel * r + j * r * r * r / 6.0,
          p.peak_vel - 0.5 * j * r * r, j * r, -j};
}

VectorJ positive_limits(const Eigen::Ref<const Eigen::VectorXd>& values, const std::string& where,
                        Eigen::Index dof) {
  require_size(values.size(), dof, where);
  for (Eigen::Index i = 0; i < dof; ++i) {
    require(std::isfinite(values[i]) && values[i] > 0.0, where + "[" + std::to_string(i) + "]",
            "must be positive and finite", values[i]);
  }
  return values;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
QuinticTrajectory::QuinticTrajectory(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                     const Eigen::Ref<const Eigen::VectorXd>& qf, double duration)
    : q0_(joint_vector(q0, "QuinticTrajectory: q0")),
      qf_(joint_vector(qf, "QuinticTrajectory: qf")),
      duration_(duration) {
  require_size(qf.size(), q0.size(), "QuinticTrajectory: qf (same size as q0)");
  check_duration(duration, "QuinticTrajectory");
}

void QuinticTrajectory::sample(double t, TrajectorySample& out) const {
  if (sample_hold(t, duration_, q0_, qf_, out)) return;
  const double s = t / duration_;
  const double inv_t = 1.0 / duration_;
  const double shape = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
  const double r = 1.0 - s;  // factored forms keep the relative precision near both ends
  const double shape_d = 30.0 * s * s * r * r * inv_t;
  const double shape_dd = 60.0 * s * r * (r - s) * inv_t * inv_t;
  const double shape_ddd = 60.0 * (1.0 + s * (-6.0 + 6.0 * s)) * inv_t * inv_t * inv_t;
  out.q = q0_ + shape * (qf_ - q0_);
  out.qd = shape_d * (qf_ - q0_);
  out.qdd = shape_dd * (qf_ - q0_);
  out.jerk = shape_ddd * (qf_ - q0_);
}

std::unique_ptr<Trajectory> QuinticTrajectory::clone() const {
  return std::make_unique<QuinticTrajectory>(*this);
}

// ---------------------------------------------------------------------------------------------
BSplineTrajectory::BSplineTrajectory(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                     const Eigen::Ref<const Eigen::VectorXd>& qf, double duration,
                                     const Eigen::Ref<const Eigen::MatrixXd>& interior)
    : duration_(duration) {
  const VectorJ start = joint_vector(q0, "BSplineTrajectory: q0");
  const VectorJ goal = joint_vector(qf, "BSplineTrajectory: qf");
  require_size(qf.size(), q0.size(), "BSplineTrajectory: qf (same size as q0)");
  check_duration(duration, "BSplineTrajectory");
  require_size(interior.cols(), q0.size(), "BSplineTrajectory: interior columns (one per joint)");
  const auto k = static_cast<int>(interior.rows());
  control_.resize(q0.size(), k + 6);
  for (int i = 0; i < 3; ++i) {
    control_.col(i) = start;
    control_.col(k + 3 + i) = goal;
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
  for (int m = kDegree - 1; m >= 0; --m) {
    out.q = out.q * x + c.col(m);
    if (m >= 1) out.qd = out.qd * x + m * c.col(m);
    if (m >= 2) out.qdd = out.qdd * x + (m * (m - 1)) * c.col(m);
    if (m >= 3) out.jerk = out.jerk * x + (m * (m - 1) * (m - 2)) * c.col(m);
  }
  const double inv_t = 1.0 / duration_;
  out.qd *= inv_t;
  out.qdd *= inv_t * inv_t;
  out.jerk *= inv_t * inv_t * inv_t;
}

std::unique_ptr<Trajectory> BSplineTrajectory::clone() const {
  return std::make_unique<BSplineTrajectory>(*this);
}

// ---------------------------------------------------------------------------------------------
SCurveTrajectory::SCurveTrajectory(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                   const Eigen::Ref<const Eigen::VectorXd>& qf,
                                   const Eigen::Ref<const Eigen::VectorXd>& qd_max,
                                   const Eigen::Ref<const Eigen::VectorXd>& qdd_max,
                                   const Eigen::Ref<const Eigen::VectorXd>& jerk_max)
    : q0_(joint_vector(q0, "SCurveTrajectory: q0")), qf_(joint_vector(qf, "SCurveTrajectory: qf")) {
  plan(qd_max, qdd_max, jerk_max);
  if (minimum_duration_ == 0.0) {
    throw InvalidInputError(
        "SCurveTrajectory: qf equals q0 on every joint, so the minimum-time move has zero duration; "
        "give a duration");
  }
  stretch(minimum_duration_);
}

SCurveTrajectory::SCurveTrajectory(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                   const Eigen::Ref<const Eigen::VectorXd>& qf,
                                   const Eigen::Ref<const Eigen::VectorXd>& qd_max,
                                   const Eigen::Ref<const Eigen::VectorXd>& qdd_max,
                                   const Eigen::Ref<const Eigen::VectorXd>& jerk_max, double duration)
    : q0_(joint_vector(q0, "SCurveTrajectory: q0")), qf_(joint_vector(qf, "SCurveTrajectory: qf")) {
  plan(qd_max, qdd_max, jerk_max);
  check_duration(duration, "SCurveTrajectory");
  require(duration >= minimum_duration_, "SCurveTrajectory",
          "duration must be at least the minimum " + format_value(minimum_duration_) +
              " s the limits allow",
          duration);
  stretch(duration);
}

void SCurveTrajectory::plan(const Eigen::Ref<const Eigen::VectorXd>& qd_max,
                            const Eigen::Ref<const Eigen::VectorXd>& qdd_max,
                            const Eigen::Ref<const Eigen::VectorXd>& jerk_max) {
  const Eigen::Index n = q0_.size();
  require_size(qf_.size(), n, "SCurveTrajectory: qf (same size as q0)");
  const VectorJ v = positive_limits(qd_max, "SCurveTrajectory: qd_max", n);
  const VectorJ a = positive_limits(qdd_max, "SCurveTrajectory: qdd_max", n);
  const VectorJ j = positive_limits(jerk_max, "SCurveTrajectory: jerk_max", n);
  profiles_.assign(n, Profile{});
  for (Eigen::Index i = 0; i < n; ++i) {
    const double h = std::abs(qf_[i] - q0_[i]);
    if (h == 0.0) continue;  // the joint stays put: a zero profile holds it
    profiles_[i] = double_s_profile(h, v[i], a[i], j[i]);
    profiles_[i].direction = qf_[i] > q0_[i] ? 1.0 : -1.0;
    minimum_duration_ = std::max(minimum_duration_, profiles_[i].total);
  }
}

void SCurveTrajectory::stretch(double duration) {
  duration_ = duration;
  for (Profile& p : profiles_) p.time_scale = p.total / duration_;
}

void SCurveTrajectory::sample(double t, TrajectorySample& out) const {
  if (sample_hold(t, duration_, q0_, qf_, out)) return;
  resize_sample(out, dof());
  for (int i = 0; i < dof(); ++i) {
    const Profile& p = profiles_[i];
    const double tau = t * p.time_scale;
    ScalarSample s{0.0, 0.0, 0.0, 0.0};
    double q = qf_[i];
    if (tau < p.t_acc) {
      s = acceleration_part(p, tau);
      q = q0_[i] + p.direction * s.q;
    } else if (tau < p.t_acc + p.t_cruise) {
      s = {0.0, p.peak_vel, 0.0, 0.0};
      q = q0_[i] + p.direction * (0.5 * p.peak_vel * p.t_acc + p.peak_vel * (tau - p.t_acc));
    } else if (tau < p.total) {
      // Deceleration mirrors acceleration about the end; measured back from qf it ends there exactly.
      s = acceleration_part(p, p.total - tau);
      q = qf_[i] - p.direction * s.q;
      s.qdd = -s.qdd;
    }
    const double c = p.time_scale;
    out.q[i] = q;
    out.qd[i] = p.direction * s.qd * c;
    out.qdd[i] = p.direction * s.qdd * c * c;
    out.jerk[i] = p.direction * s.jerk * c * c * c;
  }
}

std::unique_ptr<Trajectory> SCurveTrajectory::clone() const {
  return std::make_unique<SCurveTrajectory>(*this);
}

// ---------------------------------------------------------------------------------------------
ShapedTrajectory::ShapedTrajectory(const Trajectory& base, double frequency_hz, double damping_ratio)
    : base_(base.clone()), frequency_hz_(frequency_hz), damping_ratio_(damping_ratio) {
  require(std::isfinite(frequency_hz) && frequency_hz > 0.0, "ShapedTrajectory: frequency_hz",
          "must be positive and finite [Hz]", frequency_hz);
  require(std::isfinite(damping_ratio) && damping_ratio >= 0.0 && damping_ratio < 1.0,
          "ShapedTrajectory: damping_ratio", "must lie in [0, 1)", damping_ratio);
  const double root = std::sqrt(1.0 - damping_ratio * damping_ratio);
  const double k = std::exp(-damping_ratio * kPi / root);
  const double norm = (1.0 + k) * (1.0 + k);
  amplitudes_ = {1.0 / norm, 2.0 * k / norm, k * k / norm};
  const double damped_period = 1.0 / (frequency_hz * root);
  times_ = {0.0, 0.5 * damped_period, damped_period};
  duration_ = base_->duration() + damped_period;
  TrajectorySample end;
  base_->sample(-std::numeric_limits<double>::infinity(), end);
  q0_ = end.q;
  base_->sample(std::numeric_limits<double>::infinity(), end);
  qf_ = end.q;
}

void ShapedTrajectory::sample(double t, TrajectorySample& out) const {
  if (sample_hold(t, duration_, q0_, qf_, out)) return;
  out.q.setZero(dof());
  set_zero_derivatives(out, dof());
  TrajectorySample delayed;  // inline storage: lives on the stack
  for (int i = 0; i < 3; ++i) {
    base_->sample(t - times_[i], delayed);
    out.q += amplitudes_[i] * delayed.q;
    out.qd += amplitudes_[i] * delayed.qd;
    out.qdd += amplitudes_[i] * delayed.qdd;
    out.jerk += amplitudes_[i] * delayed.jerk;
  }
}

std::unique_ptr<Trajectory> ShapedTrajectory::clone() const {
  return std::make_unique<ShapedTrajectory>(*base_, frequency_hz_, damping_ratio_);
}

// ---------------------------------------------------------------------------------------------
std::vector<LimitViolation> check_limits(const Trajectory& traj, const std::vector<JointLimits>& limits,
                                         double dt) {
  const int n = traj.dof();
  require(std::isfinite(dt) && dt > 0.0, "check_limits: dt", "must be positive and finite [s]", dt);
  require_size(static_cast<Eigen::Index>(limits.size()), n, "check_limits: limits (one per joint)");
  for (int i = 0; i < n; ++i) limits[i].validate("check_limits: limits[" + std::to_string(i) + "]");

  static const char* const kQuantities[4] = {"q", "qd", "qdd", "jerk"};
  std::vector<std::optional<LimitViolation>> first(4 * n);
  const auto slack = [](double bound) { return 1e-9 * std::max(1.0, std::abs(bound)); };
  const auto record = [&](int joint, int quantity, double time, double value, double bound,
                          bool exceeded) {
    auto& slot = first[4 * joint + quantity];
    if (!slot && exceeded) slot = LimitViolation{joint, time, kQuantities[quantity], value, bound};
  };
  // Symmetric limits are magnitudes: the bound crossed carries the sign of the value.
  const auto record_magnitude = [&](int joint, int quantity, double time, double value,
                                    double max) {
    record(joint, quantity, time, value, std::copysign(max, value),
           std::abs(value) > max + slack(max));
  };
  const double duration = traj.duration();
  const auto steps = static_cast<long long>(std::floor(duration / dt));
  TrajectorySample s;
  for (long long k = 0; k <= steps + 1; ++k) {
    const double t = std::min(static_cast<double>(k) * dt, duration);
    traj.sample(t, s);
    for (int i = 0; i < n; ++i) {
      const JointLimits& lim = limits[i];
      const bool above = s.q[i] > lim.q_max + slack(lim.q_max);
      const bool below = s.q[i] < lim.q_min - slack(lim.q_min);
      record(i, 0, t, s.q[i], above ? lim.q_max : lim.q_min, above || below);
      record_magnitude(i, 1, t, s.qd[i], lim.qd_max);
      record_magnitude(i, 2, t, s.qdd[i], lim.qdd_max);
      record_magnitude(i, 3, t, s.jerk[i], lim.jerk_max);
    }
  }
  std::vector<LimitViolation> violations;
  for (auto& slot : first) {
    if (slot) violations.push_back(std::move(*slot));
  }
  return violations;
}

}  // namespace psofnn
