#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <sstream>

#include "expose.hpp"
#include "interrupt.hpp"
#include "results_binding.hpp"
#include "numpy.hpp"
#include "options_binding.hpp"
#include "psofnn/io/cases_file.hpp"
#include "psofnn/io/loop_config.hpp"
#include "psofnn/io/plan_file.hpp"
#include "psofnn/planning/planner.hpp"
#include "python_hardware.hpp"
#include "python_node.hpp"
#include "robot_binding.hpp"
#include "search_record.hpp"

namespace py = pybind11;

namespace psofnn::python {

namespace {

// The plan's loop around a Python robot object (ControlLoop's hardware=), its log a copy.
LoopLog simulate_on(const Plan& p, const py::object& disturbances, const py::object& hardware, double timeout) {
  if (!disturbances.is_none()) {
    throw InvalidInputError("simulate: disturbances: a plan run on hardware has the robot's own, not the plan's");
  }
  ControlLoop loop(*p.robot, *p.trajectory, *p.controller, p.loop_options,
                   hardware_from(hardware, *p.robot, timeout));
  run_interruptible(loop, p.loop_options.steps);
  raise_hardware_error(loop);
  return loop.log();
}

std::string repr_of(const CostWeights& w) {
  std::ostringstream out;
  out << "CostWeights(tracking=" << format_value(w.tracking) << ", end_displacement=" << format_value(w.end_displacement)
      << ", jitter_peak=" << format_value(w.jitter_peak) << ", jitter_rms=" << format_value(w.jitter_rms)
      << ", static_error=" << format_value(w.static_error) << ", torque_smoothness=" << format_value(w.torque_smoothness)
      << ", limit_penalty=" << format_value(w.limit_penalty)
      << ", saturation_penalty=" << format_value(w.saturation_penalty)
      << ", fault_penalty=" << format_value(w.fault_penalty) << ")";
  return out.str();
}

std::string repr_of(const ScenarioFamily& f) {
  std::ostringstream out;
  const auto interval = [&out](const char* name, const Interval& i) {
    out << ", " << name << "=(" << format_value(i.min) << ", " << format_value(i.max) << ")";
  };
  out << "ScenarioFamily(count=" << f.count << ", seed=" << f.seed << ", worst_weight=" << format_value(f.worst_weight);
  interval("payload", f.payload);
  interval("stiffness_scale", f.stiffness_scale);
  interval("damping_scale", f.damping_scale);
  interval("viscous_friction", f.viscous_friction);
  interval("ripple_scale", f.ripple_scale);
  interval("ripple_phase", f.ripple_phase);
  interval("ripple_frequency_scale", f.ripple_frequency_scale);
  out << ", extra_hold=" << format_value(f.extra_hold) << ", moves=" << f.moves
      << ", move_spread=" << format_value(f.move_spread) << ")";
  return out.str();
}

void expose_family(py::module_& m) {
  py::class_<ScenarioFamily> c(m, "ScenarioFamily", R"doc(
The randomized scenario set a plan is tuned on: count scenarios, the nominal first, the others drawn
once per plan from seed. Ranges are (min, max) tuples drawn uniformly; stiffness, damping and friction
per joint. Each quality term of the PSO cost is (mean + worst_weight * worst) / (1 + worst_weight)
over the set, each penalty (limits, saturation, faults) its worst scenario.
)doc");
  c.def(keyword_init<ScenarioFamily>())
      .def_readwrite("count", &ScenarioFamily::count, "scenarios K, the nominal one included")
      .def_readwrite("seed", &ScenarioFamily::seed, "stream of the draws")
      .def_readwrite("worst_weight", &ScenarioFamily::worst_weight, "weight of the worst scenario in the aggregate")
      .def_readwrite("extra_hold", &ScenarioFamily::extra_hold, "longer hold of every drawn scenario [s]")
      .def_readwrite("moves", &ScenarioFamily::moves,
                     "drawn scenarios tuning_1 .. tuning_<moves> also make another move (0 .. count - 1)")
      .def_readwrite("move_spread", &ScenarioFamily::move_spread,
                     "how far a drawn move reaches beyond the planned move's span [rad]");
  const std::pair<const char*, Interval ScenarioFamily::*> ranges[] = {
      {"payload", &ScenarioFamily::payload},
      {"stiffness_scale", &ScenarioFamily::stiffness_scale},
      {"damping_scale", &ScenarioFamily::damping_scale},
      {"viscous_friction", &ScenarioFamily::viscous_friction},
      {"ripple_scale", &ScenarioFamily::ripple_scale},
      {"ripple_phase", &ScenarioFamily::ripple_phase},
      {"ripple_frequency_scale", &ScenarioFamily::ripple_frequency_scale}};
  for (const auto& [name, field] : ranges) {
    c.def_property(
        name, [field = field](const ScenarioFamily& f) { return std::make_pair((f.*field).min, (f.*field).max); },
        [field = field](ScenarioFamily& f, const std::pair<double, double>& v) { f.*field = {v.first, v.second}; },
        "(min, max)");
  }
  c.attr("MAX_COUNT") = kMaxTuningScenarios;
  c.def("validate", &ScenarioFamily::validate, py::arg("dof"))
      .def(
          "draw",
          [](const ScenarioFamily& f, const PyRobot& robot, const Move& planned) {
            return f.draw(robot.model(), planned);
          },
          py::arg("robot"), py::arg("planned"), "the scenario set (nominal first) of a plan of `planned`")
      .def("__repr__", [](const ScenarioFamily& f) { return repr_of(f); });
}

void expose_move(py::module_& m) {
  py::class_<Move> c(m, "Move", R"doc(
A rest-to-rest joint move, e.g. Move(q_start=[0, 0.3, -0.6], q_goal=[1, 0.9, -1.2], duration=1.5).
)doc");
  const DocField<Move, VectorJ> vectors[] = {{"q_start", &Move::q_start, "joint positions at the start [rad or m]"},
                                             {"q_goal", &Move::q_goal, "joint positions at the goal [rad or m]"}};
  def_joint_vectors(c, vectors);
  c.def(keyword_init<Move>())
      .def_readwrite("duration", &Move::duration, "time from start to goal [s]")
      .def(
          "validate", [](const Move& move, const PyRobot& robot) { move.validate(robot.model()); }, py::arg("robot"),
          "raises ValueError naming the field unless the move is finite and within the robot's joint limits")
      .def("__repr__", [](const Move& move) { return "<Move " + move.describe() + ">"; });
}

void expose_perturbation(py::module_& m) {
  py::class_<ScenarioPerturbation> c(m, "ScenarioPerturbation", R"doc(
One change of a plan's scenario; unset (None) fields keep the scenario's value. Keywords set the
attributes, e.g. ScenarioPerturbation(name="heavy", payload=0.3, stiffness_scale=[0.8, 0.8, 0.8]).
)doc");
  const DocField<ScenarioPerturbation, VectorJ> vectors[] = {
      {"stiffness_scale", &ScenarioPerturbation::stiffness_scale, "factor on each joint's stiffness"},
      {"damping_scale", &ScenarioPerturbation::damping_scale, "factor on each joint's spring damping"},
      {"viscous_friction", &ScenarioPerturbation::viscous_friction, "motor-side viscous friction [N m s/rad]"},
      {"coulomb_friction", &ScenarioPerturbation::coulomb_friction, "motor-side Coulomb friction [N m]"}};
  def_joint_vectors(c, vectors);
  c.def(keyword_init<ScenarioPerturbation>())
      .def_readwrite("name", &ScenarioPerturbation::name)
      .def_readwrite("payload", &ScenarioPerturbation::payload, "tool payload [kg]")
      .def_readwrite("ripple_scale", &ScenarioPerturbation::ripple_scale, "factor on the ripple amplitude")
      .def_readwrite("ripple_phase", &ScenarioPerturbation::ripple_phase, "added to the ripple phase [rad]")
      .def_readwrite("ripple_frequency_scale", &ScenarioPerturbation::ripple_frequency_scale,
                     "factor on the ripple frequency")
      .def_readwrite("sensor_seed", &ScenarioPerturbation::sensor_seed, "sensor noise stream (disturbances: + 1)")
      .def_readwrite("extra_hold", &ScenarioPerturbation::extra_hold, "added to the hold [s]")
      .def_property(
          "bump",
          [](const ScenarioPerturbation& p) -> std::optional<std::tuple<double, double, int, double>> {
            if (!p.bump) return std::nullopt;
            return std::make_tuple(p.bump->time, p.bump->duration, p.bump->joint, p.bump->amplitude);
          },
          [](ScenarioPerturbation& p, const std::optional<std::tuple<double, double, int, double>>& v) {
            p.bump.reset();
            if (v) p.bump = TorquePulse{std::get<0>(*v), std::get<1>(*v), std::get<2>(*v), std::get<3>(*v)};
          },
          "(time after the move's end [s], duration [s], joint, amplitude [N m]) of a link-side torque pulse, or None")
      .def_property(
          "payload_change",
          [](const ScenarioPerturbation& p) -> std::optional<std::pair<double, double>> {
            if (!p.payload_change) return std::nullopt;
            return std::make_pair(p.payload_change->time, p.payload_change->mass);
          },
          [](ScenarioPerturbation& p, const std::optional<std::pair<double, double>>& v) {
            p.payload_change.reset();
            if (v) p.payload_change = PayloadChange{v->first, v->second};
          },
          "(time after the move's end [s], mass [kg]): the payload from then on (an instrument swap), or None")
      .def_readwrite("encoder_counts", &ScenarioPerturbation::encoder_counts,
                     "encoder counts per revolution (quantization 2 pi / counts)")
      .def_readwrite("delay_cycles", &ScenarioPerturbation::delay_cycles, "measurement delay [cycles]")
      .def_readwrite("noise_scale", &ScenarioPerturbation::noise_scale, "factor on the encoder noise sigma")
      .def_readwrite("move", &ScenarioPerturbation::move,
                     "another move in place of the plan's (its reference by the plan's method), or None")
      .def("validate", &ScenarioPerturbation::validate, py::arg("dof"), py::arg("where") = "perturbation")
      .def("__repr__", [](const ScenarioPerturbation& p) { return "<ScenarioPerturbation " + p.describe() + ">"; });
  m.def("held_out_cases", &held_out_cases, py::arg("dof"),
        "the documented held-out perturbation set (disjoint from the default ScenarioFamily)");
  m.def(
      "held_out_moves",
      [](const PyRobot& robot, const Move& planned, int count, std::uint64_t seed, double spread) {
        return held_out_moves(robot.model(), planned, count, seed, spread);
      },
      py::arg("robot"), py::arg("planned"), py::arg("count") = 5, py::arg("seed") = 1, py::arg("spread") = 0.3,
      "count other moves around `planned` (move_1, ...), from a stream no tuning family draws from");
  m.def("parse_perturbations", [](const std::string& text, int dof, const std::string& source) {
          return io::parse_perturbations(text, dof, source);
        }, py::arg("text"), py::arg("dof"), py::arg("source") = "cases", "perturbations from the YAML list of a cases file");
  m.def("load_perturbations", [](const Path& path, int dof) { return io::load_perturbations(path_string(path), dof); },
        py::arg("path"), py::arg("dof"), "reads a cases file");
  m.def("perturbations_to_yaml", &io::perturbations_to_yaml, py::arg("cases"), "the cases file text");
}

void expose_weights(py::module_& m) {
  py::class_<CostWeights> weights(m, "CostWeights", R"doc(
Weights of the PSO cost. Each quality term is divided by the same term of the untuned baseline (the
default PID on the quintic reference, same scenario), so 1.0 means "as good as the untuned PID".
)doc");
  weights.def(keyword_init<CostWeights>());
  const Field<CostWeights, double> fields[] = {
      {"tracking", &CostWeights::tracking},           {"end_displacement", &CostWeights::end_displacement},
      {"jitter_peak", &CostWeights::jitter_peak},     {"jitter_rms", &CostWeights::jitter_rms},
      {"static_error", &CostWeights::static_error},   {"torque_smoothness", &CostWeights::torque_smoothness},
      {"limit_penalty", &CostWeights::limit_penalty}, {"saturation_penalty", &CostWeights::saturation_penalty},
      {"fault_penalty", &CostWeights::fault_penalty}};
  for (const auto& [name, field] : fields) weights.def_readwrite(name, field);
  weights.def("__repr__", [](const CostWeights& w) { return repr_of(w); });
}

template <typename Get, typename Set>
void pso_field(py::class_<PlannerOptions>& c, const char* name, Get get, Set set, const char* doc) {
  c.def_property(name, get, set, doc);
}

void expose_options(py::module_& m) {
  py::class_<PlannerOptions> c(m, "PlannerOptions", R"doc(
Everything a Planner does. Keywords set the attributes of the same name, e.g.
PlannerOptions(method="pid", particles=10, iterations=20); a dict for a nested option sets its
fields (psofnn.options_from_dict). The controllers' options are nested (pid, computed_torque, fnn,
network); their empty gains (None) are derived per joint from the inertia J = M_jj(q_start) + rotor
inertia and w = 2 pi bandwidth_hz: kp = J w^2, kd = 2 damping_ratio J w, ki = kp / integral_time;
the computed torque's kp = w^2, kd = 2 damping_ratio w.
)doc");
  c.def(keyword_init<PlannerOptions>())
      .def_property(
          "method", [](const PlannerOptions& o) { return o.method.name(); },
          [](PlannerOptions& o, const std::string& s) { o.method = plan_method_from_string(s); },
          "a preset (METHODS: pso_nn, ...) or 'controller+reference' "
          "(tuned); sets controller, reference and tuned")
      .def_property(
          "controller", [](const PlannerOptions& o) { return to_string(o.method.controller); },
          [](PlannerOptions& o, const std::string& s) { o.method.controller = controller_kind_from_string(s); },
          "fnn, pid, pid_link or computed_torque")
      .def_property(
          "reference", [](const PlannerOptions& o) { return to_string(o.method.reference); },
          [](PlannerOptions& o, const std::string& s) { o.method.reference = reference_kind_from_string(s); },
          "quintic, bspline (interior points searched by the PSO), scurve or zvd")
      .def_property(
          "tuned", [](const PlannerOptions& o) { return o.method.tuned; },
          [](PlannerOptions& o, bool v) { o.method.tuned = v; },
          "the PSO tunes the controller; False: its default initialization (fnn on the quintic only)")
      .def_readwrite("loop", &PlannerOptions::loop,
                     "period, plant, sensors, further disturbances, faults and safety of every move; steps "
                     "and hold_start are the move's (leave them 0 and None)")
      .def_readwrite("flexible", &PlannerOptions::flexible, "plant with the robot's joint flexibility")
      .def_readwrite("family", &PlannerOptions::family, "the randomized set the PSO tunes on (count 1: the loop only)")
      .def_readwrite("weights", &PlannerOptions::weights)
      .def_readwrite("interior_points", &PlannerOptions::interior_points)
      .def_readwrite("interior_range", &PlannerOptions::interior_range,
                     "interior search half-width, fraction of each joint's travel")
      .def_property(
          "fnn_search", [](const PlannerOptions& o) { return to_string(o.fnn_search); },
          [](PlannerOptions& o, const std::string& s) { o.fnn_search = fnn_search_from_string(s); },
          "all, membership or gains: the FNN parameters the PSO searches")
      .def_readwrite("fnn_weight_range", &PlannerOptions::fnn_weight_range,
                     "FNN output weights box, fraction of the controller's +-tau_max")
      .def_readwrite("pid", &PlannerOptions::pid, "the PID's options (empty gains derived)")
      .def_readwrite("computed_torque", &PlannerOptions::computed_torque,
                     "the computed torque's options (empty gains derived)")
      .def_readwrite("fnn", &PlannerOptions::fnn, "the FNN controller's options (empty gains: the PID's)")
      .def_readwrite("network", &PlannerOptions::network, "the FNN's default initialization")
      .def_readwrite("fnn_integral", &PlannerOptions::fnn_integral,
                     "the FNN controller gets the PID's link-side integral action (ki)")
      .def_readwrite("settle_band_mm", &PlannerOptions::settle_band_mm)
      .def_readwrite("bandwidth_hz", &PlannerOptions::bandwidth_hz, "closed-loop bandwidth of the default gains [Hz]")
      .def_readwrite("damping_ratio", &PlannerOptions::damping_ratio, "damping ratio of the default gains")
      .def_readwrite("integral_time", &PlannerOptions::integral_time, "integral time of the default PID [s]")
      .def_readwrite("gain_range", &PlannerOptions::gain_range, "gain search box: [0, gain_range x default]")
      .def_readwrite("integral_range", &PlannerOptions::integral_range,
                     "search box of the PID's integral gains: [0, integral_range x default]")
      .def_readwrite("vibration_cutoff_hz", &PlannerOptions::vibration_cutoff_hz,
                     "drift/vibration cut-off of the hold metrics [Hz]; 0: linear detrend");
  def_pair_list(c, "ripple", &PlannerOptions::ripple, &RippleTerm::amplitude, &RippleTerm::frequency_hz,
                "(amplitude [N m], frequency [Hz]) sines on every joint while moving (they stop at the duration)");
  pso_field(c, "particles", [](const PlannerOptions& o) { return o.pso.particles; },
            [](PlannerOptions& o, int v) { o.pso.particles = v; }, "PSO swarm size");
  pso_field(c, "iterations", [](const PlannerOptions& o) { return o.pso.iterations; },
            [](PlannerOptions& o, int v) { o.pso.iterations = v; }, "PSO iterations");
  pso_field(c, "inertia", [](const PlannerOptions& o) { return to_string(o.pso.inertia); },
            [](PlannerOptions& o, const std::string& s) { o.pso.inertia = inertia_rule_from_string(s); },
            "paper, adaptive or linear");
  const std::pair<const char*, double PsoOptions::*> reals[] = {
      {"w_max", &PsoOptions::w_max}, {"w_min", &PsoOptions::w_min}, {"c1", &PsoOptions::c1},
      {"c2", &PsoOptions::c2}, {"velocity_clamp", &PsoOptions::velocity_clamp}};
  def_member_table<double>(
      c, reals, [](const PlannerOptions& o, double PsoOptions::*m) { return o.pso.*m; },
      [](PlannerOptions& o, double PsoOptions::*m, double v, const std::string&) { o.pso.*m = v; }, "PSO option");
  pso_field(c, "bounds", [](const PlannerOptions& o) { return to_string(o.pso.bounds); },
            [](PlannerOptions& o, const std::string& s) { o.pso.bounds = bound_handling_from_string(s); },
            "clamp, reflect or periodic");
  pso_field(c, "pso_seed", [](const PlannerOptions& o) { return o.pso.seed; },
            [](PlannerOptions& o, std::uint64_t v) { o.pso.seed = v; }, "PSO seed");
  pso_field(c, "threads", [](const PlannerOptions& o) { return o.pso.threads; },
            [](PlannerOptions& o, int v) { o.pso.threads = v; }, "PSO threads, 0 = OpenMP default");
  pso_field(c, "target", [](const PlannerOptions& o) { return o.pso.target; },
            [](PlannerOptions& o, std::optional<double> v) { o.pso.target = v; }, "stop once the cost <= target");
  pso_field(c, "stall_iterations", [](const PlannerOptions& o) { return o.pso.stall_iterations; },
            [](PlannerOptions& o, int v) { o.pso.stall_iterations = v; },
            "stop the PSO once the best cost improved by at most stall_tolerance (relative) over this many "
            "iterations; 0: never");
  pso_field(c, "stall_tolerance", [](const PlannerOptions& o) { return o.pso.stall_tolerance; },
            [](PlannerOptions& o, double v) { o.pso.stall_tolerance = v; }, "relative improvement that counts as a stall");
  c.def("validate", [](const PlannerOptions& o, int dof) { o.validate(dof); }, py::arg("dof"))
      .def("__repr__", [](const PlannerOptions& o) { return "PlannerOptions(" + o.describe() + ")"; });
}

std::string repr_of(const Plan& p) {
  std::ostringstream out;
  out << "Plan(method='" << p.method.name() << "', cost=" << format_value(p.cost.total)
      << ", rms_error=" << format_value(p.metrics.rms_error.size() ? p.metrics.rms_error.maxCoeff() : 0.0)
      << " rad (worst joint), jitter_peak_mm=" << format_value(p.metrics.jitter_peak_mm)
      << ", evaluations=" << p.pso.evaluations << ", iterations=" << p.pso.iterations
      << ", stopped_early=" << (p.pso.stopped_by_callback ? "True" : "False") << ", pso_stop='" << to_string(p.pso.stop)
      << "')";
  return out.str();
}

void expose_plan(py::module_& m) {
  py::class_<Plan> plan(m, "Plan", R"doc(
A planned move: reference trajectory, tuned controller, scenario, PSO history, metrics and cost.
simulate() reruns it (numpy log); save(path) writes the loop config psofnn_rt runs, bit for bit the same.
)doc");
  def_search_record(plan, [](const Plan& p) -> const PsoResult& { return p.pso; });
  plan.def_property_readonly("method", [](const Plan& p) { return p.method.name(); })
      .def_property_readonly("trajectory", [](const Plan& p) { return p.trajectory->clone(); },
                             "the reference (a copy)")
      .def("reference_for", &Plan::reference_for, py::arg("move"),
           "the reference the plan's method makes for another move (a B-spline keeps its tuned offsets, "
           "scaled per joint by the travels; the other references are made afresh)")
      .def_property_readonly("controller", [](const Plan& p) { return p.controller->clone(); },
                             "the tuned controller (a copy, before online learning)")
      .def_property_readonly("robot", [](const Plan& p) { return PyRobot(*p.robot); })
      .def_property_readonly("q_start", [](const Plan& p) { return to_array(p.q_start()); })
      .def_property_readonly("q_goal", [](const Plan& p) { return to_array(p.q_goal()); })
      .def_property_readonly("duration", &Plan::duration, "[s]")
      .def_property_readonly("hold", &Plan::hold, "[s]")
      .def_property_readonly("hold_start", [](const Plan& p) { return p.loop_options.hold_start.value_or(p.duration()); }, "[s]")
      .def_property_readonly("period", [](const Plan& p) { return p.loop_options.period; })
      .def_property_readonly("steps", [](const Plan& p) { return p.loop_options.steps; })
      .def_property_readonly("disturbances",
                             [](const Plan& p) {
                               py::dict d;
                               d["seed"] = p.loop_options.disturbances.seed;
                               d["torques"] = torques_list(p.loop_options.disturbances.torques);
                               py::list changes;
                               for (const PayloadChange& c : p.loop_options.disturbances.payload_changes) {
                                 changes.append(py::dict(py::arg("time") = c.time, py::arg("mass") = c.mass));
                               }
                               d["payload_changes"] = changes;
                               return d;
                             })
      .def_property_readonly("decision", [](const Plan& p) { return to_array(p.decision); })
      .def_readonly("decision_names", &Plan::decision_names)
      .def_property_readonly("decision_lower", [](const Plan& p) { return to_array(p.decision_lower); },
                             "lower end of the PSO box of each decision entry")
      .def_property_readonly("decision_upper", [](const Plan& p) { return to_array(p.decision_upper); },
                             "upper end of the PSO box of each decision entry")
      .def_property_readonly("stopped_early", [](const Plan& p) { return p.pso.stopped_by_callback; })
      .def_property_readonly("pso_stop", [](const Plan& p) { return to_string(p.pso.stop); },
                             "why the PSO ended: iterations, target, stall or callback")
      .def_readonly("seconds", &Plan::seconds, "wall time of the planning [s]")
      .def_readonly("metrics", &Plan::metrics, "the plan's metrics in its own scenario")
      .def_readonly("baseline", &Plan::baseline, "the untuned PID's metrics, which normalize the cost")
      .def_readonly("cost", &Plan::cost, "the plan's cost and its terms")
      .def_readonly("baseline_cost", &Plan::baseline_cost, "the untuned PID's cost: each quality term equals its weight")
      .def_readonly("scenarios", &Plan::scenarios, "the tuning scenarios, nominal first (read back by load)")
      .def_readonly("scenario_costs", &Plan::scenario_costs, "the plan's cost in each tuning scenario")
      .def_readonly("warnings", &Plan::warnings,
                    "what the planner found wrong with the plan, one sentence each (Planner.plan also "
                    "issues each as a PlanWarning); not saved: a loaded plan has none")
      .def(
          "robustness",
          [](const Plan& p, const std::optional<std::vector<ScenarioPerturbation>>& cases, double settle_band_mm,
             double vibration_cutoff_hz) {
            std::optional<RobustnessReport> report;
            {
              py::gil_scoped_release release;
              report = p.robustness(cases.value_or(std::vector<ScenarioPerturbation>{}), settle_band_mm,
                                    vibration_cutoff_hz, python_keep_going());
            }
            return *report;
          },
          py::arg("cases") = py::none(), py::arg("settle_band_mm") = kSettleBandMm,
          py::arg("vibration_cutoff_hz") = kVibrationCutoffHz, R"doc(
Re-simulates the plan, unchanged, in each perturbed scenario (default: held_out_cases()); a case
with a move (held_out_moves()) tracks reference_for(move). Returns a
RobustnessReport: its cases (name, description, faulted, first_fault, fault_time, metrics), faults,
and the mean and worst over the cases of the tool metrics (tool_rms_mm, tool_peak_mm,
jitter_peak_mm, jitter_rms_mm, static_error_mm) and max_rms_error (worst joint) [rad]; to_dict() for
plain dicts.
)doc")
      .def(
          "simulate",
          [](const Plan& p, const py::object& disturbances, const py::object& hardware, double hardware_timeout) {
            if (!hardware.is_none()) return simulate_on(p, disturbances, hardware, hardware_timeout);
            const DisturbanceOptions d = disturbances.is_none() ? p.loop_options.disturbances
                                                                : disturbances_from(disturbances, p.robot->dof());
            const std::function<bool()> keep_going = python_keep_going();
            py::gil_scoped_release release;
            return p.simulate(d, keep_going);
          },
          py::arg("disturbances") = py::none(), py::kw_only(), py::arg("hardware") = py::none(),
          py::arg("hardware_timeout") = 1.0, R"doc(
Runs the plan and returns its LoopLog (numpy arrays t, q_ref, qd_ref, q, qd, theta, tau, tool, links,
faults; first_fault, fault_cycle). disturbances: None for the plan's own,
or a dict in the loop config's format, e.g. {"seed": 3, "torques": [{"type": "step", "amplitude": 0.2,
"joint": 1, "start": 2.0}]}. hardware: a robot object or an endpoint for the plan's loop to run on
instead of its simulated world (as ControlLoop's hardware= and hardware_timeout=; the plan's safety and sensor filter options apply, its
disturbances do not, so it takes no disturbances). Ctrl-C stops it (KeyboardInterrupt).
)doc")
      .def("to_yaml", [](const Plan& p) { return io::plan_to_yaml(p); })
      .def("save", [](const Plan& p, const Path& path) { io::save_plan(p, path_string(path)); }, py::arg("path"),
           "writes the loop config psofnn_rt runs")
      .def_static(
          "load",
          [](const Path& path, const std::vector<std::string>& dirs) {
            const std::vector<std::string> search = preset_dirs(dirs);
            const std::function<bool()> keep_going = python_keep_going();
            py::gil_scoped_release release;
            return io::load_plan(path_string(path), search, keep_going);
          },
          py::arg("path"), py::arg("preset_dirs") = std::vector<std::string>{},
          "reads a saved plan (no PSO history; metrics re-simulated); robot presets are searched in "
          "preset_dirs, $PSOFNN_DATA_DIR, then the package's, as psofnn_rt searches them")
      .def("__repr__", [](const Plan& p) { return repr_of(p); });
}

