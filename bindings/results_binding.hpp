#pragma once
// Results as bound structs with named attributes, each with a to_dict() for tables and the CLI:
// Metrics (control layer) and the planner's CostBreakdown and robustness reports.
#include <pybind11/pybind11.h>

namespace psofnn::python {
//! Metrics; before any class that returns one.
void expose_metrics(pybind11::module_& m);
//! CostBreakdown, RobustnessSummary, CaseResult, RobustnessReport; after expose_metrics and the
//! ScenarioPerturbation class.
void expose_planning_results(pybind11::module_& m);
}  // namespace psofnn::python
