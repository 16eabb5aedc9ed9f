#include "psofnn/planning/scenarios.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <random>
#include <sstream>

namespace psofnn {

namespace {

// Sensor seeds of drawn scenarios: far from the small seeds a user or the held-out set picks.
constexpr std::uint64_t kDrawnSeedBase = 1'000'000;

// Longest extra hold, and latest event in the hold [s].
constexpr double kMaxHoldTime = 1e4;
// Largest bump [N m].
constexpr double kMaxBumpTorque = 1e6;

void require_hold_time(double value, const std::string& key) {
  require(std::isfinite(value) && value >= 0.0 && value <= kMaxHoldTime, key, "must be in [0, 1e4] s", value);
}

// An event `time` after the move's end must happen in the run, or it would silently not act.
void require_in_run(double time, const LoopOptions& o, const std::string& key) {
  require(o.hold_start.has_value(), key, "needs the loop's hold_start (the move's end) set", time);
  const double hold = (o.steps - 1) * o.period - *o.hold_start;  // from the move's end to the last cycle
  require(time <= hold, key, "must fall within the run, which ends " + format_value(hold) + " s after the move", time);
}

// Another move in the loop: the hold keeps its cycles, the ripple (the sines that stopped at the old
// move's end) stops at the new one's.
void move_to(const Move& move, const RobotModel& model, LoopOptions& o, const std::string& key) {
  move.validate(model, key);
  require(o.hold_start.has_value(), key, "needs the loop's hold_start (the move's end) set", move.duration);
  require(move.duration / o.period <= 1e7, key + ".duration", "must be at most 1e7 control periods", move.duration);
  const double end = *o.hold_start;
  const int hold_cycles = o.steps - static_cast<int>(std::llround(end / o.period));
  o.steps = static_cast<int>(std::llround(move.duration / o.period)) + hold_cycles;
  for (TorqueDisturbance& d : o.disturbances.torques) {
    if (d.kind == DisturbanceKind::Sine && d.stop == end) d.stop = move.duration;
  }
  o.hold_start = move.duration;
}

// Streams of the drawn moves, apart from the family's other draws.
constexpr std::uint64_t kTuningMoveStream = 1;
constexpr std::uint64_t kHeldOutMoveStream = 2;

std::mt19937_64 move_stream(std::uint64_t seed, std::uint64_t stream) {
  std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                         static_cast<std::uint32_t>(stream)};
  return std::mt19937_64(sequence);
}

}  // namespace

void Interval::validate(const std::string& where, double lowest) const {
  require(std::isfinite(min) && min >= lowest, where + ".min", "must be finite and >= " + format_value(lowest), min);
  require(std::isfinite(max) && max >= min, where + ".max", "must be finite and >= min = " + format_value(min), max);
}

