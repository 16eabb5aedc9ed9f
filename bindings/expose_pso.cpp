#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <chrono>
#include <sstream>

#include "expose.hpp"
#include "interrupt.hpp"
#include "numpy.hpp"
#include "search_record.hpp"
#include "psofnn/learning/objectives.hpp"
#include "psofnn/learning/pso.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace psofnn::python {

namespace {

// f(x) for a point (a float) or for the rows of a k x d array (k costs).
py::object evaluate(const BenchmarkFunction& f, const DoubleArray& x) {
  const std::string where = "BenchmarkFunction(" + f.name() + ")";
  if (x.ndim() == 1) {
    const Eigen::Map<const Eigen::VectorXd> point(x.data(), x.shape(0));
    f.check_dimension(point.size());
    require_finite(point, where + " x");
    return py::float_(f(point));
  }
  if (x.ndim() != 2) throw InvalidInputError(where + ": expected a 1-D point or a k x d array of points");
  const Eigen::Map<const RowMatrix> rows = rows_of(x);
  f.check_dimension(rows.cols());
  require_finite(rows, where + " x");
  return stack(rows.rows(), true, 0, 0, [&](Eigen::Index i) { return f(rows.row(i).transpose()); });
}

std::string describe(const BenchmarkFunction& f) {
  std::string out = "BenchmarkFunction('" + f.name() + "'";
  if (f.shift().size() != 0) out += ", shift of " + std::to_string(f.shift().size()) + " values";
  if (f.rotation().size() != 0) out += ", rotated";
  return out + ")";
}

BenchmarkKind kind_named(const std::string& name) { return BenchmarkFunction::from_name(name).kind(); }

// The Python side of a run: the user's callback (None, or progress -> False to stop) and Ctrl-C.
// Without a callback the GIL is taken only every kSignalCheckIntervalMs, to look for a pending signal.
class PythonCallback {
 public:
  explicit PythonCallback(py::object callback) : callback_(std::move(callback)) {}

  bool operator()(const PsoProgress& progress) {
    const auto now = std::chrono::steady_clock::now();
    if (callback_.is_none() && now < next_signal_check_) return true;
    next_signal_check_ = now + std::chrono::milliseconds(kSignalCheckIntervalMs);
    py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (callback_.is_none()) return true;
    return !callback_(progress).is(py::bool_(false));
  }

