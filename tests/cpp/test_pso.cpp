#include "psofnn/learning/pso.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

#include "psofnn/learning/objectives.hpp"
#include "support.hpp"

namespace {

using psofnn::AdaptivePso;
using psofnn::BenchmarkFunction;
using psofnn::BenchmarkKind;
using psofnn::BoundHandling;
using psofnn::InertiaRule;
using psofnn::InvalidInputError;
using psofnn::PsoOptions;
using psofnn::PsoResult;
using psofnn::testing::invalid_input;

constexpr double kPi = 3.14159265358979323846;

Eigen::VectorXd box(int n, double value) { return Eigen::VectorXd::Constant(n, value); }

psofnn::PsoObjective objective(const BenchmarkFunction& f) {
  return [f](const Eigen::Ref<const Eigen::VectorXd>& x, int) { return f(x); };
}

// Serial unless a test asks for threads: on a loaded machine a parallel region per iteration of a
// microsecond objective mostly waits for descheduled threads.
PsoOptions options_with(InertiaRule rule, int iterations, std::uint64_t seed = 1) {
  PsoOptions o;
  o.threads = 1;
  o.inertia = rule;
  o.iterations = iterations;
  o.seed = seed;
  return o;
}

void expect_identical(const PsoResult& a, const PsoResult& b) {
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.f, b.f);
  EXPECT_EQ(a.history, b.history);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.converged_iteration, b.converged_iteration);
}

TEST(PsoOptions, EachInvalidFieldIsNamed) {
  const std::vector<std::pair<std::string, std::function<void(PsoOptions&)>>> cases = {
      {"particles", [](PsoOptions& o) { o.particles = 1; }},
      {"iterations", [](PsoOptions& o) { o.iterations = 0; }},
      {"w_max", [](PsoOptions& o) { o.w_max = NAN; }},
      {"w_min", [](PsoOptions& o) { o.w_min = -0.1; }},
      {"w_max", [](PsoOptions& o) { o.w_max = 0.3; }},
      {"c1", [](PsoOptions& o) { o.c1 = -1.0; }},
      {"c2", [](PsoOptions& o) { o.c2 = INFINITY; }},
      {"velocity_clamp", [](PsoOptions& o) { o.velocity_clamp = 0.0; }},
      {"velocity_clamp", [](PsoOptions& o) { o.velocity_clamp = NAN; }},
      {"threads", [](PsoOptions& o) { o.threads = -2; }},
      {"target", [](PsoOptions& o) { o.target = NAN; }},
      {"stall_iterations", [](PsoOptions& o) { o.stall_iterations = -1; }},
      {"stall_tolerance", [](PsoOptions& o) { o.stall_tolerance = -1e-3; }},
      {"stall_tolerance", [](PsoOptions& o) { o.stall_tolerance = NAN; }},
  };
  EXPECT_NO_THROW(PsoOptions().validate());
  for (const auto& [name, spoil] : cases) {
    PsoOptions o;
    spoil(o);
    const std::string message = invalid_input([&] { o.validate(); });
    EXPECT_NE(message.find("PsoOptions." + name), std::string::npos) << message;
    EXPECT_NE(invalid_input([&] { AdaptivePso(box(2, -1), box(2, 1), o); }), "no exception") << name;
  }
  EXPECT_EQ(psofnn::inertia_rule_from_string("adaptive"), InertiaRule::Adaptive);
  EXPECT_EQ(psofnn::bound_handling_from_string("reflect"), BoundHandling::Reflect);
  EXPECT_EQ(psofnn::bound_handling_from_string("periodic"), BoundHandling::Periodic);
  EXPECT_NE(invalid_input([] { psofnn::inertia_rule_from_string("fast"); }).find("'fast'"), std::string::npos);
  EXPECT_NE(invalid_input([] { psofnn::bound_handling_from_string("wrap"); }).find("'wrap'"), std::string::npos);
}