void ScenarioPerturbation::validate(int dof, const std::string& where) const {
  if (payload) require_nonnegative(*payload, where + ".payload");
  require_positive_joints(stiffness_scale, dof, where + ".stiffness_scale", true);
  require_positive_joints(damping_scale, dof, where + ".damping_scale", true);
  require_nonnegative_joints(viscous_friction, dof, where + ".viscous_friction", true);
  require_nonnegative_joints(coulomb_friction, dof, where + ".coulomb_friction", true);
  require_nonnegative(ripple_scale, where + ".ripple_scale");
  require(std::isfinite(ripple_phase), where + ".ripple_phase", "must be finite", ripple_phase);
  require(std::isfinite(ripple_frequency_scale) && ripple_frequency_scale > 0.0, where + ".ripple_frequency_scale",
          "must be finite and > 0", ripple_frequency_scale);
  require_hold_time(extra_hold, where + ".extra_hold");
  if (bump) {
    const std::string w = where + ".bump";
    require_hold_time(bump->time, w + ".time");
    require(std::isfinite(bump->duration) && bump->duration > 0.0 && bump->duration <= kMaxHoldTime, w + ".duration",
            "must be in (0, 1e4] s", bump->duration);
    require(bump->joint >= 0 && bump->joint < dof, w + ".joint", "must be in [0, " + std::to_string(dof) + ")",
            bump->joint);
    require(std::isfinite(bump->amplitude) && std::abs(bump->amplitude) <= kMaxBumpTorque, w + ".amplitude",
            "must be finite with |amplitude| <= 1e6 N m", bump->amplitude);
  }
  if (payload_change) {
    require_hold_time(payload_change->time, where + ".payload_change.time");
    require_nonnegative(payload_change->mass, where + ".payload_change.mass");
  }
  if (encoder_counts) {
    require(*encoder_counts >= kMinEncoderCounts && *encoder_counts <= kMaxEncoderCounts, where + ".encoder_counts",
            "must be in [16, 2^31] counts per revolution", static_cast<double>(*encoder_counts));
  }
  if (delay_cycles) {  // the sensors' own bound, under this perturbation's key
    SensorOptions delayed;
    delayed.delay_cycles = *delay_cycles;
    delayed.validate(where);
  }
  require(std::isfinite(noise_scale) && noise_scale >= 0.0 && noise_scale <= kMaxNoiseScale, where + ".noise_scale",
          "must be in [0, 1e4]", noise_scale);
  if (move) move->validate(dof, where + ".move");
}

std::string ScenarioPerturbation::describe() const {
  std::ostringstream out;
  out << (name.empty() ? "unnamed" : name) << ":";
  const std::size_t bare = out.str().size();
  if (payload) out << " payload=" << format_value(*payload) << " kg";
  if (stiffness_scale.size()) out << " stiffness x" << format_joints(stiffness_scale);
  if (damping_scale.size()) out << " damping x" << format_joints(damping_scale);
  if (viscous_friction.size()) out << " viscous=" << format_joints(viscous_friction) << " N m s/rad";
  if (coulomb_friction.size()) out << " coulomb=" << format_joints(coulomb_friction) << " N m";
  if (ripple_scale != 1.0) out << " ripple x" << format_value(ripple_scale);
  if (ripple_phase != 0.0) out << " ripple phase +" << format_value(ripple_phase) << " rad";
  if (ripple_frequency_scale != 1.0) out << " ripple frequency x" << format_value(ripple_frequency_scale);
  if (sensor_seed) out << " sensor seed " << *sensor_seed;
  if (extra_hold != 0.0) out << " hold +" << format_value(extra_hold) << " s";
  if (bump) {
    out << " bump " << format_value(bump->amplitude) << " N m on joint " << bump->joint << " at +"
        << format_value(bump->time) << " s for " << format_value(bump->duration) << " s";
  }
  if (payload_change) {
    out << " payload -> " << format_value(payload_change->mass) << " kg at +" << format_value(payload_change->time)
        << " s";
  }
  if (encoder_counts) out << " encoders " << *encoder_counts << " counts/rev";
  if (delay_cycles) out << " delay " << *delay_cycles << " cycles";
  if (noise_scale != 1.0) out << " noise x" << format_value(noise_scale);
  if (move) out << " move " << move->describe();
  if (out.str().size() == bare) out << " unchanged";
  return out.str();
}

