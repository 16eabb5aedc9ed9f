import csv
import json

import numpy as np
import pytest
import yaml

import psofnn as pf
from psofnn import cli, plots, reproduce

SECTION6 = ["rms_error_mrad_1", "peak_error_mrad_1", "link_rms_mm_1", "link_peak_mm_1", "tool_rms_mm", "tool_peak_mm",
            "jitter_peak_mm", "jitter_rms_mm", "oscillation_pp_mm", "drift_mm", "static_error_mm", "settled",
            "settling_time_s", "torque_rate_mean_1", "torque_peak_1"]
# A budget far below --quick's: the tests check the pipeline, not the methods.
TINY = ["--seeds", "2", "--particles", "3", "--iterations", "2", "--workers", "2"]


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("quick")
    assert cli.main(["reproduce", "--quick", "--out", str(out), "--no-progress", *TINY]) == 0
    return out


def test_reproduce_quick_writes_every_figure(quick):
    for name in plots.FIGURES.values():
        with open(quick / name, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n", name


def test_reproduce_writes_one_row_per_method_and_seed(quick):
    with open(quick / "results.csv") as f:
        rows = list(csv.DictReader(f))
    expected = [(m.key, str(s)) for m in reproduce.STUDY for s in ((0,) if m.role == "ablation" else (0, 1))]
    assert [(r["method"], r["seed"]) for r in rows] == expected
    assert set(SECTION6) <= set(rows[0])
    assert all(float(r["rms_error_mrad_2"]) > 0.0 for r in rows)
    table = (quick / "results.md").read_text()
    for label in reproduce.LABELS.values():
        assert f"| {label}" in table
    for paper in ("-38.79", "-30.48", "-41.34", "-35.42"):
        assert paper in table
    assert reproduce.COMPARISON_RULE in table
    assert "far too small to compare methods" in table


def test_reproduce_writes_runnable_plans_and_a_summary(quick):
    summary = json.loads((quick / "summary.json").read_text())
    assert summary["budget"] == {"particles": 3, "iterations": 2} and summary["seeds"] == [0, 1]
    assert summary["tuning_scenarios"] == reproduce.DEFAULT_TUNING_SCENARIOS == 4
    assert summary["methods"]["pso_nn"]["scenarios"] == 4 and summary["methods"]["fnn"]["scenarios"] == 1
    assert set(summary["methods"]) == set(reproduce.LABELS)
    tuned = summary["methods"]["pso_nn"]
    assert tuned["evaluations"] == [6, 6] and tuned["pso_stop"] == ["iterations", "iterations"]
    assert summary["methods"]["fnn"]["pso_stop"] == ["no PSO"]
    assert len(summary["comparison"]) == 12
    for key in reproduce.LABELS:
        assert (quick / "plans" / f"plan_{key}_seed0.yaml").is_file()
    # The integral variant's plans carry its integral gains, the paper's controller's none.
    controllers = {key: yaml.safe_load((quick / f"plan_{key}.yaml").read_text())["controller"]
                   for key in ("pso_nn", "pso_nn_integral")}
    assert "ki" not in controllers["pso_nn"] and len(controllers["pso_nn_integral"]["ki"]) == 3
    plan = pf.Plan.load(str(quick / "plan_pid_link.yaml"))
    assert plan.method == "pid_link"
    with open(quick / "results.csv") as f:
        row = next(r for r in csv.DictReader(f)
                   if r["method"] == "pid_link" and int(r["seed"]) == summary["methods"]["pid_link"]["median_seed"])
    assert plan.metrics["rms_error"] == pytest.approx([1e-3 * float(row[f"rms_error_mrad_{j}"]) for j in (1, 2, 3)],
                                                      rel=1e-12)


def test_reproduce_reports_the_held_out_robustness_of_every_plan(quick):
    cases = len(pf.held_out_cases(3))
    with open(quick / "robustness.csv") as f:
        rows = list(csv.DictReader(f))
    with open(quick / "results.csv") as f:
        results = list(csv.DictReader(f))
    assert [(r["method"], r["seed"]) for r in rows] == [(r["method"], r["seed"]) for r in results for _ in range(cases)]
    summary = json.loads((quick / "summary.json").read_text())
    assert "## Held-out robustness" in (quick / "results.md").read_text()
    for r in results:
        faults = sum(c["faulted"] == "True" for c in rows if (c["method"], c["seed"]) == (r["method"], r["seed"]))
        assert int(r["held_out_faults"]) == faults
    for key, method in summary["methods"].items():
        # a method whose plan faults on a held-out case says so wherever it is listed
        assert ("FAULTS on held-out cases" in method["label"]) == (sum(method["held_out_faults"]) > 0)
    assert "### PSO-NN" in (quick / "robustness.md").read_text()
    # the goals' ratios are the medians over the seeds of the means over the cases in robustness.csv
    goals = summary["held_out_goals"]
    assert "## Held-out goals" in (quick / "results.md").read_text()
    case_mean = {(r["method"], r["seed"]): np.mean([float(c["tool_rms_mm"]) for c in rows
                                                    if (c["method"], c["seed"]) == (r["method"], r["seed"])])
                 for r in results}
    median = lambda key: np.median([v for (m, _), v in case_mean.items() if m == key])  # noqa: E731
    nn = goals["entries"][0]
    assert nn["key"] == "pso_nn"
    assert nn["goals"]["tool_rms"]["ratio"] == pytest.approx(median("pso_nn") / median(goals["reference"]), rel=1e-12)


def _held_out(per_seed, fault_seeds=()):
    """Results of one method with held-out reports: per seed, the cases' (tool RMS, vibration peak)."""
    results = []
    for seed, cases in enumerate(per_seed):
        faulted = seed in fault_seeds
        report = {"cases": [{"name": f"case{c}", "faulted": faulted and c == 0, "first_fault": "none",
                             "fault_time": 0.0, "metrics": {"tool_rms_mm": tool, "tool_peak_mm": tool,
                                                            "jitter_peak_mm": jitter, "jitter_rms_mm": jitter,
                                                            "static_error_mm": 0.0, "rms_error": [0.0]}}
                            for c, (tool, jitter) in enumerate(cases)]}
        results.append({"held_out": report})
    rows = [{"held_out_faults": int(seed in fault_seeds),
             "held_out_mean_tool_rms_mm": float(np.mean([t for t, _ in cases]))} for seed, cases in enumerate(per_seed)]
    return results, rows


def test_the_held_out_goals_are_judged_against_the_best_pid_variant_without_a_fault():
    same = lambda cases: [cases] * 3  # noqa: E731
    methods = {
        "pid": _held_out(same([(1.0, 1.0), (3.0, 1.0)])),
        "scurve": _held_out(same([(0.8, 2.0), (2.8, 2.0)])),                 # the best PID variant: 1.8 mm
        "pid_link": _held_out(same([(0.1, 0.1), (0.1, 0.1)]), fault_seeds=(1,)),  # best, but it faults
        "computed_torque": _held_out(same([(0.5, 0.5), (5.0, 0.5)])),        # no fault, not a PID variant
        "pso_nn": _held_out([[(0.6, 1.5), (2.0, 1.5)]] * 2 + [[(0.6, 1.5), (2.4, 1.5)]]),
        "pso_nn_integral": _held_out(same([(1.0, 1.0), (3.0, 1.0)]), fault_seeds=(2,)),
        "fnn": _held_out([[(9.0, 9.0), (9.0, 9.0)]]),                          # the ablation runs once
    }
    goals = reproduce._held_out_goals({k: m[0] for k, m in methods.items()}, {k: m[1] for k, m in methods.items()})
    assert goals["reference"] == "scurve"
    assert goals["methods_without_fault"] == ["pid", "scurve", "computed_torque", "pso_nn"]
    nn, integral, best = goals["entries"]
    assert [e["key"] for e in goals["entries"]] == ["pso_nn", "pso_nn_integral", "per_case_best"]
    # PSO-NN: tool 1.3, 1.3, 1.5 mm against 0.8 x 1.8 = 1.44 in 2 of 3 seeds (N - 1): met; vibration 1.5 < 2
    assert nn["goals"]["tool_rms"]["ratio"] == pytest.approx(1.3 / 1.8) and nn["goals"]["tool_rms"]["wins"] == 2
    assert nn["goals"]["jitter"]["ratio"] == pytest.approx(0.75) and nn["met"]
    # a plan with a held-out fault never meets the goals, and 2 / 1.8 misses the tool goal anyway
    assert integral["plans_faulted"] == 1 and not integral["met"] and not integral["goals"]["tool_rms"]["met"]
    # per case and seed the best of the methods without a fault: (0.5 + 2.0) / 2, and (0.5 + 2.4) / 2 = 1.45 >
    # 1.44 for seed 2
    assert best["goals"]["tool_rms"]["ratio"] == pytest.approx(1.25 / 1.8)
    assert best["goals"]["jitter"]["ratio"] == pytest.approx(0.25) and best["met"]
    text = "\n".join(reproduce._goals_markdown(goals, reproduce.LABELS))
    assert "S-curve + PID" in text and "| per-case best of 4 methods without a fault | 0 | 0.694 x (2/3)" in text
    # without a PID variant free of faults there is no reference
    for key in ("pid", "scurve"):
        methods[key] = _held_out(same([(1.0, 1.0), (1.0, 1.0)]), fault_seeds=(0,))
    assert reproduce._held_out_goals({k: m[0] for k, m in methods.items()},
                                     {k: m[1] for k, m in methods.items()}) is None


@pytest.mark.parametrize("ours, theirs, verdict, wins", [
    ([1, 2, 3, 4, 9], [2, 3, 4, 5, 6], "better", 4),             # median lower, 4 of 5 seeds lower
    ([1, 2, 3, 9, 9], [2, 3, 4, 5, 6], "no clear difference", 3),  # median lower, but 3 of 5 only
    ([3, 4, 5, 6, 7], [1, 2, 3, 4, 9], "worse", 1),
    ([1.0, 1.0], [2.0], "better", 2),                              # an untuned baseline runs once
])
def test_the_comparison_rule(ours, theirs, verdict, wins):
    v = reproduce._verdict(ours, theirs)
    assert v["verdict"] == verdict and v["wins"] == wins
    assert v["change_percent"] == pytest.approx(100.0 * (np.median(ours) - np.median(theirs)) / np.median(theirs))


def test_the_settling_rule_of_the_budget_curve():
    # medians 10, 5, 2.09, 2.06, 2 (within 5 % of 2 from iteration 3) and 4, 3, 3, 3, 3 (from 2)
    curves = reproduce._cost_curves({"a": [[10, 5, 2.09, 2.06, 2], [12, 6, 2.2, 2.1, 2.1], [9, 4, 2, 2, 1.9]],
                                     "b": [[4, 3, 3, 3, 3]]}, particles=7)
    assert curves["a"]["median"] == [10, 5, 2.09, 2.06, 2] and curves["a"]["evaluations"] == [7, 14, 21, 28, 35]
    assert curves["a"]["settled_iteration"] == 3 and curves["b"]["settled_iteration"] == 2
    assert reproduce._settled_budget(curves) == 3
    # a seed whose PSO stopped early keeps its last value
    assert reproduce._cost_curves({"c": [[5, 1], [5, 4, 3, 2]]}, 1)["c"]["median"] == [5, 2.5, 2, 1.5]


def test_gains_on_a_bound_are_found():
    class Fake:
        decision, decision_lower, decision_upper = [0.0, 5.0, 9.9999], [0.0, 0.0, 0.0], [10.0, 10.0, 10.0]
        decision_names = ["ki[0]", "kp[0]", "kd[0]"]
    assert reproduce._on_bounds(Fake()) == [("ki[0]", "lower"), ("kd[0]", "upper")]


def test_cli_reproduce_passes_the_engine_on(monkeypatch):
    seen = {}
    monkeypatch.setattr(reproduce, "reproduce", lambda **kwargs: seen.update(kwargs))
    assert cli.main(["reproduce", "--engine", "ray", "--address", "127.0.0.1:6379", "--workers", "3"]) == 0
    assert (seen["engine"], seen["address"], seen["workers"]) == ("ray", "127.0.0.1:6379", 3)
    assert cli.main(["reproduce"]) == 0
    assert (seen["engine"], seen["address"], seen["workers"]) == ("local", None, None)
    assert seen["tuning_scenarios"] is None  # the study's default
    assert cli.main(["reproduce", "--tuning-scenarios", "1"]) == 0 and seen["tuning_scenarios"] == 1


def test_cli_reproduce_help_gives_the_default_tuning_set(capsys):
    with pytest.raises(SystemExit):
        cli.main(["reproduce", "--help"])
    assert f"DEFAULT_TUNING_SCENARIOS, {reproduce.DEFAULT_TUNING_SCENARIOS};" in " ".join(capsys.readouterr().out.split())


def test_cli_reproduce_rejects_a_bad_engine_choice(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        cli.main(["reproduce", "--engine", "dask"])
    assert stop.value.code == 2
    assert "--engine: invalid choice: 'dask'" in capsys.readouterr().err
    assert cli.main(["reproduce", "--address", "10.0.0.5:6379", "--out", str(tmp_path), "--no-progress"]) == 2
    assert "address: '10.0.0.5:6379' needs engine 'ray'" in capsys.readouterr().err


def test_reproduce_rejects_bad_arguments(tmp_path):
    with pytest.raises(ValueError, match="scenario: unknown scenario 'paper9'"):
        reproduce.reproduce(out=str(tmp_path), scenario="paper9")
    with pytest.raises(ValueError, match="seeds: must be a positive integer"):
        reproduce.reproduce(out=str(tmp_path), seeds=0)
    with pytest.raises(ValueError, match="methods: unknown"):
        reproduce.reproduce(out=str(tmp_path), methods=["pid_tuned"])
    for bad in (0, 2.0, True, 257, 10**11):
        with pytest.raises(ValueError, match=rf"tuning_scenarios: must be an integer in \[1, 256\], got {bad!r}"):
            reproduce.reproduce(out=str(tmp_path), tuning_scenarios=bad)
    assert pf.ScenarioFamily.MAX_COUNT == 256


def test_reproduce_tunes_every_method_on_the_same_scenario_family(tmp_path):
    assert cli.main(["reproduce", "--out", str(tmp_path), "--no-progress", "--seeds", "1", "--particles", "2",
                     "--iterations", "1", "--methods", "pid", "fnn", "--tuning-scenarios", "3"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["tuning_scenarios"] == 3
    assert {k: m["scenarios"] for k, m in summary["methods"].items()} == {"pso_nn": 3, "pid": 3, "fnn": 1}
    assert "tuned on 3 scenarios" in (tmp_path / "results.md").read_text()


def test_cli_plan_then_simulate(tmp_path, capsys, assert_same_log):
    config = tmp_path / "move.yaml"
    config.write_text(yaml.safe_dump({
        "robot": "paper3",
        "move": {"q_start": [0.0, 0.3, -0.6], "q_goal": [0.5, 0.6, -0.9], "duration": 1.0, "hold": 0.5},
        "options": {"method": "pid", "particles": 3, "iterations": 2, "loop": {"plant": {"payload": 0.05}}},
        "out": "planned.yaml",
    }))
    assert cli.main(["plan", str(config), "--no-progress"]) == 0
    assert (tmp_path / "planned.yaml").is_file()
    csv_path = tmp_path / "log.csv"
    assert cli.main(["simulate", str(tmp_path / "planned.yaml"), "--csv", str(csv_path)]) == 0
    out = capsys.readouterr().out
    assert "RMS joint error" in out and "method='pid'" in out
    assert len(csv_path.read_text().splitlines()) == 1 + 1501
    assert_same_log(pf.LoopLog.from_csv(str(csv_path)), pf.Plan.load(str(tmp_path / "planned.yaml")).simulate())


@pytest.mark.parametrize("config, message", [
    ({"robot": "paper3", "move": {"q_start": [0, 0.3, -0.6], "duration": 1.0}}, "move.q_goal is missing"),
    ({"robot": "paper3", "mvoe": {}}, "unknown keys"),
    ({"robot": "paper9", "move": {"q_start": [0, 0, 0], "q_goal": [0, 0, 0], "duration": 1.0}}, "paper9"),
    ({"move": {"q_start": [0, 0.3, -0.6], "q_goal": [1, 0.9, -1.2], "duration": 1.0},
      "options": {"loop": {"plant": {"payload": -1.0}}}}, "loop.plant.payload"),
    ({"move": {"q_start": [0, 0.3, -0.6], "q_goal": [1, 0.9, -1.2], "duration": 1.0},
      "options": {"weights": {"jiter": 1.0}}}, "options.weights: unknown option 'jiter'"),
])
def test_cli_plan_reports_bad_configs(tmp_path, capsys, config, message):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(config))
    assert cli.main(["plan", str(path), "--no-progress"]) == 2
    assert message in capsys.readouterr().err


def test_cli_bench_times_one_and_two_threads(capsys):
    assert cli.main(["bench", "--particles", "2", "--iterations", "1", "--repeats", "1"]) == 0
    out = capsys.readouterr().out
    assert '"evaluations_per_s"' in out and "the speed of 1" in out
