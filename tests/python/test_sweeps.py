import csv
import json
import os

import pytest
import yaml

import psofnn as pf
from psofnn import cli, sweeps

SPEC = {"methods": ["pid", "zvd"], "seeds": [0, 1], "budgets": {"tiny": {"particles": 4, "iterations": 3}},
        "scenarios": {"nominal": {}, "heavy": {"loop": {"plant": {"payload": 0.15}}}}}


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def without_timings(rows):
    return [{k: v for k, v in r.items() if k not in sweeps.TIMING_COLUMNS} for r in rows]


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    spec = out / "spec.yaml"
    spec.write_text(yaml.safe_dump(SPEC, sort_keys=False))
    assert cli.main(["sweep", str(spec), "--out", str(out / "run"), "--workers", "2", "--no-progress"]) == 0
    return spec, out / "run"


def test_one_row_per_cell_in_grid_order_with_every_metric(swept):
    _, out = swept
    rows = read_rows(out / "sweep.csv")
    assert [(r["scenario"], r["method"], r["seed"]) for r in rows] == [
        (s, m, str(seed)) for s in ("nominal", "heavy") for m in ("pid", "zvd") for seed in (0, 1)]
    plan = pf.Plan.load(str(out / "plans" / f"{rows[0]['id']}.yaml"))
    assert plan.method == "pid"
    for key, value in plan.metrics.to_dict().items():  # re-simulated from the saved plan: the same numbers
        if key in ("settled", "samples", "hold_samples"):
            continue
        values = [value] if isinstance(value, float) else list(value)
        names = [key] if isinstance(value, float) else [f"{key}_{j + 1}" for j in range(len(values))]
        assert [float(rows[0][n]) for n in names] == values, key
    assert {"cost_total", "evaluations", "plan_seconds", "cell_seconds", "host", "pid"} <= set(rows[0])
    assert all(r["evaluations"] == "12" for r in rows)
    assert float(rows[4]["rms_error_1"]) != float(rows[0]["rms_error_1"])  # the heavy payload changes the plan


