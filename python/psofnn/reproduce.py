"""The paper's section 5 experiment (docs/design.md §5) as a seeded study, in one call.

Every method plans the same move in the same scenario through ``psofnn.Planner``; the tuned ones share
one PSO budget and are tuned once per PSO seed (seeds 0..N-1; the scenario's noise seed stays fixed, so
only the search varies). The cells (method x seed) run in parallel through ``psofnn.engine``. Writes:
  results.md    medians and interquartile ranges over the seeds of every metric, the comparison of
                PSO-NN with every baseline paired by seed, the paper's claims side by side, the
                tuned gains that rest on a bound of their search box, the held-out ratios to the
                best classical baseline and the held-out goals (HELD_OUT_GOALS) judged on them;
  results.csv   one row per method and seed, every docs/design.md §6 metric;
  plans/        every plan (plan_<method>_seed<k>.yaml), and plan_<method>.yaml in ``out``: the plan
                of the seed with the median cost, whose run the figures show;
  robustness.md, robustness.csv
                every plan re-simulated unchanged on psofnn.held_out_cases (cases outside its tuning
                set); a method whose plan faults on a held-out case for some seed says so in its label;
  held_out_ratios.csv
                per method and seed, the geometric mean, the worst case and the ratio of the means
                over the held-out cases of its per-case ratios to the reference (HELD_OUT_STATISTICS);
  summary.json  times, budget, seeds, medians, the comparison, the held-out ratios and goals.

The comparison rule (COMPARISON_RULE): with N seeds, PSO-NN is "better" than a baseline on a quantity
when its median is lower and a two-sided exact sign test over the N seed pairs (seed k against seed k,
tied pairs dropped) gives p < SIGNIFICANCE; "worse" when the same holds the other way round; otherwise
"no clear difference". A paper claim is "met" when PSO-NN is better than the PSO-tuned PID and its
median change reaches the paper's.

Reference frames: in the paper3 model link 1 is the vertical column of the yaw joint, so the origin of
frame 1 never moves and its end displacement error is zero by construction. The paper's "end of the
first and second joints" are therefore compared with the ends of links 2 and 3 (the elbow and the tool).
"""
import collections
import dataclasses
import json
import logging
import math
import os
import platform
import shutil
import time

import numpy as np

from . import engine as engines
from . import plots, robots, robustness
from ._core import RUN_ON, Move, Plan, Planner, PlannerOptions, Robot, ScenarioFamily, __version__, held_out_moves
from .planner import PAPER3_MOVE, quiet_plan
from .tables import fmt, quartiles, write_csv

_log = logging.getLogger(__name__)

__all__ = ["DEFAULT_BUDGET", "QUICK_BUDGET", "PAPER_BUDGET", "DEFAULT_SEEDS", "QUICK_SEEDS", "DEFAULT_TUNING_SCENARIOS",
           "PAPER", "STUDY", "LABELS", "SCENARIOS", "COMPARISON_RULE", "SIGNIFICANCE", "SETTLING_RULE",
           "HELD_OUT_METRICS", "HELD_OUT_STATISTICS", "HELD_OUT_GOALS", "HELD_OUT_RULE", "reproduce"]

#: What `psofnn reproduce` (and `make run`) runs per tuned method and seed; chosen by measurement
#: (docs/decisions.md, "The study's budget"): the settled budget (SETTLING_RULE) of a 20 x 160 x 5-seed
#: run on paper3 with DEFAULT_TUNING_SCENARIOS, 50 iterations.
DEFAULT_BUDGET = {"particles": 20, "iterations": 50}
#: PSO seeds per tuned method: with 10 pairs the comparison rule's sign test can call a difference at
#: 9 of 10 (with 5, at none: COMPARISON_RULE).
DEFAULT_SEEDS = 10
#: K, the scenario family every tuned method is tuned on (docs/decisions.md, "Robust tuning"): with K = 1
#: (the nominal scenario only) a PSO-NN plan faulted on a held-out case.
DEFAULT_TUNING_SCENARIOS = 4
#: A smoke test of the whole pipeline: far too small to compare methods.
QUICK_BUDGET = {"particles": 6, "iterations": 5}
QUICK_SEEDS = 2
#: The paper's PSO budget (1,500 iterations) with 30 particles (docs/design.md §5).
PAPER_BUDGET = {"particles": 30, "iterations": 1500}

#: The paper's reductions of PSO-NN against PID [%].
PAPER = {"angular_joint1": -38.79, "angular_joint2": -30.48, "end_first": -41.34, "end_second": -35.42}

#: The two-sided level of the comparison rule's sign test.
SIGNIFICANCE = 0.05
COMPARISON_RULE = ("PSO-NN is better than a baseline on a quantity when its median over the N seeds is lower and a "
                   "two-sided exact sign test over the N seed pairs (PSO seed k against PSO seed k; tied pairs "
                   f"dropped) gives p < {SIGNIFICANCE:g}: with N = 10 and no tie, when it is lower in at least 9 of "
                   "the 10 pairs; worse when the same holds the other way round; otherwise no clear difference. "
                   "With 5 or fewer untied pairs no split reaches the level: nothing is better or worse, and no "
                   "claim or goal can be met.")

Method = collections.namedtuple("Method", "key method label role options", defaults=((),))
#: The motor-side law's additions (CollocatedPd): the flatness feed-forward through the spring,
#: joint-torque feedback whose gains start at 0, and the payload estimate, for controller `owner`
#: (the PlannerOptions field "pid" or "fnn"); the PSO searches the torque gains and the estimator's rate.
def _model_based(owner):
    return ((f"{owner}.flatness_feedforward", True), (f"{owner}.torque_kp", 0.0), (f"{owner}.torque_kd", 0.0),
            (f"{owner}.payload_estimate", True))


#: Every method of the study: (key, PlannerOptions.method: a preset or controller+reference, label, role,
#: other PlannerOptions as (name, value) pairs; a dotted name sets a field of a nested option, and a
#: number for a joint vector stands for every joint).
STUDY = (
    Method("pso_nn", "pso_nn", "PSO-NN (FNN + B-spline shaping)", "proposed"),
    Method("pso_nn_integral", "pso_nn", "PSO-NN + link-side integral", "variant", (("fnn_integral", True),)),
    Method("pid", "pid", "PID, quintic", "baseline"),
    Method("pid_shaped", "pid+bspline", "PID + B-spline shaping", "baseline"),
    Method("pid_link", "pid_link", "PID + link-side PD, quintic", "baseline"),
    Method("computed_torque", "computed_torque", "computed torque, quintic", "baseline"),
    Method("computed_torque_shaped", "computed_torque+bspline", "computed torque + B-spline shaping", "baseline"),
    Method("scurve", "scurve", "S-curve + PID", "baseline"),
    Method("zvd", "zvd", "ZVD-shaped quintic + PID", "baseline"),
    Method("ei", "ei", "EI-shaped quintic + PID (robust over the tuning payloads)", "baseline"),
    Method("pid_model", "pid", "PID + model: flatness feed-forward, torque feedback, payload estimate", "baseline",
           _model_based("pid")),
    Method("pso_nn_model", "pso_nn", "PSO-NN + model: flatness feed-forward, torque feedback, payload estimate",
           "variant", _model_based("fnn")),
    Method("fnn", "fnn", "ablation: FNN without PSO (untuned)", "ablation"),
)
LABELS = {m.key: m.label for m in STUDY}
_BY_KEY = {m.key: m for m in STUDY}

