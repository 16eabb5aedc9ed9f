"""AdaptivePso on a suite of shifted and rotated functions against pyswarms' GlobalBestPSO and CMA-ES,
and the PSO's thread scaling on a quiet and on a loaded machine.

suite (the default): sphere, ellipsoid, Rosenbrock, Rastrigin, Ackley, Griewank, Schwefel and Levy,
each as `BenchmarkFunction.shifted_rotated(name, d, INSTANCE)` (a fixed shift and rotation per
function and dimension) at d = 10 and 30; 30 particles and 100 d iterations (3,000 d evaluations)
for every optimizer; PSO seeds 0-9. Every optimizer evaluates the same C++ functions (pyswarms and
CMA-ES through the k x d batch call). Ours runs with the library defaults and with the paper's
settings (eq 29 as printed, w 0.9 / 0.4, c1 = c2 = 2); pyswarms with its standard settings
(w = 0.729, c1 = c2 = 1.49445, periodic bounds, no velocity clamp); CMA-ES (pycma, default
population, sigma0 = 0.3 of the box, no early stop) for context. The win count compares medians:
ours-default's at most pyswarms' is a win; the target is >= 75 % wins and never worse than 2x.

candidates: the inertia rules and coefficients from the literature that the defaults were chosen
from, on the same suite, scored against pyswarms' medians (run `suite` first: they are read from
its JSON).

planner: the planner's PSO settings against the library defaults and eq 29 on the planner's own cost
(PSO-NN on the paper3 move, a small budget, a few seeds; median final cost, 1 = untuned PID).

threads: evaluations per second of whole runs on 1 and 2 threads, quiet and beside a busy Python
process, for a cheap objective and a costly one.

pyswarms and cma are optional (`pip install .[bench]`); missing ones are left out.
"""
import argparse
import json
import logging
import os
import statistics
import subprocess
import sys
import time

import numpy as np

import psofnn as pf

PARTICLES = 30
DIMENSIONS = (10, 30)
ITERATIONS_PER_DIMENSION = 100
INSTANCE = 1
SUITE = ("sphere", "ellipsoid", "rosenbrock", "rastrigin", "ackley", "griewank", "schwefel", "levy")
PYSWARMS = {"w": 0.729, "c1": 1.49445, "c2": 1.49445}
PAPER = {"inertia": "paper", "w_max": 0.9, "w_min": 0.4, "c1": 2.0, "c2": 2.0, "velocity_clamp": 0.2,
         "bounds": "clamp"}
INF = float("inf")
# Well-known rules, each with the coefficients its authors give: the defaults are the best of these.
CANDIDATES = {
    "eq 29 as printed, w 0.9/0.4, c 2 (paper; old default)": PAPER,
    "adaptive, w 0.9/0.4, c 2 (old planner default)": dict(PAPER, inertia="adaptive"),
    "linear 0.9 -> 0.4, c 2 (Shi & Eberhart 1998)": dict(PAPER, inertia="linear"),
    "constant 0.7298, c 1.49618, no clamp (Clerc & Kennedy 2002)":
        dict(inertia="linear", w_max=0.7298, w_min=0.7298, c1=1.49618, c2=1.49618, velocity_clamp=INF),
    "constant 0.7298, c 1.49618, clamp 0.2":
        dict(inertia="linear", w_max=0.7298, w_min=0.7298, c1=1.49618, c2=1.49618, velocity_clamp=0.2),
    "linear 0.9 -> 0.4, c 1.49618, clamp 0.2":
        dict(inertia="linear", w_max=0.9, w_min=0.4, c1=1.49618, c2=1.49618, velocity_clamp=0.2),
    "linear 0.7298 -> 0.4, c 1.49618, clamp 0.2":
        dict(inertia="linear", w_max=0.7298, w_min=0.4, c1=1.49618, c2=1.49618, velocity_clamp=0.2),
    "adaptive 0.7298 / 0.4, c 1.49618, clamp 0.2":
        dict(inertia="adaptive", w_max=0.7298, w_min=0.4, c1=1.49618, c2=1.49618, velocity_clamp=0.2),
    "adaptive 0.9 / 0.4, c 1.49618, clamp 0.2":
        dict(inertia="adaptive", w_max=0.9, w_min=0.4, c1=1.49618, c2=1.49618, velocity_clamp=0.2),
}


