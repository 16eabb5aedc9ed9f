#include "psofnn/planning/planner.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>


namespace psofnn {

namespace {

const std::vector<std::pair<std::string, PlanMethod>> kMethods = {
    {"pso_nn", PlanMethod::PsoNn}, {"pid", PlanMethod::Pid},         {"pid_link", PlanMethod::PidLink},
    {"computed_torque", PlanMethod::ComputedTorque},
    {"fnn", PlanMethod::Fnn},      {"quintic", PlanMethod::Quintic}, {"scurve", PlanMethod::SCurve},
    {"zvd", PlanMethod::Zvd}};

const std::vector<std::pair<std::string, FnnSearch>> kSearches = {
    {"all", FnnSearch::All}, {"membership", FnnSearch::Membership}, {"gains", FnnSearch::Gains}};

template <typename T>
std::string name_of(const std::vector<std::pair<std::string, T>>& table, T value) {
  for (const auto& [name, v] : table) {
    if (v == value) return name;
  }
  return "unknown";
}

template <typename T>
T value_of(const std::vector<std::pair<std::string, T>>& table, const std::string& name, const std::string& where) {
  std::string known;
  for (const auto& [n, v] : table) {
    if (n == name) return v;
    known += (known.empty() ? "" : ", ") + n;
  }
  throw InvalidInputError(where + ": must be one of " + known + ", got '" + name + "'");
}

std::string number(double v) { return format_number(v); }

std::string list(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + number(v[i]);
  return out + "]";
}

// Every line of text indented by two spaces (a YAML block map nested under a key).
std::string indented(const std::string& text) {
  std::istringstream lines(text);
  std::string out;
  for (std::string line; std::getline(lines, line);) out += "  " + line + "\n";
  return out;
}

void require_gains(const VectorJ& gains, int dof, const std::string& where) {
  require_nonnegative_joints(gains, dof, where, true);
}

bool uses_fnn(PlanMethod m) { return m == PlanMethod::PsoNn || m == PlanMethod::Fnn; }

// Link frames whose origin moves along the quintic from q0 to qf (by more than 1 um at any of 33
// samples): a frame on a base axis never does, and its zero error would dilute the end term.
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

// ---- cost ---------------------------------------------------------------------------------------

// The untuned baseline's values, each at least a small floor so that a perfect baseline term cannot
// divide by zero.
struct Scales {
  VectorJ tracking, link, torque_rate;
  double jitter_peak = 1.0, jitter_rms = 1.0, static_error = 1.0;

  static double floored(double value, double floor) { return std::isfinite(value) ? std::max(value, floor) : floor; }

  explicit Scales(const Metrics& m) {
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
};

// The PSO cost of one logged run; allocation-free (the sample buffer is the caller's).
class CostModel {
 public:
  // steps: the planned cycles of a run; moving: the link frames the end term averages over.
  CostModel(const RobotModel& model, const CostWeights& weights, const Metrics& baseline, int steps,
            std::vector<bool> moving)
      : weights_(weights), scales_(baseline), tau_max_(model.tau_max()), steps_(steps), moving_(std::move(moving)) {
    for (const LinkSpec& link : model.links()) limits_.push_back(link.limits);
  }

