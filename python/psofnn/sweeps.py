"""Studies over a grid of plans: ``psofnn sweep SPEC.yaml --out DIR`` and ``psofnn.sweep(spec, out)`` (psofnn.sweeps).

A spec (YAML, or the same mapping in Python) names the values of every axis; the grid is their product
and each cell is one plan (``Planner.plan``) plus its held-out evaluation (``Plan.robustness``)::

    robots: [paper3]                  # presets or robot files (relative to the spec)
    moves:                            # named moves (default: paper3, the paper's move)
      paper3: {q_start: [0, 0.3, -0.6], q_goal: [1.0, 0.9, -1.2], duration: 1.5, hold: 1.5}
    methods: [pso_nn, pid, zvd]       # planning methods (psofnn.METHODS, or controller+reference)
    seeds: [0, 1, 2]                  # PSO seed, also the sensor seed (disturbances: seed + 1)
    budgets:                          # named PSO budgets (default: quick, 8 x 20)
      quick: {particles: 8, iterations: 20}
    scenarios:                        # named plants to plan on: further PlannerOptions (default: nominal)
      nominal: {}
      heavy: {loop: {plant: {payload: 0.2}}}
    robustness:                       # named sets of further PlannerOptions (default: none), e.g.
      none: {}                        # the randomized family a plan is tuned over (K scenarios)
      k4: {family: {count: 4}}
    options: {weights: {jitter_peak: 1.0}}   # PlannerOptions shared by every cell
    held_out: default                 # the plan's evaluation: default (psofnn.held_out_cases), a cases
                                      # file (relative to the spec; see psofnn robustness) or none

A spec file is read as strictly as psofnn's own files (psofnn.yaml_files: YAML 1.2 values, no duplicate
keys, no tags, size limits); names must stay distinct in the cell ids, which keep letters, digits and
``-_.`` and write any other character as ``_``; seeds are 0 to ``MAX_SEED`` (a plan carries them, and
the disturbances' seed + 1, as psofnn's files do: at most 9e15); a spec of more than ``MAX_CELLS`` cells
is refused unless ``max_cells`` (``--max-cells``) allows it.

Each cell's result depends only on the spec and its seed: every cell plans on one thread, so the engine
(``local`` or ``ray``) and the worker count change no number. ``DIR`` receives:

    cells/<id>.json   one record per finished cell (a re-run with the same DIR skips these cells)
    plans/<id>.yaml   each cell's plan, a loop config for psofnn_rt
    sweep.csv         one row per cell in grid order: the axes, every nominal metric and cost term,
                      the held-out faults, mean and worst (held_out_*), the PSO's counts, then where
                      and how long it ran (TIMING_COLUMNS)
    summary.csv/.md   per group of cells that differ only in their seed: n, median and IQR of every metric
                      (psofnn.tables.quartiles)
    figures/*.png     each key metric across seeds, one box per group
    sweep.json        the spec, engine, workers, cells run and skipped, wall time, cells per minute
    .sweep.lock       held (flock) while a sweep writes to DIR: a second sweep into it is refused

Every file is written under a temporary name and renamed into place, a plan before its record, so a
record names a finished cell whose plan is complete even when the sweep is killed (a re-run then
runs only the cells without a record).
"""
import contextlib
import fcntl
import glob
import hashlib
import json
import logging
import os
import socket
import time

import numpy as np

from . import engine as engines
from . import robots
from ._core import Planner, PlannerOptions, Robot, parse_perturbations
from .planner import METHODS, PAPER3_MOVE, check_move, options_from_dict, quiet_plan
from .tables import csv_text, quartiles
from .yaml_files import load_file, read_text

_log = logging.getLogger(__name__)

__all__ = ["sweep", "load_spec", "cells_of", "run_cell", "AXES", "TIMING_COLUMNS", "KEY_METRICS", "MAX_CELLS",
           "MAX_SEED"]

#: The grid's axes in the order of a cell's id and of the tables.
AXES = ("robot", "move", "method", "budget", "scenario", "robustness", "seed")
#: Where and how long a cell ran: the only columns that differ between two runs of the same spec.
TIMING_COLUMNS = ("plan_seconds", "cell_seconds", "host", "pid")
#: Metrics drawn in the figures and listed in summary.md.
KEY_METRICS = ("cost_total", "tool_rms_mm", "jitter_peak_mm", "static_error_mm", "torque_rate_mean_mean",
               "held_out_faults", "held_out_mean_tool_rms_mm", "held_out_mean_jitter_peak_mm")

