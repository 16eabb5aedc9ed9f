#include "expose.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "psofnn core: robot model, dynamics, fuzzy neural network, adaptive PSO, control loop";
  m.attr("__version__") = PSOFNN_VERSION;
  psofnn::python::expose_common(m);
  psofnn::python::expose_fnn(m);
  psofnn::python::expose_pso(m);
  psofnn::python::expose_robot(m);
  psofnn::python::expose_trajectory(m);
  psofnn::python::expose_control(m);
  psofnn::python::expose_planner(m);
}