// Progress callback around an optional Python callable: checks for Ctrl-C (then stops and keeps the
// best so far) and stops when the callable returns False or raises (re-raised after planning).
class Progress {
 public:
  explicit Progress(py::object callable) : callable_(std::move(callable)) {}

  bool operator()(const PsoProgress& p) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {
      PyErr_Clear();
      return false;
    }
    if (callable_.is_none()) return true;
    try {
      return !callable_(p).is(py::bool_(false));
    } catch (py::error_already_set& e) {
      // Ctrl-C inside the callable stops like Ctrl-C between iterations; other errors are re-raised.
      if (!e.matches(PyExc_KeyboardInterrupt)) error_ = std::make_unique<py::error_already_set>(std::move(e));
      return false;
    }
  }

  void rethrow() {
    if (error_) throw *error_;
  }

 private:
  py::object callable_;
  std::unique_ptr<py::error_already_set> error_;
};

Plan run_plan(const Planner& planner, const DoubleArray& q_start, const DoubleArray& goal, double duration,
              double hold, const py::object& progress) {
  const int n = planner.model().dof();
  const Eigen::VectorXd q0 = joint_vector(q_start, n, "q_start");
  Progress callback(progress);
  const PsoCallback c = [&callback](const PsoProgress& p) { return callback(p); };
  Plan plan;
  if (goal.ndim() == 2) {
    if (goal.shape(0) != 4 || goal.shape(1) != 4) {
      throw InvalidInputError("q_goal: a tool pose must be 4 x 4, got " + std::to_string(goal.shape(0)) + " x " +
                              std::to_string(goal.shape(1)));
    }
    const Eigen::Matrix4d pose = rows_of(goal);
    py::gil_scoped_release release;
    plan = planner.plan_to_pose(q0, pose, duration, hold, c);
  } else {
    const Eigen::VectorXd qf = joint_vector(goal, n, "q_goal");
    py::gil_scoped_release release;
    plan = planner.plan(q0, qf, duration, hold, c);
  }
  callback.rethrow();
  for (const std::string& w : plan.warnings) warn("PlanWarning", w);
  return plan;
}

