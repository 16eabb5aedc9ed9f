#include "psofnn/learning/pso.hpp"

#include "counter_rng.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace psofnn {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kLargest = std::numeric_limits<double>::max();

constexpr Named<InertiaRule> kInertiaRuleNames[] = {
    {"paper", InertiaRule::Paper}, {"adaptive", InertiaRule::Adaptive}, {"linear", InertiaRule::Linear}};
constexpr Named<BoundHandling> kBoundHandlingNames[] = {
    {"clamp", BoundHandling::Clamp}, {"reflect", BoundHandling::Reflect}, {"periodic", BoundHandling::Periodic}};
constexpr Named<PsoStop> kPsoStopNames[] = {{"iterations", PsoStop::Iterations},
                                            {"target", PsoStop::Target},
                                            {"stall", PsoStop::Stall},
                                            {"callback", PsoStop::Callback}};

std::string field(const std::string& name) { return "PsoOptions." + name; }

void require_finite_field(double value, const std::string& name) {
  require(std::isfinite(value), field(name), "must be finite", value);
}

using detail::high_unit;
using detail::kGamma;
using detail::low_unit;
using detail::mix64;

std::uint64_t stream_key(std::uint64_t seed, int particle) {
  return detail::stream_key(seed, static_cast<std::uint64_t>(particle));
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
// AVX-512 has the 64-bit multiplies SplitMix64 needs: the update of 30 dimensions runs ~2x faster.
#define PSOFNN_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define PSOFNN_VECTOR_CLONES
#endif

struct Coefficients {
  double w;       // inertia weight
  double scale1;  // c1 / 2^32
  double scale2;  // c2 / 2^32
};

// Eqs 27-28 for one particle, the draws counter, counter + gamma, ... giving r1 (high halves) and
// r2 (low halves) per dimension; the velocity clamped to +-max_speed (which may be inf).
PSOFNN_VECTOR_CLONES void velocity_and_position_update(std::uint64_t counter, Eigen::Index n, const Coefficients& k,
                                                       const double* personal, const double* global,
                                                       const double* max_speed, double* x, double* v) {
  for (Eigen::Index d = 0; d < n; ++d) {
    const std::uint64_t bits = mix64(counter + static_cast<std::uint64_t>(d) * kGamma);
    const double r1 = k.scale1 * static_cast<double>(static_cast<std::uint32_t>(bits >> 32));
    const double r2 = k.scale2 * static_cast<double>(static_cast<std::uint32_t>(bits));
    double speed = k.w * v[d] + r1 * (personal[d] - x[d]) + r2 * (global[d] - x[d]);
    speed = speed < -max_speed[d] ? -max_speed[d] : speed;
    speed = speed > max_speed[d] ? max_speed[d] : speed;
    speed = std::abs(speed) <= kLargest ? speed : 0.0;  // an unclamped diverging swarm restarts at rest
    v[d] = speed;
    x[d] += speed;
  }
}

std::string format_vector(const Eigen::VectorXd& x) {
  constexpr Eigen::Index kShown = 6;
  std::ostringstream out;
  out << "[";
  for (Eigen::Index i = 0; i < std::min(x.size(), kShown); ++i) out << (i ? ", " : "") << format_value(x[i]);
  if (x.size() > kShown) out << ", ... (" << x.size() << " values)";
  out << "]";
  return out.str();
}

}  // namespace

std::string to_string(InertiaRule rule) { return name_of(kInertiaRuleNames, rule); }
std::string to_string(BoundHandling handling) { return name_of(kBoundHandlingNames, handling); }
std::string to_string(PsoStop stop) { return name_of(kPsoStopNames, stop); }

InertiaRule inertia_rule_from_string(std::string_view name) {
  return value_of(kInertiaRuleNames, name, "PsoOptions.inertia");
}

BoundHandling bound_handling_from_string(std::string_view name) {
  return value_of(kBoundHandlingNames, name, "PsoOptions.bounds");
}

