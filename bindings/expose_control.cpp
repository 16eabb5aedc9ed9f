// Python face of the control layer: Plant, the controllers, ControlLoop with its zero-copy log,
// and evaluate().
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <optional>
#include <string>

#include "enum_binding.hpp"
#include "expose.hpp"
#include "interrupt.hpp"
#include "numpy.hpp"
#include "options_binding.hpp"
#include "results_binding.hpp"
#include "psofnn/control/recorded_run.hpp"
#include "psofnn/io/log_csv.hpp"
#include "psofnn/io/loop_config.hpp"
#include "psofnn/io/plan_file.hpp"
#include "psofnn/io/remote_hardware.hpp"
#include "python_hardware.hpp"
#include "python_node.hpp"
#include "robot_binding.hpp"

namespace py = pybind11;

namespace psofnn::python {

namespace {

VectorJ optional_joints(const std::optional<DoubleArray>& array, int n, const std::string& name) {
  return array ? joint_vector(*array, n, name) : VectorJ();
}

// A joint vector or a single number used for every joint.
VectorJ gains(const py::object& value, int n, const std::string& name) {
  if (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value)) {
    return VectorJ::Constant(n, value.cast<double>());
  }
  return joint_vector(value.cast<DoubleArray>(), n, name);
}

// The motor-side law's additions from a PID's or FNN controller's keywords, named as in a loop config;
// another keyword is a TypeError naming it.
CollocatedOptions collocated_from(const py::kwargs& kwargs, int n) {
  CollocatedOptions c;
  for (const auto& [key, value] : kwargs) {
    const std::string name = key.cast<std::string>();
    if (name == "flatness_feedforward") {
      c.flatness_feedforward = value.cast<bool>();
    } else if (name == "torque_kp") {
      c.torque_kp = gains(py::reinterpret_borrow<py::object>(value), n, name);
    } else if (name == "torque_kd") {
      c.torque_kd = gains(py::reinterpret_borrow<py::object>(value), n, name);
    } else if (name == "payload_estimate") {
      c.payload_estimate = value.cast<bool>();
    } else if (name == "payload_rate") {
      c.payload_rate = value.cast<double>();
    } else if (name == "payload_max") {
      c.payload_max = value.cast<double>();
    } else {
      throw py::type_error("unexpected keyword argument '" + name +
                           "' (the motor-side law takes flatness_feedforward, torque_kp, torque_kd, payload_estimate, "
                           "payload_rate, payload_max)");
    }
  }
  return c;
}

constexpr const char* kCollocatedDoc =
    "Keywords of the motor-side law: flatness_feedforward (the reference's inverse dynamics through the "
    "spring), torque_kp [-] / torque_kd [s] (joint-torque feedback), payload_estimate, payload_rate [1/s], "
    "payload_max [kg] (an online tool payload estimate for the feed-forward).";

// The log's buffers belong to the loop: Python sees them read-only (np.array(view) for a copy).
py::array read_only(py::array a) {
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// A read-only view of the first `rows` rows of a row-major log matrix; `owner` keeps the buffer alive.
py::array view(const LoopLog::Rows& m, int rows, const py::handle& owner) {
  return read_only(py::array_t<double>(
      {static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(m.cols())},
      {static_cast<py::ssize_t>(m.cols() * sizeof(double)), static_cast<py::ssize_t>(sizeof(double))}, m.data(), owner));
}



// The loop option keys (period, steps, plant, ...) of a dict, read by the same reader as configs.
LoopOptions options_from_dict(const py::dict& options, int dof) {
  return io::read_loop_options(to_key(options, ""), dof);
}

// source: a path (str or os.PathLike) or YAML text.
std::unique_ptr<ControlLoop> loop_from_yaml(const py::object& source) {
  if (!py::isinstance<py::str>(source)) {
    if (!py::isinstance(source, py::module_::import("os").attr("PathLike"))) {
      throw py::type_error("ControlLoop.from_yaml: source must be a path (str or os.PathLike) or YAML text, got " +
                           std::string(py::str(py::type::of(source).attr("__name__"))));
    }
    return io::load_plan_config(source.cast<std::filesystem::path>().string(), preset_dirs({})).loop.make_loop();
  }
  const std::string text = source.cast<std::string>();
  std::error_code error;
  // A one-line source naming anything on disk is a path: the file reader says why it cannot be read.
  if (text.find('\n') == std::string::npos && std::filesystem::exists(text, error)) {
    return io::load_plan_config(text, preset_dirs({})).loop.make_loop();
  }
  return io::parse_plan_config(text, std::filesystem::current_path().string(), preset_dirs({}), "<string>")
      .loop.make_loop();
}

TrajectorySample reference_sample(const DoubleArray& q, const DoubleArray& qd, const std::optional<DoubleArray>& qdd,
                                  int n) {
  TrajectorySample s;
  s.q = joint_vector(q, n, "q_ref");
  s.qd = joint_vector(qd, n, "qd_ref");
  s.qdd = qdd ? joint_vector(*qdd, n, "qdd_ref") : VectorJ(VectorJ::Zero(n));
  s.jerk = VectorJ::Zero(n);
  s.snap = VectorJ::Zero(n);
  return s;
}

// "<psofnn.Pid dof=3 parameters=9>": the Python class names the controller.
std::string repr_controller(const py::object& self) {
  const Controller& c = self.cast<const Controller&>();
  return "<psofnn." + py::str(py::type::handle_of(self).attr("__name__")).cast<std::string>() +
         " dof=" + std::to_string(c.dof()) + " parameters=" + std::to_string(c.parameters().size()) + ">";
}

void expose_plant(py::module_& m) {
  py::enum_<PlantStatus>(m, "PlantStatus", "Outcome of Plant.advance.")
      .value("OK", PlantStatus::Ok)
      .value("DIVERGED", PlantStatus::Diverged)
      .value("INVALID_INPUT", PlantStatus::InvalidInput);

  py::class_<Plant>(m, "Plant", "Rigid or flexible-joint (Spong) arm with friction, saturation and payload; RK4.")
      .def(py::init([](const PyRobot& robot, double payload, const std::optional<DoubleArray>& viscous,
                       const std::optional<DoubleArray>& coulomb, double coulomb_velocity, int substeps,
                       double velocity_limit) {
             const int n = robot.model().dof();
             PlantOptions o;
             o.payload = payload;
             o.viscous_friction = optional_joints(viscous, n, "viscous_friction");
             o.coulomb_friction = optional_joints(coulomb, n, "coulomb_friction");
             o.coulomb_velocity = coulomb_velocity;
             o.substeps = substeps;
             o.velocity_limit = velocity_limit;
             return std::make_unique<Plant>(robot.model(), o);
           }),
           py::arg("robot"), py::arg("payload") = 0.0, py::arg("viscous_friction") = py::none(),
           py::arg("coulomb_friction") = py::none(), py::arg("coulomb_velocity") = 1e-3, py::arg("substeps") = 1,
           py::arg("velocity_limit") = 1e3)
      .def_property_readonly("dof", &Plant::dof)
      .def_property_readonly("is_flexible", &Plant::is_flexible)
      .def("reset", [](Plant& p, const DoubleArray& q0) { p.reset(joint_vector(q0, p.dof(), "q0")); }, py::arg("q0"),
           "Rest at link angles q0 [rad], springs deflected to carry gravity.")
      .def("set_state",
           [](Plant& p, const DoubleArray& q, const DoubleArray& qd, const DoubleArray& theta, const DoubleArray& thetad) {
             const int n = p.dof();
             p.set_state(joint_vector(q, n, "q"), joint_vector(qd, n, "qd"), joint_vector(theta, n, "theta"),
                         joint_vector(thetad, n, "thetad"));
           },
           py::arg("q"), py::arg("qd"), py::arg("theta"), py::arg("thetad"))
      .def("advance",
           [](Plant& p, const DoubleArray& tau, double dt, const std::optional<DoubleArray>& tau_motor,
              const std::optional<DoubleArray>& tau_link) {
             const int n = p.dof();
             const VectorJ zero = VectorJ::Zero(n);
             return p.advance(joint_vector(tau, n, "tau"), tau_motor ? joint_vector(*tau_motor, n, "tau_motor") : zero,
                              tau_link ? joint_vector(*tau_link, n, "tau_link") : zero, dt);
           },
           py::arg("tau"), py::arg("dt"), py::arg("tau_motor") = py::none(), py::arg("tau_link") = py::none(),
           "Integrate over dt [s] with actuator torque tau [N m] (saturated), plus motor/link disturbances.")
      .def("energy", &Plant::energy, "Total mechanical energy [J].")
      .def("engage_brake",
           [](Plant& p, int joint) {
             require(joint >= 0 && joint < p.dof(), "joint", "must be in [0, " + std::to_string(p.dof()) + ")", joint);
             p.engage_brake(joint);
           },
           py::arg("joint"), "Engage the joint's holding brake (until reset or set_state).")
      .def_property_readonly("braked",
                             [](const Plant& p) {
                               py::array_t<bool> out(p.dof());
                               for (int j = 0; j < p.dof(); ++j) out.mutable_at(j) = p.braked()[j];
                               return out;
                             },
                             "Per joint: its brake is engaged (a copy).")
      .def_property_readonly("q", [](const Plant& p) { return to_array(p.q()); }, "Link angles [rad] (a copy).")
      .def_property_readonly("qd", [](const Plant& p) { return to_array(p.qd()); })
      .def_property_readonly("theta", [](const Plant& p) { return to_array(p.theta()); })
      .def_property_readonly("thetad", [](const Plant& p) { return to_array(p.thetad()); })
      .def_property_readonly("applied_torque", [](const Plant& p) { return to_array(p.applied_torque()); },
                             "Last actuator torque after saturation [N m].")
      .def("__repr__", [](const Plant& p) {
        return "<psofnn.Plant dof=" + std::to_string(p.dof()) + (p.is_flexible() ? " flexible" : " rigid") +
               " payload=" + format_value(p.options().payload) + " kg substeps=" + std::to_string(p.options().substeps) +
               ">";
      });
}

// The controllers' options as Python classes (the planner's nested options): keywords set the
// attributes, a joint vector is None (empty: off, or derived by the planner) or values.
void expose_controller_options(py::module_& m) {
  fields_class<PidOptions>(m, "PidOptions", "The PID's gains and options.");
  fields_class<ComputedTorqueOptions>(m, "ComputedTorqueOptions", "The computed torque's gains.");
  // The learning rule's keys are dotted in a loop config (learning.leakage): here a LearningRule.
  fields_class<FnnControllerOptions>(m, "FnnControllerOptions", "The FNN controller's gains and learning.")
      .def_readwrite("learning", &FnnControllerOptions::learning, "leakage, normalized rate, dead zone, memberships")
      .def_readwrite("projection", &FnnControllerOptions::projection, "project the learned network onto its box")
      .def_readwrite("projection_weight_range", &FnnControllerOptions::projection_weight_range,
                     "a learned weight stays within this x tau_max of its configured value [-]");
  const DocField<FnnNetworkOptions, double> network_numbers[] = {
      {"error_range", &FnnNetworkOptions::error_range, "centres span +-error_range on the angle errors [rad]"},
      {"rate_range", &FnnNetworkOptions::rate_range, "and +-rate_range on the rate errors [rad/s]"}};
  options_class(m, "FnnNetworkOptions", "How the FNN controller's network starts.", network_numbers)
      .def_readwrite("rules", &FnnNetworkOptions::rules, "fuzzy rules")
      .def_readwrite("seed", &FnnNetworkOptions::seed, "the Latin hypercube's stream")
      .def_readwrite("per_joint", &FnnNetworkOptions::per_joint,
                     "one network per joint (its error and rate in, its torque out); false: the paper's coupled network");
}

void expose_controllers(py::module_& m) {
  py::class_<Controller>(m, "Controller", "Torque controller; its tunable numbers form one flat vector.")
      .def_property_readonly("dof", &Controller::dof)
      .def_property_readonly("parameters", [](const Controller& c) { return Eigen::VectorXd(c.parameters()); },
                             "The decision vector (a copy).")
      .def("set_parameters", [](Controller& c, const Eigen::VectorXd& p) { c.set_parameters(p); }, py::arg("p"))
      .def_property_readonly("parameter_names", &Controller::parameter_names)
      .def("reset", &Controller::reset)
      .def("to_yaml", [](const Controller& c) { return io::emit_yaml(io::write_controller(c)); },
           "The `controller:` map of a loop config.")
      .def("compute",
           [](Controller& c, const DoubleArray& q_ref, const DoubleArray& qd_ref, const DoubleArray& q,
              const DoubleArray& qd, const std::optional<DoubleArray>& theta, const std::optional<DoubleArray>& thetad,
              const std::optional<DoubleArray>& qdd_ref, double dt) {
             const int n = c.dof();
             const TrajectorySample ref = reference_sample(q_ref, qd_ref, qdd_ref, n);
             Measurement meas;
             meas.q = joint_vector(q, n, "q");
             meas.qd = joint_vector(qd, n, "qd");
             meas.theta = theta ? joint_vector(*theta, n, "theta") : meas.q;
             meas.thetad = thetad ? joint_vector(*thetad, n, "thetad") : meas.qd;
             require(std::isfinite(dt) && dt > 0.0, "dt", "must be finite and > 0", dt);
             return to_array(c.compute(ref, meas, dt));
           },
           py::arg("q_ref"), py::arg("qd_ref"), py::arg("q"), py::arg("qd"), py::arg("theta") = py::none(),
           py::arg("thetad") = py::none(), py::arg("qdd_ref") = py::none(), py::arg("dt") = 1e-3,
           "One torque command [N m] (theta defaults to q: a rigid arm).")
      .def("__repr__", &repr_controller);

  py::class_<Pid, Controller>(m, "Pid",
                              "Per-joint PID: motor-side P and D, link-side I, optional link-side PD, anti-windup.")
      .def(py::init([](const PyRobot& robot, const py::object& kp, const py::object& kd, const py::object& ki,
                       double cutoff, bool gravity, const py::object& link_kp, const py::object& link_kd,
                       const py::kwargs& collocated) {
             const int n = robot.model().dof();
             PidOptions o;
             o.collocated = collocated_from(collocated, n);
             o.kp = gains(kp, n, "kp");
             o.ki = gains(ki, n, "ki");
             o.kd = gains(kd, n, "kd");
             o.derivative_cutoff_hz = cutoff;
             o.gravity_feedforward = gravity;
             if (!link_kp.is_none() || !link_kd.is_none()) {
               o.link_kp = link_kp.is_none() ? VectorJ(VectorJ::Zero(n)) : gains(link_kp, n, "link_kp");
               o.link_kd = link_kd.is_none() ? VectorJ(VectorJ::Zero(n)) : gains(link_kd, n, "link_kd");
             }
             return std::make_unique<Pid>(robot.model(), o);
           }),
           py::arg("robot"), py::arg("kp"), py::arg("kd"), py::arg("ki") = 0.0,
           py::arg("derivative_cutoff_hz") = PidOptions().derivative_cutoff_hz,
           py::arg("gravity_feedforward") = PidOptions().gravity_feedforward, py::arg("link_kp") = py::none(),
           py::arg("link_kd") = py::none(), kCollocatedDoc)
      .def_property_readonly("payload", &Pid::payload, "The payload estimate [kg] (0 without an estimator).");

  py::class_<ComputedTorque, Controller>(m, "ComputedTorque",
                                         "Computed torque on the nominal model, through the motor when flexible.")
      .def(py::init([](const PyRobot& robot, const py::object& kp, const py::object& kd, const py::object& motor_kp,
                       const py::object& motor_kd) {
             const int n = robot.model().dof();
             ComputedTorqueOptions o{gains(kp, n, "kp"), gains(kd, n, "kd"), {}, {}};
             if (!motor_kp.is_none()) o.motor_kp = gains(motor_kp, n, "motor_kp");
             if (!motor_kd.is_none()) o.motor_kd = gains(motor_kd, n, "motor_kd");
             return std::make_unique<ComputedTorque>(robot.model(), o);
           }),
           py::arg("robot"), py::arg("kp"), py::arg("kd"), py::arg("motor_kp") = py::none(),
           py::arg("motor_kd") = py::none());

  static const std::string fnn_doc =
      "network: a FuzzyNeuralNetwork (2 dof inputs, dof outputs), a list of one per joint (2 inputs, 1 output), or "
      "None: rules, seed, error_range, rate_range and per_joint make it; "
      "learning: a LearningRule (None: the default robust rule); projection: keep the learned network in its box; "
      "ki: link-side integral gains [N m/(rad s)] (None: no integral action); rate_cutoff_hz: a first-order low-pass "
      "on the network's rate inputs [Hz] (0: none). " + std::string(kCollocatedDoc);
  py::class_<FnnController, Controller>(m, "FnnController",
                                        "Collocated PD plus the FNN's torque, learning by feedback-error learning.")
      .def(py::init([](const PyRobot& robot, const py::object& kp, const py::object& kd, double learning_rate,
                       const py::object& network, int rules, std::uint64_t seed, double error_range, double rate_range,
                       bool per_joint, bool gravity, const std::optional<LearningRule>& learning, bool projection,
                       const py::object& ki, double rate_cutoff_hz, const py::kwargs& collocated) {
             const int n = robot.model().dof();
             FnnControllerOptions o;
             o.collocated = collocated_from(collocated, n);
             o.kp = gains(kp, n, "kp");
             o.kd = gains(kd, n, "kd");
             o.learning_rate = learning_rate;
             o.gravity_feedforward = gravity;
             if (!ki.is_none()) o.ki = gains(ki, n, "ki");
             if (learning) o.learning = *learning;
             o.projection = projection;
             o.rate_cutoff_hz = rate_cutoff_hz;
             if (py::isinstance<FuzzyNeuralNetwork>(network)) {
               return std::make_unique<FnnController>(robot.model(), network.cast<const FuzzyNeuralNetwork&>(), o);
             }
             if (!network.is_none()) {
               return std::make_unique<FnnController>(robot.model(), network.cast<std::vector<FuzzyNeuralNetwork>>(), o);
             }
             return std::make_unique<FnnController>(
                 robot.model(),
                 make_controller_networks(n, FnnNetworkOptions{rules, seed, error_range, rate_range, per_joint}), o);
           }),
           py::arg("robot"), py::arg("kp"), py::arg("kd"), py::arg("learning_rate") = FnnControllerOptions().learning_rate,
           py::arg("network") = py::none(),
           py::arg("rules") = FnnNetworkOptions().rules, py::arg("seed") = FnnNetworkOptions().seed,
           py::arg("error_range") = FnnNetworkOptions().error_range, py::arg("rate_range") = FnnNetworkOptions().rate_range,
           py::arg("per_joint") = FnnNetworkOptions().per_joint,
           py::arg("gravity_feedforward") = FnnControllerOptions().gravity_feedforward, py::arg("learning") = py::none(),
           py::arg("projection") = FnnControllerOptions().projection,
           py::arg("ki") = py::none(), py::arg("rate_cutoff_hz") = FnnControllerOptions().rate_cutoff_hz, fnn_doc.c_str())
      .def_property_readonly("payload", &FnnController::payload, "The payload estimate [kg] (0 without an estimator).")
      .def_property_readonly("fnn_torque", [](const FnnController& c) { return to_array(c.fnn_torque()); },
                             "The network's last output [N m].")
      .def_property_readonly("network_parameters", &FnnController::network_parameters,
                             "The live (learned) networks' parameters, in the layout of parameters' network part.")
      .def_property_readonly("networks", &FnnController::networks,
                             "Copies of the live networks: one coupled network, or one per joint.");
}

// A recorded run's array as rows; a ValueError names it unless it is 2-D.
LoopLog::Rows recorded_rows(const DoubleArray& a, const char* name) {
  if (a.ndim() != 2) {
    throw InvalidInputError(std::string("recorded run: ") + name + ": must be a 2-D array (cycles x joints), got " +
                            std::to_string(a.ndim()) + " dimension(s)");
  }
  return rows_of(a);
}

void expose_log(py::module_& m) {
  expose_enum(m, "FaultCode", "Faults the loop detects (bits of LoopLog.faults).", kFaultCodeNames);

  // Every array is a read-only view of the loop's preallocated buffer (first `size` rows); it
  // changes when the loop is reset and run again.
  py::class_<LoopLog> log(m, "LoopLog", "The loop's record, one row per cycle, as numpy views.");
  log.def_readonly("dof", &LoopLog::dof)
      .def_readonly("size", &LoopLog::size)
      .def_readonly("period", &LoopLog::period)
      .def_readonly("first_fault", &LoopLog::first_fault)
      .def_readonly("fault_cycle", &LoopLog::fault_cycle)
      .def_property_readonly("capacity", &LoopLog::capacity)
      .def_property_readonly("t", [](py::object self) {
        const LoopLog& l = self.cast<const LoopLog&>();
        return read_only(py::array_t<double>({static_cast<py::ssize_t>(l.size)},
                                             {static_cast<py::ssize_t>(sizeof(double))}, l.t.data(), self));
      })
      .def_property_readonly("faults", [](py::object self) {
        const LoopLog& l = self.cast<const LoopLog&>();
        return read_only(py::array_t<std::int32_t>({static_cast<py::ssize_t>(l.size)},
                                                   {static_cast<py::ssize_t>(sizeof(std::int32_t))}, l.faults.data(),
                                                   self));
      })
      .def_property_readonly("links", [](py::object self) {
        const LoopLog& l = self.cast<const LoopLog&>();
        const auto s = static_cast<py::ssize_t>(sizeof(double));
        return read_only(py::array_t<double>(
            {static_cast<py::ssize_t>(l.size), static_cast<py::ssize_t>(l.dof), py::ssize_t{3}}, {3 * l.dof * s, 3 * s, s},
            l.links.data(), self));
      }, "Origins of link frames 1..dof [m], shape (size, dof, 3).");
  const std::pair<const char*, LoopLog::Rows LoopLog::*> fields[] = {
      {"q_ref", &LoopLog::q_ref}, {"qd_ref", &LoopLog::qd_ref}, {"q", &LoopLog::q},     {"qd", &LoopLog::qd},
      {"theta", &LoopLog::theta}, {"tau", &LoopLog::tau},       {"tool", &LoopLog::tool}};
  for (const auto& [name, field] : fields) {
    log.def_property_readonly(name, [field = field](py::object self) {
      const LoopLog& l = self.cast<const LoopLog&>();
      return view(l.*field, l.size, self);
    });
  }
  log.def("to_csv", [](const LoopLog& l, const Path& path) { io::save_log_csv(l, path_string(path), "LoopLog.to_csv"); },
          py::arg("path"), "Writes the log as CSV, the columns of psofnn_rt --csv (docs/file-formats.md); numbers read back exactly.")
      .def_static(
          "from_csv",
          [](const Path& path, bool drop_partial) {
            std::string dropped;
            LoopLog log = io::load_log_csv(path_string(path), drop_partial, &dropped);
            if (!dropped.empty() && PyErr_WarnEx(PyExc_UserWarning, dropped.c_str(), 1) != 0) {
              throw py::error_already_set();  // the warning was turned into an error
            }
            return log;
          },
          py::arg("path"), py::arg("drop_partial") = false,
          "A log read back from such a CSV file, streamed (period from t; first fault from the faults column). "
          "A last row cut short while the file was written (the writer was killed) is an error, or, with "
          "drop_partial, left out with a UserWarning saying so.")
      .def_static(
          "from_arrays",
          [](const PyRobot& robot, const DoubleArray& q_ref, const DoubleArray& q, const DoubleArray& qd,
             const DoubleArray& tau, double period, const std::optional<DoubleArray>& qd_ref,
             const std::optional<DoubleArray>& theta) {
            RecordedRun run;
            run.period = period;
            run.q_ref = recorded_rows(q_ref, "q_ref");
            run.q = recorded_rows(q, "q");
            run.qd = recorded_rows(qd, "qd");
            run.tau = recorded_rows(tau, "tau");
            if (qd_ref) run.qd_ref = recorded_rows(*qd_ref, "qd_ref");
            if (theta) run.theta = recorded_rows(*theta, "theta");
            return make_log(robot.model(), run);
          },
          py::arg("robot"), py::arg("q_ref"), py::arg("q"), py::arg("qd"), py::arg("tau"), py::arg("period"),
          py::arg("qd_ref") = py::none(), py::arg("theta") = py::none(),
          "A log of a run recorded elsewhere (another simulator, a robot), so that psofnn.evaluate gives its "
          "metrics: arrays of shape (cycles, dof), row k at t = k period [s]; qd_ref and theta default to zeros. "
          "The tool point and link origins come from the robot's kinematics at q. A wrong shape or a value "
          "that is not finite is a ValueError naming the array.")
      .def("__repr__", [](const LoopLog& l) {
    return "<psofnn.LoopLog dof=" + std::to_string(l.dof) + " size=" + std::to_string(l.size) + "/" +
           std::to_string(l.capacity()) + " period=" + format_value(l.period) + " s first_fault=" +
           fault_name(l.first_fault) + ">";
  });

  m.def("evaluate",
        [](const LoopLog& log, const PyRobot& robot, double hold_start, double band, double cutoff) {
          return evaluate(log, robot.model(), hold_start, band, cutoff);
        },
        py::arg("log"), py::arg("robot"), py::arg("hold_start"), py::arg("settle_band_mm") = kSettleBandMm,
        py::arg("vibration_cutoff_hz") = kVibrationCutoffHz,
        "Every docs/design.md §6 metric of a log (lengths in mm, times in s).");
}

// The loop's speed estimator on its own, for a loop written in Python: the previous reading stands
// in for a value that is not usable, as the supervisor's last valid values do in the loop.
struct PyEncoderFilter {
  EncoderFilter filter;
  EncoderSample sample;
};

// One side's encoder values into the sample: None, nothing arrived (the value slot keeps `held`);
// else dof values (NaN kept).
void sample_side(const std::optional<DoubleArray>& values, int n, const char* name, const VectorJ& held, VectorJ& out,
                 JointFlags& arrived) {
  arrived.setConstant(values.has_value());
  out = values ? joint_values(*values, n, std::string("EncoderFilter.read: ") + name) : held;
}

void expose_encoder_filter(py::module_& m) {
  py::class_<PyEncoderFilter>(m, "EncoderFilter", R"doc(
The loop's encoder filter on its own: each cycle's link and motor encoder values become usable
values (a NaN or missing one holds the previous reading's, flagged), repetition counts and speed
estimates (low-passed differences at velocity_cutoff_hz), exactly as ControlLoop makes them.
)doc")
      .def(py::init([](const PyRobot& robot, double velocity_cutoff_hz, double period) {
             const int n = robot.model().dof();
             return PyEncoderFilter{EncoderFilter(robot.model().springs().flexible, velocity_cutoff_hz, period),
                                    EncoderSample(n)};
           }),
           py::arg("robot"), py::arg("velocity_cutoff_hz") = 200.0, py::arg("period") = 1e-3)
      .def("reset",
           [](PyEncoderFilter& f, const DoubleArray& q, const DoubleArray& theta) {
             const int n = static_cast<int>(f.sample.q.size());
             f.filter.reset(joint_vector(q, n, "q"), joint_vector(theta, n, "theta"));
           },
           py::arg("q"), py::arg("theta"), "Starts afresh at link angles q and motor angles theta [rad], at rest.")
      .def("read",
           [](PyEncoderFilter& f, const std::optional<DoubleArray>& q, const std::optional<DoubleArray>& theta) {
             const int n = static_cast<int>(f.sample.q.size());
             const Measurement previous = f.filter.reading.measured;
             sample_side(q, n, "q", previous.q, f.sample.q, f.sample.link_arrived);
             sample_side(theta, n, "theta", previous.theta, f.sample.theta, f.sample.motor_arrived);
             const std::int32_t faults = f.filter.read(f.sample, previous);
             const EncoderReading& r = f.filter.reading;
             return py::dict(py::arg("q") = to_array(r.measured.q), py::arg("qd") = to_array(r.measured.qd),
                             py::arg("theta") = to_array(r.measured.theta),
                             py::arg("thetad") = to_array(r.measured.thetad), py::arg("faults") = faults,
                             py::arg("link_ok") = Eigen::Matrix<bool, Eigen::Dynamic, 1>(r.link_ok),
                             py::arg("motor_ok") = Eigen::Matrix<bool, Eigen::Dynamic, 1>(r.motor_ok));
           },
           py::arg("q"), py::arg("theta") = py::none(),
           "One cycle: q and theta [rad] (dof values each, NaN for a failed value, None when nothing arrived; a "
           "rigid joint's theta is not read). Returns a dict: q, qd, theta, thetad (usable values [rad] and speed "
           "estimates [rad/s]), faults (FaultCode bits: sensor_nan, sensor_missing), link_ok, motor_ok.")
      .def("__repr__", [](const PyEncoderFilter& f) {
        return "<psofnn.EncoderFilter dof=" + std::to_string(f.sample.q.size()) + ">";
      });
}

void expose_loop(py::module_& m) {
  expose_enum(m, "LoopStatus", "Outcome of ControlLoop.step().", kLoopStatusNames);

  py::class_<ControlLoop>(m, "ControlLoop", R"doc(
Fixed-period cycle: reference -> sensors -> controller -> safety -> actuator -> plant.

ControlLoop(robot, reference, controller, hardware=None, hardware_timeout=1.0, **options): options are
the loop keys of a config file (period, steps, hold_start, plant, sensors, disturbances, faults,
safety) as plain dicts/lists. hardware: None for the simulated world of those options; an endpoint,
"udp:HOST:PORT" or "shm:NAME", for a robot in another process that answers the hardware packets
(psofnn_rt --serve, or a real robot's bridge; each request waits up to hardware_timeout s for its
reply, and one that does not come is a missing sample, or an unconfirmed command that halts the
loop); or a Python object with
reset(q_start) -> (q, theta), read(t) -> (q, theta), write(t, period, tau, brake) and
state() -> (q, qd, theta), which the loop's speed filter and safety supervisor then stand in front
of (its plant, sensor noise, faults and disturbances options are not used; sensors.velocity_cutoff_hz
and sensors.quantization are). What it raises stops the loop in its safe state and is raised from
the call that ran the cycle.
)doc")
      .def(py::init([](const PyRobot& robot, const Trajectory& reference, const Controller& controller,
                       const py::object& hardware, double hardware_timeout, const py::kwargs& options) {
             const LoopOptions o = options_from_dict(options, robot.model().dof());
             if (hardware.is_none()) return std::make_unique<ControlLoop>(robot.model(), reference, controller, o);
             auto loop = std::make_unique<ControlLoop>(robot.model(), reference, controller, o,
                                                       hardware_from(hardware, robot.model(), hardware_timeout));
             raise_hardware_error(*loop);
             return loop;
           }),
           py::arg("robot"), py::arg("reference"), py::arg("controller"), py::kw_only(),
           py::arg("hardware") = py::none(), py::arg("hardware_timeout") = 1.0)
      .def_static("from_yaml", &loop_from_yaml, py::arg("source"),
                  "A loop from a config file path or YAML text (relative robot paths from its folder).")
      .def("step",
           [](ControlLoop& loop) {
             const LoopStatus status = loop.step();
             raise_hardware_error(loop);
             return status;
           },
           "One cycle; its status. What a Python hardware object raised in it is raised here (the loop has "
           "halted in its safe state).")
      .def("run",
           [](ControlLoop& loop, std::optional<int> steps) -> const LoopLog& {
             run_interruptible(loop, steps ? *steps : loop.options().steps - loop.log().size);
             raise_hardware_error(loop);
             return loop.log();
           },
           py::arg("steps") = py::none(), py::return_value_policy::reference_internal,
           "Runs up to `steps` cycles (default: until the log is full) and returns the log. Ctrl-C stops it\n"
           "between two cycles (KeyboardInterrupt; the log keeps the cycles run).")
      .def("reset",
           [](ControlLoop& loop) {
             loop.reset();
             raise_hardware_error(loop);
           })
      .def_property_readonly("log", &ControlLoop::log, py::return_value_policy::reference_internal)
      .def("evaluate",
           [](ControlLoop& loop, double band, double cutoff) { return Metrics(loop.evaluate(band, cutoff)); },
           py::arg("settle_band_mm") = kSettleBandMm, py::arg("vibration_cutoff_hz") = kVibrationCutoffHz,
           "Metrics of the log so far (hold window from hold_start).")
      .def_property_readonly("controller", py::overload_cast<>(&ControlLoop::controller),
                             py::return_value_policy::reference_internal)
      .def_property_readonly("reference", &ControlLoop::reference, py::return_value_policy::reference_internal)
      .def_property_readonly("dof", &ControlLoop::dof)
      .def_property_readonly("cycle", &ControlLoop::cycle)
      .def_property_readonly("hold_start", &ControlLoop::hold_start)
      .def_property_readonly("period", [](const ControlLoop& l) { return l.options().period; })
      .def_property_readonly("in_safe_state", &ControlLoop::in_safe_state)
      .def_property_readonly("halted", &ControlLoop::halted, "The plant diverged; nothing is integrated until reset().")
      .def_property_readonly("plant",
                             [](ControlLoop& l) -> Plant& {
                               if (l.plant() == nullptr) throw py::attribute_error("plant: the loop runs no simulated world");
                               return *l.plant();
                             },
                             py::return_value_policy::reference_internal,
                             "The simulated arm the loop drives (its state and brakes).")
      .def("__repr__", [](const ControlLoop& l) {
        return "<psofnn.ControlLoop dof=" + std::to_string(l.dof()) + " period=" + format_value(l.options().period) +
               " s cycle=" + std::to_string(l.cycle()) + "/" + std::to_string(l.options().steps) +
               (l.in_safe_state() ? " SAFE" : "") + ">";
      });
}

py::list faults_list(const std::vector<SensorFault>& faults) {
  py::list out;
  for (const SensorFault& f : faults) {
    py::dict fault(py::arg("type") = name_of(kSensorFaultKindNames, f.kind),
                   py::arg("encoder") = f.motor_side ? "motor" : "link", py::arg("joint") = f.joint,
                   py::arg("start") = f.start, py::arg("stop") = f.stop);
    // The loop config's keys: a jump's offset, a drift's rate.
    if (f.kind == SensorFaultKind::Jump) fault["offset"] = f.offset;
    if (f.kind == SensorFaultKind::Drift) fault["rate"] = f.rate;
    out.append(fault);
  }
  return out;
}

void expose_plant_options(py::module_& m) {
  fields_class<PlantOptions>(m, "PlantOptions", "The simulated arm's payload, friction, brakes and integration.");
}

void expose_sensor_options(py::module_& m) {
  fields_class<SensorOptions>(m, "SensorOptions", "The encoders: noise, resolution, delay, speed estimates.");
}

void expose_disturbance_options(py::module_& m) {
  py::class_<DisturbanceOptions> disturbances(m, "DisturbanceOptions", "Torques and payload changes added to the plant.");
  disturbances.def(keyword_init<DisturbanceOptions>())
      .def_property(
          "torques", [](const DisturbanceOptions& d) { return torques_list(d.torques); },
          [](DisturbanceOptions& d, const py::list& torques) {
            d.torques = disturbances_from(py::dict(py::arg("torques") = torques), kMaxDof).torques;
          },
          "dicts with the loop config's keys (type, amplitude, frequency_hz, phase, joint, start, stop, side)")
      .def_readwrite("seed", &DisturbanceOptions::seed, "noise disturbances' stream")
      .def("__repr__", &properties_repr);
  def_pair_list(disturbances, "payload_changes", &DisturbanceOptions::payload_changes, &PayloadChange::time,
                &PayloadChange::mass, "(time [s], mass [kg]): the tool payload from then on");
}

void expose_safety_options(py::module_& m) {
  fields_class<SafetyOptions>(m, "SafetyOptions", "What the loop watches and does after a fault.")
      .def_property(
          "mode", [](const SafetyOptions& o) { return name_of(kSafeModeNames, o.mode); },
          [](SafetyOptions& o, const std::string& s) { o.mode = value_of(kSafeModeNames, s, "safety.mode"); },
          "hold or zero_torque");
}

// A Python robot object served to a loop in another process; returns the requests answered once a
// signal (Ctrl-C, or SIGTERM turned into KeyboardInterrupt) stops it; what the object raised, raised.
std::int64_t serve_python_robot(const PyRobot& robot, const py::object& hardware, const std::string& endpoint,
                                double watchdog, double spin, const py::object& ready) {
  PythonHardware served(hardware, robot.model());
  auto transport = io::open_transport(endpoint, io::TransportRole::Robot, "endpoint", spin);
  if (!ready.is_none()) ready(transport->endpoint());
  const std::function<bool()> keep_going = python_keep_going();
  const std::int64_t answered =
      io::serve_robot(served, *transport, watchdog, [&] { return !served.failed() && keep_going(); });
  served.raise_pending();
  return answered;
}

void expose_serving(py::module_& m) {
  m.def("serve_robot", &serve_python_robot, py::arg("robot"), py::arg("hardware"), py::arg("endpoint"), py::kw_only(),
        py::arg("watchdog") = 1.0, py::arg("spin") = io::kDefaultSpin, py::arg("ready") = py::none(), R"doc(
Serves `hardware`, a Python robot object of `robot`'s dof (reset, read, write, state: as ControlLoop's
hardware=), to a loop in another process at `endpoint` ("udp:HOST:PORT", port 0 for any free one, or
"shm:NAME") in the hardware packets' lock step, until Ctrl-C (or a SIGTERM the caller turns into
KeyboardInterrupt). ready(endpoint) is called once it listens, with the port it bound. A loop silent
for `watchdog` s mid-run gets the robot braked; `spin` [s]: how long a shared-memory end polls before
it sleeps. Returns the requests answered; what the object raised is raised.
)doc");
}

void expose_loop_options(py::module_& m) {
  expose_plant_options(m);
  expose_sensor_options(m);
  expose_disturbance_options(m);
  expose_safety_options(m);
  py::class_<LoopOptions>(m, "LoopOptions", R"doc(
The control loop's options, the keys of a loop config (ControlLoop takes them as dicts). Keywords set
the attributes, e.g. LoopOptions(period=2e-3); nested options change in place (o.plant.payload = 0.2).
)doc")
      .def(keyword_init<LoopOptions>())
      .def_readwrite("period", &LoopOptions::period, "control period [s]")
      .def_readwrite("steps", &LoopOptions::steps, "log capacity (cycles)")
      .def_readwrite("hold_start", &LoopOptions::hold_start, "metrics' hold window start [s]; None: the reference's duration")
      .def_readwrite("plant", &LoopOptions::plant)
      .def_readwrite("sensors", &LoopOptions::sensors)
      .def_readwrite("disturbances", &LoopOptions::disturbances)
      .def_property(
          "faults", [](const LoopOptions& o) { return faults_list(o.faults); },
          [](LoopOptions& o, const py::list& faults) { o.faults = loop_key_from("faults", faults, kMaxDof).faults; },
          "injected sensor faults: dicts with the loop config's keys (type, encoder, joint, start, stop)")
      .def_readwrite("safety", &LoopOptions::safety)
      .def("validate", &LoopOptions::validate, py::arg("dof"), py::arg("prefix") = "")
      .def("__repr__", &properties_repr);
}

}  // namespace

void expose_control(py::module_& m) {
  expose_metrics(m);
  expose_controller_options(m);
  expose_loop_options(m);
  expose_plant(m);
  expose_controllers(m);
  expose_log(m);
  expose_encoder_filter(m);
  expose_loop(m);
  expose_serving(m);
}

}  // namespace psofnn::python
