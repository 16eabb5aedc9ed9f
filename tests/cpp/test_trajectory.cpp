// Trajectory family: boundary conditions, analytic derivatives against finite differences, the
// B-spline's quintic initial guess, S-curve limits and synchronization, ZVD shaping against a
// simulated oscillator, limit checking, allocation-free sampling and input validation.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "psofnn/trajectory/limits.hpp"
#include "psofnn/trajectory/reference_spec.hpp"
#include "robots.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

using testing::expect_invalid;
using testing::uniform_vector;

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Case {
  std::string name;
  std::unique_ptr<Trajectory> traj;
  Eigen::VectorXd q0;
  Eigen::VectorXd qf;
};

// One random instance of every trajectory kind (and shaping of two bases).
std::vector<Case> random_cases(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> dof_dist(1, kMaxDof);
  std::uniform_real_distribution<double> duration_dist(0.3, 3.0);
  const int n = dof_dist(rng);
  const Eigen::VectorXd q0 = uniform_vector(rng, n, -2.0, 2.0);
  const Eigen::VectorXd qf = uniform_vector(rng, n, -2.0, 2.0);
  const double duration = duration_dist(rng);
  const Eigen::MatrixXd interior =
      BSplineTrajectory::quintic_interior(q0, qf, 4) +
      Eigen::MatrixXd(uniform_vector(rng, 4 * n, -0.3, 0.3).reshaped(4, n));
  const Eigen::VectorXd v = uniform_vector(rng, n, 0.5, 3.0);
  const Eigen::VectorXd a = uniform_vector(rng, n, 2.0, 20.0);
  const Eigen::VectorXd j = uniform_vector(rng, n, 20.0, 400.0);

  std::vector<Case> cases;
  const auto add = [&](const std::string& name, std::unique_ptr<Trajectory> traj) {
    cases.push_back({name, std::move(traj), q0, qf});
  };
  add("quintic", std::make_unique<QuinticTrajectory>(q0, qf, duration));
  add("bspline", std::make_unique<BSplineTrajectory>(q0, qf, duration, interior));
  add("scurve", std::make_unique<SCurveTrajectory>(q0, qf, v, a, j));
  const SCurveTrajectory minimum(q0, qf, v, a, j);
  add("scurve_stretched",
      std::make_unique<SCurveTrajectory>(q0, qf, v, a, j, 1.4 * minimum.minimum_duration()));
  add("shaped_quintic", std::make_unique<ShapedTrajectory>(*cases[0].traj, 3.0, 0.05));
  add("shaped_bspline", std::make_unique<ShapedTrajectory>(*cases[1].traj, 7.0, 0.0));
  return cases;
}

using Getter = std::function<const VectorJ&(const TrajectorySample&)>;
const std::vector<Getter>& derivative_getters() {
  static const std::vector<Getter> getters = {
      [](const TrajectorySample& s) -> const VectorJ& { return s.q; },
      [](const TrajectorySample& s) -> const VectorJ& { return s.qd; },
      [](const TrajectorySample& s) -> const VectorJ& { return s.qdd; },
      [](const TrajectorySample& s) -> const VectorJ& { return s.jerk; },
      [](const TrajectorySample& s) -> const VectorJ& { return s.snap; }};
  return getters;
}

// Largest |derivative k| per joint over a fine grid of the whole move.
Eigen::VectorXd peak(const Trajectory& traj, int k) {
  Eigen::VectorXd result = Eigen::VectorXd::Zero(traj.dof());
  TrajectorySample s;
  for (int i = 0; i <= 10000; ++i) {
    traj.sample(traj.duration() * i / 10000.0, s);
    result = result.cwiseMax(derivative_getters()[k](s).cwiseAbs());
  }
  return result;
}


// ---------------------------------------------------------------------------------------------
TEST(Trajectory, HoldsStartBeforeZeroAndGoalAfterDurationExactly) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    for (const Case& c : random_cases(seed)) {
      SCOPED_TRACE(c.name);
      EXPECT_EQ(Eigen::VectorXd(c.traj->start()), c.q0);
      EXPECT_EQ(Eigen::VectorXd(c.traj->goal()), c.qf);
      EXPECT_EQ(std::visit([](const auto& s) { return std::string(s.kType); }, c.traj->spec()),
                c.name.substr(0, c.name.find('_')));
      TrajectorySample s;
      for (double t : {-std::numeric_limits<double>::infinity(), -1.0, 0.0}) {
        c.traj->sample(t, s);
        EXPECT_EQ(Eigen::VectorXd(s.q), c.q0);
        EXPECT_TRUE(s.qd.isZero(0.0) && s.qdd.isZero(0.0) && s.jerk.isZero(0.0));
      }
      for (double t : {c.traj->duration(), c.traj->duration() + 1.0}) {
        c.traj->sample(t, s);
        EXPECT_EQ(Eigen::VectorXd(s.q), c.qf);
        EXPECT_TRUE(s.qd.isZero(0.0) && s.qdd.isZero(0.0) && s.jerk.isZero(0.0));
      }
    }
  }
}

