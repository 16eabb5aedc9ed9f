#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "expose.hpp"
#include "interrupt.hpp"
#include "psofnn/io/robot_file.hpp"
#include "psofnn/io/yaml.hpp"
#include "python_node.hpp"
#include "robot_binding.hpp"

namespace py = pybind11;

namespace psofnn::python {

namespace {

// A stack of k joint vectors (k x n); a 1-D input is one state.
struct JointBatch {
  RowMatrix rows;
  bool batched = false;
};

JointBatch joint_batch(const DoubleArray& array, int n, const std::string& name) {
  JointBatch batch;
  if (array.ndim() == 1) {
    batch.rows.resize(1, array.shape(0));
  } else if (array.ndim() == 2) {
    batch.batched = true;
    batch.rows.resize(array.shape(0), array.shape(1));
  } else {
    throw InvalidInputError(name + ": expected a 1-D array of " + std::to_string(n) + " values or a k x " +
                            std::to_string(n) + " array, got " + std::to_string(array.ndim()) + " dimensions");
  }
  if (batch.rows.cols() != n) {
    throw InvalidInputError(name + ": expected " + std::to_string(n) + " values per state, got " +
                            std::to_string(batch.rows.cols()));
  }
  std::copy(array.data(), array.data() + array.size(), batch.rows.data());
  if (batch.batched) {
    require_finite(batch.rows, name);
  } else {
    require_finite(batch.rows.row(0).transpose(), name);
  }
  return batch;
}

void require_same_count(const JointBatch& a, const JointBatch& b, const std::string& name) {
  if (a.batched != b.batched || a.rows.rows() != b.rows.rows()) {
    throw InvalidInputError(name + ": must have the same shape as q (" + std::to_string(a.rows.rows()) + " states)");
  }
}

//! A result extent that is the robot's number of joints.
constexpr Eigen::Index kDof = -1;

template <std::size_t>
using ArrayArg = const DoubleArray&;

// Robot.<name>(<args>): query(robot, state...) at one state (1-D arrays) or at every row of k x dof
// arrays of one shape, each result r x c as stack() lays it out (kDof: the robot's dof).
template <typename Query, std::size_t... I>
void def_query(py::class_<PyRobot>& c, const char* name, const std::array<const char*, sizeof...(I)>& args,
               std::pair<Eigen::Index, Eigen::Index> extents, Query query, const char* doc, std::index_sequence<I...>) {
  c.def(
      name,
      [args, extents, query](PyRobot& robot, ArrayArg<I>... arrays) {
        const int n = robot.model().dof();
        const std::array<JointBatch, sizeof...(I)> b{joint_batch(arrays, n, args[I])...};
        for (std::size_t i = 1; i < b.size(); ++i) require_same_count(b[0], b[i], args[i]);
        const auto extent = [n](Eigen::Index e) { return e == kDof ? n : e; };
        return stack(b[0].rows.rows(), b[0].batched, extent(extents.first), extent(extents.second),
                     [&](Eigen::Index k) -> decltype(auto) { return query(robot, b[I].rows.row(k).transpose()...); });
      },
      py::arg(args[I])..., doc);
}

template <std::size_t N, typename Query>
void def_query(py::class_<PyRobot>& c, const char* name, const char* const (&args)[N],
               std::pair<Eigen::Index, Eigen::Index> extents, Query query, const char* doc) {
  std::array<const char*, N> names;
  std::copy(std::begin(args), std::end(args), names.begin());
  def_query(c, name, names, extents, query, doc, std::make_index_sequence<N>());
}

// A dict is the robot file's content, read by the robot file reader.
RobotModel from_dict(const py::dict& d, std::vector<std::string>& dropped) {
  return io::located("robot dict", [&] { return io::read_robot(to_key(d, ""), "", &dropped); });
}

// {name: the per-joint array of that limit} for every limit, in Robot.limits' order.
py::dict limits_dict(const RobotModel& m) {
  py::dict d;
  for (const auto& [name, field] : kLimitFields) d[name] = Eigen::VectorXd(m.limit(field));
  return d;
}

const Field<JointSprings, VectorJ> kSpringFields[] = {{"stiffness", &JointSprings::stiffness},
                                                      {"damping", &JointSprings::damping},
                                                      {"rotor_inertia", &JointSprings::rotor_inertia}};

const Field<JointFlexibility, double> kFlexibilityFields[] = {{"stiffness", &JointFlexibility::stiffness},
                                                              {"damping", &JointFlexibility::damping},
                                                              {"rotor_inertia", &JointFlexibility::rotor_inertia}};

// The names of a field table, comma-separated, as a TypeError for an unknown keyword lists them.
template <typename Part, std::size_t N>
std::string field_names(const Field<Part, double> (&fields)[N]) {
  std::string names;
  for (const auto& f : fields) names += std::string(names.empty() ? "" : ", ") + f.first;
  return names;
}

[[noreturn]] void unexpected_keyword(const std::string& name, const std::string& known) {
  throw py::type_error("unexpected keyword argument '" + name + "' (known: " + known + ")");
}

// Each joint's `Part` (its flexibility or limits) with the keywords' fields replaced: a number stands for
// every joint, an array holds one value per joint; the robot's values stay where a keyword is absent.
// Another keyword is a TypeError naming it; the model's checks name the joint and the field.
template <typename Part, std::size_t N>
std::vector<Part> replaced(const RobotModel& model, Part LinkSpec::*part, const Field<Part, double> (&fields)[N],
                           const py::kwargs& kwargs) {
  std::vector<Part> parts;
  for (const LinkSpec& link : model.links()) parts.push_back(link.*part);
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::cast<std::string>(key);
    const auto field = std::find_if(std::begin(fields), std::end(fields),
                                    [&](const auto& f) { return name == f.first; });
    if (field == std::end(fields)) unexpected_keyword(name, field_names(fields));
    const int n = model.dof();
    const VectorJ values = py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value)
                               ? VectorJ(VectorJ::Constant(n, py::cast<double>(value)))
                               : joint_vector(py::cast<DoubleArray>(value), n, name);
    for (int j = 0; j < n; ++j) parts[j].*(field->second) = values[j];
  }
  return parts;
}

