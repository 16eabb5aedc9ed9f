#include "psofnn/loop_config.hpp"
#include "psofnn/scenarios.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace psofnn {

namespace {

namespace fs = std::filesystem;

// A YAML node together with its key path, so every error can say where it happened.
class Key {
 public:
  Key(YAML::Node node, std::string path) : node_(std::move(node)), path_(std::move(path)) {}

  const std::string& path() const { return path_; }
  bool defined() const { return node_.IsDefined() && !node_.IsNull(); }
  bool has(const std::string& key) const {
    return defined() && node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
  }
  Key operator[](const std::string& key) const { return {node_[key], path_.empty() ? key : path_ + "." + key}; }
  std::size_t size() const { return node_.size(); }
  Key at(std::size_t i) const { return {node_[i], path_ + "[" + std::to_string(i) + "]"}; }
  const YAML::Node& node() const { return node_; }

  [[noreturn]] void fail(const std::string& what) const { throw InvalidInputError(path_ + ": " + what); }

  Key required(const std::string& key) const {
    if (!has(key)) (*this)[key].fail("missing required key");
    return (*this)[key];
  }
  void map(const std::vector<std::string>& known) const {
    if (!defined() || !node_.IsMap()) fail("must be a mapping");
    std::vector<std::string> seen;
    for (const auto& item : node_) {
      const std::string key = item.first.as<std::string>();
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) (*this)[key].fail("duplicate key");
      seen.push_back(key);
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        (*this)[key].fail("unknown key (known: " + list + ")");
      }
    }
  }
  void sequence() const {
    if (!defined() || !node_.IsSequence()) fail("must be a list");
  }

  std::string text() const {
    if (!defined() || !node_.IsScalar()) fail("must be a scalar");
    return node_.Scalar();
  }
  double number() const {
    const std::string s = text();
    if (s == ".inf" || s == "inf" || s == "+.inf") return std::numeric_limits<double>::infinity();
    if (s == "-.inf" || s == "-inf") return -std::numeric_limits<double>::infinity();
    if (s == ".nan" || s == "nan" || s == "NaN") return std::numeric_limits<double>::quiet_NaN();
    try {
      return node_.as<double>();
    } catch (const YAML::Exception&) {
      fail("must be a number, got '" + s + "'");
    }
  }
  long long integer() const {
    const double v = number();
    if (!std::isfinite(v) || v != std::floor(v) || std::abs(v) > 9.0e15) fail("must be an integer, got " + text());
    return static_cast<long long>(v);
  }
  int small_integer() const {
    const long long v = integer();
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
      fail("must fit a 32-bit integer, got " + text());
    }
    return static_cast<int>(v);
  }
  bool boolean() const {
    try {
      return node_.as<bool>();
    } catch (const YAML::Exception&) {
      fail("must be true or false, got '" + text() + "'");
    }
  }
  std::uint64_t seed() const {
    const long long v = integer();
    if (v < 0) fail("must be >= 0, got " + text());
    return static_cast<std::uint64_t>(v);
  }
  // One number per joint; a single number is used for every joint.
  VectorJ joints(int dof) const {
    if (defined() && node_.IsScalar()) return VectorJ::Constant(dof, number());
    sequence();
    if (static_cast<int>(size()) != dof) {
      fail("must have " + std::to_string(dof) + " entries (one per joint), got " + std::to_string(size()));
    }
    VectorJ v(dof);
    for (int j = 0; j < dof; ++j) v[j] = at(j).number();
    return v;
  }
  Eigen::VectorXd vector() const {
    sequence();
    if (size() < 1 || size() > static_cast<std::size_t>(kMaxDof)) {
      fail("must have 1 to " + std::to_string(kMaxDof) + " entries, got " + std::to_string(size()));
    }
    Eigen::VectorXd v(size());
    for (std::size_t i = 0; i < size(); ++i) v[i] = at(i).number();
    return v;
  }
  template <typename T>
  T choice(const std::vector<std::pair<std::string, T>>& options) const {
    const std::string s = text();
    std::string list;
    for (const auto& [name, value] : options) {
      if (name == s) return value;
      list += (list.empty() ? "" : ", ") + name;
    }
    fail("must be one of " + list + ", got '" + s + "'");
  }

  double number_or(const std::string& key, double fallback) const {
    return has(key) ? (*this)[key].number() : fallback;
  }
  VectorJ joints_or(const std::string& key, int dof, const VectorJ& fallback) const {
    return has(key) ? (*this)[key].joints(dof) : fallback;
  }

 private:
  YAML::Node node_;
  std::string path_;
};

