#pragma once
//! The control loop's log and the metrics of docs/design.md §6 computed from it.
#include <cstdint>
#include <limits>

#include "psofnn/kinematics.hpp"

namespace psofnn {

//! Faults the loop detects; a cycle's entry in LoopLog::faults is the OR of these bits.
enum class FaultCode : std::int32_t {
  None = 0,
  SensorNan = 1,        //!< an encoder gave NaN or infinity
  SensorMissing = 2,    //!< an encoder gave no value
  ControllerNan = 4,    //!< the controller returned a non-finite torque
  ControllerLimit = 8,  //!< the controller returned a torque beyond tau_max
  PlantDiverged = 16,   //!< the plant integration diverged (non-finite or over-speed)
  JointLimit = 32,      //!< a measured link angle left [q_min, q_max]
};

//! Human-readable name of one fault bit ("sensor_nan", ...), "none" for None.
const char* fault_name(FaultCode code);

//! Preallocated record of a run, one row per control cycle (row k at t = k period, before the
//! cycle's plant step). Matrices are row-major so each row is one cycle.
struct LoopLog {
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  //! Rows sized capacity x columns, everything zero, size 0.
  LoopLog(int dof, int capacity, double period);

  int dof = 0;              //!< joints
  int size = 0;             //!< rows filled so far
  double period = 0.0;      //!< control period [s]
  Eigen::VectorXd t;        //!< cycle time [s]
  Rows q_ref;               //!< reference link angles [rad]
  Rows qd_ref;              //!< reference speeds [rad/s]
  Rows q;                   //!< true link angles [rad]
  Rows qd;                  //!< true link speeds [rad/s]
  Rows theta;               //!< true motor angles [rad]
  Rows tau;                 //!< torque sent to the actuators [N m]
  Rows tool;                //!< tool point in the base frame (x, y, z) [m]
  Rows links;               //!< origins of link frames 1..dof, (x, y, z) per link [m]
  Eigen::Matrix<std::int32_t, Eigen::Dynamic, 1> faults;  //!< FaultCode bits detected in the cycle
  FaultCode first_fault = FaultCode::None;  //!< the fault that sent the loop to its safe state
  int fault_cycle = -1;     //!< its cycle, -1 when none

  int capacity() const { return static_cast<int>(t.size()); }
  void clear();
};

//! Every metric of docs/design.md §6 for one log.
struct Metrics {
  VectorJ rms_error;          //!< RMS of q_ref - q per joint over the run [rad]
  VectorJ peak_error;         //!< peak |q_ref - q| per joint [rad]
  VectorJ link_rms_mm;        //!< RMS end displacement error of link i [mm]
  VectorJ link_peak_mm;       //!< peak end displacement error of link i [mm]
  double tool_rms_mm = 0.0;   //!< RMS tool displacement error [mm]
  double tool_peak_mm = 0.0;  //!< peak tool displacement error [mm]
  double jitter_peak_mm = 0.0;   //!< peak |p_tool - mean| in the hold window [mm]; inf when empty
  double jitter_rms_mm = 0.0;    //!< RMS of the same [mm]; inf when empty
  double static_error_mm = 0.0;  //!< |mean hold tool position - p_tool(q_goal)| [mm]; inf when empty
  bool settled = false;          //!< the tool stayed in the band until the end of the log
  double settling_time = std::numeric_limits<double>::infinity();  //!< after hold_start [s]; inf if not
  VectorJ torque_rate_mean;   //!< mean |d tau / dt| per joint [N m/s]
  VectorJ torque_peak;        //!< peak |tau| per joint [N m]
  int samples = 0;            //!< rows evaluated
  int hold_samples = 0;       //!< rows with t >= hold_start
};

//! Workspace evaluating logs of one robot without allocating. q_goal is the last row's q_ref.
class MetricsEvaluator {
 public:
  explicit MetricsEvaluator(const RobotModel& model);
  //! hold_start [s]: start of the hold window; settle_band_mm > 0. Throws for an empty log.
  const Metrics& evaluate(const LoopLog& log, double hold_start, double settle_band_mm = 0.1);
  Metrics metrics;  //!< last result

 private:
  void check(const LoopLog& log, double hold_start, double settle_band_mm) const;
  void tracking(const LoopLog& log);
  void jitter(const LoopLog& log, double hold_start, double settle_band_mm);
  void torque(const LoopLog& log);

  RobotModel model_;
  Kinematics kinematics_;
};

//! One-shot evaluation (allocates a workspace).
Metrics evaluate(const LoopLog& log, const RobotModel& model, double hold_start, double settle_band_mm = 0.1);

}  // namespace psofnn