TEST(AdaptivePso, BadBoxesAreRejected) {
  const Eigen::Vector3d lower(0.0, 0.0, 0.0);
  EXPECT_NE(invalid_input([&] { AdaptivePso(lower, Eigen::Vector3d(1.0, 0.0, 1.0)); }).find("upper[1]"), std::string::npos);
  EXPECT_NE(invalid_input([&] { AdaptivePso(lower, Eigen::Vector3d(1.0, 1.0, -1.0)); }).find("upper[2]"), std::string::npos);
  EXPECT_NE(invalid_input([&] { AdaptivePso(lower, Eigen::Vector3d(INFINITY, 1.0, 1.0)); }).find("upper[0]"),
            std::string::npos);
  EXPECT_NE(invalid_input([&] { AdaptivePso(Eigen::Vector3d(0.0, NAN, 0.0), box(3, 1)); }).find("lower[1]"),
            std::string::npos);
  EXPECT_NE(invalid_input([&] { AdaptivePso(lower, box(2, 1)); }), "no exception");
  EXPECT_NE(invalid_input([] { AdaptivePso(Eigen::VectorXd::Constant(1, -1e308), Eigen::VectorXd::Constant(1, 1e308)); })
                .find("the range must be finite"),
            std::string::npos);
  EXPECT_NE(invalid_input([] { AdaptivePso(Eigen::VectorXd(), Eigen::VectorXd()); }), "no exception");
  AdaptivePso pso(lower, box(3, 1));
  EXPECT_NE(invalid_input([&] { pso.set_initial_guess(Eigen::Vector3d(0.5, 1.5, 0.5)); }).find("[1]"), std::string::npos);
  EXPECT_NE(invalid_input([&] { pso.set_initial_guess(box(2, 0.5)); }), "no exception");
}

TEST(AdaptivePso, InertiaRulesFollowTheirFormulas) {
  PsoOptions o;  // w_max 0.9, w_min 0.4
  o.inertia = InertiaRule::Paper;
  // Eq 29 as printed: at t = 0 a better-than-average particle gets w_max + w_min.
  EXPECT_DOUBLE_EQ(psofnn::inertia_weight(o, 0.0, 1.0, 2.0, 0.5), 1.3);
  EXPECT_DOUBLE_EQ(psofnn::inertia_weight(o, 0.0, 3.0, 2.0, 0.5), 0.9);
  EXPECT_DOUBLE_EQ(psofnn::inertia_weight(o, 0.25, 1.0, 2.0, 0.5), 0.75 * 0.9 + 1.25 * 0.4);
  EXPECT_DOUBLE_EQ(psofnn::inertia_weight(o, 0.25, 3.0, 2.0, 0.5), 0.75 * 0.9 + 0.25 * 0.4);
  EXPECT_DOUBLE_EQ(psofnn::inertia_weight(o, 0.25, INFINITY, INFINITY, INFINITY), 0.75 * 0.9 + 0.25 * 0.4);
  o.inertia = InertiaRule::Adaptive;
  EXPECT_DOUBLE_EQ(psofnn::inertia_weight(o, 0.3, 0.5, 2.0, 0.5), 0.4);
  EXPECT_DOUBLE_EQ(psofnn::inertia_weight(o, 0.3, 1.25, 2.0, 0.5), 0.4 + 0.5 * 0.5);
  EXPECT_DOUBLE_EQ(psofnn::inertia_weight(o, 0.3, 2.0, 2.0, 0.5), 0.9);
  EXPECT_DOUBLE_EQ(psofnn::inertia_weight(o, 0.3, 2.5, 2.0, 0.5), 0.9);
  EXPECT_DOUBLE_EQ(psofnn::inertia_weight(o, 0.3, 1.0, 1.0, 1.0), 0.4);
  o.inertia = InertiaRule::Linear;
  EXPECT_DOUBLE_EQ(psofnn::inertia_weight(o, 0.5, 7.0, 2.0, 0.5), 0.65);
}

TEST(AdaptivePso, EveryRuleMinimizesTheSphere) {
  const BenchmarkFunction sphere(BenchmarkKind::Sphere);
  for (InertiaRule rule : {InertiaRule::Paper, InertiaRule::Adaptive, InertiaRule::Linear}) {
    for (BoundHandling bounds : {BoundHandling::Clamp, BoundHandling::Reflect, BoundHandling::Periodic}) {
      PsoOptions o = options_with(rule, 400);
      o.bounds = bounds;
      o.c1 = o.c2 = 2.0;  // the paper's coefficients, with which every rule converges within 400 iterations
      o.velocity_clamp = 0.2;
      AdaptivePso pso(box(10, -5.12), box(10, 5.12), o);
      const PsoResult r = pso.minimize(objective(sphere));
      // Eq 29 as printed gives the better half of the swarm w > 1 early on: it converges slowest.
      EXPECT_LT(r.f, rule == InertiaRule::Paper ? 0.01 * r.history.front() : 1e-6)
          << to_string(rule) << " " << to_string(bounds);
      EXPECT_EQ(r.f, sphere(r.x));
      EXPECT_EQ(r.evaluations, 30 * 400);
      EXPECT_EQ(r.iterations, 400);
      ASSERT_EQ(r.history.size(), 400u);
      EXPECT_EQ(r.history.back(), r.f);
      for (std::size_t t = 1; t < r.history.size(); ++t) ASSERT_LE(r.history[t], r.history[t - 1]);
      // First iteration within 1 % of the final best.
      const int c = r.converged_iteration;
      ASSERT_GE(c, 1);
      EXPECT_LE(r.history[c - 1], r.f * 1.01);
      if (c > 1) EXPECT_GT(r.history[c - 2], r.f * 1.01);
    }
  }
}