  // Per cycle k (time k period, as the loop samples it): 1 where the reference is beyond a joint
  // limit, for out.size() cycles. Rest-to-rest references hold the goal from duration() on, so
  // only the move itself is sampled. Allocation-free (the buffers are the caller's).
  void reference_limits(const Trajectory& reference, double period, TrajectorySample& sample,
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

  // reference_out: reference_limits over at least log.size cycles.
  CostBreakdown evaluate(const LoopLog& log, const Metrics& m, const std::vector<std::uint8_t>& reference_out) const {
    CostBreakdown c;
    c.tracking = weights_.tracking * (m.rms_error.array() / scales_.tracking.array()).mean();
    double end = 0.0;
    int moving = 0;
    for (std::size_t i = 0; i < moving_.size(); ++i) {
      if (!moving_[i]) continue;
      end += m.link_rms_mm[i] / scales_.link[i];
      ++moving;
    }
    c.end_displacement = moving > 0 ? weights_.end_displacement * end / moving : 0.0;
    c.jitter_peak = weights_.jitter_peak * m.jitter_peak_mm / scales_.jitter_peak;
    c.jitter_rms = weights_.jitter_rms * m.jitter_rms_mm / scales_.jitter_rms;
    c.static_error = weights_.static_error * m.static_error_mm / scales_.static_error;
    c.torque_smoothness =
        weights_.torque_smoothness * (m.torque_rate_mean.array() / scales_.torque_rate.array()).mean();
    int limit_cycles = 0, saturated_cycles = 0;
    for (int k = 0; k < log.size; ++k) {
      const bool measured_out = (log.faults[k] & static_cast<std::int32_t>(FaultCode::JointLimit)) != 0;
      if (measured_out || reference_out[k]) ++limit_cycles;
      if (saturated(log, k)) ++saturated_cycles;
    }
    // Fractions of the planned run: a run that halted early did not get better by stopping.
    const double rows = std::max({1, log.size, steps_});
    if (limit_cycles > 0) c.limit = weights_.limit_penalty * (1.0 + limit_cycles / rows);
    c.saturation = weights_.saturation_penalty * saturated_cycles / rows;
    const int faulted_from = log.fault_cycle >= 0 ? log.fault_cycle : log.size < steps_ ? log.size : -1;
    if (faulted_from >= 0) c.fault = weights_.fault_penalty * (1.0 + (rows - faulted_from) / rows);
    c.total = c.tracking + c.end_displacement + c.jitter_peak + c.jitter_rms + c.static_error + c.torque_smoothness +
              c.limit + c.saturation + c.fault;
    return c;
  }

 private:
  static bool beyond(double value, double bound) { return std::abs(value) > bound * (1.0 + 1e-9); }

  bool beyond_limits(const TrajectorySample& s) const {
    for (std::size_t j = 0; j < limits_.size(); ++j) {
      const JointLimits& l = limits_[j];
      const auto i = static_cast<Eigen::Index>(j);
      if (s.q[i] < l.q_min || s.q[i] > l.q_max || beyond(s.qd[i], l.qd_max) || beyond(s.qdd[i], l.qdd_max) ||
          beyond(s.jerk[i], l.jerk_max)) {
        return true;
      }
    }
    return false;
  }

  bool saturated(const LoopLog& log, int k) const {
    for (int j = 0; j < log.dof; ++j) {
      if (std::abs(log.tau(k, j)) >= tau_max_[j] * (1.0 - 1e-9)) return true;
    }
    return false;
  }

  CostWeights weights_;
  Scales scales_;
  VectorJ tau_max_;
  int steps_;
  std::vector<bool> moving_;
  std::vector<JointLimits> limits_;
};

// The cost over a scenario set: each quality term (mean + w worst) / (1 + w), each penalty its worst.
// A single scenario is its own aggregate (bit for bit).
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

// ---- references ---------------------------------------------------------------------------------

// A reference together with the YAML map that rebuilds it exactly.
struct Reference {
  std::unique_ptr<Trajectory> trajectory;
  std::string yaml;
};

std::string ends_yaml(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf) {
  return "q0: " + list(q0) + "\nqf: " + list(qf) + "\n";
}

Reference quintic(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration) {
  return {std::make_unique<QuinticTrajectory>(q0, qf, duration),
          "type: quintic\n" + ends_yaml(q0, qf) + "duration: " + number(duration) + "\n"};
}

Reference bspline(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration,
                  const Eigen::MatrixXd& interior) {
  std::string yaml = "type: bspline\n" + ends_yaml(q0, qf) + "duration: " + number(duration) + "\ninterior:\n";
  for (Eigen::Index r = 0; r < interior.rows(); ++r) yaml += "  - " + list(interior.row(r).transpose()) + "\n";
  if (interior.rows() == 0) yaml.replace(yaml.size() - 1, 1, " []\n");
  return {std::make_unique<BSplineTrajectory>(q0, qf, duration, interior), yaml};
}

Eigen::VectorXd joint_limit(const RobotModel& model, double JointLimits::*field) {
  Eigen::VectorXd v(model.dof());
  for (int j = 0; j < model.dof(); ++j) v[j] = model.links()[j].limits.*field;
  return v;
}

// The model's limits, which the YAML leaves implicit (parse_reference defaults to them).
Reference scurve(const RobotModel& model, const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration) {
  auto traj = std::make_unique<SCurveTrajectory>(q0, qf, joint_limit(model, &JointLimits::qd_max),
                                                 joint_limit(model, &JointLimits::qdd_max),
                                                 joint_limit(model, &JointLimits::jerk_max), duration);
  return {std::move(traj), "type: scurve\n" + ends_yaml(q0, qf) + "duration: " + number(duration) + "\n"};
}

// A quintic shortened by the shaper's delay, so the shaped move still arrives after `duration`.
Reference zvd(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration, const Mode& mode) {
  const double delay = 1.0 / (mode.frequency_hz * std::sqrt(1.0 - mode.damping_ratio * mode.damping_ratio));
  require(duration > delay, "duration", "must exceed the ZVD delay " + format_value(delay) + " s of the first mode",
          duration);
  Reference base = quintic(q0, qf, duration - delay);
  std::string yaml = "type: shaped\nfrequency_hz: " + number(mode.frequency_hz) +
                     "\ndamping_ratio: " + number(mode.damping_ratio) + "\nbase:\n" + indented(base.yaml);
  return {std::make_unique<ShapedTrajectory>(*base.trajectory, mode.frequency_hz, mode.damping_ratio), yaml};
}

void require_within_limits(const Trajectory& reference, const RobotModel& model, double period) {
  std::vector<JointLimits> limits;
  for (const LinkSpec& link : model.links()) limits.push_back(link.limits);
  const std::vector<LimitViolation> v = check_limits(reference, limits, period);
  if (v.empty()) return;
  throw InvalidInputError("reference: joint " + std::to_string(v.front().joint) + " " + v.front().quantity + " = " +
                          format_value(v.front().value) + " at t = " + format_value(v.front().time) +
                          " s exceeds its limit " + format_value(v.front().limit) +
                          " (lengthen the duration or move less)");
}

// ---- the decision vector ------------------------------------------------------------------------

// The PSO moves the first `parameters` entries of the controller's parameter vector (the FNN's
// layout puts the gains and learning rate first, then centres, widths and weights), then the
// interior control points (row-major).
struct Layout {
  int parameters = 0;
  int interior_points = 0;
  int dof = 0;

