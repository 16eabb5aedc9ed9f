#include "psofnn/io/log_csv.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>

#include "psofnn/control/control_loop.hpp"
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

// Longest line a log can have: every column a number of at most 31 characters and its comma.
constexpr std::size_t kMaxLineBytes = (9 * kMaxDof + kFixedColumns) * 32;

std::string header_line(int dof) {
  std::string line;
  for (const std::string& name : log_csv_columns(dof)) line += (line.empty() ? "" : ",") + name;
  return line + '\n';
}

void append_row(const LoopLog& log, int k, std::string& out) {
  out += format_number(log.t[k]);
  for (const LoopLog::Rows* m : matrices(log)) {
    for (Eigen::Index j = 0; j < m->cols(); ++j) {
      out += ',';
      out += format_number((*m)(k, j));
    }
  }
  out += ',';
  out += format_number(log.faults[k]);
  out += '\n';
}

// A last row without its line end: refused, or left out with a note in `dropped`.
void cut_row(const std::string& where, std::int64_t line, bool drop_partial, std::string* dropped) {
  const std::string message = where + "line " + std::to_string(line) +
                              ": the last row has no line end: it was cut short while the log was written";
  if (!drop_partial) throw InvalidInputError(message + " (drop_partial=true reads the rows before it)");
  if (dropped != nullptr) *dropped = message + "; left out";
}

// A log built line by line: the header, then its rows into a log allocated for all of them.
class LogBuilder {
 public:
  explicit LogBuilder(std::string where) : where_(std::move(where)) {}

  void header(std::string_view line, std::int64_t rows) {
    dof_ = header_dof(line, where_);
    names_ = log_csv_columns(dof_);
    if (rows > kMaxLoopSteps) {
      throw InvalidInputError(where_ + "holds " + std::to_string(rows) + " rows, more than any loop writes (" +
                              std::to_string(kMaxLoopSteps) + ", kMaxLoopSteps)");
    }
    const int capacity = std::max(static_cast<int>(rows), 1);
    if (LoopLog::bytes(dof_, capacity) > kMaxLogBytes) {
      throw InvalidInputError(where_ + "a " + std::to_string(dof_) + "-joint log of " + std::to_string(rows) +
                              " rows is larger than the 4 GiB a loop may log (kMaxLogBytes)");
    }
    log_.emplace(dof_, capacity, 0.0);
  }

  void row(std::string_view text) {
    LoopLog& log = *log_;
    const int k = log.size;
    const std::string line = "line " + std::to_string(k + 2);
    const std::vector<std::string_view> cells = split(text);
    if (cells.size() != names_.size()) {
      throw InvalidInputError(where_ + line + ": expected " + std::to_string(names_.size()) + " values, got " +
                              std::to_string(cells.size()));
    }
    std::size_t c = 0;
    const auto next = [&] {
      const std::optional<double> value = parse_number(cells[c]);
      if (!value) {
        throw InvalidInputError(where_ + line + ": " + names_[c] + ": not a number, got '" + printable(cells[c]) +
                                "'");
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
      throw InvalidInputError(where_ + line + ": faults: not a set of fault bits, got '" + printable(cells[c - 1]) +
                              "'");
    }
    log.faults[k] = static_cast<std::int32_t>(faults);
    if (log.faults[k] != 0 && log.fault_cycle < 0) {
      log.first_fault = static_cast<FaultCode>(log.faults[k] & -log.faults[k]);
      log.fault_cycle = k;
    }
    ++log.size;
  }

  bool started() const { return log_.has_value(); }
  int rows() const { return log_ ? log_->size : 0; }

  LoopLog finish() {
    LoopLog& log = *log_;
    log.period = log.size >= 2 ? log.t[1] : 0.0;
    return std::move(log);
  }

 private:
  std::string where_;
  int dof_ = 0;
  std::vector<std::string> names_;
  std::optional<LoopLog> log_;
};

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
  out << header_line(log.dof);
  std::string line;
  for (int k = 0; k < log.size; ++k) {
    line.clear();
    append_row(log, k, line);
    out << line;
  }
}

void save_log_csv(const LoopLog& log, const std::string& path, std::string_view what) {
  const std::string where = std::string(what) + ": cannot write '" + printable(path) + "'";
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InvalidInputError(where);
  write_log_csv(log, out);
  if (!out.flush()) throw InvalidInputError(where + " (the write failed)");
}

LoopLog parse_log_csv(std::string_view text, std::string_view source, bool drop_partial, std::string* dropped) {
  const std::string where = printable(source) + ": ";
  const std::vector<std::string_view> lines = lines_of(text);
  if (lines.empty()) throw InvalidInputError(where + "empty, expected a header line");
  std::int64_t rows = static_cast<std::int64_t>(lines.size()) - 1;
  if (rows > 0 && text.back() != '\n') {
    cut_row(where, rows + 1, drop_partial, dropped);
    --rows;
  }
  LogBuilder builder(where);
  builder.header(lines[0], rows);
  for (std::int64_t k = 0; k < rows; ++k) builder.row(lines[static_cast<std::size_t>(k) + 1]);
  return builder.finish();
}