TEST(AdaptivePso, SameSeedSameResultWhateverTheThreadCount) {
  const BenchmarkFunction rastrigin(BenchmarkKind::Rastrigin, box(8, 0.7));
  for (InertiaRule rule : {InertiaRule::Paper, InertiaRule::Adaptive, InertiaRule::Linear}) {
    for (BoundHandling bounds : {BoundHandling::Clamp, BoundHandling::Reflect, BoundHandling::Periodic}) {
      PsoOptions o = options_with(rule, 80, 99);
      o.bounds = bounds;
      o.threads = 1;
      const PsoResult reference = AdaptivePso(box(8, -5.12), box(8, 5.12), o).minimize(objective(rastrigin));
      for (int threads : {1, 2, 8}) {
        o.threads = threads;
        AdaptivePso pso(box(8, -5.12), box(8, 5.12), o);
        EXPECT_EQ(pso.max_workers(), threads);
        expect_identical(pso.minimize(objective(rastrigin)), reference);
        expect_identical(pso.minimize(objective(rastrigin)), reference);  // run to run
      }
      o.seed = 100;
      EXPECT_NE(AdaptivePso(box(8, -5.12), box(8, 5.12), o).minimize(objective(rastrigin)).history, reference.history);
    }
  }
}

TEST(AdaptivePso, BatchObjectivesGiveTheSameRun) {
  const BenchmarkFunction ackley(BenchmarkKind::Ackley);
  PsoOptions o = options_with(InertiaRule::Adaptive, 100, 5);
  o.particles = 17;
  o.threads = 2;
  AdaptivePso pso(box(6, -32.768), box(6, 32.768), o);
  int calls = 0;
  const PsoResult batch = pso.minimize_batch([&](const Eigen::Ref<const Eigen::MatrixXd>& positions,
                                                 Eigen::Ref<Eigen::VectorXd> costs) {
    ++calls;
    ASSERT_EQ(positions.rows(), 17);
    ASSERT_EQ(positions.cols(), 6);
    ASSERT_EQ(costs.size(), 17);
    for (Eigen::Index i = 0; i < positions.rows(); ++i) costs[i] = ackley(positions.row(i).transpose());
  });
  EXPECT_EQ(calls, 100);
  expect_identical(batch, pso.minimize(objective(ackley)));
}

TEST(AdaptivePso, EveryEvaluatedPointLiesInTheBox) {
  const Eigen::Vector4d lower(-1.0, 0.0, 2.0, -10.0), upper(1.0, 0.5, 3.0, -9.0);
  for (BoundHandling bounds : {BoundHandling::Clamp, BoundHandling::Reflect, BoundHandling::Periodic}) {
    PsoOptions o = options_with(InertiaRule::Linear, 200);
    o.bounds = bounds;
    o.velocity_clamp = INFINITY;  // steps of many box widths, and with eq 29's w > 1 some diverge
    o.inertia = bounds == BoundHandling::Periodic ? InertiaRule::Paper : InertiaRule::Linear;
    o.threads = 2;
    std::atomic<int> outside{0}, on_bound{0};
    // The optimum lies outside the box, so the swarm keeps pressing on its faces.
    const auto pull = [&](const Eigen::Ref<const Eigen::VectorXd>& x, int) {
      if (!x.allFinite() || (x.array() < lower.array()).any() || (x.array() > upper.array()).any()) ++outside;
      if ((x.array() == lower.array()).any() || (x.array() == upper.array()).any()) ++on_bound;
      return (x - Eigen::Vector4d(5.0, -5.0, 2.5, 0.0)).squaredNorm();
    };
    const PsoResult r = AdaptivePso(lower, upper, o).minimize(pull);
    EXPECT_EQ(outside.load(), 0) << to_string(bounds);
    if (bounds == BoundHandling::Clamp) {
      EXPECT_GT(on_bound.load(), 0);
      EXPECT_NEAR(r.x[0], 1.0, 1e-9);
      EXPECT_NEAR(r.x[1], 0.0, 1e-9);
      EXPECT_NEAR(r.x[3], -9.0, 1e-9);
    }
    if (bounds != BoundHandling::Periodic) EXPECT_NEAR(r.x[2], 2.5, 1e-3);
  }
}

