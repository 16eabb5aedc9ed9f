#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <sstream>

#include "expose.hpp"
#include "psofnn/trajectory/limits.hpp"
#include "psofnn/trajectory/reference_spec.hpp"
#include "robot_binding.hpp"

namespace py = pybind11;

namespace psofnn::python {

namespace {

Eigen::VectorXd vector_arg(const DoubleArray& array, const std::string& name) {
  if (array.ndim() != 1) {
    throw InvalidInputError(name + ": expected a 1-D array, got " + std::to_string(array.ndim()) +
                            " dimensions");
  }
  return Eigen::Map<const Eigen::VectorXd>(array.data(), array.shape(0));
}

// A k x cols row-major numpy array as an Eigen matrix; None is a 0 x cols matrix.
Eigen::MatrixXd matrix_arg(const std::optional<DoubleArray>& array, Eigen::Index cols,
                           const std::string& name) {
  if (!array) return Eigen::MatrixXd(0, cols);
  if (array->ndim() != 2) {
    throw InvalidInputError(name + ": expected a k x " + std::to_string(cols) + " array, got " +
                            std::to_string(array->ndim()) + " dimensions");
  }
  return rows_of(*array);
}

// The derivatives of a sample, in TrajectorySample's order.
constexpr const char* kDerivatives[] = {"q", "qd", "qdd", "jerk", "snap"};
constexpr int kParts = 5;

const VectorJ* part(const TrajectorySample& s, int p) {
  const VectorJ* parts[kParts] = {&s.q, &s.qd, &s.qdd, &s.jerk, &s.snap};
  return parts[p];
}

py::dict sample_dict(const Trajectory& traj, double t) {
  TrajectorySample s;
  traj.sample(t, s);
  py::dict out;
  for (int p = 0; p < kParts; ++p) out[kDerivatives[p]] = to_array(*part(s, p));
  return out;
}

py::dict sample_many(const Trajectory& traj, const DoubleArray& times) {
  const Eigen::VectorXd t = vector_arg(times, "sample_many: times");
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    if (std::isnan(t[k])) {
      throw InvalidInputError("sample_many: times[" + std::to_string(k) + "]: must not be NaN");
    }
  }
  const auto k = static_cast<py::ssize_t>(t.size());
  const int n = traj.dof();
  std::vector<py::array_t<double>> arrays;
  std::vector<double*> rows;
  for (int p = 0; p < kParts; ++p) {
    arrays.emplace_back(std::vector<py::ssize_t>{k, py::ssize_t{n}});
    rows.push_back(arrays.back().mutable_data());
  }
  TrajectorySample s;
  for (py::ssize_t i = 0; i < k; ++i) {
    traj.sample(t[i], s);
    for (int p = 0; p < kParts; ++p) rows[p] = std::copy(part(s, p)->data(), part(s, p)->data() + n, rows[p]);
  }
  py::dict out;
  for (int p = 0; p < kParts; ++p) out[kDerivatives[p]] = arrays[p];
  return out;
}

std::string format_vector(const VectorJ& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + format_value(v[i]);
  return out + "]";
}

// "Name(dof=3, duration=1.5 s, q0=[...], qf=[...]<extra>)"
std::string describe(const Trajectory& traj, const std::string& name, const std::string& extra = "") {
  return name + "(dof=" + std::to_string(traj.dof()) + ", duration=" + format_value(traj.duration()) +
         " s, q0=" + format_vector(traj.start()) + ", qf=" + format_vector(traj.goal()) + extra + ")";
}

// The joint limits from {"q_min", "q_max", "qd_max", "qdd_max", "jerk_max", "tau_max"} (arrays of
// length dof, the layout of Robot.limits; a missing key leaves that limit unlimited).
std::vector<JointLimits> limits_from_dict(const py::dict& d, int n) {
  std::vector<JointLimits> limits(n);
  for (const auto& [key, value] : d) {
    const std::string name = py::str(key);
    const auto field = std::find_if(std::begin(kLimitFields), std::end(kLimitFields),
                                    [&](const auto& f) { return name == f.first; });
    if (field == std::end(kLimitFields)) {
      throw InvalidInputError("check_limits: unknown limits key '" + name +
                              "' (expected q_min, q_max, qd_max, qdd_max, jerk_max, tau_max)");
    }
    const std::string where = "check_limits: limits['" + name + "']";
    const Eigen::VectorXd v = vector_arg(py::cast<DoubleArray>(value), where);
    require_size(v.size(), n, where);
    for (int i = 0; i < n; ++i) limits[i].*(field->second) = v[i];
  }
  return limits;
}

std::string describe_violation(const LimitViolation& v) {
  return "LimitViolation(joint=" + std::to_string(v.joint) + ", time=" + format_value(v.time) +
         " s, quantity='" + v.quantity + "', value=" + format_value(v.value) +
         ", limit=" + format_value(v.limit) + ")";
}

}  // namespace

