import re
from importlib import resources
import signal
import subprocess
import warnings

import numpy as np
import pytest

import psofnn as pf
from psofnn.planner import options_from_dict

MOVE = pf.PAPER3_MOVE
NAN = float("nan")


def small(robot, method="pid", **keywords):
    keywords.setdefault("particles", 4)
    keywords.setdefault("iterations", 3)
    return pf.Planner(robot, method=method, **keywords)


def plan(robot, method="pid", **keywords):
    return small(robot, method, **keywords).plan(MOVE["q_start"], MOVE["q_goal"], MOVE["duration"], MOVE["hold"])


def test_plan_gives_history_metrics_cost_and_a_numpy_log(robot):
    p = plan(robot, "pso_nn")
    assert p.method == "pso_nn" and p.evaluations == 12 and p.iterations == 3
    assert p.history.shape == (3,) and np.all(np.diff(p.history) <= 0)
    assert p.cost.total == pytest.approx(sum(v for k, v in p.cost.to_dict().items() if k != "total"))
    assert p.decision.size == len(p.decision_names) and "interior[0][0]" in p.decision_names
    log = p.simulate()
    assert log.q.shape == (p.steps, 3) and log.links.shape == (p.steps, 3, 3)
    again = pf.evaluate(log, p.robot, p.hold_start)
    np.testing.assert_array_equal(again.rms_error, p.metrics.rms_error)
    assert isinstance(p.controller, pf.FnnController) and isinstance(p.trajectory, pf.BSplineTrajectory)
    assert "method='pso_nn'" in repr(p)


def test_same_seed_same_plan_with_one_or_two_threads(robot):
    one, two = (plan(robot, "pso_nn", threads=t, pso_seed=5) for t in (1, 2))
    np.testing.assert_array_equal(one.history, two.history)
    np.testing.assert_array_equal(one.decision, two.decision)
    assert one.to_yaml() == two.to_yaml()


def test_search_box_widens_the_integral_gains_and_scales_computed_torque_by_the_bandwidth(robot):
    gains = small(robot).default_gains(MOVE["q_start"])
    for method, integral_range in (("pid", 64.0), ("pid_link", 10.0)):
        p = plan(robot, method, particles=2, iterations=1, integral_range=integral_range, gain_range=8.0)
        upper = dict(zip(p.decision_names, p.decision_upper))
        for j in range(robot.dof):
            assert upper[f"ki[{j}]"] == pytest.approx(integral_range * gains["ki"][j])
            assert upper[f"kp[{j}]"] == pytest.approx(8.0 * gains["kp"][j])
    w = 2 * np.pi * 6.0
    ct_plan = plan(robot, "computed_torque", particles=2, iterations=1)
    ct = dict(zip(ct_plan.decision_names, ct_plan.decision_upper))
    assert ct["kp[0]"] == pytest.approx(16 * w * w) and ct["kd[0]"] == pytest.approx(16 * 2 * 0.6 * w)
    with pytest.raises(ValueError, match="integral_range"):
        pf.Planner(robot, integral_range=0.0)


def options_from_network_rules(rules):
    options = pf.PlannerOptions()
    options.network.rules = rules
    return options