#: Most cells a spec may have unless ``max_cells`` says otherwise (a small file must not mean unbounded work).
MAX_CELLS = 10_000
#: Largest seed: a plan carries it and the disturbances' seed (seed + 1), both read back up to 9e15.
MAX_SEED = 9 * 10**15 - 1
#: The lock file a sweep holds in its output folder.
LOCK_NAME = ".sweep.lock"
_DEFAULT_BUDGETS = {"quick": {"particles": 8, "iterations": 20}}
_KNOWN_KEYS = {"robots", "moves", "methods", "seeds", "budgets", "scenarios", "robustness", "options", "held_out"}
_MOVE_KEYS = {"q_start", "q_goal", "duration", "hold"}


def load_spec(source):
    """A spec from a YAML file path or a mapping; returns ``(spec, base_dir)`` with every axis filled in
    and checked (ValueError naming the key and the value)."""
    if isinstance(source, (str, os.PathLike)):
        spec, where = load_file(source, "sweep spec"), str(source)
        spec, base_dir = {} if spec is None else spec, os.path.dirname(os.path.abspath(source))
    else:
        spec, where, base_dir = dict(source), "spec", os.getcwd()
    if not isinstance(spec, dict):
        raise ValueError(f"{where}: a sweep spec is a mapping, got {type(spec).__name__}")
    unknown = set(spec) - _KNOWN_KEYS
    if unknown:
        raise ValueError(f"{where}: unknown keys {sorted(unknown)} (known: {', '.join(sorted(_KNOWN_KEYS))})")
    filled = {
        "robots": _names(spec.get("robots", ["paper3"]), f"{where}: robots"),
        "moves": _named(spec.get("moves", {"paper3": dict(PAPER3_MOVE)}), f"{where}: moves"),
        "methods": _names(spec.get("methods"), f"{where}: methods"),
        "seeds": _seeds(spec.get("seeds", [0]), f"{where}: seeds"),
        "budgets": _named(spec.get("budgets", _DEFAULT_BUDGETS), f"{where}: budgets"),
        "scenarios": _named(spec.get("scenarios", {"nominal": {}}), f"{where}: scenarios"),
        "robustness": _named(spec.get("robustness", {"none": {}}), f"{where}: robustness"),
        "options": _mapping(spec.get("options", {}), f"{where}: options"),
        "held_out": _held_out(spec.get("held_out", "default"), base_dir, f"{where}: held_out"),
    }
    for method in filled["methods"]:
        try:
            PlannerOptions(method=method)
        except ValueError as e:
            raise ValueError(f"{where}: methods: unknown method '{method}' (the presets: {', '.join(METHODS)}, "
                             f"or controller+reference; {e})") from e
    for name, move in filled["moves"].items():
        missing, extra = _MOVE_KEYS - set(move) - {"hold"}, set(move) - _MOVE_KEYS
        if missing or extra:
            raise ValueError(f"{where}: moves.{name}: missing {sorted(missing)}, unknown {sorted(extra)} "
                             f"(a move has {', '.join(sorted(_MOVE_KEYS))})")
        check_move(move, f"{where}: moves.{name}")
    for name, budget in filled["budgets"].items():
        if set(budget) - {"particles", "iterations"}:
            raise ValueError(f"{where}: budgets.{name}: unknown keys {sorted(set(budget) - {'particles', 'iterations'})}"
                             " (a budget has particles, iterations)")
    return filled, base_dir


def _held_out(value, base_dir, where):
    """``default``, ``none`` or a cases file's text (it travels with the cells to any worker)."""
    if not isinstance(value, str):
        raise ValueError(f"{where}: default, none or a cases file, got {value!r}")
    if value in ("default", "none"):
        return value
    path = os.path.join(base_dir, value)
    if not os.path.lexists(path):
        raise ValueError(f"{where}: no cases file '{value}' (looked for {path})")
    return {"cases": read_text(path, "cases file"), "source": value}


def _mapping(value, where):
    if not isinstance(value, dict):
        raise ValueError(f"{where}: must be a mapping, got {value!r}")
    return value


def _named(value, where):
    value = _mapping(value, where)
    if not value:
        raise ValueError(f"{where}: needs at least one entry")
    for name in value:
        if isinstance(name, bool) or not isinstance(name, (str, int)):
            raise ValueError(f"{where}: a name must be a string or an integer, got {name!r}")
    _distinct_ids(list(value), where)
    return {str(name): _mapping(entry if entry is not None else {}, f"{where}.{name}") for name, entry in value.items()}


def _names(value, where):
    if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
        raise ValueError(f"{where}: must be a non-empty list of names, got {value!r}")
    if len(set(value)) != len(value):
        raise ValueError(f"{where}: repeated names in {value!r}")
    _distinct_ids(value, where)
    return value


