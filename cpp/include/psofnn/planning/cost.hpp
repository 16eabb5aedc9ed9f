#pragma once
//! The PSO cost of a planned move (docs/design.md §6): its weights, the weighted terms of one run,
//! the cost of a logged run normalized by the untuned baseline, and its aggregation over scenarios.
#include <cstdint>
#include <vector>

#include "psofnn/control/control_loop.hpp"

namespace psofnn {

//! Weights of the PSO cost. Every quality term is normalized by the same term of the untuned
//! baseline (the default PID on the quintic reference in the same scenario, simulated once per
//! plan and scenario), so 1.0 means "as good as the untuned PID" and the default weights trade
//! comparable numbers. Per-joint and per-link terms are averaged over the joints or links after
//! normalization. Over a scenario set (ScenarioFamily) each quality term aggregates as
//! (mean + w worst) / (1 + w) and each penalty as its worst scenario, so a fault in any scenario
//! costs at least fault_penalty.
struct CostWeights {
  double tracking = 1.0;           //!< RMS joint tracking error (link side), per joint [-]
  //! RMS end displacement error of each link frame that moves in the reference (a frame on a base
  //! axis never does and is left out) [-]
  double end_displacement = 1.0;
  double jitter_peak = 0.5;        //!< peak tool vibration (above the cut-off) in the hold window [-]
  double jitter_rms = 0.5;         //!< RMS of the same [-]
  double static_error = 0.5;       //!< static tool error (the slow trend's final offset) [-]
  double torque_smoothness = 0.25; //!< mean |d tau|/dt per joint [-]
  //! Added once when the reference leaves a joint limit (q, qd, qdd, jerk) or a measured angle its
  //! range, plus this times the fraction of cycles concerned [-].
  double limit_penalty = 100.0;
  //! Times the fraction of cycles with some joint's command at its torque limit [-].
  double saturation_penalty = 10.0;
  //! A run that faults is costed on its cycles before the fault (the safe state after it says
  //! nothing of the controller), plus this, plus this times the fraction of the planned run it did
  //! not reach before the fault: it ranks behind every run without a fault whose cost is below this,
  //! and a later fault ranks before an earlier one (docs/design.md §7) [-].
  double fault_penalty = 1000.0;

  //! Throws InvalidInputError naming weights.<field> (each finite and >= 0).
  void validate() const;
};

//! The weighted terms of one cost evaluation; total is their sum.
struct CostBreakdown {
  double tracking = 0.0;           //!< weighted normalized tracking term [-]
  double end_displacement = 0.0;   //!< [-]
  double jitter_peak = 0.0;        //!< [-]
  double jitter_rms = 0.0;         //!< [-]
  double static_error = 0.0;       //!< [-]
  double torque_smoothness = 0.0;  //!< [-]
  double limit = 0.0;              //!< joint-limit penalty [-]
  double saturation = 0.0;         //!< torque-saturation penalty [-]
  double fault = 0.0;              //!< fault penalty [-]
  double total = 0.0;              //!< the PSO's cost [-]
};

//! The PSO cost of one logged run, normalized by the untuned baseline's metrics; allocation-free
//! (the sample buffer is the caller's).
class CostModel {
 public:
  //! steps: the planned cycles of a run; moving: the link frames the end term averages over.
  CostModel(const RobotModel& model, const CostWeights& weights, const Metrics& baseline, int steps,
            std::vector<bool> moving);

  //! Per cycle k (time k period, as the loop samples it): 1 where the reference is beyond a joint
  //! limit, for out.size() cycles. Rest-to-rest references hold the goal from duration() on, so
  //! only the move itself is sampled. Allocation-free (the buffers are the caller's).
  void reference_limits(const Trajectory& reference, double period, TrajectorySample& sample,
                        std::vector<std::uint8_t>& out) const;

  //! m: the metrics of the log's cycles before its first fault (ControlLoop::evaluate_before_fault),
  //! whose limit and saturation cycles are counted too; nothing after the fault enters the cost.
  //! reference_out: reference_limits over at least log.size cycles.
  CostBreakdown evaluate(const LoopLog& log, const Metrics& m, const std::vector<std::uint8_t>& reference_out) const;
  //! The cost of a run that faulted in its first cycle: the whole fault penalty.
  CostBreakdown fault_at_start() const;

 private:
  // The untuned baseline's values, each at least a small floor so that a perfect baseline term cannot
  // divide by zero.
  struct Scales {
    VectorJ tracking, link, torque_rate;
    double jitter_peak = 1.0, jitter_rms = 1.0, static_error = 1.0;

    explicit Scales(const Metrics& m);
  };

  bool beyond_limits(const TrajectorySample& s) const;
  bool saturated(const LoopLog& log, int k) const;

  CostWeights weights_;
  Scales scales_;
  VectorJ tau_max_;
  int steps_;
  std::vector<bool> moving_;
  std::vector<JointLimits> limits_;
};

//! The cost of the run in `loop`'s log by `model`, from its cycles before the first fault.
CostBreakdown run_cost(ControlLoop& loop, const CostModel& model, const std::vector<std::uint8_t>& reference_out,
                       double settle_band_mm, double vibration_cutoff_hz);

//! The cost over a scenario set: each quality term (mean + w worst) / (1 + w), each penalty its worst.
//! A single scenario is its own aggregate (bit for bit).
void aggregate(const std::vector<CostBreakdown>& per, double w, CostBreakdown& out);

//! Link frames whose origin moves along the reference (by more than 1 um at any of 33 samples): a
//! frame on a base axis never does, and its zero error would dilute the end term.
std::vector<bool> moving_links(const RobotModel& model, const Trajectory& reference);

}  // namespace psofnn
