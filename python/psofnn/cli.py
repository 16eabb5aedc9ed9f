"""Command line `psofnn`: reproduce the paper3 experiment, plan a move from a config, simulate a saved
plan, evaluate its robustness on held-out perturbations, or benchmark the planner."""
import argparse
import json
import logging
import os
import signal
import sys

import numpy as np

from . import robots
from ._core import Move, Plan, Planner, Robot, __version__, held_out_moves, load_perturbations
from .planner import check_move, measure_planner, options_from_dict, plan_move
from .sweeps import MAX_CELLS
from .yaml_files import load_file

PLAN_CONFIG_EXAMPLE = """\
robot: paper3                  # a preset name or a robot file (relative to this file)
move: {q_start: [0, 0.3, -0.6], q_goal: [1.0, 0.9, -1.2], duration: 1.5, hold: 1.5}
# or goal_pose: a 4 x 4 tool pose instead of q_goal
options: {method: pso_nn, particles: 30, iterations: 100, loop: {plant: {payload: 0.1}}, weights: {jitter_peak: 1.0}}
# method: a preset (psofnn.METHODS) or controller+reference, e.g. pid+bspline; controller, reference
# and tuned after it change one part
out: plan.yaml                 # the loop config psofnn_rt runs (relative to this file)
"""


def _robot(name, base_dir):
    """A robot file relative to the config, else a preset's name."""
    path = os.path.join(base_dir, name)
    return Robot.from_yaml(path if os.path.isfile(path) else robots.preset_path(name))


def _take(move, key, source, default=None):
    if key not in move and default is None:
        raise ValueError(f"{source}: move.{key} is missing")
    return move.pop(key, default)


def _metrics_text(m):
    mrad = ", ".join(f"{1e3 * v:.3g}" for v in m.rms_error)
    links = ", ".join(f"{v:.3g}" for v in m.link_rms_mm)
    settled = f"{m.settling_time:.3g} s" if m.settled else "not settled"
    return (f"RMS joint error [mrad]: {mrad}\nRMS link end error [mm]: {links}\n"
            f"jitter peak/RMS [mm]: {m.jitter_peak_mm:.3g} / {m.jitter_rms_mm:.3g}; "
            f"static tool error {m.static_error_mm:.3g} mm; settling {settled}\n"
            f"mean |dtau/dt| [N m/s]: {', '.join(f'{v:.3g}' for v in m.torque_rate_mean)}")


def reproduce(args) -> int:
    from .reproduce import reproduce as run

    run(out=args.out, quick=args.quick, seeds=args.seeds, scenario=args.scenario, methods=args.methods,
        engine=args.engine, address=args.address, workers=args.workers, progress=not args.no_progress,
        particles=args.particles, iterations=args.iterations, stall_iterations=args.stall_iterations,
        stall_tolerance=args.stall_tolerance, tuning_scenarios=args.tuning_scenarios,
        tuning_moves=args.tuning_moves)
    return 0


def read_plan_config(path):
    """The checked parts of a ``psofnn plan`` config: ``(planner, move, out)``, ``move`` the keyword
    arguments of plan_move (q_start, goal, duration, hold) and ``out`` the plan's path; ValueError
    naming the file and the key."""
    config = load_file(path, "plan config")
    config = {} if config is None else config
    if not isinstance(config, dict):
        raise ValueError(f"{path}: a plan config is a mapping, got {type(config).__name__}")
    unknown = set(config) - {"robot", "move", "options", "out"}
    if unknown:
        raise ValueError(f"{path}: unknown keys {sorted(unknown, key=str)} (known: robot, move, options, out)")
    for key, kind in (("robot", str), ("move", dict), ("options", dict), ("out", str)):
        if config.get(key) is not None and not isinstance(config[key], kind):
            raise ValueError(f"{path}: {key}: must be {'a mapping' if kind is dict else 'a name'}, "
                             f"got {config[key]!r}")
    base_dir = os.path.dirname(os.path.abspath(path))
    robot = _robot(config.get("robot") or "paper3", base_dir)
    move = dict(config.get("move") or {})
    check_move(move, f"{path}: move")
    goal = np.asarray(_take(move, "goal_pose" if "goal_pose" in move else "q_goal", path), dtype=float)
    q_start, duration = _take(move, "q_start", path), _take(move, "duration", path)
    hold = _take(move, "hold", path, 0.0)
    if move:
        raise ValueError(f"{path}: move: unknown keys {sorted(move)}")
    planner = Planner(robot, options_from_dict(config.get("options")))
    out = os.path.join(base_dir, config.get("out") or "plan.yaml")
    return planner, {"q_start": q_start, "goal": goal, "duration": duration, "hold": hold}, out


def plan(args) -> int:
    planner, move, out = read_plan_config(args.config)
    result = plan_move(planner, move["q_start"], move["goal"], move["duration"], move["hold"],
                       progress=not args.no_progress)
    out = args.out or out
    result.save(out)
    print(f"{result!r}\n{_metrics_text(result.metrics)}\nwrote {out} (run it with: psofnn_rt {out})")
    return 0


