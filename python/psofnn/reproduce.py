"""The paper's section 5 experiment (docs/design.md §5), seeded, in one call.

Every method plans the same move in the same scenario through ``psofnn.Planner``; the tuned ones
share one PSO budget. Writes the figures (``plots.FIGURES``), ``results.md`` and ``results.csv``
(one row per method, every docs/design.md §6 metric), one loop config per method for psofnn_rt
(``plan_<method>.yaml``), the held-out robustness of every plan (``robustness.md``, ``robustness.csv``:
each plan re-simulated unchanged on ``psofnn.held_out_cases``) and ``summary.json`` (times, budgets,
seeds). A plan that faults on a held-out case says so in its label, in every table.

Reference frames: in the paper3 model link 1 is the vertical column of the yaw joint, so the origin of
frame 1 never moves and its end displacement error is zero by construction. The paper's "end of the
first and second joints" are therefore compared with the ends of links 2 and 3 (the elbow and the tool).
"""
import csv
import json
import os
import platform
import time

import numpy as np

from . import plots, robots, robustness
from ._core import Planner, PlannerOptions, __version__
from .planner import METHODS, PAPER3_MOVE, plan_move

__all__ = ["QUICK_BUDGET", "FULL_BUDGET", "PAPER", "LABELS", "reproduce"]

#: The paper's PSO budget (1,500 iterations) with 30 particles (docs/design.md §5).
FULL_BUDGET = {"particles": 30, "iterations": 1500}
#: What `--quick` runs: small enough for 15 s on two cores.
QUICK_BUDGET = {"particles": 8, "iterations": 20}

#: The paper's reductions of PSO-NN against PID [%].
PAPER = {"angular_joint1": -38.79, "angular_joint2": -30.48, "end_first": -41.34, "end_second": -35.42}

LABELS = {
    "pso_nn": "PSO-NN",
    "pid": "PID (PSO-tuned)",
    "computed_torque": "computed torque (PSO-tuned)",
    "fnn": "FNN (no PSO)",
    "quintic": "quintic + PID",
    "scurve": "S-curve + PID",
    "zvd": "ZVD quintic + PID",
}

# Index of the link frames compared with the paper's "first" and "second" link ends (0-based).
FIRST_END, SECOND_END = 1, 2


def _plan_all(robot, budget, seed, threads, progress, stall):
    plans = {}
    for method in METHODS:
        if method == "quintic":
            plans[method] = plans["pid"]  # the quintic variant is exactly the tuned PID on the quintic
            continue
        options = PlannerOptions(method=method, particles=budget["particles"], iterations=budget["iterations"],
                                 pso_seed=seed, threads=threads, **stall)
        options.scenario.seed = seed
        plans[method] = plan_move(Planner(robot, options), **PAPER3_MOVE, progress=progress, desc=LABELS[method])
    return plans


def _run(plan, robot):
    """The plan's nominal log as plain numpy arrays, with each link end's reference position."""
    log = plan.simulate()
    run = {name: np.array(getattr(log, name)) for name in ("t", "q_ref", "q", "qd", "tau", "tool", "links")}
    run["links_ref"] = np.asarray(robot.link_positions(run["q_ref"]))
    run["hold_start"] = plan.hold_start
    run["history"] = np.asarray(plan.history)
    return run


def _per_joint(values, scale=1.0):
    return [float(scale * v) for v in values]


def _row(method, plan):
    m = plan.metrics
    row = {"method": method, "label": LABELS[method], "cost": plan.cost["total"]}
    per_joint = {"rms_error_mrad": (m["rms_error"], 1e3), "peak_error_mrad": (m["peak_error"], 1e3),
                 "link_rms_mm": (m["link_rms_mm"], 1.0), "link_peak_mm": (m["link_peak_mm"], 1.0),
                 "torque_rate_mean": (m["torque_rate_mean"], 1.0), "torque_peak": (m["torque_peak"], 1.0)}
    for name, (values, scale) in per_joint.items():
        for j, value in enumerate(_per_joint(values, scale)):
            row[f"{name}_{j + 1}"] = value
    for name in ("tool_rms_mm", "tool_peak_mm", "jitter_peak_mm", "jitter_rms_mm", "static_error_mm"):
        row[name] = float(m[name])
    row["settled"] = bool(m["settled"])
    row["settling_time_s"] = float(m["settling_time"])
    row.update(evaluations=plan.evaluations, iterations=plan.iterations, converged_iteration=plan.converged_iteration,
               pso_stop=plan.pso_stop if plan.iterations else "no PSO", seconds=plan.seconds)
    return row


