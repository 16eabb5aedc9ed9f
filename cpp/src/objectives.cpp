#include "psofnn/objectives.hpp"

#include <array>
#include <cmath>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__GLIBC__) && \
    !defined(__SANITIZE_ADDRESS__)
// glibc's libmvec has vector versions of cos (within 4 ulp); GCC calls them from the AVX2 clone of
// the loops below. cos dominates Rastrigin and Ackley, and this halves their cost.
extern "C" double cos(double) noexcept __attribute__((simd("notinbranch")));
#define PSOFNN_VECTOR_MATH __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define PSOFNN_VECTOR_MATH
#endif

namespace psofnn {

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

struct KindInfo {
  BenchmarkKind kind;
  std::string name;
  double lower, upper;
  Eigen::Index min_dimension;
};

const std::array<KindInfo, 5>& kinds() {
  static const std::array<KindInfo, 5> table{{
      {BenchmarkKind::Sphere, "sphere", -5.12, 5.12, 1},
      {BenchmarkKind::Rosenbrock, "rosenbrock", -5.0, 10.0, 2},
      {BenchmarkKind::Rastrigin, "rastrigin", -5.12, 5.12, 1},
      {BenchmarkKind::Ackley, "ackley", -32.768, 32.768, 1},
      {BenchmarkKind::Griewank, "griewank", -600.0, 600.0, 1},
  }};
  return table;
}

const KindInfo& info(BenchmarkKind kind) { return kinds()[static_cast<std::size_t>(kind)]; }

struct Sums {
  double squares;  // sum of z_i^2
  double other;    // sum of cos(omega z_i), or the product of cos(z_i / sqrt(i + 1))
};

// z = x - shift; a null shift means none (x - 0 x is exactly x for finite x).
PSOFNN_VECTOR_MATH Sums square_and_cosine_sums(const double* x, const double* shift, Eigen::Index n, double omega) {
  const double scale = shift ? 1.0 : 0.0;
  const double* offset = shift ? shift : x;
  double squares = 0.0, cosines = 0.0;
#pragma omp simd reduction(+ : squares, cosines)
  for (Eigen::Index i = 0; i < n; ++i) {
    const double z = x[i] - scale * offset[i];
    squares += z * z;
    cosines += cos(omega * z);
  }
  return {squares, cosines};
}

PSOFNN_VECTOR_MATH Sums griewank_sums(const double* x, const double* shift, Eigen::Index n) {
  const double scale = shift ? 1.0 : 0.0;
  const double* offset = shift ? shift : x;
  double squares = 0.0, product = 1.0;
#pragma omp simd reduction(+ : squares) reduction(* : product)
  for (Eigen::Index i = 0; i < n; ++i) {
    const double z = x[i] - scale * offset[i];
    squares += z * z;
    product *= cos(z / std::sqrt(static_cast<double>(i + 1)));
  }
  return {squares, product};
}

template <class Point>
double rosenbrock(const Point& z) {
  const Eigen::Index d = z.size();
  const auto head = z.head(d - 1);
  return (100.0 * (z.tail(d - 1) - head.square()).square() + (1.0 - head).square()).sum();
}

}  // namespace

BenchmarkFunction::BenchmarkFunction(BenchmarkKind kind, Eigen::VectorXd shift)
    : kind_(kind), shift_(std::move(shift)) {
  require_finite(shift_, "BenchmarkFunction(" + name() + ") shift");
  check_dimension(shift_.size() == 0 ? info(kind).min_dimension : shift_.size());
}

BenchmarkFunction BenchmarkFunction::from_name(const std::string& name, Eigen::VectorXd shift) {
  for (const KindInfo& entry : kinds()) {
    if (entry.name == name) return BenchmarkFunction(entry.kind, std::move(shift));
  }
  throw InvalidInputError("BenchmarkFunction: unknown name '" + name +
                          "' (expected sphere, rosenbrock, rastrigin, ackley or griewank)");
}

const std::string& BenchmarkFunction::name() const { return info(kind_).name; }

std::pair<double, double> BenchmarkFunction::domain() const { return {info(kind_).lower, info(kind_).upper}; }

void BenchmarkFunction::check_dimension(Eigen::Index dimension) const {
  const std::string where = "BenchmarkFunction(" + name() + ")";
  require(dimension >= info(kind_).min_dimension, where + " dimension",
          "must be >= " + std::to_string(info(kind_).min_dimension), static_cast<double>(dimension));
  if (shift_.size() != 0) require_size(dimension, shift_.size(), where + " point (size of the shift)");
}

double BenchmarkFunction::operator()(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  const bool shifted = shift_.size() != 0;
  const double* shift = shifted ? shift_.data() : nullptr;
  const Eigen::Index n = x.size();
  const double d = static_cast<double>(n);
  switch (kind_) {
    case BenchmarkKind::Sphere:
      return shifted ? (x - shift_).squaredNorm() : x.squaredNorm();
    case BenchmarkKind::Rosenbrock:
      return shifted ? rosenbrock(x.array() - shift_.array() + 1.0) : rosenbrock(x.array());
    case BenchmarkKind::Rastrigin: {
      const Sums s = square_and_cosine_sums(x.data(), shift, n, kTwoPi);
      return 10.0 * d + s.squares - 10.0 * s.other;
    }
    case BenchmarkKind::Ackley: {
      const Sums s = square_and_cosine_sums(x.data(), shift, n, kTwoPi);
      return -20.0 * std::exp(-0.2 * std::sqrt(s.squares / d)) - std::exp(s.other / d) + 20.0 + std::exp(1.0);
    }
    case BenchmarkKind::Griewank: {
      const Sums s = griewank_sums(x.data(), shift, n);
      return 1.0 + s.squares / 4000.0 - s.other;
    }
  }
  return 0.0;  // unreachable: every kind is handled above
}

}  // namespace psofnn