def simulate(args) -> int:
    saved = Plan.load(args.plan)
    log = saved.simulate()
    print(f"{saved!r}\n{_metrics_text(saved.metrics)}\nfirst fault: {log.first_fault.name.lower()}")
    if args.csv:
        log.to_csv(args.csv)
        print(f"wrote {args.csv}")
    return 0


def robustness(args) -> int:
    from .robustness import case_rows, case_table, write_csv

    saved = Plan.load(args.plan)
    if args.moves is not None:
        planned = Move(q_start=saved.q_start, q_goal=saved.q_goal, duration=saved.duration)
        cases, what = held_out_moves(saved.robot, planned, args.moves), "other moves"
    else:
        cases = load_perturbations(args.cases, saved.robot.dof) if args.cases else None
        what = "perturbed cases"
    report = saved.robustness(cases).to_dict()
    title = f"{args.plan}: {len(report['cases'])} {what}"
    print(f"{saved!r}\n{case_table(report, title)}")
    if args.csv:
        write_csv(args.csv, case_rows(report))
        print(f"wrote {args.csv}")
    return 1 if report["faults"] else 0


def sweep(args) -> int:
    from .sweeps import sweep as run

    run(args.spec, args.out, engine=args.engine, address=args.address, workers=args.workers,
        progress=not args.no_progress, max_cells=args.max_cells)
    return 0


def show(args) -> int:
    from .show import show as draw

    files = draw(args.plan, args.out)
    fault = files.pop("first_fault")
    print("\n".join(f"wrote {path}" for path in files.values()) + f"\nfirst fault: {fault}")
    return 0


def _engine_arguments(parser):
    parser.add_argument("--engine", choices=("local", "ray"), default="local",
                        help="local: a process pool on this machine (default); ray: Ray tasks (pip install psofnn[ray])")
    parser.add_argument("--address", help="a running Ray cluster's head, e.g. 10.0.0.5:6379: every node of that "
                        "cluster runs the cells, and whoever reaches its ports can run code on it unless it was "
                        "started with RAY_AUTH_MODE=token (default: Ray started in-process on 127.0.0.1 only, "
                        "no dashboard, token authentication)")
    parser.add_argument("--workers", type=int, help="parallel cells (default: this machine's cores)")


def bench(args) -> int:
    result = measure_planner(robots.paper3(), method=args.method, particles=args.particles,
                             iterations=args.iterations, repeats=args.repeats)
    print(json.dumps(result, indent=2))
    timing = result["threads"]
    if 1 in timing and 2 in timing:
        print(f"2 threads: {timing[1]['median_s'] / timing[2]['median_s']:.2f}x the speed of 1")
    return 0


#: Levels of --log-level.
LOG_LEVELS = ("debug", "info", "warning", "error")


def _configure_logging(level):
    """The package's log records to stderr at `level` and above (the application's choice, not the
    library's: a caller of main() that has set up logging keeps its own handlers)."""
    logger = logging.getLogger("psofnn")
    logger.setLevel(level.upper())
    if not logging.getLogger().handlers and not any(not isinstance(h, logging.NullHandler) for h in logger.handlers):
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("psofnn %(levelname)s %(name)s: %(message)s"))
        logger.addHandler(handler)