def _change(ours, reference):
    return 100.0 * (ours - reference) / reference


def _comparison(plans):
    """Our figures beside the paper's, and the goals of the issue, with whether each is met."""
    nn, pid, fnn = plans["pso_nn"].metrics, plans["pid"].metrics, plans["fnn"].metrics
    rows = []
    for key, name, ours, goal in (
            ("angular_joint1", "RMS angular error, joint 1", _change(nn["rms_error"][0], pid["rms_error"][0]), -50.0),
            ("angular_joint2", "RMS angular error, joint 2", _change(nn["rms_error"][1], pid["rms_error"][1]), -50.0),
            ("end_first", "RMS end displacement error, first moving link (frame 2)",
             _change(nn["link_rms_mm"][FIRST_END], pid["link_rms_mm"][FIRST_END]), PAPER["end_first"]),
            ("end_second", "RMS end displacement error, second moving link (frame 3, tool)",
             _change(nn["link_rms_mm"][SECOND_END], pid["link_rms_mm"][SECOND_END]), PAPER["end_second"])):
        rows.append({"quantity": name, "paper_percent": PAPER[key], "ours_percent": ours, "goal_percent": goal,
                     "met": bool(ours <= goal)})
    jitter = 100.0 * nn["jitter_peak_mm"] / plans["quintic"].metrics["jitter_peak_mm"]
    rows.append({"quantity": "peak residual tool jitter, % of PID on the quintic", "paper_percent": None,
                 "ours_percent": jitter, "goal_percent": 20.0, "met": bool(jitter <= 20.0)})
    smooth = 100.0 * float(np.mean(nn["torque_rate_mean"])) / float(np.mean(fnn["torque_rate_mean"]))
    rows.append({"quantity": "mean torque rate, % of the FNN without PSO", "paper_percent": None,
                 "ours_percent": smooth, "goal_percent": 100.0, "met": bool(smooth < 100.0)})
    return rows


#: The PID-tracked variants PSO-NN is compared with on the held-out set (those that were planned).
PID_VARIANTS = ("pid", "scurve", "zvd")


def _held_out(plans):
    """Each plan re-simulated on the held-out set (quintic is the PID's own plan: not run twice)."""
    reports = {m: plans[m].robustness() for m in METHODS if m != "quintic"}
    reports["quintic"] = reports["pid"]
    return reports


def _robust_comparison(reports):
    """The held-out goals: no fault for PSO-NN and the PID variants; PSO-NN's mean tool RMS at most 0.8 x
    the best PID variant's and its mean peak jitter at most that variant's."""
    variants = {m: reports[m] for m in PID_VARIANTS if m in reports}
    best = min(variants, key=lambda m: variants[m]["mean"]["tool_rms_mm"])
    nn, pid = reports["pso_nn"]["mean"], variants[best]["mean"]
    rms = 100.0 * nn["tool_rms_mm"] / pid["tool_rms_mm"]
    jitter = 100.0 * nn["jitter_peak_mm"] / pid["jitter_peak_mm"]
    faults = {m: r["faults"] for m, r in reports.items() if m != "quintic"}
    judged = faults["pso_nn"] + sum(faults[m] for m in variants)
    cases = len(reports["pso_nn"]["cases"])
    return [
        {"quantity": f"held-out mean tool RMS error, % of the best PID variant ({LABELS[best]})",
         "paper_percent": None, "ours_percent": rms, "goal_percent": 80.0, "met": bool(rms <= 80.0)},
        {"quantity": f"held-out mean peak residual jitter, % of the same ({LABELS[best]})",
         "paper_percent": None, "ours_percent": jitter, "goal_percent": 100.0, "met": bool(jitter <= 100.0)},
        {"quantity": "held-out runs that fault, PSO-NN and the PID variants (" +
                     ", ".join(f"{LABELS[m]} {n}" for m, n in faults.items()) + " of " + str(cases) + ")",
         "paper_percent": None, "ours_percent": 100.0 * judged / (cases * (1 + len(variants))),
         "goal_percent": 0.0, "met": judged == 0},
    ]


