#include "psofnn/learning/objectives.hpp"

#include <Eigen/QR>
#include <array>
#include <cmath>

#include "counter_rng.hpp"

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

constexpr double kPi = 3.141592653589793238462643383279;
constexpr double kTwoPi = 2.0 * kPi;
// Schwefel's textbook minimum per coordinate, and 418.9829... = g there, to double precision.
constexpr double kSchwefelOptimum = 420.9687462275036;
constexpr double kSchwefelPeak = 418.9828872724338;

struct KindInfo {
  BenchmarkKind kind;
  std::string name;
  double lower, upper;
  Eigen::Index min_dimension;
  double optimum;  // the textbook minimum's coordinate
};

// Indexed by BenchmarkKind.
const std::array<KindInfo, 8>& kinds() {
  static const std::array<KindInfo, 8> table{{
      {BenchmarkKind::Sphere, "sphere", -5.12, 5.12, 1, 0.0},
      {BenchmarkKind::Rosenbrock, "rosenbrock", -5.0, 10.0, 2, 1.0},
      {BenchmarkKind::Rastrigin, "rastrigin", -5.12, 5.12, 1, 0.0},
      {BenchmarkKind::Ackley, "ackley", -32.768, 32.768, 1, 0.0},
      {BenchmarkKind::Griewank, "griewank", -600.0, 600.0, 1, 0.0},
      {BenchmarkKind::Ellipsoid, "ellipsoid", -100.0, 100.0, 1, 0.0},
      {BenchmarkKind::Schwefel, "schwefel", -500.0, 500.0, 1, kSchwefelOptimum},
      {BenchmarkKind::Levy, "levy", -10.0, 10.0, 1, 1.0},
  }};
  return table;
}

const KindInfo& info(BenchmarkKind kind) { return kinds()[static_cast<std::size_t>(kind)]; }

struct Sums {
  double squares;  // sum of z_i^2
  double other;    // sum of cos(omega z_i), or the product of cos(z_i / sqrt(i + 1))
};

PSOFNN_VECTOR_MATH Sums square_and_cosine_sums(const double* z, Eigen::Index n, double omega) {
  double squares = 0.0, cosines = 0.0;
#pragma omp simd reduction(+ : squares, cosines)
  for (Eigen::Index i = 0; i < n; ++i) {
    squares += z[i] * z[i];
    cosines += cos(omega * z[i]);
  }
  return {squares, cosines};
}

PSOFNN_VECTOR_MATH Sums griewank_sums(const double* z, Eigen::Index n) {
  double squares = 0.0, product = 1.0;
#pragma omp simd reduction(+ : squares) reduction(* : product)
  for (Eigen::Index i = 0; i < n; ++i) {
    squares += z[i] * z[i];
    product *= cos(z[i] / std::sqrt(static_cast<double>(i + 1)));
  }
  return {squares, product};
}

double rosenbrock(const double* z, Eigen::Index n) {
  double sum = 0.0;
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    const double a = z[i + 1] - z[i] * z[i], b = 1.0 - z[i];
    sum += 100.0 * a * a + b * b;
  }
  return sum;
}

// Weights 10^(6 i / (n - 1)) as powers of one ratio: exact at i = 0, within a few ulp elsewhere.
double ellipsoid(const double* z, Eigen::Index n) {
  const double ratio = n > 1 ? std::pow(10.0, 6.0 / static_cast<double>(n - 1)) : 1.0;
  double sum = 0.0, weight = 1.0;
  for (Eigen::Index i = 0; i < n; ++i, weight *= ratio) sum += weight * z[i] * z[i];
  return sum;
}

// CEC 2014's bounded g: beyond |z| = 500 the sine term is mirrored back and a penalty grows.
double schwefel(const double* z, Eigen::Index n) {
  const double penalty_scale = 1.0 / (10000.0 * static_cast<double>(n));
  double sum = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double v = z[i];
    if (std::abs(v) <= 500.0) {
      sum += v * std::sin(std::sqrt(std::abs(v)));
    } else {
      const double folded = v > 0.0 ? 500.0 - std::fmod(v, 500.0) : std::fmod(-v, 500.0) - 500.0;
      const double excess = v > 0.0 ? v - 500.0 : v + 500.0;
      sum += folded * std::sin(std::sqrt(std::abs(folded))) - excess * excess * penalty_scale;
    }
  }
  return kSchwefelPeak * static_cast<double>(n) - sum;
}