TEST(AdaptivePso, DivergingUnclampedSwarmsStayInTheBox) {
  for (BoundHandling bounds : {BoundHandling::Clamp, BoundHandling::Reflect, BoundHandling::Periodic}) {
    PsoOptions o = options_with(InertiaRule::Linear, 400);
    o.w_max = o.w_min = 50.0;  // |v| grows 50x per iteration until it overflows
    o.velocity_clamp = INFINITY;
    o.bounds = bounds;
    int outside = 0;
    const PsoResult r = AdaptivePso(box(3, -1), box(3, 1), o).minimize([&](const Eigen::Ref<const Eigen::VectorXd>& x, int) {
      if (!x.allFinite() || x.cwiseAbs().maxCoeff() > 1.0) ++outside;
      return x.squaredNorm();
    });
    EXPECT_EQ(outside, 0) << to_string(bounds);
    EXPECT_TRUE(std::isfinite(r.f));
  }
}

TEST(AdaptivePso, TargetStopsTheRunEarly) {
  PsoOptions o = options_with(InertiaRule::Linear, 1000);
  o.target = 1e-3;
  const PsoResult r = AdaptivePso(box(4, -5), box(4, 5), o).minimize(objective(BenchmarkFunction(BenchmarkKind::Sphere)));
  EXPECT_LT(r.iterations, 1000);
  EXPECT_LE(r.f, 1e-3);
  ASSERT_GE(r.history.size(), 2u);
  EXPECT_GT(r.history[r.history.size() - 2], 1e-3);
  EXPECT_EQ(r.evaluations, 30 * r.iterations);
}

TEST(AdaptivePso, CallbackSeesProgressAndCanStop) {
  PsoOptions o = options_with(InertiaRule::Paper, 100);
  o.particles = 10;
  AdaptivePso pso(box(3, -5), box(3, 5), o);
  std::vector<psofnn::PsoProgress> seen;
  const PsoResult r = pso.minimize(objective(BenchmarkFunction(BenchmarkKind::Sphere)),
                                   [&](const psofnn::PsoProgress& p) {
                                     seen.push_back(p);
                                     return p.iteration < 7;
                                   });
  EXPECT_TRUE(r.stopped_by_callback);
  EXPECT_EQ(r.iterations, 7);
  EXPECT_EQ(r.evaluations, 70);
  ASSERT_EQ(seen.size(), 7u);
  for (int t = 0; t < 7; ++t) {
    EXPECT_EQ(seen[t].iteration, t + 1);
    EXPECT_EQ(seen[t].evaluations, 10 * (t + 1));
    EXPECT_EQ(seen[t].best, r.history[t]);
    EXPECT_GE(seen[t].mean, seen[t].best);
  }
  EXPECT_EQ(r.f, seen.back().best);
}

TEST(AdaptivePso, NanCostsRankWorstAndAreCounted) {
  PsoOptions o = options_with(InertiaRule::Adaptive, 60);
  o.threads = 2;
  std::atomic<int> nans{0};
  const auto half_nan = [&](const Eigen::Ref<const Eigen::VectorXd>& x, int) {
    if (x[0] > 0.0) {
      ++nans;
      return x[1] > 0.0 ? std::nan("") : -INFINITY;
    }
    return x.squaredNorm();
  };
  const PsoResult r = AdaptivePso(box(3, -1), box(3, 1), o).minimize(half_nan);
  EXPECT_GT(nans.load(), 0);
  EXPECT_EQ(r.nan_evaluations, nans.load());
  EXPECT_TRUE(std::isfinite(r.f));
  EXPECT_LE(r.x[0], 0.0);
  // Every cost NaN: the run completes and reports it.
  const PsoResult none = AdaptivePso(box(2, -1), box(2, 1), o).minimize(
      [](const Eigen::Ref<const Eigen::VectorXd>&, int) { return std::nan(""); });
  EXPECT_EQ(none.nan_evaluations, none.evaluations);
  EXPECT_EQ(none.f, INFINITY);
  EXPECT_EQ(none.converged_iteration, 1);
}

