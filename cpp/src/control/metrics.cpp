#include "psofnn/control/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace psofnn {

MetricsEvaluator::MetricsEvaluator(const RobotModel& model) : model_(model), kinematics_(model_) {
  const int n = model.dof();
  for (VectorJ* v : {&metrics.rms_error, &metrics.peak_error, &metrics.link_rms_mm, &metrics.link_peak_mm,
                     &metrics.torque_rate_mean, &metrics.torque_peak}) {
    v->setZero(n);
  }
}

void MetricsEvaluator::check(const LoopLog& log, double hold_start, double settle_band_mm,
                             double vibration_cutoff_hz) const {
  // evaluate() must not allocate: the one message that needs building is built only on failure.
  if (log.dof != model_.dof()) {
    require(false, "log.dof", "must match the robot's dof " + std::to_string(model_.dof()), log.dof);
  }
  require(log.size >= 1, "log.size", "must be >= 1 (run the loop first)", log.size);
  require_finite(hold_start, "hold_start");
  require_positive(settle_band_mm, "settle_band_mm");
  require_nonnegative(vibration_cutoff_hz, "vibration_cutoff_hz");
}

const Metrics& MetricsEvaluator::evaluate(const LoopLog& log, double hold_start, double settle_band_mm,
                                          double vibration_cutoff_hz) {
  check(log, hold_start, settle_band_mm, vibration_cutoff_hz);
  metrics.samples = log.size;
  tracking(log);
  jitter(log, hold_start, settle_band_mm, vibration_cutoff_hz);
  torque(log);
  return metrics;
}

void MetricsEvaluator::tracking(const LoopLog& log) {
  const int n = log.dof;
  VectorJ sq_joint = VectorJ::Zero(n), sq_link = VectorJ::Zero(n);
  metrics.peak_error.setZero();
  metrics.link_peak_mm.setZero();
  double sq_tool = 0.0;
  metrics.tool_peak_mm = 0.0;
  for (int k = 0; k < log.size; ++k) {
    const VectorJ q_ref = log.q_ref.row(k).transpose();
    const VectorJ e = q_ref - VectorJ(log.q.row(k).transpose());
    sq_joint += e.cwiseAbs2();
    metrics.peak_error = metrics.peak_error.cwiseMax(e.cwiseAbs());
    const auto& ref_links = kinematics_.compute_link_positions(q_ref);
    for (int i = 0; i < n; ++i) {
      const double d = 1e3 * (ref_links.row(i) - log.links.block<1, 3>(k, 3 * i)).norm();
      sq_link[i] += d * d;
      metrics.link_peak_mm[i] = std::max(metrics.link_peak_mm[i], d);
    }
    const double d_tool = 1e3 * (kinematics_.tool.translation().transpose() - log.tool.row(k)).norm();
    sq_tool += d_tool * d_tool;
    metrics.tool_peak_mm = std::max(metrics.tool_peak_mm, d_tool);
  }
  metrics.rms_error = (sq_joint / log.size).cwiseSqrt();
  metrics.link_rms_mm = (sq_link / log.size).cwiseSqrt();
  metrics.tool_rms_mm = std::sqrt(sq_tool / log.size);
}

namespace {

// Running sums of a least-squares line fit p(t) = a + b t over a window of rows, with t and p taken
// relative to the hold window's first row (keeps the sums well conditioned).
struct LineFit {
  double n = 0.0, u = 0.0, uu = 0.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), up = Eigen::Vector3d::Zero();

  void add(double ui, const Eigen::Vector3d& pi, double sign) {
    n += sign;
    u += sign * ui;
    uu += sign * ui * ui;
    p += sign * pi;
    up += sign * ui * pi;
  }
  // The fitted line at u_k (the window mean when the window's times do not spread).
  Eigen::Vector3d at(double uk) const {
    const double ubar = u / n;
    const Eigen::Vector3d pbar = p / n;
    const double suu = uu - n * ubar * ubar;
    const Eigen::Vector3d slope = suu > 0.0 ? Eigen::Vector3d((up - n * ubar * pbar) / suu) : Eigen::Vector3d::Zero();
    return pbar + slope * (uk - ubar);
  }
};

}  // namespace