std::string emit(const YAML::Node& node) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << node;
  return out.c_str();
}

YAML::Node load_yaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InvalidInputError(source + ": invalid YAML: " + e.what());
  }
}

// Rethrows a library error with the key path in front.
template <typename F>
auto located(const std::string& path, F&& make) {
  try {
    return make();
  } catch (const InvalidInputError& e) {
    throw InvalidInputError(path + ": " + e.what());
  }
}

RobotModel read_robot(const Key& key, const std::string& base_dir, const std::vector<std::string>& preset_dirs) {
  if (key.defined() && key.node().IsMap()) {
    return located(key.path(), [&] { return RobotModel::from_yaml_string(emit(key.node()), key.path()); });
  }
  const std::string name = key.text();
  fs::path path(name);
  if (path.is_relative()) path = fs::path(base_dir) / path;
  if (!fs::exists(path) && name.find('/') == std::string::npos) {
    for (const auto& dir : preset_dirs) {
      const fs::path candidate = fs::path(dir) / (name + ".yaml");
      if (fs::exists(candidate)) {
        path = candidate;
        break;
      }
    }
  }
  if (!fs::exists(path)) key.fail("no robot file or preset named '" + name + "'");
  return located(key.path(), [&] { return RobotModel::from_yaml_file(path.string()); });
}

PlantOptions read_plant(const Key& key, int dof) {
  PlantOptions p;
  if (!key.defined()) return p;
  key.map({"flexible", "payload", "viscous_friction", "coulomb_friction", "coulomb_velocity", "substeps",
           "velocity_limit"});
  p.payload = key.number_or("payload", p.payload);
  p.viscous_friction = key.joints_or("viscous_friction", dof, p.viscous_friction);
  p.coulomb_friction = key.joints_or("coulomb_friction", dof, p.coulomb_friction);
  p.coulomb_velocity = key.number_or("coulomb_velocity", p.coulomb_velocity);
  if (key.has("substeps")) p.substeps = key["substeps"].small_integer();
  p.velocity_limit = key.number_or("velocity_limit", p.velocity_limit);
  return p;
}

SensorOptions read_sensors(const Key& key) {
  SensorOptions s;
  if (!key.defined()) return s;
  key.map({"noise", "link_noise", "motor_noise", "quantization", "velocity_cutoff_hz", "seed"});
  s.link_noise = s.motor_noise = key.number_or("noise", 0.0);
  s.link_noise = key.number_or("link_noise", s.link_noise);
  s.motor_noise = key.number_or("motor_noise", s.motor_noise);
  s.quantization = key.number_or("quantization", s.quantization);
  s.velocity_cutoff_hz = key.number_or("velocity_cutoff_hz", s.velocity_cutoff_hz);
  if (key.has("seed")) s.seed = key["seed"].seed();
  return s;
}

int read_joint(const Key& key, bool allow_all) {
  if (allow_all && key.text() == "all") return -1;
  return key.small_integer();
}

TorqueDisturbance read_torque(const Key& key) {
  key.map({"type", "amplitude", "frequency_hz", "phase", "joint", "start", "stop", "side"});
  TorqueDisturbance d;
  d.kind = key.required("type").choice<DisturbanceKind>(
      {{"sine", DisturbanceKind::Sine}, {"step", DisturbanceKind::Step}, {"noise", DisturbanceKind::Noise}});
  d.amplitude = key.required("amplitude").number();
  if (d.kind == DisturbanceKind::Sine) d.frequency_hz = key.required("frequency_hz").number();
  d.phase = key.number_or("phase", d.phase);
  if (key.has("joint")) d.joint = read_joint(key["joint"], true);
  d.start = key.number_or("start", d.start);
  d.stop = key.number_or("stop", d.stop);
  if (key.has("side")) {
    d.side = key["side"].choice<DisturbanceSide>({{"motor", DisturbanceSide::Motor}, {"link", DisturbanceSide::Link}});
  }
  return d;
}