// Rest-to-rest with bounded jerk C: just inside either end, by the mean-value theorem,
// |q - q_end| <= C e^3/6, |qd| <= C e^2/2 and |qdd| <= C e. A nonzero end velocity or acceleration
// breaks these bounds by orders of magnitude.
TEST(Trajectory, StartsAndStopsAtRestWithContinuousAcceleration) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    for (const Case& c : random_cases(seed)) {
      SCOPED_TRACE(c.name);
      const double e = 1e-3 * c.traj->duration();
      const Eigen::VectorXd bound = 1.1 * peak(*c.traj, 3);
      TrajectorySample s;
      for (const auto& [t, end] : {std::pair{e, c.q0}, std::pair{c.traj->duration() - e, c.qf}}) {
        c.traj->sample(t, s);
        for (int i = 0; i < c.traj->dof(); ++i) {
          EXPECT_LE(std::abs(s.q[i] - end[i]), bound[i] * e * e * e / 6.0 + 1e-15) << "joint " << i;
          EXPECT_LE(std::abs(s.qd[i]), bound[i] * e * e / 2.0) << "joint " << i;
          EXPECT_LE(std::abs(s.qdd[i]), bound[i] * e) << "joint " << i;
        }
      }
    }
  }
}

// Each derivative up to the snap agrees with the central difference (step h = 1e-5 T) of the one below it to
// 1e-6 of its peak; points where the derivative itself is not smooth (S-curve phase switches,
// the shaped quintic's jerk steps) are detected by a large second difference and skipped, at most
// 3 % of them.
TEST(Trajectory, AnalyticDerivativesMatchCentralFiniteDifferences) {
  for (std::uint64_t seed = 11; seed <= 15; ++seed) {
    for (const Case& c : random_cases(seed)) {
      SCOPED_TRACE(c.name);
      const double duration = c.traj->duration();
      const double h = 1e-5 * duration;
      std::mt19937_64 rng(seed);
      std::uniform_real_distribution<double> time(2 * h, duration - 2 * h);
      for (int k = 1; k <= 4; ++k) {
        const Eigen::VectorXd scale = peak(*c.traj, k).cwiseMax(1e-9);
        const Eigen::VectorXd lower_scale = peak(*c.traj, k - 1).cwiseMax(1e-9);
        const Getter& lower = derivative_getters()[k - 1];
        const Getter& upper = derivative_getters()[k];
        int checked = 0;
        int skipped = 0;
        for (int trial = 0; trial < 300; ++trial) {
          const double t = time(rng);
          TrajectorySample before, at, after;
          c.traj->sample(t - h, before);
          c.traj->sample(t, at);
          c.traj->sample(t + h, after);
          for (int i = 0; i < c.traj->dof(); ++i) {
            const double bend = upper(after)[i] - 2 * upper(at)[i] + upper(before)[i];
            const double lower_bend = lower(after)[i] - 2 * lower(at)[i] + lower(before)[i];
            if (std::abs(bend) > 1e-6 * scale[i] || std::abs(lower_bend) > 1e-6 * lower_scale[i]) {
              ++skipped;
              continue;
            }
            ++checked;
            const double difference = (lower(after)[i] - lower(before)[i]) / (2 * h);
            EXPECT_NEAR(difference, upper(at)[i], 1e-6 * scale[i])
                << "derivative " << k << " joint " << i << " t " << t;
          }
        }
        EXPECT_LE(skipped, 0.03 * (checked + skipped)) << "derivative " << k;
      }
    }
  }
}

// No jumps: on a fine grid (step d) each of q, qd, qdd changes by at most d times the peak of the
// next derivative (mean-value theorem), so the phases and knot spans join up.
TEST(Trajectory, EachDerivativeIsContinuousWithTheNextAsSlopeBound) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    for (const Case& c : random_cases(seed)) {
      SCOPED_TRACE(c.name);
      constexpr int kSteps = 20000;
      const double d = c.traj->duration() / kSteps;
      std::vector<Eigen::VectorXd> slope_bound;
      for (int k = 1; k <= 3; ++k) slope_bound.push_back(1.01 * peak(*c.traj, k) * d);
      TrajectorySample previous, current;
      c.traj->sample(0.0, previous);
      for (int step = 1; step <= kSteps; ++step) {
        c.traj->sample(step * d, current);
        for (int k = 0; k < 3; ++k) {
          const VectorJ change = derivative_getters()[k](current) - derivative_getters()[k](previous);
          ASSERT_TRUE((change.cwiseAbs().array() <= slope_bound[k].array() + 1e-12).all())
              << "derivative " << k << " jumps near t " << step * d;
        }
        previous = current;
      }
    }
  }
}

