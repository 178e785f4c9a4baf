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


def plot_runs(runs, path, *, title: str, error_labels, error_of, V_label: str = "V(t)", equilibria=(),
              error_unit: str = "", torque_labels=(), slice=None):
    """One figure, a panel each: the error components (with every spurious equilibrium the proof found drawn as
    a dashed level), V(t), V̇(t), the applied torque when the runs carry it, and V on a plane through the
    proof's witnesses when the plan gives one (``slice``, an engine.confirmation.VSlice).

    ``runs`` is a list of (label, Trajectory); ``error_of(trajectory)`` returns an array (len(t), k) of the
    error components named by ``error_labels``; ``equilibria`` is a list of (label, error components)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    has_vdot = any("Vdot" in t.extras for _, t in runs)
    has_torque = any("torque" in t.extras for _, t in runs)
    panels = 2 + has_vdot + has_torque
    fig = plt.figure(figsize=(8, 2.6 + 2.0 * panels + (4.2 if slice is not None else 0)))
    grid = fig.add_gridspec(panels + (2 if slice is not None else 0), 1)
    axes = [fig.add_subplot(grid[0, 0])]
    axes += [fig.add_subplot(grid[i, 0], sharex=axes[0]) for i in range(1, panels)]
    ax_err, ax_v = axes[0], axes[1]
    log_scale, v_label = v_axis(runs, V_label)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for label, trajectory in runs:
        errors = error_of(trajectory)
        for j, name in enumerate(error_labels):
            ax_err.plot(trajectory.t, errors[:, j], label=f"{label}: {name}")
        if trajectory.V is not None:
            (ax_v.semilogy if log_scale else ax_v.plot)(trajectory.t, trajectory.V, label=label)
    for i, (label, components) in enumerate(equilibria):
        for j, value in enumerate(components):
            ax_err.axhline(float(value), ls="--", lw=1.2, color=colours[(i + 4) % len(colours)],
                           label=f"spurious equilibrium {label}" if j == 0 else None)
    ax_err.set_ylabel(f"error [{error_unit}]" if error_unit else "error")
    ax_err.grid(True, alpha=0.3)
    ax_err.legend(fontsize=7, ncol=2)
    ax_v.set_ylabel(v_label)
    ax_v.grid(True, which="both", alpha=0.3)
    ax_v.legend(fontsize=7)
    row = 2
    if has_vdot:
        ax = axes[row]
        for label, trajectory in runs:
            if "Vdot" in trajectory.extras:
                ax.plot(trajectory.t, trajectory.extras["Vdot"], label=label)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_ylabel(f"d/dt {V_label.split('(')[0]} (must be ≤ 0)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        row += 1
    if has_torque:
        ax = axes[row]
        for label, trajectory in runs:
            torque = trajectory.extras.get("torque")
            if torque is not None:
                for j in range(torque.shape[1]):
                    name = torque_labels[j] if j < len(torque_labels) else f"τ{j + 1}"
                    ax.plot(trajectory.t, torque[:, j], label=f"{label}: {name}")
        ax.set_ylabel("torque [N·m]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    axes[-1].set_xlabel("t [s]")
    for ax in axes[:-1]:
        ax.tick_params(labelbottom=False)
    if slice is not None:
        _draw_slice(fig.add_subplot(grid[panels:, 0]), slice)
    fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _draw_slice(ax, slice) -> None:
    """Contours of V on the slice, its zero level drawn bold, the marks on top."""
    import sympy

    (a0, a1), (b0, b1) = slice.box
    u, v = np.meshgrid(np.linspace(float(a0), float(a1), 241), np.linspace(float(b0), float(b1), 241))
    fn = sympy.lambdify(list(slice.coordinates), slice.value, modules="numpy")
    with np.errstate(all="ignore"):
        values = np.broadcast_to(np.asarray(fn(u, v), dtype=float), u.shape)
    filled = ax.contourf(u, v, values, levels=30, cmap="viridis")
    ax.figure.colorbar(filled, ax=ax, label="V")
    if np.nanmin(values) < 0 < np.nanmax(values):
        ax.contour(u, v, values, levels=[0.0], colors="white", linewidths=1.6)
    for i, (label, (c0, c1)) in enumerate(slice.marks):
        ax.plot([c0], [c1], marker="x*o^sD"[i % 6], ms=9, mew=2, ls="none", label=label)
    ax.set_xlabel(str(slice.coordinates[0]))
    ax.set_ylabel(str(slice.coordinates[1]))
    ax.set_title(slice.title, fontsize=9)
    if slice.marks:
        ax.legend(fontsize=7, loc="upper right")