PerturbedScenario perturb(const RobotModel& model, const LoopOptions& options, const ScenarioPerturbation& p) {
  const int n = model.dof();
  const std::string where = p.name.empty() ? "perturbation" : "perturbation '" + p.name + "'";
  p.validate(n, where);
  std::vector<JointFlexibility> flexibility;
  for (int j = 0; j < n; ++j) {
    JointFlexibility f = model.links()[j].flexibility;
    if (f.is_flexible()) {
      if (p.stiffness_scale.size()) f.stiffness *= p.stiffness_scale[j];
      if (p.damping_scale.size()) f.damping *= p.damping_scale[j];
    }
    flexibility.push_back(f);
  }
  PerturbedScenario s{model.with_flexibility(flexibility), options};
  LoopOptions& o = s.options;
  if (p.payload) o.plant.payload = *p.payload;
  if (p.viscous_friction.size()) o.plant.viscous_friction = p.viscous_friction;
  if (p.coulomb_friction.size()) o.plant.coulomb_friction = p.coulomb_friction;
  for (TorqueDisturbance& d : o.disturbances.torques) {
    if (d.kind != DisturbanceKind::Sine) continue;
    d.amplitude *= p.ripple_scale;
    d.phase += p.ripple_phase;
    d.frequency_hz *= p.ripple_frequency_scale;
  }
  if (p.move) move_to(*p.move, model, o, where + ".move");
  if (p.sensor_seed) {
    o.sensors.seed = *p.sensor_seed;
    o.disturbances.seed = *p.sensor_seed + 1;
  }
  o.steps += static_cast<int>(std::llround(p.extra_hold / o.period));
  if (p.bump) {
    require_in_run(p.bump->time, o, where + ".bump.time");
    TorqueDisturbance d;
    d.kind = DisturbanceKind::Step;
    d.side = DisturbanceSide::Link;
    d.amplitude = p.bump->amplitude;
    d.joint = p.bump->joint;
    d.start = *o.hold_start + p.bump->time;
    d.stop = d.start + p.bump->duration;
    o.disturbances.torques.push_back(d);
  }
  if (p.payload_change) {
    require_in_run(p.payload_change->time, o, where + ".payload_change.time");
    o.disturbances.payload_changes.push_back({*o.hold_start + p.payload_change->time, p.payload_change->mass});
  }
  if (p.encoder_counts) o.sensors.quantization = 2.0 * M_PI / static_cast<double>(*p.encoder_counts);
  if (p.delay_cycles) o.sensors.delay_cycles = *p.delay_cycles;
  o.sensors.link_noise *= p.noise_scale;
  o.sensors.motor_noise *= p.noise_scale;
  o.validate(n);
  return s;
}

void ScenarioFamily::validate(int) const {
  const std::string w = "family.";
  require(count >= 1 && count <= kMaxTuningScenarios, w + "count",
          "must be in [1, " + std::to_string(kMaxTuningScenarios) + "]", count);
  require(std::isfinite(worst_weight) && worst_weight >= 0.0, w + "worst_weight", "must be finite and >= 0",
          worst_weight);
  payload.validate(w + "payload", 0.0);
  stiffness_scale.validate(w + "stiffness_scale", 1e-3);
  damping_scale.validate(w + "damping_scale", 1e-3);
  viscous_friction.validate(w + "viscous_friction", 0.0);
  ripple_scale.validate(w + "ripple_scale", 0.0);
  ripple_phase.validate(w + "ripple_phase", -1e3);
  ripple_frequency_scale.validate(w + "ripple_frequency_scale", 1e-3);
  require_hold_time(extra_hold, w + "extra_hold");
  require(moves >= 0 && moves <= count - 1, w + "moves", "must be in [0, count - 1 = " + std::to_string(count - 1) + "]",
          moves);
  require(std::isfinite(move_spread) && move_spread >= 0.0, w + "move_spread", "must be finite and >= 0 rad",
          move_spread);
}