void PsoOptions::validate() const {
  require(particles >= 2, field("particles"), "must be >= 2", particles);
  require(iterations >= 1, field("iterations"), "must be >= 1", iterations);
  require_finite_field(w_max, "w_max");
  require_finite_field(w_min, "w_min");
  require(w_min >= 0.0, field("w_min"), "must be >= 0", w_min);
  require(w_max >= w_min, field("w_max"), "must be >= w_min = " + format_value(w_min), w_max);
  require_finite_field(c1, "c1");
  require(c1 >= 0.0, field("c1"), "must be >= 0", c1);
  require_finite_field(c2, "c2");
  require(c2 >= 0.0, field("c2"), "must be >= 0", c2);
  require(velocity_clamp > 0.0, field("velocity_clamp"), "must be > 0 (inf: no clamp)", velocity_clamp);
  require(threads >= 0 && threads <= kMaxPsoThreads, field("threads"),
          "must be in [0, " + std::to_string(kMaxPsoThreads) + "] (0 = OpenMP default)", threads);
  if (target) require_finite_field(*target, "target");
  require(stall_iterations >= 0, field("stall_iterations"), "must be >= 0 (0: no stall termination)",
          stall_iterations);
  require_finite_field(stall_tolerance, "stall_tolerance");
  require(stall_tolerance >= 0.0, field("stall_tolerance"), "must be >= 0", stall_tolerance);
}

std::string PsoOptions::describe() const {
  std::ostringstream out;
  out << "particles=" << particles << ", iterations=" << iterations << ", inertia='" << to_string(inertia)
      << "', w_max=" << format_value(w_max) << ", w_min=" << format_value(w_min) << ", c1=" << format_value(c1)
      << ", c2=" << format_value(c2) << ", velocity_clamp=" << format_value(velocity_clamp) << ", bounds='"
      << to_string(bounds) << "', seed=" << seed << ", threads=" << threads
      << ", target=" << (target ? format_value(*target) : std::string("None"))
      << ", stall_iterations=" << stall_iterations << ", stall_tolerance=" << format_value(stall_tolerance);
  return out.str();
}

std::string PsoResult::describe() const {
  std::ostringstream out;
  out << "f=" << format_value(f) << ", evaluations=" << evaluations << ", iterations=" << iterations
      << ", converged_iteration=" << converged_iteration << ", nan_evaluations=" << nan_evaluations
      << ", stop='" << to_string(stop) << "', parallel_iterations=" << parallel_iterations
      << ", x=" << format_vector(x);
  return out.str();
}

double inertia_weight(const PsoOptions& options, double progress, double fit, double fit_mean, double fit_min) {
  const double w_max = options.w_max, w_min = options.w_min, s = progress;
  const bool better = fit < kInfinity && fit <= fit_mean;
  switch (options.inertia) {
    case InertiaRule::Paper:
      return (1.0 - s) * w_max + (better ? 1.0 + s : s) * w_min;
    case InertiaRule::Adaptive:
      if (!better) return w_max;
      return fit_mean > fit_min ? w_min + (w_max - w_min) * (fit - fit_min) / (fit_mean - fit_min) : w_min;
    case InertiaRule::Linear:
      return w_max - (w_max - w_min) * s;
  }
  return w_max;  // unreachable: every rule is handled above
}

AdaptivePso::AdaptivePso(Eigen::VectorXd lower, Eigen::VectorXd upper, PsoOptions options)
    : lower_(std::move(lower)), upper_(std::move(upper)), options_(options) {
  require(lower_.size() >= 1, "AdaptivePso lower", "needs at least one dimension", static_cast<double>(lower_.size()));
  require_size(upper_.size(), lower_.size(), "AdaptivePso upper (size of lower)");
  require_finite(lower_, "AdaptivePso lower");
  require_finite(upper_, "AdaptivePso upper");
  for (Eigen::Index d = 0; d < lower_.size(); ++d) {
    require(lower_[d] < upper_[d], "AdaptivePso upper[" + std::to_string(d) + "]",
            "must exceed lower[" + std::to_string(d) + "] = " + format_value(lower_[d]), upper_[d]);
    require(std::isfinite(upper_[d] - lower_[d]), "AdaptivePso upper[" + std::to_string(d) + "] - lower[" +
            std::to_string(d) + "]", "the range must be finite", upper_[d] - lower_[d]);
  }
  options_.validate();
  workers_ = options_.threads > 0 ? options_.threads : omp_get_max_threads();
  max_speed_ = options_.velocity_clamp * (upper_ - lower_);
  initial_speed_ = std::min(options_.velocity_clamp, 1.0) * (upper_ - lower_);
  const Eigen::Index n = dimension(), k = options_.particles;
  keys_.resize(static_cast<std::size_t>(k));
  position_.resize(n, k);
  velocity_.resize(n, k);
  best_position_.resize(n, k);
  global_best_.resize(n);
  cost_.resize(k);
  best_cost_.resize(k);
  inertia_.resize(k);
  invalid_.resize(k);
  batch_positions_.resize(k, n);
  batch_costs_.resize(k);
  errors_.resize(static_cast<std::size_t>(k));
}

