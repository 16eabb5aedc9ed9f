#include "psofnn/common.hpp"

#include <cmath>
#include <sstream>

namespace psofnn {

std::string format_value(double value) {
  std::ostringstream out;
  out.precision(12);
  out << value;
  return out.str();
}

void require(bool ok, const std::string& where, const std::string& what, double value) {
  if (!ok) throw InvalidInputError(where + ": " + what + ", got " + format_value(value));
}

void require_finite(const Eigen::Ref<const Eigen::MatrixXd>& values, const std::string& where) {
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

void require_nonnegative(double value, const std::string& where) {
  require(std::isfinite(value) && value >= 0.0, where, "must be finite and >= 0", value);
}

void require_nonnegative_joints(const VectorJ& values, int dof, const std::string& where, bool allow_empty) {
  if (allow_empty && values.size() == 0) return;
  require_size(values.size(), dof, where);
  for (int j = 0; j < dof; ++j) require_nonnegative(values[j], where + "[" + std::to_string(j) + "]");
}

void require_size(Eigen::Index size, Eigen::Index expected, const std::string& where) {
  if (size != expected) {
    throw InvalidInputError(where + ": expected " + std::to_string(expected) + " values, got " +
                            std::to_string(size));
  }
}

}  // namespace psofnn