std::vector<ScenarioPerturbation> ScenarioFamily::draw(const RobotModel& model, const Move& planned) const {
  const int dof = model.dof();
  validate(dof);
  planned.validate(model, "planned move");
  std::mt19937_64 move_rng = move_stream(seed, kTuningMoveStream);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto in = [&](const Interval& i) { return i.min + (i.max - i.min) * unit(rng); };
  const auto per_joint = [&](const Interval& i) {
    VectorJ v(dof);
    for (int j = 0; j < dof; ++j) v[j] = in(i);
    return v;
  };
  std::vector<ScenarioPerturbation> set(1);
  set[0].name = "nominal";
  for (int k = 1; k < count; ++k) {
    ScenarioPerturbation p;
    p.name = "tuning_" + std::to_string(k);
    p.payload = in(payload);
    p.stiffness_scale = per_joint(stiffness_scale);
    p.damping_scale = per_joint(damping_scale);
    p.viscous_friction = per_joint(viscous_friction);
    p.ripple_scale = in(ripple_scale);
    p.ripple_phase = in(ripple_phase);
    p.ripple_frequency_scale = in(ripple_frequency_scale);
    p.sensor_seed = kDrawnSeedBase + rng() % 1'000'000'000;
    p.extra_hold = extra_hold;
    if (k <= moves) p.move = draw_move(model, planned, move_spread, move_rng);
    set.push_back(std::move(p));
  }
  return set;
}

std::vector<ScenarioPerturbation> held_out_cases(int dof) {
  const auto all = [dof](double v) { return VectorJ(VectorJ::Constant(dof, v)); };
  std::vector<ScenarioPerturbation> cases;
  const auto add = [&cases](std::string name, auto&& set) {
    ScenarioPerturbation p;
    p.name = std::move(name);
    set(p);
    cases.push_back(std::move(p));
  };
  add("payload_0", [](ScenarioPerturbation& p) { p.payload = 0.0; });
  add("payload_0.3", [](ScenarioPerturbation& p) { p.payload = 0.3; });
  add("stiffness_x0.75", [&](ScenarioPerturbation& p) { p.stiffness_scale = all(0.75); });
  add("stiffness_x1.25", [&](ScenarioPerturbation& p) { p.stiffness_scale = all(1.25); });
  add("damping_x0.5", [&](ScenarioPerturbation& p) { p.damping_scale = all(0.5); });
  add("damping_x2", [&](ScenarioPerturbation& p) { p.damping_scale = all(2.0); });
  add("ripple_phase_+pi/2", [](ScenarioPerturbation& p) { p.ripple_phase = M_PI / 2; });
  add("ripple_phase_+pi", [](ScenarioPerturbation& p) { p.ripple_phase = M_PI; });
  add("ripple_frequency_x0.75", [](ScenarioPerturbation& p) { p.ripple_frequency_scale = 0.75; });
  add("ripple_frequency_x1.3", [](ScenarioPerturbation& p) { p.ripple_frequency_scale = 1.3; });
  add("ripple_amplitude_x2", [](ScenarioPerturbation& p) { p.ripple_scale = 2.0; });
  add("coulomb_0.01", [&](ScenarioPerturbation& p) { p.coulomb_friction = all(0.01); });
  add("sensor_seed_101", [](ScenarioPerturbation& p) { p.sensor_seed = 101; });
  add("hold_60s", [](ScenarioPerturbation& p) { p.extra_hold = 60.0; });
  add("heavy_soft_phase_pi", [&](ScenarioPerturbation& p) {
    p.payload = 0.3;
    p.stiffness_scale = all(0.75);
    p.ripple_phase = M_PI;
  });
  add("light_stiff_fast_ripple", [&](ScenarioPerturbation& p) {
    p.payload = 0.0;
    p.stiffness_scale = all(1.25);
    p.damping_scale = all(0.5);
    p.ripple_frequency_scale = 1.3;
  });
  // The hold's disturbances. A bump and a swap come 0.5 s into a hold 1 s longer, so they fall in
  // the run and leave time to settle after a plan's hold of any length.
  const int bumped = std::min(2, dof - 1);
  add("bump_j" + std::to_string(bumped) + "_hold", [&](ScenarioPerturbation& p) {
    p.bump = TorquePulse{0.5, 0.05, bumped, 0.5};
    p.extra_hold = 1.0;
  });
  add("instrument_swap", [](ScenarioPerturbation& p) {
    p.payload_change = PayloadChange{0.5, 0.3};
    p.extra_hold = 1.0;
  });
  add("quantized_4096", [](ScenarioPerturbation& p) { p.encoder_counts = 4096; });
  add("delay_2", [](ScenarioPerturbation& p) { p.delay_cycles = 2; });
  add("noise_x20", [](ScenarioPerturbation& p) { p.noise_scale = 20.0; });
  return cases;
}

