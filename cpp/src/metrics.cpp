#include "psofnn/metrics.hpp"

#include <cmath>

namespace psofnn {

const char* fault_name(FaultCode code) {
  switch (code) {
    case FaultCode::None: return "none";
    case FaultCode::SensorNan: return "sensor_nan";
    case FaultCode::SensorMissing: return "sensor_missing";
    case FaultCode::ControllerNan: return "controller_nan";
    case FaultCode::ControllerLimit: return "controller_limit";
    case FaultCode::PlantDiverged: return "plant_diverged";
    case FaultCode::JointLimit: return "joint_limit";
  }
  return "unknown";
}

LoopLog::LoopLog(int dof_, int capacity, double period_) : dof(dof_), period(period_) {
  require(capacity >= 1, "steps", "must be >= 1", capacity);
  t.setZero(capacity);
  for (Rows* m : {&q_ref, &qd_ref, &q, &qd, &theta, &tau}) m->setZero(capacity, dof);
  tool.setZero(capacity, 3);
  links.setZero(capacity, 3 * dof);
  faults.setZero(capacity);
}

void LoopLog::clear() {
  size = 0;
  faults.setZero();
  first_fault = FaultCode::None;
  fault_cycle = -1;
}

MetricsEvaluator::MetricsEvaluator(const RobotModel& model) : model_(model), kinematics_(model_) {
  const int n = model.dof();
  for (VectorJ* v : {&metrics.rms_error, &metrics.peak_error, &metrics.link_rms_mm, &metrics.link_peak_mm,
                     &metrics.torque_rate_mean, &metrics.torque_peak}) {
    v->setZero(n);
  }
}

void MetricsEvaluator::check(const LoopLog& log, double hold_start, double settle_band_mm) const {
  // Messages are built only on failure: evaluate() must not allocate.
  if (log.dof != model_.dof()) {
    require(false, "log.dof", "must match the robot's dof " + std::to_string(model_.dof()), log.dof);
  }
  if (log.size < 1) require(false, "log.size", "must be >= 1 (run the loop first)", log.size);
  if (!std::isfinite(hold_start)) require(false, "hold_start", "must be finite", hold_start);
  if (!(std::isfinite(settle_band_mm) && settle_band_mm > 0.0)) {
    require(false, "settle_band_mm", "must be finite and > 0", settle_band_mm);
  }
}

const Metrics& MetricsEvaluator::evaluate(const LoopLog& log, double hold_start, double settle_band_mm) {
  check(log, hold_start, settle_band_mm);
  metrics.samples = log.size;
  tracking(log);
  jitter(log, hold_start, settle_band_mm);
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

void MetricsEvaluator::jitter(const LoopLog& log, double hold_start, double settle_band_mm) {
  int first = 0;
  while (first < log.size && log.t[first] < hold_start) ++first;
  metrics.hold_samples = log.size - first;
  const double inf = std::numeric_limits<double>::infinity();
  metrics.settled = false;
  metrics.settling_time = inf;
  if (metrics.hold_samples == 0) {
    metrics.jitter_peak_mm = metrics.jitter_rms_mm = metrics.static_error_mm = inf;
    return;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int k = first; k < log.size; ++k) mean += log.tool.row(k).transpose();
  mean /= metrics.hold_samples;
  double sq = 0.0, peak = 0.0;
  for (int k = first; k < log.size; ++k) {
    const double d = 1e3 * (log.tool.row(k).transpose() - mean).norm();
    sq += d * d;
    peak = std::max(peak, d);
  }
  metrics.jitter_peak_mm = peak;
  metrics.jitter_rms_mm = std::sqrt(sq / metrics.hold_samples);
  const VectorJ q_goal = log.q_ref.row(log.size - 1).transpose();
  const Eigen::Vector3d goal = kinematics_.tool_pose(q_goal).translation();
  metrics.static_error_mm = 1e3 * (mean - goal).norm();
  // Settled from the row after the last one outside the band, if that row exists.
  int last_out = first - 1;
  for (int k = log.size - 1; k >= first; --k) {
    if (1e3 * (log.tool.row(k).transpose() - goal).norm() > settle_band_mm) {
      last_out = k;
      break;
    }
  }
  if (last_out < log.size - 1) {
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

Metrics evaluate(const LoopLog& log, const RobotModel& model, double hold_start, double settle_band_mm) {
  MetricsEvaluator evaluator(model);
  return evaluator.evaluate(log, hold_start, settle_band_mm);
}

}  // namespace psofnn
