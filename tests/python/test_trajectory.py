"""Trajectory family from Python: sampling, derivatives, B-spline guess, S-curve limits, ZVD shaping,
limit checking and input validation."""
import math
import re

import numpy as np
import pytest
import yaml

import psofnn as pf

Q0 = np.array([0.0, 0.3, -0.6])
QF = np.array([1.0, 0.9, -1.2])
QD_MAX = np.array([1.5, 1.0, 2.0])
QDD_MAX = np.array([6.0, 4.0, 10.0])
JERK_MAX = np.array([60.0, 30.0, 200.0])


def family():
    quintic = pf.QuinticTrajectory(Q0, QF, 1.5)
    rng = np.random.default_rng(7)
    interior = pf.BSplineTrajectory.quintic_interior(Q0, QF, 5) + rng.uniform(-0.2, 0.2, (5, 3))
    return {
        "quintic": quintic,
        "bspline": pf.BSplineTrajectory(Q0, QF, 1.5, interior),
        "scurve": pf.SCurveTrajectory(Q0, QF, QD_MAX, QDD_MAX, JERK_MAX),
        "scurve_stretched": pf.SCurveTrajectory(Q0, QF, QD_MAX, QDD_MAX, JERK_MAX, duration=2.5),
        "shaped": pf.ShapedTrajectory(quintic, 6.0, 0.03),
    }


def test_sample_gives_dof_arrays_and_sample_many_matches_it():
    for traj in family().values():
        one = traj.sample(0.4)
        assert sorted(one) == ["jerk", "q", "qd", "qdd", "snap"]
        assert all(v.shape == (3,) and v.dtype == np.float64 for v in one.values())
        times = np.linspace(-0.5, traj.duration + 0.5, 41)
        many = traj.sample_many(times)
        for key, values in many.items():
            assert values.shape == (41, 3)
            for k, t in enumerate(times):
                np.testing.assert_array_equal(values[k], traj.sample(t)[key])


def test_holds_start_before_zero_and_goal_after_duration():
    for traj in family().values():
        many = traj.sample_many(np.array([-1.0, 0.0, traj.duration, traj.duration + 1.0]))
        np.testing.assert_array_equal(many["q"], [Q0, Q0, QF, QF])
        for key in ("qd", "qdd", "jerk", "snap"):
            assert not many[key].any()


def test_derivatives_match_central_differences():
    # Step h = 1e-5 T; tolerance 1e-6 of each derivative's peak, up to the snap; points where a
    # derivative has a kink or a step (S-curve phase switches, shaped quintic jerk) are skipped.
    names = ["q", "qd", "qdd", "jerk", "snap"]
    rng = np.random.default_rng(3)
    for name, traj in family().items():
        h = 1e-5 * traj.duration
        t = rng.uniform(2 * h, traj.duration - 2 * h, 400)
        before, at, after = (traj.sample_many(t + d) for d in (-h, 0.0, h))
        grid = traj.sample_many(np.linspace(0.0, traj.duration, 20001))
        for lower, upper in zip(names, names[1:]):
            scale = np.maximum(np.abs(grid[upper]).max(axis=0), 1e-9)
            lower_scale = np.maximum(np.abs(grid[lower]).max(axis=0), 1e-9)
            # A step of the lower derivative (the S-curve's jerk, whose snap is 0) is not smooth either.
            smooth = ((np.abs(after[upper] - 2 * at[upper] + before[upper]) <= 1e-6 * scale)
                      & (np.abs(after[lower] - 2 * at[lower] + before[lower]) <= 1e-6 * lower_scale))
            assert smooth.mean() > 0.97, (name, upper)
            difference = (after[lower] - before[lower]) / (2 * h)
            error = np.abs(difference - at[upper])[smooth]
            assert (error <= np.broadcast_to(1e-6 * scale, smooth.shape)[smooth]).all(), (name, upper)


def test_bspline_with_the_quintic_interior_is_the_quintic():
    times = np.linspace(0.0, 1.5, 301)
    reference = pf.QuinticTrajectory(Q0, QF, 1.5).sample_many(times)
    for count in (0, 1, 4, 12):
        interior = pf.BSplineTrajectory.quintic_interior(Q0, QF, count)
        assert interior.shape == (count, 3)
        spline = pf.BSplineTrajectory(Q0, QF, 1.5, interior if count else None)
        assert spline.interior_count == count
        got = spline.sample_many(times)
        for key, tol in (("q", 1e-12), ("qd", 1e-11), ("qdd", 1e-10), ("jerk", 1e-9)):
            np.testing.assert_allclose(got[key], reference[key], rtol=0, atol=tol)


