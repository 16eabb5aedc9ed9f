"""AdaptivePso from Python: built-in, batch and scalar objectives give the same runs, determinism
across threads, callbacks and the tqdm helper, NaN costs, exceptions reaching the caller, the GIL
released for built-in objectives, and input validation."""
import io
import os
import threading
import time

import numpy as np
import pytest

import psofnn as pf
from psofnn.pso import TqdmProgress


def box(d, half):
    return -half * np.ones(d), half * np.ones(d)


def rastrigin_numpy(x):
    return 10 * x.shape[1] + np.sum(x ** 2 - 10 * np.cos(2 * np.pi * x), axis=1)


def test_builtin_batch_and_scalar_objectives_give_the_same_run():
    lower, upper = box(6, 5.12)
    pso = pf.AdaptivePso(lower, upper, particles=12, iterations=60, inertia="adaptive", seed=3, threads=1)
    rastrigin = pf.benchmarks.rastrigin
    builtin = pso.minimize(rastrigin)
    batch = pso.minimize(lambda x: rastrigin(x))
    scalar = pso.minimize(lambda x: rastrigin(x), batch=False)
    for other in (batch, scalar):
        assert np.array_equal(other.history, builtin.history)
        assert np.array_equal(other.x, builtin.x)
    points = np.random.default_rng(0).uniform(-5.12, 5.12, (50, 6))
    np.testing.assert_allclose(rastrigin(points), rastrigin_numpy(points), rtol=1e-12)
    assert builtin.evaluations == 12 * 60 and builtin.iterations == 60
    assert builtin.history.shape == (60,)
    assert np.all(np.diff(builtin.history) <= 0)
    assert builtin.f == builtin.history[-1] == rastrigin(builtin.x)
    assert 1 <= builtin.converged_iteration <= 60
    assert builtin.nan_evaluations == 0 and not builtin.stopped_by_callback
    assert repr(builtin).startswith("PsoResult(f=")


def test_same_seed_same_result_for_any_thread_count():
    lower, upper = box(10, 32.768)
    runs = [pf.AdaptivePso(lower, upper, iterations=80, inertia=rule, seed=11, threads=threads)
            .minimize(pf.benchmarks.ackley)
            for rule in ("paper", "adaptive", "linear") for threads in (1, 2, 8)]
    for rule in range(3):
        reference = runs[3 * rule]
        for other in runs[3 * rule + 1:3 * rule + 3]:
            assert np.array_equal(other.history, reference.history)
            assert np.array_equal(other.x, reference.x)
    other_seed = pf.AdaptivePso(lower, upper, iterations=80, seed=12).minimize(pf.benchmarks.ackley)
    assert not np.array_equal(other_seed.history, runs[0].history)


def test_the_swarm_finds_shifted_minima():
    shift = np.linspace(-2, 2, 5)
    lower, upper = box(5, 5.12)
    for name in ("sphere", "rosenbrock", "rastrigin", "ackley", "griewank"):
        f = pf.BenchmarkFunction(name, shift=shift)
        assert f(shift) == pytest.approx(0.0, abs=1e-12)
        assert f.name == name and np.array_equal(f.shift, shift)
        result = pf.AdaptivePso(lower, upper, iterations=600, inertia="adaptive", seed=1, threads=1).minimize(f)
        assert result.f < 0.5 * f(np.zeros(5)), name
        if name == "sphere":
            np.testing.assert_allclose(result.x, shift, atol=1e-6)
    assert pf.benchmarks.rastrigin.domain == (-5.12, 5.12)
    assert pf.benchmarks.sphere(np.ones((4, 3))).shape == (4,)
    assert pf.benchmarks.griewank.shifted(np.ones(3))(np.ones(3)) == pytest.approx(0.0, abs=1e-12)


def test_every_bound_rule_keeps_evaluated_points_in_the_box():
    lower, upper = np.array([-1.0, 0.0, 2.0]), np.array([1.0, 0.5, 3.0])
    for bounds in ("clamp", "reflect", "periodic"):
        for clamp in (0.2, 1.0, np.inf):
            outside = []

            def pulled_out(x):
                outside.append(np.sum(~np.isfinite(x)) + np.sum(x < lower) + np.sum(x > upper))
                return np.sum((x - [5.0, -5.0, 2.5]) ** 2, axis=1)

            result = pf.AdaptivePso(lower, upper, iterations=100, bounds=bounds, velocity_clamp=clamp).minimize(
                pulled_out)
            assert sum(outside) == 0, (bounds, clamp)
            assert np.all(result.x >= lower) and np.all(result.x <= upper)


