import csv
import time

import pytest
import yaml

import psofnn as pf
from psofnn import cli
from psofnn.planner import options_from_dict

MOVE = dict(pf.PAPER3_MOVE, hold=0.5)


@pytest.fixture(scope="module")
def robot():
    return pf.robots.paper3()


@pytest.fixture(scope="module")
def pid_plan(robot):
    planner = pf.Planner(robot, method="pid", particles=4, iterations=2)
    return planner.plan(MOVE["q_start"], MOVE["q_goal"], MOVE["duration"], MOVE["hold"])


def test_family_draws_the_same_tuning_set_for_every_method(robot):
    plans = []
    for method in ("pid", "pso_nn"):
        options = pf.PlannerOptions(method=method, particles=3, iterations=1)
        options.family = pf.ScenarioFamily(count=3, payload=(0.05, 0.15))
        plans.append(pf.Planner(robot, options).plan(**MOVE))
    names = [[s.name for s in p.scenarios] for p in plans]
    assert names[0] == names[1] == ["nominal", "tuning_1", "tuning_2"]
    assert [s.payload for s in plans[0].scenarios] == [s.payload for s in plans[1].scenarios]
    assert 0.05 <= plans[0].scenarios[1].payload <= 0.15
    assert len(plans[0].scenario_costs) == 3
    assert plans[0].cost.total == pytest.approx(sum(v for k, v in plans[0].cost.to_dict().items() if k != "total"))
    assert "count=3" in repr(options.family)


def test_a_saved_plan_keeps_its_tuning_scenarios(robot, tmp_path):
    options = pf.PlannerOptions(method="pid", particles=2, iterations=1)
    options.family = pf.ScenarioFamily(count=3)
    plan = pf.Planner(robot, options).plan(**MOVE)
    path = tmp_path / "plan.yaml"
    plan.save(str(path))
    listed = yaml.safe_load(path.read_text())["plan"]["tuning_scenarios"]
    assert [s["name"] for s in listed] == ["nominal", "tuning_1", "tuning_2"]
    back = pf.Plan.load(str(path))
    assert [repr(s) for s in back.scenarios] == [repr(s) for s in plan.scenarios]
    assert [s.payload for s in back.scenarios] == [s.payload for s in plan.scenarios]
    assert back.to_yaml() == plan.to_yaml()
    listed[1]["payload"] = -1.0
    broken = yaml.safe_load(path.read_text())
    broken["plan"]["tuning_scenarios"] = listed
    path.write_text(yaml.safe_dump(broken))
    with pytest.raises(ValueError, match=r"plan\.tuning_scenarios\[1\]\.payload"):
        pf.Plan.load(str(path))


def test_family_options_name_bad_values(robot):
    with pytest.raises(ValueError, match="family.payload.max"):
        pf.Planner(robot, family=pf.ScenarioFamily(count=2, payload=(0.2, 0.1)))
    with pytest.raises(ValueError, match="family.count"):
        pf.ScenarioFamily(count=0).validate(3)
    with pytest.raises(ValueError, match="unknown option 'mass'"):
        pf.ScenarioFamily(mass=1.0)
    with pytest.raises(ValueError, match="options.family: unknown option 'k'"):
        options_from_dict({"family": {"k": 3}})
    assert options_from_dict({"loop": {"plant": {"payload": 0.1}}, "family": {"count": 4}}).family.count == 4


def test_robustness_reports_each_case_and_the_mean_and_worst(pid_plan):
    heavy = pf.ScenarioPerturbation(name="heavy", payload=0.3, stiffness_scale=[0.8, 0.8, 0.8])
    report = pid_plan.robustness([pf.ScenarioPerturbation(name="same"), heavy])
    same, changed = report.cases
    assert same.name == "same" and not same.faulted and same.first_fault == "none"
    assert same.metrics.tool_rms_mm == pid_plan.metrics.tool_rms_mm
    assert changed.metrics.tool_rms_mm > same.metrics.tool_rms_mm
    assert report.worst.tool_rms_mm == changed.metrics.tool_rms_mm
    assert report.mean.tool_rms_mm == pytest.approx(0.5 * (same.metrics.tool_rms_mm + changed.metrics.tool_rms_mm))
    assert report.faults == 0
    # to_dict(): the same numbers as plain data (what crosses processes and feeds the tables).
    plain = report.to_dict()
    assert plain["cases"][1]["metrics"]["tool_rms_mm"] == changed.metrics.tool_rms_mm
    assert plain["mean"] == report.mean.to_dict() and plain["faults"] == 0
    assert len(pid_plan.robustness().cases) == len(pf.held_out_cases(3))
    with pytest.raises(ValueError, match="stiffness_scale"):
        pid_plan.robustness([pf.ScenarioPerturbation(name="bad", stiffness_scale=[1.0, -1.0, 1.0])])


