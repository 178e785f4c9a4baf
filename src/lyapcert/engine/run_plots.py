"""Plots of simulation runs (matplotlib, non-interactive backend)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_runs", "v_axis"]


def v_axis(runs, V_label: str) -> tuple[bool, str]:
    """(log scale?, axis label) for V along the runs: a log axis while V stays positive; a V that goes
    negative is itself a finding, and the label says so with its least value. A V that decays to exactly 0
    is drawn on a linear axis with no remark."""
    values = [float(np.min(t.V)) for _, t in runs if t.V is not None and len(t.V)]
    lowest = min(values) if values else None
    if lowest is None or lowest > 0:
        return True, V_label
    if lowest == 0:
        return False, V_label
    return False, f"{V_label} (goes negative: least value {lowest:.3g})"


def plot_runs(runs, path, *, title: str, error_labels, error_of, V_label: str = "V(t)"):
    """One figure: error components (top) and V(t) (bottom, log scale) per run.

    ``runs`` is a list of (label, Trajectory); ``error_of(trajectory)`` returns an
    array (len(t), k) of the error components named by ``error_labels``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_err, ax_v) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    log_scale, v_label = v_axis(runs, V_label)
    for label, trajectory in runs:
        errors = error_of(trajectory)
        for j, name in enumerate(error_labels):
            ax_err.plot(trajectory.t, errors[:, j], label=f"{label}: {name}")
        if trajectory.V is not None:
            (ax_v.semilogy if log_scale else ax_v.plot)(trajectory.t, trajectory.V, label=label)
    ax_err.set_ylabel("error")
    ax_err.grid(True, alpha=0.3)
    ax_err.legend(fontsize=7, ncol=2)
    ax_v.set_ylabel(v_label)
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