void AdaptivePso::set_initial_guess(const Eigen::Ref<const Eigen::VectorXd>& x) {
  require_size(x.size(), dimension(), "AdaptivePso.set_initial_guess");
  require_finite(x, "AdaptivePso.set_initial_guess");
  for (Eigen::Index d = 0; d < x.size(); ++d) {
    require(x[d] >= lower_[d] && x[d] <= upper_[d], "AdaptivePso.set_initial_guess[" + std::to_string(d) + "]",
            "must lie in [" + format_value(lower_[d]) + ", " + format_value(upper_[d]) + "]", x[d]);
  }
  initial_guess_ = x;
}

std::uint64_t AdaptivePso::draw(int particle, int iteration, Eigen::Index d) const {
  const auto counter = static_cast<std::uint64_t>(iteration) * static_cast<std::uint64_t>(dimension()) +
                       static_cast<std::uint64_t>(d);
  return mix64(keys_[static_cast<std::size_t>(particle)] + counter * kGamma);
}

void AdaptivePso::initialize_swarm() {
  for (int i = 0; i < options_.particles; ++i) {
    keys_[static_cast<std::size_t>(i)] = stream_key(options_.seed, i);
    for (Eigen::Index d = 0; d < dimension(); ++d) {
      const std::uint64_t bits = draw(i, 0, d);
      position_(d, i) = lower_[d] + (upper_[d] - lower_[d]) * high_unit(bits);
      velocity_(d, i) = initial_speed_[d] * (2.0 * low_unit(bits) - 1.0);
    }
  }
  if (initial_guess_) position_.col(0) = *initial_guess_;
  best_position_ = position_;
  best_cost_.setConstant(kInfinity);
  cost_.setConstant(kInfinity);
  invalid_.setZero();
  leader_ = 0;
  global_best_ = position_.col(0);
  std::fill(errors_.begin(), errors_.end(), nullptr);
}

// Eqs 27-28 with per-dimension random coefficients (the particle's draws of this iteration), the
// velocity clamp and the bound rule.
void AdaptivePso::move_particle(int i, int iteration) {
  const std::uint64_t counter = keys_[static_cast<std::size_t>(i)] + static_cast<std::uint64_t>(iteration) *
                                                                         static_cast<std::uint64_t>(dimension()) * kGamma;
  const Coefficients k{inertia_[i], options_.c1 * 0x1p-32, options_.c2 * 0x1p-32};
  velocity_and_position_update(counter, dimension(), k, best_position_.col(i).data(), global_best_.data(),
                               max_speed_.data(), position_.col(i).data(), velocity_.col(i).data());
  const auto position = position_.col(i).array();
  if ((position < lower_.array()).any() || (position > upper_.array()).any()) {
    for (Eigen::Index d = 0; d < dimension(); ++d) confine(i, d);
  }
}

// Modular arithmetic lands any step inside the box, however large (velocity_clamp may be inf).
void AdaptivePso::confine(int i, Eigen::Index d) {
  double& x = position_(d, i);
  const double lo = lower_[d], range = upper_[d] - lower_[d];
  if (x >= lo && x <= upper_[d]) return;
  if (std::isinf(x)) {  // a finite step overflowed: back to rest on the bound it ran past
    x = x > 0.0 ? upper_[d] : lo;
    velocity_(d, i) = 0.0;
    return;
  }
  switch (options_.bounds) {
    case BoundHandling::Clamp:
      x = std::clamp(x, lo, upper_[d]);
      velocity_(d, i) = 0.0;
      break;
    case BoundHandling::Reflect: {
      // Position on a circle of length 2 range; its second half is the mirrored box.
      double y = std::fmod(x - lo, 2.0 * range);
      if (y < 0.0) y += 2.0 * range;
      const bool mirrored = y > range;
      x = lo + (mirrored ? 2.0 * range - y : y);
      if (mirrored) velocity_(d, i) = -velocity_(d, i);
      break;
    }
    case BoundHandling::Periodic: {
      double y = std::fmod(x - lo, range);
      if (y < 0.0) y += range;
      x = std::min(lo + y, upper_[d]);
      break;
    }
  }
}

void AdaptivePso::record_cost(int i, double cost) {
  const bool invalid = std::isnan(cost) || cost == -kInfinity;
  invalid_[i] = invalid ? 1 : 0;
  cost_[i] = invalid ? kInfinity : cost;
  if (cost_[i] < best_cost_[i]) {
    best_cost_[i] = cost_[i];
    best_position_.col(i) = position_.col(i);
  }
}