def test_target_and_callback_stop_the_run():
    lower, upper = box(4, 5.0)
    early = pf.AdaptivePso(lower, upper, iterations=2000, inertia="linear", target=1e-4).minimize(
        pf.benchmarks.sphere)
    assert early.iterations < 2000 and early.f <= 1e-4 < early.history[-2]
    seen = []

    def stop_at_five(progress):
        seen.append((progress.iteration, progress.best, progress.evaluations))
        return progress.iteration < 5

    stopped = pf.AdaptivePso(lower, upper, particles=8, iterations=100).minimize(
        pf.benchmarks.sphere, callback=stop_at_five)
    assert stopped.stopped_by_callback and stopped.iterations == 5
    assert [s[0] for s in seen] == [1, 2, 3, 4, 5]
    assert [s[2] for s in seen] == [8, 16, 24, 32, 40]
    np.testing.assert_array_equal([s[1] for s in seen], stopped.history)
    none_returned = pf.AdaptivePso(lower, upper, iterations=7).minimize(pf.benchmarks.sphere, callback=lambda p: None)
    assert none_returned.iterations == 7 and not none_returned.stopped_by_callback


def test_tqdm_progress_counts_every_iteration():
    lower, upper = box(3, 5.0)
    with TqdmProgress(50, file=io.StringIO()) as progress:
        result = pf.AdaptivePso(lower, upper, iterations=50).minimize(pf.benchmarks.sphere, callback=progress)
        assert progress.bar.n == 50
        assert progress.bar.postfix == f"best={result.f:.4g}"


def test_nan_costs_rank_worst_and_are_reported():
    lower, upper = box(3, 1.0)

    def half_nan(x):
        cost = np.sum(x ** 2, axis=1)
        cost[x[:, 0] > 0] = np.nan
        return cost

    result = pf.AdaptivePso(lower, upper, iterations=40, inertia="adaptive").minimize(half_nan)
    assert result.nan_evaluations > 0
    assert np.isfinite(result.f) and result.x[0] <= 0


def test_objective_and_callback_exceptions_reach_the_caller():
    lower, upper = box(2, 1.0)
    pso = pf.AdaptivePso(lower, upper, iterations=50, threads=2)
    pso.minimize(pf.benchmarks.sphere)  # the OpenMP pool exists from here on
    tasks = set(os.listdir("/proc/self/task")) if os.path.isdir("/proc/self/task") else None
    calls = []

    def failing(x):
        calls.append(1)
        if len(calls) == 3:
            raise ZeroDivisionError("diverged")
        return np.sum(x ** 2, axis=1)

    with pytest.raises(ZeroDivisionError, match="diverged"):
        pso.minimize(failing)
    assert len(calls) == 3
    with pytest.raises(KeyError):
        pso.minimize(lambda x: {}["missing"], batch=False)

    def bad_callback(progress):
        raise RuntimeError(f"stop at {progress.iteration}")

    with pytest.raises(RuntimeError, match="stop at 1"):
        pso.minimize(pf.benchmarks.sphere, callback=bad_callback)
    assert pso.minimize(pf.benchmarks.sphere).iterations == 50  # still usable
    if tasks is not None:
        # No thread left behind: every thread now was there before (another test's pool may shrink).
        assert set(os.listdir("/proc/self/task")) <= tasks


def test_builtin_objectives_run_without_the_gil():
    lower, upper = box(30, 5.12)
    start = time.perf_counter()
    pf.AdaptivePso(lower, upper, iterations=500, threads=1).minimize(pf.benchmarks.rastrigin)
    iterations = int(500 * 0.4 / max(time.perf_counter() - start, 1e-4))  # a run of about 0.4 s
    pso = pf.AdaptivePso(lower, upper, iterations=max(iterations, 500), threads=1)
    stamps, stop = [], threading.Event()

    def tick():
        while not stop.is_set():
            stamps.append(time.perf_counter())
            time.sleep(0.001)

    ticker = threading.Thread(target=tick)
    ticker.start()
    try:
        start = time.perf_counter()
        pso.minimize(pf.benchmarks.rastrigin)
        end = time.perf_counter()
    finally:
        stop.set()
        ticker.join()
    # Python ran in another thread while the swarm was being evaluated.
    margin = 0.05 * (end - start)
    assert any(start + margin < s < end - margin for s in stamps)


