#include "psofnn/common.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>

namespace psofnn {

namespace {

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

}  // namespace

std::optional<double> parse_number(std::string_view text) {
  std::string_view body = text;
  bool negative = false;
  if (!body.empty() && (body.front() == '+' || body.front() == '-')) {
    negative = body.front() == '-';
    body.remove_prefix(1);
  }
  if (body.empty()) return std::nullopt;
  const std::string word = lower(body);
  if (word == ".inf" || word == "inf" || word == "infinity") {
    return negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  }
  if (word == ".nan" || word == "nan") return std::numeric_limits<double>::quiet_NaN();
  // Digits, one optional point and an exponent only: from_chars alone would also take "inf", "nan(x)".
  const char first = body.front();
  if (!(std::isdigit(static_cast<unsigned char>(first)) || first == '.')) return std::nullopt;
  double value = 0.0;
  const auto [end, error] = std::from_chars(body.data(), body.data() + body.size(), value, std::chars_format::general);
  if (end != body.data() + body.size()) return std::nullopt;
  if (error == std::errc::result_out_of_range) {
    // Beyond the double range: a huge magnitude is infinite; a tiny one is zero.
    const auto e = std::find_if(body.begin(), body.end(), [](char c) { return c == 'e' || c == 'E'; });
    const bool tiny = e != body.end() && e + 1 != body.end() && *(e + 1) == '-';
    value = tiny ? 0.0 : std::numeric_limits<double>::infinity();
  } else if (error != std::errc()) {
    return std::nullopt;
  }
  return negative ? -value : value;
}

std::string format_number(double value) {
  if (std::isnan(value)) return ".nan";
  if (std::isinf(value)) return value > 0 ? ".inf" : "-.inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}


std::string format_value(double value) {
  std::ostringstream out;
  out.precision(12);
  out << value;
  return out.str();
}

std::string format_joints(const VectorJ& values) {
  std::string out;
  for (Eigen::Index j = 0; j < values.size(); ++j) out += (j ? "/" : "") + format_value(values[j]);
  return out;
}

void throw_out_of_memory(std::string_view what, double bytes) {
  std::ostringstream out;
  out.precision(3);
  out << what << ": cannot allocate " << bytes / 1e6 << " MB (out of memory)";
  throw OutOfMemoryError(out.str());
}

void throw_unknown_name(std::string_view where, std::string_view names, std::string_view name) {
  throw InvalidInputError(std::string(where) + ": must be one of " + std::string(names) + ", got '" +
                          std::string(name) + "'");
}

void require(bool ok, std::string_view where, std::string_view what, double value) {
  if (!ok) throw InvalidInputError(std::string(where) + ": " + std::string(what) + ", got " + format_value(value));
}

void require_finite(double value, std::string_view where) { require(std::isfinite(value), where, "must be finite", value); }

void require_finite(const Eigen::Ref<const Eigen::MatrixXd>& values, std::string_view where) {
  for (Eigen::Index j = 0; j < values.cols(); ++j) {
    for (Eigen::Index i = 0; i < values.rows(); ++i) {
      if (!std::isfinite(values(i, j))) {
        std::ostringstream out;
        out << where << "[";
        if (values.cols() == 1) {
          out << i;
        } else {
          out << i << ", " << j;
        }
        out << "]: must be finite, got " << format_value(values(i, j));
        throw InvalidInputError(out.str());
      }
    }
  }
}

void require_nonnegative(double value, std::string_view where) {
  require(std::isfinite(value) && value >= 0.0, where, "must be finite and >= 0", value);
}

void require_positive(double value, std::string_view where) {
  require(std::isfinite(value) && value > 0.0, where, "must be finite and > 0", value);
}

namespace {

// The joint-vector checks: dof entries (or none when allow_empty), each finite and >= 0 or > 0.
void require_joints(const VectorJ& values, int dof, std::string_view where, bool allow_empty, bool positive) {
  if (allow_empty && values.size() == 0) return;
  require_size(values.size(), dof, where);
  for (int j = 0; j < dof; ++j) {
    const double v = values[j];
    if (std::isfinite(v) && (positive ? v > 0.0 : v >= 0.0)) continue;  // the entry's name only for an error
    const std::string at = std::string(where) + "[" + std::to_string(j) + "]";
    positive ? require_positive(v, at) : require_nonnegative(v, at);
  }
}

}  // namespace

void require_nonnegative_joints(const VectorJ& values, int dof, std::string_view where, bool allow_empty) {
  require_joints(values, dof, where, allow_empty, false);
}

void require_positive_joints(const VectorJ& values, int dof, std::string_view where, bool allow_empty) {
  require_joints(values, dof, where, allow_empty, true);
}

void require_size(Eigen::Index size, Eigen::Index expected, std::string_view where) {
  if (size != expected) {
    throw InvalidInputError(std::string(where) + ": expected " + std::to_string(expected) + " values, got " +
                            std::to_string(size));
  }
}

}  // namespace psofnn