#: The FNN of the arm7_flex study, chosen by measurement (docs/decisions.md, "The FNN on seven
#: joints"): one network of 5 rules per joint instead of the paper's coupled network of 15 rules.
ARM7_NETWORK = (("network.per_joint", True), ("network.rules", 5))

#: Scenarios of `--scenario NAME`: a robot preset, its move, the link frames compared with the
#: paper's "first" and "second" link ends (0-based frame indices), and PlannerOptions every method
#: of the scenario takes (as a Method's options; paper3 keeps the paper's network).
SCENARIOS = {
    "paper3": {"robot": "paper3", "move": PAPER3_MOVE, "ends": (1, 2),
               "description": "the paper's 3-joint arm and move (docs/design.md §5)"},
    "paper3_move2": {"robot": "paper3", "ends": (1, 2),
                     "move": {"q_start": (0.5, 0.6, -0.9), "q_goal": (-0.4, 0.2, -0.3), "duration": 1.5, "hold": 1.5},
                     "description": "the paper's arm on a second move, back across the yaw axis with the elbow "
                                    "opening (no default was chosen on it)"},
    "arm7_flex": {"robot": "arm7_flex", "ends": (2, 6),
                  "move": {"q_start": (0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0),
                           "q_goal": (0.6, 0.8, 0.3, -0.8, 0.3, 0.5, 0.4), "duration": 1.5, "hold": 1.5},
                  "options": ARM7_NETWORK,
                  "description": "the 7-joint arm with harmonic-drive-like elastic joints 1-5 (arm7_flex); "
                                 "frames 1 and 2 sit on the base axes, so the elbow (frame 3) and the flange "
                                 "(frame 7) stand for the paper's link ends; its FNN methods have one network "
                                 "of 5 rules per joint"},
}


def _robot(scenario):
    return Robot.from_yaml(robots.preset_path(SCENARIOS[scenario]["robot"]))


def _options(cell):
    m = _BY_KEY[cell["key"]]
    scenario = SCENARIOS[cell["scenario"]]
    settings = scenario.get("options", ()) + m.options
    flat = {name: value for name, value in settings if "." not in name}
    options = PlannerOptions(method=m.method, particles=cell["particles"], iterations=cell["iterations"],
                             pso_seed=cell["seed"], threads=1, stall_iterations=cell["stall_iterations"],
                             stall_tolerance=cell["stall_tolerance"], **flat)
    dof = len(scenario["move"]["q_start"])
    for name, value in settings:
        if "." in name:
            owner, field = name.split(".")
            nested = getattr(options, owner)
            current = getattr(nested, field)
            if isinstance(value, float) and (current is None or isinstance(current, np.ndarray)):  # a joint vector
                value = [value] * dof
            setattr(nested, field, value)
    # The untuned ablation has no search, so a tuning set would only multiply its one run.
    if m.role != "ablation":
        options.family.count = cell["tuning_scenarios"]
        options.family.moves = cell["tuning_moves"]
    return options


def _plan_path(out, key, seed):
    return os.path.join(out, "plans", f"plan_{key}_seed{seed}.yaml")


def _on_bounds(plan, tolerance=1e-3):
    """Decision entries within tolerance x the box width of a bound: (name, 'lower'|'upper')."""
    x, lo, hi = plan.decision, plan.decision_lower, plan.decision_upper
    found = []
    for name, v, a, b in zip(plan.decision_names, x, lo, hi):
        width = b - a
        if v - a <= tolerance * width:
            found.append((name, "lower"))
        elif b - v <= tolerance * width:
            found.append((name, "upper"))
    return found


def _plan_cell(cell):
    """One (method, seed) cell: plans, returns the plan's text, its row and what the study needs (the
    driver writes the files: on a cluster the cell runs on another machine)."""
    scenario = SCENARIOS[cell["scenario"]]
    planner = Planner(_robot(cell["scenario"]), _options(cell))
    plan = quiet_plan(planner, **scenario["move"])
    report = plan.robustness()
    planned = Move(q_start=plan.q_start, q_goal=plan.q_goal, duration=plan.duration)
    moves = plan.robustness(held_out_moves(plan.robot, planned, HELD_OUT_MOVES))
    row = _row(cell["key"], cell["seed"], plan)
    for prefix, r in (("held_out", report), ("held_out_moves", moves)):
        row[f"{prefix}_faults"] = r.faults
        row[f"{prefix}_end_speed"] = max(c.end_speed for c in r.cases)
        row[f"{prefix}_limit_excess"] = max(c.limit_excess for c in r.cases)
        for key in ("tool_rms_mm", "jitter_peak_mm"):
            row[f"{prefix}_mean_{key}"] = float(getattr(r.mean, key))
    return {"row": row, "warnings": list(plan.warnings), "history": [float(h) for h in plan.history],
            "bounds": _on_bounds(plan), "plan_yaml": plan.to_yaml(), "baseline_cost": plan.baseline_cost.total,
            "held_out": report.to_dict(), "held_out_moves": moves.to_dict(), "scenarios": len(plan.scenarios)}


def _row(key, seed, plan):
    m = plan.metrics.to_dict()
    row = {"method": key, "label": LABELS[key], "seed": seed, "cost": plan.cost.total}
    per_joint = {"rms_error_mrad": (m["rms_error"], 1e3), "peak_error_mrad": (m["peak_error"], 1e3),
                 "link_rms_mm": (m["link_rms_mm"], 1.0), "link_peak_mm": (m["link_peak_mm"], 1.0),
                 "torque_rate_mean": (m["torque_rate_mean"], 1.0), "torque_peak": (m["torque_peak"], 1.0)}
    for name, (values, scale) in per_joint.items():
        for j, value in enumerate(values):
            row[f"{name}_{j + 1}"] = float(scale * value)
    row["torque_rate_mean"] = float(np.mean(m["torque_rate_mean"]))
    for name in ("tool_rms_mm", "tool_peak_mm", "jitter_peak_mm", "jitter_rms_mm", "oscillation_pp_mm", "drift_mm",
                 "static_error_mm"):
        row[name] = float(m[name])
    row["settled"] = bool(m["settled"])
    row["settling_time_s"] = float(m["settling_time"])
    row["faulted"] = plan.cost.fault > 0.0
    row.update(warnings=" | ".join(plan.warnings), searched=len(plan.decision), evaluations=plan.evaluations,
               iterations=plan.iterations, converged_iteration=plan.converged_iteration,
               pso_stop=plan.pso_stop if plan.iterations else "no PSO", seconds=plan.seconds)
    return row


# ---- statistics ----------------------------------------------------------------------------------

def _column(rows, name):
    return [r[name] for r in rows]


def _statistics(rows_by_key):
    """median, q25, q75 of every numeric column per method."""
    stats = {}
    for key, rows in rows_by_key.items():
        numeric = [k for k, v in rows[0].items() if isinstance(v, (int, float)) and not isinstance(v, bool)
                   and k != "seed"]
        stats[key] = {name: dict(zip(("q25", "median", "q75"), quartiles(_column(rows, name)))) for name in numeric}
    return stats


def _sign_test_p(wins, losses):
    """Two-sided exact sign test of a split of untied pairs: the chance, at even odds, of one at least
    this uneven (1 without an untied pair)."""
    n = wins + losses
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, k) for k in range(max(wins, losses), n + 1)) / 2 ** n
    return min(1.0, 2.0 * tail)