def test_set_interior_reshapes_the_curve_and_keeps_the_ends():
    spline = pf.BSplineTrajectory(Q0, QF, 1.0, pf.BSplineTrajectory.quintic_interior(Q0, QF, 6))
    before = spline.clone()
    moved = spline.interior + 0.1
    spline.set_interior(moved)
    np.testing.assert_array_equal(spline.interior, moved)
    # With 6 interior points only they carry weight at the midpoint, and the weights sum to one.
    np.testing.assert_allclose(spline.sample(0.5)["q"] - before.sample(0.5)["q"], 0.1, atol=1e-12)
    np.testing.assert_array_equal(spline.sample(1.0)["q"], QF)


def limits_dict(**overrides):
    limits = {"qd_max": QD_MAX.copy(), "qdd_max": QDD_MAX.copy(), "jerk_max": JERK_MAX.copy()}
    limits.update(overrides)
    return limits


def test_scurve_respects_its_limits_and_tightening_one_is_reported():
    traj = pf.SCurveTrajectory(Q0, QF, QD_MAX, QDD_MAX, JERK_MAX)
    assert traj.duration == traj.minimum_duration
    assert pf.check_limits(traj, limits_dict(), 1e-4) == []
    peak_acc = np.abs(traj.sample_many(np.linspace(0, traj.duration, 10001))["qdd"]).max(axis=0)
    tight = QDD_MAX.copy()
    tight[2] = 0.9 * peak_acc[2]
    found = pf.check_limits(traj, limits_dict(qdd_max=tight), 1e-4)
    assert len(found) == 1
    v = found[0]
    assert (v.joint, v.quantity) == (2, "qdd")
    assert abs(v.value) > tight[2] and abs(v.limit) == tight[2]
    assert abs(traj.sample(v.time - 1e-4)["qdd"][2]) <= tight[2] * (1 + 1e-9)
    assert "quantity='qdd'" in repr(v)


def test_scurve_stretches_to_a_longer_duration_and_names_the_minimum_when_too_short():
    minimum = pf.SCurveTrajectory(Q0, QF, QD_MAX, QDD_MAX, JERK_MAX).minimum_duration
    traj = pf.SCurveTrajectory(Q0, QF, QD_MAX, QDD_MAX, JERK_MAX, duration=1.5 * minimum)
    assert traj.duration == 1.5 * minimum
    assert pf.check_limits(traj, limits_dict(), 1e-4) == []
    assert (traj.sample(0.98 * traj.duration)["qd"] != 0).all()  # synchronized: all still moving
    np.testing.assert_allclose(traj.sample(traj.duration * (1 - 1e-12))["q"], QF, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="at least the minimum") as error:
        pf.SCurveTrajectory(Q0, QF, QD_MAX, QDD_MAX, JERK_MAX, duration=0.9 * minimum)
    quoted = float(re.search(r"minimum ([0-9.]+) s", str(error.value)).group(1))
    assert quoted == pytest.approx(minimum, rel=1e-11)


def test_check_limits_takes_a_robot():
    robot = pf.robots.paper3()
    slow = pf.QuinticTrajectory(Q0, QF, 3.0)
    assert pf.check_limits(slow, robot, 1e-3) == []
    # 1 rad in 0.2 s peaks at 9.4 rad/s, beyond paper3's joint speed limits.
    fast = pf.QuinticTrajectory(Q0, QF, 0.2)
    found = pf.check_limits(fast, robot, 1e-3)
    assert any(v.joint == 0 and v.quantity == "qd" for v in found)
    # Its limits dict (with tau_max, which a trajectory cannot check) gives the same report.
    assert [repr(v) for v in pf.check_limits(fast, robot.limits, 1e-3)] == [repr(v) for v in found]


def test_zvd_amplitudes_sum_to_one_and_are_half_a_damped_period_apart():
    base = pf.QuinticTrajectory([0.0], [1.0], 1.0)
    for zeta in (0.0, 0.05, 0.3):
        shaped = pf.ShapedTrajectory(base, 5.0, zeta)
        k = math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))
        np.testing.assert_allclose(shaped.amplitudes, np.array([1, 2 * k, k * k]) / (1 + k) ** 2, rtol=1e-14)
        assert sum(shaped.amplitudes) == pytest.approx(1.0, abs=1e-15)
        period = 1 / (5.0 * math.sqrt(1 - zeta**2))
        np.testing.assert_allclose(shaped.impulse_times, [0, period / 2, period], rtol=1e-14)
        assert shaped.duration == pytest.approx(1.0 + period, rel=1e-14)


