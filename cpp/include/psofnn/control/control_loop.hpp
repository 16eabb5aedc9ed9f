#pragma once
//! The deterministic fixed-period control cycle: read the robot -> supervise -> controller -> check
//! the command -> record -> write the robot, with a preallocated log. The robot is a Hardware: the
//! simulated world (plant, sensors, disturbances, injected faults) unless one is given.
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "psofnn/control/controller.hpp"
#include "psofnn/control/encoder_filter.hpp"
#include "psofnn/control/hardware.hpp"
#include "psofnn/control/metrics.hpp"
#include "psofnn/control/option_fields.hpp"
#include "psofnn/control/safety_supervisor.hpp"
#include "psofnn/control/simulated_world.hpp"

namespace psofnn {

//! Largest log a loop preallocates (about 2.8 h at 1 ms).
constexpr int kMaxLoopSteps = 10'000'000;
//! Largest log a loop preallocates in bytes (4 GiB: 10^7 cycles of a 3-joint log, 4.8 x 10^6 of a
//! 12-joint one); LoopOptions::validate refuses more steps before anything is allocated.
constexpr double kMaxLogBytes = 4294967296.0;

struct LoopOptions {
  double period = 1e-3;  //!< control period [s]
  int steps = 3000;      //!< log capacity (cycles)
  std::optional<double> hold_start;  //!< metrics' hold window start [s]; unset: the reference's duration
  PlantOptions plant;
  SensorOptions sensors;
  DisturbanceOptions disturbances;
  std::vector<SensorFault> faults;
  SafetyOptions safety;

  //! Throws InvalidInputError naming prefix + the key (e.g. "loop." + "plant.payload").
  void validate(int dof, const std::string& prefix = "") const;
};

//! Outcome of one ControlLoop::step().
enum class LoopStatus {
  Ok,       //!< nominal cycle
  Fault,    //!< a fault was detected in this cycle; the loop switched to its safe state
  Safe,     //!< running in the safe state after an earlier fault
  Halted,   //!< the plant diverged; nothing is integrated any more
  LogFull,  //!< the log holds options().steps cycles; nothing was done
};
inline constexpr Named<LoopStatus> kLoopStatusNames[] = {
    {"ok", LoopStatus::Ok},         {"fault", LoopStatus::Fault},      {"safe", LoopStatus::Safe},
    {"halted", LoopStatus::Halted}, {"log_full", LoopStatus::LogFull}};

const char* status_name(LoopStatus status);

class ControlLoop {
 public:
  //! Copies the model, clones the reference and the controller; allocates everything. The robot is
  //! the SimulatedWorld of the options' plant, sensors, faults and disturbances.
  ControlLoop(const RobotModel& model, const Trajectory& reference, const Controller& controller,
              const LoopOptions& options = LoopOptions());
  //! As above, around `hardware` (of the model's dof). The options' plant, sensor noise,
  //! quantization and delay, faults and disturbances describe a simulated world and are not used,
  //! but sensors.velocity_cutoff_hz sets the speed filter and sensors.quantization tells the
  //! supervisor the encoders' resolution.
  ControlLoop(const RobotModel& model, const Trajectory& reference, const Controller& controller,
              const LoopOptions& options, std::unique_ptr<Hardware> hardware);
  ControlLoop(const ControlLoop&) = delete;
  ControlLoop& operator=(const ControlLoop&) = delete;

  int dof() const { return n_; }
  const LoopOptions& options() const { return options_; }
  //! Back to cycle 0: the robot at rest at the reference start (a simulated world's noise streams
  //! reseeded), log cleared, controller, speed filter and supervisor reset. Allocation-free.
  void reset();
  //! One control cycle. Allocation-free, never throws.
  LoopStatus step();
  //! Up to `steps` cycles; stops early when the log is full or the plant halted. Returns the
  //! number of cycles run.
  int run(int steps);
  //! As run(), asking keep_going after every cycle and stopping when it returns false, so a caller
  //! can stop a long run within one cycle (keep_going must be cheap: e.g. a clock against a deadline).
  int run(int steps, const std::function<bool()>& keep_going);
  //! As run(), but stops after the cycle that faults: the cycles after it do not concern the
  //! controller (the safe state runs them), so a search need not simulate them.
  int run_until_fault(int steps);
  //! Metrics of the log so far with the hold window at options().hold_start. Allocation-free.
  const Metrics& evaluate(double settle_band_mm = kSettleBandMm, double vibration_cutoff_hz = kVibrationCutoffHz);
  //! Metrics of the cycles before the first fault (all of them without one); throws when the loop
  //! faulted in its first cycle. Allocation-free.
  const Metrics& evaluate_before_fault(double settle_band_mm = kSettleBandMm, double vibration_cutoff_hz = kVibrationCutoffHz);
  //! Hold window start used by evaluate() [s].
  double hold_start() const { return hold_start_; }

  int cycle() const { return cycle_; }
  bool in_safe_state() const { return halted_ || supervisor_.in_safe_state(); }
  //! The plant diverged: nothing is integrated any more until reset().
  bool halted() const { return halted_; }
  const LoopLog& log() const { return log_; }
  Controller& controller() { return *controller_; }
  const Trajectory& reference() const { return *reference_; }
  //! The reference itself, e.g. to change a BSplineTrajectory's interior between runs.
  Trajectory& mutable_reference() { return *reference_; }
  Hardware& hardware() { return *hardware_; }
  //! The simulated world's plant; nullptr when the loop runs another Hardware.
  Plant* plant() { return world_ ? &world_->plant() : nullptr; }
  const RobotModel& model() const { return model_; }
  const Measurement& measurement() const { return encoders_.reading.measured; }
  //! This cycle's command (the last cycle's after step()).
  const HardwareCommand& command() const { return command_; }

 private:
  void enter_safe_state(std::int32_t faults);
  void record(double t, std::int32_t faults);
  int run_cycles(int steps, bool stop_at_fault, const std::function<bool()>* keep_going = nullptr);

  int n_;
  LoopOptions options_;
  RobotModel model_;
  std::unique_ptr<Trajectory> reference_;
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<Hardware> hardware_;
  SimulatedWorld* world_;  // hardware_ when it is the simulated world, else nullptr
  EncoderSample sample_;
  EncoderFilter encoders_;
  SafetySupervisor supervisor_;
  MetricsEvaluator evaluator_;
  LoopLog log_;
  double hold_start_;

  TrajectorySample ref_;
  HardwareCommand command_;  // the torques applied and the brakes engaged
  int cycle_ = 0;
  bool halted_ = false;
};

}  // namespace psofnn
