"""Figures of the paper3 experiment (the paper's figs 4-8 plus the tool's residual jitter), as PNG files.

Every function takes simulated runs as ``{label: run}`` where a run is a dict with the log arrays
(``t``, ``q_ref``, ``q``, ``qd``, ``tau``, ``tool``, ``links``, ``links_ref``), the ``hold_start``
time [s] and the PSO ``history``, and writes one file. matplotlib runs on the Agg backend.
"""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

__all__ = ["convergence", "angular_error", "end_displacement_error", "torques", "velocities", "jitter", "FIGURES"]

#: File name of each figure, in the paper's order.
FIGURES = {
    "convergence": "fig4_pso_convergence.png",
    "angular_error": "fig5_angular_error.png",
    "end_displacement_error": "fig6_end_displacement_error.png",
    "torques": "fig7_torques.png",
    "velocities": "fig8_joint_velocities.png",
    "jitter": "residual_jitter.png",
}


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _panels(count, title, height=2.6):
    fig, axes = plt.subplots(count, 1, figsize=(7.5, height * count), sharex=True, squeeze=False)
    fig.suptitle(title)
    return fig, axes[:, 0]


def convergence(runs, path):
    """Fig 4: best PSO cost per iteration of every tuned method (log scale)."""
    fig, ax = plt.subplots(figsize=(7.5, 4))
    for label, run in runs.items():
        history = np.asarray(run["history"])
        if history.size:
            ax.plot(np.arange(1, history.size + 1), history, label=label)
    ax.set_xlabel("iteration")
    ax.set_ylabel("best cost (each term 1 for the untuned PID)")
    ax.set_yscale("log")
    ax.set_title("PSO best cost per iteration")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return _save(fig, path)


def _series(runs, path, title, indices, ylabel, value):
    """One panel per index, one line per run: value(run, index) against time."""
    fig, axes = _panels(len(indices), title)
    for ax, i in zip(axes, indices):
        for label, run in runs.items():
            ax.plot(run["t"], value(run, i), label=label, lw=0.9)
        ax.set_ylabel(ylabel.format(i + 1))
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right")
    axes[-1].set_xlabel("t [s]")
    return _save(fig, path)


def angular_error(runs, path, joints=(0, 1)):
    """Fig 5: angular tracking error q_ref - q [mrad] of the given joints."""
    return _series(runs, path, "Angular tracking error", joints, "joint {} [mrad]",
                   lambda run, j: 1e3 * (run["q_ref"][:, j] - run["q"][:, j]))


def end_displacement_error(runs, path, links=(1, 2)):
    """Fig 6: end displacement error |p_ref - p| [mm] of the given links (0-based frame indices)."""
    return _series(runs, path, "End displacement tracking error", links, "link {} end [mm]",
                   lambda run, i: 1e3 * np.linalg.norm(run["links_ref"][:, i, :] - run["links"][:, i, :], axis=1))


def torques(runs, path, joints=(0, 1)):
    """Fig 7: commanded joint torques [N m]."""
    return _series(runs, path, "Output torques", joints, "joint {} [N m]", lambda run, j: run["tau"][:, j])


def velocities(run, path, label):
    """Fig 8: the angular velocities of every joint in one run [rad/s]."""
    fig, ax = plt.subplots(figsize=(7.5, 4))
    for j in range(run["qd"].shape[1]):
        ax.plot(run["t"], run["qd"][:, j], label=f"joint {j + 1}")
    ax.axvline(run["hold_start"], color="k", ls=":", lw=0.8, label="end of move")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("angular velocity [rad/s]")
    ax.set_title(f"Joint angular velocities ({label})")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return _save(fig, path)


def jitter(runs, path):
    """The hold window of every run: the tool's distance from its final position [mm] (log scale), which
    shows the settling and the residual vibration together (the metrics separate them: docs/design.md §6)."""
    fig, ax = plt.subplots(figsize=(7.5, 4))
    for label, run in runs.items():
        hold = run["t"] >= run["hold_start"]
        tool = run["tool"][hold]
        distance = 1e3 * np.linalg.norm(tool - tool[-1], axis=1)
        ax.plot(run["t"][hold], np.maximum(distance, 1e-6), label=label, lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tool distance from its final position [mm]")
    ax.set_yscale("log")
    ax.set_title("Residual jitter in the hold window")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small", ncol=2)
    return _save(fig, path)