double levy(const double* z, Eigen::Index n) {
  const auto w = [z](Eigen::Index i) { return 1.0 + (z[i] - 1.0) / 4.0; };
  const double first = std::sin(kPi * w(0)), last = w(n - 1) - 1.0, last_sine = std::sin(kTwoPi * w(n - 1));
  double sum = first * first + last * last * (1.0 + last_sine * last_sine);
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    const double wi = w(i), s = std::sin(kPi * wi + 1.0);
    sum += (wi - 1.0) * (wi - 1.0) * (1.0 + 10.0 * s * s);
  }
  return sum;
}

// out = R x, summed over columns in index order so that R o is computed exactly as R x is.
void rotate(const Eigen::MatrixXd& rotation, const double* x, double* out) {
  const Eigen::Index n = rotation.rows();
  for (Eigen::Index i = 0; i < n; ++i) out[i] = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* column = rotation.col(j).data();
    const double xj = x[j];
    for (Eigen::Index i = 0; i < n; ++i) out[i] += column[i] * xj;
  }
}

// Standard normal by Box-Muller from two 32-bit halves of one SplitMix64 draw.
double normal(std::uint64_t bits) {
  const double u1 = 1.0 - detail::high_unit(bits);  // in (0, 1]
  const double u2 = detail::low_unit(bits);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

}  // namespace

BenchmarkFunction::BenchmarkFunction(BenchmarkKind kind, Eigen::VectorXd shift, Eigen::MatrixXd rotation)
    : kind_(kind), shift_(std::move(shift)), rotation_(std::move(rotation)) {
  const std::string where = "BenchmarkFunction(" + name() + ")";
  require_finite(shift_, where + " shift");
  if (rotation_.size() != 0) {
    require_size(rotation_.cols(), rotation_.rows(), where + " rotation columns (its rows)");
    if (shift_.size() != 0) require_size(rotation_.rows(), shift_.size(), where + " rotation rows (size of the shift)");
    require_finite(rotation_, where + " rotation");
    const double error =
        (rotation_.transpose() * rotation_ - Eigen::MatrixXd::Identity(rotation_.rows(), rotation_.cols()))
            .cwiseAbs()
            .maxCoeff();
    require(error <= 1e-9, where + " rotation", "must be orthogonal, |R^T R - I| = " + format_value(error), error);
    rotated_shift_ = Eigen::VectorXd::Zero(rotation_.rows());
    if (shift_.size() != 0) rotate(rotation_, shift_.data(), rotated_shift_.data());
  }
  const Eigen::Index size = rotation_.size() != 0 ? rotation_.rows() : shift_.size();
  check_dimension(size == 0 ? info(kind).min_dimension : size);
}

BenchmarkFunction BenchmarkFunction::from_name(const std::string& name, Eigen::VectorXd shift,
                                               Eigen::MatrixXd rotation) {
  for (const KindInfo& entry : kinds()) {
    if (entry.name == name) return BenchmarkFunction(entry.kind, std::move(shift), std::move(rotation));
  }
  std::string expected;
  for (const std::string& known : names()) expected += (expected.empty() ? "" : ", ") + known;
  throw InvalidInputError("BenchmarkFunction: unknown name '" + name + "' (expected " + expected + ")");
}