 private:
  py::object callback_;
  std::chrono::steady_clock::time_point next_signal_check_{};
};

// The objective's result as a numpy array of real numbers: bool, integer or floating dtype. A
// complex cost or a string ("1") is an error rather than silently converted.
py::array real_result(const py::object& result, const std::string& expected) {
  const py::array values = py::array::ensure(result);
  if (!values) PyErr_Clear();
  const char kind = values ? values.dtype().kind() : 'O';
  if (kind != 'b' && kind != 'i' && kind != 'u' && kind != 'f') {
    throw InvalidInputError("AdaptivePso.minimize: the objective must return " + expected + " (real numbers), got " +
                            std::string(py::str(py::type::of(result).attr("__name__"))) +
                            (values ? " of dtype " + std::string(py::str(values.dtype())) : std::string()));
  }
  return values;
}

// A Python batch objective: one call with the particles x d positions, k costs back.
PsoBatchObjective batch_objective(const py::object& f) {
  return [&f](const Eigen::Ref<const Eigen::MatrixXd>& positions, Eigen::Ref<Eigen::VectorXd> costs) {
    py::array_t<double> x({positions.rows(), positions.cols()});
    Eigen::Map<RowMatrix>(x.mutable_data(), positions.rows(), positions.cols()) = positions;
    const std::string expected = "an array of " + std::to_string(costs.size()) + " costs";
    const DoubleArray result = DoubleArray::ensure(real_result(f(x), expected));
    if (!result) {
      PyErr_Clear();
      throw InvalidInputError("AdaptivePso.minimize: the batch objective must return " + expected);
    }
    if (result.ndim() != 1 || result.shape(0) != costs.size()) {
      std::ostringstream shape;
      for (py::ssize_t a = 0; a < result.ndim(); ++a) shape << (a ? ", " : "") << result.shape(a);
      throw InvalidInputError("AdaptivePso.minimize: the batch objective returned shape (" + shape.str() +
                              "), expected (" + std::to_string(costs.size()) + ",)" +
                              " (pass batch=False for a function of one point)");
    }
    costs = Eigen::Map<const Eigen::VectorXd>(result.data(), costs.size());
  };
}

// A Python function of one point, called for every particle in turn.
PsoBatchObjective scalar_objective(const py::object& f) {
  return [&f](const Eigen::Ref<const Eigen::MatrixXd>& positions, Eigen::Ref<Eigen::VectorXd> costs) {
    for (Eigen::Index i = 0; i < positions.rows(); ++i) {
      const Eigen::VectorXd point = positions.row(i).transpose();
      const py::array cost = real_result(f(to_array(point)), "one cost");
      if (cost.ndim() != 0 && cost.size() != 1) {
        throw InvalidInputError("AdaptivePso.minimize: the objective returned " + std::to_string(cost.size()) +
                                " values, expected one cost (pass batch=True for a function of all particles)");
      }
      costs[i] = py::float_(cost.attr("item")()).cast<double>();
    }
  };
}

PsoResult minimize(AdaptivePso& pso, const py::object& f, bool batch, const py::object& callback) {
  const ExclusiveUse busy(&pso, "AdaptivePso.minimize");
  PythonCallback progress(callback);
  const PsoCallback on_iteration = [&progress](const PsoProgress& p) { return progress(p); };
  if (py::isinstance<BenchmarkFunction>(f)) {
    const auto& function = f.cast<const BenchmarkFunction&>();
    function.check_dimension(pso.dimension());
    py::gil_scoped_release release;
    return pso.minimize([&function](const Eigen::Ref<const Eigen::VectorXd>& x, int) { return function(x); },
                        on_iteration);
  }
  if (!PyCallable_Check(f.ptr())) {
    throw py::type_error("AdaptivePso.minimize: the objective must be callable or a pf.benchmarks function");
  }
  return pso.minimize_batch(batch ? batch_objective(f) : scalar_objective(f), on_iteration);
}

AdaptivePso make_pso(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, int particles, int iterations,
                     const std::string& inertia, double w_max, double w_min, double c1, double c2, std::uint64_t seed,
                     int threads, std::optional<double> target, double velocity_clamp, const std::string& bounds,
                     int stall_iterations, double stall_tolerance) {
  PsoOptions o;
  o.particles = particles;
  o.iterations = iterations;
  o.inertia = inertia_rule_from_string(inertia);
  o.w_max = w_max;
  o.w_min = w_min;
  o.c1 = c1;
  o.c2 = c2;
  o.seed = seed;
  o.threads = threads;
  o.target = target;
  o.velocity_clamp = velocity_clamp;
  o.bounds = bound_handling_from_string(bounds);
  o.stall_iterations = stall_iterations;
  o.stall_tolerance = stall_tolerance;
  return AdaptivePso(lower, upper, o);
}

void expose_benchmarks(py::module_& m) {
  py::class_<BenchmarkFunction>(m, "BenchmarkFunction", R"doc(
A built-in test function evaluated in C++ (in parallel, without the GIL, when given to
AdaptivePso.minimize). Minimum 0 at its textbook minimum (the origin; Rosenbrock and Levy: ones;
Schwefel: 420.97...), or, with a shift and/or an orthogonal rotation, at x = shift (the textbook
function at rotation @ (x - shift) + its minimum). BenchmarkFunction.shifted_rotated(name,
dimension, seed) draws both from a seed.)doc")
      .def(py::init([](const std::string& name, std::optional<Eigen::VectorXd> shift,
                       std::optional<Eigen::MatrixXd> rotation) {
             return BenchmarkFunction::from_name(name, shift.value_or(Eigen::VectorXd()),
                                                 rotation.value_or(Eigen::MatrixXd()));
           }),
           "name"_a, "shift"_a = py::none(), "rotation"_a = py::none())
      .def_static(
          "shifted_rotated", [](const std::string& name, Eigen::Index dimension, std::uint64_t seed) {
            return BenchmarkFunction::shifted_rotated(kind_named(name), dimension, seed);
          },
          "name"_a, "dimension"_a, "seed"_a,
          "Instance `seed`: shift uniform in the central 80 % of the domain, rotation uniform over the orthogonal "
          "matrices.")
      .def_property_readonly_static("names", [](const py::object&) { return BenchmarkFunction::names(); })
      .def_property_readonly("name", &BenchmarkFunction::name)
      .def_property_readonly("shift", [](const BenchmarkFunction& f) -> py::object {
        if (f.shift().size() == 0) return py::none();
        return py::cast(Eigen::VectorXd(f.shift()));
      })
      .def_property_readonly("rotation", [](const BenchmarkFunction& f) -> py::object {
        if (f.rotation().size() == 0) return py::none();
        return py::cast(Eigen::MatrixXd(f.rotation()));
      })
      .def_property_readonly("domain", &BenchmarkFunction::domain, "The usual (lower, upper) per coordinate.")
      .def(
          "shifted", [](const BenchmarkFunction& f, const Eigen::VectorXd& shift) {
            return BenchmarkFunction(f.kind(), shift, f.rotation());
          },
          "shift"_a, "The same function with its minimum moved to shift.")
      .def("__call__", &evaluate, "x"_a, "f(x) for a point, or the k costs of a k x d array.")
      .def("__repr__", &describe);
  py::module_ benchmarks = m.def_submodule("benchmarks", "Built-in PSO test functions.");
  benchmarks.attr("BenchmarkFunction") = m.attr("BenchmarkFunction");
  for (const std::string& name : BenchmarkFunction::names()) benchmarks.attr(name.c_str()) = BenchmarkFunction::from_name(name);
}

}  // namespace

