#include "psofnn/io/log_csv.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>

#include "psofnn/io/yaml.hpp"

namespace psofnn::io {

namespace {

// The log's matrices in the order of their columns, after t.
template <typename Log>
auto matrices(Log& log) {
  return std::array{&log.q_ref, &log.qd_ref, &log.q, &log.qd, &log.theta, &log.tau, &log.tool, &log.links};
}

// Columns beside the 9 per joint: t, tool_x, tool_y, tool_z and faults.
constexpr int kFixedColumns = 5;

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> cells;
  for (std::size_t start = 0;;) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma - start));
    if (comma == std::string_view::npos) return cells;
    start = comma + 1;
  }
}

// The lines of text, without their line ends; a last empty line (a final newline) is left out.
std::vector<std::string_view> lines_of(std::string_view text) {
  std::vector<std::string_view> lines;
  for (std::size_t start = 0; start < text.size();) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

// The dof whose log_csv_columns the header is.
int header_dof(std::string_view header, const std::string& where) {
  const std::vector<std::string_view> names = split(header);
  const int per_joint = static_cast<int>(names.size()) - kFixedColumns;
  const int dof = per_joint / 9;
  if (per_joint % 9 == 0 && dof >= 1 && dof <= kMaxDof) {
    const std::vector<std::string> expected = log_csv_columns(dof);
    if (std::equal(names.begin(), names.end(), expected.begin(), expected.end())) return dof;
  }
  throw InvalidInputError(where + "line 1: not the header of a log (t,q_ref0,...,faults for 1 to " +
                          std::to_string(kMaxDof) + " joints), got '" + printable(header) + "'");
}

}  // namespace

std::vector<std::string> log_csv_columns(int dof) {
  std::vector<std::string> names{"t"};
  for (const char* group : {"q_ref", "qd_ref", "q", "qd", "theta", "tau"}) {
    for (int j = 0; j < dof; ++j) names.push_back(group + std::to_string(j));
  }
  for (const char* axis : {"x", "y", "z"}) names.push_back(std::string("tool_") + axis);
  for (int i = 0; i < dof; ++i) {
    for (const char* axis : {"x", "y", "z"}) names.push_back("link" + std::to_string(i) + "_" + axis);
  }
  names.push_back("faults");
  return names;
}

void write_log_csv(const LoopLog& log, std::ostream& out) {
  const std::vector<std::string> names = log_csv_columns(log.dof);
  for (std::size_t c = 0; c < names.size(); ++c) out << (c ? "," : "") << names[c];
  out << '\n';
  for (int k = 0; k < log.size; ++k) {
    out << format_number(log.t[k]);
    for (const LoopLog::Rows* m : matrices(log)) {
      for (Eigen::Index j = 0; j < m->cols(); ++j) out << ',' << format_number((*m)(k, j));
    }
    out << ',' << format_number(log.faults[k]) << '\n';
  }
}

void save_log_csv(const LoopLog& log, const std::string& path, std::string_view what) {
  const std::string where = std::string(what) + ": cannot write '" + printable(path) + "'";
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InvalidInputError(where);
  write_log_csv(log, out);
  if (!out.flush()) throw InvalidInputError(where + " (the write failed)");
}

LoopLog parse_log_csv(std::string_view text, std::string_view source) {
  const std::string where = printable(source) + ": ";
  const std::vector<std::string_view> lines = lines_of(text);
  if (lines.empty()) throw InvalidInputError(where + "empty, expected a header line");
  const int dof = header_dof(lines[0], where);
  const std::vector<std::string> names = log_csv_columns(dof);
  const int rows = static_cast<int>(lines.size()) - 1;
  LoopLog log(dof, std::max(rows, 1), 0.0);
  for (int k = 0; k < rows; ++k) {
    const std::string line = "line " + std::to_string(k + 2);
    const std::vector<std::string_view> cells = split(lines[k + 1]);
    if (cells.size() != names.size()) {
      throw InvalidInputError(where + line + ": expected " + std::to_string(names.size()) + " values, got " +
                              std::to_string(cells.size()));
    }
    std::size_t c = 0;
    const auto next = [&] {
      const std::optional<double> value = parse_number(cells[c]);
      if (!value) {
        throw InvalidInputError(where + line + ": " + names[c] + ": not a number, got '" + printable(cells[c]) + "'");
      }
      ++c;
      return *value;
    };
    log.t[k] = next();
    for (LoopLog::Rows* m : matrices(log)) {
      for (Eigen::Index j = 0; j < m->cols(); ++j) (*m)(k, j) = next();
    }
    const double faults = next();
    if (!(faults >= 0 && faults <= std::numeric_limits<std::int32_t>::max() && faults == std::floor(faults))) {
      throw InvalidInputError(where + line + ": faults: not a set of fault bits, got '" + printable(cells[c - 1]) +
                              "'");
    }
    log.faults[k] = static_cast<std::int32_t>(faults);
    if (log.faults[k] != 0 && log.fault_cycle < 0) {
      log.first_fault = static_cast<FaultCode>(log.faults[k] & -log.faults[k]);
      log.fault_cycle = k;
    }
  }
  log.size = rows;
  log.period = rows >= 2 ? log.t[1] : 0.0;
  return log;
}

LoopLog load_log_csv(const std::string& path) { return parse_log_csv(read_file(path, "log"), path); }

}  // namespace psofnn::io
