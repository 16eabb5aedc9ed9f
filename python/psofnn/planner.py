"""Planner helpers: the paper3 move, planning with a progress bar, and a planner benchmark.

The planner itself is C++ (``psofnn.Planner``, ``psofnn.PlannerOptions``, ``psofnn.Plan``); these
helpers only add what belongs to an interactive session.
"""
import time

import numpy as np

from ._core import METHODS, Planner, PlannerOptions, ScenarioFamily
from .pso import TqdmProgress

__all__ = ["PAPER3_MOVE", "METHODS", "plan_move", "options_from_dict", "measure_planner"]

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


def options_from_dict(values):
    """PlannerOptions from a plain mapping (a config file's ``options:``); nested ``scenario`` and
    ``weights`` mappings set those attributes, ``scenario.family`` a ScenarioFamily's. Unknown keys
    raise ValueError naming them."""
    values = dict(values or {})
    scenario = dict(values.pop("scenario", None) or {})
    weights = values.pop("weights", None) or {}
    options = PlannerOptions(**values)
    if "family" in scenario:
        family = scenario.pop("family") or {}
        try:
            options.scenario.family = ScenarioFamily(**family)
        except ValueError as e:
            raise ValueError(f"options.scenario.family: {e}") from e
    for target, nested, name in ((options.scenario, scenario, "scenario"), (options.weights, weights, "weights")):
        for key, value in nested.items():
            if key.startswith("_") or not hasattr(target, key):
                raise ValueError(f"options.{name}: unknown option '{key}'")
            setattr(target, key, value)
    return options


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
            plan = planner.plan(move["q_start"], move["q_goal"], move["duration"], move["hold"])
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
