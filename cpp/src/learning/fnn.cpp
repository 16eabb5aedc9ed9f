#include "psofnn/learning/fnn.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

namespace psofnn {

namespace {

int checked_size(int value, const char* name) {
  require(value >= 1, std::string("FuzzyNeuralNetwork: ") + name, "must be >= 1", value);
  return value;
}

void check_rate(double learning_rate, const char* where) {
  require(std::isfinite(learning_rate) && learning_rate > 0.0, where, "learning_rate must be finite and > 0",
          learning_rate);
}

// allFinite() is the vectorized test; require_finite then names the entry.
void check_vector(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Index expected, const char* where) {
  require_size(v.size(), expected, where);
  if (!v.allFinite()) require_finite(v, where);
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
// AVX2 for the elementwise kernels of the control cycle (4 lanes suit M = 15 rules better than
// AVX-512's 8). This file is compiled without
// floating-point contraction (CMakeLists.txt) and the kernels reduce nothing across lanes, so
// every clone gives the same bits.
#define PSOFNN_FNN_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define PSOFNN_FNN_CLONES
#endif

// z = (x_i - a_ij) / sigma_ij over the flat N x M blocks, x replicated per rule in xr.
PSOFNN_FNN_CLONES void scale_inputs(Eigen::Index size, const double* __restrict xr, const double* __restrict a,
                                    const double* __restrict sigma, double* __restrict z) {
  for (Eigen::Index k = 0; k < size; ++k) z[k] = (xr[k] - a[k]) / sigma[k];
}

// exp(x - peak) for x <= peak, as exp(r) 2^n with n = round(x / ln 2), |r| <= ln 2 / 2 (Cody-Waite split of
// ln 2) and a degree-12 Taylor polynomial (truncation below 1e-20 relative): within 2 ulp of
// std::exp. Values below -708 (where std::exp leaves the normal range) give 0, so no subnormal
// firing strength slows the arithmetic that follows.
PSOFNN_FNN_CLONES void exp_below_peak(Eigen::Index size, const double* __restrict x, double peak,
                                      double* __restrict out) {
  constexpr double kLog2e = 1.4426950408889634, kShift = 6755399441055744.0;  // 1.5 * 2^52
  constexpr double kLn2Hi = 0.6931471803691238, kLn2Lo = 1.9082149292705877e-10;
  for (Eigen::Index k = 0; k < size; ++k) {
    const double d = x[k] - peak;
    const double v = d < -708.0 ? -708.0 : d;
    const double shifted = v * kLog2e + kShift;  // round to nearest: n sits in the low mantissa bits
    const double n = shifted - kShift;
    const double r = (v - n * kLn2Hi) - n * kLn2Lo;
    double p = 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    std::uint64_t bits;
    std::memcpy(&bits, &shifted, sizeof bits);
    bits = (bits << 52) + (std::uint64_t{1023} << 52);  // 2^n
    double scale;
    std::memcpy(&scale, &bits, sizeof scale);
    out[k] = d < -708.0 ? 0.0 : p * scale;
  }
}

// dE/da = 2 r_j z / sigma and dE/dsigma = dE/da z over the flat blocks, r_j replicated per rule in
// rr (twice dE/ds_j); a rule with r_j = 0 does not fire and may hold an overflowed z: zero.
PSOFNN_FNN_CLONES void membership_gradient(Eigen::Index size, const double* __restrict rr, const double* __restrict z,
                                           const double* __restrict sigma, double* __restrict d_centres,
                                           double* __restrict d_widths) {
  for (Eigen::Index k = 0; k < size; ++k) {
    const double dc = rr[k] * (z[k] / sigma[k]);
    d_centres[k] = rr[k] == 0.0 ? 0.0 : dc;
    d_widths[k] = rr[k] == 0.0 ? 0.0 : dc * z[k];
  }
}


// One pass of descend over a block of parameters: the step, the leakage towards the anchor (leak
// > 0), the learning box and a floor, rounding as Eigen's expressions did one pass each.
PSOFNN_FNN_CLONES void update_parameters(Eigen::Index size, double step, double leak, double floor,
                                         const double* __restrict gradient, const double* __restrict anchor,
                                         const double* __restrict lower, const double* __restrict upper,
                                         double* __restrict p) {
  for (Eigen::Index k = 0; k < size; ++k) {
    double v = p[k] - step * gradient[k];
    if (leak > 0.0) v -= leak * (v - anchor[k]);
    p[k] = std::max(std::min(std::max(v, lower[k]), upper[k]), floor);
  }
}


// 2 N M + M K in 64 bits, before anything is sized from it.
int checked_rules(int inputs, int rules, int outputs) {
  checked_size(inputs, "inputs");
  checked_size(rules, "rules");
  checked_size(outputs, "outputs");
  const long long count = (2LL * inputs + outputs) * rules;
  if (count > kMaxFnnParameters) {
    throw InvalidInputError("FuzzyNeuralNetwork: rules: " + std::to_string(inputs) + " inputs, " +
                            std::to_string(rules) + " rules and " + std::to_string(outputs) + " outputs make " +
                            std::to_string(count) + " parameters, more than the limit " +
                            std::to_string(kMaxFnnParameters));
  }
  return rules;
}

}  // namespace

FuzzyNeuralNetwork::FuzzyNeuralNetwork(int inputs, int rules, int outputs, std::uint64_t seed)
    : inputs_(checked_size(inputs, "inputs")),
      rules_(checked_rules(inputs, rules, outputs)),
      outputs_(checked_size(outputs, "outputs")),
      seed_(seed),
      parameters_(Eigen::VectorXd::Zero(2 * inputs * rules + rules * outputs)),
      anchor_(parameters_),
      lower_(Eigen::VectorXd::Constant(parameters_.size(), -std::numeric_limits<double>::infinity())),
      upper_(Eigen::VectorXd::Constant(parameters_.size(), std::numeric_limits<double>::infinity())),
      gradient_(Eigen::VectorXd::Zero(parameters_.size())),
      scaled_(Eigen::MatrixXd::Zero(inputs, rules)),
      replicated_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(inputs) * rules)),
      log_firing_(Eigen::VectorXd::Zero(rules)),
      firing_(Eigen::VectorXd::Zero(rules)),
      rule_error_(Eigen::VectorXd::Zero(rules)),
      output_(Eigen::VectorXd::Zero(outputs)),
      last_input_(Eigen::VectorXd::Zero(inputs)),
      output_error_(Eigen::VectorXd::Zero(outputs)) {
  initialize_from_ranges(Eigen::VectorXd::Constant(inputs, -1.0), Eigen::VectorXd::Constant(inputs, 1.0));
}

