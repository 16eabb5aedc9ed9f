"""Planner benchmark on the paper3 move: speed, thread scaling, the design choices of the PSO-NN
search at equal budgets, and what the paper's full budget costs.

1. Throughput: Planner.plan evaluations per second on 1 and 2 threads (median of repeats) and the
   time of one simulated control step inside a plan.
2. Design choices, each against the PSO-tuned PID at the same budget and seeds (median final cost,
   1 = untuned PID): the inertia rule (eq 29 as printed vs the adaptive rule), which FNN parameters
   the PSO searches, the box of the FNN output weights, and whether the PSO also shapes the B-spline.
3. The full paper budget (30 particles x 1,500 iterations for each of the five tuned methods of
   `psofnn reproduce`), extrapolated from the measured cost of one evaluation.

Prints markdown tables and writes the numbers as JSON (--json).
"""
import argparse
import json
import statistics
import time

import psofnn as pf
from psofnn.planner import measure_planner
from psofnn.reproduce import FULL_BUDGET, QUICK_BUDGET

MOVE = pf.PAPER3_MOVE
VARIANTS = [
    ("PSO-tuned PID (peer)", {"method": "pid"}),
    ("PSO-NN, defaults (adaptive inertia, all FNN parameters, weights 0.1 box, shaped)", {}),
    ("PSO-NN, eq 29 as printed", {"inertia": "paper"}),
    ("PSO-NN, linear inertia", {"inertia": "linear"}),
    ("PSO-NN, membership and gains only", {"fnn_search": "membership"}),
    ("PSO-NN, gains and learning rate only", {"fnn_search": "gains"}),
    ("PSO-NN, full weight box (+-tau_max)", {"fnn_weight_range": 1.0}),
    ("PSO-NN, no trajectory shaping", {"reference": "quintic"}),
]


def plan_cost(robot, seed, particles, iterations, **overrides):
    options = dict(method="pso_nn", particles=particles, iterations=iterations, pso_seed=seed)
    options.update(overrides)
    planner = pf.Planner(robot, **options)
    return planner.plan(MOVE["q_start"], MOVE["q_goal"], MOVE["duration"], MOVE["hold"])


def design_table(robot, seeds, particles, iterations):
    rows = []
    for label, overrides in VARIANTS:
        plans = [plan_cost(robot, seed, particles, iterations, **overrides) for seed in seeds]
        costs = [p.cost.total for p in plans]
        rows.append({"variant": label, "median_cost": statistics.median(costs), "costs": costs,
                     "median_rms_mrad": statistics.median(1e3 * float(p.metrics.rms_error.mean()) for p in plans)})
        print(f"  {label}: costs {', '.join(f'{c:.3f}' for c in costs)}", flush=True)
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--particles", type=int, default=10)
    parser.add_argument("--iterations", type=int, default=30)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", default="bench_planner.json")
    args = parser.parse_args()
    robot = pf.robots.paper3()

    speed = measure_planner(robot, particles=8, iterations=4, repeats=args.repeats)
    one, two = speed["threads"][1], speed["threads"][2]
    per_eval = 1.0 / two["evaluations_per_s"]
    print("## Throughput (pso_nn, 8 particles x 4 iterations, median of", args.repeats, "runs)\n")
    print("| threads | median plan time [s] | evaluations/s |\n|---|---|---|")
    for count, t in speed["threads"].items():
        print(f"| {count} | {t['median_s']:.3f} | {t['evaluations_per_s']:.1f} |")
    print(f"\n2 threads: {one['median_s'] / two['median_s']:.2f}x the speed of 1; one simulated move "
          f"({speed['simulate_median_s'] * 1e3:.1f} ms, {speed['step_us']:.2f} us per control step)\n")

    full = FULL_BUDGET
    evaluations = full["particles"] * full["iterations"]
    tuned = 5
    print("## Full paper budget, extrapolated\n")
    print(f"{full['particles']} x {full['iterations']} = {evaluations} evaluations per tuned method x {tuned} "
          f"methods at {per_eval * 1e3:.2f} ms per evaluation on 2 threads = {evaluations * tuned * per_eval:.0f} s "
          f"(PSO-NN alone: {evaluations * per_eval:.0f} s); the target is 300 s. Quick budget "
          f"{QUICK_BUDGET['particles']} x {QUICK_BUDGET['iterations']}: "
          f"{QUICK_BUDGET['particles'] * QUICK_BUDGET['iterations'] * tuned * per_eval:.1f} s of PSO.\n")

    print(f"## Design choices ({args.particles} particles x {args.iterations} iterations, seeds 0..{args.seeds - 1})\n",
          flush=True)
    started = time.perf_counter()
    rows = design_table(robot, range(args.seeds), args.particles, args.iterations)
    print("\n| variant | median cost | costs per seed | median of mean RMS joint error [mrad] |\n|---|---|---|---|")
    for r in rows:
        print(f"| {r['variant']} | {r['median_cost']:.3f} | {', '.join(f'{c:.3f}' for c in r['costs'])} | "
              f"{r['median_rms_mrad']:.3f} |")
    print(f"\n({time.perf_counter() - started:.0f} s)")
    with open(args.json, "w") as f:
        json.dump({"speed": speed, "per_evaluation_s": per_eval, "design": rows,
                   "full_budget_extrapolated_s": evaluations * tuned * per_eval}, f, indent=2, default=str)


if __name__ == "__main__":
    main()
