#include "psofnn/control/recorded_run.hpp"

#include <string>
#include <utility>

#include "psofnn/control/control_loop.hpp"
#include "psofnn/control/hardware.hpp"

namespace psofnn {

namespace {
// The fields in the order they are checked, whether they may be empty.
struct Field {
  const char* name;
  const LoopLog::Rows RecordedRun::*rows;
  bool optional;
};
constexpr Field kFields[] = {{"q_ref", &RecordedRun::q_ref, false}, {"q", &RecordedRun::q, false},
                             {"qd", &RecordedRun::qd, false},       {"tau", &RecordedRun::tau, false},
                             {"qd_ref", &RecordedRun::qd_ref, true}, {"theta", &RecordedRun::theta, true}};
}  // namespace

void RecordedRun::validate(int dof) const {
  require_positive(period, "recorded run: period");
  const Eigen::Index n = q_ref.rows();
  require(n >= 1, "recorded run: q_ref", "must have at least one row", static_cast<double>(n));
  require(n <= kMaxLoopSteps, "recorded run: q_ref",
          "rows must be <= " + std::to_string(kMaxLoopSteps) + " (a log's limit)", static_cast<double>(n));
  require(LoopLog::bytes(dof, static_cast<int>(n)) <= kMaxLogBytes, "recorded run: q_ref",
          "rows make a log larger than 4 GiB", static_cast<double>(n));
  for (const Field& f : kFields) {
    const LoopLog::Rows& rows = this->*f.rows;
    if (f.optional && rows.size() == 0) continue;
    const std::string where = std::string("recorded run: ") + f.name;
    if (rows.rows() != n || rows.cols() != dof) {
      throw InvalidInputError(where + ": must be " + std::to_string(n) + " x " + std::to_string(dof) +
                              " (q_ref's rows x joints), got " + std::to_string(rows.rows()) + " x " +
                              std::to_string(rows.cols()));
    }
    require_finite(rows, where);
  }
}

LoopLog make_log(const RobotModel& model, const RecordedRun& run) {
  run.validate(model.dof());
  const int n = static_cast<int>(run.q_ref.rows());
  LoopLog log(model.dof(), n, run.period);
  Dynamics dynamics(model);
  for (int k = 0; k < n; ++k) {
    log.t(k) = k * run.period;
    record_placements(dynamics, run.q.row(k).transpose(), log, k);
  }
  log.q_ref = run.q_ref;
  log.q = run.q;
  log.qd = run.qd;
  log.tau = run.tau;
  if (run.qd_ref.size() != 0) log.qd_ref = run.qd_ref;
  if (run.theta.size() != 0) log.theta = run.theta;
  log.size = n;
  return log;
}

}  // namespace psofnn
