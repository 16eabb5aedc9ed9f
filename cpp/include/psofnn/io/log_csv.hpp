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
#include <iosfwd>
#include <string>
#include <string_view>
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
//! row. Errors start with `source` and name the line and the column.
LoopLog parse_log_csv(std::string_view text, std::string_view source = "<string>");
//! parse_log_csv of a file (read_file limits apply).
LoopLog load_log_csv(const std::string& path);

}  // namespace psofnn::io
