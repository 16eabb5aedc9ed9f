#include <pybind11/eigen.h>

#include <sstream>

#include "expose.hpp"
#include "numpy.hpp"
#include "psofnn/io/fnn_file.hpp"
#include "psofnn/learning/fnn.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace psofnn::python {

namespace {

// y(x) for one input (1-D) or a k x inputs batch (one output row per input row).
py::array call(FuzzyNeuralNetwork& net, const DoubleArray& x) {
  if (x.ndim() == 1) return to_array(net.forward(Eigen::Map<const Eigen::VectorXd>(x.data(), x.shape(0))));
  if (x.ndim() != 2) {
    throw InvalidInputError("FuzzyNeuralNetwork(x): expected a 1-D input or a k x " + std::to_string(net.inputs()) +
                            " batch, got " + std::to_string(x.ndim()) + " dimensions");
  }
  require_size(x.shape(1), net.inputs(), "FuzzyNeuralNetwork(x) columns");
  const Eigen::Map<const RowMatrix> rows = rows_of(x);
  return stack(rows.rows(), true, net.outputs(), 0,
               [&](Eigen::Index s) -> decltype(auto) { return net.forward(rows.row(s).transpose()); });
}

std::string describe(const FuzzyNeuralNetwork& net) {
  std::ostringstream out;
  out << "FuzzyNeuralNetwork(inputs=" << net.inputs() << ", rules=" << net.rules() << ", outputs=" << net.outputs()
      << ", parameters=" << net.parameter_count() << ", width_floor=" << format_value(net.width_floor()) << ")";
  return out.str();
}

}  // namespace

void expose_fnn(py::module_& m) {
  py::class_<LearningRule>(m, "LearningRule", R"doc(
What keeps online learning bounded: leakage (sigma-modification towards the parameters last set),
a normalized rate (step rate / (1 + |g|^2)) and a dead zone on the output error. Keywords set the
fields, e.g. LearningRule(leakage=0.01, normalized=True, dead_zone=0.0).
)doc")
      .def(py::init([](double leakage, bool normalized, double dead_zone, bool memberships) {
             LearningRule r;
             r.leakage = leakage;
             r.normalized = normalized;
             r.dead_zone = dead_zone;
             r.memberships = memberships;
             r.validate("LearningRule");
             return r;
           }),
           "leakage"_a = 0.0, "normalized"_a = false, "dead_zone"_a = 0.0, "memberships"_a = true)
      .def_readwrite("memberships", &LearningRule::memberships, "steps move centres and widths too")
      .def_readwrite("leakage", &LearningRule::leakage)
      .def_readwrite("normalized", &LearningRule::normalized)
      .def_readwrite("dead_zone", &LearningRule::dead_zone)
      .def("__repr__", [](const LearningRule& r) {
        return "LearningRule(leakage=" + format_value(r.leakage) + ", normalized=" + (r.normalized ? "True" : "False") +
               ", dead_zone=" + format_value(r.dead_zone) + ", memberships=" + (r.memberships ? "True" : "False") + ")";
      });

  py::class_<FuzzyNeuralNetwork>(m, "FuzzyNeuralNetwork", R"doc(
The paper's five-layer fuzzy neural network: N inputs, M rules, K outputs.

y_k(x) = sum_j w_jk O_j(x), O_j the normalized product of Gaussian memberships
exp(-((x_i - a_ij) / sigma_ij)^2). Parameters are one flat array: centres (N x M, rule-major),
widths (same layout), weights (M x K, rule-major).)doc")
      .def(py::init<int, int, int, std::uint64_t>(), "inputs"_a, "rules"_a, "outputs"_a, "seed"_a = 0)
      .def_property_readonly("inputs", &FuzzyNeuralNetwork::inputs)
      .def_property_readonly("rules", &FuzzyNeuralNetwork::rules)
      .def_property_readonly("outputs", &FuzzyNeuralNetwork::outputs)
      .def_property_readonly("parameter_count", &FuzzyNeuralNetwork::parameter_count)
      .def_property_readonly("seed", &FuzzyNeuralNetwork::seed)
      .def("__call__", &call, "x"_a, "y(x) for a 1-D input, or a k x outputs array for a k x inputs batch.")
      .def_property_readonly(
          "parameters", [](const FuzzyNeuralNetwork& n) { return Eigen::VectorXd(n.parameters()); },
          "Flat parameters (a copy): centres, widths, weights.")
      .def("set_parameters", &FuzzyNeuralNetwork::set_parameters, "p"_a)
      .def(
          "gradient",
          [](FuzzyNeuralNetwork& n, const Eigen::VectorXd& x, const Eigen::VectorXd& target) {
            return Eigen::VectorXd(n.gradient(x, target));
          },
          "x"_a, "target"_a, "dE/dp of E = 1/2 |y(x) - target|^2, in the layout of parameters.")
      .def("train_step", &FuzzyNeuralNetwork::train_step, "x"_a, "target"_a, "learning_rate"_a,
           "One gradient-descent step; returns E before the step.")
      .def("train_with_output_error", &FuzzyNeuralNetwork::train_with_output_error, "x"_a, "output_error"_a,
           "learning_rate"_a, "A step with dE/dy given directly (feedback-error learning).")
      .def("initialize_from_ranges", &FuzzyNeuralNetwork::initialize_from_ranges, "lower"_a, "upper"_a)
      .def_property("width_floor", &FuzzyNeuralNetwork::width_floor, &FuzzyNeuralNetwork::set_width_floor)
      .def_property_readonly("centres", [](const FuzzyNeuralNetwork& n) { return Eigen::MatrixXd(n.centres()); },
                             "Centres a_ij, inputs x rules.")
      .def_property_readonly("widths", [](const FuzzyNeuralNetwork& n) { return Eigen::MatrixXd(n.widths()); },
                             "Widths sigma_ij, inputs x rules.")
      .def_property_readonly("weights", [](const FuzzyNeuralNetwork& n) { return Eigen::MatrixXd(n.weights()); },
                             "Weights w_jk, outputs x rules.")
      .def_property("learning_rule", &FuzzyNeuralNetwork::learning_rule, &FuzzyNeuralNetwork::set_learning_rule)
      .def("set_learning_bounds", &FuzzyNeuralNetwork::set_learning_bounds, "lower"_a, "upper"_a,
           "box every training step projects the parameters onto")
      .def_property_readonly("learning_lower", &FuzzyNeuralNetwork::learning_lower)
      .def_property_readonly("learning_upper", &FuzzyNeuralNetwork::learning_upper)
      .def("to_yaml", [](const FuzzyNeuralNetwork& n) { return io::fnn_to_yaml(n); })
      .def_static("from_yaml", [](const std::string& text) { return io::parse_fnn(text); }, "text"_a)
      .def("__copy__", [](const FuzzyNeuralNetwork& n) { return FuzzyNeuralNetwork(n); })
      .def("__deepcopy__", [](const FuzzyNeuralNetwork& n, py::dict) { return FuzzyNeuralNetwork(n); }, "memo"_a)
      .def("__repr__", &describe);
}

}  // namespace psofnn::python