  int size() const { return parameters + interior_points * dof; }
};

int searched_parameters(const Controller& c, PlanMethod method, FnnSearch search, int dof) {
  const int total = static_cast<int>(c.parameters().size());
  if (!uses_fnn(method) || search == FnnSearch::All) return total;
  const auto& fnn = dynamic_cast<const FnnController&>(c);
  const int gains = 2 * dof + 1;
  return search == FnnSearch::Gains ? gains : gains + 2 * fnn.network().inputs() * fnn.network().rules();
}

// The controller's own box, with every gain in [0, gain_range x its default] (a PID's integral
// gains: integral_range x) and the FNN output weights narrowed to fnn_weight_range of the
// controller's box. `scale`: the defaults of the gains (for the link-side PD, which starts at zero,
// the motor-side ones), in the parameters' layout.
ParameterBounds search_box(const Controller& c, const PlannerOptions& options, const Eigen::VectorXd& scale, int dof) {
  ParameterBounds box = c.parameter_bounds();
  const Eigen::Index gains = scale.size();
  box.lower.head(gains).setZero();
  box.upper.head(gains) = options.gain_range * scale;
  if (dynamic_cast<const Pid*>(&c) != nullptr) box.upper.segment(dof, dof) = options.integral_range * scale.segment(dof, dof);
  if (!uses_fnn(options.method)) return box;
  const auto& fnn = dynamic_cast<const FnnController&>(c);
  const Eigen::Index weights = fnn.network().rules() * fnn.network().outputs();
  const Eigen::Index first = box.lower.size() - weights;
  const Eigen::VectorXd centre = 0.5 * (box.lower + box.upper).segment(first, weights);
  const Eigen::VectorXd half = 0.5 * options.fnn_weight_range * (box.upper - box.lower).segment(first, weights);
  box.lower.segment(first, weights) = centre - half;
  box.upper.segment(first, weights) = centre + half;
  return box;
}

// One tuning scenario: its plant, loop options and cost normalized by the untuned PID in it.
struct Scenario {
  std::shared_ptr<const RobotModel> model;
  LoopOptions loop;
  std::unique_ptr<CostModel> cost;
  Metrics baseline;
  CostBreakdown baseline_cost;
};

// A control loop of one scenario on one worker.
struct Slot {
  std::unique_ptr<ControlLoop> loop;
  BSplineTrajectory* spline = nullptr;  // the loop's own reference when shaping
};

// One PSO worker: a whole control loop per scenario and the buffers its evaluation fills.
struct Worker {
  std::vector<Slot> slots;
  Eigen::VectorXd parameters;
  Eigen::MatrixXd interior;
  TrajectorySample sample;
  std::vector<std::uint8_t> reference_out;  // CostModel::reference_limits of the worker's reference
  bool reference_checked = false;           // reference_out holds the current reference's verdicts
  std::vector<CostBreakdown> costs;  // per scenario
  CostBreakdown total;
};

// Writes decision x into the controller parameters p and the interior points, allocation-free.
void unpack(const Layout& layout, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXd& p,
            Eigen::MatrixXd& interior) {
  p.head(layout.parameters) = x.head(layout.parameters);
  for (int r = 0; r < layout.interior_points; ++r) {
    for (int j = 0; j < layout.dof; ++j) interior(r, j) = x[layout.parameters + r * layout.dof + j];
  }
}

}  // namespace

// ---- names --------------------------------------------------------------------------------------

std::string to_string(PlanMethod method) { return name_of(kMethods, method); }
PlanMethod plan_method_from_string(const std::string& name) { return value_of(kMethods, name, "method"); }
std::string to_string(FnnSearch search) { return name_of(kSearches, search); }
FnnSearch fnn_search_from_string(const std::string& name) { return value_of(kSearches, name, "fnn_search"); }

// ---- options ------------------------------------------------------------------------------------

void ScenarioOptions::validate(int dof) const {
  require(std::isfinite(period) && period > 0.0 && period <= 1.0, "scenario.period", "must be in (0, 1] s", period);
  family.validate(dof);
  require_nonnegative(payload, "scenario.payload");
  for (std::size_t i = 0; i < ripple.size(); ++i) {
    const std::string where = "scenario.ripple[" + std::to_string(i) + "]";
    require(std::isfinite(ripple[i].amplitude), where + ".amplitude", "must be finite", ripple[i].amplitude);
    require_nonnegative(ripple[i].frequency_hz, where + ".frequency_hz");
  }
  for (std::size_t i = 0; i < extra_disturbances.size(); ++i) {
    extra_disturbances[i].validate(dof, "scenario.extra_disturbances[" + std::to_string(i) + "]");
  }
  require_nonnegative(encoder_noise, "scenario.encoder_noise");
  require(std::isfinite(velocity_cutoff_hz) && velocity_cutoff_hz > 0.0, "scenario.velocity_cutoff_hz",
          "must be finite and > 0", velocity_cutoff_hz);
  require(substeps >= 1 && substeps <= 1000, "scenario.substeps", "must be in [1, 1000]", substeps);
}

void CostWeights::validate() const {
  const std::pair<const char*, double> fields[] = {
      {"tracking", tracking},           {"end_displacement", end_displacement},
      {"jitter_peak", jitter_peak},     {"jitter_rms", jitter_rms},
      {"static_error", static_error},   {"torque_smoothness", torque_smoothness},
      {"limit_penalty", limit_penalty}, {"saturation_penalty", saturation_penalty},
      {"fault_penalty", fault_penalty}};
  for (const auto& [name, value] : fields) require_nonnegative(value, std::string("weights.") + name);
}

bool PlannerOptions::shapes_trajectory() const {
  return shape_trajectory.value_or(method == PlanMethod::PsoNn);
}

void PlannerOptions::validate(int dof) const {
  scenario.validate(dof);
  pso.validate();
  weights.validate();
  if (shapes_trajectory()) {
    require(method != PlanMethod::SCurve && method != PlanMethod::Zvd && method != PlanMethod::Fnn,
            "shape_trajectory", "is only available for pso_nn, pid, pid_link, quintic and computed_torque", 1.0);
  }
  require(interior_points >= 1 && interior_points <= 64, "interior_points", "must be in [1, 64]", interior_points);
  require(std::isfinite(interior_range) && interior_range > 0.0, "interior_range", "must be finite and > 0",
          interior_range);
  require(std::isfinite(fnn_weight_range) && fnn_weight_range > 0.0 && fnn_weight_range <= 1.0, "fnn_weight_range",
          "must be in (0, 1]", fnn_weight_range);
  require(rules >= 1 && rules <= 1000, "rules", "must be in [1, 1000]", rules);
  require(std::isfinite(error_range) && error_range > 0.0, "error_range", "must be finite and > 0", error_range);
  require(std::isfinite(rate_range) && rate_range > 0.0, "rate_range", "must be finite and > 0", rate_range);
  require_nonnegative(fnn_learning_rate, "fnn_learning_rate");
  fnn_learning.validate("fnn_learning");
  require_gains(kp, dof, "kp");
  require_gains(ki, dof, "ki");
  require_gains(kd, dof, "kd");
  require_gains(ct_kp, dof, "ct_kp");
  require_gains(ct_kd, dof, "ct_kd");
  for (const auto& [value, name] : {std::pair{bandwidth_hz, "bandwidth_hz"}, std::pair{damping_ratio, "damping_ratio"},
                                    std::pair{integral_time, "integral_time"}, std::pair{gain_range, "gain_range"},
                                    std::pair{integral_range, "integral_range"}}) {
    require(std::isfinite(value) && value > 0.0, name, "must be finite and > 0", value);
  }
  require(std::isfinite(vibration_cutoff_hz) && vibration_cutoff_hz >= 0.0, "vibration_cutoff_hz",
          "must be finite and >= 0", vibration_cutoff_hz);
  require(std::isfinite(settle_band_mm) && settle_band_mm > 0.0, "settle_band_mm", "must be finite and > 0",
          settle_band_mm);
}

std::string PlannerOptions::describe() const {
  std::ostringstream out;
  out << "method='" << to_string(method) << "', particles=" << pso.particles << ", iterations=" << pso.iterations
      << ", inertia='" << to_string(pso.inertia) << "', pso_seed=" << pso.seed << ", threads=" << pso.threads
      << ", shape_trajectory=" << (shapes_trajectory() ? "True" : "False") << ", interior_points=" << interior_points
      << ", fnn_search='" << to_string(fnn_search) << "', rules=" << rules
      << ", fnn_learning_rate=" << format_value(fnn_learning_rate) << ", payload=" << format_value(scenario.payload)
      << ", flexible=" << (scenario.flexible ? "True" : "False") << ", seed=" << scenario.seed
      << ", bandwidth_hz=" << format_value(bandwidth_hz) << ", gain_range=" << format_value(gain_range)
      << ", integral_range=" << format_value(integral_range)
      << ", vibration_cutoff_hz=" << format_value(vibration_cutoff_hz) << ", scenarios=" << scenario.family.count;
  return out.str();
}

// ---- Plan ---------------------------------------------------------------------------------------

LoopLog Plan::simulate() const { return simulate(loop_options.disturbances); }

LoopLog Plan::simulate(const DisturbanceOptions& disturbances) const {
  const std::unique_ptr<ControlLoop> loop = make_loop(disturbances);
  loop->run(loop->options().steps);
  return loop->log();
}

std::unique_ptr<ControlLoop> Plan::make_loop(const DisturbanceOptions& disturbances) const {
  if (!robot || !trajectory || !controller) throw InvalidInputError("plan: empty (plan or load one first)");
  LoopOptions options = loop_options;
  options.disturbances = disturbances;
  return std::make_unique<ControlLoop>(*robot, *trajectory, *controller, options);
}

RobustnessReport Plan::robustness(const std::vector<ScenarioPerturbation>& cases, double settle_band_mm,
                                  double vibration_cutoff_hz, const std::function<bool()>& keep_going) const {
  if (!robot || !trajectory || !controller) throw InvalidInputError("plan: empty (plan or load one first)");
  return evaluate_robustness(*robot, *trajectory, *controller, loop_options,
                             cases.empty() ? held_out_cases(robot->dof()) : cases, settle_band_mm, vibration_cutoff_hz,
                             keep_going);
}


// ---- Planner ------------------------------------------------------------------------------------

Planner::Planner(const RobotModel& robot, PlannerOptions options)
    : model_(std::make_shared<const RobotModel>(options.scenario.flexible ? robot : robot.rigid())),
      options_(std::move(options)) {
  options_.validate(model_->dof());
}

PidOptions Planner::default_gains(const Eigen::Ref<const Eigen::VectorXd>& q_start) const {
  const int n = model_->dof();
  require_size(q_start.size(), n, "q_start");
  require_finite(q_start, "q_start");
  Dynamics dynamics(*model_);
  const MatrixJ& mass = dynamics.mass_matrix(VectorJ(q_start));
  const double w = 2.0 * M_PI * options_.bandwidth_hz;
  PidOptions o;
  o.kp.resize(n);
  o.kd.resize(n);
  for (int j = 0; j < n; ++j) {
    const double inertia = mass(j, j) + model_->links()[j].flexibility.rotor_inertia;
    o.kp[j] = inertia * w * w;
    o.kd[j] = 2.0 * options_.damping_ratio * inertia * w;
  }
  o.ki = o.kp / options_.integral_time;
  if (options_.kp.size()) o.kp = options_.kp;
  if (options_.ki.size()) o.ki = options_.ki;
  if (options_.kd.size()) o.kd = options_.kd;
  return o;
}

std::unique_ptr<Controller> Planner::pid(const Eigen::Ref<const Eigen::VectorXd>& q_start, bool link_feedback) const {
  PidOptions o = default_gains(q_start);
  if (link_feedback) {
    o.link_kp.setZero(model_->dof());
    o.link_kd.setZero(model_->dof());
  }
  return std::make_unique<Pid>(*model_, o);
}

std::unique_ptr<Controller> Planner::initial_controller(const Eigen::Ref<const Eigen::VectorXd>& q_start) const {
  const int n = model_->dof();
  const PidOptions gains = default_gains(q_start);
  if (uses_fnn(options_.method)) {
    FnnControllerOptions o;
    o.kp = gains.kp;
    o.kd = gains.kd;
    o.learning_rate = options_.fnn_learning_rate;
    o.learning.leakage = options_.fnn_learning.leakage;
    o.learning.normalized = options_.fnn_learning.normalized;
    o.learning.dead_zone = options_.fnn_learning.dead_zone;
    o.learning.memberships = options_.fnn_learning.memberships;
    o.projection = options_.fnn_projection;
    o.validate(n, "controller");
    return std::make_unique<FnnController>(
        *model_, make_controller_network(n, options_.rules, options_.fnn_seed, options_.error_range, options_.rate_range),
        o);
  }
  if (options_.method == PlanMethod::ComputedTorque) {
    ComputedTorqueOptions o;
    // The outer loop shapes the error dynamics directly (unit inertia): the same bandwidth as the PID.
    const double w = 2.0 * M_PI * options_.bandwidth_hz;
    o.kp = options_.ct_kp.size() ? options_.ct_kp : VectorJ(VectorJ::Constant(n, w * w));
    o.kd = options_.ct_kd.size() ? options_.ct_kd : VectorJ(VectorJ::Constant(n, 2.0 * options_.damping_ratio * w));
    o.motor_kp = gains.kp;
    o.motor_kd = gains.kd;
    return std::make_unique<ComputedTorque>(*model_, o);
  }
  return pid(q_start, options_.method == PlanMethod::PidLink);
}

std::unique_ptr<Trajectory> Planner::reference(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                               const Eigen::Ref<const Eigen::VectorXd>& qf, double duration) const {
  check_move(q0, qf, duration, 0.0);
  const Eigen::VectorXd a = q0, b = qf;
  if (options_.shapes_trajectory()) {
    return bspline(a, b, duration, BSplineTrajectory::quintic_interior(a, b, options_.interior_points)).trajectory;
  }
  switch (options_.method) {
    case PlanMethod::SCurve: return scurve(*model_, a, b, duration).trajectory;
    case PlanMethod::Zvd: return zvd(a, b, duration, first_mode(b)).trajectory;
    default: return quintic(a, b, duration).trajectory;
  }
}

Mode Planner::first_mode(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  const int n = model_->dof();
  require_size(q.size(), n, "first_mode: q");
  require_finite(q, "first_mode: q");
  std::vector<int> flexible;
  for (int j = 0; j < n; ++j) {
    if (model_->links()[j].flexibility.is_flexible()) flexible.push_back(j);
  }
  if (flexible.empty()) throw InvalidInputError("first_mode: the model '" + model_->name() + "' has no flexible joint");
  Dynamics dynamics(*model_);
  const MatrixJ& full = dynamics.mass_matrix(VectorJ(q));
  const auto m = static_cast<Eigen::Index>(flexible.size());
  Eigen::MatrixXd mass(m, m), stiffness = Eigen::MatrixXd::Zero(m, m), damping = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index a = 0; a < m; ++a) {
    for (Eigen::Index b = 0; b < m; ++b) mass(a, b) = full(flexible[a], flexible[b]);
    stiffness(a, a) = model_->links()[flexible[a]].flexibility.stiffness;
    damping(a, a) = model_->links()[flexible[a]].flexibility.damping;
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

LoopOptions Planner::loop_options(double duration, double hold) const {
  const ScenarioOptions& s = options_.scenario;
  LoopOptions o;
  o.period = s.period;
  o.steps = static_cast<int>(std::llround((duration + hold) / s.period)) + 1;
  o.hold_start = duration;
  o.plant.payload = s.payload;
  o.plant.substeps = s.substeps;
  o.sensors.link_noise = o.sensors.motor_noise = s.encoder_noise;
  o.sensors.velocity_cutoff_hz = s.velocity_cutoff_hz;
  o.sensors.seed = s.seed;
  o.disturbances.seed = s.seed + 1;
  for (const RippleTerm& r : s.ripple) {
    TorqueDisturbance d;
    d.amplitude = r.amplitude;
    d.frequency_hz = r.frequency_hz;
    d.stop = duration;
    o.disturbances.torques.push_back(d);
  }
  o.disturbances.torques.insert(o.disturbances.torques.end(), s.extra_disturbances.begin(), s.extra_disturbances.end());
  o.validate(model_->dof());
  return o;
}

void Planner::check_move(const Eigen::Ref<const Eigen::VectorXd>& q_start,
                         const Eigen::Ref<const Eigen::VectorXd>& q_goal, double duration, double hold) const {
  const int n = model_->dof();
  for (const auto& [q, name] : {std::pair{&q_start, "q_start"}, std::pair{&q_goal, "q_goal"}}) {
    require_size(q->size(), n, name);
    require_finite(*q, name);
    for (int j = 0; j < n; ++j) {
      const JointLimits& l = model_->links()[j].limits;
      require((*q)[j] >= l.q_min && (*q)[j] <= l.q_max, std::string(name) + "[" + std::to_string(j) + "]",
              "must lie within the joint limits [" + format_value(l.q_min) + ", " + format_value(l.q_max) + "] rad",
              (*q)[j]);
    }
  }
  require(std::isfinite(duration) && duration > 0.0, "duration", "must be finite and > 0 s", duration);
  require(std::isfinite(hold) && hold >= 0.0, "hold", "must be finite and >= 0 s", hold);
  const double cycles = (duration + hold) / options_.scenario.period;
  require(cycles <= 1e7, "duration + hold", "must be at most 1e7 control periods", duration + hold);
}

Eigen::VectorXd Planner::solve_goal(const Eigen::Ref<const Eigen::VectorXd>& q_start,
                                    const Eigen::Matrix4d& goal_pose) const {
  require_size(q_start.size(), model_->dof(), "q_start");
  require_finite(q_start, "q_start");
  const Eigen::Isometry3d target = to_isometry(goal_pose, "goal_pose");
  Kinematics kinematics(*model_);
  IkOptions ik;
  ik.position_only = model_->dof() < 6;
  try {
    return kinematics.inverse(target, VectorJ(q_start), ik);
  } catch (const FailureError& e) {
    throw FailureError("plan: goal_pose unreachable (tool point " + format_value(target.translation().x()) + ", " +
                       format_value(target.translation().y()) + ", " + format_value(target.translation().z()) +
                       " m): " + e.what());
  }
}

Plan Planner::plan_to_pose(const Eigen::Ref<const Eigen::VectorXd>& q_start, const Eigen::Matrix4d& goal_pose,
                           double duration, double hold, const PsoCallback& callback) const {
  return plan(q_start, solve_goal(q_start, goal_pose), duration, hold, callback);
}

// ---- PlanProblem --------------------------------------------------------------------------------

struct PlanProblem::Impl {
  std::shared_ptr<const RobotModel> model;
  PlannerOptions options;
  LoopOptions loop;
  Eigen::VectorXd q0, qf;
  double duration = 0.0, hold = 0.0;
  Metrics baseline;
  CostBreakdown baseline_cost;
  std::vector<ScenarioPerturbation> perturbations;  // nominal first
  std::vector<Scenario> scenarios;                  // one per perturbation
  Reference reference;  // the untuned reference (quintic interior when shaping)
  Eigen::MatrixXd quintic_interior;
  std::unique_ptr<Controller> controller;  // the untuned controller
  Layout layout;
  Eigen::VectorXd lower, upper, guess;
  std::vector<std::string> names;
  std::vector<Worker> workers;
  bool tunes = false;

  // Runs every scenario on worker w with its controller parameters and interior set; aggregates.
  void evaluate(Worker& w) const {
    // Every scenario runs the same reference at the same period (the family perturbs the robot and
    // the disturbances, not the move or the limits): check it once per plan, or once per
    // evaluation when the PSO shapes it.
    if (layout.interior_points > 0 || !w.reference_checked) {
      scenarios.front().cost->reference_limits(w.slots.front().loop->reference(), scenarios.front().loop.period,
                                               w.sample, w.reference_out);
      w.reference_checked = true;
    }
    for (std::size_t k = 0; k < scenarios.size(); ++k) {
      ControlLoop& loop = *w.slots[k].loop;
      loop.reset();
      loop.run(scenarios[k].loop.steps);
      const Metrics& m = loop.evaluate(options.settle_band_mm, options.vibration_cutoff_hz);
      w.costs[k] = scenarios[k].cost->evaluate(loop.log(), m, w.reference_out);
    }
    aggregate(w.costs, options.scenario.family.worst_weight, w.total);
  }
  // A worker with a loop per scenario over these reference and controller (allocates).
  Worker make_worker(const Trajectory& trajectory, const Controller& c) const {
    Worker w;
    const bool shaping = layout.interior_points > 0;
    for (const Scenario& s : scenarios) {
      Slot slot;
      slot.loop = std::make_unique<ControlLoop>(*s.model, trajectory, c, s.loop);
      slot.spline = shaping ? &dynamic_cast<BSplineTrajectory&>(slot.loop->mutable_reference()) : nullptr;
      w.slots.push_back(std::move(slot));
    }
    w.parameters = c.parameters();
    w.interior = quintic_interior;
    w.sample.q.setZero(model->dof());
    int cycles = 0;
    for (const Scenario& s : scenarios) cycles = std::max(cycles, s.loop.steps);
    w.reference_out.assign(cycles, 0);
    w.costs.assign(scenarios.size(), CostBreakdown());
    return w;
  }
};

PlanProblem::PlanProblem(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PlanProblem::PlanProblem(PlanProblem&&) noexcept = default;
PlanProblem& PlanProblem::operator=(PlanProblem&&) noexcept = default;
PlanProblem::~PlanProblem() = default;

int PlanProblem::dimension() const { return static_cast<int>(impl_->lower.size()); }
const Eigen::VectorXd& PlanProblem::lower() const { return impl_->lower; }
const Eigen::VectorXd& PlanProblem::upper() const { return impl_->upper; }
const Eigen::VectorXd& PlanProblem::initial_guess() const { return impl_->guess; }
const std::vector<std::string>& PlanProblem::names() const { return impl_->names; }
bool PlanProblem::tunes() const { return impl_->tunes; }
const Metrics& PlanProblem::baseline() const { return impl_->baseline; }
const CostBreakdown& PlanProblem::baseline_cost() const { return impl_->baseline_cost; }
const std::vector<ScenarioPerturbation>& PlanProblem::scenarios() const { return impl_->perturbations; }
int PlanProblem::workers() const { return static_cast<int>(impl_->workers.size()); }
const CostBreakdown& PlanProblem::last_breakdown(int worker) const { return impl_->workers.at(worker).total; }
const std::vector<CostBreakdown>& PlanProblem::last_scenario_breakdowns(int worker) const {
  return impl_->workers.at(worker).costs;
}

void PlanProblem::set_workers(int count) {
  require(count >= 1 && count <= 1024, "workers", "must be in [1, 1024]", count);
  Impl& p = *impl_;
  p.workers.clear();
  for (int i = 0; i < count; ++i) p.workers.push_back(p.make_worker(*p.reference.trajectory, *p.controller));
}

double PlanProblem::cost(const Eigen::Ref<const Eigen::VectorXd>& x, int worker) {
  Impl& p = *impl_;
  if (worker < 0 || worker >= workers()) require(false, "worker", "must be in [0, workers())", worker);
  if (x.size() != dimension()) require_size(x.size(), dimension(), "decision");
  Worker& w = p.workers[worker];
  unpack(p.layout, x, w.parameters, w.interior);
  for (Slot& slot : w.slots) {
    slot.loop->controller().set_parameters(w.parameters);
    if (slot.spline) slot.spline->set_interior(w.interior);
  }
  p.evaluate(w);
  return w.total.total;
}

Plan PlanProblem::make_plan(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  const Impl& p = *impl_;
  std::unique_ptr<Controller> controller = p.controller->clone();
  Reference reference{p.reference.trajectory->clone(), p.reference.yaml};
  Plan plan;
  if (x.size() > 0) {
    require_size(x.size(), dimension(), "decision");
    Eigen::VectorXd parameters = controller->parameters();
    Eigen::MatrixXd interior = p.quintic_interior;
    unpack(p.layout, x, parameters, interior);
    controller->set_parameters(parameters);
    if (p.layout.interior_points > 0) reference = bspline(p.q0, p.qf, p.duration, interior);
    plan.decision = x;
    plan.decision_names = p.names;
    plan.decision_lower = p.lower;
    plan.decision_upper = p.upper;
  }
  plan.method = p.options.method;
  plan.robot = p.model;
  plan.loop_options = p.loop;
  plan.q_start = p.q0;
  plan.q_goal = p.qf;
  plan.duration = p.duration;
  plan.hold = p.hold;
  plan.baseline = p.baseline;
  plan.baseline_cost = p.baseline_cost;
  plan.reference_yaml = reference.yaml;
  plan.trajectory = std::move(reference.trajectory);
  plan.controller = std::move(controller);
  Worker w = p.make_worker(*plan.trajectory, *plan.controller);
  p.evaluate(w);
  plan.metrics = w.slots.front().loop->evaluate(p.options.settle_band_mm, p.options.vibration_cutoff_hz);
  plan.cost = w.total;
  plan.scenarios = p.perturbations;
  plan.scenario_costs = w.costs;
  return plan;
}

PlanProblem Planner::problem(const Eigen::Ref<const Eigen::VectorXd>& q_start,
                             const Eigen::Ref<const Eigen::VectorXd>& q_goal, double duration, double hold) const {
  check_move(q_start, q_goal, duration, hold);
  auto p = std::make_unique<PlanProblem::Impl>();
  const int n = model_->dof();
  p->model = model_;
  p->options = options_;
  p->q0 = q_start;
  p->qf = q_goal;
  p->duration = duration;
  p->hold = hold;
  p->loop = loop_options(duration, hold);

  // The untuned PID on the quintic: every method's cost is normalized by it, scenario by scenario.
  const Reference base = quintic(p->q0, p->qf, duration);
  require_within_limits(*base.trajectory, *model_, p->loop.period);
  const std::unique_ptr<Controller> untuned = pid(p->q0, false);
  const std::vector<bool> moving = moving_links(*model_, *base.trajectory);
  p->perturbations = options_.scenario.family.draw(n);
  std::vector<CostBreakdown> baseline_costs;
  for (const ScenarioPerturbation& perturbation : p->perturbations) {
    PerturbedScenario world = perturb(*model_, p->loop, perturbation);
    Scenario s;
    s.model = p->scenarios.empty() ? model_ : std::make_shared<const RobotModel>(std::move(world.model));
    s.loop = std::move(world.options);
    ControlLoop baseline_loop(*s.model, *base.trajectory, *untuned, s.loop);
    baseline_loop.run(s.loop.steps);
    s.baseline = baseline_loop.evaluate(options_.settle_band_mm, options_.vibration_cutoff_hz);
    s.cost = std::make_unique<CostModel>(*s.model, options_.weights, s.baseline, s.loop.steps, moving);
    TrajectorySample sample;
    std::vector<std::uint8_t> reference_out(s.loop.steps);
    s.cost->reference_limits(*base.trajectory, s.loop.period, sample, reference_out);
    s.baseline_cost = s.cost->evaluate(baseline_loop.log(), s.baseline, reference_out);
    baseline_costs.push_back(s.baseline_cost);
    p->scenarios.push_back(std::move(s));
  }
  p->baseline = p->scenarios.front().baseline;
  aggregate(baseline_costs, options_.scenario.family.worst_weight, p->baseline_cost);

  const bool shaping = options_.shapes_trajectory();
  p->quintic_interior =
      shaping ? BSplineTrajectory::quintic_interior(p->q0, p->qf, options_.interior_points) : Eigen::MatrixXd(0, n);
  p->reference = shaping ? bspline(p->q0, p->qf, duration, p->quintic_interior)
                 : options_.method == PlanMethod::SCurve ? scurve(*model_, p->q0, p->qf, duration)
                 : options_.method == PlanMethod::Zvd    ? zvd(p->q0, p->qf, duration, first_mode(p->qf))
                                                         : quintic(p->q0, p->qf, duration);
  if (!shaping) require_within_limits(*p->reference.trajectory, *model_, p->loop.period);
  p->controller = initial_controller(p->q0);
  p->tunes = options_.method != PlanMethod::Fnn;

  p->layout.parameters = p->tunes ? searched_parameters(*p->controller, options_.method, options_.fnn_search, n) : 0;
  p->layout.interior_points = shaping ? options_.interior_points : 0;
  p->layout.dof = n;
  const Eigen::VectorXd& initial = p->controller->parameters();
  Eigen::VectorXd scale = uses_fnn(options_.method) ? Eigen::VectorXd(initial.head(2 * n)) : initial;
  if (options_.method == PlanMethod::PidLink) scale.tail(2 * n) << initial.head(n), initial.segment(2 * n, n);
  const ParameterBounds bounds = search_box(*p->controller, options_, scale, n);
  const std::vector<std::string> names = p->controller->parameter_names();
  const int size = p->layout.size();
  p->lower.resize(size);
  p->upper.resize(size);
  p->guess.resize(size);
  const int na = p->layout.parameters;
  p->lower.head(na) = bounds.lower.head(na);
  p->upper.head(na) = bounds.upper.head(na);
  p->guess.head(na) = p->controller->parameters().head(na).cwiseMax(bounds.lower.head(na)).cwiseMin(bounds.upper.head(na));
  p->names.assign(names.begin(), names.begin() + na);
  for (int r = 0; r < p->layout.interior_points; ++r) {
    for (int j = 0; j < n; ++j) {
      const double range = std::max(options_.interior_range * std::abs(p->qf[j] - p->q0[j]), 0.01);
      const int i = na + r * n + j;
      p->guess[i] = p->quintic_interior(r, j);
      p->lower[i] = p->guess[i] - range;
      p->upper[i] = p->guess[i] + range;
      p->names.push_back("interior[" + std::to_string(r) + "][" + std::to_string(j) + "]");
    }
  }
  PlanProblem problem(std::move(p));
  problem.set_workers(1);
  return problem;
}

Plan Planner::plan(const Eigen::Ref<const Eigen::VectorXd>& q_start, const Eigen::Ref<const Eigen::VectorXd>& q_goal,
                   double duration, double hold, const PsoCallback& callback) const {
  const auto started = std::chrono::steady_clock::now();
  PlanProblem problem = this->problem(q_start, q_goal, duration, hold);
  Plan plan;
  if (problem.tunes()) {
    AdaptivePso pso(problem.lower(), problem.upper(), options_.pso);
    pso.set_initial_guess(problem.initial_guess());
    problem.set_workers(pso.max_workers());
    const PsoResult result = pso.minimize(
        [&problem](const Eigen::Ref<const Eigen::VectorXd>& x, int worker) { return problem.cost(x, worker); },
        callback);
    plan = problem.make_plan(result.x);
    plan.history = result.history;
    plan.evaluations = result.evaluations;
    plan.iterations = result.iterations;
    plan.converged_iteration = result.converged_iteration;
    plan.stopped_early = result.stopped_by_callback;
    plan.pso_stop = result.stop;
  } else {
    plan = problem.make_plan(Eigen::VectorXd());
  }
  plan.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return plan;
}

}  // namespace psofnn
