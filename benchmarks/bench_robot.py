"""Python-side cost of robot queries: one batch call against a plain Python loop over states,
and against Pinocchio's Python bindings when `pin` is installed (optional extra `bench`)."""
import argparse
import json
import statistics
import time

import numpy as np

import psofnn as pf


def median_time(fn, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def pinocchio_model(robot):
    """The same chain built in Pinocchio from the robot file, or None without pin."""
    try:
        import pinocchio as pin
    except ImportError:
        return None
    import yaml

    spec = yaml.safe_load(robot.to_yaml())
    model = pin.Model()
    parent = 0
    placement = pin.SE3.Identity()
    for i, link in enumerate(spec["links"]):
        joint = model.addJoint(parent, pin.JointModelRZ(), placement, f"j{i}")
        # Standard DH: the body frame (frame i) sits after Rz(q) Tz(d) Tx(a) Rx(alpha).
        rot_x = pin.utils.rotate("x", link["alpha"])
        body = pin.SE3(rot_x, np.array([link["a"], 0.0, link["d"]]))
        inertia = pin.Inertia(link["mass"], np.array(link["com"]), np.array(link["inertia"]))
        model.appendBodyToJoint(joint, body.act(inertia), pin.SE3.Identity())
        placement = body
        parent = joint
    model.gravity.linear = np.array(spec["gravity"])
    return model


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--states", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--json", help="write the results here")
    args = parser.parse_args()
    rows = []
    for name in ("paper3", "arm7"):
        robot = getattr(pf.robots, name)()
        rng = np.random.default_rng(0)
        q, qd, qdd = (rng.uniform(-1, 1, (args.states, robot.dof)) for _ in range(3))
        batch = median_time(lambda: robot.inverse_dynamics(q, qd, qdd), args.repeats)
        loop = median_time(lambda: [robot.inverse_dynamics(q[k], qd[k], qdd[k]) for k in range(args.states)], args.repeats)
        row = {"robot": name, "batch_ns_per_state": 1e9 * batch / args.states, "loop_ns_per_state": 1e9 * loop / args.states}
        model = pinocchio_model(robot)
        if model is not None:
            import pinocchio as pin

            data = model.createData()
            pin_loop = median_time(lambda: [pin.rnea(model, data, q[k], qd[k], qdd[k]) for k in range(args.states)], args.repeats)
            row["pinocchio_loop_ns_per_state"] = 1e9 * pin_loop / args.states
            row["max_abs_diff_vs_pinocchio"] = float(max(
                np.abs(pin.rnea(model, data, q[k], qd[k], qdd[k]) - robot.inverse_dynamics(q[k], qd[k], qdd[k])).max()
                for k in range(50)))
        rows.append(row)
    print("| robot | RNEA batch call, per state | plain Python loop, per state | loop / batch | Pinocchio Python loop, per state |")
    print("|---|---|---|---|---|")
    for r in rows:
        pin_cell = f"{r['pinocchio_loop_ns_per_state']:.0f} ns" if "pinocchio_loop_ns_per_state" in r else "not installed"
        print(f"| {r['robot']} | {r['batch_ns_per_state']:.0f} ns | {r['loop_ns_per_state']:.0f} ns | "
              f"{r['loop_ns_per_state'] / r['batch_ns_per_state']:.1f} | {pin_cell} |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()