TEST(AdaptivePso, ObjectiveExceptionsReachTheCaller) {
  for (int threads : {1, 2}) {
    PsoOptions o = options_with(InertiaRule::Paper, 50);
    o.threads = threads;
    AdaptivePso pso(box(2, -1), box(2, 1), o);
    std::atomic<int> calls{0};
    const auto failing = [&](const Eigen::Ref<const Eigen::VectorXd>& x, int) {
      if (++calls == 100) throw std::runtime_error("model diverged");
      return x.squaredNorm();
    };
    try {
      pso.minimize(failing);
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "model diverged");
    }
    EXPECT_LE(calls.load(), 120);  // stopped within the iteration of the failure
    // The optimizer is reusable afterwards.
    EXPECT_EQ(pso.minimize(objective(BenchmarkFunction(BenchmarkKind::Sphere))).iterations, 50);
    EXPECT_THROW(pso.minimize_batch([](const Eigen::Ref<const Eigen::MatrixXd>&, Eigen::Ref<Eigen::VectorXd>) {
      throw InvalidInputError("bad batch");
    }),
                 InvalidInputError);
  }
}

TEST(AdaptivePso, WorkersSeeTheirOwnIndex) {
  PsoOptions o = options_with(InertiaRule::Paper, 20);
  o.threads = 2;
  AdaptivePso pso(box(2, -1), box(2, 1), o);
  std::atomic<int> out_of_range{0};
  pso.minimize([&](const Eigen::Ref<const Eigen::VectorXd>& x, int worker) {
    if (worker < 0 || worker >= pso.max_workers()) ++out_of_range;
    return x.squaredNorm();
  });
  EXPECT_EQ(out_of_range.load(), 0);
}

TEST(AdaptivePso, MoreThanOneThreadRunsEveryIterationOnTheTeam) {
  EXPECT_EQ(AdaptivePso(box(2, -1), box(2, 1)).max_workers(), 1);  // serial unless asked
  const auto sphere = objective(BenchmarkFunction(BenchmarkKind::Sphere));
  for (int threads : {1, 2}) {
    PsoOptions o = options_with(InertiaRule::Paper, 4);
    o.threads = threads;
    AdaptivePso pso(box(2, -1), box(2, 1), o);
    EXPECT_EQ(pso.minimize(sphere).parallel_iterations, threads > 1 ? 4 : 0);
  }
  PsoOptions o = options_with(InertiaRule::Paper, 4);
  o.threads = 2;
  std::atomic<int> highest{0};
  AdaptivePso(box(2, -1), box(2, 1), o).minimize([&](const Eigen::Ref<const Eigen::VectorXd>& x, int worker) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));  // long enough for the second thread to take a particle
    for (int seen = highest.load(); worker > seen && !highest.compare_exchange_weak(seen, worker);) {
    }
    return x.squaredNorm();
  });
  EXPECT_EQ(highest.load(), 1);
}

TEST(AdaptivePso, InitialGuessIsParticleZero) {
  AdaptivePso pso(box(5, -3), box(5, 3), options_with(InertiaRule::Adaptive, 10));
  const Eigen::VectorXd guess = box(5, 0.25);
  pso.set_initial_guess(guess);
  bool first = true;
  const BenchmarkFunction sphere(BenchmarkKind::Sphere);
  const PsoResult r = pso.minimize_batch([&](const Eigen::Ref<const Eigen::MatrixXd>& x, Eigen::Ref<Eigen::VectorXd> c) {
    if (first) EXPECT_EQ(Eigen::VectorXd(x.row(0).transpose()), guess);
    first = false;
    for (Eigen::Index i = 0; i < x.rows(); ++i) c[i] = sphere(x.row(i).transpose());
  });
  EXPECT_LE(r.history.front(), sphere(guess));
}

TEST(AdaptivePso, AllocationsDoNotGrowWithIterations) {
  const BenchmarkFunction griewank(BenchmarkKind::Griewank);
  const auto count = [&](int iterations) {
    PsoOptions o = options_with(InertiaRule::Paper, iterations);
    o.threads = 2;
    AdaptivePso pso(box(10, -600), box(10, 600), o);
    const auto f = objective(griewank);
    psofnn::testing::AllocationCounter counter;
    pso.minimize(f);
    return counter.count();
  };
  // OpenMP's thread pool is created on the first run.
  count(5);
  EXPECT_EQ(count(20), count(300));
}

