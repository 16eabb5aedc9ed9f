"""Jerk-limited S-curve against Ruckig (optional extra `bench`): on seeded random rest-to-rest moves,
the time-optimal duration and the limiting joint's profile must agree; also times planning a
profile and sampling it from Python. Ruckig synchronizes the other joints its own way (each joint
gets a profile of the common duration), ours scales each joint's own double-S in time, so only the
limiting joint is compared sample by sample."""
import argparse
import statistics
import time

import numpy as np

import psofnn as pf


def median_us(fn, repeats=200):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1e6 * statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--cases", type=int, default=200)
    parser.add_argument("--dof", type=int, default=3)
    args = parser.parse_args()
    try:
        import ruckig
    except ImportError:
        print("ruckig is not installed (pip install ruckig, or .[bench]): nothing to compare")
        return
    rng = np.random.default_rng(0)
    n = args.dof
    duration_gap, profile_gap = [], []
    for _ in range(args.cases):
        q0, qf = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
        v, a, j = rng.uniform(0.5, 3, n), rng.uniform(2, 20, n), rng.uniform(20, 400, n)
        ours = pf.SCurveTrajectory(q0, qf, v, a, j)
        inp = ruckig.InputParameter(n)
        inp.current_position, inp.target_position = q0.tolist(), qf.tolist()
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = v.tolist(), a.tolist(), j.tolist()
        trajectory = ruckig.Trajectory(n)
        ruckig.Ruckig(n).calculate(inp, trajectory)
        duration_gap.append(abs(ours.duration - trajectory.duration))
        # The limiting joint is the one whose own minimum time is the common duration.
        own = [pf.SCurveTrajectory(q0[i:i + 1], qf[i:i + 1], v[i:i + 1], a[i:i + 1], j[i:i + 1]).duration for i in range(n)]
        k = int(np.argmax(own))
        times = np.linspace(0.0, trajectory.duration, 50)
        ours_q = ours.sample_many(times)["q"][:, k]
        theirs_q = np.array([trajectory.at_time(t)[0][k] for t in times])
        profile_gap.append(float(np.abs(ours_q - theirs_q).max()))

    q0, qf = np.array([0.0, 0.3, -0.6]), np.array([1.0, 0.9, -1.2])
    v, a, j = np.full(3, 3.0), np.full(3, 20.0), np.full(3, 400.0)
    inp = ruckig.InputParameter(3)
    inp.current_position, inp.target_position = q0.tolist(), qf.tolist()
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = v.tolist(), a.tolist(), j.tolist()
    otg, trajectory = ruckig.Ruckig(3), ruckig.Trajectory(3)
    ours = pf.SCurveTrajectory(q0, qf, v, a, j)
    plan_ours = median_us(lambda: pf.SCurveTrajectory(q0, qf, v, a, j))
    plan_theirs = median_us(lambda: otg.calculate(inp, trajectory))
    sample_ours = median_us(lambda: ours.sample(0.2))
    sample_theirs = median_us(lambda: trajectory.at_time(0.2))
    print(f"{args.cases} random {n}-joint moves: max |duration difference| {max(duration_gap):.2e} s, "
          f"max |limiting joint position difference| {max(profile_gap):.2e} rad")
    print()
    print("| paper3 move, from Python | psofnn | Ruckig | psofnn / Ruckig |")
    print("|---|---|---|---|")
    print(f"| plan the profile | {plan_ours:.2f} us | {plan_theirs:.2f} us | {plan_ours / plan_theirs:.2f} |")
    print(f"| sample one time | {sample_ours:.2f} us | {sample_theirs:.2f} us | {sample_ours / sample_theirs:.2f} |")


if __name__ == "__main__":
    main()