def test_cli_robustness_reads_a_cases_file_and_fails_on_a_fault(pid_plan, tmp_path, capsys):
    path = tmp_path / "plan.yaml"
    pid_plan.save(str(path))
    cases = tmp_path / "cases.yaml"
    cases.write_text(yaml.safe_dump([{"name": "light", "payload": 0.0}, {"name": "long", "extra_hold": 2.0}]))
    table = tmp_path / "cases.csv"
    assert cli.main(["robustness", str(path), "--cases", str(cases), "--csv", str(table)]) == 0
    out = capsys.readouterr().out
    assert "| light | no |" in out and "| **mean** | 0 faulted |" in out
    with open(table) as f:
        assert [r["case"] for r in csv.DictReader(f)] == ["light", "long"]
    cases.write_text(yaml.safe_dump([{"name": "absurd", "payload": 20.0}]))
    assert cli.main(["robustness", str(path), "--cases", str(cases)]) == 1
    assert "| absurd | **" in capsys.readouterr().out
    cases.write_text("- {name: x, payload: [1, 2]}\n")
    assert cli.main(["robustness", str(path), "--cases", str(cases)]) == 2
    assert "cases.yaml[0].payload" in capsys.readouterr().err
    assert cli.main(["robustness", str(path), "--moves", "2"]) == 0
    out = capsys.readouterr().out
    assert "2 other moves" in out and "| move_1 | no |" in out and "| move_2 | no |" in out
    assert cli.main(["robustness", str(path), "--moves", "0"]) == 2
    assert "held_out_moves: count: must be in [1, 256], got 0" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["robustness", str(path), "--moves", "2", "--cases", str(cases)])
    assert "not allowed with argument" in capsys.readouterr().err


def test_cases_file_round_trips():
    cases = pf.held_out_cases(3)
    back = pf.parse_perturbations(pf.perturbations_to_yaml(cases), 3)
    assert [repr(c) for c in back] == [repr(c) for c in cases]
    with pytest.raises(ValueError, match=r"cases\[0\].name: missing"):
        pf.parse_perturbations("- {payload: 0.1}", 3)


def test_ctrl_c_stops_a_long_robustness_evaluation(pid_plan, interrupt_after):
    cases = [pf.ScenarioPerturbation(name=f"long{i}", extra_hold=400.0) for i in range(4)]
    interrupt_after(0.3)
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        pid_plan.robustness(cases)  # about 1 s a case uninterrupted, two at a time
    assert time.monotonic() - start < 1.5


def test_hold_families_are_perturbation_fields_that_round_trip():
    p = pf.ScenarioPerturbation(name="all", bump=(0.5, 0.05, 2, 0.5), payload_change=(0.5, 0.3),
                                encoder_counts=4096, delay_cycles=2, noise_scale=20.0)
    assert p.bump == (0.5, 0.05, 2, 0.5) and p.payload_change == (0.5, 0.3)
    assert (p.encoder_counts, p.delay_cycles, p.noise_scale) == (4096, 2, 20.0)
    assert "bump 0.5 N m on joint 2 at +0.5 s for 0.05 s" in repr(p) and "delay 2 cycles" in repr(p)
    p.validate(3)
    back = pf.parse_perturbations(pf.perturbations_to_yaml([p]), 3)[0]
    assert repr(back) == repr(p)
    assert (back.bump, back.payload_change, back.encoder_counts, back.delay_cycles, back.noise_scale) == \
        (p.bump, p.payload_change, p.encoder_counts, p.delay_cycles, p.noise_scale)
    p.bump = None
    p.payload_change = None
    assert p.bump is None and p.payload_change is None and "bump" not in repr(p)
    unset = pf.ScenarioPerturbation(name="none")
    assert (unset.bump, unset.payload_change, unset.encoder_counts, unset.delay_cycles, unset.noise_scale) == \
        (None, None, None, None, 1.0)


@pytest.mark.parametrize("field, value, message", [
    ("bump", (-1.0, 0.05, 2, 0.5), r"perturbation\.bump\.time: must be in \[0, 1e4\] s, got -1"),
    ("bump", (0.5, 0.0, 2, 0.5), r"perturbation\.bump\.duration: must be in \(0, 1e4\] s, got 0"),
    ("bump", (0.5, 0.05, 3, 0.5), r"perturbation\.bump\.joint: must be in \[0, 3\), got 3"),
    ("bump", (0.5, 0.05, 2, 2e6), r"perturbation\.bump\.amplitude: must be finite with \|amplitude\| <= 1e6 N m, "
                                  r"got 2000000"),
    ("payload_change", (0.5, -0.3), r"perturbation\.payload_change\.mass: must be finite and >= 0, got -0.3"),
    ("encoder_counts", 8, r"perturbation\.encoder_counts: must be in \[16, 2\^31\] counts per revolution, got 8"),
    ("delay_cycles", 101, r"perturbation\.delay_cycles: must be in \[0, 100\] cycles, got 101"),
    ("noise_scale", -2.0, r"perturbation\.noise_scale: must be in \[0, 1e4\], got -2"),
])
def test_hold_family_errors_name_the_key_and_the_value(field, value, message):
    with pytest.raises(ValueError, match=message):
        pf.ScenarioPerturbation(name="bad", **{field: value}).validate(3)