def problem(name, dimension):
    f = pf.BenchmarkFunction.shifted_rotated(name, dimension, INSTANCE)
    lower, upper = (np.full(dimension, v) for v in f.domain)
    return f, lower, upper


def iterations_for(dimension):
    return ITERATIONS_PER_DIMENSION * dimension


def run_ours(name, dimension, seed, options, threads=1):
    f, lower, upper = problem(name, dimension)
    pso = pf.AdaptivePso(lower, upper, particles=PARTICLES, iterations=iterations_for(dimension), seed=seed,
                         threads=threads, **options)
    return pso.minimize(f).f


def run_pyswarms(name, dimension, seed, bounds="periodic"):
    import pyswarms as ps

    f, lower, upper = problem(name, dimension)
    np.random.seed(seed)  # pyswarms draws from numpy's global generator
    optimizer = ps.single.GlobalBestPSO(n_particles=PARTICLES, dimensions=dimension, bounds=(lower, upper),
                                        options=dict(PYSWARMS), bh_strategy=bounds)
    best, _ = optimizer.optimize(f, iters=iterations_for(dimension), verbose=False)
    return float(best)


def run_cma(name, dimension, seed):
    import cma

    f, lower, upper = problem(name, dimension)
    low, high = f.domain
    rng = np.random.default_rng(seed)
    es = cma.CMAEvolutionStrategy(rng.uniform(low, high, dimension), 0.3 * (high - low),
                                  {"maxfevals": PARTICLES * iterations_for(dimension), "bounds": [low, high],
                                   "seed": seed + 1, "verbose": -9, "verb_log": 0, "verb_disp": 0, "tolfun": 0,
                                   "tolfunhist": 0, "tolflatfitness": 10 ** 9, "tolx": 0, "tolstagnation": 10 ** 9,
                                   "tolconditioncov": INF})
    while not es.stop():
        points = es.ask()
        es.tell(points, f(np.asarray(points)).tolist())
    return float(es.result.fbest)


def available(module):
    try:
        __import__(module)
        return True
    except ImportError:
        return False


def median(values):
    return float(statistics.median(values))


def ours_medians(options, seeds):
    return {f"{name}/{d}": median([run_ours(name, d, s, options) for s in range(seeds)])
            for d in DIMENSIONS for name in SUITE}


def score(ours, reference):
    """(wins, worst ratio) of our medians against the reference's: a win is a median at most theirs."""
    wins = sum(ours[k] <= reference[k] for k in reference)
    worst = max(ratio(ours[k], reference[k]) for k in reference)
    return wins, worst


def ratio(ours, theirs):
    if ours <= theirs:
        return ours / theirs if theirs > 0 else 0.0
    return ours / theirs if theirs > 0 else INF


def suite(args):
    rows = {}
    timings = {}
    for label, options in (("default", {}), ("paper", PAPER)):
        start = time.perf_counter()
        rows[label] = ours_medians(options, args.seeds)
        timings[label] = time.perf_counter() - start
    if available("pyswarms"):
        logging.getLogger("pyswarms").setLevel(logging.WARNING)
        start = time.perf_counter()
        rows["pyswarms"] = {f"{n}/{d}": median([run_pyswarms(n, d, s) for s in range(args.seeds)])
                            for d in DIMENSIONS for n in SUITE}
        timings["pyswarms"] = time.perf_counter() - start
        start = time.perf_counter()
        rows["pyswarms_nearest"] = {f"{n}/{d}": median([run_pyswarms(n, d, s, "nearest") for s in range(args.seeds)])
                                    for d in DIMENSIONS for n in SUITE}
        timings["pyswarms_nearest"] = time.perf_counter() - start
    if available("cma") and args.cma_seeds > 0:
        start = time.perf_counter()
        rows["cma"] = {f"{n}/{d}": median([run_cma(n, d, s) for s in range(args.cma_seeds)])
                       for d in DIMENSIONS for n in SUITE}
        timings["cma"] = time.perf_counter() - start
    result = {"particles": PARTICLES, "iterations_per_dimension": ITERATIONS_PER_DIMENSION, "instance": INSTANCE,
              "seeds": args.seeds, "cma_seeds": args.cma_seeds, "defaults": repr(pf.AdaptivePso([0], [1])),
              "medians": rows, "seconds": timings}
    if "pyswarms" in rows:
        for label in ("default", "paper"):
            for peer in ("pyswarms", "pyswarms_nearest"):
                wins, worst = score(rows[label], rows[peer])
                result[f"{label}_vs_{peer}_wins"], result[f"{label}_vs_{peer}_worst_ratio"] = wins, worst
    print(suite_markdown(result))
    write_json(args.json, result)