void expose_pso(py::module_& m) {
  expose_benchmarks(m);
  const PsoOptions d;  // the keyword defaults are the C++ ones
  py::class_<PsoProgress>(m, "PsoProgress", "What a minimize callback sees after each iteration.")
      .def_readonly("iteration", &PsoProgress::iteration)
      .def_readonly("best", &PsoProgress::best)
      .def_readonly("mean", &PsoProgress::mean)
      .def_readonly("evaluations", &PsoProgress::evaluations)
      .def("__repr__", [](const PsoProgress& p) {
        return "PsoProgress(iteration=" + std::to_string(p.iteration) + ", best=" + format_value(p.best) +
               ", mean=" + format_value(p.mean) + ", evaluations=" + std::to_string(p.evaluations) + ")";
      });
  py::class_<PsoResult> result(m, "PsoResult");
  def_search_record(result, [](const PsoResult& r) -> const PsoResult& { return r; });
  result.def_readonly("x", &PsoResult::x)
      .def_readonly("f", &PsoResult::f)
      .def_readonly("nan_evaluations", &PsoResult::nan_evaluations)
      .def_readonly("stopped_by_callback", &PsoResult::stopped_by_callback)
      .def_property_readonly("stop", [](const PsoResult& r) { return to_string(r.stop); },
                             "why the run ended: iterations, target, stall or callback")
      .def_readonly("parallel_iterations", &PsoResult::parallel_iterations,
                    "iterations whose evaluations ran on more than one thread")
      .def("__repr__", [](const PsoResult& r) { return "PsoResult(" + r.describe() + ")"; });
  py::class_<AdaptivePso>(m, "AdaptivePso", R"doc(
The paper's adaptive-inertia particle swarm optimizer over the box [lower, upper].

minimize(f) accepts a pf.benchmarks function (evaluated in C++ on `threads` OpenMP threads without
the GIL), a batch callable (k x d positions -> k costs, one call per iteration; the default), or,
with batch=False, a callable of one point. callback(progress) runs after every iteration; returning
False stops the run with the best so far. Exceptions from f or the callback, and Ctrl-C, stop the
run and reach the caller.)doc")
      .def(py::init(&make_pso), "lower"_a, "upper"_a, "particles"_a = d.particles, "iterations"_a = d.iterations,
           "inertia"_a = to_string(d.inertia), "w_max"_a = d.w_max, "w_min"_a = d.w_min, "c1"_a = d.c1,
           "c2"_a = d.c2, "seed"_a = d.seed, "threads"_a = d.threads, "target"_a = py::none(),
           "velocity_clamp"_a = d.velocity_clamp, "bounds"_a = to_string(d.bounds),
           "stall_iterations"_a = d.stall_iterations, "stall_tolerance"_a = d.stall_tolerance)
      .def("minimize", &minimize, "f"_a, py::kw_only(), "batch"_a = true, "callback"_a = py::none())
      .def("set_initial_guess",
           [](AdaptivePso& pso, const Eigen::VectorXd& x) {
             const ExclusiveUse busy(&pso, "AdaptivePso.set_initial_guess");
             pso.set_initial_guess(x);
           },
           "x"_a)
      .def("clear_initial_guess",
           [](AdaptivePso& pso) {
             const ExclusiveUse busy(&pso, "AdaptivePso.clear_initial_guess");
             pso.clear_initial_guess();
           })
      .def_property_readonly("dimension", &AdaptivePso::dimension)
      .def_property_readonly("lower", &AdaptivePso::lower)
      .def_property_readonly("upper", &AdaptivePso::upper)
      .def_property_readonly("max_workers", &AdaptivePso::max_workers)
      .def("__repr__", [](const AdaptivePso& p) {
        return "AdaptivePso(dimension=" + std::to_string(p.dimension()) + ", " + p.options().describe() + ")";
      });
}

}  // namespace psofnn::python