DisturbanceOptions read_disturbances(const Key& key) {
  DisturbanceOptions d;
  if (!key.defined()) return d;
  key.map({"seed", "torques", "payload_changes"});
  if (key.has("seed")) d.seed = key["seed"].seed();
  if (key.has("torques")) {
    const Key list = key["torques"];
    list.sequence();
    for (std::size_t i = 0; i < list.size(); ++i) d.torques.push_back(read_torque(list.at(i)));
  }
  if (key.has("payload_changes")) {
    const Key list = key["payload_changes"];
    list.sequence();
    for (std::size_t i = 0; i < list.size(); ++i) {
      const Key item = list.at(i);
      item.map({"time", "mass"});
      d.payload_changes.push_back({item.required("time").number(), item.required("mass").number()});
    }
  }
  return d;
}

std::vector<SensorFault> read_faults(const Key& key) {
  std::vector<SensorFault> faults;
  if (!key.defined()) return faults;
  key.sequence();
  for (std::size_t i = 0; i < key.size(); ++i) {
    const Key item = key.at(i);
    item.map({"type", "encoder", "joint", "start", "stop"});
    SensorFault f;
    f.missing = item.required("type").choice<bool>({{"sensor_nan", false}, {"sensor_missing", true}});
    if (item.has("encoder")) f.motor_side = item["encoder"].choice<bool>({{"link", false}, {"motor", true}});
    f.joint = read_joint(item.required("joint"), false);
    f.start = item.number_or("start", f.start);
    f.stop = item.number_or("stop", f.stop);
    faults.push_back(f);
  }
  return faults;
}

SafetyOptions read_safety(const Key& key, int dof) {
  SafetyOptions s;
  if (!key.defined()) return s;
  key.map({"mode", "kp", "kd", "torque_tolerance", "joint_limit_margin"});
  if (key.has("mode")) {
    s.mode = key["mode"].choice<SafeMode>({{"hold", SafeMode::Hold}, {"zero_torque", SafeMode::ZeroTorque}});
  }
  s.kp = key.joints_or("kp", dof, s.kp);
  s.kd = key.joints_or("kd", dof, s.kd);
  s.torque_tolerance = key.number_or("torque_tolerance", s.torque_tolerance);
  s.joint_limit_margin = key.number_or("joint_limit_margin", s.joint_limit_margin);
  return s;
}

const std::vector<std::string> kOptionKeys = {"period", "steps", "hold_start", "plant", "sensors",
                                              "disturbances", "faults", "safety"};

// The loop option keys of `root` (a config or an options map).
LoopOptions read_options(const Key& root, int dof) {
  LoopOptions o;
  o.period = root.number_or("period", o.period);
  if (root.has("steps")) o.steps = root["steps"].small_integer();
  o.hold_start = root.number_or("hold_start", o.hold_start);
  o.plant = read_plant(root["plant"], dof);
  o.sensors = read_sensors(root["sensors"]);
  o.disturbances = read_disturbances(root["disturbances"]);
  o.faults = read_faults(root["faults"]);
  o.safety = read_safety(root["safety"], dof);
  o.validate(dof);
  return o;
}

FuzzyNeuralNetwork read_network(const Key& key, int dof) {
  if (key.has("centres") || key.has("parameters") || key.has("inputs")) {
    return located(key.path(), [&] { return FuzzyNeuralNetwork::from_yaml(emit(key.node())); });
  }
  key.map({"rules", "seed", "error_range", "rate_range"});
  const long long rules = key.has("rules") ? key["rules"].integer() : 15;
  if (rules < 1 || rules > 10000) key["rules"].fail("must be in [1, 10000], got " + std::to_string(rules));
  const std::uint64_t seed = key.has("seed") ? key["seed"].seed() : 0;
  const double error_range = key.number_or("error_range", 0.05);
  const double rate_range = key.number_or("rate_range", 0.5);
  require(std::isfinite(error_range) && error_range > 0.0, key.path() + ".error_range", "must be finite and > 0",
          error_range);
  require(std::isfinite(rate_range) && rate_range > 0.0, key.path() + ".rate_range", "must be finite and > 0",
          rate_range);
  FuzzyNeuralNetwork network(2 * dof, static_cast<int>(rules), dof, seed);
  Eigen::VectorXd upper(2 * dof);
  upper << Eigen::VectorXd::Constant(dof, error_range), Eigen::VectorXd::Constant(dof, rate_range);
  network.initialize_from_ranges(-upper, upper);
  return network;
}