def test_summary_has_median_and_iqr_per_group_and_the_figures(swept):
    _, out = swept
    rows, summary = read_rows(out / "sweep.csv"), read_rows(out / "summary.csv")
    assert len(summary) == 4 and all(s["n"] == "2" for s in summary)
    pair = [float(r["tool_rms_mm"]) for r in rows[:2]]
    assert float(summary[0]["tool_rms_mm_median"]) == pytest.approx(sum(pair) / 2, rel=1e-12)
    assert float(summary[0]["tool_rms_mm_iqr"]) == pytest.approx(abs(pair[1] - pair[0]) / 2, rel=1e-12)
    assert "| paper3 | paper3 | zvd | tiny | heavy | none | 2 |" in (out / "summary.md").read_text()
    for metric in sweeps.KEY_METRICS:
        with open(out / "figures" / f"{metric}.png", "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    info = json.loads((out / "sweep.json").read_text())
    assert (info["cells"], info["ran"], info["skipped"], info["workers"]) == (8, 8, 0, 2)


def test_a_rerun_skips_finished_cells_and_a_grown_spec_runs_only_the_new_ones(swept, tmp_path):
    spec, out = swept
    records = {name: os.stat(out / "cells" / name).st_mtime_ns for name in os.listdir(out / "cells")}
    before = without_timings(read_rows(out / "sweep.csv"))
    rows = pf.sweep(str(spec), str(out), progress=False, echo=lambda *_: None)
    assert json.loads((out / "sweep.json").read_text())["ran"] == 0
    assert {n: os.stat(out / "cells" / n).st_mtime_ns for n in os.listdir(out / "cells")} == records
    assert without_timings(read_rows(out / "sweep.csv")) == before and len(rows) == 8
    grown = dict(SPEC, seeds=[0, 1, 2])
    pf.sweep(grown, str(out), workers=1, progress=False, echo=lambda *_: None)
    info = json.loads((out / "sweep.json").read_text())
    assert (info["cells"], info["ran"], info["skipped"]) == (12, 4, 8)
    assert [r for r in without_timings(read_rows(out / "sweep.csv")) if r["seed"] != "2"] == before


def test_a_changed_budget_under_the_same_name_is_a_new_cell(tmp_path):
    first = sweeps.cells_of(sweeps.load_spec(SPEC)[0])
    changed = sweeps.cells_of(sweeps.load_spec(dict(SPEC, budgets={"tiny": {"particles": 4, "iterations": 4}}))[0])
    assert not {c["id"] for c in first} & {c["id"] for c in changed}


def test_cells_plan_on_one_thread_with_the_seed_everywhere():
    cell = sweeps.cells_of(sweeps.load_spec(dict(SPEC, options={"threads": 2}))[0])[1]
    assert cell["options"]["threads"] == 2 and cell["options"]["pso_seed"] == 1
    assert cell["options"]["loop"] == {"sensors": {"seed": 1}, "disturbances": {"seed": 2}}
    assert sweeps.cells_of(sweeps.load_spec(SPEC)[0])[0]["options"]["threads"] == 1


@pytest.mark.parametrize("change, message", [
    ({"methods": ["pid", "magic"]}, "methods: unknown method 'magic'"),
    ({"methods": []}, "methods: must be a non-empty list of names"),
    ({"seeds": [0, -1]}, "seeds: must be a non-empty list of integers 0 to 8999999999999999, got -1"),
    ({"seeds": [1, 1]}, "seeds: repeated seeds"),
    ({"budgets": {"b": {"particles": 4, "generations": 3}}}, r"budgets.b: unknown keys \['generations'\]"),
    ({"moves": {"m": {"q_start": [0, 0, 0]}}}, r"moves.m: missing \['duration', 'q_goal'\]"),
    ({"robots": ["nonesuch"]}, "preset robot 'nonesuch': unknown"),
    ({"grid": 1}, r"unknown keys \['grid'\]"),
    ({"scenarios": {"hot": {"loop": {"temperature": 3}}}}, "options.loop: unknown option 'temperature'"),
])
def test_bad_specs_are_named(change, message, tmp_path):
    with pytest.raises(ValueError, match=message):
        pf.sweep(dict(SPEC, **change), str(tmp_path), progress=False, echo=lambda *_: None)


def test_cli_reports_a_bad_spec(tmp_path, capsys):
    spec = tmp_path / "spec.yaml"
    spec.write_text("methods: [pid]\nseeds: zero\n")
    assert cli.main(["sweep", str(spec), "--out", str(tmp_path / "out")]) == 2
    assert "seeds: must be a non-empty list" in capsys.readouterr().err


def test_each_cell_is_evaluated_on_the_held_out_set(swept):
    _, out = swept
    rows = read_rows(out / "sweep.csv")
    plan = pf.Plan.load(str(out / "plans" / f"{rows[0]['id']}.yaml"))
    report = plan.robustness().to_dict()
    assert int(rows[0]["held_out_cases"]) == len(pf.held_out_cases(3)) == len(report["cases"])
    assert int(rows[0]["held_out_faults"]) == report["faults"]
    assert float(rows[0]["held_out_mean_tool_rms_mm"]) == report["mean"]["tool_rms_mm"]
    assert float(rows[0]["held_out_worst_jitter_peak_mm"]) == report["worst"]["jitter_peak_mm"]


def test_held_out_cases_from_a_file_or_none(tmp_path):
    (tmp_path / "cases.yaml").write_text("- {name: heavy, payload: 0.3}\n- {name: light, payload: 0.0}\n")
    spec = dict(SPEC, methods=["pid"], seeds=[0], scenarios={"nominal": {}}, held_out="cases.yaml")
    (tmp_path / "spec.yaml").write_text(yaml.safe_dump(spec))
    row = pf.sweep(str(tmp_path / "spec.yaml"), str(tmp_path / "file"), workers=1, progress=False,
                   echo=lambda *_: None)[0]
    assert row["held_out_cases"] == 2
    row = pf.sweep(dict(spec, held_out="none"), str(tmp_path / "none"), workers=1, progress=False,
                   echo=lambda *_: None)[0]
    assert "held_out_cases" not in row and "tool_rms_mm" in row
    with pytest.raises(ValueError, match="held_out: no cases file 'missing.yaml'"):
        pf.sweep(dict(spec, held_out="missing.yaml"), str(tmp_path / "x"), progress=False, echo=lambda *_: None)


def test_a_robustness_set_tunes_over_its_scenario_family(tmp_path):
    spec = dict(SPEC, methods=["pid"], seeds=[0], scenarios={"nominal": {}}, held_out="none",
                robustness={"none": {}, "k2": {"family": {"count": 2}}})
    rows = pf.sweep(spec, str(tmp_path), workers=2, progress=False, echo=lambda *_: None)
    assert [r["robustness"] for r in rows] == ["none", "k2"]
    assert rows[0]["cost_total"] != rows[1]["cost_total"]