def test_bad_inputs_raise_clear_errors():
    with pytest.raises(ValueError, match=r"upper\[1\]: must exceed lower\[1\]"):
        pf.AdaptivePso([0, 1], [1, 1])
    with pytest.raises(ValueError, match=r"upper\[0\]: must be finite"):
        pf.AdaptivePso([0, 0], [np.inf, 1])
    with pytest.raises(ValueError, match="particles"):
        pf.AdaptivePso([0], [1], particles=1)
    with pytest.raises(ValueError, match="iterations"):
        pf.AdaptivePso([0], [1], iterations=0)
    with pytest.raises(ValueError, match="inertia"):
        pf.AdaptivePso([0], [1], inertia="constant")
    with pytest.raises(ValueError, match="bounds"):
        pf.AdaptivePso([0], [1], bounds="wrap")
    with pytest.raises(ValueError, match="velocity_clamp"):
        pf.AdaptivePso([0], [1], velocity_clamp=0.0)
    with pytest.raises(ValueError, match="target"):
        pf.AdaptivePso([0], [1], target=np.nan)
    with pytest.raises(ValueError, match=r"PsoOptions.stall_iterations: must be >= 0.*-3"):
        pf.AdaptivePso([0], [1], stall_iterations=-3)
    with pytest.raises(ValueError, match=r"PsoOptions.stall_tolerance: must be >= 0"):
        pf.AdaptivePso([0], [1], stall_tolerance=-0.5)
    with pytest.raises(ValueError, match="orthogonal"):
        pf.BenchmarkFunction("levy", rotation=2 * np.eye(3))
    with pytest.raises(ValueError, match="dimension"):
        pf.BenchmarkFunction.shifted_rotated("schwefel", 0, 1)
    pso = pf.AdaptivePso([0, 0], [1, 1], particles=5, iterations=3)
    with pytest.raises(ValueError, match=r"returned shape \(5, 1\), expected \(5,\)"):
        pso.minimize(lambda x: np.sum(x, axis=1, keepdims=True))
    with pytest.raises(ValueError, match=r"returned shape \(\), expected \(5,\)"):
        pso.minimize(lambda x: float(np.sum(x)))
    with pytest.raises(ValueError, match="must return an array"):
        pso.minimize(lambda x: "cost")
    with pytest.raises(TypeError, match="callable"):
        pso.minimize(42)
    with pytest.raises(ValueError, match="size of the shift"):
        pso.minimize(pf.BenchmarkFunction("sphere", shift=np.zeros(3)))
    with pytest.raises(ValueError, match="unknown name 'booth'"):
        pf.BenchmarkFunction("booth")
    with pytest.raises(ValueError, match="dimension"):
        pf.AdaptivePso([0], [1]).minimize(pf.benchmarks.rosenbrock)
    with pytest.raises(ValueError, match=r"set_initial_guess\[1\]"):
        pso.set_initial_guess([0.5, 2.0])
    with pytest.raises(ValueError, match="must be finite"):
        pf.benchmarks.sphere(np.array([0.0, np.inf]))


def test_stall_termination_and_the_stop_reason():
    lower, upper = box(3, 1.0)
    full = pf.AdaptivePso(lower, upper, iterations=200, seed=4).minimize(lambda x: 1.0 + np.sum(x ** 2, axis=1))
    assert full.stop == "iterations" and full.iterations == 200
    pso = pf.AdaptivePso(lower, upper, iterations=200, seed=4, stall_iterations=15, stall_tolerance=1e-9)
    stalled = pso.minimize(lambda x: 1.0 + np.sum(x ** 2, axis=1))
    assert stalled.stop == "stall" and stalled.iterations < 200
    assert stalled.evaluations == 30 * stalled.iterations
    np.testing.assert_array_equal(stalled.history, full.history[:stalled.iterations])
    assert "stop='stall'" in repr(stalled) and "stall_iterations=15" in repr(pso)
    target = pf.AdaptivePso(lower, upper, iterations=200, target=1.5).minimize(lambda x: 1.0 + np.sum(x ** 2, axis=1))
    assert target.stop == "target"
    called = pf.AdaptivePso(lower, upper, iterations=200).minimize(pf.benchmarks.sphere, callback=lambda p: False)
    assert called.stop == "callback" and called.iterations == 1


