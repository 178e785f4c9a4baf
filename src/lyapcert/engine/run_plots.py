"""Plots of simulation runs (matplotlib, non-interactive backend)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_runs"]


def plot_runs(runs, path, *, title: str, error_labels, error_of, V_label: str = "V(t)"):
    """One figure: error components (top) and V(t) (bottom, log scale) per run.

    ``runs`` is a list of (label, Trajectory); ``error_of(trajectory)`` returns an
    array (len(t), k) of the error components named by ``error_labels``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_err, ax_v) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    # a log axis only when V stays positive: a V that goes negative is itself the finding to show
    log_scale = all(t.V is None or float(np.min(t.V)) > 0 for _, t in runs)
    for label, trajectory in runs:
        errors = error_of(trajectory)
        for j, name in enumerate(error_labels):
            ax_err.plot(trajectory.t, errors[:, j], label=f"{label}: {name}")
        if trajectory.V is not None:
            (ax_v.semilogy if log_scale else ax_v.plot)(trajectory.t, trajectory.V, label=label)
    ax_err.set_ylabel("error")
    ax_err.grid(True, alpha=0.3)
    ax_err.legend(fontsize=7, ncol=2)
    ax_v.set_ylabel(V_label + ("" if log_scale else " (takes values ≤ 0)"))
    ax_v.set_xlabel("t [s]")
    ax_v.grid(True, which="both", alpha=0.3)
    ax_v.legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