def _distinct_ids(names, where):
    """Refuses two names that the cell ids would write alike ('a b' and 'a_b', 1 and '1')."""
    seen = {}
    for name in names:
        text = _id_text(str(name))
        if text in seen:
            raise ValueError(f"{where}: the names {seen[text]!r} and {name!r} are the same in the cell ids "
                             f"('{text}'); rename one")
        seen[text] = name


def _seeds(value, where):
    if not isinstance(value, list) or not value:
        raise ValueError(f"{where}: must be a non-empty list of integers 0 to {MAX_SEED}, got {value!r}")
    seeds = []
    for v in value:
        whole = isinstance(v, float) and v.is_integer()  # 1e3 is the integer 1000, as in psofnn's files
        if isinstance(v, bool) or not (isinstance(v, int) or whole) or not 0 <= v <= MAX_SEED:
            raise ValueError(f"{where}: must be a non-empty list of integers 0 to {MAX_SEED}, got {v!r}")
        seeds.append(int(v))
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"{where}: repeated seeds in {value!r}")
    return seeds


def _merge(base, extra):
    """``base`` with ``extra`` laid over it, nested mappings merged key by key."""
    merged = dict(base)
    for key, value in extra.items():
        merged[key] = _merge(merged[key], value) if isinstance(value, dict) and isinstance(merged.get(key), dict) \
            else value
    return merged


def _robot_source(name, base_dir):
    """A robot file's text (it travels with the cell to any worker), else a preset's name."""
    path = os.path.join(base_dir, name)
    if os.path.lexists(path) and not os.path.isdir(path):
        return {"yaml": read_text(path, "robot file")}
    robots.preset_path(name)  # unknown names fail here, before any cell runs
    return {"preset": name}


def cells_of(spec, base_dir=".", max_cells=MAX_CELLS):
    """The grid's cells in order: plain, picklable dicts that ``run_cell`` takes; ValueError when there
    are more than ``max_cells``, when a cell's options are not valid PlannerOptions, or when two cells
    would share an id."""
    count = int(np.prod([len(spec[axis]) for axis in ("robots", "moves", "methods", "seeds", "budgets", "scenarios",
                                                      "robustness")], dtype=object))
    if count > max_cells:
        raise ValueError(f"the spec has {count} cells, more than the limit of {max_cells} (allow more with "
                         f"--max-cells / max_cells)")
    cells, checked, ids = [], set(), {}
    for robot in spec["robots"]:
        source = _robot_source(robot, base_dir)
        for move, budget, scenario, robustness in (
                (m, b, s, r) for m in spec["moves"] for b in spec["budgets"] for s in spec["scenarios"]
                for r in spec["robustness"]):
            for method in spec["methods"]:
                for seed in spec["seeds"]:
                    options = _merge(spec["options"], spec["robustness"][robustness])
                    options = _merge(options, spec["scenarios"][scenario])
                    options = _merge({"threads": 1}, _merge(options, spec["budgets"][budget]))
                    loop = {"sensors": {"seed": seed}, "disturbances": {"seed": seed + 1}}
                    options = _merge(options, {"method": method, "pso_seed": seed, "loop": loop})
                    axes = {"robot": robot, "move": move, "method": method, "budget": budget, "scenario": scenario,
                            "robustness": robustness, "seed": seed}
                    cell = {"axes": axes, "robot": source, "move": dict(spec["moves"][move]), "options": options,
                            "held_out": spec["held_out"]}
                    _check_options(options, axes, checked)
                    cell["id"] = _cell_id(cell)
                    if cell["id"] in ids:
                        raise ValueError(f"cells {ids[cell['id']]} and {axes} have the same id '{cell['id']}'")
                    ids[cell["id"]] = axes
                    cells.append(cell)
    return cells


def _check_options(options, axes, checked):
    """Builds a cell's PlannerOptions once per combination of axes but the seed (a bad value fails here,
    before any cell runs, naming the cell)."""
    key = tuple(axes[axis] for axis in AXES if axis != "seed")
    if key not in checked:
        try:
            options_from_dict(options)
        except ValueError as e:
            raise ValueError(f"cell {dict(zip(AXES, key))}: {e}") from None
        checked.add(key)


def _cell_id(cell):
    """Readable axes plus a hash of everything the cell computes from, so a changed spec never reuses
    a stale result under the same names."""
    digest = hashlib.sha256(json.dumps({k: cell[k] for k in ("robot", "move", "options", "held_out")}, sort_keys=True)
                            .encode()).hexdigest()[:10]
    return _id_text("-".join(str(cell["axes"][axis]) for axis in AXES)) + "-" + digest


