#include "psofnn/trajectory/scurve.hpp"

#include <algorithm>
#include <cmath>

#include "psofnn/trajectory/reference_spec.hpp"
#include "sampling.hpp"

namespace psofnn {

using namespace trajectory_detail;

namespace {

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

SCurveTrajectory::SCurveTrajectory(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                   const Eigen::Ref<const Eigen::VectorXd>& qf,
                                   const Eigen::Ref<const Eigen::VectorXd>& qd_max,
                                   const Eigen::Ref<const Eigen::VectorXd>& qdd_max,
                                   const Eigen::Ref<const Eigen::VectorXd>& jerk_max) {
  q0_ = joint_vector(q0, "SCurveTrajectory: q0");
  qf_ = joint_vector(qf, "SCurveTrajectory: qf");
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
                                   const Eigen::Ref<const Eigen::VectorXd>& jerk_max, double duration) {
  q0_ = joint_vector(q0, "SCurveTrajectory: q0");
  qf_ = joint_vector(qf, "SCurveTrajectory: qf");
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
  qd_max_ = positive_limits(qd_max, "SCurveTrajectory: qd_max", n);
  qdd_max_ = positive_limits(qdd_max, "SCurveTrajectory: qdd_max", n);
  jerk_max_ = positive_limits(jerk_max, "SCurveTrajectory: jerk_max", n);
  profiles_.assign(n, Profile{});
  for (Eigen::Index i = 0; i < n; ++i) {
    const double h = std::abs(qf_[i] - q0_[i]);
    if (h == 0.0) continue;  // the joint stays put: a zero profile holds it
    profiles_[i] = double_s_profile(h, qd_max_[i], qdd_max_[i], jerk_max_[i]);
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
    out.snap[i] = 0.0;  // the jerk is piecewise constant
  }
}

std::unique_ptr<Trajectory> SCurveTrajectory::clone() const {
  return std::make_unique<SCurveTrajectory>(*this);
}

ReferenceSpec SCurveTrajectory::spec() const {
  return SCurveSpec{q0_, qf_, qd_max_, qdd_max_, jerk_max_, duration_};
}

std::unique_ptr<Trajectory> make_reference(const SCurveSpec& spec) {
  if (spec.duration) {
    return std::make_unique<SCurveTrajectory>(spec.q0, spec.qf, spec.qd_max, spec.qdd_max, spec.jerk_max,
                                              *spec.duration);
  }
  return std::make_unique<SCurveTrajectory>(spec.q0, spec.qf, spec.qd_max, spec.qdd_max, spec.jerk_max);
}

}  // namespace psofnn