def test_options_keywords_nested_settings_and_repr(robot):
    options = pf.PlannerOptions(method="zvd", particles=5, iterations=7, inertia="paper",
                                pid=pf.PidOptions(kp=[30.0, 30.0, 8.0]))
    options.loop.plant.payload = 0.2
    options.network.rules = 9
    assert repr(options.pid).startswith("PidOptions(kp=array([30., 30.,  8.]), ki=None")
    options.weights.jitter_peak = 2.0
    assert "method='zvd'" in repr(options) and "particles=5" in repr(options) and "payload=0.2" in repr(options)
    assert "jitter_peak=2" in repr(options.weights)
    np.testing.assert_array_equal(options.pid.kp, [30.0, 30.0, 8.0])
    # A dict sets the nested options' fields, keeping the defaults it does not name.
    nested = options_from_dict({"pid": {"ki": [1.0, 1.0, 0.5]}, "fnn": {"learning_rate": 0.02},
                                   "network": {"rules": 7}})
    assert nested.pid.kp is None and list(nested.pid.ki) == [1.0, 1.0, 0.5] and nested.fnn.learning_rate == 0.02
    assert nested.network.rules == 7 and nested.network.error_range == 0.05 and nested.fnn.projection
    with pytest.raises(ValueError, match=r"network: rules: must be in \[1, 10000\], got 0|network.rules: must be in"):
        pf.Planner(robot, options_from_network_rules(0))
    assert pf.Planner(robot, options).options.loop.plant.payload == 0.2
    assert (options.controller, options.reference, options.tuned) == ("pid", "zvd", True) and options.pid.ki is None
    with pytest.raises(ValueError, match="unknown option 'particle'"):
        pf.PlannerOptions(particle=3)
    with pytest.raises(ValueError, match="method"):
        pf.PlannerOptions(method="lqr")
    with pytest.raises(ValueError, match="fnn_search"):
        pf.PlannerOptions(fnn_search="weights")
    with pytest.raises(ValueError, match="particles"):
        pf.Planner(robot, particles=1)
    with pytest.raises(ValueError, match="weights.tracking"):
        pf.Planner(robot, pf.PlannerOptions(weights=pf.CostWeights(tracking=-1.0)))
    with pytest.raises(ValueError, match="reference: 'scurve' is only tracked by controller pid"):
        pf.Planner(robot, method="scurve", controller="fnn")


def test_method_is_a_preset_or_its_parts():
    assert pf.METHODS == ("pso_nn", "pid", "pid_link", "computed_torque", "fnn", "scurve", "zvd", "ei")
    for name in pf.METHODS:
        assert pf.PlannerOptions(method=name).method == name
    shaped = pf.PlannerOptions(controller="computed_torque", reference="bspline")
    assert shaped.method == "computed_torque+bspline" and shaped.tuned
    assert pf.PlannerOptions(method=shaped.method).reference == "bspline"
    # Keywords apply in order: the parts after a preset change it.
    assert pf.PlannerOptions(method="pso_nn", reference="quintic").method == "fnn+quintic"
    for keywords, match in (({"controller": "lqr"}, "controller: must be one of fnn, pid"),
                            ({"reference": "spline"}, "reference: must be one of quintic, bspline"),
                            ({"method": "pid+spline"}, "reference: must be one of")):
        with pytest.raises(ValueError, match=match):
            pf.PlannerOptions(**keywords)
    with pytest.raises(ValueError, match="tuned: false is only available for controller fnn on reference quintic"):
        pf.PlannerOptions(method="pid", tuned=False).validate(3)


@pytest.mark.parametrize("q_start, q_goal, duration, hold, match", [
    (MOVE["q_start"], (1.0, 3.5, -1.2), 1.5, 1.5, r"q_goal\[1\]: must lie within the joint limits"),
    (MOVE["q_start"], MOVE["q_goal"], 0.0, 1.5, "duration"),
    (MOVE["q_start"], MOVE["q_goal"], -1.0, 1.5, "duration"),
    (MOVE["q_start"], MOVE["q_goal"], NAN, 1.5, "duration"),
    (MOVE["q_start"], MOVE["q_goal"], 1.5, -0.5, "hold"),
    (MOVE["q_start"], MOVE["q_goal"], 1.5, NAN, "hold"),
    ((NAN, 0.3, -0.6), MOVE["q_goal"], 1.5, 1.5, "q_start"),
    (MOVE["q_start"], (1.0, 0.9), 1.5, 1.5, "q_goal"),
    ((0.0, 0.3), MOVE["q_goal"], 1.5, 1.5, "q_start"),
    (MOVE["q_start"], np.eye(3), 1.5, 1.5, "4 x 4"),
    (MOVE["q_start"], MOVE["q_goal"], 0.05, 1.5, "exceeds its limit"),
])
def test_bad_moves_raise_value_errors_naming_the_value(robot, q_start, q_goal, duration, hold, match):
    with pytest.raises(ValueError, match=match):
        small(robot, "fnn").plan(q_start, q_goal, duration, hold)


