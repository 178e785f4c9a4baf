"""Figures of paper 000's Sec. IV run: Figs. 1–3 and the observer-error / V traces."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["paper_figures"]


def paper_figures(run, daes, directory, title, P1=None):
    """P1: the V1 = e1ᵀP1e1 matrix of (24) (when A_c is Hurwitz); otherwise ‖e1‖² is drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    t, st, sg = run.t, run.states, run.signals
    figures = [
        ("fig1_displacement.png", "Fig. 1: displacement", [(st["x2"][:, 0], "x2"), (st["xhat2"][:, 0], "x̂2"),
                                                           (sg["x2d"][:, 0], "x2d")], "x2"),
        ("fig2_velocity.png", "Fig. 2: velocity", [(st["x2dot"][:, 0], "ẋ2"), (st["vhat"][:, 0], "v̂ (estimate)"),
                                                   (sg["v2d"][:, 0], "ẋ2d")], "ẋ2"),
        ("fig3_contact_force.png", "Fig. 3: contact force", [(sg["lam"][:, 0], "λ"), (sg["lamhat"][:, 0], "λ̂"),
                                                              (sg["lamd"][:, 0], "λd")]
         + [(d.signals["lam"], f"λ ({d.label})") for d in daes], "λ"),
    ]
    paths = []
    for name, caption, curves, ylabel in figures:
        fig, ax = plt.subplots(figsize=(8, 4.2))
        for k, (values, label) in enumerate(curves):
            ax.plot(t[: len(values)], values, label=label, lw=1.2, ls=["-", "--", ":", "-."][k % 4])
        ax.set_xlabel("t [s]")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend()
        ax.set_title(f"{title}\n{caption}", fontsize=10)
        fig.tight_layout()
        fig.savefig(directory / name, dpi=110)
        plt.close(fig)
        paths.append(directory / name)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    ev = st["x2dot"][:, 0] - st["vhat"][:, 0]
    ex = st["x2"][:, 0] - st["xhat2"][:, 0]
    e1v = st["x2dot"][:, 0] - sg["v2d"][:, 0]
    e1x = st["x2"][:, 0] - sg["x2d"][:, 0]
    floor = 1e-16
    a1.semilogy(t, np.abs(ev) + floor, label="|ẋ2 − v̂|")
    a1.semilogy(t, np.abs(ex) + floor, label="|x2 − x̂2|")
    a1.set_ylabel("observer error")
    a1.legend()
    a1.grid(True, which="both", alpha=0.3)
    if P1 is not None:
        P1 = np.asarray(P1, float)
        V1 = P1[0, 0] * e1v ** 2 + 2 * P1[0, 1] * e1v * e1x + P1[1, 1] * e1x ** 2
        a2.semilogy(t, V1 + floor, label="V1 = e1ᵀP1e1 (tracking, (24))")
    else:
        a2.semilogy(t, e1v ** 2 + e1x ** 2 + floor, label="‖e1‖² (tracking; A_c not Hurwitz, no V1)")
    a2.semilogy(t, ev ** 2 + ex ** 2 + floor, label="‖e‖² (observer)")
    a2.semilogy(t, np.abs(sg["kappa"][:, 0]) + floor, label="|κ| (loop parameter)")
    a2.set_xlabel("t [s]")
    a2.legend()
    a2.grid(True, which="both", alpha=0.3)
    fig.suptitle(f"{title}: observer error and V traces", fontsize=10)
    fig.tight_layout()
    path = directory / "observer_error_and_V.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    paths.append(path)
    return paths