// The model with from_urdf's overlay keywords applied (flexibility and limit fields, as
// with_flexibility and with_limits take them); another keyword is a TypeError naming it.
RobotModel overlaid(const RobotModel& model, const py::kwargs& kwargs) {
  py::kwargs flexibility, limits;
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::cast<std::string>(key);
    const auto named = [&](const auto& f) { return name == f.first; };
    if (std::any_of(std::begin(kFlexibilityFields), std::end(kFlexibilityFields), named)) {
      flexibility[key] = value;
    } else if (std::any_of(std::begin(kLimitFields), std::end(kLimitFields), named)) {
      limits[key] = value;
    } else {
      unexpected_keyword(name, field_names(kFlexibilityFields) + ", " + field_names(kLimitFields));
    }
  }
  const RobotModel flexible =
      flexibility.empty() ? model
                          : model.with_flexibility(replaced(model, &LinkSpec::flexibility, kFlexibilityFields, flexibility));
  return limits.empty() ? flexible : flexible.with_limits(replaced(flexible, &LinkSpec::limits, kLimitFields, limits));
}

// "the chain from 'base' to 'tip'", as the ModelWarning names it.
std::string chain_between(const std::string& base, const std::string& tip) {
  return "the chain from '" + io::printable(base) + "' to '" + io::printable(tip) + "'";
}

// The ModelWarning naming the links a URDF import left out of `chain`, if any.
void warn_dropped(const std::string& source, const std::string& chain, const std::vector<std::string>& dropped) {
  if (dropped.empty()) return;
  std::string names;
  for (const std::string& name : dropped) names += (names.empty() ? "'" : ", '") + io::printable(name) + "'";
  const bool one = dropped.size() == 1;
  warn("ModelWarning", io::printable(source) + ": " + std::to_string(dropped.size()) + (one ? " link" : " links") +
                           " branching off " + chain +
                           (one ? " is left out with its mass: " : " are left out with their mass: ") + names);
}

}  // namespace

