#include "psofnn/io/cases_file.hpp"

namespace psofnn::io {

namespace {

TorquePulse read_bump(const Key& key) {
  key.map({"time", "duration", "joint", "amplitude"});
  TorquePulse b;
  b.time = key.required("time").number();
  b.duration = key.number_or("duration", b.duration);
  b.joint = key.required("joint").small_integer();
  b.amplitude = key.required("amplitude").number();
  return b;
}

PayloadChange read_payload_change(const Key& key) {
  key.map({"time", "mass"});
  return {key.required("time").number(), key.required("mass").number()};
}

Move read_move(const Key& key, int dof) {
  key.map({"q_start", "q_goal", "duration"});
  return {key.required("q_start").joints(dof), key.required("q_goal").joints(dof), key.required("duration").number()};
}

ScenarioPerturbation read_perturbation(const Key& key, int dof) {
  key.map({"name", "payload", "stiffness_scale", "damping_scale", "viscous_friction", "coulomb_friction",
           "ripple_scale", "ripple_phase", "ripple_frequency_scale", "sensor_seed", "extra_hold", "bump",
           "payload_change", "encoder_counts", "delay_cycles", "noise_scale", "move"});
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
  if (key.has("bump")) p.bump = read_bump(key["bump"]);
  if (key.has("payload_change")) p.payload_change = read_payload_change(key["payload_change"]);
  if (key.has("encoder_counts")) p.encoder_counts = key["encoder_counts"].integer();
  if (key.has("delay_cycles")) p.delay_cycles = key["delay_cycles"].small_integer();
  p.noise_scale = key.number_or("noise_scale", p.noise_scale);
  if (key.has("move")) p.move = read_move(key["move"], dof);
  p.validate(dof, key.path());
  return p;
}

}  // namespace

std::vector<ScenarioPerturbation> read_perturbations(const Key& key, int dof) {
  key.sequence();
  std::vector<ScenarioPerturbation> cases;
  for (std::size_t i = 0; i < key.size(); ++i) cases.push_back(read_perturbation(key.at(i), dof));
  if (cases.empty()) key.fail("must list at least one case");
  return cases;
}

std::vector<ScenarioPerturbation> parse_perturbations(std::string_view text, int dof, std::string_view source) {
  return read_perturbations(Key(parse_yaml(text, source), std::string(source)), dof);
}

std::vector<ScenarioPerturbation> load_perturbations(const std::string& path, int dof) {
  return parse_perturbations(read_file(path, "cases file"), dof, path);
}

YAML::Node write_perturbations(const std::vector<ScenarioPerturbation>& cases) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (const ScenarioPerturbation& p : cases) {
    YAML::Node item(YAML::NodeType::Map);
    item.SetStyle(YAML::EmitterStyle::Flow);
    item["name"] = p.name;
    if (p.payload) item["payload"] = number_node(*p.payload);
    const std::pair<const char*, const VectorJ*> vectors[] = {{"stiffness_scale", &p.stiffness_scale},
                                                              {"damping_scale", &p.damping_scale},
                                                              {"viscous_friction", &p.viscous_friction},
                                                              {"coulomb_friction", &p.coulomb_friction}};
    for (const auto& [key, v] : vectors) {
      if (v->size()) item[key] = list_node(*v);
    }
    item["ripple_scale"] = number_node(p.ripple_scale);
    item["ripple_phase"] = number_node(p.ripple_phase);
    item["ripple_frequency_scale"] = number_node(p.ripple_frequency_scale);
    if (p.sensor_seed) item["sensor_seed"] = *p.sensor_seed;
    item["extra_hold"] = number_node(p.extra_hold);
    // The hold's events and the encoder fields only when set: files without them stay as they were.
    if (p.bump) {
      YAML::Node b(YAML::NodeType::Map);
      b["time"] = number_node(p.bump->time);
      b["duration"] = number_node(p.bump->duration);
      b["joint"] = p.bump->joint;
      b["amplitude"] = number_node(p.bump->amplitude);
      item["bump"] = b;
    }
    if (p.payload_change) {
      YAML::Node c(YAML::NodeType::Map);
      c["time"] = number_node(p.payload_change->time);
      c["mass"] = number_node(p.payload_change->mass);
      item["payload_change"] = c;
    }
    if (p.encoder_counts) item["encoder_counts"] = *p.encoder_counts;
    if (p.delay_cycles) item["delay_cycles"] = *p.delay_cycles;
    if (p.noise_scale != 1.0) item["noise_scale"] = number_node(p.noise_scale);
    if (p.move) {
      YAML::Node m(YAML::NodeType::Map);
      m["q_start"] = list_node(p.move->q_start);
      m["q_goal"] = list_node(p.move->q_goal);
      m["duration"] = number_node(p.move->duration);
      item["move"] = m;
    }
    list.push_back(item);
  }
  return list;
}

std::string perturbations_to_yaml(const std::vector<ScenarioPerturbation>& cases) {
  return emit_yaml(write_perturbations(cases));
}

}  // namespace psofnn::io