def test_tool_pose_goal_through_ik_and_unreachable_pose(robot):
    pose = robot.fk(np.asarray(MOVE["q_goal"]))
    p = small(robot, "fnn").plan(MOVE["q_start"], pose, 1.5, 0.5)
    np.testing.assert_allclose(robot.fk(p.q_goal)[:3, 3], pose[:3, 3], atol=1e-6)
    far = pose.copy()
    far[0, 3] = 2.0
    with pytest.raises(RuntimeError, match="unreachable"):
        small(robot, "fnn").plan(MOVE["q_start"], far, 1.5, 0.5)


def test_saved_plan_loads_back_and_replays_identically(robot, tmp_path):
    p = plan(robot, "zvd")
    path = tmp_path / "plan.yaml"
    p.save(str(path))
    back = pf.Plan.load(str(path))
    assert back.method == "zvd" and back.steps == p.steps
    for q in (p, back):  # the move as given, from the trajectory and the loop's steps
        np.testing.assert_array_equal(q.q_start, MOVE["q_start"])
        np.testing.assert_array_equal(q.q_goal, MOVE["q_goal"])
        assert (q.duration, q.hold) == (MOVE["duration"], MOVE["hold"])
    a, b = p.simulate(), back.simulate()
    for name in ("q_ref", "q", "theta", "tau", "tool"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    with pytest.raises(ValueError, match="cannot write"):
        p.save(str(tmp_path / "missing" / "plan.yaml"))


def test_the_ei_method_shapes_for_the_middle_of_the_payloads_it_is_tuned_over(robot, tmp_path):
    p = plan(robot, "ei")
    assert isinstance(p.trajectory, pf.ShapedTrajectory) and p.trajectory.shaper == "ei"
    # the plant's 0.1 kg lies inside the family's 0.05-0.2 kg: the design covers the family's range
    assert pf.PlannerOptions().loop.plant.payload == 0.1 and pf.ScenarioFamily().payload == (0.05, 0.2)
    modes = [pf.Planner(robot.with_payload(m)).first_mode(MOVE["q_goal"])["frequency_hz"] for m in (0.05, 0.2)]
    # the damped period of the mean mode (damping ratio about 0.01)
    assert p.trajectory.impulse_times[2] == pytest.approx(2.0 / sum(modes), rel=1e-4)
    path = tmp_path / "plan.yaml"
    p.save(str(path))
    assert "shaper: ei" in path.read_text()
    back = pf.Plan.load(str(path))
    assert back.method == "ei"
    np.testing.assert_array_equal(back.simulate().q, p.simulate().q)
    # Another move keeps the design's ratio to the nominal mode at its goal.
    other = pf.Move(q_start=MOVE["q_start"], q_goal=[0.5, 1.2, -0.8], duration=MOVE["duration"])
    moved = p.reference_for(other)
    nominal = pf.Planner(robot).first_mode
    ratio = nominal(other.q_goal)["frequency_hz"] / nominal(MOVE["q_goal"])["frequency_hz"]
    assert moved.shaper == "ei" and moved.impulse_times[2] == pytest.approx(p.trajectory.impulse_times[2] / ratio,
                                                                            rel=1e-3)


def test_a_plan_warns_when_its_cost_is_above_the_untuned_pids_or_its_loop_faults(robot, tmp_path):
    with pytest.warns(pf.PlanWarning, match=r"the plan's cost .* is above the untuned PID's .* on the same scenarios"):
        untuned = small(robot, "fnn").plan(**MOVE)
    assert any("above the untuned PID's" in w for w in untuned.warnings)
    # The PID starts from the untuned PID: its cost cannot end above it.
    assert plan(robot, "pid").warnings == []
    # The goal 1e-5 rad below joint 1's upper limit: the PID's overshoot (5.6e-5 rad) faults.
    near = robot.with_limits(q_max=[MOVE["q_goal"][0] + 1e-5, 3.0, 3.0])
    with pytest.warns(pf.PlanWarning, match=re.escape("the plan's loop faults (enters its safe state) in 1 of 1")):
        faulting = small(near, "pid").plan(**MOVE)
    path = tmp_path / "plan.yaml"
    faulting.save(path)
    assert pf.Plan.load(path).warnings == []
    # A batch records them instead.
    with warnings.catch_warnings():
        warnings.simplefilter("error", pf.PlanWarning)
        assert pf.planner.quiet_plan(small(near, "pid"), **MOVE).warnings == faulting.warnings


PARTS = ("controller: {type: pid, kp: 40, kd: 1}\n"
         "reference: {type: quintic, q0: [0, 0, 0], qf: [1, 1, 1], duration: 1}\nsteps: 5\n")


def test_plan_load_finds_presets_as_psofnn_rt_does(tmp_path, monkeypatch, psofnn_rt):
    """A bare robot name is a preset: the package's, or one in preset_dirs or $PSOFNN_DATA_DIR first."""
    monkeypatch.delenv("PSOFNN_DATA_DIR", raising=False)
    path = tmp_path / "plan.yaml"
    path.write_text("robot: paper3\n" + PARTS)
    assert pf.Plan.load(str(path)).robot.dof == 3
    own = tmp_path / "presets"
    own.mkdir()
    (own / "mine.yaml").write_text((resources.files("psofnn") / "data" / "paper3.yaml").read_text())
    path.write_text("robot: mine\n" + PARTS)
    with pytest.raises(ValueError, match="robot: no robot file or preset named 'mine'"):
        pf.Plan.load(str(path))
    assert pf.Plan.load(str(path), preset_dirs=[str(own)]).robot.dof == 3
    monkeypatch.setenv("PSOFNN_DATA_DIR", str(own))
    assert pf.Plan.load(str(path)).robot.dof == 3
    assert pf.ControlLoop.from_yaml(str(path)).run(5).size == 5
    done = subprocess.run([str(psofnn_rt), str(path)], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr


@pytest.mark.parametrize("extra, key", [
    ("plan: {controller: pid, reference: quintic, tuned: maybe}\n", "plan.tuned"),
    ("plan: {controller: lqr, reference: quintic, tuned: true}\n", "plan.controller"),
    ("hold_start: .nan\n", "hold_start: must be finite, got nan"),
])
def test_every_reader_refuses_what_plan_load_refuses(tmp_path, robot, psofnn_rt, extra, key):
    path = tmp_path / "plan.yaml"
    path.write_text("robot: paper3\n" + PARTS + extra)
    with pytest.raises(ValueError, match=re.escape(key)):
        pf.Plan.load(str(path))
    with pytest.raises(ValueError, match=re.escape(key)):
        pf.ControlLoop.from_yaml(str(path))
    with pytest.raises(ValueError, match=re.escape(key)):
        pf.ControlLoop.from_yaml(path.read_text())
    done = subprocess.run([str(psofnn_rt), str(path)], capture_output=True, text=True, check=False)
    assert done.returncode == 2 and key in done.stderr, done.stderr


def test_nan_hold_start_is_refused_not_unset():
    assert pf.LoopOptions().hold_start is None
    assert pf.LoopOptions(hold_start=1.5).hold_start == 1.5
    with pytest.raises(ValueError, match="hold_start: must be finite"):
        pf.LoopOptions(hold_start=float("nan")).validate(3)


@pytest.mark.parametrize("integral,per_joint", [(False, False), (True, False), (False, True)])
def test_saved_plan_runs_in_psofnn_rt_with_the_same_log(robot, tmp_path, psofnn_rt, assert_same_log, integral,
                                                        per_joint):
    p = plan(robot, "pso_nn", fnn_integral=integral, network=pf.FnnNetworkOptions(rules=5, per_joint=per_joint))
    assert ("ki[0]" in p.controller.parameter_names) == integral
    assert ("network[2].weight[4][0]" in p.controller.parameter_names) == per_joint
    path, csv = tmp_path / "plan.yaml", tmp_path / "log.csv"
    p.save(str(path))
    done = subprocess.run([str(psofnn_rt), str(path), "--csv", str(csv)], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    assert_same_log(pf.LoopLog.from_csv(str(csv)), p.simulate())


def test_simulate_under_other_disturbances(robot):
    p = plan(robot, "fnn")
    nominal = p.simulate()
    torques = p.disturbances["torques"] + [{"type": "step", "amplitude": 0.3, "joint": 1, "start": 2.0}]
    pushed = p.simulate({"seed": p.disturbances["seed"], "torques": torques})
    k = int(round(2.0 / p.period))
    np.testing.assert_array_equal(nominal.q[:k], pushed.q[:k])
    assert np.abs(nominal.q[-100:] - pushed.q[-100:]).max() > 1e-5
    with pytest.raises(ValueError, match=r"disturbances.torques\[0\].type"):
        p.simulate({"torques": [{"type": "bump", "amplitude": 1.0}]})


def test_stall_termination_is_reported_in_the_plan(robot):
    full = plan(robot, iterations=4)
    assert full.pso_stop == "iterations" and full.iterations == 4
    # A relative tolerance of 1 counts every improvement as a stall: the PSO ends after 1 + 2 iterations.
    stalled = plan(robot, iterations=6, stall_iterations=2, stall_tolerance=1.0)
    assert stalled.pso_stop == "stall" and stalled.iterations == 3 and stalled.evaluations == 12
    assert "pso_stop='stall'" in repr(stalled)
    with pytest.raises(ValueError, match="stall_iterations"):
        plan(robot, stall_iterations=-1)


def test_progress_sees_every_iteration_and_can_stop(robot):
    seen = []
    p = small(robot, iterations=6).plan(MOVE["q_start"], MOVE["q_goal"], 1.5, 1.5,
                                        progress=lambda s: seen.append(s.iteration) or s.iteration < 3)
    assert seen == [1, 2, 3] and p.stopped_early and p.iterations == 3


@pytest.mark.parametrize("how", ["raise", "signal"])
def test_ctrl_c_stops_cleanly_with_the_best_plan_so_far(robot, how, sigint_raises):
    def progress(state):
        if state.iteration == 2:
            if how == "raise":
                raise KeyboardInterrupt
            signal.raise_signal(signal.SIGINT)
        return True

    p = small(robot, iterations=8).plan(MOVE["q_start"], MOVE["q_goal"], 1.5, 1.5, progress=progress)
    assert p.stopped_early and p.iterations in (2, 3) and p.cost.total <= p.history[0]


def test_progress_errors_are_raised_after_planning(robot):
    def progress(state):
        raise ZeroDivisionError("from the callback")

    with pytest.raises(ZeroDivisionError, match="from the callback"):
        small(robot).plan(MOVE["q_start"], MOVE["q_goal"], 1.5, 1.5, progress=progress)


def test_plan_move_with_a_progress_bar(robot, capsys):
    p = pf.plan_move(small(robot), **MOVE, progress=True)
    assert p.iterations == 3 and "pid" in capsys.readouterr().err


def test_first_mode_and_reference_variants(robot):
    mode = small(robot, "zvd").first_mode(MOVE["q_goal"])
    assert 6.0 < mode["frequency_hz"] < 22.0 and 0.0 < mode["damping_ratio"] < 0.05
    reference = small(robot, "zvd").reference(MOVE["q_start"], MOVE["q_goal"], 1.5)
    assert isinstance(reference, pf.ShapedTrajectory) and reference.duration == pytest.approx(1.5)
    with pytest.raises(ValueError, match="no flexible joint"):
        pf.Planner(robot, method="zvd", flexible=False).first_mode(MOVE["q_goal"])


def test_loop_options_disturbances_and_ripple_round_trip():
    options = pf.PlannerOptions(ripple=[(0.1, 5.0)])
    options.loop.plant.payload = 0.3
    options.loop.disturbances.torques = [{"type": "noise", "amplitude": 0.01, "joint": "all"}]
    assert options.loop.disturbances.torques[0]["type"] == "noise" and options.ripple == [(0.1, 5.0)]
    assert "payload=0.3" in repr(options.loop) and "payload=0.3" in repr(options)
    with pytest.raises(ValueError, match="amplitude"):
        options.loop.disturbances.torques = [{"type": "noise", "amplitude": -1.0}]
    options.loop.faults = [{"type": "sensor_nan", "joint": 1, "start": 1.0}]
    assert options.loop.faults == [{"type": "sensor_nan", "encoder": "link", "joint": 1, "start": 1.0, "stop": np.inf}]


def test_loop_defaults_are_the_paper3_scenario():
    loop = pf.PlannerOptions().loop
    assert (loop.period, loop.steps, loop.plant.payload, loop.plant.substeps) == (1e-3, 0, 0.1, 1)
    assert loop.hold_start is None and loop.faults == [] and loop.disturbances.torques == []
    s = loop.sensors
    assert (s.link_noise, s.motor_noise, s.quantization, s.velocity_cutoff_hz, s.seed) == (2e-5, 2e-5, 0.0, 200.0, 1)
    assert loop.disturbances.seed == 2 and pf.PlannerOptions().ripple == [(0.05, 3.0), (0.02, 7.0)]


def test_bad_loop_values_name_their_loop_key(robot):
    for change, key in ((lambda o: setattr(o.loop, "period", 0.0), "loop.period"),
                        (lambda o: setattr(o.loop.sensors, "motor_noise", -1.0), "loop.sensors.motor_noise"),
                        (lambda o: setattr(o.loop.plant, "viscous_friction", [0.1, 0.1]),
                         "loop.plant.viscous_friction"),
                        (lambda o: setattr(o.loop.safety, "stuck_time", 0.0), "loop.safety.stuck_time")):
        options = pf.PlannerOptions()
        change(options)
        with pytest.raises(ValueError, match=re.escape(key)):
            pf.Planner(robot, options)


def test_the_moves_loop_fields_are_refused_not_overwritten(robot):
    with pytest.raises(ValueError, match=re.escape("loop.steps: is the move's") + ".*got 500"):
        pf.Planner(robot, options_from_dict({"loop": {"steps": 500}}))
    with pytest.raises(ValueError, match=re.escape("loop.hold_start: is the move's duration") + ".*got 1"):
        pf.Planner(robot, options_from_dict({"loop": {"hold_start": 1.0}}))


def test_options_from_dict_sets_nested_options_in_place_and_names_unknown_keys():
    options = options_from_dict({"method": "pid", "loop": {"plant": {"payload": 0.05}, "sensors": {"seed": 4}},
                                 "family": {"count": 3}, "weights": {"jitter_peak": 2.0}})
    assert (options.method, options.loop.plant.payload, options.loop.sensors.seed) == ("pid", 0.05, 4)
    assert options.loop.sensors.link_noise == 2e-5  # the keys not named keep the planner's defaults
    assert options.family.count == 3 and options.weights.jitter_peak == 2.0
    with pytest.raises(ValueError, match=re.escape("options.loop.plant: unknown option 'mass'")):
        options_from_dict({"loop": {"plant": {"mass": 1.0}}})
    with pytest.raises(ValueError, match=re.escape("options: unknown option 'plant'")):  # plant belongs in loop
        options_from_dict({"plant": {"payload": 0.1}})


def test_ctrl_c_stops_a_long_simulation(robot, tmp_path, interrupt_after):
    p = plan(robot, "pid", iterations=1)
    path = tmp_path / "plan.yaml"
    p.save(str(path))
    text = path.read_text()
    path.write_text(text.replace(f"steps: {p.steps}", "steps: 1000000"))
    long = pf.Plan.load(str(path))
    assert long.steps == 1000000
    interrupt_after(0.2)
    with pytest.raises(KeyboardInterrupt):
        long.simulate()
