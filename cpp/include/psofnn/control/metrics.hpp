#pragma once
//! The metrics of docs/design.md §6 computed from a control loop's log.
#include <limits>

#include "psofnn/algorithm/kinematics.hpp"
#include "psofnn/control/log.hpp"

namespace psofnn {

//! Every metric of docs/design.md §6 for one log.
struct Metrics {
  VectorJ rms_error;          //!< RMS of q_ref - q per joint over the run [rad]
  VectorJ peak_error;         //!< peak |q_ref - q| per joint [rad]
  VectorJ link_rms_mm;        //!< RMS end displacement error of link i [mm]
  VectorJ link_peak_mm;       //!< peak end displacement error of link i [mm]
  double tool_rms_mm = 0.0;   //!< RMS tool displacement error [mm]
  double tool_peak_mm = 0.0;  //!< peak tool displacement error [mm]
  //! Hold-window vibration v_k = p_k - s_k: the tool position minus its slow trend s_k (see
  //! MetricsEvaluator). Peak |v_k| [mm]; inf when the hold window is empty.
  double jitter_peak_mm = 0.0;
  double jitter_rms_mm = 0.0;       //!< RMS |v_k| over the hold window [mm]; inf when empty
  double oscillation_pp_mm = 0.0;   //!< peak-to-peak of v in the first 0.5 s of the hold (box diagonal) [mm]
  double drift_mm = 0.0;            //!< largest |s_k - s_end| in the hold window: slow creep [mm]
  double static_error_mm = 0.0;     //!< |s_end - p_tool(q_goal)|: the trend's final offset [mm]; inf when empty
  bool settled = false;          //!< the tool stayed in the band until the end of the log
  double settling_time = std::numeric_limits<double>::infinity();  //!< after hold_start [s]; inf if not
  VectorJ torque_rate_mean;   //!< mean |d tau / dt| per joint [N m/s]
  VectorJ torque_peak;        //!< peak |tau| per joint [N m]
  int samples = 0;            //!< rows evaluated
  int hold_samples = 0;       //!< rows with t >= hold_start
};

//! Default cut-off between slow drift and vibration [Hz].
inline constexpr double kVibrationCutoffHz = 1.0;
//! Default settling band of the tool around its goal [mm].
inline constexpr double kSettleBandMm = 0.1;
//! Length of the hold's first part whose peak-to-peak oscillation is reported [s].
inline constexpr double kOscillationWindow = 0.5;

//! Workspace evaluating logs of one robot without allocating. q_goal is the last row's q_ref.
//!
//! Vibration vs drift in the hold window (rows k0..N-1): the slow trend s_k of the tool position p
//! is the least-squares line through p over the T_c = 1 / vibration_cutoff_hz long window centred on
//! row k (shifted to stay inside the hold window at its ends; the whole window when the hold is
//! shorter than T_c, or when vibration_cutoff_hz = 0: a plain linear detrend),
//!   s_k = pbar_W + b_W (t_k - tbar_W),  b_W = sum_W (t_i - tbar_W)(p_i - pbar_W) / sum_W (t_i - tbar_W)^2,
//! and the vibration is v_k = p_k - s_k. Away from the ends that is a moving-average high-pass,
//! |H(f)| = |1 - sinc(f T_c)| (-3 dB at 0.74 f_c, zero at DC and for any straight drift), so a line
//! gives exactly zero and a sine of f >= f_c keeps its amplitude (within 6 f_c / (2 pi f) of it in the
//! T_c / 2 next to either end, where the window is shifted).
class MetricsEvaluator {
 public:
  explicit MetricsEvaluator(const RobotModel& model);
  //! hold_start [s]: start of the hold window; settle_band_mm > 0; vibration_cutoff_hz >= 0 (0: linear
  //! detrend over the whole hold window). Throws for an empty log.
  const Metrics& evaluate(const LoopLog& log, double hold_start, double settle_band_mm = kSettleBandMm,
                          double vibration_cutoff_hz = kVibrationCutoffHz);
  Metrics metrics;  //!< last result

 private:
  void check(const LoopLog& log, double hold_start, double settle_band_mm, double vibration_cutoff_hz) const;
  void tracking(const LoopLog& log);
  void jitter(const LoopLog& log, double hold_start, double settle_band_mm, double vibration_cutoff_hz);
  void torque(const LoopLog& log);

  RobotModel model_;
  Kinematics kinematics_;
};

//! One-shot evaluation (allocates a workspace).
Metrics evaluate(const LoopLog& log, const RobotModel& model, double hold_start, double settle_band_mm = kSettleBandMm,
                 double vibration_cutoff_hz = kVibrationCutoffHz);

}  // namespace psofnn