def _id_text(text):
    """``text`` as the cell ids write it: letters, digits and -_. kept, any other character _."""
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in text)


def _flat(prefix, values):
    """Scalars as they are, vectors as name_1..name_n plus their mean (name_mean)."""
    row = {}
    for key, value in values.items():
        array = np.asarray(value)
        if array.ndim == 0:
            row[f"{prefix}{key}"] = value.item() if hasattr(value, "item") else value
        else:
            for j, v in enumerate(array.tolist()):
                row[f"{prefix}{key}_{j + 1}"] = v
            row[f"{prefix}{key}_mean"] = float(np.mean(array))
    return row


def run_cell(cell):
    """Plans one cell and evaluates the plan; returns its row (``plan_yaml``: the plan's loop config)."""
    started = time.perf_counter()
    source = cell["robot"]
    robot = Robot.from_yaml_string(source["yaml"]) if "yaml" in source else Robot.from_yaml(
        robots.preset_path(source["preset"]))
    move = dict(cell["move"])
    planner = Planner(robot, options_from_dict(cell["options"]))
    plan = quiet_plan(planner, move["q_start"], move["q_goal"], move["duration"], move.get("hold", 0.0))
    row = {"id": cell["id"], **cell["axes"]}
    row.update(_flat("cost_", plan.cost.to_dict()))
    row.update(_flat("", plan.metrics.to_dict()))
    row.update(_held_out_columns(plan, cell["held_out"]))
    row.update(evaluations=plan.evaluations, iterations=plan.iterations,
               converged_iteration=plan.converged_iteration, stopped_early=plan.stopped_early,
               warnings=" | ".join(plan.warnings))
    row.update(plan_seconds=plan.seconds, cell_seconds=time.perf_counter() - started, host=socket.gethostname(),
               pid=os.getpid())
    row["plan_yaml"] = plan.to_yaml()
    return row


def _held_out_columns(plan, held_out):
    if held_out == "none":
        return {}
    cases = None if held_out == "default" else parse_perturbations(held_out["cases"], plan.robot.dof,
                                                                    held_out["source"])
    report = plan.robustness(cases).to_dict()
    columns = {"held_out_cases": len(report["cases"]), "held_out_faults": report["faults"]}
    columns.update(_flat("held_out_mean_", report["mean"]))
    columns.update(_flat("held_out_worst_", report["worst"]))
    return columns


def sweep(spec, out, *, engine="local", address=None, workers=None, progress=True, echo=print,
          max_cells=MAX_CELLS):
    """Runs every cell of ``spec`` (a YAML path or a mapping) not yet finished in ``out``, then writes the
    tables, figures and sweep.json (see the module's docstring); returns the rows in grid order."""
    started = time.perf_counter()
    spec, base_dir = load_spec(spec)
    cells = cells_of(spec, base_dir, max_cells)
    os.makedirs(out, exist_ok=True)
    with _locked(out):
        return _sweep_cells(spec, cells, out, started, engine, address, workers, progress, echo)


@contextlib.contextmanager
def _locked(out):
    """Holds the folder's lock (RuntimeError when another sweep holds it); temporary files a killed
    sweep left behind are removed once it is ours."""
    path = os.path.join(out, LOCK_NAME)
    fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise RuntimeError(f"{out}: another sweep is writing to this folder (it holds {path}); wait for it to "
                               "end or choose another --out") from None
        for stale in glob.glob(os.path.join(glob.escape(out), "*", "*.tmp")):
            os.remove(stale)
        yield
    finally:
        os.close(fd)


def _sweep_cells(spec, cells, out, started, engine, address, workers, progress, echo):
    for folder in ("cells", "plans", "figures"):
        os.makedirs(os.path.join(out, folder), exist_ok=True)
    todo = [c for c in cells if not os.path.isfile(_record_path(out, c))]
    echo(f"psofnn sweep: {len(cells)} cells, {len(cells) - len(todo)} already in {out}, running {len(todo)} "
         f"on engine {engine} ({workers or 'all'} workers)")
    for i, row in engines.iter_cells(run_cell, todo, engine=engine, address=address, workers=workers,
                                     progress=progress, desc="sweep"):
        if row["warnings"]:
            _log.warning("cell %s: %s", row["id"], row["warnings"])
        _keep(out, todo[i], row)
    ran = time.perf_counter() - started
    rows = [_load_record(out, c) for c in cells]
    files = _write_results(out, rows)
    info = {"spec": spec, "engine": engine, "address": address, "workers": workers or (
        engines.default_workers() if engine == "local" else None), "cells": len(cells), "ran": len(todo),
        "skipped": len(cells) - len(todo), "seconds": ran,
        "cells_per_minute": 60.0 * len(todo) / ran if todo else None, "files": files}
    _write(os.path.join(out, "sweep.json"), json.dumps(info, indent=2))
    echo(f"wrote {out}/ ({len(todo)} cells in {ran:.1f} s)")
    return rows


