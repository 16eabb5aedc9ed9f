#pragma once
//! The loop log as CSV (psofnn_rt --csv, psofnn simulate --csv, LoopLog.to_csv): a header line of
//! column names, then one line per cycle. Columns for a log of n joints (j, i = 0 .. n-1):
//!
//!   t                        cycle time [s]
//!   q_ref<j>, qd_ref<j>      reference link angle [rad] and speed [rad/s]
//!   q<j>, qd<j>              true link angle [rad] and speed [rad/s]
//!   theta<j>                 true motor angle [rad]
//!   tau<j>                   torque sent to the actuators [N m]
//!   tool_x, tool_y, tool_z   tool point in the base frame [m]
//!   link<i>_x, _y, _z        origin of link frame i + 1 in the base frame [m]
//!   faults                   FaultCode bits detected in the cycle (an integer)
//!
//! each group of per-joint columns j = 0 .. n-1 before the next group (9 n + 5 columns). Numbers are
//! written by format_number, so they read back bit for bit (infinity `.inf`, NaN `.nan`).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <iosfwd>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "psofnn/control/log.hpp"

namespace psofnn::io {

//! The header's column names of a log of `dof` joints, in order.
std::vector<std::string> log_csv_columns(int dof);

//! Writes the log's `size` rows as CSV.
void write_log_csv(const LoopLog& log, std::ostream& out);
//! write_log_csv to a file; throws InvalidInputError naming `what` and the path when it cannot.
void save_log_csv(const LoopLog& log, const std::string& path, std::string_view what = "log");

//! A log from CSV text: dof from the header (exactly the columns of log_csv_columns), one row per
//! line, capacity = size. The period is t of the second row (t = cycle x period; 0 for fewer than
//! two rows); first_fault and fault_cycle are the lowest bit of the first row with faults, and its
//! row. Errors start with `source` and name the line and the column. A last row without its line
//! end was cut short while it was written (the writer was killed): an error, unless drop_partial,
//! when it is left out and `dropped`, if given, receives a message saying so.
LoopLog parse_log_csv(std::string_view text, std::string_view source = "<string>", bool drop_partial = false,
                      std::string* dropped = nullptr);
//! parse_log_csv of a file, streamed: any log psofnn_rt can write (up to kMaxLoopSteps rows) reads,
//! and memory holds the log, not the text.
LoopLog load_log_csv(const std::string& path, bool drop_partial = false, std::string* dropped = nullptr);

//! Writes a running loop's log to a CSV file from a writer thread, so that a killed process loses at
//! most the last flush interval. The loop's thread only publishes how many rows are complete (an
//! atomic store: no allocation, lock or system call in the cycle); the writer thread formats those
//! rows from the log itself, which the loop preallocates and does not rewrite while it runs forward
//! (do not reset the loop while streaming), and writes and flushes them every flush_interval.
class LogCsvStream {
 public:
  //! Writes the header at once (an unwritable path throws here, before the run); flush_interval in
  //! (0, 60] s. `log` must outlive the stream.
  LogCsvStream(const LoopLog& log, const std::string& path, double flush_interval = 0.1,
               std::string_view what = "log");
  ~LogCsvStream();  //!< finish(), errors swallowed
  LogCsvStream(const LogCsvStream&) = delete;
  LogCsvStream& operator=(const LogCsvStream&) = delete;

  //! Rows [0, rows) of the log are complete. Allocation-free, lock-free, never throws.
  void publish(int rows) noexcept { published_.store(rows, std::memory_order_release); }
  //! Writes the published rows not yet written, stops the thread; throws InvalidInputError naming the
  //! path when a write failed. Later calls do nothing.
  void finish();

 private:
  void write_loop();
  bool write_published();

  const LoopLog& log_;
  std::string where_;
  std::ofstream out_;
  std::chrono::duration<double> interval_;
  std::atomic<int> published_{0};
  int written_ = 0;
  std::string buffer_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  bool failed_ = false;
  std::thread thread_;
};

}  // namespace psofnn::io