def serve_mujoco(args) -> int:
    """MuJoCo's arm behind the hardware packets, for psofnn_rt --hardware (the [mujoco] extra)."""
    from ._core import serve_robot
    from .mujoco_plant import MujocoRobot

    plan = Plan.load(args.plan)
    arm = MujocoRobot(plan.robot, payload=(load_file(args.plan, "plan").get("plant") or {}).get("payload", 0.0))
    signal.signal(signal.SIGTERM, signal.default_int_handler)  # a stop like Ctrl-C: the count is printed
    answered = serve_robot(plan.robot, arm, args.at, watchdog=args.watchdog, spin=args.spin,
                           ready=lambda endpoint: print(f"serving {endpoint}", flush=True))
    print(f"answered {answered} requests")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="psofnn", description=__doc__)
    parser.add_argument("--version", action="version", version=f"psofnn {__version__}")
    parser.add_argument("--log-level", choices=LOG_LEVELS, default="warning",
                        help="what the package logs to stderr (default: warning: each plan's warnings)")
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("reproduce", help="run the paper3 study over PSO seeds: tables, figures, plans")
    rep.add_argument("--quick", action="store_true",
                     help="smoke test: 2 seeds at a tiny budget, far too small to compare methods")
    rep.add_argument("--out", default="results", help="output folder (default: results)")
    rep.add_argument("--seeds", type=int, metavar="N",
                     help="PSO seeds 0..N-1 per tuned method (default: psofnn.reproduce.DEFAULT_SEEDS, 10; "
                          "--quick: 2); the comparison rule's sign test calls a difference at 9 of 10 pairs, at "
                          "none with N <= 5")
    rep.add_argument("--scenario", default="paper3", help="robot and move (default paper3)")
    rep.add_argument("--methods", nargs="+", help="study methods to run (default: all; pso_nn and pid always)")
    _engine_arguments(rep)
    rep.add_argument("--particles", type=int, help="override the budget's swarm size")
    rep.add_argument("--iterations", type=int, help="override the budget's iterations")
    rep.add_argument("--stall-iterations", type=int, default=0,
                     help="stop a method's PSO once its best cost improved by at most --stall-tolerance (relative) "
                          "over this many iterations (default 0: never)")
    rep.add_argument("--stall-tolerance", type=float, default=0.0, help="relative improvement that counts as a stall")
    rep.add_argument("--tuning-scenarios", type=int, metavar="K",
                     help="tune every method on K scenarios: the nominal one and K-1 drawn from the default "
                          "scenario family (default: psofnn.reproduce.DEFAULT_TUNING_SCENARIOS, 4; 1: the nominal "
                          "scenario only)")
    rep.add_argument("--tuning-moves", type=int, default=0, metavar="M",
                     help="of the K - 1 drawn tuning scenarios, M also make another move drawn around the "
                          "scenario's (family.moves; default 0: every tuning scenario makes the scenario's move)")
    rep.add_argument("--no-progress", action="store_true", help="no progress bars")
    rep.set_defaults(func=reproduce)
    pln = sub.add_parser("plan", help="plan a move described by a YAML config", description=PLAN_CONFIG_EXAMPLE,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    pln.add_argument("config", help="plan config (YAML)")
    pln.add_argument("--out", help="where to write the plan (default: the config's out)")
    pln.add_argument("--no-progress", action="store_true", help="no progress bar")
    pln.set_defaults(func=plan)
    sim = sub.add_parser("simulate", help="simulate a saved plan and print its metrics")
    sim.add_argument("plan", help="plan YAML (a loop config written by Plan.save)")
    sim.add_argument("--csv", help="write the log to this CSV file (the columns of psofnn_rt --csv)")
    sim.set_defaults(func=simulate)
    rob = sub.add_parser("robustness", help="run a saved plan, unchanged, on perturbed scenarios",
                         description="Re-simulates a plan on each case (default: the held-out set of "
                                     "psofnn.held_out_cases) and prints fault or not and the metrics per case, "
                                     "then the mean and the worst. Exit status 1 when any case faults.")
    rob.add_argument("plan", help="plan YAML (a loop config written by Plan.save)")
    chosen = rob.add_mutually_exclusive_group()
    chosen.add_argument("--cases", help="YAML list of perturbations, e.g. - {name: heavy, payload: 0.3}")
    chosen.add_argument("--moves", type=int, metavar="N",
                        help="instead, N other moves around the plan's (psofnn.held_out_moves), each on the "
                             "reference the plan's method makes for it")
    rob.add_argument("--csv", help="write one row per case to this CSV file")
    rob.set_defaults(func=robustness)
    swp = sub.add_parser("sweep", help="plan a grid of cells (robots x moves x methods x seeds x budgets x ...) "
                         "on a local pool or Ray; resumable")
    swp.add_argument("spec", help="sweep spec (YAML); see psofnn.sweeps")
    swp.add_argument("--out", required=True, help="output folder; a re-run with the same folder skips finished cells")
    _engine_arguments(swp)
    swp.add_argument("--max-cells", type=int, default=MAX_CELLS,
                     help=f"run a spec of up to this many cells (default {MAX_CELLS})")
    swp.add_argument("--no-progress", action="store_true", help="no progress bar")
    swp.set_defaults(func=sweep)
    shw = sub.add_parser("show", help="figures and a 3-D animation of a saved plan")
    shw.add_argument("plan", help="plan YAML (a loop config written by Plan.save)")
    shw.add_argument("--out", default=".", help="output folder (default: the current one)")
    shw.set_defaults(func=show)
    srv = sub.add_parser("serve-mujoco", help="serve MuJoCo's arm, built from a saved plan's robot, to a loop in "
                         "another process (psofnn_rt --hardware) until Ctrl-C or SIGTERM")
    srv.add_argument("plan", help="plan YAML (a loop config written by Plan.save); its robot and payload")
    srv.add_argument("--at", required=True, help="udp:HOST:PORT (port 0: any free one, printed) or shm:NAME")
    srv.add_argument("--watchdog", type=float, default=1.0, help="brake the arm when its loop is silent this long [s]")
    srv.add_argument("--spin", type=float, default=2e-5, help="with shm:NAME: poll this long before sleeping [s]")
    srv.set_defaults(func=serve_mujoco)
    ben = sub.add_parser("bench", help="time the planner with 1 and 2 threads and a plan's simulation")
    ben.add_argument("--method", default="pso_nn", help="a preset (psofnn.METHODS) or controller+reference")
    ben.add_argument("--particles", type=int, default=8)
    ben.add_argument("--iterations", type=int, default=4)
    ben.add_argument("--repeats", type=int, default=3)
    ben.set_defaults(func=bench)
    args = parser.parse_args(argv)
    _configure_logging(args.log_level)
    try:
        return args.func(args)
    except (ValueError, RuntimeError, OSError) as e:
        print(f"psofnn {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
