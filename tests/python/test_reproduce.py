import collections
import csv
import json
import logging
import math
import shutil
import subprocess
import sys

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
    # The model-based methods' plans carry the motor-side law's additions, with searched torque gains.
    for key in ("pid_model", "pso_nn_model"):
        c = yaml.safe_load((quick / f"plan_{key}.yaml").read_text())["controller"]
        assert c["flatness_feedforward"] and c["payload_estimate"] and len(c["torque_kp"]) == 3, c
        assert "flatness_feedforward" not in controllers["pso_nn"]
        assert "payload_rate" in pf.Plan.load(str(quick / f"plan_{key}.yaml")).controller.parameter_names
    plan = pf.Plan.load(str(quick / "plan_pid_link.yaml"))
    assert plan.method == "pid_link"
    with open(quick / "results.csv") as f:
        row = next(r for r in csv.DictReader(f)
                   if r["method"] == "pid_link" and int(r["seed"]) == summary["methods"]["pid_link"]["median_seed"])
    assert plan.metrics.rms_error == pytest.approx([1e-3 * float(row[f"rms_error_mrad_{j}"]) for j in (1, 2, 3)],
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
    assert "held-out runs (cases and moves, every method and seed) end" in (quick / "results.md").read_text()
    for r in results:
        faults = sum(c["faulted"] == "True" for c in rows if (c["method"], c["seed"]) == (r["method"], r["seed"]))
        assert int(r["held_out_faults"]) == faults
    for key, method in summary["methods"].items():
        # a method whose plan faults on a held-out case says so wherever it is listed
        assert ("FAULTS on held-out cases" in method["label"]) == (sum(method["held_out_faults"]) > 0)
    assert "### PSO-NN" in (quick / "robustness.md").read_text()
    # the other moves, per plan
    with open(quick / "robustness_moves.csv") as f:
        moves = list(csv.DictReader(f))
    assert len(moves) == reproduce.HELD_OUT_MOVES * len(results)
    assert {m["case"] for m in moves} == {f"move_{k}" for k in range(1, reproduce.HELD_OUT_MOVES + 1)}
    for r in results:
        faults = sum(c["faulted"] == "True" for c in moves if (c["method"], c["seed"]) == (r["method"], r["seed"]))
        assert int(r["held_out_moves_faults"]) == faults
    table = (quick / "results.md").read_text()
    assert "## Held-out moves" in table and "Held-out goals on other moves" in table
    assert "held_out_move_goals" in summary and summary["tuning_moves"] == 0


def _recomputed_ratios(rows, references, seeds):
    """From robustness.csv rows: per (method, seed), each HELD_OUT_METRICS x HELD_OUT_STATISTICS ratio
    to the reference of summary.json, written out independently of reproduce (a faulted case: inf)."""
    cases = collections.defaultdict(list)
    for r in rows:
        cases[r["method"], int(r["seed"])].append(r)
    out = {}
    for method in dict.fromkeys(m for m, _ in cases):
        runs = sorted(s for m, s in cases if m == method)
        for seed in seeds:
            ours = cases[method, runs[seed % len(runs)]]
            values = {metric: [float(c[metric]) for c in ours] for _, _, metric in reproduce.HELD_OUT_METRICS}
            faulted = [c["faulted"] == "True" for c in ours]
            for mkey, _, metric in reproduce.HELD_OUT_METRICS:
                for skey, _ in reproduce.HELD_OUT_STATISTICS:
                    theirs = [float(c[metric]) for c in cases[references[mkey][skey], seed]]
                    assert min(theirs) > 0.0
                    ratios = [v / t for v, t in zip(values[metric], theirs)]
                    out[method, seed, mkey, skey] = (
                        math.inf if any(faulted) else
                        math.exp(np.mean(np.log(ratios))) if skey == "geomean" else
                        max(ratios) if skey == "worst" else np.mean(values[metric]) / np.mean(theirs))
    return out


def test_reproduce_reports_the_held_out_ratios_recomputed_from_its_csv(quick):
    summary = json.loads((quick / "summary.json").read_text())
    table = (quick / "results.md").read_text()
    for heading in ("## Held-out ratios to the best classical baseline", "## Held-out goals"):
        assert heading in table
    assert reproduce.HELD_OUT_RULE in table
    with open(quick / "robustness.csv") as f:
        recomputed = _recomputed_ratios(list(csv.DictReader(f)), summary["held_out_ratios"]["references"],
                                        summary["seeds"])
    with open(quick / "held_out_ratios.csv") as f:
        written = {(r["method"], int(r["seed"])): r for r in csv.DictReader(f)}
    methods = summary["held_out_ratios"]["methods"]
    assert {m for m, _ in written} == set(methods) == set(summary["methods"]) | {"per_case_best"}
    assert {m for m, _, _, _ in recomputed} == set(summary["methods"])
    for (method, seed, mkey, skey), value in recomputed.items():
        assert float(written[method, seed][f"{mkey}_{skey}"]) == pytest.approx(value, rel=1e-9)
        assert methods[method][mkey][skey]["per_seed"][seed] == pytest.approx(value, rel=1e-9)
    # the goals' medians are those of the recomputed ratios; at two seeds no goal and no claim is met
    entries = summary["held_out_goals"]["entries"]
    assert [e["key"] for e in entries] == ["pso_nn", "pso_nn_integral", "pso_nn_model", "per_case_best"]
    for e in entries[:3]:
        for mkey, skey, factor in reproduce.HELD_OUT_GOALS:
            goal = e["goals"][f"{mkey}_{skey}"]
            values = [recomputed[e["key"], seed, mkey, skey] for seed in summary["seeds"]]
            assert goal["median"] == pytest.approx(float(np.median(values)), rel=1e-9) and goal["factor"] == factor
            assert goal["p"] >= 0.5 and not goal["met"]
        assert not e["met"]
    assert summary["sign_test_threshold"] is None
    assert "With N = 2 seeds no split of the pairs reaches p < 0.05" in table
    assert all(v["verdict"] == "no clear difference" for c in summary["comparison"] for v in c["against"].values())
    assert not any(c.get("paper_met") for c in summary["comparison"])


def _held_out(per_seed, fault_seeds=()):
    """Results of one method with held-out reports: per seed, the cases' (tool RMS, vibration peak); a
    seed in fault_seeds faults on its first case."""
    results = []
    for seed, cases in enumerate(per_seed):
        faulted = seed in fault_seeds
        report = {"cases": [{"name": f"case{c}", "faulted": faulted and c == 0, "first_fault": "none",
                             "fault_time": 0.0, "end_speed": 0.0, "end_range": 0.0, "run_on_fault": "none", "limit_excess": 0.0, "metrics": {"tool_rms_mm": tool, "tool_peak_mm": tool,
                                                            "jitter_peak_mm": jitter, "jitter_rms_mm": jitter,
                                                            "static_error_mm": 0.0, "rms_error": [0.0]}}
                            for c, (tool, jitter) in enumerate(cases)]}
        results.append({"held_out": report})
    rows = [{"held_out_faults": int(seed in fault_seeds)} for seed in range(len(per_seed))]
    return results, rows


def _ratios_and_goals(methods):
    by_key, rows_by_key = {k: m[0] for k, m in methods.items()}, {k: m[1] for k, m in methods.items()}
    ratios = reproduce._held_out_ratios(by_key, rows_by_key)
    return ratios, reproduce._held_out_goals(ratios, rows_by_key)


NN_WITHIN = [(0.4, 0.5), (0.4, 0.5), (2.0, 0.5)]  # PSO-NN's cases in a seed within every goal
NN_OUTSIDE = [(2.0, 0.5)] * 3                       # outside the geometric-mean tool goal


def _study_of_ten(nn_outside=1):
    """Constructed held-out reports of 10 seeds x 3 cases: per statistic of the tool RMS error a
    different PID variant is the best; PSO-NN is within every goal but in its last nn_outside seeds."""
    ten = lambda cases: [cases] * 10  # noqa: E731
    return {
        "pid": _held_out(ten([(1.0, 1.0), (1.0, 1.0), (4.0, 1.0)])),    # best mean (2), vibration best
        "scurve": _held_out(ten([(0.5, 2.0), (0.5, 2.0), (8.0, 2.0)])),  # best geometric mean (2^(1/3))
        "zvd": _held_out(ten([(2.0, 2.0), (2.0, 2.0), (2.5, 2.0)])),     # best worst case (2.5)
        "pid_link": _held_out(ten([(0.1, 0.1)] * 3), fault_seeds=(1,)),  # best everywhere, but it faults
        "computed_torque": _held_out(ten([(0.1, 0.5), (0.1, 0.5), (10.0, 0.5)])),  # no fault, not a PID variant
        "pso_nn": _held_out([NN_WITHIN] * (10 - nn_outside) + [NN_OUTSIDE] * nn_outside),
        "pso_nn_integral": _held_out(ten([(0.01, 0.01)] * 3), fault_seeds=(0,)),
        "fnn": _held_out([[(9.0, 9.0)] * 3]),                            # the ablation runs once
    }


def test_each_plans_warnings_are_logged_with_its_method_and_seed(tmp_path, caplog):
    (tmp_path / "plans").mkdir()
    cells = [{"key": "pso_nn", "seed": 3}, {"key": "pid", "seed": 3}]
    results = [{"warnings": ["the plan's cost 4.2 is above the untuned PID's 3.75"], "plan_yaml": "a"},
               {"warnings": [], "plan_yaml": "b"}]
    with caplog.at_level(logging.WARNING, logger="psofnn.reproduce"):
        reproduce._collect(str(tmp_path), cells, results)
    assert [r.getMessage() for r in caplog.records] == ["pso_nn, seed 3: the plan's cost 4.2 is above the untuned "
                                                        "PID's 3.75"]


def test_cli_log_level_sets_what_the_package_logs(monkeypatch, capsys):
    seen = []

    def command(args):
        seen.append(logging.getLogger("psofnn").getEffectiveLevel())
        return 0

    monkeypatch.setattr(cli, "reproduce", command)
    logger = logging.getLogger("psofnn")
    before = logger.level
    try:
        assert cli.main(["--log-level", "info", "reproduce"]) == 0
        assert cli.main(["reproduce"]) == 0
    finally:
        logger.setLevel(before)
    assert seen == [logging.INFO, logging.WARNING]
    with pytest.raises(SystemExit):
        cli.main(["--log-level", "loud", "reproduce"])
    assert "invalid choice: 'loud'" in capsys.readouterr().err


def test_the_held_out_reference_is_chosen_per_metric_and_statistic():
    ratios, _ = _ratios_and_goals(_study_of_ten())
    assert ratios["references"] == {"tool_rms": {"geomean": "scurve", "worst": "zvd", "mean": "pid"},
                                    "jitter": {"geomean": "pid", "worst": "pid", "mean": "pid"}}
    assert ratios["methods_without_fault"] == ["pid", "scurve", "zvd", "computed_torque", "pso_nn"]
    # a reference's ratios to itself are 1
    assert ratios["methods"]["scurve"]["tool_rms"]["geomean"]["per_seed"] == pytest.approx([1.0] * 10)
    assert ratios["methods"]["zvd"]["tool_rms"]["worst"]["per_seed"] == pytest.approx([1.0] * 10)


def test_the_held_out_ratios_are_geometric_means_worst_cases_and_ratios_of_means():
    ratios, _ = _ratios_and_goals(_study_of_ten())
    nn = ratios["methods"]["pso_nn"]["tool_rms"]
    # against the S-curve (0.5, 0.5, 8): ratios (0.8, 0.8, 0.25), and (4, 4, 0.25) in seed 9
    assert nn["geomean"]["per_seed"] == pytest.approx([0.16 ** (1 / 3)] * 9 + [4 ** (1 / 3)])
    assert nn["geomean"]["median"] == pytest.approx(0.16 ** (1 / 3))
    # against the ZVD (2, 2, 2.5): the largest of (0.2, 0.2, 0.8), and of (1, 1, 0.8)
    assert nn["worst"]["per_seed"] == pytest.approx([0.8] * 9 + [1.0])
    # against the PID's mean of 2 mm
    assert nn["mean"]["per_seed"] == pytest.approx([2.8 / 3 / 2] * 9 + [1.0])
    # the untuned ablation's one run is paired with every seed of the reference
    fnn = ratios["methods"]["fnn"]
    assert fnn["tool_rms"]["worst"]["per_seed"] == pytest.approx([9.0 / 2.0] * 10)
    assert fnn["jitter"]["geomean"]["per_seed"] == pytest.approx([9.0] * 10)
    # per case and seed the best of the methods without a fault: (0.1, 0.1, 2.0)
    best = ratios["methods"]["per_case_best"]["tool_rms"]
    assert best["geomean"]["per_seed"] == pytest.approx([(0.2 * 0.2 * 0.25) ** (1 / 3)] * 10)
    # a faulted case is inf in every statistic of its seed; the other seeds stay finite
    faulted = ratios["methods"]["pid_link"]
    assert faulted["faulted_cases"] == [0, 1] + [0] * 8 and faulted["plans_faulted"] == 1
    for skey, _ in reproduce.HELD_OUT_STATISTICS:
        per_seed = faulted["tool_rms"][skey]["per_seed"]
        assert per_seed[1] == math.inf and all(math.isfinite(v) for i, v in enumerate(per_seed) if i != 1)


def test_the_held_out_goals_are_judged_by_the_comparison_rule():
    ratios, goals = _ratios_and_goals(_study_of_ten())
    nn, integral, best = goals["entries"]
    assert [e["key"] for e in goals["entries"]] == ["pso_nn", "pso_nn_integral", "per_case_best"]
    assert list(nn["goals"]) == ["tool_rms_geomean", "jitter_geomean", "tool_rms_worst", "jitter_worst"]
    # within 0.8 x in 9 of 10 seeds: p = 22 / 1024
    tool = nn["goals"]["tool_rms_geomean"]
    assert tool["wins"] == 9 and tool["p"] == pytest.approx(22 / 1024) and tool["reference"] == "scurve"
    assert nn["met"]
    # within every ratio goal in 9 of 10 seeds, but a plan with a held-out fault never meets the goals
    assert integral["plans_faulted"] == 1 and all(g["met"] for g in integral["goals"].values()) and not integral["met"]
    assert best["met"] and best["plans_faulted"] == 0
    text = "\n".join(reproduce._ratios_markdown(ratios, reproduce.LABELS) +
                     reproduce._goals_markdown(goals, reproduce.LABELS, ratios))
    assert "tool RMS error (geometric mean: S-curve + PID; worst case: ZVD-shaped quintic + PID; ratio of the means: " \
           "PID, quintic)" in text
    assert "| per-case best of 5 methods without a fault | 0 |" in text
    # within in 8 of 10 seeds (p = 112 / 1024): a median within does not suffice
    _, goals = _ratios_and_goals(_study_of_ten(nn_outside=2))
    tool = goals["entries"][0]["goals"]["tool_rms_geomean"]
    assert tool["wins"] == 8 and tool["median"] < 0.8 and tool["verdict"] == "no clear difference"
    assert not tool["met"] and not goals["entries"][0]["met"]


def test_the_held_out_ratios_need_a_pid_variant_without_a_fault():
    methods = _study_of_ten()
    for key in ("pid", "scurve", "zvd"):
        methods[key] = _held_out([[(1.0, 1.0)] * 3] * 10, fault_seeds=(0,))
    ratios, goals = _ratios_and_goals(methods)
    assert ratios is None and goals["references"] is None
    assert "no reference" in "\n".join(reproduce._ratios_markdown(None, reproduce.LABELS))
    # without a reference only "no held-out fault" is judged: a plan with a fault has missed the goals
    nn, integral = goals["entries"]
    assert (nn["key"], nn["plans_faulted"], nn["met"]) == ("pso_nn", 0, None)
    assert (integral["plans_faulted"], integral["met"]) == (1, False)
    text = "\n".join(reproduce._goals_markdown(goals, reproduce.LABELS, None))
    assert f"| {reproduce.LABELS['pso_nn']} | 0 | not judged |" in text
    assert f"| {reproduce.LABELS['pso_nn_integral']} | 1 | no |" in text


def test_the_held_out_ratios_are_guarded():
    # a reference value of 0: 1 when ours is 0 too, else inf; a faulted case: inf
    r = reproduce._ratio(np.array([0.0, 1.0, 2.0, 2.0]), np.array([0.0, 0.0, 4.0, 4.0]), np.array([0, 0, 0, 1], bool))
    assert r.tolist() == [1.0, math.inf, 0.5, math.inf]
    g = reproduce._geomean(np.array([[1.0, 4.0], [0.0, 4.0], [math.inf, 0.0], [2.0, 8.0]]))
    assert g.tolist() == pytest.approx([2.0, 0.0, math.inf, 4.0])
    # a held-out value that is not finite is an error naming it
    methods = _study_of_ten()
    methods["zvd"][0][3]["held_out"]["cases"][2]["metrics"]["jitter_peak_mm"] = math.nan
    with pytest.raises(ValueError, match=r"held-out jitter_peak_mm of zvd, seed 3, case 'case2': must be finite and "
                                         r">= 0, got nan"):
        _ratios_and_goals(methods)


@pytest.mark.parametrize("n, threshold", [(3, None), (5, None), (6, 6), (10, 9), (20, 15), (0, None), (1, None)])
def test_the_sign_test_threshold(n, threshold):
    assert reproduce._sign_test_threshold(n) == threshold
    if threshold is not None:
        assert reproduce._sign_test_p(threshold, n - threshold) < reproduce.SIGNIFICANCE
        assert reproduce._sign_test_p(threshold - 1, n - threshold + 1) >= reproduce.SIGNIFICANCE
    else:
        assert all(reproduce._sign_test_p(k, n - k) >= reproduce.SIGNIFICANCE for k in range(n + 1))


def test_the_sign_test_p():
    assert reproduce._sign_test_p(9, 1) == pytest.approx(22 / 1024)
    assert reproduce._sign_test_p(1, 9) == pytest.approx(22 / 1024)
    assert reproduce._sign_test_p(8, 2) == pytest.approx(112 / 1024)
    assert reproduce._sign_test_p(5, 0) == pytest.approx(1 / 16)
    assert reproduce._sign_test_p(15, 5) == pytest.approx(2 * 21700 / 2 ** 20)
    assert reproduce._sign_test_p(5, 5) == 1.0 and reproduce._sign_test_p(0, 0) == 1.0


TEN = list(range(2, 12))


@pytest.mark.parametrize("ours, theirs, verdict, wins", [
    ([1, 2, 3, 4, 5, 6, 7, 8, 9, 99], TEN, "better", 9),               # median lower, 9 of 10 seeds lower
    ([1, 2, 3, 4, 5, 6, 7, 8, 99, 99], TEN, "no clear difference", 8),  # median lower, but 8 of 10 only
    ([3, 4, 5, 6, 7, 8, 9, 10, 11, 12], [1, 2, 3, 4, 5, 6, 7, 8, 9, 99], "worse", 1),
    ([1, 2, 3, 4, 5, 6, 7, 9, 10, 11], TEN, "better", 7),              # 3 ties dropped: 7 of 7 untied
    ([1, 2, 3, 4, 9], [2, 3, 4, 5, 6], "no clear difference", 4),      # 5 seeds: no split is called
    ([1, 2, 3, 4, 5], [2, 3, 4, 5, 6], "no clear difference", 5),
    ([1.0] * 6, [2.0], "better", 6),                                   # an untuned baseline runs once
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
    assert seen["tuning_moves"] == 0
    assert cli.main(["reproduce", "--tuning-scenarios", "4", "--tuning-moves", "3"]) == 0 and seen["tuning_moves"] == 3


def test_cli_reproduce_help_gives_the_default_tuning_set_and_seeds(capsys):
    with pytest.raises(SystemExit):
        cli.main(["reproduce", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert f"DEFAULT_TUNING_SCENARIOS, {reproduce.DEFAULT_TUNING_SCENARIOS};" in out
    assert f"DEFAULT_SEEDS, {reproduce.DEFAULT_SEEDS};" in out and reproduce.DEFAULT_SEEDS == 10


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
    for bad in (-1, 4, 1.0):
        with pytest.raises(ValueError, match=rf"tuning_moves: must be an integer in \[0, tuning_scenarios - 1 = 3\], "
                                             rf"got {bad!r}"):
            reproduce.reproduce(out=str(tmp_path), tuning_moves=bad)
    assert pf.ScenarioFamily.MAX_COUNT == 256


def test_reproduce_tunes_every_method_on_the_same_scenario_family(tmp_path):
    assert cli.main(["reproduce", "--out", str(tmp_path), "--no-progress", "--seeds", "1", "--particles", "2",
                     "--iterations", "1", "--methods", "pid", "fnn", "--tuning-scenarios", "3", "--tuning-moves", "1"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["tuning_scenarios"] == 3
    assert {k: m["scenarios"] for k, m in summary["methods"].items()} == {"pso_nn": 3, "pid": 3, "fnn": 1}
    assert "tuned on 3 scenarios" in (tmp_path / "results.md").read_text()
    assert "1 of them also on another move" in (tmp_path / "results.md").read_text()
    assert summary["tuning_moves"] == 1
    plan = pf.Plan.load(str(tmp_path / "plan_pid.yaml"))
    assert [s.move is not None for s in plan.scenarios] == [False, True, False]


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


def test_cli_plan_show_and_simulate_a_urdf_arm(tmp_path, capsys, test_data):
    for name in ("iiwa14_like.urdf", "iiwa14_like_flex.yaml"):
        shutil.copy(test_data / "urdf" / name, tmp_path / name)
    config = tmp_path / "move.yaml"
    config.write_text(yaml.safe_dump({
        "robot": "iiwa14_like_flex.yaml",
        "move": {"q_start": [0.0] * 7, "q_goal": [0.3, -0.2, 0.25, 0.3, -0.2, 0.3, 0.2], "duration": 1.0, "hold": 0.2},
        "options": {"method": "pid", "particles": 2, "iterations": 1}, "out": "planned.yaml"}))
    with pytest.warns(pf.ModelWarning, match="finger_left"):
        assert cli.main(["plan", str(config), "--no-progress"]) == 0
    planned = tmp_path / "planned.yaml"
    assert cli.main(["simulate", str(planned)]) == 0
    assert cli.main(["show", str(planned), "--out", str(tmp_path / "show")]) == 0
    assert "first fault: none" in capsys.readouterr().out
    # A URDF named where a robot file belongs is refused with what to write instead.
    config.write_text(config.read_text().replace("iiwa14_like_flex.yaml", "iiwa14_like.urdf"))
    assert cli.main(["plan", str(config), "--no-progress"]) == 2
    assert "this is a URDF, not a robot file; a robot file refers to it with the keys urdf" in capsys.readouterr().err


def test_python_m_psofnn_is_the_command():
    done = subprocess.run([sys.executable, "-m", "psofnn", "--version"], capture_output=True, text=True, check=False)
    assert (done.returncode, done.stdout.strip()) == (0, f"psofnn {pf.__version__}")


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


def test_model_based_methods_turn_on_the_motor_side_laws_additions_for_every_arm():
    for scenario, dof in (("paper3", 3), ("arm7_flex", 7)):
        cell = {"key": "pso_nn_model", "particles": 2, "iterations": 1, "seed": 0, "stall_iterations": 0,
                "stall_tolerance": 0.0, "tuning_scenarios": 1, "tuning_moves": 0, "scenario": scenario}
        fnn = reproduce._options(cell).fnn
        assert fnn.flatness_feedforward and fnn.payload_estimate
        assert list(fnn.torque_kp) == list(fnn.torque_kd) == [0.0] * dof
        assert fnn.learning_rate == pf.PlannerOptions().fnn.learning_rate  # the other fields keep their defaults
        assert not reproduce._options(dict(cell, key="pso_nn")).fnn.flatness_feedforward