LoopLog load_log_csv(const std::string& path, bool drop_partial, std::string* dropped) {
  const std::string where = printable(path) + ": ";
  // First pass: the lines, each bounded, so the log is allocated once for all rows.
  std::int64_t line_ends = 0;
  std::size_t line_bytes = 0;
  bool any = false;
  read_file_chunks(path, "log", [&](std::string_view chunk) {
    any = true;
    for (std::size_t at = 0; at < chunk.size();) {
      const void* end = std::memchr(chunk.data() + at, '\n', chunk.size() - at);
      const std::size_t stop = end ? static_cast<std::size_t>(static_cast<const char*>(end) - chunk.data()) : chunk.size();
      line_bytes += stop - at;
      if (line_bytes > kMaxLineBytes) {
        throw InvalidInputError(where + "line " + std::to_string(line_ends + 1) + ": longer than " +
                                std::to_string(kMaxLineBytes) + " bytes, longer than any log line");
      }
      if (end == nullptr) break;
      ++line_ends;
      line_bytes = 0;
      at = stop + 1;
    }
  });
  if (!any) throw InvalidInputError(where + "empty, expected a header line");
  const bool cut = line_bytes > 0;
  std::int64_t rows = line_ends + (cut ? 1 : 0) - 1;
  if (cut && rows > 0) {
    cut_row(where, rows + 1, drop_partial, dropped);
    --rows;
  }
  // Second pass: the header and the rows counted above (a file that grew since is read as it was).
  LogBuilder builder(where);
  std::string pending;
  const auto line = [&](std::string_view text) {
    if (!builder.started()) {
      builder.header(text, rows);
    } else if (builder.rows() < rows) {
      builder.row(text);
    }
  };
  read_file_chunks(path, "log", [&](std::string_view chunk) {
    for (std::size_t at = 0; at < chunk.size() && (!builder.started() || builder.rows() < rows);) {
      const std::size_t end = chunk.find('\n', at);
      if (end == std::string_view::npos) {
        pending.append(chunk.substr(at));
        return;
      }
      if (pending.empty()) {
        line(chunk.substr(at, end - at));
      } else {
        pending.append(chunk.substr(at, end - at));
        line(pending);
        pending.clear();
      }
      at = end + 1;
    }
  });
  if (!builder.started() && !pending.empty()) builder.header(pending, 0);  // a header without its line end
  if (!builder.started() || builder.rows() < rows) {
    throw InvalidInputError(where + "changed while it was read (fewer lines the second time)");
  }
  return builder.finish();
}

LogCsvStream::LogCsvStream(const LoopLog& log, const std::string& path, double flush_interval, std::string_view what)
    : log_(log),
      where_(std::string(what) + ": cannot write '" + printable(path) + "'"),
      interval_(flush_interval) {
  require(std::isfinite(flush_interval) && flush_interval > 0.0 && flush_interval <= 60.0,
          std::string(what) + ": flush_interval", "must be in (0, 60] s", flush_interval);
  if (path.find('\0') != std::string::npos) throw InvalidInputError(where_ + " (the path contains a NUL byte)");
  out_.open(path, std::ios::binary);
  if (!out_) throw InvalidInputError(where_);
  out_ << header_line(log.dof);
  if (!out_.flush()) throw InvalidInputError(where_ + " (the write failed)");
  thread_ = std::thread([this] { write_loop(); });
}

LogCsvStream::~LogCsvStream() {
  try {
    finish();
  } catch (const InvalidInputError&) {  // a destructor must not throw; finish() reports it when called
  }
}

void LogCsvStream::finish() {
  if (!thread_.joinable()) return;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }
  wake_.notify_one();
  thread_.join();
  if (failed_) throw InvalidInputError(where_ + " (the write failed)");
}

void LogCsvStream::write_loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    const bool done = wake_.wait_for(lock, interval_, [this] { return done_; });
    lock.unlock();
    if (!failed_) failed_ = !write_published();
    if (done) return;
    lock.lock();
  }
}

// The rows published since the last call, written in pieces of about 1 MiB, then flushed.
bool LogCsvStream::write_published() {
  const int rows = std::min(published_.load(std::memory_order_acquire), log_.capacity());
  while (written_ < rows) {
    buffer_.clear();
    for (; written_ < rows && buffer_.size() < (std::size_t{1} << 20); ++written_) append_row(log_, written_, buffer_);
    if (!out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()))) return false;
  }
  return static_cast<bool>(out_.flush());
}

}  // namespace psofnn::io