// Literal textbook formulas, for cross-checking the vectorized ones.
double literal(BenchmarkKind kind, const Eigen::VectorXd& z) {
  const double d = static_cast<double>(z.size());
  double sum = 0.0, other = 0.0, product = 1.0;
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    switch (kind) {
      case BenchmarkKind::Sphere:
        sum += z[i] * z[i];
        break;
      case BenchmarkKind::Rosenbrock:
        if (i + 1 < z.size()) sum += 100.0 * std::pow(z[i + 1] - z[i] * z[i], 2) + std::pow(1.0 - z[i], 2);
        break;
      case BenchmarkKind::Rastrigin:
        sum += z[i] * z[i] - 10.0 * std::cos(2.0 * kPi * z[i]) + 10.0;
        break;
      case BenchmarkKind::Ackley:
        sum += z[i] * z[i];
        other += std::cos(2.0 * kPi * z[i]);
        break;
      case BenchmarkKind::Griewank:
        sum += z[i] * z[i] / 4000.0;
        product *= std::cos(z[i] / std::sqrt(static_cast<double>(i + 1)));
        break;
      case BenchmarkKind::Ellipsoid:
        sum += std::pow(10.0, 6.0 * static_cast<double>(i) / std::max(d - 1.0, 1.0)) * z[i] * z[i];
        break;
      case BenchmarkKind::Schwefel:  // inside the box: the textbook form
        sum += 418.9828872724338 - z[i] * std::sin(std::sqrt(std::abs(z[i])));
        break;
      case BenchmarkKind::Levy: {
        const double w = 1.0 + (z[i] - 1.0) / 4.0;
        if (i == 0) sum += std::pow(std::sin(kPi * w), 2);
        if (i + 1 < z.size()) sum += (w - 1.0) * (w - 1.0) * (1.0 + 10.0 * std::pow(std::sin(kPi * w + 1.0), 2));
        if (i + 1 == z.size()) sum += (w - 1.0) * (w - 1.0) * (1.0 + std::pow(std::sin(2.0 * kPi * w), 2));
        break;
      }
    }
  }
  if (kind == BenchmarkKind::Ackley) {
    return -20.0 * std::exp(-0.2 * std::sqrt(sum / d)) - std::exp(other / d) + 20.0 + std::exp(1.0);
  }
  return kind == BenchmarkKind::Griewank ? 1.0 + sum - product : sum;
}

double textbook_minimum(BenchmarkKind kind) {
  switch (kind) {
    case BenchmarkKind::Rosenbrock:
    case BenchmarkKind::Levy:
      return 1.0;
    case BenchmarkKind::Schwefel:
      return 420.9687462275036;
    default:
      return 0.0;
  }
}

TEST(BenchmarkFunction, MatchesTheTextbookFormulas) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (const std::string& name : BenchmarkFunction::names()) {
    for (int d : {2, 5, 30}) {
      Eigen::VectorXd shift(d), x(d);
      for (int i = 0; i < d; ++i) shift[i] = u(rng);
      const BenchmarkFunction plain = BenchmarkFunction::from_name(name);
      const BenchmarkFunction shifted = BenchmarkFunction::from_name(name, shift);
      EXPECT_EQ(plain.name(), name);
      const Eigen::VectorXd offset = Eigen::VectorXd::Constant(d, textbook_minimum(plain.kind()));
      EXPECT_NEAR(plain(offset), 0.0, 1e-12) << name;
      EXPECT_NEAR(shifted(shift), 0.0, 1e-12) << name;
      for (int trial = 0; trial < 20; ++trial) {
        for (int i = 0; i < d; ++i) x[i] = u(rng);
        const double expected = literal(plain.kind(), x);
        EXPECT_NEAR(plain(x), expected, 1e-12 * (1.0 + std::abs(expected))) << name << " d=" << d;
        const double expected_shifted = literal(plain.kind(), x - shift + offset);
        EXPECT_NEAR(shifted(x), expected_shifted, 1e-12 * (1.0 + std::abs(expected_shifted))) << name;
        EXPECT_GT(plain(x), 0.0);
      }
    }
  }
}

TEST(BenchmarkFunction, BadUsesAreRejected) {
  EXPECT_NE(invalid_input([] { BenchmarkFunction::from_name("himmelblau"); }).find("'himmelblau'"), std::string::npos);
  EXPECT_NE(invalid_input([] { BenchmarkFunction(BenchmarkKind::Rosenbrock, Eigen::VectorXd::Zero(1)); }).find("dimension"),
            std::string::npos);
  EXPECT_NE(invalid_input([] { BenchmarkFunction(BenchmarkKind::Sphere, Eigen::Vector2d(0.0, NAN)); }).find("shift[1]"),
            std::string::npos);
  const BenchmarkFunction shifted(BenchmarkKind::Ackley, Eigen::Vector3d(1, 2, 3));
  EXPECT_NO_THROW(shifted.check_dimension(3));
  EXPECT_NE(invalid_input([&] { shifted.check_dimension(4); }), "no exception");
  EXPECT_NE(invalid_input([] { BenchmarkFunction(BenchmarkKind::Rosenbrock).check_dimension(1); }), "no exception");
}