double AdaptivePso::mean_finite_cost() const {
  double sum = 0.0;
  int count = 0;
  for (Eigen::Index i = 0; i < cost_.size(); ++i) {
    if (cost_[i] < kInfinity) {
      sum += cost_[i];
      ++count;
    }
  }
  return count > 0 ? sum / count : kInfinity;
}

void AdaptivePso::update_inertia(int iteration) {
  const double progress = static_cast<double>(iteration) / options_.iterations;
  const double mean = mean_finite_cost(), lowest = cost_.minCoeff();
  for (Eigen::Index i = 0; i < cost_.size(); ++i) inertia_[i] = inertia_weight(options_, progress, cost_[i], mean, lowest);
}

void AdaptivePso::elect_leader() {
  for (int i = 0; i < options_.particles; ++i) {
    if (best_cost_[i] < best_cost_[leader_]) leader_ = i;
  }
  global_best_ = best_position_.col(leader_);
}

bool AdaptivePso::stalled(const std::vector<double>& history) const {
  const auto window = static_cast<std::size_t>(options_.stall_iterations);
  if (window == 0 || history.size() <= window) return false;
  const double old = history[history.size() - 1 - window];
  return old - history.back() <= options_.stall_tolerance * std::abs(old);  // false while old is +inf
}

template <class EvaluateSwarm>
PsoResult AdaptivePso::run(EvaluateSwarm&& evaluate_swarm, const PsoCallback& callback) {
  initialize_swarm();
  PsoResult result{};
  result.history.reserve(static_cast<std::size_t>(options_.iterations));
  for (int t = 1; t <= options_.iterations; ++t) {
    evaluate_swarm(t);
    elect_leader();
    const double best = best_cost_[leader_];
    result.history.push_back(best);
    result.iterations = t;
    result.evaluations = t * options_.particles;
    result.nan_evaluations += invalid_.sum();
    if (callback && !callback(PsoProgress{t, best, mean_finite_cost(), result.evaluations})) {
      result.stopped_by_callback = true;
      result.stop = PsoStop::Callback;
      break;
    }
    if (options_.target && best <= *options_.target) {
      result.stop = PsoStop::Target;
      break;
    }
    if (stalled(result.history)) {
      result.stop = PsoStop::Stall;
      break;
    }
    update_inertia(t);
  }
  result.x = global_best_;
  result.f = best_cost_[leader_];
  const double tolerance = 0.01 * std::abs(result.f);
  const auto first = std::find_if(result.history.begin(), result.history.end(),
                                  [&](double h) { return h <= result.f + tolerance; });
  result.converged_iteration = static_cast<int>(first - result.history.begin()) + 1;
  return result;
}

PsoResult AdaptivePso::minimize(const PsoObjective& f, const PsoCallback& callback) {
  const bool parallel = workers_ > 1;
  PsoResult result = run(
      [&](int t) {
        const auto step = [&](int i, int worker) {
          if (t > 1) move_particle(i, t - 1);
          try {
            record_cost(i, f(position_.col(i), worker));
          } catch (...) {
            errors_[static_cast<std::size_t>(i)] = std::current_exception();
          }
        };
        const int k = options_.particles;
        if (parallel) {
          // Dynamic: a thread the machine deschedules holds up one particle, not a fixed share.
#pragma omp parallel for num_threads(workers_) schedule(dynamic)
          for (int i = 0; i < k; ++i) step(i, omp_get_thread_num());
        } else {
          for (int i = 0; i < k; ++i) step(i, 0);
        }
        for (const auto& error : errors_) {
          if (error) std::rethrow_exception(error);
        }
      },
      callback);
  result.parallel_iterations = parallel ? result.iterations : 0;
  return result;
}

PsoResult AdaptivePso::minimize_batch(const PsoBatchObjective& f, const PsoCallback& callback) {
  return run(
      [&](int t) {
        for (int i = 0; t > 1 && i < options_.particles; ++i) move_particle(i, t - 1);
        batch_positions_ = position_.transpose();
        batch_costs_.setConstant(std::numeric_limits<double>::quiet_NaN());
        f(batch_positions_, batch_costs_);
        for (int i = 0; i < options_.particles; ++i) record_cost(i, batch_costs_[i]);
      },
      callback);
}

}  // namespace psofnn