std::unique_ptr<Controller> read_controller(const Key& key, const RobotModel& nominal) {
  const int n = nominal.dof();
  const std::string type = key.required("type").text();
  if (type == "pid") {
    key.map({"type", "kp", "ki", "kd", "link_kp", "link_kd", "derivative_cutoff_hz", "gravity_feedforward"});
    PidOptions o;
    o.kp = key.required("kp").joints(n);
    o.ki = key.joints_or("ki", n, VectorJ::Zero(n));
    o.kd = key.required("kd").joints(n);
    if (key.has("link_kp") || key.has("link_kd")) {
      o.link_kp = key.joints_or("link_kp", n, VectorJ::Zero(n));
      o.link_kd = key.joints_or("link_kd", n, VectorJ::Zero(n));
    }
    o.derivative_cutoff_hz = key.number_or("derivative_cutoff_hz", o.derivative_cutoff_hz);
    if (key.has("gravity_feedforward")) o.gravity_feedforward = key["gravity_feedforward"].boolean();
    o.validate(n, key.path());
    return std::make_unique<Pid>(nominal, o);
  }
  if (type == "computed_torque") {
    key.map({"type", "kp", "kd", "motor_kp", "motor_kd"});
    ComputedTorqueOptions o;
    o.kp = key.required("kp").joints(n);
    o.kd = key.required("kd").joints(n);
    if (nominal.is_flexible()) {
      o.motor_kp = key.required("motor_kp").joints(n);
      o.motor_kd = key.required("motor_kd").joints(n);
    }
    o.validate(n, nominal.is_flexible(), key.path());
    return std::make_unique<ComputedTorque>(nominal, o);
  }
  if (type == "fnn") {
    key.map({"type", "kp", "kd", "learning_rate", "gravity_feedforward", "learning", "network"});
    FnnControllerOptions o;
    o.kp = key.required("kp").joints(n);
    o.kd = key.required("kd").joints(n);
    o.learning_rate = key.number_or("learning_rate", o.learning_rate);
    if (key.has("gravity_feedforward")) o.gravity_feedforward = key["gravity_feedforward"].boolean();
    if (key.has("learning")) {
      const Key rule = key["learning"];
      rule.map({"leakage", "normalized", "dead_zone", "memberships", "projection", "weight_range"});
      o.learning.leakage = rule.number_or("leakage", o.learning.leakage);
      if (rule.has("normalized")) o.learning.normalized = rule["normalized"].boolean();
      o.learning.dead_zone = rule.number_or("dead_zone", o.learning.dead_zone);
      if (rule.has("memberships")) o.learning.memberships = rule["memberships"].boolean();
      if (rule.has("projection")) o.projection = rule["projection"].boolean();
      o.projection_weight_range = rule.number_or("weight_range", o.projection_weight_range);
    }
    o.validate(n, key.path());
    const YAML::Node empty(YAML::NodeType::Map);
    const Key network = key.has("network") ? key["network"] : Key(empty, key.path() + ".network");
    return std::make_unique<FnnController>(nominal, read_network(network, n), o);
  }
  key["type"].fail("must be one of pid, computed_torque, fnn, got '" + type + "'");
}

Eigen::VectorXd read_end(const Key& key, const std::string& name, int dof) {
  const Eigen::VectorXd v = key.required(name).vector();
  if (v.size() != dof) key[name].fail("must have " + std::to_string(dof) + " entries, got " + std::to_string(v.size()));
  return v;
}

Eigen::VectorXd limit_or(const Key& key, const std::string& name, const VectorJ& fallback) {
  return key.has(name) ? Eigen::VectorXd(key[name].joints(static_cast<int>(fallback.size()))) : Eigen::VectorXd(fallback);
}

VectorJ model_limit(const RobotModel& model, double JointLimits::*field) {
  VectorJ v(model.dof());
  for (int j = 0; j < model.dof(); ++j) v[j] = model.links()[j].limits.*field;
  return v;
}