BenchmarkFunction BenchmarkFunction::shifted_rotated(BenchmarkKind kind, Eigen::Index dimension, std::uint64_t seed) {
  const KindInfo& entry = info(kind);
  require(dimension >= entry.min_dimension && dimension <= kMaxRotatedDimension,
          "BenchmarkFunction(" + entry.name + ") dimension",
          "must be in [" + std::to_string(entry.min_dimension) + ", " + std::to_string(kMaxRotatedDimension) + "]",
          static_cast<double>(dimension));
  // Stream 0 draws the shift, stream 1 the Gaussian matrix (column-major), one draw per entry.
  const std::uint64_t shift_key = detail::stream_key(seed, 0), matrix_key = detail::stream_key(seed, 1);
  const auto draw = [](std::uint64_t key, Eigen::Index n) {
    return detail::mix64(key + static_cast<std::uint64_t>(n) * detail::kGamma);
  };
  const double centre = 0.5 * (entry.lower + entry.upper), half = 0.4 * (entry.upper - entry.lower);
  Eigen::VectorXd shift(dimension);
  for (Eigen::Index d = 0; d < dimension; ++d) shift[d] = centre + half * (2.0 * detail::high_unit(draw(shift_key, d)) - 1.0);
  Eigen::MatrixXd gaussian(dimension, dimension);
  for (Eigen::Index e = 0; e < gaussian.size(); ++e) gaussian.data()[e] = normal(draw(matrix_key, e));
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(gaussian);
  Eigen::MatrixXd q = qr.householderQ();
  const auto r = qr.matrixQR().diagonal();
  for (Eigen::Index j = 0; j < dimension; ++j) {
    if (r[j] < 0.0) q.col(j) = -q.col(j);
  }
  return BenchmarkFunction(kind, std::move(shift), std::move(q));
}

const std::vector<std::string>& BenchmarkFunction::names() {
  static const std::vector<std::string> all = [] {
    std::vector<std::string> out;
    for (const KindInfo& entry : kinds()) out.push_back(entry.name);
    return out;
  }();
  return all;
}

const std::string& BenchmarkFunction::name() const { return info(kind_).name; }

std::pair<double, double> BenchmarkFunction::domain() const { return {info(kind_).lower, info(kind_).upper}; }

void BenchmarkFunction::check_dimension(Eigen::Index dimension) const {
  const std::string where = "BenchmarkFunction(" + name() + ")";
  require(dimension >= info(kind_).min_dimension, where + " dimension",
          "must be >= " + std::to_string(info(kind_).min_dimension), static_cast<double>(dimension));
  if (shift_.size() != 0) require_size(dimension, shift_.size(), where + " point (size of the shift)");
  if (rotation_.size() != 0) require_size(dimension, rotation_.rows(), where + " point (size of the rotation)");
  if (shift_.size() != 0 || rotation_.size() != 0) {
    require(dimension <= kMaxRotatedDimension, where + " dimension",
            "must be <= " + std::to_string(kMaxRotatedDimension) + " when shifted or rotated",
            static_cast<double>(dimension));
  }
}

double BenchmarkFunction::operator()(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  const Eigen::Index n = x.size();
  if (shift_.size() == 0 && rotation_.size() == 0) return textbook(x.data(), n);
  std::array<double, kMaxRotatedDimension> z;
  const double optimum = info(kind_).optimum;
  if (rotation_.size() != 0) {
    rotate(rotation_, x.data(), z.data());
    for (Eigen::Index i = 0; i < n; ++i) z[i] = z[i] - rotated_shift_[i] + optimum;
  } else {
    for (Eigen::Index i = 0; i < n; ++i) z[i] = x[i] - shift_[i] + optimum;
  }
  return textbook(z.data(), n);
}

double BenchmarkFunction::textbook(const double* z, Eigen::Index n) const {
  const double d = static_cast<double>(n);
  switch (kind_) {
    case BenchmarkKind::Sphere:
      return Eigen::Map<const Eigen::VectorXd>(z, n).squaredNorm();
    case BenchmarkKind::Rosenbrock:
      return rosenbrock(z, n);
    case BenchmarkKind::Rastrigin: {
      const Sums s = square_and_cosine_sums(z, n, kTwoPi);
      return 10.0 * d + s.squares - 10.0 * s.other;
    }
    case BenchmarkKind::Ackley: {
      const Sums s = square_and_cosine_sums(z, n, kTwoPi);
      return -20.0 * std::exp(-0.2 * std::sqrt(s.squares / d)) - std::exp(s.other / d) + 20.0 + std::exp(1.0);
    }
    case BenchmarkKind::Griewank: {
      const Sums s = griewank_sums(z, n);
      return 1.0 + s.squares / 4000.0 - s.other;
    }
    case BenchmarkKind::Ellipsoid:
      return ellipsoid(z, n);
    case BenchmarkKind::Schwefel:
      return schwefel(z, n);
    case BenchmarkKind::Levy:
      return levy(z, n);
  }
  return 0.0;  // unreachable: every kind is handled above
}

}  // namespace psofnn