Eigen::Map<const Eigen::MatrixXd> FuzzyNeuralNetwork::centres() const {
  return {parameters_.data(), inputs_, rules_};
}

Eigen::Map<const Eigen::MatrixXd> FuzzyNeuralNetwork::widths() const {
  return {parameters_.data() + inputs_ * rules_, inputs_, rules_};
}

Eigen::Map<const Eigen::MatrixXd> FuzzyNeuralNetwork::weights() const {
  return {parameters_.data() + 2 * inputs_ * rules_, outputs_, rules_};
}

Eigen::Map<Eigen::MatrixXd> FuzzyNeuralNetwork::mutable_block(Eigen::Index offset, Eigen::Index rows) {
  return {parameters_.data() + offset, rows, rules_};
}

const Eigen::VectorXd& FuzzyNeuralNetwork::forward(const Eigen::Ref<const Eigen::VectorXd>& x) {
  check_vector(x, inputs_, "FuzzyNeuralNetwork.forward x");
  if (cached_ && x == last_input_) return output_;
  log_firing(x);
  const double peak = log_firing_.maxCoeff();
  if (std::isfinite(peak)) {
    exp_below_peak(rules_, log_firing_.data(), peak, firing_.data());
    firing_ /= firing_.sum();
  } else {
    normalize_far_input(x);
  }
  saturated_ = !std::isfinite(peak);
  output_.noalias() = weights() * firing_;
  last_input_ = x;
  cached_ = true;
  return output_;
}

// s_j = log of the product of memberships (eqs 11-12), kept in log space.
void FuzzyNeuralNetwork::log_firing(const Eigen::Ref<const Eigen::VectorXd>& x) {
  const Eigen::Index nm = static_cast<Eigen::Index>(inputs_) * rules_;
  for (int j = 0; j < rules_; ++j) {  // Eigen's replicate() would take a modulo per entry
    for (int i = 0; i < inputs_; ++i) replicated_[static_cast<Eigen::Index>(j) * inputs_ + i] = x[i];
  }
  scale_inputs(nm, replicated_.data(), centres().data(), widths().data(), scaled_.data());
  for (int j = 0; j < rules_; ++j) {
    const double* z = scaled_.data() + static_cast<Eigen::Index>(j) * inputs_;
    double sum = 0.0;
    for (int i = 0; i < inputs_; ++i) sum += z[i] * z[i];
    log_firing_[j] = -sum;
  }
}