void expose_trajectory(py::module_& m) {
  py::class_<Trajectory>(m, "Trajectory",
                         "Joint-space reference; holds the start before t = 0 and the goal after "
                         "its duration.")
      .def_property_readonly("dof", &Trajectory::dof)
      .def_property_readonly("duration", &Trajectory::duration, "Move duration [s].")
      .def("sample", &sample_dict, py::arg("t"),
           "Sample at time t [s]: dict of q, qd, qdd, jerk, snap arrays (length dof).")
      .def("sample_many", &sample_many, py::arg("times"),
           "Sample at each of k times [s]: dict of q, qd, qdd, jerk, snap arrays (k x dof).")
      .def("clone", &Trajectory::clone, "Independent copy.");

  py::class_<QuinticTrajectory, Trajectory>(m, "QuinticTrajectory",
                                            "Quintic rest-to-rest move per joint.")
      .def(py::init([](const DoubleArray& q0, const DoubleArray& qf, double duration) {
             return QuinticTrajectory(vector_arg(q0, "q0"), vector_arg(qf, "qf"), duration);
           }),
           py::arg("q0"), py::arg("qf"), py::arg("duration"))
      .def("__repr__", [](const QuinticTrajectory& t) { return describe(t, "QuinticTrajectory"); });

  py::class_<BSplineTrajectory, Trajectory>(
      m, "BSplineTrajectory",
      "Clamped quintic B-spline per joint: fixed ends at rest, k x dof free interior control points.")
      .def(py::init([](const DoubleArray& q0, const DoubleArray& qf, double duration,
                       const std::optional<DoubleArray>& interior) {
             const Eigen::VectorXd start = vector_arg(q0, "q0");
             return BSplineTrajectory(start, vector_arg(qf, "qf"), duration,
                                      matrix_arg(interior, start.size(), "interior"));
           }),
           py::arg("q0"), py::arg("qf"), py::arg("duration"), py::arg("interior") = py::none())
      .def_static(
          "quintic_interior",
          [](const DoubleArray& q0, const DoubleArray& qf, int count) {
            return BSplineTrajectory::quintic_interior(vector_arg(q0, "q0"), vector_arg(qf, "qf"), count);
          },
          py::arg("q0"), py::arg("qf"), py::arg("count"),
          "The count x dof interior control points that reproduce the quintic move.")
      .def_property_readonly("interior", &BSplineTrajectory::interior,
                             "Interior control points, k x dof [rad or m].")
      .def_property_readonly("interior_count", &BSplineTrajectory::interior_count)
      .def(
          "set_interior",
          [](BSplineTrajectory& t, const DoubleArray& points) {
            t.set_interior(matrix_arg(points, t.dof(), "interior"));
          },
          py::arg("points"), "Replaces the interior control points (same k x dof shape).")
      .def("__repr__", [](const BSplineTrajectory& t) {
        return describe(t, "BSplineTrajectory", ", interior_count=" + std::to_string(t.interior_count()));
      });

  py::class_<SCurveTrajectory, Trajectory>(
      m, "SCurveTrajectory",
      "Jerk-limited (double-S) rest-to-rest move, joints synchronized; minimum time unless a longer "
      "duration is given.")
      .def(py::init([](const DoubleArray& q0, const DoubleArray& qf, const DoubleArray& qd_max,
                       const DoubleArray& qdd_max, const DoubleArray& jerk_max,
                       std::optional<double> duration) {
             const Eigen::VectorXd a = vector_arg(q0, "q0"), b = vector_arg(qf, "qf");
             const Eigen::VectorXd v = vector_arg(qd_max, "qd_max");
             const Eigen::VectorXd acc = vector_arg(qdd_max, "qdd_max");
             const Eigen::VectorXd j = vector_arg(jerk_max, "jerk_max");
             return duration ? SCurveTrajectory(a, b, v, acc, j, *duration) : SCurveTrajectory(a, b, v, acc, j);
           }),
           py::arg("q0"), py::arg("qf"), py::arg("qd_max"), py::arg("qdd_max"), py::arg("jerk_max"),
           py::arg("duration") = py::none())
      .def_property_readonly("minimum_duration", &SCurveTrajectory::minimum_duration,
                             "Shortest duration the limits allow [s].")
      .def("__repr__", [](const SCurveTrajectory& t) {
        return describe(t, "SCurveTrajectory", ", minimum_duration=" + format_value(t.minimum_duration()) + " s");
      });

  py::class_<ShapedTrajectory, Trajectory>(
      m, "ShapedTrajectory",
      "Input shaping of a base trajectory for one mode (frequency, damping): shaper 'zvd' or 'ei' "
      "(extra-insensitive, 5 % vibration at the design frequency, at most 5 % over about 0.8 to 1.2 times it).")
      .def(py::init([](const Trajectory& base, double frequency_hz, double damping_ratio, const std::string& shaper) {
             return ShapedTrajectory(base, frequency_hz, damping_ratio, shaper_from_string(shaper));
           }),
           py::arg("base"), py::arg("frequency_hz"), py::arg("damping_ratio"), py::arg("shaper") = "zvd")
      .def_property_readonly("shaper", [](const ShapedTrajectory& t) { return to_string(t.shaper()); })
      .def_property_readonly("amplitudes", &ShapedTrajectory::amplitudes, "Impulse amplitudes (sum 1).")
      .def_property_readonly("impulse_times", &ShapedTrajectory::impulse_times, "Impulse times [s].")
      .def_property_readonly("depth", &ShapedTrajectory::depth, "shapers in this reference, itself included (at most 4)")
      .def("__repr__", [](const ShapedTrajectory& t) {
        const auto& a = t.amplitudes();
        return describe(t, "ShapedTrajectory", ", shaper=" + to_string(t.shaper()) + ", amplitudes=[" +
                                                   format_value(a[0]) + ", " + format_value(a[1]) + ", " +
                                                   format_value(a[2]) + "]");
      });

  py::class_<LimitViolation>(m, "LimitViolation", "A joint limit a trajectory exceeds.")
      .def_readonly("joint", &LimitViolation::joint, "Joint index (0-based).")
      .def_readonly("time", &LimitViolation::time, "First sample time beyond the limit [s].")
      .def_readonly("quantity", &LimitViolation::quantity, "'q', 'qd', 'qdd' or 'jerk'.")
      .def_readonly("value", &LimitViolation::value, "Sampled value there.")
      .def_readonly("limit", &LimitViolation::limit, "The bound it crosses (signed).")
      .def("__repr__", &describe_violation);

  m.def(
      "check_limits",
      [](const Trajectory& traj, const PyRobot& robot, double dt) {
        return check_limits(traj, robot.model().limits(), dt);
      },
      py::arg("trajectory"), py::arg("limits"), py::arg("dt"));
  m.def(
      "check_limits",
      [](const Trajectory& traj, const py::dict& limits, double dt) {
        return check_limits(traj, limits_from_dict(limits, traj.dof()), dt);
      },
      py::arg("trajectory"), py::arg("limits"), py::arg("dt"),
      "First violation per joint and quantity (q, qd, qdd, jerk) sampling every dt [s]; limits is a "
      "Robot or a dict of arrays q_min, q_max, qd_max, qdd_max, jerk_max (missing = unlimited; "
      "tau_max is accepted, as in Robot.limits, and not checked: a trajectory has no torque).");
}

}  // namespace psofnn::python