def suite_markdown(result):
    rows = result["medians"]
    has = {k: k in rows for k in ("pyswarms", "cma")}
    lines = [f"{result['particles']} particles x 100 d iterations, shifted and rotated instance "
             f"{result['instance']}; median best of {result['seeds']} seeds (CMA-ES {result['cma_seeds']}).", "",
             "| function | d | ours, defaults | ours, paper (eq 29) | pyswarms (periodic bounds, its default) | "
             "pyswarms (nearest bounds) | CMA-ES | defaults / pyswarms periodic / nearest |",
             "|---|---|---|---|---|---|---|---|"]
    for key in rows["default"]:
        name, d = key.split("/")
        cells = [name, d] + [f"{rows[k][key]:.3g}" if k in rows else "-"
                             for k in ("default", "paper", "pyswarms", "pyswarms_nearest", "cma")]
        if has["pyswarms"]:
            cells.append(" / ".join(f"{ratio(rows['default'][key], rows[p][key]):.3g}"
                                    + ("" if rows["default"][key] <= rows[p][key] else " (loss)")
                                    for p in ("pyswarms", "pyswarms_nearest")))
        else:
            cells.append("-")
        lines.append("| " + " | ".join(cells) + " |")
    if has["pyswarms"]:
        n = len(rows["pyswarms"])
        lines.append("")
        for label in ("default", "paper"):
            lines.append(f"Ours ({label}) at least as good as pyswarms: " + "; ".join(
                f"{p.replace('_', ' ')} {result[f'{label}_vs_{p}_wins']} of {n} (worst ratio "
                f"{result[f'{label}_vs_{p}_worst_ratio']:.3g})" for p in ("pyswarms", "pyswarms_nearest")) + ".")
    return "\n".join(lines)


def candidates(args):
    with open(args.json) as f:
        medians = json.load(f)["medians"]
    peers = ("pyswarms", "pyswarms_nearest")
    lines = ["| rule | wins of 16 vs pyswarms periodic / nearest | worst ratio | geometric mean ratio |",
             "|---|---|---|---|"]
    for label, options in CANDIDATES.items():
        ours = ours_medians(options, args.seeds)
        scores = [score(ours, medians[p]) for p in peers]
        means = [float(np.exp(np.mean([np.log(max(ratio(ours[k], medians[p][k]), 1e-300)) for k in ours])))
                 for p in peers]
        lines.append(f"| {label} | {scores[0][0]} / {scores[1][0]} | {scores[0][1]:.3g} / {scores[1][1]:.3g} | "
                     f"{means[0]:.3g} / {means[1]:.3g} |")
        print(lines[-1], flush=True)
    print("\n".join(lines))


PLANNER_VARIANTS = {
    "planner's defaults (adaptive, w 0.9/0.4, c 1.49618, clamp 0.5)": {},
    "library defaults (linear 0.9 -> 0.4, c 1.49618, clamp 0.5)": dict(inertia="linear"),
    "previous planner defaults (adaptive, c 2, clamp 0.2)": dict(c1=2.0, c2=2.0, velocity_clamp=0.2),
    "linear 0.9 -> 0.4, c 2, clamp 0.2": dict(inertia="linear", c1=2.0, c2=2.0, velocity_clamp=0.2),
    "eq 29 as printed, c 2, clamp 0.2 (paper)": dict(PAPER),
}


def planner(args):
    move = pf.PAPER3_MOVE
    robot = pf.robots.paper3()
    rows = []
    for label, overrides in PLANNER_VARIANTS.items():
        costs = []
        for seed in range(args.seeds):
            options = dict(method="pso_nn", particles=args.particles, iterations=args.iterations, pso_seed=seed)
            plan = pf.Planner(robot, **options, **overrides).plan(move["q_start"], move["q_goal"], move["duration"],
                                                                  move["hold"])
            costs.append(plan.cost.total)
        rows.append({"variant": label, "costs": costs, "median": median(costs)})
        print(f"| {label} | {median(costs):.4g} | {', '.join(f'{c:.4g}' for c in costs)} |", flush=True)
    lines = [f"PSO-NN, paper3 move, {args.particles} particles x {args.iterations} iterations, seeds "
             f"0-{args.seeds - 1}; final cost (1 = untuned PID per term).", "",
             "| PSO settings | median cost | per seed |", "|---|---|---|"]
    lines += [f"| {r['variant']} | {r['median']:.4g} | {', '.join(f'{c:.4g}' for c in r['costs'])} |" for r in rows]
    print("\n".join(lines))
    write_json(args.json, {"particles": args.particles, "iterations": args.iterations, "rows": rows})


