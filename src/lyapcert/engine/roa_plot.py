"""The figure of a certified region of attraction of a two-state system (matplotlib, non-interactive)."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_roa"]


def plot_roa(bracket, path) -> None:
    """The certified sublevel set V − V(x*) = c_lo, the witnessed level c_hi, the curve V̇ = 0, the witness,
    the certified inner ball and the simulated starts (converged or not), in the original coordinates."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    model = bracket.model
    names = [str(s) for s in model.symbols]
    shift = _equilibrium(bracket)
    R = bracket.domain_half_width or 2.0
    grid = np.linspace(-1.15 * R, 1.15 * R, 401)
    Z1, Z2 = np.meshgrid(grid, grid)
    W, D = model.values(np.column_stack([Z1.ravel(), Z2.ravel()]))
    W, D = W.reshape(Z1.shape), D.reshape(Z1.shape)
    X1, X2 = Z1 + shift[0], Z2 + shift[1]
    fig, ax = plt.subplots(figsize=(9.5, 6))
    ax.contourf(X1, X2, np.where(D >= 0, 1.0, np.nan), levels=[0.5, 1.5], colors=["#f4c7c3"])
    ax.contour(X1, X2, D, levels=[0], colors="#c0392b", linewidths=1)
    if bracket.level_lower is not None:
        ax.contour(X1, X2, W, levels=[bracket.level_lower], colors="#1e8449", linewidths=2)
    if bracket.level_upper is not None:
        ax.contour(X1, X2, W, levels=[bracket.level_upper], colors="#1e8449", linewidths=1, linestyles="dashed")
    if bracket.inner_ball_radius:
        ax.add_patch(plt.Circle(shift, bracket.inner_ball_radius, fill=False, color="#2471a3", linestyle="dotted"))
    if bracket.runs is not None:
        starts, converged, inside = bracket.runs
        points = starts + shift
        ax.scatter(points[converged, 0], points[converged, 1], s=6, color="#2471a3", label="run converged")
        ax.scatter(points[~converged, 0], points[~converged, 1], s=6, color="#7f8c8d", marker="x",
                   label="run not converged")
    if bracket.witness is not None:
        ax.plot([bracket.witness[names[0]]], [bracket.witness[names[1]]], "k*", markersize=12, label="witness V̇ ≥ 0")
    ax.plot([shift[0]], [shift[1]], "ko", markersize=4, label="x*")
    ax.plot([], [], color="#1e8449", linewidth=2, label=f"proved level {_level(bracket.level_lower)}")
    ax.plot([], [], color="#1e8449", linestyle="dashed", label=f"witnessed level {_level(bracket.level_upper)}")
    ax.plot([], [], color="#c0392b", label="V̇ = 0 (shaded: V̇ ≥ 0)")
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    ax.set_aspect("equal")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    ax.set_title(f"certified region of attraction: V − V(x*) ≤ {_level(bracket.level_lower)}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _equilibrium(bracket):
    return np.array([float(a) for a in bracket.model.at], dtype=float)


def _level(value) -> str:
    return "none" if value is None else f"{value:.10g}"