void MetricsEvaluator::jitter(const LoopLog& log, double hold_start, double settle_band_mm,
                              double vibration_cutoff_hz) {
  int first = 0;
  while (first < log.size && log.t[first] < hold_start) ++first;
  metrics.hold_samples = log.size - first;
  const double inf = std::numeric_limits<double>::infinity();
  metrics.settled = false;
  metrics.settling_time = inf;
  if (metrics.hold_samples == 0) {
    metrics.jitter_peak_mm = metrics.jitter_rms_mm = metrics.static_error_mm = inf;
    metrics.oscillation_pp_mm = metrics.drift_mm = inf;
    return;
  }
  const int last = log.size - 1;
  const double t0 = log.t[first];
  const Eigen::Vector3d p0 = log.tool.row(first).transpose();
  const auto u = [&](int k) { return log.t[k] - t0; };
  const auto p = [&](int k) { return Eigen::Vector3d(log.tool.row(k).transpose() - p0); };
  // Trend window: T_c long (in rows), at most the hold window.
  int width = metrics.hold_samples;
  if (vibration_cutoff_hz > 0.0) {
    const double rows = 1.0 / (vibration_cutoff_hz * log.period);
    if (rows < width) width = std::max(1, static_cast<int>(std::llround(rows)));
  }
  LineFit fit;
  for (int k = log.size - width; k < log.size; ++k) fit.add(u(k), p(k), 1.0);
  const Eigen::Vector3d trend_end = fit.at(u(last));
  fit = LineFit();
  for (int k = first; k < first + width; ++k) fit.add(u(k), p(k), 1.0);
  int start = first;
  double sq = 0.0, peak = 0.0, drift = 0.0;
  Eigen::Vector3d low = Eigen::Vector3d::Constant(inf), high = -low;
  for (int k = first; k < log.size; ++k) {
    const int wanted = std::clamp(k - width / 2, first, log.size - width);
    for (; start < wanted; ++start) {
      fit.add(u(start), p(start), -1.0);
      fit.add(u(start + width), p(start + width), 1.0);
    }
    const Eigen::Vector3d trend = fit.at(u(k));
    const Eigen::Vector3d v = p(k) - trend;
    const double d = 1e3 * v.norm();
    sq += d * d;
    peak = std::max(peak, d);
    drift = std::max(drift, 1e3 * (trend - trend_end).norm());
    if (u(k) < kOscillationWindow) {
      low = low.cwiseMin(v);
      high = high.cwiseMax(v);
    }
  }
  metrics.jitter_peak_mm = peak;
  metrics.jitter_rms_mm = std::sqrt(sq / metrics.hold_samples);
  metrics.oscillation_pp_mm = 1e3 * (high - low).norm();
  metrics.drift_mm = drift;
  const VectorJ q_goal = log.q_ref.row(last).transpose();
  const Eigen::Vector3d goal = kinematics_.tool_pose(q_goal).translation();
  metrics.static_error_mm = 1e3 * (p0 + trend_end - goal).norm();
  // Settled from the row after the last one outside the band, if that row exists.
  int last_out = first - 1;
  for (int k = last; k >= first; --k) {
    if (1e3 * (log.tool.row(k).transpose() - goal).norm() > settle_band_mm) {
      last_out = k;
      break;
    }
  }
  if (last_out < last) {
    metrics.settled = true;
    metrics.settling_time = std::max(0.0, log.t[last_out + 1] - hold_start);
  }
}

void MetricsEvaluator::torque(const LoopLog& log) {
  const int n = log.dof;
  metrics.torque_peak.setZero(n);
  metrics.torque_rate_mean.setZero(n);
  for (int k = 0; k < log.size; ++k) {
    for (int j = 0; j < n; ++j) {
      metrics.torque_peak[j] = std::max(metrics.torque_peak[j], std::abs(log.tau(k, j)));
      if (k > 0) metrics.torque_rate_mean[j] += std::abs(log.tau(k, j) - log.tau(k - 1, j));
    }
  }
  if (log.size > 1) metrics.torque_rate_mean /= (log.size - 1) * log.period;
}

Metrics evaluate(const LoopLog& log, const RobotModel& model, double hold_start, double settle_band_mm,
                 double vibration_cutoff_hz) {
  MetricsEvaluator evaluator(model);
  return evaluator.evaluate(log, hold_start, settle_band_mm, vibration_cutoff_hz);
}

}  // namespace psofnn