void expose_robot(py::module_& m) {
  py::class_<PyRobot> robot(m, "Robot", R"doc(
A serial manipulator: geometry (a KDL chain), link inertias, joint limits and optional joint
flexibility, with kinematics (KDL) and dynamics (RNEA/CRBA) queries. Immutable; build it with
Robot.from_yaml, Robot.from_dict, Robot.from_urdf or a preset from psofnn.robots. Every query takes
one state (1-D arrays) or a batch (k x dof arrays, one state per row) and returns numpy arrays.
)doc");
  robot
      .def_static(
          "from_yaml",
          [](const Path& path) {
            std::vector<std::string> dropped;
            RobotModel model = io::load_robot(path_string(path), &dropped);
            warn_dropped(path_string(path), "the URDF chain", dropped);
            return PyRobot(std::move(model));
          },
          py::arg("path"),
          "Robot file (YAML: DH rows, joint frames or a URDF reference with overlays; docs/file-formats.md). "
          "A URDF it refers to is found relative to the file.")
      .def_static(
          "from_yaml_string",
          [](const std::string& text) {
            std::vector<std::string> dropped;
            RobotModel model = io::parse_robot(text, "<string>", "", &dropped);
            warn_dropped("<string>", "the URDF chain", dropped);
            return PyRobot(std::move(model));
          },
          py::arg("text"), "Robot file content as a YAML string (a URDF reference relative to the working directory).")
      .def_static(
          "from_dict",
          [](const py::dict& d) {
            std::vector<std::string> dropped;
            RobotModel model = from_dict(d, dropped);
            warn_dropped("robot dict", "the URDF chain", dropped);
            return PyRobot(std::move(model));
          },
          py::arg("d"),
                  "Robot from a dict with the robot file's keys (lists or numpy arrays).")
      .def_static(
          "from_urdf",
          [](const Path& path, const std::string& base, const std::string& tip, const py::kwargs& overlays) {
            std::vector<std::string> dropped;
            const RobotModel model = io::load_urdf(path_string(path), base, tip, &dropped);
            warn_dropped(path_string(path), chain_between(base, tip), dropped);
            return PyRobot(overlaid(model, overlays));
          },
          py::arg("path"), py::arg("base"), py::arg("tip"),
          "Chain from link `base` to link `tip` of a URDF file; fixed joints are merged into their parent. "
          "Links branching off the chain are left out with their mass, with a ModelWarning naming them. "
          "Keywords overlay what the URDF lacks, as with_flexibility and with_limits take them: stiffness, "
          "damping, rotor_inertia, q_min, q_max, qd_max, qdd_max, jerk_max, tau_max.")
      .def_static(
          "from_urdf_string",
          [](const std::string& xml, const std::string& base, const std::string& tip) {
            std::vector<std::string> dropped;
            RobotModel model = io::parse_urdf(xml, base, tip, "<string>", &dropped);
            warn_dropped("<string>", chain_between(base, tip), dropped);
            return PyRobot(std::move(model));
          },
          py::arg("xml"), py::arg("base"), py::arg("tip"))
      .def_property_readonly("dof", [](const PyRobot& r) { return r.model().dof(); }, "Number of joints.")
      .def_property_readonly("name", [](const PyRobot& r) { return r.model().name(); })
      .def_property_readonly("gravity", [](const PyRobot& r) { return Eigen::Vector3d(r.model().gravity()); },
                             "Gravity in the base frame [m/s^2].")
      .def_property_readonly("tool", [](const PyRobot& r) { return Eigen::Vector3d(r.model().tool()); },
                             "Tool point in the last link frame [m].")
      .def_property_readonly("is_flexible", [](const PyRobot& r) { return r.model().is_flexible(); })
      .def_property_readonly("limits", [](const PyRobot& r) { return limits_dict(r.model()); },
                             "Per-joint limits: dict of arrays q_min, q_max, qd_max, qdd_max, jerk_max, tau_max.")
      .def_property_readonly("flexibility",
                             [](const PyRobot& r) { return fields_dict(r.model().springs(), kSpringFields); },
                             "Per-joint stiffness [N m/rad], damping [N m s/rad], rotor_inertia [kg m^2].")
      .def_property_readonly("link_names", [](const PyRobot& r) {
        std::vector<std::string> names;
        for (const auto& l : r.model().links()) names.push_back(l.name);
        return names;
      })
      .def("to_yaml", [](const PyRobot& r) { return io::robot_to_yaml(r.model()); }, "Robot file text that from_yaml_string reads back to the same robot, bit for bit (DH rows for "
           "a DH robot, joint frames for any other).")
      .def("with_payload", [](const PyRobot& r, double mass) { return PyRobot(r.model().with_tool_payload(mass)); },
           py::arg("mass"), "A copy with a point mass [kg] at the tool point.")
      .def("rigid", [](const PyRobot& r) { return PyRobot(r.model().rigid()); }, "A copy without joint flexibility.")
      .def(
          "with_flexibility",
          [](const PyRobot& r, const py::kwargs& kwargs) {
            return PyRobot(r.model().with_flexibility(
                replaced(r.model(), &LinkSpec::flexibility, kFlexibilityFields, kwargs)));
          },
          "A copy with joint flexibility replaced: stiffness [N m/rad], damping [N m s/rad], rotor_inertia "
          "[kg m^2], each a number for every joint or one value per joint (absent: the robot's). A stiffness of "
          "0 makes a joint rigid; a flexible joint needs a rotor inertia > 0.")
      .def(
          "with_limits",
          [](const PyRobot& r, const py::kwargs& kwargs) {
            return PyRobot(r.model().with_limits(replaced(r.model(), &LinkSpec::limits, kLimitFields, kwargs)));
          },
          "A copy with joint limits replaced: q_min, q_max, qd_max, qdd_max, jerk_max, tau_max, each a number "
          "for every joint or one value per joint (absent: the robot's; inf: unlimited).")
      .def(
          "link_pose",
          [](PyRobot& r, const DoubleArray& q, int i) {
            return Eigen::Matrix4d(r.kinematics().link_pose(joint_vector(q, r.model().dof(), "q"), i).matrix());
          },
          py::arg("q"), py::arg("i"), "Pose of link frame i (0 = base, dof = last link) in the base frame.")
      .def(
          "ik",
          [](PyRobot& r, const Eigen::Matrix4d& pose, const DoubleArray& q_init, py::object position_only,
             int max_attempts, std::uint64_t seed) {
            IkOptions options;
            options.position_only = position_only.is_none() ? r.model().dof() < 6 : position_only.cast<bool>();
            options.max_attempts = max_attempts;
            options.seed = seed;
            options.before_attempt = [](int) { check_signals(); };
            const VectorJ q0 = joint_vector(q_init, r.model().dof(), "q_init");
            return Eigen::VectorXd(r.kinematics().inverse(to_isometry(pose, "pose"), q0, options));
          },
          py::arg("pose"), py::arg("q_init"), py::arg("position_only") = py::none(), py::arg("max_attempts") = 20,
          py::arg("seed") = 0,
          "Joint values (within the limits) placing the tool at `pose` (4x4). position_only defaults to "
          "dof < 6. Raises RuntimeError when no solution is found after max_attempts seeded restarts; Ctrl-C "
          "stops the search between two attempts (KeyboardInterrupt).")
      .def(
          "kinetic_energy",
          [](PyRobot& r, const DoubleArray& q, const DoubleArray& qd) {
            const int n = r.model().dof();
            return r.dynamics().kinetic_energy(joint_vector(q, n, "q"), joint_vector(qd, n, "qd"));
          },
          py::arg("q"), py::arg("qd"), "1/2 qd' M(q) qd [J].")
      .def(
          "potential_energy",
          [](PyRobot& r, const DoubleArray& q) {
            return r.dynamics().potential_energy(joint_vector(q, r.model().dof(), "q"));
          },
          py::arg("q"), "Gravitational potential energy, zero at the base [J].")
      .def("describe", [](const PyRobot& r) { return r.model().describe(); })
      .def("__repr__", [](const PyRobot& r) {
        const RobotModel& m = r.model();
        return "Robot(name='" + m.name() + "', dof=" + std::to_string(m.dof()) +
               (m.is_flexible() ? ", flexible" : ", rigid") + ")";
      });
  def_query(robot, "fk", {"q"}, {4, 4},
            [](PyRobot& r, const auto& q) -> decltype(auto) { return r.kinematics().tool_pose(q).matrix(); },
            "Tool pose in the base frame: 4x4 (or k x 4 x 4).");
  def_query(robot, "link_positions", {"q"}, {kDof, 3},
            [](PyRobot& r, const auto& q) -> decltype(auto) { return r.kinematics().compute_link_positions(q); },
            "Origins of link frames 1..dof (the distal link ends) in the base frame: dof x 3 [m].");
  def_query(robot, "jacobian", {"q"}, {6, kDof},
            [](PyRobot& r, const auto& q) -> decltype(auto) { return r.kinematics().compute_jacobian(q); },
            "Geometric Jacobian of the tool point in the base frame, rows (v; omega): 6 x dof.");
  def_query(robot, "inverse_dynamics", {"q", "qd", "qdd"}, {kDof, 0},
            [](PyRobot& r, const auto&... s) -> decltype(auto) { return r.dynamics().inverse_dynamics(s...); },
            "tau = M(q) qdd + C(q, qd) qd + g(q) (RNEA) [N m].");
  def_query(robot, "mass_matrix", {"q"}, {kDof, kDof},
            [](PyRobot& r, const auto& q) -> decltype(auto) { return r.dynamics().mass_matrix(q); },
            "Joint-space mass matrix M(q) (CRBA): dof x dof [kg m^2].");
  def_query(robot, "gravity_torques", {"q"}, {kDof, 0},
            [](PyRobot& r, const auto& q) -> decltype(auto) { return r.dynamics().gravity_torques(q); }, "g(q) [N m].");
  def_query(robot, "nonlinear_effects", {"q", "qd"}, {kDof, 0},
            [](PyRobot& r, const auto&... s) -> decltype(auto) { return r.dynamics().nonlinear_effects(s...); },
            "C(q, qd) qd + g(q) [N m].");
  def_query(robot, "forward_dynamics", {"q", "qd", "tau"}, {kDof, 0},
            [](PyRobot& r, const auto&... s) -> decltype(auto) { return r.dynamics().forward_dynamics(s...); },
            "qdd = M^-1 (tau - C qd - g) [rad/s^2].");
}

}  // namespace psofnn::python
