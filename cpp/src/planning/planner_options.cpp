#include "psofnn/planning/planner_options.hpp"

#include <cmath>
#include <sstream>

namespace psofnn {

namespace {

const Named<PlanMethod> kPresets[] = {
    {"pso_nn", {ControllerKind::Fnn, ReferenceKind::BSpline, true}},
    {"pid", {ControllerKind::Pid, ReferenceKind::Quintic, true}},
    {"pid_link", {ControllerKind::PidLink, ReferenceKind::Quintic, true}},
    {"computed_torque", {ControllerKind::ComputedTorque, ReferenceKind::Quintic, true}},
    {"fnn", {ControllerKind::Fnn, ReferenceKind::Quintic, false}},
    {"scurve", {ControllerKind::Pid, ReferenceKind::SCurve, true}},
    {"zvd", {ControllerKind::Pid, ReferenceKind::Zvd, true}},
    {"ei", {ControllerKind::Pid, ReferenceKind::Ei, true}}};

constexpr Named<FnnSearch> kSearches[] = {
    {"all", FnnSearch::All}, {"membership", FnnSearch::Membership}, {"gains", FnnSearch::Gains}};

void require_gains(const VectorJ& gains, int dof, const std::string& where) {
  require_nonnegative_joints(gains, dof, where, true);
}

// The move sets steps and hold_start; a value given for them would be overwritten, so it is refused.
void validate_move_loop(const LoopOptions& loop, int dof) {
  require(loop.steps == 0, "loop.steps", "is the move's ((duration + hold) / period + 1 cycles): leave it 0",
          loop.steps);
  require(!loop.hold_start, "loop.hold_start", "is the move's duration: leave it unset",
          loop.hold_start.value_or(0.0));
  LoopOptions checked = loop;
  checked.steps = 1;
  checked.validate(dof, "loop.");
}

}  // namespace

std::string to_string(ControllerKind controller) { return name_of(kControllerKindNames, controller); }
ControllerKind controller_kind_from_string(const std::string& name) {
  return value_of(kControllerKindNames, name, "controller");
}
std::string to_string(ReferenceKind reference) { return name_of(kReferenceKindNames, reference); }
ReferenceKind reference_kind_from_string(const std::string& name) { return value_of(kReferenceKindNames, name, "reference"); }

bool PlanMethod::operator==(const PlanMethod& other) const {
  return controller == other.controller && reference == other.reference && tuned == other.tuned;
}

std::string PlanMethod::name() const {
  for (const auto& [preset, method] : kPresets) {
    if (method == *this) return preset;
  }
  return to_string(controller) + "+" + to_string(reference);
}

void PlanMethod::validate(const std::string& prefix) const {
  const auto fail = [&](const char* key, const std::string& what) {
    throw InvalidInputError(prefix + key + ": " + what);
  };
  if (!tuned && (controller != ControllerKind::Fnn || reference != ReferenceKind::Quintic)) {
    fail("tuned", "false is only available for controller fnn on reference quintic (the fnn preset), got controller '" +
                      to_string(controller) + "', reference '" + to_string(reference) + "'");
  }
  if (reference != ReferenceKind::Quintic && reference != ReferenceKind::BSpline && controller != ControllerKind::Pid) {
    fail("reference", "'" + to_string(reference) + "' is only tracked by controller pid, got controller '" +
                          to_string(controller) + "'");
  }
}

PlanMethod plan_method_from_string(const std::string& name) {
  const std::size_t plus = name.find('+');
  if (plus == std::string::npos) return value_of(kPresets, name, "method");
  return {controller_kind_from_string(name.substr(0, plus)), reference_kind_from_string(name.substr(plus + 1)), true};
}

std::vector<std::string> plan_method_presets() {
  std::vector<std::string> names;
  for (const auto& entry : kPresets) names.emplace_back(entry.first);
  return names;
}

std::string to_string(FnnSearch search) { return name_of(kSearches, search); }
FnnSearch fnn_search_from_string(const std::string& name) { return value_of(kSearches, name, "fnn_search"); }

void PlannerOptions::validate(int dof) const {
  validate_move_loop(loop, dof);
  family.validate(dof);
  for (std::size_t i = 0; i < ripple.size(); ++i) {
    const std::string where = "ripple[" + std::to_string(i) + "]";
    require(std::isfinite(ripple[i].amplitude), where + ".amplitude", "must be finite", ripple[i].amplitude);
    require_nonnegative(ripple[i].frequency_hz, where + ".frequency_hz");
  }
  pso.validate();
  weights.validate();
  method.validate();
  require(interior_points >= 1 && interior_points <= 64, "interior_points", "must be in [1, 64]", interior_points);
  require(std::isfinite(interior_range) && interior_range > 0.0, "interior_range", "must be finite and > 0",
          interior_range);
  require(std::isfinite(fnn_weight_range) && fnn_weight_range > 0.0 && fnn_weight_range <= 1.0, "fnn_weight_range",
          "must be in (0, 1]", fnn_weight_range);
  network.validate("network");
  require_nonnegative(fnn.learning_rate, "fnn.learning_rate");
  fnn.learning.validate("fnn.learning");
  require(std::isfinite(fnn.projection_weight_range) && fnn.projection_weight_range > 0.0,
          "fnn.learning.weight_range", "must be finite and > 0", fnn.projection_weight_range);
  for (const auto& [gains, name] : {std::pair{&pid.kp, "pid.kp"}, std::pair{&pid.ki, "pid.ki"},
                                    std::pair{&pid.kd, "pid.kd"}, std::pair{&pid.link_kp, "pid.link_kp"},
                                    std::pair{&pid.link_kd, "pid.link_kd"}, std::pair{&computed_torque.kp, "computed_torque.kp"},
                                    std::pair{&computed_torque.kd, "computed_torque.kd"},
                                    std::pair{&computed_torque.motor_kp, "computed_torque.motor_kp"},
                                    std::pair{&computed_torque.motor_kd, "computed_torque.motor_kd"},
                                    std::pair{&fnn.kp, "fnn.kp"}, std::pair{&fnn.kd, "fnn.kd"}, std::pair{&fnn.ki, "fnn.ki"}}) {
    require_gains(*gains, dof, name);
  }
  require(std::isfinite(pid.derivative_cutoff_hz) && pid.derivative_cutoff_hz > 0.0, "pid.derivative_cutoff_hz",
          "must be finite and > 0", pid.derivative_cutoff_hz);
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
  out << "method='" << method.name() << "', particles=" << pso.particles << ", iterations=" << pso.iterations
      << ", inertia='" << to_string(pso.inertia) << "', pso_seed=" << pso.seed << ", threads=" << pso.threads
      << ", interior_points=" << interior_points
      << ", fnn_search='" << to_string(fnn_search) << "', network.rules=" << network.rules
      << ", network.per_joint=" << (network.per_joint ? "True" : "False")
      << ", fnn.learning_rate=" << format_value(fnn.learning_rate)
      << ", fnn_integral=" << (fnn_integral ? "True" : "False") << ", payload=" << format_value(loop.plant.payload)
      << ", flexible=" << (flexible ? "True" : "False") << ", sensor_seed=" << loop.sensors.seed
      << ", bandwidth_hz=" << format_value(bandwidth_hz) << ", gain_range=" << format_value(gain_range)
      << ", integral_range=" << format_value(integral_range)
      << ", vibration_cutoff_hz=" << format_value(vibration_cutoff_hz) << ", scenarios=" << family.count;
  return out.str();
}

}  // namespace psofnn
