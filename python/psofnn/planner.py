"""Planner helpers: the paper3 move, planning with a progress bar, and a planner benchmark.

The planner itself is C++ (``psofnn.Planner``, ``psofnn.PlannerOptions``, ``psofnn.Plan``); these
helpers only add what belongs to an interactive session.
"""
import time
import warnings

import numpy as np

from ._core import METHODS, Planner, PlannerOptions, PlanWarning
from .pso import TqdmProgress

__all__ = ["PAPER3_MOVE", "METHODS", "plan_move", "quiet_plan", "options_from_dict", "check_move", "measure_planner"]

#: The move of docs/design.md §5: q0 -> qf [rad] in 1.5 s, then a 1.5 s hold.
PAPER3_MOVE = {"q_start": (0.0, 0.3, -0.6), "q_goal": (1.0, 0.9, -1.2), "duration": 1.5, "hold": 1.5}

def plan_move(planner, q_start, q_goal, duration, hold, progress=True, desc=None):
    """``planner.plan`` with a tqdm bar over the PSO iterations (``progress=False``: no bar).

    Ctrl-C stops the search and returns the best plan so far (``plan.stopped_early``).
    """
    if not progress:
        return planner.plan(q_start, q_goal, duration, hold)
    options = planner.options
    label = desc or options.method
    with TqdmProgress(options.iterations, desc=label, leave=False) as bar:
        return planner.plan(q_start, q_goal, duration, hold, progress=bar)


def quiet_plan(planner, q_start, q_goal, duration, hold):
    """``planner.plan`` without issuing its PlanWarnings: a batch of plans records ``plan.warnings``
    in its results instead of printing one line per plan."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlanWarning)
        return planner.plan(q_start, q_goal, duration, hold)


def options_from_dict(values):
    """PlannerOptions from a plain mapping (a config file's ``options:``). A nested mapping changes the
    nested options in place, keeping the defaults it does not name: ``loop: {plant: {payload: 0.1},
    sensors: {seed: 3}}``, ``weights: {...}``, ``family: {count: 4}``. Unknown keys raise ValueError
    naming their path."""
    values = dict(values or {})
    for key in values:
        if not isinstance(key, str):
            raise ValueError(f"options: unknown option {key!r}")
    nested = {k: values.pop(k) for k in list(values) if isinstance(values[k], dict)}
    try:
        options = PlannerOptions(**values)
    except TypeError:  # a value of the wrong type: find and name it
        for key, value in values.items():
            _typed(lambda: PlannerOptions(**{key: value}), f"options.{key}", value)
        raise
    _set_nested(options, nested, "options")
    return options


def _typed(set_value, path, value):
    """``set_value()``; a TypeError (a value of the wrong type) becomes a ValueError naming path and value."""
    try:
        set_value()
    except TypeError as e:
        raise ValueError(f"{path}: {value!r} has the wrong type ({str(e).splitlines()[0]})") from None


def _set_nested(target, values, path):
    """Sets each key of ``values`` on ``target``; a mapping for an options object recurses into it."""
    for key, value in values.items():
        if not isinstance(key, str) or key.startswith("_") or not hasattr(target, key):
            raise ValueError(f"{path}: unknown option {key!r}" if not isinstance(key, str) else
                             f"{path}: unknown option '{key}'")
        if isinstance(value, dict) and not isinstance(getattr(target, key), dict):
            _set_nested(getattr(target, key), value, f"{path}.{key}")
        else:
            _typed(lambda: setattr(target, key, value), f"{path}.{key}", value)


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def check_move(move, where):
    """Refuses a move mapping whose joint lists, pose or times are not numbers (ValueError naming the key)."""
    for key, value in move.items():
        if key == "goal_pose":
            ok, what = isinstance(value, list) and all(
                isinstance(row, list) and all(map(_is_number, row)) for row in value), "rows of numbers"
        elif key in ("q_start", "q_goal"):
            ok, what = isinstance(value, (list, tuple)) and bool(value) and all(map(_is_number, value)), "a list of numbers"
        else:
            ok, what = _is_number(value), "a number"
        if not ok:
            raise ValueError(f"{where}.{key}: must be {what}, got {value!r}")


def measure_planner(robot, method="pso_nn", particles=8, iterations=4, threads=(1, 2), repeats=3, move=None):
    """Times ``Planner.plan`` on a small budget for each thread count (median of ``repeats``) and a
    plan's simulation; returns a dict of medians [s], evaluations per second and step time [us]."""
    move = dict(move or PAPER3_MOVE)
    results = {"method": method, "particles": particles, "iterations": iterations, "threads": {}}
    plan = None
    for count in threads:
        planner = Planner(robot, method=method, particles=particles, iterations=iterations, threads=count)
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            plan = quiet_plan(planner, move["q_start"], move["q_goal"], move["duration"], move["hold"])
            times.append(time.perf_counter() - start)
        median = float(np.median(times))
        results["threads"][count] = {"median_s": median, "evaluations_per_s": plan.evaluations / median}
    sims = []
    for _ in range(repeats):
        start = time.perf_counter()
        plan.simulate()
        sims.append(time.perf_counter() - start)
    results["simulate_median_s"] = float(np.median(sims))
    results["step_us"] = 1e6 * results["simulate_median_s"] / plan.steps
    return results