std::unique_ptr<Trajectory> read_reference(const Key& key, const RobotModel& model) {
  const int n = model.dof();
  const std::string type = key.required("type").text();
  if (type == "shaped") {
    key.map({"type", "base", "frequency_hz", "damping_ratio"});
    const auto base = read_reference(key.required("base"), model);
    const double f = key.required("frequency_hz").number();
    const double zeta = key.number_or("damping_ratio", 0.0);
    return located(key.path(), [&]() -> std::unique_ptr<Trajectory> {
      return std::make_unique<ShapedTrajectory>(*base, f, zeta);
    });
  }
  if (type == "quintic") {
    key.map({"type", "q0", "qf", "duration"});
    const Eigen::VectorXd q0 = read_end(key, "q0", n), qf = read_end(key, "qf", n);
    const double duration = key.required("duration").number();
    return located(key.path(), [&]() -> std::unique_ptr<Trajectory> {
      return std::make_unique<QuinticTrajectory>(q0, qf, duration);
    });
  }
  if (type == "bspline") {
    key.map({"type", "q0", "qf", "duration", "interior"});
    const Eigen::VectorXd q0 = read_end(key, "q0", n), qf = read_end(key, "qf", n);
    const double duration = key.required("duration").number();
    Eigen::MatrixXd interior(0, n);
    if (key.has("interior")) {
      const Key rows = key["interior"];
      rows.sequence();
      interior.resize(static_cast<Eigen::Index>(rows.size()), n);
      for (std::size_t i = 0; i < rows.size(); ++i) interior.row(i) = rows.at(i).joints(n).transpose();
    }
    return located(key.path(), [&]() -> std::unique_ptr<Trajectory> {
      return std::make_unique<BSplineTrajectory>(q0, qf, duration, interior);
    });
  }
  if (type == "scurve") {
    key.map({"type", "q0", "qf", "duration", "qd_max", "qdd_max", "jerk_max"});
    const Eigen::VectorXd q0 = read_end(key, "q0", n), qf = read_end(key, "qf", n);
    const Eigen::VectorXd v = limit_or(key, "qd_max", model_limit(model, &JointLimits::qd_max));
    const Eigen::VectorXd a = limit_or(key, "qdd_max", model_limit(model, &JointLimits::qdd_max));
    const Eigen::VectorXd j = limit_or(key, "jerk_max", model_limit(model, &JointLimits::jerk_max));
    return located(key.path(), [&]() -> std::unique_ptr<Trajectory> {
      if (key.has("duration")) return std::make_unique<SCurveTrajectory>(q0, qf, v, a, j, key["duration"].number());
      return std::make_unique<SCurveTrajectory>(q0, qf, v, a, j);
    });
  }
  key["type"].fail("must be one of quintic, bspline, scurve, shaped, got '" + type + "'");
}

ScenarioPerturbation read_perturbation(const Key& key, int dof) {
  key.map({"name", "payload", "stiffness_scale", "damping_scale", "viscous_friction", "coulomb_friction",
           "ripple_scale", "ripple_phase", "ripple_frequency_scale", "sensor_seed", "extra_hold"});
  ScenarioPerturbation p;
  p.name = key.required("name").text();
  if (key.has("payload")) p.payload = key["payload"].number();
  p.stiffness_scale = key.joints_or("stiffness_scale", dof, p.stiffness_scale);
  p.damping_scale = key.joints_or("damping_scale", dof, p.damping_scale);
  p.viscous_friction = key.joints_or("viscous_friction", dof, p.viscous_friction);
  p.coulomb_friction = key.joints_or("coulomb_friction", dof, p.coulomb_friction);
  p.ripple_scale = key.number_or("ripple_scale", p.ripple_scale);
  p.ripple_phase = key.number_or("ripple_phase", p.ripple_phase);
  p.ripple_frequency_scale = key.number_or("ripple_frequency_scale", p.ripple_frequency_scale);
  if (key.has("sensor_seed")) p.sensor_seed = key["sensor_seed"].seed();
  p.extra_hold = key.number_or("extra_hold", p.extra_hold);
  p.validate(dof, key.path());
  return p;
}

std::string flow_list(const VectorJ& v) {
  std::ostringstream out;
  out.precision(17);
  out << "[";
  for (Eigen::Index j = 0; j < v.size(); ++j) out << (j ? ", " : "") << v[j];
  out << "]";
  return out.str();
}

}  // namespace

