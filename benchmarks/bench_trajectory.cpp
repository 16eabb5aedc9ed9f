// Reference sampling cost per call for each trajectory family (paper3 move, 3 joints).
#include <benchmark/benchmark.h>

#include "psofnn/trajectory/reference_spec.hpp"

using namespace psofnn;

namespace {

const Eigen::Vector3d kStart(0.0, 0.3, -0.6), kGoal(1.0, 0.9, -1.2);

void sweep(benchmark::State& state, const Trajectory& trajectory) {
  TrajectorySample sample;
  double t = 0.0;
  const double dt = trajectory.duration() / 1000.0;
  for (auto _ : state) {
    trajectory.sample(t, sample);
    benchmark::DoNotOptimize(sample.q.data());
    t = t + dt > trajectory.duration() ? 0.0 : t + dt;
  }
}

void BM_Quintic(benchmark::State& s) { sweep(s, QuinticTrajectory(kStart, kGoal, 1.5)); }

void BM_BSpline8(benchmark::State& s) {
  sweep(s, BSplineTrajectory(kStart, kGoal, 1.5, BSplineTrajectory::quintic_interior(kStart, kGoal, 8)));
}

void BM_SCurve(benchmark::State& s) {
  sweep(s, SCurveTrajectory(kStart, kGoal, Eigen::Vector3d(1.5, 1, 2), Eigen::Vector3d(6, 4, 10),
                            Eigen::Vector3d(60, 30, 200), 1.5));
}

void BM_ShapedQuintic(benchmark::State& s) { sweep(s, ShapedTrajectory(QuinticTrajectory(kStart, kGoal, 1.5), 8.0, 0.02)); }

void BM_SetInterior8(benchmark::State& s) {
  BSplineTrajectory spline(kStart, kGoal, 1.5, BSplineTrajectory::quintic_interior(kStart, kGoal, 8));
  Eigen::MatrixXd points = spline.interior();
  for (auto _ : s) {
    points(0, 0) += 1e-9;
    spline.set_interior(points);
    benchmark::ClobberMemory();
  }
}

}  // namespace

BENCHMARK(BM_Quintic);
BENCHMARK(BM_BSpline8);
BENCHMARK(BM_SCurve);
BENCHMARK(BM_ShapedQuintic);
BENCHMARK(BM_SetInterior8);
BENCHMARK_MAIN();
