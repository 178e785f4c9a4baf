"""The simulation check of a certified region of attraction: one batch of runs of ż = f(x* + z).

Runs started in the certified set must all converge; the fraction of runs started outside it that
converge says how conservative the level is. Every run of the batch shares one compiled right-hand side
and one integration. Each run is integrated in its own time τ with dt/dτ = 1 + ‖f‖: the same orbit,
at speed below 1, so a run that escapes to infinity in finite time stays finite and costs no step
budget, and τ = T covers at least the physical time T. A run counts as converged when it ends within
the stated radius of x*. Evidence, never proof.
"""

from __future__ import annotations

import time

import numpy as np
import sympy
from scipy.integrate import solve_ivp

__all__ = ["monte_carlo_check"]

_SEGMENT_POINTS = 64


def _starts(model, level, R, count, rng):
    """``count`` points of K_level (their segment to 0 stays in {W <= level}, checked at 64 points) and
    ``count`` points of the box with W > level."""
    inside, outside = [], []
    t = np.linspace(0.0, 1.0, _SEGMENT_POINTS)[:, None]
    for _ in range(200):
        points = R * (2 * rng.random((4096, model.n)) - 1)
        W, _ = model.values(points)
        for point, w in zip(points, W):
            if not np.isfinite(w):
                continue
            if w > level:
                if len(outside) < count:
                    outside.append(point)
            elif len(inside) < count:
                along, _ = model.values(t * point[None, :])
                if np.all(along <= level):
                    inside.append(point)
        if len(inside) >= count and len(outside) >= count:
            break
    return np.array(inside).reshape(-1, model.n), np.array(outside).reshape(-1, model.n)


def _horizon(model):
    """40 time constants of the slowest mode of the linearisation at x*."""
    zero = {s: 0 for s in model.symbols}
    J = np.array(sympy.Matrix(model.f).jacobian(model.symbols).subs(zero).evalf(), dtype=float)
    slowest = float(np.max(np.linalg.eigvals(J).real))
    return 40.0 / abs(slowest) if slowest < 0 else 100.0


def _run_batch(model, starts, t_final):
    count, n = starts.shape
    if count == 0:
        return np.zeros((0, n)), 0

    def rhs(_, y):
        Z = y.reshape(count, n)
        with np.errstate(all="ignore"):
            values = model.float_f(*Z.T)
        dZ = np.stack([np.broadcast_to(np.asarray(v, float), (count,)) for v in values], axis=1)
        speed = np.linalg.norm(dZ, axis=1)
        dZ = np.where(np.isfinite(speed)[:, None], dZ / (1.0 + speed[:, None]), 0.0)
        return dZ.ravel()

    solution = solve_ivp(rhs, (0.0, t_final), starts.ravel(), method="LSODA", rtol=1e-8, atol=1e-10)
    return solution.y[:, -1].reshape(count, n), int(solution.nfev)


def monte_carlo_check(model, bracket, *, runs: int = 200, seed: int = 0) -> dict:
    """Simulate ``runs`` starts inside K_{c_lo} and ``runs`` outside it in the domain box."""
    started = time.perf_counter()
    rng = np.random.default_rng(seed)
    R = bracket.domain_half_width
    inside, outside = _starts(model, bracket.level_lower, R, runs, rng)
    starts = np.vstack([inside, outside])
    # in τ the speed stays below 1, so a start at distance r needs τ of about r more to come near x*
    t_final = _horizon(model) + 4.0 * float(np.max(np.linalg.norm(starts, axis=1), initial=0.0))
    tolerance = 1e-4 * max(1.0, R)
    finals, nfev = _run_batch(model, starts, t_final)
    converged = np.linalg.norm(finals, axis=1) <= tolerance
    slow = np.flatnonzero(~converged[:len(inside)])
    if slow.size:  # an inside run still on its way gets ten times the horizon before it counts against
        again, more = _run_batch(model, inside[slow], 10 * t_final)
        converged[slow] = np.linalg.norm(again, axis=1) <= tolerance
        nfev += more
    inside_ok, outside_ok = converged[:len(inside)], converged[len(inside):]
    bracket.runs = (np.vstack([inside, outside]), converged, len(inside))
    failed = [dict(zip([str(s) for s in model.symbols], map(float, p))) for p in inside[~inside_ok][:5]]
    return {"runs_inside": int(len(inside)), "converged_inside": int(inside_ok.sum()),
            "runs_outside": int(len(outside)), "converged_outside": int(outside_ok.sum()),
            "fraction_converged_outside": float(outside_ok.mean()) if len(outside) else None,
            "all_inside_converged": bool(inside_ok.all()), "inside_failures": failed,
            "horizon": t_final, "time": "τ with dt/dτ = 1 + ‖f‖ per run (τ = T covers t >= T)",
            "convergence_radius": tolerance, "seed": seed,
            "rhs_evaluations": nfev, "seconds": time.perf_counter() - started}