def test_ei_tolerates_a_wider_frequency_error_than_zvd():
    f, zeta = 4.0, 0.01
    step = pf.QuinticTrajectory([0.0], [1.0], 0.002)
    ei, zvd = pf.ShapedTrajectory(step, f, zeta, shaper="ei"), pf.ShapedTrajectory(step, f, zeta)
    assert ei.shaper == "ei" and zvd.shaper == "zvd" and "shaper=ei" in repr(ei)

    def fraction(shaped, ratio):
        return (residual_vibration(shaped, ratio * f, zeta, ei.duration) /
                residual_vibration(step, ratio * f, zeta, ei.duration))
    # 5 % of the ringing as it was at the last impulse (the unshaped step's has decayed by then)
    assert fraction(ei, 1.0) == pytest.approx(0.05 / math.exp(-zeta * 2 * math.pi * f * ei.impulse_times[2]), abs=5e-4)
    assert fraction(ei, 0.8) < 0.055 < 0.08 < fraction(zvd, 0.8)
    with pytest.raises(ValueError, match="shaper: must be one of zvd, ei, got 'zv'"):
        pf.ShapedTrajectory(step, f, zeta, shaper="zv")


def residual_vibration(traj, frequency_hz, zeta, settle, dt=2e-4):
    """Peak |x - 1| after `settle` of x'' = w^2 (u - x) - 2 zeta w x', RK4, u = joint 0 of traj."""
    w = 2 * math.pi * frequency_hz
    steps = int(round((settle + 2.0) / dt))
    u = traj.sample_many(np.arange(2 * steps + 1) * dt / 2)["q"][:, 0]

    def accel(ui, x, v):
        return w * w * (ui - x) - 2 * zeta * w * v

    x = v = residual = 0.0
    for k in range(steps):
        u0, u1, u2 = u[2 * k], u[2 * k + 1], u[2 * k + 2]
        k1x, k1v = v, accel(u0, x, v)
        k2x, k2v = v + dt / 2 * k1v, accel(u1, x + dt / 2 * k1x, v + dt / 2 * k1v)
        k3x, k3v = v + dt / 2 * k2v, accel(u1, x + dt / 2 * k2x, v + dt / 2 * k2v)
        k4x, k4v = v + dt * k3v, accel(u2, x + dt * k3x, v + dt * k3v)
        x += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        if (k + 1) * dt >= settle:
            residual = max(residual, abs(x - 1.0))
    return residual


def test_zvd_shaped_step_leaves_far_less_residual_vibration():
    f, zeta = 4.0, 0.02
    step = pf.QuinticTrajectory([0.0], [1.0], 0.002)  # 2 ms against a 250 ms period
    shaped = pf.ShapedTrajectory(step, f, zeta)
    unshaped = residual_vibration(step, f, zeta, shaped.duration)
    assert unshaped > 0.5
    assert residual_vibration(shaped, f, zeta, shaped.duration) < 1e-3 * unshaped


def test_shapers_nest_at_most_four_deep_so_a_cycle_costs_at_most_81_base_samples():
    """Each shaper samples its base three times: without a bound a loop config could make one cycle cost 3^depth."""
    traj = pf.QuinticTrajectory([0.0], [1.0], 1.0)
    for depth in range(1, 5):
        traj = pf.ShapedTrajectory(traj, 5.0 + depth, 0.02)
    assert traj.depth == 4
    with pytest.raises(ValueError, match=r"ShapedTrajectory: shapers: must nest at most 4 deep .*got 5"):
        pf.ShapedTrajectory(traj, 10.0, 0.02)
    nested = {"type": "quintic", "q0": [0, 0, 0], "qf": [0.1, 0.1, 0.1], "duration": 1}
    for _ in range(5):
        nested = {"type": "shaped", "frequency_hz": 5, "base": nested}
    config = {"robot": "paper3", "controller": {"type": "pid", "kp": 40, "kd": 1}, "reference": nested}
    with pytest.raises(ValueError, match=r"reference: ShapedTrajectory: shapers: must nest at most 4 deep"):
        pf.ControlLoop.from_yaml(yaml.safe_dump(config, default_flow_style=False))


def test_clone_is_an_independent_copy_of_the_same_class():
    spline = family()["bspline"]
    copy = spline.clone()
    assert type(copy) is pf.BSplineTrajectory
    spline.set_interior(spline.interior + 0.3)
    assert not np.array_equal(copy.sample(0.7)["q"], spline.sample(0.7)["q"])


