#include "psofnn/io/loop_config.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "psofnn/io/fnn_file.hpp"
#include "psofnn/io/robot_file.hpp"
#include "option_table.hpp"

namespace psofnn::io {

namespace {

namespace fs = std::filesystem;
using namespace option_table;

// SensorFault::motor_side as the file spells it.
constexpr Named<bool> kEncoders[] = {{"link", false}, {"motor", true}};
RobotModel read_robot_entry(const Key& key, const std::string& base_dir, const std::vector<std::string>& preset_dirs) {
  if (key.is_map()) return read_robot(key, base_dir);
  const std::string name = key.text();
  if (name.find('\0') != std::string::npos) key.fail("the path contains a NUL byte");
  std::error_code error;
  fs::path path(name);
  if (path.is_relative()) path = fs::path(base_dir) / path;
  if (!fs::exists(path, error) && name.find('/') == std::string::npos) {
    for (const auto& dir : preset_dirs) {
      const fs::path candidate = fs::path(dir) / (name + ".yaml");
      if (fs::exists(candidate, error)) {
        path = candidate;
        break;
      }
    }
  }
  if (!fs::exists(path, error)) key.fail("no robot file or preset named '" + printable(name) + "'");
  return located(key.path(), [&] { return load_robot(path.string()); });
}

PlantOptions read_plant(const Key& key, int dof) {
  PlantOptions p;
  if (!key.defined()) return p;
  check_keys<PlantOptions>(key, {"flexible"});
  read_fields(key, dof, p);
  return p;
}

SensorOptions read_sensors_map(const Key& key) {
  SensorOptions s;
  if (!key.defined()) return s;
  check_keys<SensorOptions>(key, {"noise"});
  // `noise` sets both sigmas; link_noise and motor_noise override it.
  s.link_noise = s.motor_noise = key.number_or("noise", 0.0);
  read_fields(key, 0, s);
  return s;
}

int read_joint(const Key& key, bool allow_all) {
  if (allow_all && key.text() == "all") return -1;
  return key.small_integer();
}

TorqueDisturbance read_torque(const Key& key) {
  key.map({"type", "amplitude", "frequency_hz", "phase", "joint", "start", "stop", "side"});
  TorqueDisturbance d;
  d.kind = key.required("type").choice(kDisturbanceKindNames);
  d.amplitude = key.required("amplitude").number();
  if (d.kind == DisturbanceKind::Sine) d.frequency_hz = key.required("frequency_hz").number();
  d.phase = key.number_or("phase", d.phase);
  if (key.has("joint")) d.joint = read_joint(key["joint"], true);
  d.start = key.number_or("start", d.start);
  d.stop = key.number_or("stop", d.stop);
  if (key.has("side")) {
    d.side = key["side"].choice(kDisturbanceSideNames);
  }
  return d;
}

DisturbanceOptions read_disturbance_map(const Key& key) {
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
    item.map({"type", "encoder", "joint", "start", "stop", "offset", "rate"});
    SensorFault f;
    f.kind = item.required("type").choice(kSensorFaultKindNames);
    if (f.kind == SensorFaultKind::Jump) f.offset = item.required("offset").number();
    if (f.kind == SensorFaultKind::Drift) f.rate = item.required("rate").number();
    if (item.has("encoder")) f.motor_side = item["encoder"].choice(kEncoders);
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
  check_keys<SafetyOptions>(key, {"mode"});
  if (key.has("mode")) s.mode = key["mode"].choice(kSafeModeNames);
  read_fields(key, dof, s);
  return s;
}

const std::vector<std::string_view> kOptionKeys = {"period", "steps", "hold_start", "plant", "sensors",
                                              "disturbances", "faults", "safety"};

// The loop option keys of `root` (a config or an options map).
LoopOptions read_option_keys(const Key& root, int dof) {
  LoopOptions o;
  o.period = root.number_or("period", o.period);
  if (root.has("steps")) o.steps = root["steps"].small_integer();
  if (root.has("hold_start")) o.hold_start = root["hold_start"].number();
  o.plant = read_plant(root["plant"], dof);
  o.sensors = read_sensors_map(root["sensors"]);
  o.disturbances = read_disturbance_map(root["disturbances"]);
  o.faults = read_faults(root["faults"]);
  o.safety = read_safety(root["safety"], dof);
  o.validate(dof);
  return o;
}

}  // namespace

std::vector<FuzzyNeuralNetwork> read_networks(const Key& key, int dof) {
  if (key.defined() && key.node().IsSequence()) {
    // One saved network per joint; the spec checks their count and shapes.
    std::vector<FuzzyNeuralNetwork> networks;
    for (std::size_t k = 0; k < key.size(); ++k) networks.push_back(read_fnn(key.at(k)));
    return networks;
  }
  if (key.has("centres") || key.has("inputs")) return {read_fnn(key)};
  key.map({"rules", "seed", "error_range", "rate_range", "per_joint"});
  FnnNetworkOptions o;
  if (key.has("rules")) o.rules = key["rules"].small_integer();
  if (key.has("seed")) o.seed = key["seed"].seed();
  o.error_range = key.number_or("error_range", o.error_range);
  o.rate_range = key.number_or("rate_range", o.rate_range);
  if (key.has("per_joint")) o.per_joint = key["per_joint"].boolean();
  o.validate(key.path());
  return make_controller_networks(dof, o);
}

namespace {

// A spec read from its map: its fields, then (the FNN's) the network.
template <typename Spec>
Spec read_spec(const Key& key, const RobotModel& nominal, std::in_place_type_t<Spec>) {
  check_keys<Spec>(key, {"type"});
  Spec spec;
  read_fields(key, nominal.dof(), spec);
  spec.validate(nominal, key.path());
  return spec;
}

FnnControllerSpec read_spec(const Key& key, const RobotModel& nominal, std::in_place_type_t<FnnControllerSpec>) {
  const int n = nominal.dof();
  check_keys<FnnControllerOptions>(key, {"type"}, {"network"});
  FnnControllerOptions options;
  read_fields(key, n, options);
  options.validate(n, key.path());
  const Key network = key.has("network") ? key["network"] : Key(YAML::Node(YAML::NodeType::Map), key.path() + ".network");
  FnnControllerSpec spec{options, read_networks(network, n)};
  spec.validate(nominal, key.path());
  return spec;
}

template <typename Spec>
void write_spec(YAML::Node& node, const Spec& spec) {
  write_fields(node, spec);
}

void write_spec(YAML::Node& node, const FnnControllerSpec& spec) {
  write_fields(node, spec.options);
  if (spec.networks.size() == 1) {
    node["network"] = write_fnn(spec.networks[0]);
    return;
  }
  YAML::Node list(YAML::NodeType::Sequence);
  for (const FuzzyNeuralNetwork& net : spec.networks) list.push_back(write_fnn(net));
  node["network"] = list;
}

// The alternative of Spec whose kType is key's `type:`, read by read(std::in_place_type<Alternative>):
// the only place a controller's or a reference's name is compared.
template <typename Spec, typename Read, std::size_t I = 0>
Spec read_tagged(const Key& key, const std::string& type, const Read& read, const std::string& known = "") {
  using Alternatives = typename Spec::variant;
  if constexpr (I == std::variant_size_v<Alternatives>) {
    key["type"].fail("must be one of " + known + ", got '" + printable(type) + "'");
  } else {
    using Alternative = std::variant_alternative_t<I, Alternatives>;
    if (type == Alternative::kType) return read(std::in_place_type<Alternative>);
    return read_tagged<Spec, Read, I + 1>(key, type, read, known + (I == 0 ? "" : ", ") + Alternative::kType);
  }
}

}  // namespace

ControllerSpec read_controller_spec(const Key& key, const RobotModel& nominal) {
  return read_tagged<ControllerSpec>(key, key.required("type").text(), [&](auto alternative) -> ControllerSpec {
    return read_spec(key, nominal, alternative);
  });
}

std::unique_ptr<Controller> read_controller(const Key& key, const RobotModel& nominal) {
  return make_controller(read_controller_spec(key, nominal), nominal);
}

YAML::Node write_controller_spec(const ControllerSpec& spec) {
  YAML::Node node(YAML::NodeType::Map);
  std::visit(
      [&](const auto& s) {
        node["type"] = s.kType;
        write_spec(node, s);
      },
      spec);
  return node;
}

YAML::Node write_controller(const Controller& controller) { return write_controller_spec(controller.spec()); }

namespace {

Eigen::VectorXd read_end(const Key& key, const std::string& name, int dof) {
  const Eigen::VectorXd v = key.required(name).vector();
  if (v.size() != dof) key[name].fail("must have " + std::to_string(dof) + " entries, got " + std::to_string(v.size()));
  return v;
}

// The S-curve's limits, read and written under these keys; each defaults to the model's.
struct SCurveLimit {
  const char* key;
  Eigen::VectorXd SCurveSpec::*value;
  double JointLimits::*model;
};
const SCurveLimit kSCurveLimits[] = {{"qd_max", &SCurveSpec::qd_max, &JointLimits::qd_max},
                                     {"qdd_max", &SCurveSpec::qdd_max, &JointLimits::qdd_max},
                                     {"jerk_max", &SCurveSpec::jerk_max, &JointLimits::jerk_max}};

QuinticSpec read_reference_fields(const Key& key, const RobotModel& model, std::in_place_type_t<QuinticSpec>) {
  key.map({"type", "q0", "qf", "duration"});
  const int n = model.dof();
  return {read_end(key, "q0", n), read_end(key, "qf", n), key.required("duration").number()};
}

BSplineSpec read_reference_fields(const Key& key, const RobotModel& model, std::in_place_type_t<BSplineSpec>) {
  key.map({"type", "q0", "qf", "duration", "interior"});
  const int n = model.dof();
  BSplineSpec spec{read_end(key, "q0", n), read_end(key, "qf", n), key.required("duration").number(),
                   Eigen::MatrixXd(0, n)};
  if (key.has("interior")) {
    const Key rows = key["interior"];
    rows.sequence();
    spec.interior.resize(static_cast<Eigen::Index>(rows.size()), n);
    for (std::size_t i = 0; i < rows.size(); ++i) spec.interior.row(i) = rows.at(i).joints(n).transpose();
  }
  return spec;
}

SCurveSpec read_reference_fields(const Key& key, const RobotModel& model, std::in_place_type_t<SCurveSpec>) {
  key.map({"type", "q0", "qf", "duration", "qd_max", "qdd_max", "jerk_max"});
  const int n = model.dof();
  SCurveSpec spec;
  spec.q0 = read_end(key, "q0", n);
  spec.qf = read_end(key, "qf", n);
  for (const SCurveLimit& limit : kSCurveLimits) {
    spec.*limit.value = key.joints_or(limit.key, n, model.limit(limit.model));
  }
  if (key.has("duration")) spec.duration = key["duration"].number();
  return spec;
}

ShapedSpec read_reference_fields(const Key& key, const RobotModel& model, std::in_place_type_t<ShapedSpec>) {
  key.map({"type", "base", "frequency_hz", "damping_ratio", "shaper"});
  auto base = std::make_shared<const ReferenceSpec>(read_reference_spec(key.required("base"), model));
  const Shaper shaper = key.has("shaper") ? shaper_from_string(key["shaper"].text(), key["shaper"].path()) : Shaper::Zvd;
  return {std::move(base), key.required("frequency_hz").number(), key.number_or("damping_ratio", 0.0), shaper};
}

void write_reference_fields(YAML::Node& node, const QuinticSpec& spec, const RobotModel&) {
  node["q0"] = list_node(spec.q0);
  node["qf"] = list_node(spec.qf);
  node["duration"] = number_node(spec.duration);
}

void write_reference_fields(YAML::Node& node, const BSplineSpec& spec, const RobotModel&) {
  node["q0"] = list_node(spec.q0);
  node["qf"] = list_node(spec.qf);
  node["duration"] = number_node(spec.duration);
  YAML::Node rows(YAML::NodeType::Sequence);
  rows.SetStyle(spec.interior.rows() > 0 ? YAML::EmitterStyle::Block : YAML::EmitterStyle::Flow);
  for (Eigen::Index r = 0; r < spec.interior.rows(); ++r) rows.push_back(list_node(spec.interior.row(r).transpose()));
  node["interior"] = rows;
}

void write_reference_fields(YAML::Node& node, const SCurveSpec& spec, const RobotModel& model) {
  node["q0"] = list_node(spec.q0);
  node["qf"] = list_node(spec.qf);
  if (spec.duration) node["duration"] = number_node(*spec.duration);
  // The model's limits stay implicit, as the reader defaults to them.
  for (const SCurveLimit& limit : kSCurveLimits) {
    const Eigen::VectorXd& value = spec.*limit.value;
    if (value != Eigen::VectorXd(model.limit(limit.model))) node[limit.key] = list_node(value);
  }
}

void write_reference_fields(YAML::Node& node, const ShapedSpec& spec, const RobotModel& model) {
  node["frequency_hz"] = number_node(spec.frequency_hz);
  node["damping_ratio"] = number_node(spec.damping_ratio);
  // The ZVD is the default, so files without the key stay as they were.
  if (spec.shaper != Shaper::Zvd) node["shaper"] = to_string(spec.shaper);
  node["base"] = write_reference_spec(*spec.base, model);
}

}  // namespace

ReferenceSpec read_reference_spec(const Key& key, const RobotModel& model) {
  ReferenceSpec spec = read_tagged<ReferenceSpec>(key, key.required("type").text(), [&](auto alternative) -> ReferenceSpec {
    return read_reference_fields(key, model, alternative);
  });
  // Built once here so that an invalid part is named by its own key path (a shaped reference's base).
  located(key.path(), [&] { return make_reference(spec); });
  return spec;
}

std::unique_ptr<Trajectory> read_reference(const Key& key, const RobotModel& model) {
  return make_reference(read_reference_spec(key, model));
}

YAML::Node write_reference_spec(const ReferenceSpec& spec, const RobotModel& model) {
  YAML::Node node(YAML::NodeType::Map);
  std::visit(
      [&](const auto& s) {
        node["type"] = s.kType;
        write_reference_fields(node, s, model);
      },
      spec);
  return node;
}

YAML::Node write_reference(const Trajectory& reference, const RobotModel& model) {
  return write_reference_spec(reference.spec(), model);
}

std::unique_ptr<ControlLoop> LoopConfig::make_loop() const {
  if (!robot || !reference || !controller) throw InvalidInputError("loop config: incomplete (robot, reference, controller)");
  return std::make_unique<ControlLoop>(*robot, *reference, *controller, options);
}

LoopConfig read_loop_config(const Key& root, const std::string& base_dir, const std::vector<std::string>& preset_dirs) {
  std::vector<std::string_view> known = kOptionKeys;
  known.insert(known.end(), {"robot", "controller", "reference", "plan"});
  root.map(known);
  LoopConfig config;
  RobotModel robot = read_robot_entry(root.required("robot"), base_dir, preset_dirs);
  const Key plant = root["plant"];
  if (plant.has("flexible") && !plant["flexible"].boolean()) robot = robot.rigid();
  config.robot = std::make_unique<RobotModel>(std::move(robot));
  config.options = read_option_keys(root, config.robot->dof());
  config.controller = read_controller(root.required("controller"), *config.robot);
  config.reference = read_reference(root.required("reference"), *config.robot);
  return config;
}

LoopConfig parse_loop_config(std::string_view text, const std::string& base_dir,
                             const std::vector<std::string>& preset_dirs, std::string_view source) {
  const Key root(parse_yaml(text, source), "");
  if (!root.is_map()) throw InvalidInputError(printable(source) + ": a loop config must be a YAML mapping");
  return read_loop_config(root, base_dir, preset_dirs);
}

std::vector<std::string> preset_search_path(std::vector<std::string> first, const std::vector<std::string>& installed) {
  const char* env = std::getenv("PSOFNN_DATA_DIR");
  if (env != nullptr && *env != '\0') first.emplace_back(env);
  first.insert(first.end(), installed.begin(), installed.end());
  return first;
}

LoopConfig load_loop_config(const std::string& path, const std::vector<std::string>& preset_dirs) {
  const std::string text = read_file(path, "loop config");
  const fs::path dir = fs::path(path).parent_path();
  return parse_loop_config(text, dir.empty() ? "." : dir.string(), preset_dirs, path);
}

LoopOptions read_loop_options(const Key& root, int dof) {
  if (!root.defined()) return read_option_keys(Key(YAML::Node(YAML::NodeType::Map), root.path()), dof);
  root.map(kOptionKeys);
  if (root["plant"].has("flexible")) root["plant"]["flexible"].fail("choose the robot's flexibility in the model");
  return read_option_keys(root, dof);
}

DisturbanceOptions read_disturbances(const Key& key) { return read_disturbance_map(key); }

// ---- writers ------------------------------------------------------------------------------------

namespace {

YAML::Node flow_map() {
  YAML::Node node(YAML::NodeType::Map);
  node.SetStyle(YAML::EmitterStyle::Flow);
  return node;
}

YAML::Node empty_list() {
  YAML::Node node(YAML::NodeType::Sequence);
  node.SetStyle(YAML::EmitterStyle::Flow);
  return node;
}

}  // namespace

YAML::Node write_disturbances(const DisturbanceOptions& disturbances) {
  YAML::Node node(YAML::NodeType::Map);
  node["seed"] = disturbances.seed;
  YAML::Node torques = empty_list();
  for (const TorqueDisturbance& d : disturbances.torques) {
    YAML::Node t = flow_map();
    t["type"] = name_of(kDisturbanceKindNames, d.kind);
    t["amplitude"] = number_node(d.amplitude);
    t["frequency_hz"] = number_node(d.frequency_hz);
    t["phase"] = number_node(d.phase);
    t["joint"] = d.joint < 0 ? YAML::Node("all") : YAML::Node(d.joint);
    t["start"] = number_node(d.start);
    t["stop"] = number_node(d.stop);
    t["side"] = name_of(kDisturbanceSideNames, d.side);
    torques.push_back(t);
  }
  if (!disturbances.torques.empty()) torques.SetStyle(YAML::EmitterStyle::Block);
  node["torques"] = torques;
  YAML::Node changes = empty_list();
  for (const PayloadChange& p : disturbances.payload_changes) {
    YAML::Node c = flow_map();
    c["time"] = number_node(p.time);
    c["mass"] = number_node(p.mass);
    changes.push_back(c);
  }
  if (!disturbances.payload_changes.empty()) changes.SetStyle(YAML::EmitterStyle::Block);
  node["payload_changes"] = changes;
  return node;
}

void write_loop_options(YAML::Node& root, const LoopOptions& o, bool flexible) {
  YAML::Node plant(YAML::NodeType::Map);
  plant["flexible"] = flexible;
  write_fields(plant, o.plant);
  root["plant"] = plant;
  YAML::Node sensors(YAML::NodeType::Map);
  write_fields(sensors, o.sensors);
  root["sensors"] = sensors;
  root["disturbances"] = write_disturbances(o.disturbances);
  YAML::Node faults = empty_list();
  for (const SensorFault& f : o.faults) {
    YAML::Node item = flow_map();
    item["type"] = name_of(kSensorFaultKindNames, f.kind);
    item["encoder"] = name_of(kEncoders, f.motor_side);
    item["joint"] = f.joint;
    item["start"] = number_node(f.start);
    item["stop"] = number_node(f.stop);
    if (f.kind == SensorFaultKind::Jump) item["offset"] = number_node(f.offset);
    if (f.kind == SensorFaultKind::Drift) item["rate"] = number_node(f.rate);
    faults.push_back(item);
  }
  if (!o.faults.empty()) faults.SetStyle(YAML::EmitterStyle::Block);
  root["faults"] = faults;
  YAML::Node safety(YAML::NodeType::Map);
  safety["mode"] = name_of(kSafeModeNames, o.safety.mode);
  write_fields(safety, o.safety);
  root["safety"] = safety;
  root["period"] = number_node(o.period);
  root["steps"] = o.steps;
  if (o.hold_start) root["hold_start"] = number_node(*o.hold_start);
}

}  // namespace psofnn::io
