#include "results_binding.hpp"

#include <pybind11/stl.h>

#include <string>
#include <variant>

#include "numpy.hpp"
#include "options_binding.hpp"
#include "psofnn/control/fault.hpp"
#include "psofnn/control/metrics.hpp"
#include "psofnn/planning/cost.hpp"
#include "psofnn/planning/scenarios.hpp"

namespace py = pybind11;

namespace psofnn::python {

namespace {

// Every field of Metrics, in the order of docs/design.md §6 (and of to_dict()).
struct MetricField {
  const char* name;
  std::variant<VectorJ Metrics::*, double Metrics::*, bool Metrics::*, int Metrics::*> field;
  const char* doc;
};
const MetricField kMetricFields[] = {
    {"rms_error", &Metrics::rms_error, "RMS of q_ref - q per joint [rad]"},
    {"peak_error", &Metrics::peak_error, "peak |q_ref - q| per joint [rad]"},
    {"link_rms_mm", &Metrics::link_rms_mm, "RMS end displacement error of each link [mm]"},
    {"link_peak_mm", &Metrics::link_peak_mm, "peak end displacement error of each link [mm]"},
    {"tool_rms_mm", &Metrics::tool_rms_mm, "RMS tool displacement error [mm]"},
    {"tool_peak_mm", &Metrics::tool_peak_mm, "peak tool displacement error [mm]"},
    {"jitter_peak_mm", &Metrics::jitter_peak_mm, "peak hold-window vibration [mm]; inf when the hold is empty"},
    {"jitter_rms_mm", &Metrics::jitter_rms_mm, "RMS hold-window vibration [mm]"},
    {"oscillation_pp_mm", &Metrics::oscillation_pp_mm, "peak-to-peak vibration in the hold's first 0.5 s [mm]"},
    {"drift_mm", &Metrics::drift_mm, "largest slow creep of the tool in the hold window [mm]"},
    {"static_error_mm", &Metrics::static_error_mm, "the trend's final offset from the goal [mm]"},
    {"settled", &Metrics::settled, "the tool stayed in the settling band until the end"},
    {"settling_time", &Metrics::settling_time, "after hold_start [s]; inf when not settled"},
    {"torque_rate_mean", &Metrics::torque_rate_mean, "mean |d tau / dt| per joint [N m/s]"},
    {"torque_peak", &Metrics::torque_peak, "peak |tau| per joint [N m]"},
    {"samples", &Metrics::samples, "rows evaluated"},
    {"hold_samples", &Metrics::hold_samples, "rows in the hold window"}};

// A field's value as Python sees it (a joint vector as a new array).
py::object metric_value(const Metrics& m, const MetricField& f) {
  return std::visit(
      [&](auto member) -> py::object {
        if constexpr (std::is_same_v<decltype(member), VectorJ Metrics::*>) {
          return to_array(m.*member);
        } else {
          return py::cast(m.*member);
        }
      },
      f.field);
}

py::dict metrics_dict(const Metrics& m) {
  py::dict d;
  for (const MetricField& f : kMetricFields) d[f.name] = metric_value(m, f);
  return d;
}

const DocField<CostBreakdown, double> kCostFields[] = {
    {"tracking", &CostBreakdown::tracking, "weighted normalized tracking term [-]"},
    {"end_displacement", &CostBreakdown::end_displacement, "[-]"},
    {"jitter_peak", &CostBreakdown::jitter_peak, "[-]"},
    {"jitter_rms", &CostBreakdown::jitter_rms, "[-]"},
    {"static_error", &CostBreakdown::static_error, "[-]"},
    {"torque_smoothness", &CostBreakdown::torque_smoothness, "[-]"},
    {"limit", &CostBreakdown::limit, "joint-limit penalty [-]"},
    {"saturation", &CostBreakdown::saturation, "torque-saturation penalty [-]"},
    {"fault", &CostBreakdown::fault, "fault penalty [-]"},
    {"total", &CostBreakdown::total, "the PSO's cost [-]"}};

const DocField<RobustnessSummary, double> kSummaryFields[] = {
    {"tool_rms_mm", &RobustnessSummary::tool_rms_mm, "[mm]"},
    {"tool_peak_mm", &RobustnessSummary::tool_peak_mm, "[mm]"},
    {"jitter_peak_mm", &RobustnessSummary::jitter_peak_mm, "[mm]"},
    {"jitter_rms_mm", &RobustnessSummary::jitter_rms_mm, "[mm]"},
    {"static_error_mm", &RobustnessSummary::static_error_mm, "[mm]"},
    {"max_rms_error", &RobustnessSummary::max_rms_error, "largest per-joint RMS tracking error [rad]"}};

template <typename T, std::size_t N>
py::dict numbers_dict(const T& object, const DocField<T, double> (&fields)[N]) {
  py::dict d;
  for (const auto& [name, field, doc] : fields) d[name] = object.*field;
  return d;
}

template <typename T, std::size_t N>
void def_readonly_table(py::class_<T>& c, const DocField<T, double> (&fields)[N]) {
  for (const auto& [name, field, doc] : fields) c.def_readonly(name, field, doc);
}

// "Name(a=1, b=2)" over the named number fields.
template <typename T, std::size_t N>
std::string numbers_repr(const char* name, const T& object, const DocField<T, double> (&fields)[N]) {
  std::string out = std::string(name) + "(";
  for (std::size_t i = 0; i < N; ++i) {
    out += (i ? ", " : "") + std::string(std::get<0>(fields[i])) + "=" + format_value(object.*std::get<1>(fields[i]));
  }
  return out + ")";
}

py::dict case_dict(const CaseResult& c) {
  py::dict d;
  d["name"] = c.perturbation.name;
  d["description"] = c.perturbation.describe();
  d["faulted"] = c.faulted;
  d["first_fault"] = fault_name(c.first_fault);
  d["fault_time"] = c.fault_time;
  d["end_speed"] = c.end_speed;
  d["end_range"] = c.end_range;
  d["run_on_fault"] = fault_name(c.run_on_fault);
  d["limit_excess"] = c.limit_excess;
  d["metrics"] = metrics_dict(c.metrics);
  return d;
}

}  // namespace

void expose_metrics(py::module_& m) {
  py::class_<Metrics> metrics(m, "Metrics", "Every docs/design.md §6 metric of one run (lengths in mm, times in s).");
  for (const MetricField& f : kMetricFields) {
    metrics.def_property_readonly(f.name, [&f](const Metrics& o) { return metric_value(o, f); }, f.doc);
  }
  metrics      .def("to_dict", &metrics_dict, "{name: value} of every metric (arrays as copies).")
      .def("__repr__", [](const Metrics& o) {
        return "Metrics(tool_rms_mm=" + format_value(o.tool_rms_mm) + ", jitter_peak_mm=" + format_value(o.jitter_peak_mm) +
               ", static_error_mm=" + format_value(o.static_error_mm) + ", settled=" + (o.settled ? "True" : "False") +
               ", settling_time=" + format_value(o.settling_time) + ")";
      });
}

void expose_planning_results(py::module_& m) {
  py::class_<CostBreakdown> cost(m, "CostBreakdown", "The PSO cost of one run and its weighted terms.");
  def_readonly_table(cost, kCostFields);
  cost.def("to_dict", [](const CostBreakdown& c) { return numbers_dict(c, kCostFields); })
      .def("__repr__", [](const CostBreakdown& c) { return numbers_repr("CostBreakdown", c, kCostFields); });

  py::class_<RobustnessSummary> summary(m, "RobustnessSummary", "Mean or worst over the cases of the tool metrics.");
  def_readonly_table(summary, kSummaryFields);
  summary.def("to_dict", [](const RobustnessSummary& s) { return numbers_dict(s, kSummaryFields); })
      .def("__repr__", [](const RobustnessSummary& s) { return numbers_repr("RobustnessSummary", s, kSummaryFields); });

  py::class_<CaseResult>(m, "CaseResult", "One perturbed case of a robustness evaluation.")
      .def_readonly("perturbation", &CaseResult::perturbation, "what was changed")
      .def_property_readonly("name", [](const CaseResult& c) { return c.perturbation.name; })
      .def_property_readonly("description", [](const CaseResult& c) { return c.perturbation.describe(); })
      .def_readonly("faulted", &CaseResult::faulted, "the loop entered its safe state")
      .def_property_readonly("first_fault", [](const CaseResult& c) { return std::string(fault_name(c.first_fault)); },
                             "the fault that did it ('none' when none)")
      .def_readonly("fault_time", &CaseResult::fault_time, "its time [s]; -1 when none")
      .def_readonly("metrics", &CaseResult::metrics, "the metrics of the whole run")
      .def_readonly("end_speed", &CaseResult::end_speed,
                    "largest |qd| of any joint over the last 0.1 s of the run left to itself: 6 s past its end, "
                    "and a faulted one until its brake's delay and 1.5 s have passed [rad/s]")
      .def_readonly("end_range", &CaseResult::end_range,
                    "largest peak-to-peak q of any joint over that run's last 0.5 s [rad]")
      .def_property_readonly("run_on_fault", [](const CaseResult& c) { return std::string(fault_name(c.run_on_fault)); },
                             "a first fault in that run-on ('none' when none; not counted in faulted)")
      .def_readonly("limit_excess", &CaseResult::limit_excess,
                    "largest excursion of any joint beyond its position limits [rad]; 0 inside")
      .def("to_dict", &case_dict,
           "name, description, faulted, first_fault, fault_time, metrics, end_speed, end_range, run_on_fault and limit_excess as a dict")
      .def("__repr__", [](const CaseResult& c) {
        return "<psofnn.CaseResult " + c.perturbation.name + (c.faulted ? " faulted: " + std::string(fault_name(c.first_fault)) : "") +
               " tool_rms_mm=" + format_value(c.metrics.tool_rms_mm) + ">";
      });

  py::class_<RobustnessReport>(m, "RobustnessReport", "A plan's robustness evaluation: its cases, faults, mean and worst.")
      .def_readonly("cases", &RobustnessReport::cases, "one result per case, in the order given")
      .def_readonly("faults", &RobustnessReport::faults, "cases that faulted")
      .def_readonly("mean", &RobustnessReport::mean, "over every case (faulted ones included)")
      .def_readonly("worst", &RobustnessReport::worst, "the largest value of each field")
      .def("to_dict",
           [](const RobustnessReport& r) {
             py::list cases;
             for (const CaseResult& c : r.cases) cases.append(case_dict(c));
             py::dict d;
             d["cases"] = cases;
             d["faults"] = r.faults;
             d["mean"] = numbers_dict(r.mean, kSummaryFields);
             d["worst"] = numbers_dict(r.worst, kSummaryFields);
             return d;
           },
           "cases (each CaseResult.to_dict()), faults, mean and worst as plain dicts")
      .def("__repr__", [](const RobustnessReport& r) {
        return "<psofnn.RobustnessReport cases=" + std::to_string(r.cases.size()) + " faults=" + std::to_string(r.faults) +
               " mean tool_rms_mm=" + format_value(r.mean.tool_rms_mm) + ">";
      });
}

}  // namespace psofnn::python