def test_repr_names_class_dof_duration_and_ends():
    text = repr(pf.QuinticTrajectory(Q0, QF, 1.5))
    assert text == "QuinticTrajectory(dof=3, duration=1.5 s, q0=[0, 0.3, -0.6], qf=[1, 0.9, -1.2])"
    assert "minimum_duration=" in repr(pf.SCurveTrajectory(Q0, QF, QD_MAX, QDD_MAX, JERK_MAX))
    assert "interior_count=2" in repr(pf.BSplineTrajectory(Q0, QF, 1.0, np.zeros((2, 3))))
    assert "amplitudes=" in repr(family()["shaped"])


BAD_INPUTS = [
    (lambda: pf.QuinticTrajectory([0.0, math.nan], [1.0, 1.0], 1.0), r"q0\[1\]: must be finite"),
    (lambda: pf.QuinticTrajectory([0.0, 0.0], [1.0], 1.0), r"qf \(same size as q0\)"),
    (lambda: pf.QuinticTrajectory(np.zeros(13), np.zeros(13), 1.0), "between 1 and 12"),
    (lambda: pf.QuinticTrajectory(np.zeros((2, 2)), np.zeros(2), 1.0), "q0: expected a 1-D array"),
    (lambda: pf.QuinticTrajectory(Q0, QF, 0.0), "duration must be positive"),
    (lambda: pf.QuinticTrajectory(Q0, QF, math.nan), "duration must be positive"),
    (lambda: pf.BSplineTrajectory(Q0, QF, 1.0, np.zeros((2, 2))), r"interior columns \(one per joint\)"),
    (lambda: pf.BSplineTrajectory(Q0, QF, 1.0, np.zeros(3)), "interior: expected a k x 3 array"),
    (lambda: pf.BSplineTrajectory(Q0, QF, 1.0, np.full((1, 3), math.inf)), r"interior\[0, 0\]"),
    (lambda: pf.BSplineTrajectory(Q0, QF, 1.0, np.zeros((2, 3))).set_interior(np.zeros((3, 3))),
     "set_interior: rows"),
    (lambda: pf.BSplineTrajectory.quintic_interior(Q0, QF, -2), "count must be >= 0"),
    (lambda: pf.SCurveTrajectory(Q0, QF, [1.0, 0.0, 1.0], QDD_MAX, JERK_MAX), r"qd_max\[1\]: must be positive"),
    (lambda: pf.SCurveTrajectory(Q0, QF, QD_MAX, QDD_MAX, [1.0, 1.0]), "jerk_max: expected 3 values"),
    (lambda: pf.SCurveTrajectory(Q0, Q0, QD_MAX, QDD_MAX, JERK_MAX), "qf equals q0 on every joint"),
    (lambda: pf.SCurveTrajectory(Q0, QF, QD_MAX, QDD_MAX, JERK_MAX, duration=-1.0), "duration must be positive"),
    (lambda: pf.ShapedTrajectory(pf.QuinticTrajectory(Q0, QF, 1.0), 0.0, 0.1), "frequency_hz: must be positive"),
    (lambda: pf.ShapedTrajectory(pf.QuinticTrajectory(Q0, QF, 1.0), 3.0, 1.0), r"damping_ratio: must lie in \[0, 1\)"),
    (lambda: pf.QuinticTrajectory(Q0, QF, 1.0).sample(math.nan), "time must not be NaN"),
    (lambda: pf.QuinticTrajectory(Q0, QF, 1.0).sample_many([0.1, math.nan]), r"times\[1\]: must not be NaN"),
    (lambda: pf.check_limits(pf.QuinticTrajectory(Q0, QF, 1.0), {}, 0.0), "check_limits: dt"),
    (lambda: pf.check_limits(pf.QuinticTrajectory(Q0, QF, 1.0), {"qd_mx": QD_MAX}, 1e-3), "unknown limits key 'qd_mx'"),
    (lambda: pf.check_limits(pf.QuinticTrajectory(Q0, QF, 1.0), {"qd_max": [1.0, 2.0]}, 1e-3),
     r"limits\['qd_max'\]: expected 3 values"),
    (lambda: pf.check_limits(pf.QuinticTrajectory(Q0, QF, 1.0), {"q_min": [0.0, 0.0, 2.0], "q_max": [1.0, 1.0, 1.0]}, 1e-3),
     r"limits\[2\]\.q_min: must not exceed q_max"),
]


@pytest.mark.parametrize("call, message", BAD_INPUTS)
def test_bad_input_raises_a_clear_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()