std::vector<ScenarioPerturbation> held_out_moves(const RobotModel& model, const Move& planned, int count,
                                                 std::uint64_t seed, double spread) {
  require(count >= 1 && count <= kMaxTuningScenarios, "held_out_moves: count",
          "must be in [1, " + std::to_string(kMaxTuningScenarios) + "]", count);
  std::mt19937_64 rng = move_stream(seed, kHeldOutMoveStream);
  std::vector<ScenarioPerturbation> cases(count);
  for (int k = 0; k < count; ++k) {
    cases[k].name = "move_" + std::to_string(k + 1);
    cases[k].move = draw_move(model, planned, spread, rng);
  }
  return cases;
}

}  // namespace psofnn

namespace psofnn {

namespace {

void summarize(RobustnessReport& r) {
  const auto fields = [](RobustnessSummary& s) {
    return std::array<double*, 6>{&s.tool_rms_mm,     &s.tool_peak_mm,    &s.jitter_peak_mm,
                                  &s.jitter_rms_mm,   &s.static_error_mm, &s.max_rms_error};
  };
  const auto mean = fields(r.mean), worst = fields(r.worst);
  for (const CaseResult& c : r.cases) {
    const Metrics& m = c.metrics;
    const double values[] = {m.tool_rms_mm,    m.tool_peak_mm,    m.jitter_peak_mm,
                             m.jitter_rms_mm,  m.static_error_mm, m.rms_error.maxCoeff()};
    for (std::size_t i = 0; i < mean.size(); ++i) {
      *mean[i] += values[i] / static_cast<double>(r.cases.size());
      *worst[i] = std::max(*worst[i], values[i]);
    }
    r.faults += c.faulted ? 1 : 0;
  }
}

}  // namespace

namespace {
// How the run ended: the joints' largest speed over its last kEndWindow, their largest range over
// its last kEndRangeWindow and their largest excursion beyond a position limit, so that a report
// shows a joint left spinning, swinging or outside its range.
int end_cycles(const LoopLog& log, double window) {
  return std::min(log.size, std::max(1, static_cast<int>(std::lround(window / log.period))));
}

void end_state(const LoopLog& log, const std::vector<JointLimits>& limits, CaseResult& r) {
  const int window = end_cycles(log, kEndWindow), range_window = end_cycles(log, kEndRangeWindow);
  for (int j = 0; j < log.dof; ++j) {
    r.end_speed = std::max(r.end_speed, log.qd.col(j).segment(log.size - window, window).cwiseAbs().maxCoeff());
    const auto end = log.q.col(j).segment(log.size - range_window, range_window);
    r.end_range = std::max(r.end_range, end.maxCoeff() - end.minCoeff());
    const auto q = log.q.col(j).head(log.size);
    r.limit_excess = std::max({r.limit_excess, q.maxCoeff() - limits[j].q_max, limits[j].q_min - q.minCoeff()});
  }
}
}  // namespace

namespace {
int cycles(double time, const LoopOptions& o) { return static_cast<int>(std::lround(time / o.period)); }

// The cycles a faulted run is given after its fault before its end state is judged: its brake's
// delay (when it has one) and kFaultSettle, so that a fault late in a run does not end it before
// the safe state has had time to stop the arm.
int settle_cycles(const LoopOptions& o) {
  return cycles((std::isfinite(o.safety.brake_delay) ? o.safety.brake_delay : 0.0) + kFaultSettle, o);
}

// The options with a log that has room for the run-on and a fault's settling at its end, as far as
// the log's limits allow (a run at the limits is judged where its log ends).
LoopOptions run_on_room(const LoopOptions& o, int dof) {
  LoopOptions room = o;
  room.steps = std::min(o.steps + cycles(kRunOn, o) + settle_cycles(o), kMaxLoopSteps);
  if (LoopLog::bytes(dof, room.steps) > kMaxLogBytes) room.steps = o.steps;
  return room;
}
}  // namespace

RobustnessReport evaluate_robustness(const RobotModel& model, const Trajectory& reference, const Controller& controller,
                                     const LoopOptions& options, const std::vector<ScenarioPerturbation>& cases,
                                     double settle_band_mm, double vibration_cutoff_hz,
                                     const std::function<bool()>& keep_going, const MoveReference& reference_for) {
  if (cases.empty()) throw InvalidInputError("robustness: cases: must list at least one case");
  require(std::isfinite(settle_band_mm) && settle_band_mm > 0.0, "robustness: settle_band_mm", "must be finite and > 0",
          settle_band_mm);
  // The hold's events count from the move's end: the loop's hold start, resolved as the loop does.
  LoopOptions resolved = options;
  if (!resolved.hold_start) resolved.hold_start = reference.duration();
  std::vector<PerturbedScenario> worlds;
  std::vector<std::unique_ptr<Trajectory>> moved(cases.size());  // the references of the cases' own moves
  for (std::size_t i = 0; i < cases.size(); ++i) {
    worlds.push_back(perturb(model, resolved, cases[i]));
    if (!cases[i].move) continue;
    if (!reference_for) {
      throw InvalidInputError("robustness: case '" + cases[i].name +
                              "': a move needs the method's reference rule (run it through Plan::robustness)");
    }
    moved[i] = reference_for(*cases[i].move);
  }
  RobustnessReport report;
  report.cases.resize(cases.size());
  std::vector<std::string> errors(cases.size());
  const int count = static_cast<int>(cases.size());
  std::atomic<bool> stopped{false};
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < count; ++i) {
    try {
      const LoopOptions& o = worlds[i].options;
      ControlLoop loop(worlds[i].model, moved[i] ? *moved[i] : reference, controller, run_on_room(o, worlds[i].model.dof()));
      // The calling thread (OpenMP's thread 0) asks keep_going after each cycle; the others see its answer.
      const bool asks = keep_going && omp_get_thread_num() == 0;
      const std::function<bool()> going = [&] {
        if (asks && !stopped && !keep_going()) stopped = true;
        return !stopped.load();
      };
      loop.run(o.steps, going);
      if (stopped) continue;
      CaseResult& r = report.cases[i];
      r.perturbation = cases[i];
      r.metrics = loop.evaluate(settle_band_mm, vibration_cutoff_hz);  // of the run as configured
      r.faulted = loop.log().fault_cycle >= 0;
      r.first_fault = loop.log().first_fault;
      r.fault_time = r.faulted ? loop.log().fault_cycle * o.period : -1.0;
      loop.run(cycles(kRunOn, o), going);
      const int fault_cycle = loop.log().fault_cycle;
      if (fault_cycle >= 0) loop.run(std::max(0, fault_cycle + settle_cycles(o) - loop.log().size), going);
      if (stopped) continue;
      if (!r.faulted) r.run_on_fault = loop.log().first_fault;
      end_state(loop.log(), worlds[i].model.limits(), r);
    } catch (const std::exception& e) {  // exceptions must not leave an OpenMP region
      errors[i] = e.what();
    }
  }
  if (stopped) throw InterruptedError("robustness: stopped");
  for (std::size_t i = 0; i < errors.size(); ++i) {
    if (!errors[i].empty()) throw FailureError("robustness: case '" + cases[i].name + "': " + errors[i]);
  }
  summarize(report);
  return report;
}

}  // namespace psofnn