def _record_path(out, cell):
    return os.path.join(out, "cells", f"{cell['id']}.json")


def _keep(out, cell, row):
    """Writes the plan, then the record (each whole or not at all: a record exists only for a finished
    cell whose plan is complete)."""
    row = dict(row)
    _write(os.path.join(out, "plans", f"{cell['id']}.yaml"), row.pop("plan_yaml"))
    _write(_record_path(out, cell), json.dumps(row))


def _write(path, text):
    """Writes ``text`` to a temporary file beside ``path``, then renames it to ``path``."""
    temporary = f"{path}.{os.getpid()}.tmp"
    with open(temporary, "w", newline="") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(temporary, path)


def _load_record(out, cell):
    with open(_record_path(out, cell)) as f:
        return json.load(f)


def _numeric(rows):
    """The columns that hold a number (not bool) in every row, in the table's order."""
    return [k for k in rows[0] if k not in AXES and k not in TIMING_COLUMNS and all(
        isinstance(r.get(k), (int, float)) and not isinstance(r.get(k), bool) for r in rows)]


def _groups(rows):
    groups = {}
    for row in rows:
        groups.setdefault(tuple(row[a] for a in AXES if a != "seed"), []).append(row)
    return groups


def _write_results(out, rows):
    files = {"table": os.path.join(out, "sweep.csv"), "summary_csv": os.path.join(out, "summary.csv"),
             "summary_md": os.path.join(out, "summary.md")}
    columns = list(rows[0])
    for row in rows:  # a robot with more joints adds columns
        columns += [k for k in row if k not in columns]
    ordered = [c for c in columns if c not in TIMING_COLUMNS] + list(TIMING_COLUMNS)
    _write(files["table"], csv_text(rows, ordered, restval=""))
    metrics, groups = _numeric(rows), _groups(rows)
    summary = []
    for key, members in groups.items():
        entry = dict(zip([a for a in AXES if a != "seed"], key))
        entry["n"] = len(members)
        for metric in metrics:
            q25, median, q75 = quartiles([r[metric] for r in members])
            entry[f"{metric}_median"], entry[f"{metric}_iqr"] = median, 0.0 if q75 == q25 else q75 - q25
        summary.append(entry)
    _write(files["summary_csv"], csv_text(summary))
    _write(files["summary_md"], _summary_markdown(summary, [m for m in KEY_METRICS if m in metrics]))
    files["figures"] = _figures(out, groups, [m for m in KEY_METRICS if m in metrics])
    return files


def _summary_markdown(summary, metrics):
    axes = [a for a in AXES if a != "seed"]
    lines = ["# Sweep summary: median [IQR] over the seeds of each group", "",
             "| " + " | ".join(axes + ["n"] + metrics) + " |", "|" + "---|" * (len(axes) + 1 + len(metrics))]
    for entry in summary:
        cells = [str(entry[a]) for a in axes] + [str(entry["n"])]
        cells += [f"{entry[f'{m}_median']:.4g} [{entry[f'{m}_iqr']:.3g}]" for m in metrics]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _figures(out, groups, metrics):
    """One figure per metric: a box per group over its seeds, labelled by the axes that vary."""
    from . import plots  # matplotlib on the Agg backend

    keys = list(groups)
    varying = [i for i in range(len(keys[0])) if len({k[i] for k in keys}) > 1] or [2]  # else: the method
    labels = [" / ".join(str(k[i]) for i in varying) for k in keys]
    paths = {}
    for metric in metrics:
        fig, ax = plots.plt.subplots(figsize=(max(5.0, 0.9 * len(keys) + 2.0), 4.0))
        ax.boxplot([[r[metric] for r in members] for members in groups.values()], showmeans=False)
        ax.set_xticks(range(1, len(keys) + 1), labels, rotation=30, ha="right")
        ax.set_ylabel(metric)
        ax.set_title(f"{metric} over the seeds of each group")
        ax.grid(True, axis="y", alpha=0.3)
        paths[metric] = plots._save(fig, os.path.join(out, "figures", f"{metric}.png"))
    return paths
