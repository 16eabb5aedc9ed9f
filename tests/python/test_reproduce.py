import csv
import json

import pytest
import yaml

import psofnn as pf
from psofnn import cli, plots, reproduce

SECTION6 = ["rms_error_mrad_1", "peak_error_mrad_1", "link_rms_mm_1", "link_peak_mm_1", "tool_rms_mm", "tool_peak_mm",
            "jitter_peak_mm", "jitter_rms_mm", "static_error_mm", "settled", "settling_time_s", "torque_rate_mean_1",
            "torque_peak_1"]


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("quick")
    assert cli.main(["reproduce", "--quick", "--out", str(out), "--no-progress"]) == 0
    return out


def test_reproduce_quick_writes_every_figure(quick):
    for name in plots.FIGURES.values():
        with open(quick / name, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n", name


def test_reproduce_quick_writes_the_tables_with_every_method_and_metric(quick):
    with open(quick / "results.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["method"] for r in rows] == list(pf.METHODS)
    assert set(SECTION6) <= set(rows[0])
    assert all(float(r["rms_error_mrad_2"]) > 0.0 for r in rows)
    table = (quick / "results.md").read_text()
    for label in reproduce.LABELS.values():
        assert f"| {label} " in table
    for paper in ("-38.79", "-30.48", "-41.34", "-35.42"):
        assert paper in table


def test_reproduce_quick_writes_runnable_plans_and_a_summary(quick):
    summary = json.loads((quick / "summary.json").read_text())
    assert summary["budget"] == reproduce.QUICK_BUDGET and summary["seed"] == 0
    assert set(summary["methods"]) == set(pf.METHODS)
    tuned = summary["methods"]["pso_nn"]
    assert tuned["evaluations"] == reproduce.QUICK_BUDGET["particles"] * reproduce.QUICK_BUDGET["iterations"]
    assert len(summary["comparison"]) == 9
    assert tuned["pso_stop"] == "iterations" and summary["methods"]["fnn"]["pso_stop"] == "no PSO"
    assert f"| iterations at {reproduce.QUICK_BUDGET['iterations']} |" in (quick / "results.md").read_text()
    plan = pf.Plan.load(str(quick / "plan_pso_nn.yaml"))
    assert plan.method == "pso_nn"
    assert plan.metrics["rms_error"] == pytest.approx(summary_metric(quick, "pso_nn"), rel=1e-12)


def test_reproduce_quick_reports_the_held_out_robustness_of_every_plan(quick):
    cases = len(pf.held_out_cases(3))
    with open(quick / "robustness.csv") as f:
        rows = list(csv.DictReader(f))
    planned = [m for m in pf.METHODS if m != "quintic"]
    assert [r["method"] for r in rows] == [m for m in planned for _ in range(cases)]
    summary = json.loads((quick / "summary.json").read_text())
    with open(quick / "results.csv") as f:
        results = {r["method"]: r for r in csv.DictReader(f)}
    table = (quick / "results.md").read_text()
    assert "## Held-out robustness" in table
    for method in planned:
        faults = sum(r["faulted"] == "True" for r in rows if r["method"] == method)
        assert summary["held_out"][method]["held_out_faults"] == faults
        assert int(results[method]["held_out_faults"]) == faults
        # a plan that faults on a held-out case says so wherever it is listed
        assert (f"FAULTS on {faults} held-out cases" in results[method]["label"]) == (faults > 0)
    assert "### PSO-NN" in (quick / "robustness.md").read_text()


def summary_metric(out, method):
    with open(out / "results.csv") as f:
        row = next(r for r in csv.DictReader(f) if r["method"] == method)
    return [1e-3 * float(row[f"rms_error_mrad_{j}"]) for j in (1, 2, 3)]


def test_cli_plan_then_simulate(tmp_path, capsys):
    config = tmp_path / "move.yaml"
    config.write_text(yaml.safe_dump({
        "robot": "paper3",
        "move": {"q_start": [0.0, 0.3, -0.6], "q_goal": [0.5, 0.6, -0.9], "duration": 1.0, "hold": 0.5},
        "options": {"method": "pid", "particles": 3, "iterations": 2, "scenario": {"payload": 0.05}},
        "out": "planned.yaml",
    }))
    assert cli.main(["plan", str(config), "--no-progress"]) == 0
    assert (tmp_path / "planned.yaml").is_file()
    csv_path = tmp_path / "log.csv"
    assert cli.main(["simulate", str(tmp_path / "planned.yaml"), "--csv", str(csv_path)]) == 0
    out = capsys.readouterr().out
    assert "RMS joint error" in out and "method='pid'" in out
    assert len(csv_path.read_text().splitlines()) == 1 + 1501


@pytest.mark.parametrize("config, message", [
    ({"robot": "paper3", "move": {"q_start": [0, 0.3, -0.6], "duration": 1.0}}, "move.q_goal is missing"),
    ({"robot": "paper3", "mvoe": {}}, "unknown keys"),
    ({"robot": "paper9", "move": {"q_start": [0, 0, 0], "q_goal": [0, 0, 0], "duration": 1.0}}, "paper9"),
    ({"move": {"q_start": [0, 0.3, -0.6], "q_goal": [1, 0.9, -1.2], "duration": 1.0},
      "options": {"scenario": {"payload": -1.0}}}, "scenario.payload"),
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
