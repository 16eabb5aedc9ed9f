#include "psofnn/control/control_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "loop_detail.hpp"

namespace psofnn {

using control_detail::bit;
using control_detail::indexed;

const char* status_name(LoopStatus status) { return name_of(kLoopStatusNames, status); }

// ---- option validation --------------------------------------------------------------------------

void LoopOptions::validate(int dof, const std::string& prefix) const {
  require(std::isfinite(period) && period > 0.0 && period <= 1.0, prefix + "period", "must be in (0, 1] s", period);
  const std::string steps_key = prefix + "steps";
  require(steps >= 1, steps_key, "must be >= 1", steps);
  require(steps <= kMaxLoopSteps, steps_key,
          "must be <= " + std::to_string(kMaxLoopSteps) + " (the log is preallocated)", steps);
  char gigabytes[32];
  std::snprintf(gigabytes, sizeof gigabytes, "%.2f", LoopLog::bytes(dof, steps) / 1e9);
  require(LoopLog::bytes(dof, steps) <= kMaxLogBytes, steps_key,
          "a " + std::to_string(dof) + "-joint log of that many cycles needs " + gigabytes +
              " GB, more than the 4 GiB limit (kMaxLogBytes: at most " +
              std::to_string(static_cast<long long>(kMaxLogBytes / LoopLog::bytes(dof, 1))) + " cycles)",
          steps);
  if (hold_start) require(std::isfinite(*hold_start), prefix + "hold_start", "must be finite", *hold_start);
  plant.validate(dof, prefix + "plant");
  sensors.validate(prefix + "sensors");
  disturbances.validate(dof, prefix + "disturbances");
  for (std::size_t i = 0; i < faults.size(); ++i) faults[i].validate(dof, indexed(prefix + "faults", i));
  safety.validate(dof, prefix + "safety");
}

// ---- ControlLoop --------------------------------------------------------------------------------

namespace {
// Validates before any member (the log above all) is sized from the options.
const LoopOptions& validated(const LoopOptions& options, int dof) {
  options.validate(dof);
  return options;
}

std::unique_ptr<Hardware> checked(std::unique_ptr<Hardware> hardware, int dof) {
  if (!hardware) throw InvalidInputError("hardware: must be given (got none)");
  require(hardware->dof() == dof, "hardware.dof", "must match the robot's dof " + std::to_string(dof), hardware->dof());
  return hardware;
}

LoopLog allocate_log(int dof, int steps, double period) {
  return allocating("loop log (steps = " + std::to_string(steps) + ", " + std::to_string(dof) + " joints)",
                    LoopLog::bytes(dof, steps), [&] { return LoopLog(dof, steps, period); });
}
}  // namespace

ControlLoop::ControlLoop(const RobotModel& model, const Trajectory& reference, const Controller& controller,
                         const LoopOptions& options)
    : ControlLoop(model, reference, controller, options,
                  std::make_unique<SimulatedWorld>(model, validated(options, model.dof()).plant, options.sensors,
                                                   options.faults, options.disturbances)) {}

ControlLoop::ControlLoop(const RobotModel& model, const Trajectory& reference, const Controller& controller,
                         const LoopOptions& options, std::unique_ptr<Hardware> hardware)
    : n_(model.dof()),
      options_(validated(options, model.dof())),
      model_(model),
      reference_(reference.clone()),
      controller_(controller.clone()),
      hardware_(checked(std::move(hardware), model.dof())),
      world_(dynamic_cast<SimulatedWorld*>(hardware_.get())),
      sample_(n_),
      encoders_(model.springs().flexible, options_.sensors.velocity_cutoff_hz, options_.period),
      supervisor_(model, options_.safety, options_.sensors.quantization, options_.period),
      evaluator_(model_),
      log_(allocate_log(model.dof(), options.steps, options.period)),
      command_(n_) {
  require(reference.dof() == n_, "reference.dof", "must match the robot's dof " + std::to_string(n_), reference.dof());
  require(controller.dof() == n_, "controller.dof", "must match the robot's dof " + std::to_string(n_),
          controller.dof());
  hold_start_ = options_.hold_start.value_or(reference.duration());
  for (VectorJ* v : {&ref_.q, &ref_.qd, &ref_.qdd, &ref_.jerk, &ref_.snap}) v->setZero(n_);
  reset();
}

void ControlLoop::reset() {
  reference_->sample(0.0, ref_);
  // The robot's start angles land in the sample's buffers, which the first read overwrites.
  hardware_->reset(ref_.q, sample_.q, sample_.theta);
  controller_->reset();
  // The speed filter and every detector start afresh: a run after reset() equals the first.
  encoders_.reset(sample_.q, sample_.theta);
  supervisor_.reset(encoders_.reading.measured, sample_.theta);
  log_.clear();
  cycle_ = 0;
  halted_ = false;
  command_.tau.setZero();
  command_.brake.setConstant(false);
}

// The lowest set bit names the fault.
void ControlLoop::enter_safe_state(std::int32_t faults) {
  supervisor_.enter_safe_state(cycle_);
  log_.first_fault = static_cast<FaultCode>(faults & -faults);
  log_.fault_cycle = cycle_;
}

void ControlLoop::record(double t, std::int32_t faults) {
  const int k = log_.size;
  log_.t[k] = t;
  log_.q_ref.row(k) = ref_.q.transpose();
  log_.qd_ref.row(k) = ref_.qd.transpose();
  log_.tau.row(k) = command_.tau.transpose();
  hardware_->record(log_, k);
  log_.faults[k] = faults;
  log_.size = k + 1;
}

LoopStatus ControlLoop::step() {
  if (log_.size >= log_.capacity()) return LoopStatus::LogFull;
  const double t = cycle_ * options_.period;
  if (halted_) {
    command_.tau.setZero();
    record(t, 0);
    ++cycle_;
    return LoopStatus::Halted;
  }
  reference_->sample(t, ref_);
  // read -> supervise -> controller -> check the command -> record -> write
  hardware_->read(t, sample_);
  EncoderReading& reading = encoders_.reading;
  VectorJ& tau = command_.tau;
  std::int32_t faults = encoders_.read(sample_, supervisor_.last_valid());
  faults = supervisor_.check_measurement(reading, ref_.q, t >= reference_->duration(), tau, faults);
  supervisor_.track_models(reading, tau);
  const bool was_safe = supervisor_.in_safe_state();
  if (!was_safe) {
    if (faults == 0) {
      try {
        const VectorJ& computed = controller_->compute(ref_, reading.measured, options_.period);
        faults |= supervisor_.check_command(computed);
        if (faults == 0) tau = computed;
      } catch (...) {
        faults |= bit(FaultCode::ControllerNan);
      }
    }
    if (faults != 0) enter_safe_state(faults);
  }
  if (supervisor_.in_safe_state()) supervisor_.hold(reading, cycle_, command_);
  record(t, faults);
  ++cycle_;
  const HardwareStatus written = hardware_->write(t, options_.period, command_);
  if (written != HardwareStatus::Ok) {
    const FaultCode fault = written == HardwareStatus::Lost ? FaultCode::HardwareLost : FaultCode::PlantDiverged;
    log_.faults[log_.size - 1] |= bit(fault);
    if (log_.fault_cycle < 0) {
      log_.first_fault = fault;
      log_.fault_cycle = cycle_ - 1;
    }
    halted_ = true;
    return LoopStatus::Halted;
  }
  if (supervisor_.in_safe_state() && !was_safe) return LoopStatus::Fault;
  return supervisor_.in_safe_state() ? LoopStatus::Safe : LoopStatus::Ok;
}

int ControlLoop::run_cycles(int steps, bool stop_at_fault, const std::function<bool()>* keep_going) {
  require(steps >= 0, "steps", "must be >= 0", steps);
  int done = 0;
  while (done < steps && (keep_going == nullptr || (*keep_going)())) {
    const LoopStatus status = step();
    if (status == LoopStatus::LogFull) break;
    ++done;
    if (status == LoopStatus::Halted || (stop_at_fault && status == LoopStatus::Fault)) break;
  }
  return done;
}

int ControlLoop::run(int steps) { return run_cycles(steps, false); }

int ControlLoop::run(int steps, const std::function<bool()>& keep_going) {
  return run_cycles(steps, false, &keep_going);
}

int ControlLoop::run_until_fault(int steps) { return run_cycles(steps, true); }

const Metrics& ControlLoop::evaluate(double settle_band_mm, double vibration_cutoff_hz) {
  return evaluator_.evaluate(log_, hold_start_, settle_band_mm, vibration_cutoff_hz);
}

const Metrics& ControlLoop::evaluate_before_fault(double settle_band_mm, double vibration_cutoff_hz) {
  require(log_.fault_cycle != 0, "log.fault_cycle", "must be > 0: no cycle ran before the fault", log_.fault_cycle);
  const int size = log_.size;
  if (log_.fault_cycle > 0) log_.size = std::min(size, log_.fault_cycle);
  try {
    evaluator_.evaluate(log_, hold_start_, settle_band_mm, vibration_cutoff_hz);
  } catch (...) {
    log_.size = size;
    throw;
  }
  log_.size = size;
  return evaluator_.metrics;
}

}  // namespace psofnn
