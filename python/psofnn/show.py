"""Figures of one saved plan (``psofnn show PLAN.yaml --out DIR``): what a reviewer looks at first.

    tracking.png    joint tracking error per joint [mrad] and the tool's distance to its reference [mm]
    vibration.png   residual tool vibration in the hold window in time and as an amplitude spectrum,
                    with the arm's first elastic mode at the goal marked (ringing shows up there)
    torques.png     joint torques with their limits +-tau_max
    arm.gif         a 3-D animation of the arm following the plan, reference tool path dashed

The plan is re-simulated (``Plan.simulate``): the figures are of exactly the run psofnn_rt repeats.
"""
import os

import numpy as np

from . import plots
from ._core import Plan, Planner

__all__ = ["show", "FILES"]

FILES = {"tracking": "tracking.png", "vibration": "vibration.png", "torques": "torques.png", "animation": "arm.gif"}
plt = plots.plt


def _run(plan):
    log = plan.simulate()
    run = {name: np.array(getattr(log, name)) for name in ("t", "q_ref", "q", "tau", "tool", "links")}
    # The reference of the tool point, not of the last link frame: they differ by the tool offset.
    run["tool_ref"] = np.asarray(plan.robot.fk(run["q_ref"]))[:, :3, 3]
    run["first_fault"] = log.first_fault.name.lower()
    return run


def _tracking(plan, run, path):
    fig, (joints, tool) = plt.subplots(2, 1, figsize=(7.5, 5.5), sharex=True)
    fig.suptitle(f"{plan.method}: tracking error")
    for j in range(plan.robot.dof):
        joints.plot(run["t"], 1e3 * (run["q_ref"][:, j] - run["q"][:, j]), lw=0.9, label=f"joint {j + 1}")
    joints.set_ylabel("q_ref - q [mrad]")
    joints.legend(loc="upper right", fontsize=8)
    error = 1e3 * np.linalg.norm(run["tool"] - run["tool_ref"], axis=1)
    tool.plot(run["t"], error, color="k", lw=0.9)
    tool.set_ylabel("tool to its reference [mm]")
    tool.set_xlabel("t [s]")
    for ax in (joints, tool):
        ax.axvline(plan.hold_start, color="grey", ls=":", lw=1)
        ax.grid(True, alpha=0.3)
    return plots._save(fig, path)


def _vibration(plan, run, path):
    """Tool position about its least-squares line over the hold window, and its spectrum (Hann)."""
    hold = run["t"] >= plan.hold_start
    t, tool = run["t"][hold], run["tool"][hold]
    design = np.column_stack([np.ones_like(t), t - t[0]])
    residual = tool - design @ np.linalg.lstsq(design, tool, rcond=None)[0]
    fig, (time_ax, freq_ax) = plt.subplots(2, 1, figsize=(7.5, 5.5))
    fig.suptitle(f"{plan.method}: residual tool vibration in the hold (linear trend removed)")
    for axis, name in enumerate("xyz"):
        time_ax.plot(t, 1e3 * residual[:, axis], lw=0.8, label=name)
    time_ax.set_xlabel("t [s]")
    time_ax.set_ylabel("tool position - trend [mm]")
    time_ax.legend(loc="upper right", fontsize=8)
    window = np.hanning(t.size)
    padded = 8 * t.size  # a smoother curve; the resolution stays 1 / (hold length)
    spectrum = np.abs(np.fft.rfft(residual * window[:, None], n=padded, axis=0)) * 2.0 / window.sum()
    frequency = np.fft.rfftfreq(padded, d=plan.period)
    shown = (frequency > 0) & (frequency <= 50.0)
    freq_ax.semilogy(frequency[shown], np.maximum(1e3 * np.linalg.norm(spectrum[shown], axis=1), 1e-9), color="k",
                     lw=0.9)
    mode = Planner(plan.robot).first_mode(plan.q_goal)["frequency_hz"] if plan.robot.is_flexible else None
    if mode:
        freq_ax.axvline(mode, color="tab:red", ls="--", lw=1, label=f"first mode at the goal: {mode:.2f} Hz")
        freq_ax.legend(loc="upper right", fontsize=8)
    freq_ax.set_xlabel("frequency [Hz]")
    freq_ax.set_ylabel("amplitude [mm]")
    for ax in (time_ax, freq_ax):
        ax.grid(True, which="both", alpha=0.3)
    return plots._save(fig, path)


def _torques(plan, run, path):
    limits = plan.robot.limits["tau_max"]
    fig, axes = plt.subplots(plan.robot.dof, 1, figsize=(7.5, 2.2 * plan.robot.dof), sharex=True, squeeze=False)
    fig.suptitle(f"{plan.method}: joint torques and their limits")
    for j, ax in enumerate(axes[:, 0]):
        ax.plot(run["t"], run["tau"][:, j], lw=0.8)
        for sign in (-1, 1):
            ax.axhline(sign * limits[j], color="tab:red", ls="--", lw=1)
        ax.set_ylabel(f"tau {j + 1} [N m]")
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("t [s]")
    return plots._save(fig, path)


def _animation(plan, run, path, fps=15):
    from matplotlib.animation import FuncAnimation, PillowWriter

    step = max(1, int(round(1.0 / (fps * plan.period))))
    frames = range(0, run["t"].size, step)
    # Base origin, the link ends, then the tool point.
    chain = np.concatenate([np.zeros((run["t"].size, 1, 3)), run["links"], run["tool"][:, None, :]], axis=1)
    fig = plt.figure(figsize=(5, 5))
    ax = fig.add_subplot(projection="3d")
    reach = float(np.max(np.abs(chain))) * 1.1 or 1.0
    ax.set(xlim=(-reach, reach), ylim=(-reach, reach), zlim=(-reach, reach), xlabel="x [m]", ylabel="y [m]",
           zlabel="z [m]")
    goal = run["tool_ref"]
    ax.plot(goal[:, 0], goal[:, 1], goal[:, 2], "k--", lw=0.8, label="reference tool path")
    (arm,) = ax.plot([], [], [], "o-", color="tab:blue", lw=3, label="arm")
    (trace,) = ax.plot([], [], [], color="tab:orange", lw=1, label="tool")
    title = ax.set_title("")
    ax.legend(loc="upper left", fontsize=8)

    def draw(k):
        arm.set_data_3d(chain[k, :, 0], chain[k, :, 1], chain[k, :, 2])
        trace.set_data_3d(run["tool"][: k + 1, 0], run["tool"][: k + 1, 1], run["tool"][: k + 1, 2])
        title.set_text(f"{plan.method}: t = {run['t'][k]:.2f} s")
        return arm, trace, title

    FuncAnimation(fig, draw, frames=frames, blit=False).save(path, writer=PillowWriter(fps=fps))
    plt.close(fig)
    return path


def show(plan_path, out="."):
    """Writes the figures and the animation of the plan saved at ``plan_path`` into ``out``; returns
    ``{name: path}`` plus the run's first fault (``first_fault``)."""
    plan = Plan.load(plan_path)
    os.makedirs(out, exist_ok=True)
    run = _run(plan)
    paths = {name: os.path.join(out, file) for name, file in FILES.items()}
    return {"tracking": _tracking(plan, run, paths["tracking"]), "vibration": _vibration(plan, run, paths["vibration"]),
            "torques": _torques(plan, run, paths["torques"]), "animation": _animation(plan, run, paths["animation"]),
            "first_fault": run["first_fault"]}