def test_shifted_rotated_suite_functions():
    assert pf.BenchmarkFunction.names == ["sphere", "rosenbrock", "rastrigin", "ackley", "griewank", "ellipsoid",
                                          "schwefel", "levy"]
    for name in pf.BenchmarkFunction.names:
        f = pf.BenchmarkFunction.shifted_rotated(name, 10, 3)
        assert f.name == name and f.shift.shape == (10,) and f.rotation.shape == (10, 10)
        np.testing.assert_allclose(f.rotation.T @ f.rotation, np.eye(10), atol=1e-12)
        assert abs(f(f.shift)) < 1e-9
        same = pf.BenchmarkFunction(name, shift=f.shift, rotation=f.rotation)
        points = np.random.default_rng(1).uniform(*f.domain, (20, 10))
        np.testing.assert_array_equal(same(points), f(points))
        assert np.all(f(points) > 0) and "rotated" in repr(f)
    # A rotated sphere is still |x - o|^2; the ellipsoid is not rotation invariant.
    sphere = pf.BenchmarkFunction.shifted_rotated("sphere", 4, 0)
    x = np.array([0.5, -1.0, 2.0, 0.0])
    assert sphere(x) == pytest.approx(np.sum((x - sphere.shift) ** 2), rel=1e-12)
    ellipsoid = pf.BenchmarkFunction.shifted_rotated("ellipsoid", 4, 0)
    plain = pf.BenchmarkFunction("ellipsoid", shift=ellipsoid.shift)
    assert ellipsoid(x) != pytest.approx(plain(x), rel=1e-3)


def test_threads_have_a_documented_upper_bound():
    with pytest.raises(ValueError, match=r"PsoOptions\.threads: must be in \[0, 1024\].*got 100000"):
        pf.AdaptivePso([0], [1], threads=100000)
    with pytest.raises(ValueError, match=r"PsoOptions\.threads"):
        pf.AdaptivePso([0], [1], threads=-1)


@pytest.mark.parametrize("batch, objective", [
    (True, lambda x: np.sum(x, axis=1) + 1j),
    (True, lambda x: np.array(["1"] * len(x))),
    (True, lambda x: np.array([object()] * len(x))),
    (False, lambda x: 1 + 0j),
    (False, lambda x: "1"),
    (False, lambda x: b"1"),
    (False, lambda x: None),
])
def test_objective_results_that_are_not_real_numbers_are_errors(batch, objective):
    pso = pf.AdaptivePso([0, 0], [1, 1], particles=4, iterations=2)
    with pytest.raises(ValueError, match=r"the objective must return .*\(real numbers\), got"):
        pso.minimize(objective, batch=batch)


def test_real_number_results_of_any_real_dtype_are_accepted():
    pso = pf.AdaptivePso([0, 0], [1, 1], particles=4, iterations=2)
    assert pso.minimize(lambda x: np.float32(x.sum()), batch=False).f >= 0
    assert pso.minimize(lambda x: int(10 * x.sum()), batch=False).f >= 0
    assert pso.minimize(lambda x: (10 * x).astype(np.int64).sum(axis=1)).f >= 0


def test_one_swarm_used_from_two_threads_is_an_error():
    pso = pf.AdaptivePso([0, 0], [1, 1], particles=4, iterations=400)
    inside, release = threading.Event(), threading.Event()

    def slow(x):
        inside.set()
        release.wait(10)
        return np.sum(x ** 2, axis=1)

    worker = threading.Thread(target=lambda: pso.minimize(slow, callback=lambda p: p.iteration < 2))
    worker.start()
    try:
        assert inside.wait(10)
        for call in (lambda: pso.minimize(pf.benchmarks.sphere), lambda: pso.set_initial_guess([0.5, 0.5]),
                     pso.clear_initial_guess):
            with pytest.raises(RuntimeError, match="already in use .*not thread-safe"):
                call()
    finally:
        release.set()
        worker.join()
    with pytest.raises(RuntimeError, match="already in use"):
        pso.minimize(lambda x: pso.minimize(pf.benchmarks.sphere))  # re-entered from its own objective
    assert pso.minimize(pf.benchmarks.sphere).iterations == 400  # free again
    # Separate swarms in separate threads are fine and give the serial results.
    results = [None, None]
    swarms = [pf.AdaptivePso([0, 0], [1, 1], iterations=50, seed=s) for s in (1, 2)]
    threads = [threading.Thread(target=lambda i=i: results.__setitem__(i, swarms[i].minimize(rastrigin_numpy)))
               for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i, seed in enumerate((1, 2)):
        alone = pf.AdaptivePso([0, 0], [1, 1], iterations=50, seed=seed).minimize(rastrigin_numpy)
        assert np.array_equal(alone.x, results[i].x) and alone.f == results[i].f