def test_a_bump_after_the_run_is_refused_and_the_held_out_set_holds_every_family(pid_plan):
    late = pf.ScenarioPerturbation(name="late", bump=(5.0, 0.05, 2, 0.5))
    with pytest.raises(ValueError, match=r"perturbation 'late'\.bump\.time: must fall within the run, which ends "
                                         r"0\.5 s after the move, got 5"):
        pid_plan.robustness([late])
    names = [c.name for c in pf.held_out_cases(3)]
    assert names[:2] == ["payload_0", "payload_0.3"] and len(names) == 21
    assert names[16:] == ["bump_j2_hold", "instrument_swap", "quantized_4096", "delay_2", "noise_x20"]


def test_sensor_delay_is_a_loop_option_validated_with_its_key():
    robot = pf.robots.paper3()
    reference = pf.QuinticTrajectory([0.0, 0.3, -0.6], [1.0, 0.9, -1.2], 1.5)
    controller = pf.Pid(robot, kp=40, kd=1)
    assert pf.SensorOptions(delay_cycles=3).delay_cycles == 3
    runs = [pf.ControlLoop(robot, reference, controller, steps=500, sensors={"delay_cycles": d}).run()
            for d in (0, 3)]
    assert not (runs[0].q == runs[1].q).all()
    with pytest.raises(ValueError, match=r"sensors\.delay_cycles: must be in \[0, 100\] cycles, got 101"):
        pf.ControlLoop(robot, reference, controller, sensors={"delay_cycles": 101})


def test_held_out_moves_run_on_each_methods_reference_rule(robot):
    planned = pf.Move(q_start=MOVE["q_start"], q_goal=MOVE["q_goal"], duration=MOVE["duration"])
    assert repr(planned) == "<Move 0/0.3/-0.6 -> 1/0.9/-1.2 rad in 1.5 s>"
    moves = pf.held_out_moves(robot, planned, count=3)
    assert [c.name for c in moves] == ["move_1", "move_2", "move_3"]
    assert [repr(c.move) for c in moves] == [repr(c.move) for c in pf.held_out_moves(robot, planned, count=3)]
    for c in moves:
        c.move.validate(robot)
        assert c.move.duration >= planned.duration
    plan = pf.Planner(robot, method="pso_nn", particles=3, iterations=1).plan(**MOVE)
    same = pf.ScenarioPerturbation(name="same", move=planned)
    report = plan.robustness(moves + [same])
    assert [c.name for c in report.cases] == ["move_1", "move_2", "move_3", "same"]
    assert report.cases[3].metrics.tool_rms_mm == plan.metrics.tool_rms_mm
    reference = plan.reference_for(moves[0].move)
    assert list(reference.sample(reference.duration)["q"]) == pytest.approx(list(moves[0].move.q_goal), abs=1e-12)
    assert isinstance(reference, pf.BSplineTrajectory) and reference.duration == moves[0].move.duration
    # the cases file carries the move
    back = pf.parse_perturbations(pf.perturbations_to_yaml(moves), 3)
    assert [list(c.move.q_goal) for c in back] == [list(c.move.q_goal) for c in moves]
    with pytest.raises(ValueError, match=r"move\.q_goal\[0\]: must lie within the joint limits"):
        plan.reference_for(pf.Move(q_start=[0, 0, 0], q_goal=[4, 0, 0], duration=1.0))
    with pytest.raises(ValueError, match="held_out_moves: count"):
        pf.held_out_moves(robot, planned, count=0)


def test_a_family_tunes_over_moves_and_a_saved_plan_keeps_them(robot, tmp_path):
    options = pf.PlannerOptions(method="pso_nn", particles=2, iterations=1)
    options.family = pf.ScenarioFamily(count=3, moves=2)
    assert "moves=2, move_spread=0.3" in repr(options.family)
    planned = pf.Move(q_start=MOVE["q_start"], q_goal=MOVE["q_goal"], duration=MOVE["duration"])
    drawn = options.family.draw(robot, planned)
    assert drawn[0].move is None and drawn[1].move is not None and drawn[2].move is not None
    plan = pf.Planner(robot, options).plan(**MOVE)
    assert [repr(s.move) for s in plan.scenarios] == [repr(s.move) for s in drawn]
    path = tmp_path / "plan.yaml"
    plan.save(str(path))
    back = pf.Plan.load(str(path))
    assert back.to_yaml() == plan.to_yaml()
    options.family.moves = 3
    with pytest.raises(ValueError, match=r"family\.moves: must be in \[0, count - 1 = 2\], got 3"):
        pf.Planner(robot, options)