def _sign_test_threshold(n):
    """The fewest wins of n untied pairs that the sign test calls (p < SIGNIFICANCE); None when no split
    of n pairs does (n <= 5)."""
    return next((k for k in range(n // 2 + 1, n + 1) if _sign_test_p(k, n - k) < SIGNIFICANCE), None)


def _rule_at(n):
    """COMPARISON_RULE worked out for n seeds (results.md)."""
    k = _sign_test_threshold(n)
    if k is None:
        return (f"With N = {n} seeds no split of the pairs reaches p < {SIGNIFICANCE:g}: every verdict below is "
                "'no clear difference' and no claim or goal can be met.")
    return f"With N = {n} seeds and no tie: lower (or higher) in at least {k} of the {n} pairs."


def _verdict(ours, theirs):
    """The rule of COMPARISON_RULE on two per-seed lists (paired by seed; a list of one is an untuned method)."""
    n = max(len(ours), len(theirs))
    a = np.resize(np.asarray(ours, dtype=float), n)
    b = np.resize(np.asarray(theirs, dtype=float), n)
    wins, losses = int(np.sum(a < b)), int(np.sum(a > b))
    ma, mb = float(np.median(ours)), float(np.median(theirs))
    change = 100.0 * (ma - mb) / mb if mb != 0.0 and np.isfinite(mb) else float("nan")
    p = _sign_test_p(wins, losses)
    if p < SIGNIFICANCE and ma < mb and wins > losses:
        verdict = "better"
    elif p < SIGNIFICANCE and ma > mb and losses > wins:
        verdict = "worse"
    else:
        verdict = "no clear difference"
    return {"change_percent": change, "wins": wins, "losses": losses, "seeds": n, "p": p, "verdict": verdict}


def _quantities(ends):
    first, second = ends
    return (("angular_joint1", "RMS angular error, joint 1", "rms_error_mrad_1"),
            ("angular_joint2", "RMS angular error, joint 2", "rms_error_mrad_2"),
            ("end_first", f"RMS end displacement error, frame {first + 1}", f"link_rms_mm_{first + 1}"),
            ("end_second", f"RMS end displacement error, frame {second + 1}", f"link_rms_mm_{second + 1}"),
            ("jitter_peak", "peak residual vibration (above 1 Hz)", "jitter_peak_mm"),
            ("jitter_rms", "RMS residual vibration", "jitter_rms_mm"),
            ("oscillation", "peak-to-peak oscillation, first 0.5 s of the hold", "oscillation_pp_mm"),
            ("static", "static tool error", "static_error_mm"),
            ("torque_rate", "mean torque rate (smoothness)", "torque_rate_mean"),
            ("cost", "PSO cost", "cost"),
            ("held_out_tool_rms", "held-out mean tool RMS error", "held_out_mean_tool_rms_mm"),
            ("held_out_jitter", "held-out mean peak residual vibration", "held_out_mean_jitter_peak_mm"))


def _comparison(rows_by_key, ends):
    nn = rows_by_key["pso_nn"]
    table = []
    for qkey, name, column in _quantities(ends):
        entry = {"quantity": name, "key": qkey, "column": column, "paper_percent": PAPER.get(qkey), "against": {}}
        for key, rows in rows_by_key.items():
            if key != "pso_nn":
                entry["against"][key] = _verdict(_column(nn, column), _column(rows, column))
        pid = entry["against"].get("pid")
        if entry["paper_percent"] is not None and pid is not None:
            entry["paper_met"] = bool(pid["verdict"] == "better" and pid["change_percent"] <= entry["paper_percent"])
        table.append(entry)
    return table


#: The held-out metrics the ratios are taken of: (key, name, case metric of robustness.case_rows).
HELD_OUT_METRICS = (("tool_rms", "tool RMS error", "tool_rms_mm"), ("jitter", "vibration peak", "jitter_peak_mm"))
#: How a plan's per-case ratios to the reference are summed up over the held-out cases, seed by seed:
#: (key, name). The geometric mean shows the typical case, the worst case the extrapolated one that a
#: mean lets dominate; the mean is the ratio of the means over the cases.
HELD_OUT_STATISTICS = (("geomean", "geometric mean"), ("worst", "worst case"), ("mean", "ratio of the means"))
#: The held-out goals of a robust plan (docs/design.md §7): no fault on a held-out case, and each of
#: these statistics at most its factor, judged over the seeds by COMPARISON_RULE.
#: (metric key of HELD_OUT_METRICS, statistic key of HELD_OUT_STATISTICS, factor).
HELD_OUT_GOALS = (("tool_rms", "geomean", 0.8), ("jitter", "geomean", 1.0),
                  ("tool_rms", "worst", 1.25), ("jitter", "worst", 1.25))
HELD_OUT_RULE = ("Per method and seed, each held-out case's value divided by the reference's on the same case and "
                 "seed (an untuned method's one run against every seed). The reference, per metric and statistic: "
                 "the PID variant (PID, PID + shaping, PID + link-side PD, S-curve, ZVD, EI) without a held-out fault "
                 "whose own statistic of the metric over the cases (median over the seeds) is lowest. A case on "
                 "which the plan faults has the ratio inf (worse than any goal); a reference value of 0 gives 1 "
                 "when the plan's is 0 too, else inf; the geometric mean is inf when a ratio is inf, 0 when one is "
                 "0.")
#: Held-out moves of every plan (psofnn.held_out_moves around the scenario's move): each method's
#: controller, unchanged, on its reference rule's reference of each move.
HELD_OUT_MOVES = 5
#: A joint below this speed is at rest: the safe state's goal (docs/safety.md) [rad/s].
REST_SPEED = 0.01
#: A joint whose range over a run's last 0.5 s is above this keeps swinging (the safe-state test
#: matrix's criterion) [rad].
SWING_RANGE = 0.1
#: Controllers that make a baseline a "PID variant".
_PID_CONTROLLERS = ("pid", "pid_link")


def _case_values(key, results, held_out="held_out"):
    """A method's held-out cases (of set ``held_out``): per HELD_OUT_METRICS metric the seeds x cases
    values, and the seeds x cases fault flags; a value that is not finite and >= 0 is a ValueError
    naming it."""
    seeds = [robustness.case_rows(r[held_out]) for r in results]
    for seed, cases in enumerate(seeds):
        for case in cases:
            for _, _, metric in HELD_OUT_METRICS:
                if not (np.isfinite(case[metric]) and case[metric] >= 0.0):
                    raise ValueError(f"held-out {metric} of {key}, seed {seed}, case '{case['case']}': must be "
                                     f"finite and >= 0, got {case[metric]!r}")
    values = {metric: np.array([[c[metric] for c in cases] for cases in seeds]) for _, _, metric in HELD_OUT_METRICS}
    return values, np.array([[bool(c["faulted"]) for c in cases] for cases in seeds])


def _ratio(ours, theirs, faulted):
    """ours / theirs elementwise: inf where faulted or where theirs is 0 and ours is not, 1 where both are 0."""
    r = np.where(theirs > 0.0, ours / np.where(theirs > 0.0, theirs, 1.0), np.where(ours > 0.0, np.inf, 1.0))
    return np.where(faulted, np.inf, r)


def _geomean(r):
    """The geometric mean of each row: inf when the row holds an inf, else 0 when it holds a 0."""
    positive = (r > 0.0) & np.isfinite(r)
    g = np.exp(np.log(np.where(positive, r, 1.0)).mean(axis=1))
    return np.where(np.isinf(r).any(axis=1), np.inf, np.where((r == 0.0).any(axis=1), 0.0, g))


def _seed_statistic(ours, theirs, faulted, statistic):
    """Per seed, a HELD_OUT_STATISTICS statistic of ours against theirs (seeds x cases each)."""
    if statistic == "mean":
        return _ratio(ours.mean(axis=1), theirs.mean(axis=1), faulted.any(axis=1))
    r = _ratio(ours, theirs, faulted)
    return _geomean(r) if statistic == "geomean" else r.max(axis=1)


def _paired(array, n):
    """The first axis cycled to n rows: an untuned method's one run paired with every seed."""
    return array[np.arange(n) % len(array)]


def _held_out_ratios(by_key, rows_by_key, held_out="held_out"):
    """Every method's held-out ratios (HELD_OUT_STATISTICS of HELD_OUT_METRICS) on the set ``held_out``
    (the perturbation cases "held_out" or the moves "held_out_moves") to the reference chosen per metric and statistic (HELD_OUT_RULE), and those of
    "per_case_best", which takes each case, seed by seed, from whichever method without a held-out fault
    did best there: no single plan, but how far the compared controllers reach together. None when every
    PID variant has a held-out fault."""
    faults = f"{held_out}_faults"
    clean = [k for k, rows in rows_by_key.items()
             if _BY_KEY[k].role != "ablation" and not any(r[faults] for r in rows)]
    pid_variants = [k for k in clean if _BY_KEY[k].role == "baseline"
                    and PlannerOptions(method=_BY_KEY[k].method).controller in _PID_CONTROLLERS]
    if not pid_variants:
        return None
    cases = {k: _case_values(k, by_key[k], held_out) for k in rows_by_key}
    n = max(len(values[HELD_OUT_METRICS[0][2]]) for values, _ in cases.values())
    cases = {k: ({m: _paired(v, n) for m, v in values.items()}, _paired(faulted, n))
             for k, (values, faulted) in cases.items()}
    cases["per_case_best"] = ({metric: np.min([cases[k][0][metric] for k in clean], axis=0)
                               for _, _, metric in HELD_OUT_METRICS}, np.zeros_like(cases[clean[0]][1]))
    references, methods = {}, {}
    for mkey, _, metric in HELD_OUT_METRICS:
        references[mkey] = {}
        for skey, _ in HELD_OUT_STATISTICS:
            own = {k: float(np.median(_seed_statistic(cases[k][0][metric], np.ones_like(cases[k][0][metric]),
                                                      cases[k][1], skey))) for k in pid_variants}
            references[mkey][skey] = min(pid_variants, key=own.get)
    for key, (values, faulted) in cases.items():
        entry = {"plans_faulted": sum(r[faults] > 0 for r in rows_by_key.get(key, ())),
                 "faulted_cases": faulted.sum(axis=1).tolist()}
        for mkey, _, metric in HELD_OUT_METRICS:
            entry[mkey] = {}
            for skey, _ in HELD_OUT_STATISTICS:
                reference = cases[references[mkey][skey]][0][metric]
                per_seed = _seed_statistic(values[metric], reference, faulted, skey)
                entry[mkey][skey] = dict(zip(("q25", "median", "q75"), quartiles(per_seed)),
                                         per_seed=per_seed.tolist())
        methods[key] = entry
    return {"references": references, "methods_without_fault": clean, "seeds": n, "methods": methods}


def _held_out_goals(ratios, rows_by_key, held_out="held_out"):
    """HELD_OUT_GOALS for the proposed method, its variants and the per-case best, on their held-out
    ratios of set ``held_out``. Without ratios (no reference) only the first goal, no held-out fault, is
    judged: a plan with a fault has not met the goals (met False), one without is not judged (met None)."""
    tuned = [k for k in rows_by_key if _BY_KEY[k].role in ("proposed", "variant")]
    if ratios is None:
        faults = {k: sum(r[f"{held_out}_faults"] > 0 for r in rows_by_key[k]) for k in tuned}
        return {"references": None, "entries": [{"key": k, "plans_faulted": faults[k], "goals": {},
                                                 "met": False if faults[k] else None} for k in tuned]}
    entries = []
    for key in tuned + ["per_case_best"]:
        r = ratios["methods"][key]
        goals = {}
        for mkey, skey, factor in HELD_OUT_GOALS:
            stat = r[mkey][skey]
            goal = dict(_verdict(stat["per_seed"], [factor]), factor=factor, median=stat["median"], q25=stat["q25"],
                        q75=stat["q75"], reference=ratios["references"][mkey][skey])
            goal["met"] = goal["verdict"] == "better"
            goals[f"{mkey}_{skey}"] = goal
        entries.append({"key": key, "plans_faulted": r["plans_faulted"], "goals": goals,
                        "met": r["plans_faulted"] == 0 and all(g["met"] for g in goals.values())})
    return {"references": ratios["references"], "entries": entries}


def _held_out_label(key, labels, ratios):
    return labels.get(key, f"per-case best of {len(ratios['methods_without_fault'])} methods without a fault")


def _ratios_markdown(ratios, labels, on=""):
    """The ratios table; ``on``: the held-out set's words in the titles (the perturbation cases: none)."""
    if ratios is None:
        return ["", f"## Held-out ratios{on}", "", "Every PID variant faults on a held-out case: no reference for the "
                "ratios and the goals."]
    names = {k: n for k, n, _ in HELD_OUT_METRICS}
    chosen = "; ".join(f"{names[m]} (" + "; ".join(f"{name}: {labels[by_stat[s]]}" for s, name in HELD_OUT_STATISTICS)
                       + ")" for m, by_stat in ratios["references"].items())
    lines = ["", f"## Held-out ratios{on} to the best classical baseline", "", HELD_OUT_RULE, f"References: {chosen}.",
             "Each cell: median over the seeds (q25–q75); per seed: held_out_ratios.csv.", "",
             "| method | faulted cases (summed over the seeds) | " +
             " | ".join(f"{names[m]}: {name}" for m, _, _ in HELD_OUT_METRICS for _, name in HELD_OUT_STATISTICS) +
             " |", "|" + "---|" * (2 + len(HELD_OUT_METRICS) * len(HELD_OUT_STATISTICS))]
    for key, r in ratios["methods"].items():
        cells = [_spread(r[m][s]) + " x" for m, _, _ in HELD_OUT_METRICS for s, _ in HELD_OUT_STATISTICS]
        lines.append(f"| {_held_out_label(key, labels, ratios)} | {sum(r['faulted_cases'])} | " + " | ".join(cells)
                     + " |")
    return lines


def _goals_markdown(goals, labels, ratios, on=""):
    if ratios is None:
        lines = ["", f"## Held-out goals{on}", "",
                 "Every PID variant faults on a held-out case, so the ratio goals have no reference and are not "
                 "judged; the first goal, no held-out fault, is judged alone: a plan with a fault has not met the "
                 "goals.", "", "| plan | plans with a held-out fault | goals met |", "|---|---|---|"]
        return lines + [f"| {labels[e['key']]} | {e['plans_faulted']} | "
                        f"{'no' if e['met'] is False else 'not judged'} |" for e in goals["entries"]]
    metric = {k: n for k, n, _ in HELD_OUT_METRICS}
    statistic = dict(HELD_OUT_STATISTICS)
    names = [f"{statistic[s]} {metric[m]} ratio at most {f:g} x" for m, s, f in HELD_OUT_GOALS]
    lines = ["", f"## Held-out goals{on}", "",
             f"Goals of a robust plan: no held-out fault, {', '.join(names)} (the ratios above). A goal is met when "
             "the plan is better than its factor by the comparison rule, the seeds' ratios paired with the factor. "
             "The last row takes every case, seed by seed, from whichever method without a held-out fault did best "
             "there: not one plan, but how far the compared controllers reach together.", "",
             "| plan | plans with a held-out fault | " +
             " | ".join(f"{statistic[s]} {metric[m]} ≤ {f:g} x: median (seeds within / N, p)"
                        for m, s, f in HELD_OUT_GOALS)
             + " | goals met |", "|" + "---|" * (3 + len(HELD_OUT_GOALS))]
    for e in goals["entries"]:
        cells = [f"{_spread(g)} x ({g['wins']}/{g['seeds']}, p = {fmt(g['p'], 2)})" for g in e["goals"].values()]
        lines.append(f"| {_held_out_label(e['key'], labels, ratios)} | {e['plans_faulted']} | " + " | ".join(cells) +
                     f" | {fmt(e['met'])} |")
    return lines


def _write_ratios(path, ratios):
    """held_out_ratios.csv: one row per method and seed."""
    rows = []
    for key, r in ratios["methods"].items():
        for seed, faulted in enumerate(r["faulted_cases"]):
            row = {"method": key, "seed": seed, "faulted_cases": faulted}
            row.update({f"{m}_{s}": r[m][s]["per_seed"][seed]
                        for m, _, _ in HELD_OUT_METRICS for s, _ in HELD_OUT_STATISTICS})
            rows.append(row)
    write_csv(path, rows)


# ---- report --------------------------------------------------------------------------------------

def _spread(stat):
    """'median (q25-q75)'."""
    if stat["q25"] == stat["q75"]:
        return fmt(stat["median"])
    return f"{fmt(stat['median'])} ({fmt(stat['q25'])}–{fmt(stat['q75'])})"


def _joined(stats, name, count):
    return " / ".join(_spread(stats[f"{name}_{j + 1}"]) for j in range(count))


def _markdown(study):
    """results.md."""
    lines = (_methods_markdown(study) + _comparison_markdown(study) + _claims_markdown(study)
             + _bounds_markdown(study) + _held_out_markdown(study) + _ratios_markdown(study.ratios, study.labels)
             + _goals_markdown(study.goals, study.labels, study.ratios) + _moves_markdown(study)
             + _curves_markdown(study))
    first, second = SCENARIOS[study.setup.scenario]["ends"]
    lines += ["", f"The paper's first and second link ends are compared with frames {first + 1} and {second + 1} "
              "(frames that never move are left out)."]
    return "\n".join(lines) + "\n"


def _methods_markdown(study):
    setup, dof = study.setup, study.dof
    k = setup.tuning_scenarios
    moves = (f", {setup.tuning_moves} of them also on another move drawn around the scenario's (family.moves)"
             if setup.tuning_moves else "")
    tuned_on = ("the nominal scenario" if k == 1 else
                f"{k} scenarios (the nominal one and {k - 1} drawn from the default ScenarioFamily{moves}, the same "
                "for every method)")
    lines = [f"# {setup.scenario}: {len(setup.seeds)} PSO seeds x PSO {setup.budget['particles']} particles x "
             f"{setup.budget['iterations']} iterations per tuned method", "",
             f"Every tuned method is tuned on {tuned_on}.", ""]
    if setup.quick:
        lines += ["**--quick: a smoke test. This budget is far too small to compare methods; nothing below says "
                  "which method is better.**", ""]
    lines += [f"Scenario: {SCENARIOS[setup.scenario]['description']}. Each entry: median over the seeds "
              "(interquartile range q25–q75); per-joint values joint 1 / joint 2 / ...; the untuned FNN has no PSO "
              "and runs once.",
              f"Cost: the PSO's objective; every quality term is 1 for the untuned PID (its total: "
              f"{study.baseline:.3g}). Vibration: the tool position minus its 1 s local linear trend in the hold "
              "window (docs/design.md §6).",
              "",
              "| method | cost | RMS joint error [mrad] | RMS link end error [mm] | tool peak [mm] | "
              "vibration peak [mm] | vibration RMS [mm] | osc. p-p 0.5 s [mm] | drift [mm] | static error [mm] | "
              "mean abs dtau/dt [N m/s] | peak abs tau [N m] | faulted seeds | evaluations | searched parameters |",
              "|" + "---|" * 15]
    for key, rows in study.rows_by_key.items():
        s = study.stats[key]
        faulted = sum(r["faulted"] for r in rows)
        lines.append("| " + " | ".join([
            study.labels[key], _spread(s["cost"]), _joined(s, "rms_error_mrad", dof), _joined(s, "link_rms_mm", dof),
            _spread(s["tool_peak_mm"]), _spread(s["jitter_peak_mm"]), _spread(s["jitter_rms_mm"]),
            _spread(s["oscillation_pp_mm"]), _spread(s["drift_mm"]), _spread(s["static_error_mm"]),
            _joined(s, "torque_rate_mean", dof), _joined(s, "torque_peak", dof), f"{faulted}/{len(rows)}",
            fmt(s["evaluations"]["median"]), str(rows[0]["searched"])]) + " |")
    return lines


def _comparison_markdown(study):
    labels = study.labels
    others = [k for k in study.rows_by_key if k != "pso_nn"]
    lines = ["", "## PSO-NN against every baseline, paired by seed", "", COMPARISON_RULE,
             _rule_at(len(study.setup.seeds)),
             "Each cell: change of the median [%], seeds where PSO-NN is lower / N, sign test p, verdict.", "",
             "| quantity | " + " | ".join(labels[k] for k in others) + " |", "|---|" + "---|" * len(others)]
    for c in study.comparison:
        cells = [f"{fmt(v['change_percent'], 3)} % ({v['wins']}/{v['seeds']}, p = {fmt(v['p'], 2)}) {v['verdict']}"
                 for v in (c["against"][k] for k in others)]
        lines.append(f"| {c['quantity']} | " + " | ".join(cells) + " |")
    return lines


def _claims_markdown(study):
    stats = study.stats
    lines = ["", "## The paper's claims (PSO-NN against the PSO-tuned PID)", "",
             "| quantity | paper | PSO-NN: median (q25–q75) | PID: median (q25–q75) | ours (median change) | "
             "seeds lower | sign test p | verdict | claim met |", "|" + "---|" * 9]
    for c in study.comparison:
        if c["paper_percent"] is None:
            continue
        pid = c["against"]["pid"]
        lines.append(f"| {c['quantity']} | {fmt(c['paper_percent'], 4)} % | {_spread(stats['pso_nn'][c['column']])} | "
                     f"{_spread(stats['pid'][c['column']])} | {fmt(pid['change_percent'], 3)} % | "
                     f"{pid['wins']}/{pid['seeds']} | {fmt(pid['p'], 2)} | {pid['verdict']} | "
                     f"{fmt(c['paper_met'])} |")
    return lines


def _bound_counts(found, side):
    """'name (seeds/N), ...' of the decision entries on one side of their box, counted over the seeds."""
    counts = collections.Counter(n for per_seed in found for n, s in per_seed if s == side)
    return ", ".join(f"{n} ({c}/{len(found)})" for n, c in sorted(counts.items()))


def _bounds_markdown(study):
    lines = ["", "## Tuned parameters on a bound of their search box", "",
             "Counted over the seeds (within 0.1 % of the box width). A gain at its lower bound is 0: the "
             "search switched that term off; an upper bound means the box binds.", ""]
    for key, found in study.bounds.items():
        sides = (("upper", _bound_counts(found, "upper")), ("zero/lower", _bound_counts(found, "lower")))
        lines.append(f"- {study.labels[key]}: " + ("; ".join(f"{name}: {text}" for name, text in sides if text)
                                                    or "none"))
    return lines


def _held_out_rows(study, held_out, count):
    """The rows of a held-out table (set ``held_out`` of ``count`` cases): per method, plans with a fault,
    faults, and the median over the seeds of the mean tool RMS and vibration peak over the cases."""
    lines = []
    for key, rows in study.rows_by_key.items():
        s = study.stats[key]
        faulted = sum(r[f"{held_out}_faults"] > 0 for r in rows)
        total = sum(r[f"{held_out}_faults"] for r in rows)
        lines.append(f"| {study.labels[key]} | {faulted}/{len(rows)} | {total}/{count * len(rows)} | "
                     f"{_spread(s[f'{held_out}_mean_tool_rms_mm'])} | {_spread(s[f'{held_out}_mean_jitter_peak_mm'])} |")
    return lines


def _held_out_markdown(study):
    cases = study.cases
    return ["", "## Held-out robustness", "",
            f"Every plan re-simulated unchanged on {cases} perturbed scenarios outside its tuning set "
            "(psofnn.held_out_cases; per case: robustness.md, robustness.csv). Median over the seeds of the "
            "mean over the cases; faults summed over the seeds.", "",
            "| method | plans with a held-out fault | held-out faults (cases x seeds) | mean tool RMS [mm] | "
            "mean vibration peak [mm] |", "|" + "---|" * 5] + _held_out_rows(study, "held_out", cases) + \
        ["", _end_state_line(study)]


def _end_state_line(study):
    """How the held-out runs of every plan ended (cases and moves, every method and seed), each left to
    itself (Plan.robustness runs it on past its end, and a faulted one until its brake had its delay and
    1.5 s more): the joints' largest speed over the last 0.1 s and range over the last 0.5 s, and the
    largest excursion beyond a joint limit."""
    cases = [c for results in study.by_key.values() for r in results for h in ("held_out", "held_out_moves")
             for c in robustness.case_rows(r[h])]
    faulted = [c for c in cases if c["faulted"]]
    run_on = [c for c in cases if not c["faulted"] and c["run_on_fault"] != "none"]
    rest = [c for c in cases if not c["faulted"] and c["run_on_fault"] == "none"]
    moving = [c for c in rest if c["end_speed_rad_s"] > REST_SPEED]
    swinging = [c for c in rest if c["end_range_rad"] > SWING_RANGE]

    def fastest(runs):
        return f"{max(c['end_speed_rad_s'] for c in runs):.3g} rad/s" if runs else "-"

    excess = max(c["limit_excess_rad"] for c in cases)
    return (f"How the {len(cases)} held-out runs (cases and moves, every method and seed) end, each left to itself "
            f"for {RUN_ON:g} s past its end (and a faulted one until its brake has had its delay and 1.5 s): "
            f"the {len(faulted)} that fault in the run with every joint below {fastest(faulted)}; {len(run_on)} more "
            f"fault after it, below {fastest(run_on)}; of the other {len(rest)}, {len(moving)} end with a joint above "
            f"{REST_SPEED} rad/s (the fastest {fastest(moving)}) and {len(swinging)} swing through more than "
            f"{SWING_RANGE} rad over the last 0.5 s" +
            (f" (the largest {max(c['end_range_rad'] for c in swinging):.3g} rad)" if swinging else "") + "; "
            + ("every one stays inside the joint limits." if excess <= 0.0 else
               f"one leaves a joint limit by {excess:.3g} rad."))


def _moves_markdown(study):
    lines = ["", "## Held-out moves", "",
             f"Every plan's controller, unchanged, on {HELD_OUT_MOVES} other rest-to-rest moves around its own "
             "(psofnn.held_out_moves: ends within the joint limits, durations that keep a quintic within the speed, "
             "acceleration and jerk limits), each on the reference its method makes for that move (Plan.reference_for: "
             "a B-spline keeps its tuned offsets, scaled per joint by the travels; an S-curve, ZVD or quintic is made "
             "afresh); per move: robustness_moves.csv. Median over the seeds of the mean over the moves.", "",
             "| method | plans with a fault on a move | faults (moves x seeds) | mean tool RMS [mm] | "
             "mean vibration peak [mm] |", "|" + "---|" * 5] + _held_out_rows(study, "held_out_moves", HELD_OUT_MOVES)
    return (lines + _ratios_markdown(study.move_ratios, study.labels, " on other moves")
            + _goals_markdown(study.move_goals, study.labels, study.move_ratios, " on other moves"))


def _curves_markdown(study):
    curves = study.curves
    lines = ["", "## Cost against budget", "",
             f"Median best cost over the seeds after each PSO iteration: cost_vs_budget.csv. {SETTLING_RULE}", "",
             "| method | median cost at 25 % / 50 % / 100 % of the iterations | settled at iteration |",
             "|---|---|---|"]
    for key, c in curves.items():
        m, n = c["median"], len(c["median"])
        lines.append(f"| {study.labels[key]} | {fmt(m[max(0, n // 4 - 1)])} / {fmt(m[max(0, n // 2 - 1)])} / "
                     f"{fmt(m[-1])} | {c['settled_iteration']} of {n} |")
    if curves:
        lines += ["", f"Settled budget of this run: {_settled_budget(curves)} of "
                      f"{max(len(c['median']) for c in curves.values())} iterations."]
    return lines


#: A method's median best cost has settled at the first iteration from which it stays within this
#: fraction of its value at the run's last iteration.
SETTLED = 0.05
SETTLING_RULE = (f"A method's median best cost has settled at the first iteration from which it stays within "
                 f"{100 * SETTLED:g} % of its value at the run's last iteration; the run's settled budget is the "
                 "largest of these over the tuned methods (close to the run's length: the run is too short to tell).")


def _settled_budget(curves):
    """The rule of SETTLING_RULE: the largest settled iteration over the methods' curves."""
    return max(c["settled_iteration"] for c in curves.values())


def _cost_curves(histories_by_key, particles):
    """Per tuned method, the median (and q25, q75) over the seeds of the best cost after each iteration
    (a seed whose PSO stopped early keeps its last value), and the first iteration at which the median
    is within SETTLED of its final value."""
    curves = {}
    for key, histories in histories_by_key.items():
        if not histories or not histories[0]:
            continue
        length = max(len(h) for h in histories)
        padded = np.array([h + [h[-1]] * (length - len(h)) for h in histories])
        q25, median, q75 = np.percentile(padded, (25, 50, 75), axis=0)
        within = np.abs(median - median[-1]) <= SETTLED * abs(median[-1])
        outside = np.flatnonzero(~within)
        settled = int(outside[-1]) + 2 if outside.size else 1  # 1-based: the iteration after the last one outside
        curves[key] = {"evaluations": [particles * (i + 1) for i in range(length)], "median": median.tolist(),
                       "q25": q25.tolist(), "q75": q75.tolist(), "settled_iteration": settled}
    return curves


def _write_curves(path, curves):
    """cost_vs_budget.csv: one row per iteration, a curve that ended early keeping its last value."""
    length = max(len(c["median"]) for c in curves.values())
    particles = next(iter(curves.values()))["evaluations"][0]
    rows = []
    for i in range(length):
        row = {"iteration": i + 1, "evaluations": particles * (i + 1)}
        for k, c in curves.items():
            j = min(i, len(c["median"]) - 1)
            row.update({f"{k}_{s}": c[s][j] for s in ("q25", "median", "q75")})
        rows.append(row)
    write_csv(path, rows)


def _run(plan, robot, history):
    """The plan's nominal log as plain numpy arrays, with each link end's reference position."""
    log = plan.simulate()
    run = {name: np.array(getattr(log, name)) for name in ("t", "q_ref", "q", "qd", "tau", "tool", "links")}
    run["links_ref"] = np.asarray(robot.link_positions(run["q_ref"]))
    run["hold_start"] = plan.hold_start
    run["history"] = np.asarray(history)
    return run


def _median_seed(rows):
    """The index of the row with the median cost (the lower middle one for an even count)."""
    order = np.argsort([r["cost"] for r in rows], kind="stable")
    return int(order[(len(rows) - 1) // 2])


def _figures(labels, out, runs, ends):
    paths = {}
    figure = {key: os.path.join(out, name) for key, name in plots.FIGURES.items()}
    tuned = {labels[k]: r for k, r in runs.items() if _BY_KEY[k].role != "ablation"}
    pair = {labels["pid"]: runs["pid"], labels["pso_nn"]: runs["pso_nn"]}
    paths["convergence"] = plots.convergence(tuned, figure["convergence"])
    paths["angular_error"] = plots.angular_error(pair, figure["angular_error"])
    paths["end_displacement_error"] = plots.end_displacement_error(pair, figure["end_displacement_error"], links=ends)
    paths["torques"] = plots.torques(pair, figure["torques"])
    paths["velocities"] = plots.velocities(runs["pso_nn"], figure["velocities"], labels["pso_nn"])
    paths["jitter"] = plots.jitter({labels[k]: r for k, r in runs.items()}, figure["jitter"])
    return paths


# ---- the study -----------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class _Setup:
    """reproduce's arguments, checked."""
    scenario: str
    quick: bool
    budget: dict
    seeds: list
    tuning_scenarios: int
    tuning_moves: int  # of the drawn tuning scenarios, how many also make another move
    stall: dict
    keys: list  # the methods run, in the order of STUDY

    @property
    def tuned(self):
        return [k for k in self.keys if _BY_KEY[k].role != "ablation"]

    def cells(self):
        """One cell per method and seed; the untuned ablation runs once."""
        return [dict(scenario=self.scenario, key=k, seed=s, tuning_scenarios=self.tuning_scenarios,
                     tuning_moves=self.tuning_moves, **self.budget,
                     **self.stall) for k in self.keys for s in (self.seeds if k in self.tuned else self.seeds[:1])]


def _setup(quick, seeds, scenario, methods, particles, iterations, stall_iterations, stall_tolerance,
           tuning_scenarios, tuning_moves):
    """The _Setup of reproduce's arguments (ValueError naming a bad one)."""
    if scenario not in SCENARIOS:
        raise ValueError(f"scenario: unknown scenario '{scenario}' (known: {', '.join(SCENARIOS)})")
    budget = dict(QUICK_BUDGET if quick else DEFAULT_BUDGET)
    budget.update({k: v for k, v in (("particles", particles), ("iterations", iterations)) if v is not None})
    count = _counted("seeds", seeds if seeds is not None else QUICK_SEEDS if quick else DEFAULT_SEEDS)
    tuning_scenarios = _counted("tuning_scenarios", DEFAULT_TUNING_SCENARIOS if tuning_scenarios is None
                                else tuning_scenarios, ScenarioFamily.MAX_COUNT)
    if isinstance(tuning_moves, bool) or not isinstance(tuning_moves, int) or not 0 <= tuning_moves < tuning_scenarios:
        raise ValueError(f"tuning_moves: must be an integer in [0, tuning_scenarios - 1 = {tuning_scenarios - 1}], "
                         f"got {tuning_moves!r}")
    return _Setup(scenario, quick, budget, list(range(count)), tuning_scenarios, tuning_moves,
                  {"stall_iterations": stall_iterations, "stall_tolerance": stall_tolerance}, _method_keys(methods))


def _counted(name, value, largest=None):
    """value when it is an integer from 1 to largest (any when None), else a ValueError naming name."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1 or (largest and value > largest):
        bound = f"an integer in [1, {largest}]" if largest else "a positive integer"
        raise ValueError(f"{name}: must be {bound}, got {value!r}")
    return value


def _method_keys(methods):
    """The keys of STUDY to run: methods (None: all) and always pso_nn and pid."""
    keys = [m.key for m in STUDY]
    if methods is None:
        return keys
    unknown = sorted(set(methods) - set(keys))
    if unknown:
        raise ValueError(f"methods: unknown {unknown} (known: {', '.join(keys)})")
    return [k for k in keys if k in set(methods) | {"pso_nn", "pid"}]


def _announce(setup, cells, engine, echo):
    budget, tuned = setup.budget, setup.tuned
    echo(f"psofnn reproduce: {setup.scenario}, PSO seeds {setup.seeds[0]}..{setup.seeds[-1]}, budget "
         f"{budget['particles']} particles x {budget['iterations']} iterations = "
         f"{budget['particles'] * budget['iterations']} simulated evaluations per seed for each of {len(tuned)} tuned "
         f"methods ({', '.join(tuned)}), each simulating {setup.tuning_scenarios} tuning scenario(s); {len(cells)} "
         f"cells on engine '{engine}'")
    if setup.quick:
        echo("--quick: a smoke test; its budget is far too small to compare methods.")


def _collect(out, cells, results):
    """The cells' results per method in seed order, each plan written to plans/ (its text replaced by the
    file's path)."""
    by_key = collections.defaultdict(list)
    for cell, result in zip(cells, results):
        for warning in result["warnings"]:
            _log.warning("%s, seed %d: %s", cell["key"], cell["seed"], warning)
        result["path"] = _plan_path(out, cell["key"], cell["seed"])
        with open(result["path"], "w") as f:
            f.write(result.pop("plan_yaml"))
        by_key[cell["key"]].append(result)
    return by_key


def _labels(rows_by_key):
    """LABELS, where a method's plan faults on a held-out case for some seed saying so (in its rows too)."""
    labels = dict(LABELS)
    for k, rows in rows_by_key.items():
        faulted = sum(r["held_out_faults"] > 0 for r in rows)
        if faulted:
            labels[k] = f"{_BY_KEY[k].label} (FAULTS on held-out cases: {faulted} of {len(rows)} plans)"
            for r in rows:
                r["label"] = labels[k]
    return labels


@dataclasses.dataclass(frozen=True)
class _Study:
    """A study's setup, its cells' results and what its tables and summary show of them."""
    setup: _Setup
    by_key: dict  # per method, the cells' results in seed order
    rows_by_key: dict  # per method, its rows of results.csv
    labels: dict
    stats: dict
    comparison: list
    bounds: dict
    curves: dict
    ratios: dict  # None without a reference (HELD_OUT_RULE)
    goals: dict
    move_ratios: dict  # the same on the held-out moves
    move_goals: dict
    cases: int  # held-out cases of every plan
    baseline: float  # the untuned PID's total cost
    dof: int

    def median_result(self, key):
        """The result of the method's seed with the median cost."""
        return self.by_key[key][_median_seed(self.rows_by_key[key])]


def _study(setup, by_key, dof):
    """The _Study of the cells' results (by_key, as _collect returns them)."""
    rows_by_key = {k: [r["row"] for r in by_key[k]] for k in setup.keys}
    ratios = _held_out_ratios(by_key, rows_by_key)
    move_ratios = _held_out_ratios(by_key, rows_by_key, "held_out_moves")
    pid = by_key["pid"][0]
    return _Study(setup, by_key, rows_by_key, _labels(rows_by_key), stats=_statistics(rows_by_key),
                  comparison=_comparison(rows_by_key, SCENARIOS[setup.scenario]["ends"]),
                  bounds={k: [r["bounds"] for r in by_key[k]] for k in setup.tuned},
                  curves=_cost_curves({k: [r["history"] for r in by_key[k]] for k in setup.tuned},
                                      setup.budget["particles"]),
                  ratios=ratios, goals=_held_out_goals(ratios, rows_by_key), move_ratios=move_ratios,
                  move_goals=_held_out_goals(move_ratios, rows_by_key, "held_out_moves"),
                  cases=len(pid["held_out"]["cases"]),
                  baseline=pid["baseline_cost"], dof=dof)


def _write_plans_and_figures(out, study, robot):
    """plan_<method>.yaml, the plan of each method's median seed, and the figures of their runs."""
    plans, runs = {}, {}
    for k in study.setup.keys:
        chosen = study.median_result(k)
        plans[k] = os.path.join(out, f"plan_{k}.yaml")
        shutil.copyfile(chosen["path"], plans[k])
        runs[k] = _run(Plan.load(chosen["path"]), robot, chosen["history"])
    return {"plans": plans, "figures": _figures(study.labels, out, runs, SCENARIOS[study.setup.scenario]["ends"])}


def _write_tables(out, study, table, files):
    """The CSV files, robustness.md and results.md (``table``), each added to ``files``."""
    keys, by_key = study.setup.keys, study.by_key
    files["cost_vs_budget"] = os.path.join(out, "cost_vs_budget.csv")
    _write_curves(files["cost_vs_budget"], study.curves)
    for name, ratios in (("held_out_ratios", study.ratios), ("held_out_move_ratios", study.move_ratios)):
        if ratios is not None:
            files[name] = os.path.join(out, f"{name}.csv")
            _write_ratios(files[name], ratios)
    files["robustness_md"] = os.path.join(out, "robustness.md")
    _write_text(files["robustness_md"], "# Held-out robustness of every plan (the seed with the median cost)\n\n" +
                "\n".join(robustness.case_table(study.median_result(k)["held_out"], study.labels[k]) for k in keys))
    for name, held_out in (("robustness_csv", "held_out"), ("robustness_moves_csv", "held_out_moves")):
        files[name] = os.path.join(out, name.replace("_csv", ".csv"))
        write_csv(files[name], [dict(method=k, seed=r["row"]["seed"], **case) for k in keys for r in by_key[k]
                                for case in robustness.case_rows(r[held_out])])
    files["table_md"] = os.path.join(out, "results.md")
    _write_text(files["table_md"], table)
    files["table_csv"] = os.path.join(out, "results.csv")
    write_csv(files["table_csv"], [row for k in keys for row in study.rows_by_key[k]])


def _write_text(path, text):
    with open(path, "w") as f:
        f.write(text)


def _summary(study, engine, files):
    """summary.json but its wall time."""
    setup, rows_by_key = study.setup, study.rows_by_key
    return {
        "version": __version__, "scenario": setup.scenario, "seeds": setup.seeds, "budget": setup.budget,
        "quick": setup.quick, "engine": engine, "move": {k: list(v) if isinstance(v, tuple) else v
                                                         for k, v in SCENARIOS[setup.scenario]["move"].items()},
        "rule": COMPARISON_RULE, "sign_test_threshold": _sign_test_threshold(len(setup.seeds)),
        "held_out_rule": HELD_OUT_RULE,
        "methods": {k: {"label": study.labels[k], "role": _BY_KEY[k].role,
                        "median_seed": study.median_result(k)["row"]["seed"],
                        "seconds": _column(rows_by_key[k], "seconds"),
                        "evaluations": _column(rows_by_key[k], "evaluations"),
                        "pso_stop": _column(rows_by_key[k], "pso_stop"),
                        "cost": _column(rows_by_key[k], "cost"), "scenarios": study.by_key[k][0]["scenarios"],
                        "held_out_faults": _column(rows_by_key[k], "held_out_faults"),
                        "held_out_move_faults": _column(rows_by_key[k], "held_out_moves_faults"),
                        "statistics": study.stats[k]} for k in setup.keys},
        "comparison": study.comparison, "bounds": study.bounds, "held_out_ratios": study.ratios,
        "held_out_goals": study.goals, "held_out_move_ratios": study.move_ratios,
        "held_out_move_goals": study.move_goals, "cost_vs_budget": study.curves,
        "settled_budget": _settled_budget(study.curves) if study.curves else None, "stall": setup.stall,
        "tuning_scenarios": setup.tuning_scenarios, "tuning_moves": setup.tuning_moves, "files": files,
        "cpu_count": os.cpu_count(), "python": platform.python_version(),
    }


def reproduce(out="results", quick=False, seeds=None, scenario="paper3", methods=None, progress=True,
              particles=None, iterations=None, stall_iterations=0, stall_tolerance=0.0, tuning_scenarios=None,
              tuning_moves=0, engine="local", address=None, workers=None, echo=print):
    """Runs the study and writes every file into ``out``; returns the summary (also in summary.json).

    quick: QUICK_BUDGET and QUICK_SEEDS instead of DEFAULT_BUDGET and DEFAULT_SEEDS; seeds (a count
    N: PSO seeds 0..N-1), particles and iterations override either. methods: keys of STUDY (default:
    all; pso_nn and pid are always run). stall_iterations and stall_tolerance: the PSO's optional stall
    termination. tuning_scenarios: K, every tuned method's scenario family (the nominal scenario and
    K - 1 drawn from ScenarioFamily's default ranges and seed, the same set for every method; 1: the
    nominal scenario only; default DEFAULT_TUNING_SCENARIOS, --quick included). tuning_moves: M in
    [0, K - 1], the drawn scenarios that also make another move (family.moves). engine, address,
    workers: how the cells run (psofnn.engine.run_cells).
    """
    started = time.perf_counter()
    setup = _setup(quick, seeds, scenario, methods, particles, iterations, stall_iterations, stall_tolerance,
                   tuning_scenarios, tuning_moves)
    os.makedirs(os.path.join(out, "plans"), exist_ok=True)
    cells = setup.cells()
    _announce(setup, cells, engine, echo)
    results = engines.run_cells(_plan_cell, cells, engine=engine, address=address, workers=workers,
                                progress=progress, desc="plans")
    robot = _robot(scenario)
    study = _study(setup, _collect(out, cells, results), robot.dof)
    files = _write_plans_and_figures(out, study, robot)
    table = _markdown(study)
    _write_tables(out, study, table, files)
    summary = _summary(study, engine, files)
    summary["seconds"] = time.perf_counter() - started
    _log.info("study %s: %d cells in %.1f s, written to %s", scenario, len(cells), summary["seconds"], out)
    files["summary"] = os.path.join(out, "summary.json")
    with open(files["summary"], "w") as f:
        json.dump(summary, f, indent=2)
    echo(table)
    echo(f"wrote {out}/ in {summary['seconds']:.1f} s")
    return summary
