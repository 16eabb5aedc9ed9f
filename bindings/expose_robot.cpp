#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>

#include "expose.hpp"
#include "interrupt.hpp"
#include "psofnn/io/robot_file.hpp"
#include "python_node.hpp"
#include "robot_binding.hpp"

namespace py = pybind11;

namespace psofnn::python {

namespace {

// A stack of k joint vectors (k x n); a 1-D input is one state.
struct JointBatch {
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows;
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

// Applies f to every state and writes the results (r x c each; c = 0: a vector of r) straight
// into one array: k x result, or just the result for a single state. k may be 0.
template <typename F>
py::array stack(const JointBatch& q, Eigen::Index r, Eigen::Index c, F&& f) {
  const Eigen::Index k_states = q.rows.rows();
  std::vector<py::ssize_t> shape;
  if (q.batched) shape.push_back(static_cast<py::ssize_t>(k_states));
  shape.push_back(static_cast<py::ssize_t>(r));
  if (c > 0) shape.push_back(static_cast<py::ssize_t>(c));
  py::array_t<double> result(shape);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  double* dst = result.mutable_data();
  const Eigen::Index size = r * std::max<Eigen::Index>(c, 1);
  for (Eigen::Index k = 0; k < k_states; ++k) Eigen::Map<RowMajor>(dst + k * size, r, std::max<Eigen::Index>(c, 1)) = f(k);
  return std::move(result);
}

// A dict is the robot file's content, read by the robot file reader.
RobotModel from_dict(const py::dict& d) {
  return io::located("robot dict", [&] { return io::read_robot(to_key(d, "")); });
}

py::dict limits_dict(const RobotModel& m) {
  const int n = m.dof();
  Eigen::VectorXd q_min(n), q_max(n), qd(n), qdd(n), jerk(n), tau(n);
  for (int i = 0; i < n; ++i) {
    const JointLimits& l = m.links()[i].limits;
    q_min(i) = l.q_min;
    q_max(i) = l.q_max;
    qd(i) = l.qd_max;
    qdd(i) = l.qdd_max;
    jerk(i) = l.jerk_max;
    tau(i) = l.tau_max;
  }
  py::dict d;
  d["q_min"] = q_min;
  d["q_max"] = q_max;
  d["qd_max"] = qd;
  d["qdd_max"] = qdd;
  d["jerk_max"] = jerk;
  d["tau_max"] = tau;
  return d;
}

py::dict flexibility_dict(const RobotModel& m) {
  const int n = m.dof();
  Eigen::VectorXd k(n), d(n), b(n);
  for (int i = 0; i < n; ++i) {
    const JointFlexibility& f = m.links()[i].flexibility;
    k(i) = f.stiffness;
    d(i) = f.damping;
    b(i) = f.rotor_inertia;
  }
  py::dict out;
  out["stiffness"] = k;
  out["damping"] = d;
  out["rotor_inertia"] = b;
  return out;
}

}  // namespace

VectorJ joint_vector(const DoubleArray& array, int n, const std::string& name) {
  if (array.ndim() != 1) {
    throw InvalidInputError(name + ": expected a 1-D array of " + std::to_string(n) + " values, got " +
                            std::to_string(array.ndim()) + " dimensions");
  }
  require_size(array.shape(0), n, name);
  VectorJ v(n);
  std::copy(array.data(), array.data() + n, v.data());
  require_finite(v, name);
  return v;
}

void expose_robot(py::module_& m) {
  py::class_<PyRobot> robot(m, "Robot", R"doc(
A serial manipulator: geometry (a KDL chain), link inertias, joint limits and optional joint
flexibility, with kinematics (KDL) and dynamics (RNEA/CRBA) queries. Immutable; build it with
Robot.from_yaml, Robot.from_dict, Robot.from_urdf or a preset from psofnn.robots. Every query takes
one state (1-D arrays) or a batch (k x dof arrays, one state per row) and returns numpy arrays.
)doc");
  robot
      .def_static("from_yaml", [](const std::string& path) { return PyRobot(io::load_robot(path)); },
                  py::arg("path"), "Robot file (YAML, docs/design.md §4 keys).")
      .def_static("from_yaml_string",
                  [](const std::string& text) { return PyRobot(io::parse_robot(text)); },
                  py::arg("text"), "Robot file content as a YAML string.")
      .def_static("from_dict", [](const py::dict& d) { return PyRobot(from_dict(d)); }, py::arg("d"),
                  "Robot from a dict with the robot file's keys (lists or numpy arrays).")
      .def_static(
          "from_urdf",
          [](const std::string& path, const std::string& base, const std::string& tip) {
            return PyRobot(io::load_urdf(path, base, tip));
          },
          py::arg("path"), py::arg("base"), py::arg("tip"),
          "Chain from link `base` to link `tip` of a URDF file; fixed joints are merged into their parent.")
      .def_static(
          "from_urdf_string",
          [](const std::string& xml, const std::string& base, const std::string& tip) {
            return PyRobot(io::parse_urdf(xml, base, tip));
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
      .def_property_readonly("flexibility", [](const PyRobot& r) { return flexibility_dict(r.model()); },
                             "Per-joint stiffness [N m/rad], damping [N m s/rad], rotor_inertia [kg m^2].")
      .def_property_readonly("link_names", [](const PyRobot& r) {
        std::vector<std::string> names;
        for (const auto& l : r.model().links()) names.push_back(l.name);
        return names;
      })
      .def("to_yaml", [](const PyRobot& r) { return io::robot_to_yaml(r.model()); }, "Robot file text (DH robots).")
      .def("with_payload", [](const PyRobot& r, double mass) { return PyRobot(r.model().with_tool_payload(mass)); },
           py::arg("mass"), "A copy with a point mass [kg] at the tool point.")
      .def("rigid", [](const PyRobot& r) { return PyRobot(r.model().rigid()); }, "A copy without joint flexibility.")
      .def(
          "fk",
          [](PyRobot& r, const DoubleArray& q) {
            const JointBatch b = joint_batch(q, r.model().dof(), "q");
            return stack(b, 4, 4, [&](Eigen::Index k) -> decltype(auto) {
              return r.kinematics().tool_pose(b.rows.row(k).transpose()).matrix();
            });
          },
          py::arg("q"), "Tool pose in the base frame: 4x4 (or k x 4 x 4).")
      .def(
          "link_pose",
          [](PyRobot& r, const DoubleArray& q, int i) {
            return Eigen::Matrix4d(r.kinematics().link_pose(joint_vector(q, r.model().dof(), "q"), i).matrix());
          },
          py::arg("q"), py::arg("i"), "Pose of link frame i (0 = base, dof = last link) in the base frame.")
      .def(
          "link_positions",
          [](PyRobot& r, const DoubleArray& q) {
            const int n = r.model().dof();
            const JointBatch b = joint_batch(q, n, "q");
            return stack(b, n, 3, [&](Eigen::Index k) -> decltype(auto) {
              return r.kinematics().compute_link_positions(b.rows.row(k).transpose());
            });
          },
          py::arg("q"), "Origins of link frames 1..dof (the distal link ends) in the base frame: dof x 3 [m].")
      .def(
          "jacobian",
          [](PyRobot& r, const DoubleArray& q) {
            const int n = r.model().dof();
            const JointBatch b = joint_batch(q, n, "q");
            return stack(b, 6, n, [&](Eigen::Index k) -> decltype(auto) {
              return r.kinematics().compute_jacobian(b.rows.row(k).transpose());
            });
          },
          py::arg("q"), "Geometric Jacobian of the tool point in the base frame, rows (v; omega): 6 x dof.")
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
          "inverse_dynamics",
          [](PyRobot& r, const DoubleArray& q, const DoubleArray& qd, const DoubleArray& qdd) {
            const int n = r.model().dof();
            const JointBatch bq = joint_batch(q, n, "q"), bv = joint_batch(qd, n, "qd"), ba = joint_batch(qdd, n, "qdd");
            require_same_count(bq, bv, "qd");
            require_same_count(bq, ba, "qdd");
            return stack(bq, n, 0, [&](Eigen::Index k) -> decltype(auto) {
              return r.dynamics().inverse_dynamics(bq.rows.row(k).transpose(), bv.rows.row(k).transpose(),
                                                   ba.rows.row(k).transpose());
            });
          },
          py::arg("q"), py::arg("qd"), py::arg("qdd"), "tau = M(q) qdd + C(q, qd) qd + g(q) (RNEA) [N m].")
      .def(
          "mass_matrix",
          [](PyRobot& r, const DoubleArray& q) {
            const int n = r.model().dof();
            const JointBatch b = joint_batch(q, n, "q");
            return stack(b, n, n, [&](Eigen::Index k) -> decltype(auto) {
              return r.dynamics().mass_matrix(b.rows.row(k).transpose());
            });
          },
          py::arg("q"), "Joint-space mass matrix M(q) (CRBA): dof x dof [kg m^2].")
      .def(
          "gravity_torques",
          [](PyRobot& r, const DoubleArray& q) {
            const int n = r.model().dof();
            const JointBatch b = joint_batch(q, n, "q");
            return stack(b, n, 0, [&](Eigen::Index k) -> decltype(auto) {
              return r.dynamics().gravity_torques(b.rows.row(k).transpose());
            });
          },
          py::arg("q"), "g(q) [N m].")
      .def(
          "nonlinear_effects",
          [](PyRobot& r, const DoubleArray& q, const DoubleArray& qd) {
            const int n = r.model().dof();
            const JointBatch bq = joint_batch(q, n, "q"), bv = joint_batch(qd, n, "qd");
            require_same_count(bq, bv, "qd");
            return stack(bq, n, 0, [&](Eigen::Index k) -> decltype(auto) {
              return r.dynamics().nonlinear_effects(bq.rows.row(k).transpose(), bv.rows.row(k).transpose());
            });
          },
          py::arg("q"), py::arg("qd"), "C(q, qd) qd + g(q) [N m].")
      .def(
          "forward_dynamics",
          [](PyRobot& r, const DoubleArray& q, const DoubleArray& qd, const DoubleArray& tau) {
            const int n = r.model().dof();
            const JointBatch bq = joint_batch(q, n, "q"), bv = joint_batch(qd, n, "qd"), bt = joint_batch(tau, n, "tau");
            require_same_count(bq, bv, "qd");
            require_same_count(bq, bt, "tau");
            return stack(bq, n, 0, [&](Eigen::Index k) -> decltype(auto) {
              return r.dynamics().forward_dynamics(bq.rows.row(k).transpose(), bv.rows.row(k).transpose(),
                                                   bt.rows.row(k).transpose());
            });
          },
          py::arg("q"), py::arg("qd"), py::arg("tau"), "qdd = M^-1 (tau - C qd - g) [rad/s^2].")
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
}

}  // namespace psofnn::python
