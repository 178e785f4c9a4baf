"""Figures of a paper-001 run: position and orientation errors, the contact wrench, V(t) and V̇(t)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lyapcert.papers.pfp.simulation import errors

__all__ = ["run_figures"]


def run_figures(run, curves: dict, directory, title: str) -> list:
    """curves: label -> (V(t), V̇(t)) along ``run``. Returns the PNG paths written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    t, e = run.t, errors(run)
    paths = []

    def save(fig, name):
        fig.suptitle(f"{title}\n{run.label}", fontsize=10)
        fig.tight_layout()
        path = directory / name
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)

    fig, ax = plt.subplots(figsize=(8, 4.2))
    for i, axis in enumerate("xyz"):
        ax.plot(t, e["position"][:, i], label=f"p̂_{axis} = p∞,{axis} − p_{axis}")
    ax.set_xlabel("t [s]"), ax.set_ylabel("position error [m]"), ax.grid(True, alpha=0.3), ax.legend()
    save(fig, "position_error.png")

    fig, ax = plt.subplots(figsize=(8, 4.2))
    ax.plot(t, e["angle"], label="angle(R̂) [rad]")
    for i, axis in enumerate("xyz"):
        ax.plot(t, e["q_hat"][:, 1 + i], ls="--", label=f"ε̂_{axis}")
    ax.set_xlabel("t [s]"), ax.set_ylabel("orientation error"), ax.grid(True, alpha=0.3), ax.legend()
    save(fig, "orientation_error.png")

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    w_d = np.array([float(v) for v in run.loop.w_d])
    for i, name in enumerate(("m_x", "m_y", "m_z")):
        axes[0].plot(t, e["w"][:, i], label=name)
    for i, name in enumerate(("f_x", "f_y", "f_z")):
        axes[1].plot(t, e["w"][:, 3 + i], label=name)
        axes[1].axhline(w_d[3 + i], color="k", lw=0.6, ls=":")
    axes[0].set_ylabel("moment [N m]"), axes[1].set_ylabel("force [N]"), axes[1].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3), ax.legend(fontsize=8)
    save(fig, "wrench.png")

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for label, (V, Vd) in curves.items():
        axes[0].semilogy(t, np.maximum(V, 1e-300), label=label)
        axes[1].plot(t, Vd, label=label)
    axes[1].axhline(0, color="k", lw=0.6)
    axes[0].set_ylabel("V(t)"), axes[1].set_ylabel("V̇(t)"), axes[1].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3), ax.legend(fontsize=8)
    save(fig, "lyapunov.png")
    return paths