def busy_process():
    """A Python process spinning on one core (the `loaded` condition); the caller terminates it."""
    return subprocess.Popen([sys.executable, "-c", "while True: pass"])


def rate(f, dimension, threads, iterations):
    """Evaluations per second of one whole run, and the share of its iterations run on the team."""
    lower, upper = (np.full(dimension, v) for v in f.domain)
    pso = pf.AdaptivePso(lower, upper, particles=PARTICLES, iterations=iterations, threads=threads, seed=0)
    start = time.perf_counter()
    result = pso.minimize(f)
    return result.evaluations / (time.perf_counter() - start), result.parallel_iterations / result.iterations


def iterations_lasting(f, dimension, seconds):
    """Iterations of a serial run lasting about `seconds` on the quiet machine."""
    evals_per_s, _ = rate(f, dimension, 1, 20)
    return max(20, int(seconds * evals_per_s / PARTICLES))


def threads(args):
    # One evaluation costs ~0.1 us (10-D Rastrigin), ~10 us (rotated 200-D ellipsoid) and ~0.3 ms
    # (rotated 1,000-D ellipsoid).
    objectives = {"cheap: Rastrigin 10-D": (pf.benchmarks.rastrigin, 10)}
    for d in (200, 1000):
        objectives[f"rotated ellipsoid {d}-D"] = (pf.BenchmarkFunction.shifted_rotated("ellipsoid", d, 1), d)
    iterations = {label: iterations_lasting(f, d, args.seconds) for label, (f, d) in objectives.items()}
    rows = []
    for load in ("quiet", "loaded"):
        busy = busy_process() if load == "loaded" else None
        try:
            time.sleep(0.2)
            for label, (f, d) in objectives.items():
                r1, _ = rate(f, d, 1, iterations[label])
                r2, share = rate(f, d, 2, iterations[label])
                rows.append({"load": load, "objective": label, "evals_per_s_1": r1, "evals_per_s_2": r2,
                             "parallel_share_2": share})
                print(f"| {load} | {label} | {r1:.4g} | {r2:.4g} | {r2 / r1:.2f} | {100 * share:.0f} % |", flush=True)
        finally:
            if busy is not None:
                busy.terminate()
                busy.wait()
    lines = ["| machine | objective | evals/s, 1 thread | evals/s, 2 threads | 2 / 1 | iterations on 2 threads |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {r['load']} | {r['objective']} | {r['evals_per_s_1']:.4g} | {r['evals_per_s_2']:.4g} | "
              f"{r['evals_per_s_2'] / r['evals_per_s_1']:.2f} | {100 * r['parallel_share_2']:.0f} % |" for r in rows]
    print("\n".join(lines))
    write_json(args.json, {"seconds_per_run": args.seconds, "rows": rows})


def write_json(path, data):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as out:
        json.dump(data, out, indent=1)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("part", nargs="?", default="suite", choices=("suite", "candidates", "planner", "threads"))
    parser.add_argument("--seeds", type=int, help="PSO seeds (default: 10; planner: 3)")
    parser.add_argument("--cma-seeds", type=int, default=5,
                        help="seeds for CMA-ES, whose Python overhead makes each run take seconds (0: leave out)")
    parser.add_argument("--seconds", type=float, default=2.0, help="threads: length of each timed run")
    parser.add_argument("--particles", type=int, default=10, help="planner: swarm size")
    parser.add_argument("--iterations", type=int, default=30, help="planner: iterations")
    parser.add_argument("--json", help="where to write the numbers (default results/bench_pso_PART.json; "
                                       "candidates reads the suite's)")
    args = parser.parse_args()
    args.seeds = args.seeds or (3 if args.part == "planner" else 10)
    args.json = args.json or f"results/bench_pso_{'suite' if args.part == 'candidates' else args.part}.json"
    {"suite": suite, "candidates": candidates, "planner": planner, "threads": threads}[args.part](args)


if __name__ == "__main__":
    main()