std::vector<ScenarioPerturbation> parse_perturbations(const std::string& text, int dof, const std::string& source) {
  const Key root(load_yaml(text, source), source);
  root.sequence();
  std::vector<ScenarioPerturbation> cases;
  for (std::size_t i = 0; i < root.size(); ++i) cases.push_back(read_perturbation(root.at(i), dof));
  if (cases.empty()) root.fail("must list at least one case");
  return cases;
}

std::vector<ScenarioPerturbation> load_perturbations(const std::string& path, int dof) {
  std::ifstream in(path);
  if (!in) throw InvalidInputError(path + ": cannot open the cases file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_perturbations(text.str(), dof, path);
}

std::string perturbations_to_yaml(const std::vector<ScenarioPerturbation>& cases) {
  std::ostringstream out;
  out.precision(17);
  for (const ScenarioPerturbation& p : cases) {
    YAML::Emitter name;
    name << YAML::DoubleQuoted << p.name;
    out << "- {name: " << name.c_str();
    if (p.payload) out << ", payload: " << *p.payload;
    const std::pair<const char*, const VectorJ*> vectors[] = {{"stiffness_scale", &p.stiffness_scale},
                                                              {"damping_scale", &p.damping_scale},
                                                              {"viscous_friction", &p.viscous_friction},
                                                              {"coulomb_friction", &p.coulomb_friction}};
    for (const auto& [key, v] : vectors) {
      if (v->size()) out << ", " << key << ": " << flow_list(*v);
    }
    out << ", ripple_scale: " << p.ripple_scale << ", ripple_phase: " << p.ripple_phase
        << ", ripple_frequency_scale: " << p.ripple_frequency_scale;
    if (p.sensor_seed) out << ", sensor_seed: " << *p.sensor_seed;
    out << ", extra_hold: " << p.extra_hold << "}\n";
  }
  return out.str();
}

std::unique_ptr<ControlLoop> LoopConfig::make_loop() const {
  if (!robot || !reference || !controller) throw InvalidInputError("loop config: incomplete (robot, reference, controller)");
  return std::make_unique<ControlLoop>(*robot, *reference, *controller, options);
}

LoopConfig parse_loop_config(const std::string& text, const std::string& base_dir,
                             const std::vector<std::string>& preset_dirs, const std::string& source) {
  const Key root(load_yaml(text, source), "");
  if (!root.node().IsMap()) throw InvalidInputError(source + ": a loop config must be a YAML mapping");
  std::vector<std::string> known = kOptionKeys;
  known.insert(known.end(), {"robot", "controller", "reference"});
  root.map(known);
  LoopConfig config;
  RobotModel robot = read_robot(root.required("robot"), base_dir, preset_dirs);
  const Key plant = root["plant"];
  if (plant.has("flexible") && !plant["flexible"].boolean()) robot = robot.rigid();
  config.robot = std::make_unique<RobotModel>(std::move(robot));
  config.options = read_options(root, config.robot->dof());
  config.controller = read_controller(root.required("controller"), *config.robot);
  config.reference = read_reference(root.required("reference"), *config.robot);
  return config;
}

LoopConfig load_loop_config(const std::string& path, const std::vector<std::string>& preset_dirs) {
  std::ifstream in(path);
  if (!in) throw InvalidInputError(path + ": cannot open the loop config");
  std::stringstream text;
  text << in.rdbuf();
  const fs::path dir = fs::path(path).parent_path();
  return parse_loop_config(text.str(), dir.empty() ? "." : dir.string(), preset_dirs, path);
}

LoopOptions parse_loop_options(const std::string& text, int dof) {
  const Key root(load_yaml(text, "options"), "");
  if (root.node().IsNull()) return read_options(Key(YAML::Node(YAML::NodeType::Map), ""), dof);
  root.map(kOptionKeys);
  if (root["plant"].has("flexible")) root["plant"]["flexible"].fail("choose the robot's flexibility in the model");
  return read_options(root, dof);
}

std::unique_ptr<Controller> parse_controller(const std::string& text, const RobotModel& nominal) {
  return read_controller(Key(load_yaml(text, "controller"), "controller"), nominal);
}

std::unique_ptr<Trajectory> parse_reference(const std::string& text, const RobotModel& model) {
  return read_reference(Key(load_yaml(text, "reference"), "reference"), model);
}

}  // namespace psofnn
