#include "psofnn/planning/cost.hpp"

#include <algorithm>
#include <cmath>

#include "psofnn/algorithm/kinematics.hpp"

namespace psofnn {

namespace {

double floored(double value, double floor) { return std::isfinite(value) ? std::max(value, floor) : floor; }


}  // namespace

void CostWeights::validate() const {
  const std::pair<const char*, double> fields[] = {
      {"tracking", tracking},           {"end_displacement", end_displacement},
      {"jitter_peak", jitter_peak},     {"jitter_rms", jitter_rms},
      {"static_error", static_error},   {"torque_smoothness", torque_smoothness},
      {"limit_penalty", limit_penalty}, {"saturation_penalty", saturation_penalty},
      {"fault_penalty", fault_penalty}};
  for (const auto& [name, value] : fields) require_nonnegative(value, std::string("weights.") + name);
}

CostModel::Scales::Scales(const Metrics& m) {
  const auto per_joint = [](const VectorJ& v, double floor) {
    VectorJ out(v.size());
    for (Eigen::Index j = 0; j < v.size(); ++j) out[j] = floored(v[j], floor);
    return out;
  };
  tracking = per_joint(m.rms_error, 1e-5);
  link = per_joint(m.link_rms_mm, 1e-3);
  torque_rate = per_joint(m.torque_rate_mean, 1e-2);
  jitter_peak = floored(m.jitter_peak_mm, 1e-3);
  jitter_rms = floored(m.jitter_rms_mm, 1e-3);
  static_error = floored(m.static_error_mm, 1e-3);
}

CostModel::CostModel(const RobotModel& model, const CostWeights& weights, const Metrics& baseline, int steps,
                     std::vector<bool> moving)
    : weights_(weights), scales_(baseline), tau_max_(model.tau_max()), steps_(steps), moving_(std::move(moving)) {
  limits_ = model.limits();
}

void CostModel::reference_limits(const Trajectory& reference, double period, TrajectorySample& sample,
                                 std::vector<std::uint8_t>& out) const {
  const int cycles = static_cast<int>(out.size());
  int k = 0;
  for (; k < cycles && k * period < reference.duration(); ++k) {
    reference.sample(k * period, sample);
    out[k] = beyond_limits(sample);
  }
  if (k == cycles) return;
  reference.sample(reference.duration(), sample);
  std::fill(out.begin() + k, out.end(), static_cast<std::uint8_t>(beyond_limits(sample)));
}

CostBreakdown CostModel::evaluate(const LoopLog& log, const Metrics& m,
                                  const std::vector<std::uint8_t>& reference_out) const {
  // A run stopped short without a fault (interrupted) counts as faulted where it stopped.
  const int faulted_from = log.fault_cycle >= 0 ? log.fault_cycle : log.size < steps_ ? log.size : -1;
  const int rows_costed = faulted_from >= 0 ? std::min(faulted_from, log.size) : log.size;
  // A faulted run may stop before the hold window: its empty-window terms are not measured.
  const auto term = [&](double weight, double value) {
    return faulted_from >= 0 && !std::isfinite(value) ? 0.0 : weight * value;
  };
  CostBreakdown c;
  c.tracking = term(weights_.tracking, (m.rms_error.array() / scales_.tracking.array()).mean());
  double end = 0.0;
  int moving = 0;
  for (std::size_t i = 0; i < moving_.size(); ++i) {
    if (!moving_[i]) continue;
    end += m.link_rms_mm[i] / scales_.link[i];
    ++moving;
  }
  c.end_displacement = moving > 0 ? term(weights_.end_displacement, end / moving) : 0.0;
  c.jitter_peak = term(weights_.jitter_peak, m.jitter_peak_mm / scales_.jitter_peak);
  c.jitter_rms = term(weights_.jitter_rms, m.jitter_rms_mm / scales_.jitter_rms);
  c.static_error = term(weights_.static_error, m.static_error_mm / scales_.static_error);
  c.torque_smoothness = term(weights_.torque_smoothness, (m.torque_rate_mean.array() / scales_.torque_rate.array()).mean());
  int limit_cycles = 0, saturated_cycles = 0;
  for (int k = 0; k < rows_costed; ++k) {
    const bool measured_out = (log.faults[k] & static_cast<std::int32_t>(FaultCode::JointLimit)) != 0;
    if (measured_out || reference_out[k]) ++limit_cycles;
    if (saturated(log, k)) ++saturated_cycles;
  }
  // Fractions of the planned run: a run that stopped early did not get better by stopping.
  const double rows = std::max({1, log.size, steps_});
  if (limit_cycles > 0) c.limit = weights_.limit_penalty * (1.0 + limit_cycles / rows);
  c.saturation = weights_.saturation_penalty * saturated_cycles / rows;
  if (faulted_from >= 0) c.fault = weights_.fault_penalty * (1.0 + (rows - faulted_from) / rows);
  c.total = c.tracking + c.end_displacement + c.jitter_peak + c.jitter_rms + c.static_error + c.torque_smoothness +
            c.limit + c.saturation + c.fault;
  return c;
}

CostBreakdown CostModel::fault_at_start() const {
  CostBreakdown c;
  c.fault = c.total = 2.0 * weights_.fault_penalty;
  return c;
}

CostBreakdown run_cost(ControlLoop& loop, const CostModel& model, const std::vector<std::uint8_t>& reference_out,
                       double settle_band_mm, double vibration_cutoff_hz) {
  if (loop.log().fault_cycle == 0) return model.fault_at_start();
  return model.evaluate(loop.log(), loop.evaluate_before_fault(settle_band_mm, vibration_cutoff_hz), reference_out);
}

bool CostModel::beyond_limits(const TrajectorySample& s) const {
  for (std::size_t j = 0; j < limits_.size(); ++j) {
    const JointLimits& l = limits_[j];
    const auto i = static_cast<Eigen::Index>(j);
    if (l.position_beyond(s.q[i]) || JointLimits::magnitude_beyond(s.qd[i], l.qd_max) ||
        JointLimits::magnitude_beyond(s.qdd[i], l.qdd_max) || JointLimits::magnitude_beyond(s.jerk[i], l.jerk_max)) {
      return true;
    }
  }
  return false;
}

bool CostModel::saturated(const LoopLog& log, int k) const {
  for (int j = 0; j < log.dof; ++j) {
    if (std::abs(log.tau(k, j)) >= tau_max_[j] * (1.0 - 1e-9)) return true;
  }
  return false;
}

void aggregate(const std::vector<CostBreakdown>& per, double w, CostBreakdown& out) {
  if (per.size() == 1) {
    out = per.front();
    return;
  }
  double CostBreakdown::*const quality[] = {&CostBreakdown::tracking,     &CostBreakdown::end_displacement,
                                            &CostBreakdown::jitter_peak,  &CostBreakdown::jitter_rms,
                                            &CostBreakdown::static_error, &CostBreakdown::torque_smoothness};
  double CostBreakdown::*const penalties[] = {&CostBreakdown::limit, &CostBreakdown::saturation, &CostBreakdown::fault};
  out = CostBreakdown();
  for (double CostBreakdown::*field : quality) {
    double sum = 0.0, worst = 0.0;
    for (const CostBreakdown& c : per) {
      sum += c.*field;
      worst = std::max(worst, c.*field);
    }
    out.*field = (sum / static_cast<double>(per.size()) + w * worst) / (1.0 + w);
    out.total += out.*field;
  }
  for (double CostBreakdown::*field : penalties) {
    for (const CostBreakdown& c : per) out.*field = std::max(out.*field, c.*field);
    out.total += out.*field;
  }
}

std::vector<bool> moving_links(const RobotModel& model, const Trajectory& reference) {
  Kinematics kinematics(model);
  TrajectorySample s;
  reference.sample(0.0, s);
  const Eigen::MatrixXd start = kinematics.compute_link_positions(s.q);
  std::vector<bool> moving(model.dof(), false);
  for (int k = 1; k <= 32; ++k) {
    reference.sample(reference.duration() * k / 32.0, s);
    const auto& links = kinematics.compute_link_positions(s.q);
    for (int i = 0; i < model.dof(); ++i) moving[i] = moving[i] || (links.row(i) - start.row(i)).norm() > 1e-6;
  }
  return moving;
}

}  // namespace psofnn