def _robustness_markdown(reports, cases):
    lines = ["## Held-out robustness", "",
             f"Every plan re-simulated unchanged on {cases} perturbed scenarios outside its tuning set "
             "(psofnn.held_out_cases; README: robustness). Mean and worst over the cases.", "",
             "| method | held-out faults | mean tool RMS [mm] | worst tool RMS [mm] | mean jitter peak [mm] | "
             "worst jitter peak [mm] | mean static error [mm] |", "|" + "---|" * 7]
    for method, report in reports.items():
        mean, worst = report["mean"], report["worst"]
        faults = f"**{report['faults']}**" if report["faults"] else "0"
        lines.append(f"| {LABELS[method]} | {faults} | {_fmt(mean['tool_rms_mm'])} | {_fmt(worst['tool_rms_mm'])} | "
                     f"{_fmt(mean['jitter_peak_mm'])} | {_fmt(worst['jitter_peak_mm'])} | "
                     f"{_fmt(mean['static_error_mm'])} |")
    return "\n".join(lines) + "\n"


def _fmt(value, digits=3):
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return "inf" if np.isinf(value) else f"{value:.{digits}g}"
    return str(value)


def _joined(row, name, count):
    return " / ".join(_fmt(row[f"{name}_{j + 1}"]) for j in range(count))


def _stop(row):
    """Why and when a method's PSO ended: 'iterations at 40', 'stall at 23' or 'no PSO'."""
    return row["pso_stop"] if row["pso_stop"] == "no PSO" else f"{row['pso_stop']} at {row['iterations']}"


def _markdown(rows, comparison, dof, budget, seed, baseline):
    lines = [f"# paper3 reproduction (seed {seed}, PSO {budget['particles']} particles x {budget['iterations']} "
             "iterations per tuned method)", "",
             "Per-joint and per-link values are listed joint 1 / joint 2 / joint 3. Cost: the PSO's objective, in which",
             f"every quality term is 1 for the untuned PID (its total cost: {baseline:.3g}).", "",
             "| method | cost | RMS joint error [mrad] | peak joint error [mrad] | RMS link end error [mm] | "
             "peak link end error [mm] | tool RMS [mm] | tool peak [mm] | jitter peak [mm] | jitter RMS [mm] | "
             "static tool error [mm] | settling [s] | mean abs dtau/dt [N m/s] | peak abs tau [N m] | evaluations | "
             "PSO stop |",
             "|" + "---|" * 16]
    for r in rows:
        settling = _fmt(r["settling_time_s"]) if r["settled"] else "not settled"
        lines.append("| " + " | ".join([
            r["label"], _fmt(r["cost"]), _joined(r, "rms_error_mrad", dof), _joined(r, "peak_error_mrad", dof),
            _joined(r, "link_rms_mm", dof), _joined(r, "link_peak_mm", dof), _fmt(r["tool_rms_mm"]),
            _fmt(r["tool_peak_mm"]), _fmt(r["jitter_peak_mm"]), _fmt(r["jitter_rms_mm"]), _fmt(r["static_error_mm"]),
            settling, _joined(r, "torque_rate_mean", dof), _joined(r, "torque_peak", dof), str(r["evaluations"]),
            _stop(r)]) + " |")
    lines += ["", "## PSO-NN against the PSO-tuned PID, beside the paper", "",
              "| quantity | paper | ours | goal | met |", "|---|---|---|---|---|"]
    for c in comparison:
        lines.append(f"| {c['quantity']} | {_fmt(c['paper_percent'], 4)} % | {_fmt(c['ours_percent'], 4)} % | "
                     f"<= {_fmt(c['goal_percent'], 4)} % | {_fmt(c['met'])} |")
    lines += ["", "Frame 1 sits on the yaw axis (link 1 is the base column), so its end never moves; the paper's",
              "first and second link ends are compared with frames 2 and 3."]
    return "\n".join(lines) + "\n"


def _write_csv(path, rows):
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def _figures(out, runs):
    paths = {}
    figure = {key: os.path.join(out, name) for key, name in plots.FIGURES.items()}
    tuned = {LABELS[m]: runs[m] for m in ("pso_nn", "pid", "computed_torque", "scurve", "zvd")}
    pair = {LABELS["pid"]: runs["pid"], LABELS["pso_nn"]: runs["pso_nn"]}
    paths["convergence"] = plots.convergence(tuned, figure["convergence"])
    paths["angular_error"] = plots.angular_error(pair, figure["angular_error"])
    paths["end_displacement_error"] = plots.end_displacement_error(pair, figure["end_displacement_error"],
                                                                   links=(FIRST_END, SECOND_END))
    paths["torques"] = plots.torques({LABELS["fnn"]: runs["fnn"], LABELS["pso_nn"]: runs["pso_nn"]}, figure["torques"])
    paths["velocities"] = plots.velocities(runs["pso_nn"], figure["velocities"], LABELS["pso_nn"])
    everyone = {LABELS[m]: runs[m] for m in METHODS if m != "quintic"}  # quintic: the PID's own run
    paths["jitter"] = plots.jitter(everyone, figure["jitter"])
    return paths