TEST(Trajectory, CloneSamplesIdentically) {
  for (const Case& c : random_cases(21)) {
    SCOPED_TRACE(c.name);
    const std::unique_ptr<Trajectory> copy = c.traj->clone();
    ASSERT_EQ(copy->dof(), c.traj->dof());
    ASSERT_EQ(copy->duration(), c.traj->duration());
    TrajectorySample a, b;
    for (int i = 0; i <= 50; ++i) {
      const double t = c.traj->duration() * i / 50.0;
      c.traj->sample(t, a);
      copy->sample(t, b);
      EXPECT_EQ(a.q, b.q);
      EXPECT_EQ(a.jerk, b.jerk);
    }
  }
}

TEST(Trajectory, SampleAllocatesNothing) {
  const std::vector<Case> cases = random_cases(31);
  TrajectorySample s;
  double sum = 0.0;
  const testing::AllocationCounter counter;
  for (const Case& c : cases) {
    for (int i = -5; i <= 1005; ++i) {
      c.traj->sample(c.traj->duration() * i / 1000.0, s);
      sum += s.q.sum() + s.jerk.sum();
    }
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(Trajectory, SampleRejectsNaNTime) {
  for (const Case& c : random_cases(41)) {
    TrajectorySample s;
    expect_invalid([&] { c.traj->sample(kNaN, s); }, "time must not be NaN");
  }
}

// ---------------------------------------------------------------------------------------------
TEST(QuinticTrajectory, IsPointSymmetricAboutItsMidpoint) {
  const Eigen::Vector3d q0(0.0, 0.3, -0.6);
  const Eigen::Vector3d qf(1.0, 0.9, -1.2);
  const QuinticTrajectory traj(q0, qf, 1.5);
  TrajectorySample a, b;
  for (int i = 1; i < 50; ++i) {
    const double t = 1.5 * i / 100.0;
    traj.sample(t, a);
    traj.sample(1.5 - t, b);
    EXPECT_TRUE((a.q + b.q).isApprox(q0 + qf, 1e-14));
    EXPECT_TRUE(a.qd.isApprox(b.qd, 1e-12)) << a.qd.transpose() << " / " << b.qd.transpose();
    EXPECT_TRUE((a.qdd + b.qdd).isZero(1e-10));
  }
  traj.sample(0.75, a);
  EXPECT_TRUE(a.q.isApprox(0.5 * (q0 + qf), 1e-14));
}

TEST(QuinticTrajectory, RejectsBadInput) {
  const Eigen::Vector3d q(0.0, 0.3, -0.6);
  expect_invalid([&] { QuinticTrajectory(Eigen::Vector3d(0, kNaN, 0), q, 1.0); }, "q0[1]");
  expect_invalid([&] { QuinticTrajectory(q, Eigen::Vector3d(0, 0, kNaN), 1.0); }, "qf[2]");
  expect_invalid([&] { QuinticTrajectory(q, Eigen::Vector2d(0, 0), 1.0); }, "qf (same size as q0)");
  expect_invalid([&] { QuinticTrajectory(Eigen::VectorXd(0), Eigen::VectorXd(0), 1.0); },
                 "between 1 and 12");
  expect_invalid([&] { QuinticTrajectory(Eigen::VectorXd::Zero(13), Eigen::VectorXd::Zero(13), 1.0); },
                 "between 1 and 12");
  for (double bad : {0.0, -1.0, kNaN, std::numeric_limits<double>::infinity()}) {
    expect_invalid([&] { QuinticTrajectory(q, q, bad); }, "duration must be positive");
  }
}

// ---------------------------------------------------------------------------------------------
void expect_same_motion(const Trajectory& a, const Trajectory& b, double tolerance) {
  TrajectorySample sa, sb;
  for (int i = 0; i <= 500; ++i) {
    const double t = a.duration() * i / 500.0;
    a.sample(t, sa);
    b.sample(t, sb);
    EXPECT_TRUE(sa.q.isApprox(sb.q, tolerance)) << "t " << t;
    EXPECT_LE((sa.qd - sb.qd).cwiseAbs().maxCoeff(), tolerance) << "t " << t;
    EXPECT_LE((sa.qdd - sb.qdd).cwiseAbs().maxCoeff(), tolerance * 10) << "t " << t;
    EXPECT_LE((sa.jerk - sb.jerk).cwiseAbs().maxCoeff(), tolerance * 100) << "t " << t;
  }
}

TEST(BSplineTrajectory, WithoutInteriorPointsIsTheQuintic) {
  std::mt19937_64 rng(51);
  const Eigen::VectorXd q0 = uniform_vector(rng, 5, -2.0, 2.0);
  const Eigen::VectorXd qf = uniform_vector(rng, 5, -2.0, 2.0);
  const BSplineTrajectory spline(q0, qf, 1.3, Eigen::MatrixXd(0, 5));
  EXPECT_EQ(spline.interior_count(), 0);
  expect_same_motion(spline, QuinticTrajectory(q0, qf, 1.3), 1e-12);
}

TEST(BSplineTrajectory, QuinticInteriorReproducesTheQuintic) {
  std::mt19937_64 rng(52);
  for (int count : {1, 2, 3, 5, 8, 20}) {
    SCOPED_TRACE(count);
    const Eigen::VectorXd q0 = uniform_vector(rng, 3, -2.0, 2.0);
    const Eigen::VectorXd qf = uniform_vector(rng, 3, -2.0, 2.0);
    const Eigen::MatrixXd interior = BSplineTrajectory::quintic_interior(q0, qf, count);
    ASSERT_EQ(interior.rows(), count);
    ASSERT_EQ(interior.cols(), 3);
    const BSplineTrajectory spline(q0, qf, 2.0, interior);
    expect_same_motion(spline, QuinticTrajectory(q0, qf, 2.0), 1e-11);
  }
}

TEST(BSplineTrajectory, SetInteriorReshapesWithoutAllocating) {
  std::mt19937_64 rng(53);
  const Eigen::VectorXd q0 = uniform_vector(rng, 4, -1.0, 1.0);
  const Eigen::VectorXd qf = uniform_vector(rng, 4, -1.0, 1.0);
  BSplineTrajectory spline(q0, qf, 1.0, BSplineTrajectory::quintic_interior(q0, qf, 6));
  const std::unique_ptr<Trajectory> before = spline.clone();
  const Eigen::MatrixXd moved = spline.interior() + Eigen::MatrixXd::Constant(6, 4, 0.2);
  {
    const testing::AllocationCounter counter;
    spline.set_interior(moved);
    EXPECT_EQ(counter.count(), 0u);
  }
  EXPECT_EQ(spline.interior(), moved);
  TrajectorySample a, b;
  spline.sample(0.5, a);
  before->sample(0.5, b);
  // With 6 interior points only they have weight at the midpoint, and the weights sum to one.
  EXPECT_LE(((a.q - b.q).array() - 0.2).abs().maxCoeff(), 1e-12);
  // The ends did not move.
  spline.sample(1.0, a);
  EXPECT_EQ(Eigen::VectorXd(a.q), qf);
}

TEST(BSplineTrajectory, RejectsBadInput) {
  const Eigen::Vector2d q(0.1, 0.2);
  const Eigen::MatrixXd ok = Eigen::MatrixXd::Zero(3, 2);
  expect_invalid([&] { BSplineTrajectory(q, q, 1.0, Eigen::MatrixXd::Zero(3, 3)); },
                 "interior columns (one per joint)");
  Eigen::MatrixXd nan_point = ok;
  nan_point(2, 1) = kNaN;
  expect_invalid([&] { BSplineTrajectory(q, q, 1.0, nan_point); }, "interior[2, 1]");
  expect_invalid([&] { BSplineTrajectory(q, q, -0.5, ok); }, "duration must be positive");
  expect_invalid([&] { BSplineTrajectory(Eigen::Vector2d(kNaN, 0), q, 1.0, ok); }, "q0[0]");
  expect_invalid([&] { BSplineTrajectory(q, Eigen::Vector3d::Zero(), 1.0, ok); }, "same size as q0");
  BSplineTrajectory spline(q, q, 1.0, ok);
  expect_invalid([&] { spline.set_interior(Eigen::MatrixXd::Zero(4, 2)); }, "set_interior: rows");
  expect_invalid([&] { spline.set_interior(Eigen::MatrixXd::Zero(3, 1)); }, "set_interior: columns");
  expect_invalid([&] { spline.set_interior(nan_point); }, "interior[2, 1]");
  expect_invalid([&] { BSplineTrajectory::quintic_interior(q, q, -1); }, "count must be >= 0");
}

// ---------------------------------------------------------------------------------------------
struct SCurveCase {
  Eigen::VectorXd q0, qf, v, a, j;
};

// Random moves covering every double-S regime: long and short moves, limits reached or not.
SCurveCase random_scurve(std::mt19937_64& rng, int n) {
  SCurveCase c;
  c.q0 = uniform_vector(rng, n, -2.0, 2.0);
  c.qf = c.q0 + uniform_vector(rng, n, -3.0, 3.0).cwiseProduct(uniform_vector(rng, n, 0.01, 1.0));
  c.v = uniform_vector(rng, n, 0.3, 3.0);
  c.a = uniform_vector(rng, n, 1.0, 20.0);
  c.j = uniform_vector(rng, n, 5.0, 500.0);
  return c;
}

std::vector<JointLimits> motion_limits(const SCurveCase& c) {
  std::vector<JointLimits> limits(c.q0.size());
  for (int i = 0; i < c.q0.size(); ++i) {
    limits[i].qd_max = c.v[i];
    limits[i].qdd_max = c.a[i];
    limits[i].jerk_max = c.j[i];
  }
  return limits;
}

bool is_bang_bang(const SCurveTrajectory& traj, const SCurveCase& c, int joint) {
  const auto at = [](double value, double limit) { return std::abs(std::abs(value) - limit) <= 1e-9 * limit; };
  TrajectorySample s;
  for (int k = 1; k < 10000; ++k) {
    traj.sample(traj.duration() * k / 10000.0, s);
    const bool ok = s.jerk[joint] == 0.0 ? at(s.qdd[joint], c.a[joint]) || at(s.qd[joint], c.v[joint])
                                         : at(s.jerk[joint], c.j[joint]);
    if (!ok) return false;
  }
  return true;
}

TEST(SCurveTrajectory, RespectsItsOwnLimitsAndIsTimeOptimal) {
  std::mt19937_64 rng(61);
  for (int trial = 0; trial < 40; ++trial) {
    const SCurveCase c = random_scurve(rng, 1 + trial % 6);
    const SCurveTrajectory traj(c.q0, c.qf, c.v, c.a, c.j);
    EXPECT_EQ(traj.duration(), traj.minimum_duration());
    EXPECT_TRUE(check_limits(traj, motion_limits(c), 1e-4).empty()) << "trial " << trial;
    // Time-optimal structure (bang-bang in jerk) on the slowest joint, the one not slowed down:
    // its jerk is +-jerk_max or zero, and zero only while it runs at its acceleration or its speed
    // limit. Any slack (a lower cruise speed, a pause) breaks it.
    bool optimal_joint = false;
    for (int i = 0; i < traj.dof(); ++i) optimal_joint |= is_bang_bang(traj, c, i);
    EXPECT_TRUE(optimal_joint) << "trial " << trial;
  }
}

TEST(SCurveTrajectory, TightenedLimitIsReportedForTheRightJointAndQuantity) {
  std::mt19937_64 rng(62);
  const char* const names[3] = {"qd", "qdd", "jerk"};
  for (int trial = 0; trial < 30; ++trial) {
    const SCurveCase c = random_scurve(rng, 4);
    const SCurveTrajectory traj(c.q0, c.qf, c.v, c.a, c.j);
    const int joint = trial % 4;
    const int quantity = (trial / 4) % 3;
    std::vector<JointLimits> limits = motion_limits(c);
    const double tight = 0.9 * peak(traj, quantity + 1)[joint];
    double* fields[3] = {&limits[joint].qd_max, &limits[joint].qdd_max, &limits[joint].jerk_max};
    *fields[quantity] = tight;
    const std::vector<LimitViolation> found = check_limits(traj, limits, 1e-4);
    ASSERT_EQ(found.size(), 1u) << "trial " << trial;
    EXPECT_EQ(found[0].joint, joint);
    EXPECT_EQ(found[0].quantity, names[quantity]);
    EXPECT_GT(std::abs(found[0].value), tight);
    EXPECT_EQ(std::abs(found[0].limit), tight);
    EXPECT_EQ(std::signbit(found[0].limit), std::signbit(found[0].value));
    // It is the first offending sample: the one dt earlier is within the limit.
    TrajectorySample s;
    traj.sample(found[0].time - 1e-4, s);
    const VectorJ& earlier = derivative_getters()[quantity + 1](s);
    EXPECT_LE(std::abs(earlier[joint]), tight * (1 + 1e-9));
  }
}

TEST(SCurveTrajectory, StretchedDurationKeepsLimitsAndSynchronizesJoints) {
  std::mt19937_64 rng(63);
  for (int trial = 0; trial < 20; ++trial) {
    const SCurveCase c = random_scurve(rng, 5);
    const double minimum = SCurveTrajectory(c.q0, c.qf, c.v, c.a, c.j).minimum_duration();
    const double duration = minimum * (1.0 + 0.1 * trial);
    const SCurveTrajectory traj(c.q0, c.qf, c.v, c.a, c.j, duration);
    EXPECT_EQ(traj.duration(), duration);
    EXPECT_EQ(traj.minimum_duration(), minimum);
    EXPECT_TRUE(Eigen::VectorXd(traj.qd_max()) == c.v && Eigen::VectorXd(traj.qdd_max()) == c.a &&
                Eigen::VectorXd(traj.jerk_max()) == c.j);
    EXPECT_TRUE(check_limits(traj, motion_limits(c), 1e-4).empty()) << "trial " << trial;
    // Every joint is still moving shortly before the end and arrives at qf exactly at it.
    TrajectorySample s;
    traj.sample(0.98 * duration, s);
    for (int i = 0; i < traj.dof(); ++i) {
      if (c.q0[i] != c.qf[i]) EXPECT_NE(s.qd[i], 0.0) << "joint " << i;
    }
    traj.sample(duration * (1 - 1e-12), s);
    EXPECT_LE((s.q - c.qf).cwiseAbs().maxCoeff(), 1e-12);
    traj.sample(duration, s);
    EXPECT_EQ(Eigen::VectorXd(s.q), c.qf);
  }
}

TEST(SCurveTrajectory, IsPointSymmetricAboutItsMidpoint) {
  std::mt19937_64 rng(64);
  const SCurveCase c = random_scurve(rng, 6);
  const double minimum = SCurveTrajectory(c.q0, c.qf, c.v, c.a, c.j).minimum_duration();
  const SCurveTrajectory traj(c.q0, c.qf, c.v, c.a, c.j, 1.3 * minimum);
  TrajectorySample a, b;
  for (int i = 1; i < 100; ++i) {
    const double t = traj.duration() * i / 200.0;
    traj.sample(t, a);
    traj.sample(traj.duration() - t, b);
    EXPECT_LE((a.q + b.q - c.q0 - c.qf).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE((a.qd - b.qd).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(SCurveTrajectory, JointWithoutMotionStaysPut) {
  const Eigen::Vector2d q0(0.5, -0.2), qf(0.5, 0.8), lim(1.0, 1.0);
  const SCurveTrajectory traj(q0, qf, lim, 10 * lim, 100 * lim);
  TrajectorySample s;
  for (int i = 0; i <= 20; ++i) {
    traj.sample(traj.duration() * i / 20.0, s);
    EXPECT_EQ(s.q[0], 0.5);
    EXPECT_EQ(s.qd[0], 0.0);
  }
  const SCurveTrajectory still(q0, q0, lim, lim, lim, 1.0);
  still.sample(0.5, s);
  EXPECT_EQ(Eigen::VectorXd(s.q), Eigen::VectorXd(q0));
}

TEST(SCurveTrajectory, RejectsBadInput) {
  const Eigen::Vector2d q0(0.0, 0.0), qf(1.0, -1.0), lim(1.0, 2.0);
  expect_invalid([&] { SCurveTrajectory(q0, qf, Eigen::Vector2d(1.0, 0.0), lim, lim); },
                 "qd_max[1]: must be positive");
  expect_invalid([&] { SCurveTrajectory(q0, qf, lim, Eigen::Vector2d(kNaN, 1.0), lim); },
                 "qdd_max[0]: must be positive");
  expect_invalid([&] { SCurveTrajectory(q0, qf, lim, lim, Eigen::Vector2d(-1.0, 1.0)); },
                 "jerk_max[0]: must be positive");
  expect_invalid([&] { SCurveTrajectory(q0, qf, lim, lim, Eigen::Vector3d::Ones()); },
                 "jerk_max: expected 2 values, got 3");
  expect_invalid([&] { SCurveTrajectory(q0, q0, lim, lim, lim); }, "qf equals q0 on every joint");
  expect_invalid([&] { SCurveTrajectory(q0, Eigen::Vector2d(kNaN, 0), lim, lim, lim); }, "qf[0]");
  const double minimum = SCurveTrajectory(q0, qf, lim, lim, lim).minimum_duration();
  expect_invalid([&] { SCurveTrajectory(q0, qf, lim, lim, lim, 0.9 * minimum); },
                 "duration must be at least the minimum " + format_value(minimum));
  expect_invalid([&] { SCurveTrajectory(q0, qf, lim, lim, lim, 0.0); }, "duration must be positive");
}

// ---------------------------------------------------------------------------------------------
TEST(ShapedTrajectory, ZvdImpulsesHaveUnitSumAndDampedPeriodSpacing) {
  const QuinticTrajectory base(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Ones(2), 1.0);
  for (double zeta : {0.0, 0.01, 0.1, 0.5, 0.9}) {
    const ShapedTrajectory shaped(base, 4.0, zeta);
    EXPECT_TRUE(shaped.frequency_hz() == 4.0 && shaped.damping_ratio() == zeta);
    EXPECT_EQ(shaped.base().duration(), 1.0);
    const auto& a = shaped.amplitudes();
    EXPECT_NEAR(a[0] + a[1] + a[2], 1.0, 1e-15);
    const double k = std::exp(-zeta * kPi / std::sqrt(1 - zeta * zeta));
    EXPECT_NEAR(a[1] / a[0], 2 * k, 1e-14);
    EXPECT_NEAR(a[2] / a[0], k * k, 1e-14);
    const double damped_period = 1.0 / (4.0 * std::sqrt(1 - zeta * zeta));
    EXPECT_EQ(shaped.impulse_times()[0], 0.0);
    EXPECT_NEAR(shaped.impulse_times()[1], damped_period / 2, 1e-15);
    EXPECT_NEAR(shaped.impulse_times()[2], damped_period, 1e-15);
    EXPECT_NEAR(shaped.duration(), 1.0 + damped_period, 1e-15);
  }
}

// Peak |x - 1| after `settle` of x'' = w^2 (u - x) - 2 zeta w x' driven by u = traj's joint 0,
// integrated by RK4 with a 0.1 ms step.
double residual_vibration(const Trajectory& traj, double frequency_hz, double zeta, double settle) {
  const double w = 2 * kPi * frequency_hz;
  const double dt = 1e-4;
  TrajectorySample s;
  const auto input = [&](double t) {
    traj.sample(t, s);
    return s.q[0];
  };
  const auto accel = [&](double u, double x, double v) { return w * w * (u - x) - 2 * zeta * w * v; };
  double x = 0.0, v = 0.0, residual = 0.0;
  const int steps = static_cast<int>(std::round((settle + 2.0) / dt));
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    const double u0 = input(t), u1 = input(t + dt / 2), u2 = input(t + dt);
    const double k1x = v, k1v = accel(u0, x, v);
    const double k2x = v + dt / 2 * k1v, k2v = accel(u1, x + dt / 2 * k1x, v + dt / 2 * k1v);
    const double k3x = v + dt / 2 * k2v, k3v = accel(u1, x + dt / 2 * k2x, v + dt / 2 * k2v);
    const double k4x = v + dt * k3v, k4v = accel(u2, x + dt * k3x, v + dt * k3v);
    x += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (t + dt >= settle) residual = std::max(residual, std::abs(x - 1.0));
  }
  return residual;
}

TEST(ShapedTrajectory, SuppressesResidualVibrationOfTheDesignMode) {
  const double f = 4.0, zeta = 0.02;
  // A near-step: 1 rad in 2 ms against a 250 ms period.
  const QuinticTrajectory step(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1), 0.002);
  const ShapedTrajectory shaped(step, f, zeta);
  const double settle = shaped.duration();
  const double unshaped = residual_vibration(step, f, zeta, settle);
  EXPECT_GT(unshaped, 0.5);  // the step rings at almost full amplitude
  EXPECT_LT(residual_vibration(shaped, f, zeta, settle), 1e-3 * unshaped);
  // ZVD tolerates a 10 % error in the frequency (theory: about 2.5 % of the unshaped residual).
  const double detuned = residual_vibration(step, 1.1 * f, zeta, settle);
  EXPECT_LT(residual_vibration(shaped, 1.1 * f, zeta, settle), 0.05 * detuned);
}

// EI leaves 5 % at its design frequency and at most about that over 0.8 to 1.2 times it, where ZVD
// leaves more at the band's ends; simulated, a step through each on a detuned mode.
TEST(ShapedTrajectory, EiKeepsTheVibrationLowOverAWiderBandThanZvd) {
  const double f = 4.0, zeta = 0.01;
  const QuinticTrajectory step(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1), 0.002);
  const ShapedTrajectory ei(step, f, zeta, Shaper::Ei), zvd(step, f, zeta);
  const ShaperImpulses undamped = shaper_impulses(Shaper::Ei, f, 0.0);
  EXPECT_NEAR(undamped.amplitudes[0], 1.05 / 4, 1e-15);
  EXPECT_NEAR(undamped.amplitudes[1], 0.95 / 2, 1e-15);
  EXPECT_NEAR(ei.amplitudes()[0] + ei.amplitudes()[1] + ei.amplitudes()[2], 1.0, 1e-15);
  EXPECT_EQ(ei.impulse_times(), zvd.impulse_times());
  const double settle = ei.duration();
  const auto fraction = [&](const Trajectory& shaped, double ratio) {
    return residual_vibration(shaped, ratio * f, zeta, settle) / residual_vibration(step, ratio * f, zeta, settle);
  };
  // 5 % of the step's ringing as it was when the last impulse came (the unshaped one has decayed by
  // then, exp(-zeta w Td) = 0.94, so the simulated fraction is 5.3 %).
  EXPECT_NEAR(fraction(ei, 1.0), 0.05 / std::exp(-zeta * 2 * kPi * f * ei.impulse_times()[2]), 5e-4);
  for (double ratio : {0.8, 1.2}) {
    EXPECT_LT(fraction(ei, ratio), 0.055) << ratio;
    EXPECT_GT(fraction(zvd, ratio), 0.08) << ratio;
  }
  EXPECT_LT(fraction(ei, 0.85), 0.01);  // one of its two zeros
}

TEST(ShapedTrajectory, RejectsBadInput) {
  const QuinticTrajectory base(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1), 1.0);
  for (double bad : {0.0, -2.0, kNaN, std::numeric_limits<double>::infinity()}) {
    expect_invalid([&] { ShapedTrajectory(base, bad, 0.1); }, "frequency_hz: must be positive");
  }
  for (double bad : {-0.1, 1.0, 2.0, kNaN}) {
    expect_invalid([&] { ShapedTrajectory(base, 3.0, bad); }, "damping_ratio: must lie in [0, 1)");
  }
  expect_invalid([&] { ShapedTrajectory(base, 3.0, 0.5, Shaper::Ei); }, "damping_ratio: must lie in [0, 0.5) for EI");
  EXPECT_EQ(shaper_from_string("ei"), Shaper::Ei);
  expect_invalid([] { shaper_from_string("zv"); }, "shaper");
}

// ---------------------------------------------------------------------------------------------
TEST(CheckLimits, ReportsPositionLimitsWithTheBoundCrossed) {
  const QuinticTrajectory traj(Eigen::Vector2d(0.0, 1.0), Eigen::Vector2d(1.0, 0.0), 1.0);
  std::vector<JointLimits> limits(2);
  EXPECT_TRUE(check_limits(traj, limits, 1e-3).empty());  // unlimited
  limits[0].q_max = 0.8;
  limits[1].q_min = 0.2;
  const std::vector<LimitViolation> found = check_limits(traj, limits, 1e-3);
  ASSERT_EQ(found.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(found[i].joint, i);
    EXPECT_EQ(found[i].quantity, "q");
    // The move is symmetric: both cross at the same time, just past q = 0.8 (resp. 0.2).
    EXPECT_EQ(found[i].time, found[0].time);
  }
  EXPECT_EQ(found[0].limit, 0.8);
  EXPECT_GT(found[0].value, 0.8);
  EXPECT_EQ(found[1].limit, 0.2);
  EXPECT_LT(found[1].value, 0.2);
  TrajectorySample s;
  traj.sample(found[0].time - 1e-3, s);
  EXPECT_LE(s.q[0], 0.8);
}

TEST(CheckLimits, OrdersByJointThenQuantityAndReportsAStartViolationAtTimeZero) {
  const QuinticTrajectory traj(Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, 1.0), 1.0);
  std::vector<JointLimits> limits(2);
  limits[1].jerk_max = 1.0;
  limits[1].qd_max = 1.0;
  limits[0].q_min = 0.1;
  const std::vector<LimitViolation> found = check_limits(traj, limits, 1e-3);
  ASSERT_EQ(found.size(), 3u);
  EXPECT_EQ(found[0].joint, 0);
  EXPECT_EQ(found[0].quantity, "q");
  EXPECT_EQ(found[0].time, 0.0);
  EXPECT_EQ(found[1].joint, 1);
  EXPECT_EQ(found[1].quantity, "qd");
  EXPECT_EQ(found[2].quantity, "jerk");
}

TEST(CheckLimits, RejectsBadInput) {
  const QuinticTrajectory traj(Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, 1.0), 1.0);
  std::vector<JointLimits> limits(2);
  for (double bad : {0.0, -1e-3, kNaN}) {
    expect_invalid([&] { check_limits(traj, limits, bad); }, "check_limits: dt");
  }
  expect_invalid([&] { check_limits(traj, std::vector<JointLimits>(3), 1e-3); },
                 "limits (one per joint)");
  limits[1].qd_max = kNaN;
  expect_invalid([&] { check_limits(traj, limits, 1e-3); }, "check_limits: limits[1].qd_max");
}

}  // namespace
}  // namespace psofnn