void expose_planner_class(py::module_& m) {
  py::class_<Planner>(m, "Planner", R"doc(
Planner(robot, options=None, **keywords): plans a move with the adaptive PSO on whole simulated moves
(one control loop per worker thread, deterministic for a seed whatever the thread count). Keywords set
PlannerOptions attributes, e.g. Planner(robot, method="pid", iterations=50).
)doc")
      .def(py::init([](const PyRobot& robot, std::optional<PlannerOptions> options, const py::kwargs& kwargs) {
             auto o = py::cast(options.value_or(PlannerOptions()));
             set_keywords(o, kwargs);
             return Planner(robot.model(), o.cast<PlannerOptions>());
           }),
           py::arg("robot"), py::arg("options") = py::none())
      .def_property_readonly("options", [](const Planner& p) { return PlannerOptions(p.options()); },
                             "a copy of the options")
      .def_property_readonly("model", [](const Planner& p) { return PyRobot(p.model()); },
                             "the plant's robot (rigid when options.flexible is False)")
      .def("plan", &run_plan, py::arg("q_start"), py::arg("q_goal"), py::arg("duration"), py::arg("hold"),
           py::arg("progress") = py::none(), R"doc(
Plans q_start -> q_goal in duration [s], then hold [s]. q_goal: joint values, or a 4 x 4 tool pose
reached by IK within the joint limits (RuntimeError when unreachable). progress: optional callable
taking a PsoProgress after each PSO iteration (psofnn.TqdmProgress draws a bar); returning False
stops the search.
Ctrl-C stops it too; either way the best plan so far is returned (plan.stopped_early is True).
)doc")
      .def("first_mode",
           [](const Planner& p, const DoubleArray& q) {
             const Mode mode = first_mode(p.model(), joint_vector(q, p.model().dof(), "q"));
             return py::dict(py::arg("frequency_hz") = mode.frequency_hz, py::arg("damping_ratio") = mode.damping_ratio);
           },
           py::arg("q"), "lowest elastic mode at q with the motors held (nominal model)")
      .def("default_gains",
           [](const Planner& p, const DoubleArray& q_start) {
             const PidOptions o = p.default_gains(joint_vector(q_start, p.model().dof(), "q_start"));
             return py::dict(py::arg("kp") = to_array(o.kp), py::arg("ki") = to_array(o.ki),
                             py::arg("kd") = to_array(o.kd));
           },
           py::arg("q_start"), "the untuned motor-side PID gains for a move from q_start (see PlannerOptions)")
      .def("reference",
           [](const Planner& p, const DoubleArray& q0, const DoubleArray& qf, double duration) {
             const int n = p.model().dof();
             return p.reference(joint_vector(q0, n, "q0"), joint_vector(qf, n, "qf"), duration);
           },
           py::arg("q0"), py::arg("qf"), py::arg("duration"), "the method's untuned reference")
      .def("__repr__", [](const Planner& p) {
        return "Planner(robot='" + p.model().name() + "', " + p.options().describe() + ")";
      });
}

}  // namespace

void expose_planner(py::module_& m) {
  m.attr("METHODS") = py::tuple(py::cast(plan_method_presets()));  // the preset names, the proposed one first
  m.attr("RUN_ON") = kRunOn;  // how long a robustness run goes on past its end before its end state is judged [s]
  expose_move(m);
  expose_perturbation(m);
  expose_planning_results(m);
  expose_family(m);
  expose_weights(m);
  expose_options(m);
  expose_plan(m);
  expose_planner_class(m);
}

}  // namespace psofnn::python