// Every s_j overflowed to -inf: compare the rules on squared distances rescaled in log space
// (log |z_ij| = log |x_i/2 - a_ij/2| + log 2 - log sigma_ij cannot overflow). The softmax of
// values this far apart is exactly one-hot on the nearest rule (ties share equally).
void FuzzyNeuralNetwork::normalize_far_input(const Eigen::Ref<const Eigen::VectorXd>& x) {
  const Eigen::Map<const Eigen::MatrixXd> a = centres(), sigma = widths();
  for (int j = 0; j < rules_; ++j) {
    scaled_.col(j) = (0.5 * x - 0.5 * a.col(j)).cwiseAbs().array().log() + std::log(2.0) - sigma.col(j).array().log();
  }
  const double log_top = scaled_.maxCoeff();
  log_firing_ = -(2.0 * (scaled_.array() - log_top)).exp().colwise().sum().transpose();
  const double peak = log_firing_.maxCoeff();
  firing_ = (log_firing_.array() == peak).cast<double>();
  firing_ /= firing_.sum();
}

void FuzzyNeuralNetwork::backpropagate(const Eigen::Ref<const Eigen::VectorXd>& dy, bool memberships) {
  const Eigen::Index nm = static_cast<Eigen::Index>(inputs_) * rules_;
  // dE/dw_jk = dy_k O_j
  Eigen::Map<Eigen::MatrixXd>(gradient_.data() + 2 * nm, outputs_, rules_).noalias() = dy * firing_.transpose();
  if (!memberships) return;
  // dE/dO_j = sum_k dy_k w_jk; through the softmax dE/ds_j = O_j (dE/dO_j - sum_l O_l dE/dO_l).
  rule_error_.noalias() = weights().transpose() * dy;
  const double mean = firing_.dot(rule_error_);
  rule_error_ = firing_.cwiseProduct((rule_error_.array() - mean).matrix());
  Eigen::Map<Eigen::MatrixXd> d_centres(gradient_.data(), inputs_, rules_);
  Eigen::Map<Eigen::MatrixXd> d_widths(gradient_.data() + nm, inputs_, rules_);
  if (saturated_) {  // saturated firing: its derivative is zero to double precision
    d_centres.setZero();
    d_widths.setZero();
    return;
  }
  // ds_j/da_ij = 2 z_ij / sigma_ij and ds_j/dsigma_ij = 2 z_ij^2 / sigma_ij, z = (x - a) / sigma.
  for (int j = 0; j < rules_; ++j) replicated_.segment(j * inputs_, inputs_).setConstant(2.0 * rule_error_[j]);
  membership_gradient(nm, replicated_.data(), scaled_.data(), widths().data(), d_centres.data(), d_widths.data());
}

const Eigen::VectorXd& FuzzyNeuralNetwork::gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                                                    const Eigen::Ref<const Eigen::VectorXd>& target) {
  check_vector(target, outputs_, "FuzzyNeuralNetwork.gradient target");
  output_error_ = forward(x) - target;
  backpropagate(output_error_, true);
  return gradient_;
}

void FuzzyNeuralNetwork::descend(double learning_rate) {
  if (!rule_.memberships) gradient_.head(2 * static_cast<Eigen::Index>(inputs_) * rules_).setZero();
  const double step = rule_.normalized ? learning_rate / (1.0 + gradient_.squaredNorm()) : learning_rate;
  const double leak = rule_.leakage > 0.0 ? std::min(1.0, learning_rate * rule_.leakage) : 0.0;
  // Centres, widths (floored) and weights; fixed memberships are left exactly as they were set.
  const Eigen::Index nm = static_cast<Eigen::Index>(inputs_) * rules_;
  const Eigen::Index begin[] = {0, nm, 2 * nm, parameters_.size()};
  const double floor[] = {-std::numeric_limits<double>::infinity(), width_floor_,
                          -std::numeric_limits<double>::infinity()};
  for (int b = rule_.memberships ? 0 : 2; b < 3; ++b) {
    const Eigen::Index k = begin[b];
    update_parameters(begin[b + 1] - k, step, leak, floor[b], gradient_.data() + k, anchor_.data() + k,
                      lower_.data() + k, upper_.data() + k, parameters_.data() + k);
  }
  cached_ = false;
}

double FuzzyNeuralNetwork::train_step(const Eigen::Ref<const Eigen::VectorXd>& x,
                                      const Eigen::Ref<const Eigen::VectorXd>& target, double learning_rate) {
  check_rate(learning_rate, "FuzzyNeuralNetwork.train_step");
  gradient(x, target);
  descend(learning_rate);
  return 0.5 * output_error_.squaredNorm();
}

