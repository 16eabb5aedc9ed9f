"""AdaptivePso against pyswarms' GlobalBestPSO and CMA-ES at equal budgets: 30-D sphere,
Rosenbrock, Rastrigin and Ackley, 30 particles, 30 x 1,500 evaluations, several seeds.

Reports the median best value and the evaluations per second of whole runs (optimizer overhead
included): ours with the built-in C++ objectives on 1 and 2 OpenMP threads, pyswarms and CMA-ES
with numpy objectives (pyswarms' own). Ours runs with the library defaults (c1 = c2 = 2,
w 0.9 -> 0.4, velocity clamp 0.2, clamped bounds), with pyswarms' boundary treatment (periodic, no
velocity clamp), and with pyswarms' exact settings (the same algorithm: a check on both speed and
quality). pyswarms and cma are optional (`pip install pyswarms cma`); missing ones are left out.
Prints a markdown table and writes the numbers as JSON.
"""
import argparse
import json
import logging
import os
import statistics
import time

import numpy as np

import psofnn as pf

DIMENSION = 30
PARTICLES = 30
# Ackley's box is pyswarms' [-32, 32] (its ackley rejects points outside).
INF = float("inf")
PYSWARMS_SETTINGS = {"w_max": 0.729, "w_min": 0.729, "c1": 1.49445, "c2": 1.49445}
OURS = [(f"psofnn {rule}", {"inertia": rule}) for rule in ("paper", "adaptive", "linear")]
OURS += [(f"psofnn {rule}, periodic, no clamp", {"inertia": rule, "bounds": "periodic", "velocity_clamp": INF})
         for rule in ("paper", "adaptive", "linear")]
OURS += [("psofnn, pyswarms' settings", dict(inertia="linear", bounds="periodic", velocity_clamp=INF,
                                             **PYSWARMS_SETTINGS))]
DOMAINS = {"sphere": (-5.12, 5.12), "rosenbrock": (-5.0, 10.0), "rastrigin": (-5.12, 5.12), "ackley": (-32.0, 32.0)}


def numpy_objectives():
    """The same four functions as batch numpy callables (k x d -> k)."""
    def sphere(x):
        return np.sum(x ** 2, axis=1)

    def rosenbrock(x):
        return np.sum(100.0 * (x[:, 1:] - x[:, :-1] ** 2) ** 2 + (1.0 - x[:, :-1]) ** 2, axis=1)

    def rastrigin(x):
        return 10.0 * x.shape[1] + np.sum(x ** 2 - 10.0 * np.cos(2.0 * np.pi * x), axis=1)

    def ackley(x):
        d = x.shape[1]
        return (-20.0 * np.exp(-0.2 * np.sqrt(np.sum(x ** 2, axis=1) / d))
                - np.exp(np.sum(np.cos(2.0 * np.pi * x), axis=1) / d) + 20.0 + np.e)

    return {"sphere": sphere, "rosenbrock": rosenbrock, "rastrigin": rastrigin, "ackley": ackley}


def run_ours(name, options, seed, iterations, threads):
    lower, upper = (np.full(DIMENSION, v) for v in DOMAINS[name])
    pso = pf.AdaptivePso(lower, upper, particles=PARTICLES, iterations=iterations, seed=seed, threads=threads,
                         **options)
    start = time.perf_counter()
    result = pso.minimize(getattr(pf.benchmarks, name))
    return result.f, result.evaluations / (time.perf_counter() - start)


def run_pyswarms(name, seed, iterations):
    import pyswarms as ps
    from pyswarms.utils.functions import single_obj as fx

    lower, upper = (np.full(DIMENSION, v) for v in DOMAINS[name])
    np.random.seed(seed)  # pyswarms draws from numpy's global generator
    optimizer = ps.single.GlobalBestPSO(n_particles=PARTICLES, dimensions=DIMENSION, bounds=(lower, upper),
                                        options={"w": 0.729, "c1": 1.49445, "c2": 1.49445})
    start = time.perf_counter()
    best, _ = optimizer.optimize(getattr(fx, name), iters=iterations, verbose=False)
    return float(best), PARTICLES * iterations / (time.perf_counter() - start)


def run_cma(name, seed, iterations, objective):
    import cma

    low, high = DOMAINS[name]
    rng = np.random.default_rng(seed)
    es = cma.CMAEvolutionStrategy(rng.uniform(low, high, DIMENSION), 0.3 * (high - low),
                                  {"popsize": PARTICLES, "maxfevals": PARTICLES * iterations, "bounds": [low, high],
                                   "seed": seed + 1, "verbose": -9, "verb_log": 0, "verb_disp": 0, "tolfun": 0,
                                   "tolfunhist": 0, "tolx": 0, "tolstagnation": 10 ** 9})
    evaluations = 0
    start = time.perf_counter()
    while not es.stop():
        points = es.ask()
        costs = objective(np.asarray(points))
        evaluations += len(points)
        es.tell(points, costs.tolist())
    return float(es.result.fbest), evaluations / (time.perf_counter() - start)