TEST(BenchmarkFunction, EvaluationDoesNotAllocate) {
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(30, -2.0, 2.0);
  std::vector<BenchmarkFunction> functions;
  for (const std::string& name : BenchmarkFunction::names()) {
    functions.push_back(BenchmarkFunction::from_name(name));
    functions.push_back(BenchmarkFunction::from_name(name, Eigen::VectorXd::Constant(30, 0.5)));
    functions.push_back(BenchmarkFunction::shifted_rotated(BenchmarkFunction::from_name(name).kind(), 30, 4));
  }
  psofnn::testing::AllocationCounter counter;
  double sum = 0.0;
  for (const BenchmarkFunction& f : functions) sum += f(x);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(BenchmarkFunction, KnownValuesByHand) {
  using K = BenchmarkKind;
  EXPECT_DOUBLE_EQ(BenchmarkFunction(K::Ellipsoid)(Eigen::Vector3d(1, 1, 1)), 1.0 + 1e3 + 1e6);
  EXPECT_DOUBLE_EQ(BenchmarkFunction(K::Ellipsoid)(Eigen::Vector3d(0, 0, 2)), 4e6);
  EXPECT_DOUBLE_EQ(BenchmarkFunction(K::Ellipsoid)(Eigen::VectorXd::Constant(1, 3.0)), 9.0);
  EXPECT_DOUBLE_EQ(BenchmarkFunction(K::Schwefel)(Eigen::Vector2d(0, 0)), 2 * 418.9828872724338);
  EXPECT_EQ(BenchmarkFunction(K::Schwefel)(Eigen::Vector2d::Constant(420.9687462275036)), 0.0);
  // Beyond 500: mirrored to 400 and penalized by (600 - 500)^2 / (10^4 d).
  EXPECT_NEAR(BenchmarkFunction(K::Schwefel)(Eigen::VectorXd::Constant(1, 600.0)),
              418.9828872724338 - (400.0 * std::sin(20.0) - 1.0), 1e-12);
  EXPECT_NEAR(BenchmarkFunction(K::Schwefel)(Eigen::VectorXd::Constant(1, -600.0)),
              418.9828872724338 - (-400.0 * std::sin(20.0) - 1.0), 1e-12);
  // Levy at 0 in 1-D: w = 3/4, sin^2(3 pi / 4) + (1/4)^2 (1 + sin^2(3 pi / 2)) = 1/2 + 1/8.
  EXPECT_NEAR(BenchmarkFunction(K::Levy)(Eigen::VectorXd::Zero(1)), 0.625, 1e-15);
  EXPECT_NEAR(BenchmarkFunction(K::Levy)(Eigen::VectorXd::Ones(7)), 0.0, 1e-30);
  EXPECT_NEAR(BenchmarkFunction(K::Rosenbrock)(Eigen::Vector2d(0, 0)), 1.0, 0.0);
}

TEST(BenchmarkFunction, ShiftedRotatedInstancesAreSeededAndCorrect) {
  std::mt19937_64 rng(3);
  for (const std::string& name : BenchmarkFunction::names()) {
    const BenchmarkKind kind = BenchmarkFunction::from_name(name).kind();
    for (int d : {2, 10, 30}) {
      const BenchmarkFunction f = BenchmarkFunction::shifted_rotated(kind, d, 7);
      const BenchmarkFunction again = BenchmarkFunction::shifted_rotated(kind, d, 7);
      const BenchmarkFunction other = BenchmarkFunction::shifted_rotated(kind, d, 8);
      EXPECT_EQ(f.shift(), again.shift());
      EXPECT_EQ(f.rotation(), again.rotation());
      EXPECT_NE(f.shift(), other.shift());
      const Eigen::MatrixXd& R = f.rotation();
      EXPECT_LT((R.transpose() * R - Eigen::MatrixXd::Identity(d, d)).cwiseAbs().maxCoeff(), 1e-12) << name;
      const auto [lo, hi] = f.domain();
      const double centre = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
      EXPECT_LE((f.shift().array() - centre).abs().maxCoeff(), 0.8 * half) << name;
      EXPECT_NEAR(f(f.shift()), 0.0, 1e-9) << name << " d=" << d;
      // Against the literal formula at z = R (x - o) + x*, at points near the optimum (Schwefel's
      // literal form holds inside its box).
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      for (int trial = 0; trial < 10; ++trial) {
        Eigen::VectorXd x = f.shift();
        for (int i = 0; i < d; ++i) x[i] += u(rng);
        const Eigen::VectorXd z = R * (x - f.shift()) + Eigen::VectorXd::Constant(d, textbook_minimum(kind));
        const double expected = literal(kind, z);
        EXPECT_NEAR(f(x), expected, 1e-9 * (1.0 + std::abs(expected))) << name << " d=" << d;
        EXPECT_GT(f(x), 0.0) << name;
      }
    }
  }
  // The sphere is rotation invariant: |x - o|^2.
  const BenchmarkFunction sphere = BenchmarkFunction::shifted_rotated(BenchmarkKind::Sphere, 5, 1);
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(5, -1.0, 2.0);
  EXPECT_NEAR(sphere(x), (x - sphere.shift()).squaredNorm(), 1e-12);
}

TEST(BenchmarkFunction, BadRotationsAreRejected) {
  const Eigen::Matrix2d scaled = 2.0 * Eigen::Matrix2d::Identity();
  EXPECT_NE(invalid_input([&] { BenchmarkFunction(BenchmarkKind::Sphere, Eigen::VectorXd(), scaled); }).find("orthogonal"),
            std::string::npos);
  EXPECT_NE(invalid_input([] { BenchmarkFunction(BenchmarkKind::Sphere, Eigen::VectorXd(), Eigen::MatrixXd::Zero(2, 3)); })
                .find("rotation"),
            std::string::npos);
  EXPECT_NE(invalid_input([] {
              BenchmarkFunction(BenchmarkKind::Sphere, Eigen::Vector3d::Zero(), Eigen::Matrix2d::Identity());
            }).find("rotation rows"),
            std::string::npos);
  EXPECT_NE(invalid_input([] { BenchmarkFunction::shifted_rotated(BenchmarkKind::Levy, 0, 1); }).find("dimension"),
            std::string::npos);
  const BenchmarkFunction rotated(BenchmarkKind::Sphere, Eigen::VectorXd(), Eigen::Matrix2d::Identity());
  EXPECT_NE(invalid_input([&] { rotated.check_dimension(3); }), "no exception");
}

TEST(AdaptivePso, StallTerminationStopsAndReports) {
  // The sphere lifted to a minimum of 1: relative improvements fade below 1e-6 within the budget.
  const auto lifted = [](const Eigen::Ref<const Eigen::VectorXd>& x, int) { return 1.0 + x.squaredNorm(); };
  PsoOptions o = options_with(InertiaRule::Adaptive, 400);
  const PsoResult full = AdaptivePso(box(2, -1), box(2, 1), o).minimize(lifted);
  EXPECT_EQ(full.stop, psofnn::PsoStop::Iterations);
  EXPECT_EQ(full.iterations, 400);
  // A constant objective never improves: the run stops right after the window.
  o.stall_iterations = 10;
  const PsoResult flat = AdaptivePso(box(2, -1), box(2, 1), o).minimize(
      [](const Eigen::Ref<const Eigen::VectorXd>&, int) { return 3.0; });
  EXPECT_EQ(flat.stop, psofnn::PsoStop::Stall);
  EXPECT_EQ(flat.iterations, 11);
  EXPECT_EQ(flat.evaluations, 11 * o.particles);
  o.stall_tolerance = 1e-6;
  const PsoResult r = AdaptivePso(box(2, -1), box(2, 1), o).minimize(lifted);
  EXPECT_EQ(r.stop, psofnn::PsoStop::Stall);
  EXPECT_LT(r.iterations, 400);
  EXPECT_EQ(r.evaluations, r.iterations * o.particles);
  const std::size_t t = r.history.size();
  EXPECT_LE(r.history[t - 11] - r.history[t - 1], 1e-6 * std::abs(r.history[t - 11]));
  EXPECT_GT(r.history[t - 12] - r.history[t - 2], 1e-6 * std::abs(r.history[t - 12]));
  // The stopped run is the full run's prefix.
  for (std::size_t i = 0; i < t; ++i) EXPECT_EQ(r.history[i], full.history[i]);
  o.target = 1.5;
  EXPECT_EQ(AdaptivePso(box(2, -1), box(2, 1), o).minimize(lifted).stop, psofnn::PsoStop::Target);
}

}  // namespace
