"""Command line: `psofnn reproduce` runs the paper3 experiment."""
import argparse
import sys

import numpy as np

from . import robots


def _self_check(robot) -> float:
    """Largest |forward(inverse(qdd)) - qdd| over seeded random states."""
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-1, 1, (100, robot.dof)) for _ in range(3))
    tau = robot.inverse_dynamics(q, qd, qdd)
    return float(np.abs(robot.forward_dynamics(q, qd, tau) - qdd).max())


def reproduce(args) -> int:
    robot = robots.paper3()
    print(robot.describe())
    print(f"dynamics self-check: max |FD(ID(qdd)) - qdd| = {_self_check(robot):.3e} rad/s^2")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="psofnn", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("reproduce", help="run the paper3 experiment")
    rep.add_argument("--quick", action="store_true", help="a smaller PSO budget")
    rep.add_argument("--out", default="results", help="output folder")
    rep.add_argument("--seed", type=int, default=0)
    rep.set_defaults(func=reproduce)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