def available(module):
    try:
        __import__(module)
        return True
    except ImportError:
        return False


def check_definitions():
    """Our built-in functions and the numpy ones agree, so best values are comparable."""
    rng = np.random.default_rng(0)
    for name, f in numpy_objectives().items():
        low, high = DOMAINS[name]
        points = rng.uniform(low, high, (64, DIMENSION))
        np.testing.assert_allclose(getattr(pf.benchmarks, name)(points), f(points), rtol=1e-12)


def summarize(values):
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def measure(args):
    objectives = numpy_objectives()
    rows = []
    for name in DOMAINS:
        for label, options in OURS:
            serial = [run_ours(name, options, seed, args.iterations, 1) for seed in range(args.seeds)]
            parallel = [run_ours(name, options, seed, args.iterations, 2) for seed in range(args.seeds)]
            assert [b for b, _ in serial] == [b for b, _ in parallel], "thread count changed a result"
            rows.append({"function": name, "optimizer": label,
                         "best": summarize([b for b, _ in serial]),
                         "evals_per_s_1_thread": statistics.median(r for _, r in serial),
                         "evals_per_s_2_threads": statistics.median(r for _, r in parallel)})
        if available("pyswarms"):
            runs = [run_pyswarms(name, seed, args.iterations) for seed in range(args.seeds)]
            rows.append({"function": name, "optimizer": "pyswarms GlobalBestPSO",
                         "best": summarize([b for b, _ in runs]),
                         "evals_per_s_1_thread": statistics.median(r for _, r in runs)})
        if available("cma") and args.cma_seeds > 0:
            runs = [run_cma(name, seed, args.iterations, objectives[name]) for seed in range(args.cma_seeds)]
            rows.append({"function": name, "optimizer": "CMA-ES (pycma)", "best": summarize([b for b, _ in runs]),
                         "evals_per_s_1_thread": statistics.median(r for _, r in runs)})
    return rows


def add_ratios(rows):
    """Speed against pyswarms on the same function, measured in this run."""
    reference = {r["function"]: r for r in rows if r["optimizer"].startswith("pyswarms")}
    for row in rows:
        base = reference.get(row["function"])
        if base is None or not row["optimizer"].startswith("psofnn"):
            continue
        rate = base["evals_per_s_1_thread"]
        row["speedup_vs_pyswarms_1_thread"] = row["evals_per_s_1_thread"] / rate
        row["speedup_vs_pyswarms_2_threads"] = row["evals_per_s_2_threads"] / rate
        row["median_at_least_as_good_as_pyswarms"] = row["best"]["median"] <= base["best"]["median"]


def markdown(rows, args):
    lines = [f"30-D, {PARTICLES} particles, {PARTICLES} x {args.iterations} evaluations, {args.seeds} seeds "
             f"({args.cma_seeds} for CMA-ES); median best; evaluations/s of whole runs, median.", "",
             "| function | optimizer | median best (min - max) | evals/s 1 thread | evals/s 2 threads "
             "| vs pyswarms (1 / 2 threads) |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        best = r["best"]
        two = r.get("evals_per_s_2_threads")
        ratio = ""
        if "speedup_vs_pyswarms_1_thread" in r:
            mark = "" if r["median_at_least_as_good_as_pyswarms"] else " (worse best)"
            ratio = f"{r['speedup_vs_pyswarms_1_thread']:.0f}x / {r['speedup_vs_pyswarms_2_threads']:.0f}x{mark}"
        lines.append(f"| {r['function']} | {r['optimizer']} | {best['median']:.3g} ({best['min']:.3g} - "
                     f"{best['max']:.3g}) | {r['evals_per_s_1_thread'] / 1e6:.3g} M | "
                     f"{'' if two is None else f'{two / 1e6:.3g} M'} | {ratio} |")
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--iterations", type=int, default=1500)
    parser.add_argument("--cma-seeds", type=int, default=3,
                        help="seeds for CMA-ES, whose Python overhead makes each run take seconds (0: leave out)")
    parser.add_argument("--json", default="results/bench_pso.json", help="where to write the numbers")
    args = parser.parse_args()
    logging.getLogger("pyswarms").setLevel(logging.WARNING)
    check_definitions()
    rows = measure(args)
    add_ratios(rows)
    print(markdown(rows, args))
    os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
    with open(args.json, "w") as out:
        json.dump({"dimension": DIMENSION, "particles": PARTICLES, "iterations": args.iterations,
                   "seeds": args.seeds, "rows": rows}, out, indent=1)


if __name__ == "__main__":
    main()