def reproduce(out="results", quick=False, seed=0, threads=0, progress=True, particles=None, iterations=None,
              stall_iterations=0, stall_tolerance=0.0, echo=print):
    """Runs the experiment and writes every file into ``out``; returns the summary (also in summary.json).

    quick: QUICK_BUDGET instead of FULL_BUDGET; particles/iterations override either. stall_iterations
    and stall_tolerance: the PSO's optional stall termination (off by default); the table and the
    summary report per method why and after how many iterations its PSO ended.
    """
    started = time.perf_counter()
    budget = dict(QUICK_BUDGET if quick else FULL_BUDGET)
    budget.update({k: v for k, v in (("particles", particles), ("iterations", iterations)) if v is not None})
    os.makedirs(out, exist_ok=True)
    robot = robots.paper3()
    tuned = [m for m in METHODS if m not in ("fnn", "quintic")]
    echo(f"psofnn reproduce: paper3, seed {seed}, PSO budget {budget['particles']} particles x "
         f"{budget['iterations']} iterations = {budget['particles'] * budget['iterations']} simulated moves for each "
         f"of {len(tuned)} tuned methods ({', '.join(tuned)}), threads {threads or 'default'}")
    stall = {"stall_iterations": stall_iterations, "stall_tolerance": stall_tolerance}
    plans = _plan_all(robot, budget, seed, threads, progress, stall)
    runs = {m: _run(plans[m], robot) for m in METHODS}
    reports = _held_out(plans)
    rows = [_row(m, plans[m]) for m in METHODS]
    for row in rows:
        faults = row["held_out_faults"] = reports[row["method"]]["faults"]
        if faults:
            row["label"] += f" (FAULTS on {faults} held-out cases)"
    comparison = _comparison(plans) + _robust_comparison(reports)
    files = {"figures": _figures(out, runs)}
    files["table_md"] = os.path.join(out, "results.md")
    table = _markdown(rows, comparison, robot.dof, budget, seed, plans["pid"].baseline_cost["total"])
    distinct = {m: r for m, r in reports.items() if m != "quintic"}
    table += "\n" + _robustness_markdown(distinct, len(reports["pid"]["cases"]))
    with open(files["table_md"], "w") as f:
        f.write(table)
    files["robustness_md"] = os.path.join(out, "robustness.md")
    with open(files["robustness_md"], "w") as f:
        f.write("# Held-out robustness of every plan\n\n" + "\n".join(
            robustness.case_table(r, LABELS[m]) for m, r in distinct.items()))
    files["robustness_csv"] = os.path.join(out, "robustness.csv")
    robustness.write_csv(files["robustness_csv"], [dict(method=m, **row) for m, r in distinct.items()
                                                   for row in robustness.case_rows(r)])
    files["table_csv"] = os.path.join(out, "results.csv")
    _write_csv(files["table_csv"], rows)
    files["plans"] = {}
    for method in METHODS:
        files["plans"][method] = os.path.join(out, f"plan_{method}.yaml")
        plans[method].save(files["plans"][method])
    summary = {
        "version": __version__, "seed": seed, "budget": budget, "threads": threads, "quick": quick,
        "move": {k: list(v) if isinstance(v, tuple) else v for k, v in PAPER3_MOVE.items()},
        "methods": {m: {"seconds": plans[m].seconds, "evaluations": plans[m].evaluations,
                        "iterations": plans[m].iterations, "converged_iteration": plans[m].converged_iteration,
                        "stopped_early": plans[m].stopped_early, "pso_stop": rows[i]["pso_stop"],
                        "cost": plans[m].cost["total"], "scenarios": len(plans[m].scenarios)}
                    for i, m in enumerate(METHODS)},
        "stall": stall,
        "held_out": {m: robustness.summary_row(m, r) for m, r in distinct.items()},
        "comparison": comparison, "files": files, "cpu_count": os.cpu_count(), "python": platform.python_version(),
    }
    summary["seconds"] = time.perf_counter() - started
    files["summary"] = os.path.join(out, "summary.json")
    with open(files["summary"], "w") as f:
        json.dump(summary, f, indent=2)
    echo(table)
    echo(f"wrote {out}/ in {summary['seconds']:.1f} s")
    return summary