void FuzzyNeuralNetwork::train_with_output_error(const Eigen::Ref<const Eigen::VectorXd>& x,
                                                 const Eigen::Ref<const Eigen::VectorXd>& output_error,
                                                 double learning_rate) {
  check_rate(learning_rate, "FuzzyNeuralNetwork.train_with_output_error");
  check_vector(output_error, outputs_, "FuzzyNeuralNetwork.train_with_output_error output_error");
  if (output_error.cwiseAbs().maxCoeff() <= rule_.dead_zone) return;
  forward(x);
  backpropagate(output_error, rule_.memberships);
  descend(learning_rate);
}

void FuzzyNeuralNetwork::set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p) {
  const char* where = "FuzzyNeuralNetwork.set_parameters";
  check_vector(p, parameters_.size(), where);
  const Eigen::Index nm = static_cast<Eigen::Index>(inputs_) * rules_;
  Eigen::Index index = 0;
  if (p.segment(nm, nm).minCoeff(&index) <= 0.0) {
    require(false,
            std::string(where) + "[" + std::to_string(nm + index) + "] (width of input " +
                std::to_string(index % inputs_) + ", rule " + std::to_string(index / inputs_) + ")",
            "must be > 0", p[nm + index]);
  }
  parameters_ = p;
  anchor_ = p;
  cached_ = false;
}

void LearningRule::validate(const std::string& where) const {
  require_nonnegative(leakage, where + ".leakage");
  require_nonnegative(dead_zone, where + ".dead_zone");
}

void FuzzyNeuralNetwork::set_learning_rule(const LearningRule& rule) {
  rule.validate("FuzzyNeuralNetwork.learning_rule");
  rule_ = rule;
}

void FuzzyNeuralNetwork::set_learning_bounds(const Eigen::Ref<const Eigen::VectorXd>& lower,
                                             const Eigen::Ref<const Eigen::VectorXd>& upper) {
  const char* where = "FuzzyNeuralNetwork.set_learning_bounds";
  if (lower.size() != parameters_.size()) require_size(lower.size(), parameters_.size(), std::string(where) + " lower");
  if (upper.size() != parameters_.size()) require_size(upper.size(), parameters_.size(), std::string(where) + " upper");
  for (Eigen::Index i = 0; i < lower.size(); ++i) {
    if (!(lower[i] <= upper[i])) {
      require(false, std::string(where) + " upper[" + std::to_string(i) + "]",
              "must be >= lower = " + format_value(lower[i]), upper[i]);
    }
  }
  lower_ = lower;
  upper_ = upper;
}

void FuzzyNeuralNetwork::initialize_from_ranges(const Eigen::Ref<const Eigen::VectorXd>& lower,
                                                const Eigen::Ref<const Eigen::VectorXd>& upper) {
  const char* where = "FuzzyNeuralNetwork.initialize_from_ranges";
  require_size(lower.size(), inputs_, std::string(where) + " lower");
  require_size(upper.size(), inputs_, std::string(where) + " upper");
  require_finite(lower, std::string(where) + " lower");
  require_finite(upper, std::string(where) + " upper");
  for (int i = 0; i < inputs_; ++i) {
    require(lower[i] < upper[i], std::string(where) + " upper[" + std::to_string(i) + "]",
            "must exceed lower = " + format_value(lower[i]), upper[i]);
  }
  std::mt19937_64 rng(seed_);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<int> strata(static_cast<std::size_t>(rules_));
  auto centres = mutable_block(0, inputs_);
  for (int i = 0; i < inputs_; ++i) {
    std::iota(strata.begin(), strata.end(), 0);
    std::shuffle(strata.begin(), strata.end(), rng);
    const double range = upper[i] - lower[i];
    for (int j = 0; j < rules_; ++j) centres(i, j) = lower[i] + range * (strata[j] + unit(rng)) / rules_;
  }
  const double per_axis = std::pow(static_cast<double>(rules_), 1.0 / inputs_);
  mutable_block(inputs_ * rules_, inputs_) = ((upper - lower) / per_axis).replicate(1, rules_);
  mutable_block(2 * inputs_ * rules_, outputs_).setZero();
  anchor_ = parameters_;
  cached_ = false;
}

void FuzzyNeuralNetwork::set_width_floor(double floor) {
  require_positive(floor, "FuzzyNeuralNetwork.set_width_floor");
  width_floor_ = floor;
}

}  // namespace psofnn
