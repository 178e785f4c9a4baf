"""6-DOF runs of paper 001's physical loop (spec §7): the main and small runs, the E3 runs of O10 and the
scan runs of O26. Runs of one environment integrate as one batched system (shared steps), so a scan of
a hundred gain sets costs little more than one run. The right-hand side is ``pfp_compiled``'s kernel,
held equal (to 1e-9 relative, at every batch's initial states) to ``pfp_loop.physical_rhs``, the function
the reconstruction check O3 compares against F(z)z.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from lyapcert.core.affinity import shared_memo

import numpy as np
from scipy.integrate import solve_ivp

from lyapcert.core.errors import IntegrationError
from lyapcert.core.offline import require_online
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances
from lyapcert.engine.dop853 import dop853
from lyapcert.papers.pfp.compiled import (
    AGREEMENT_TOLERANCE, bounded, freezing_field, numpy_agreement, parameter_rows,
)
from lyapcert.papers.pfp.loop import PfpLoop
from lyapcert.models.quaternion import from_axis_angle, qconj, qmul, rotation

__all__ = ["Run", "simulate_batch", "main_runs", "e3_runs", "scan_runs", "settings_text",
           "MAIN_AXIS"]

MAIN_AXIS = (0.3, 1.0, 0.2)
E3_OMEGAS = ((0.0, 0.0, 0.0), (0.0, 0.0, 2.0), (1.5, -1.0, 0.0))


def settings_text(tolerances: Tolerances = DEFAULT_TOLERANCES) -> str:
    d = tolerances
    return (f"{d.sim_precise_method}, rtol {d.sim_precise_rtol:g}, atol {d.sim_precise_atol:g}, max_step "
            f"{d.sim_rigid_body_max_step:g}, {d.sim_rigid_body_samples} output points, q normalised inside the "
            "right-hand side")


@dataclass
class Run:
    label: str
    loop: PfpLoop
    t: np.ndarray
    X: np.ndarray  # (samples, n)
    status: str
    seconds: float

    def quaternion(self):
        q = self.X[:, 0:4]
        return q / np.linalg.norm(q, axis=-1, keepdims=True)

    def norm_drift(self):
        return float(np.max(np.abs(np.linalg.norm(self.X[:, 0:4], axis=-1) - 1)))


def _stack(loops):
    arrays = [lp.arrays() for lp in loops]
    return {k: np.stack([a[k] for a in arrays]) for k in arrays[0]}


def simulate_batch(loops, X0, t_final: float, labels, *, qsign=None,
                   tolerances: Tolerances = DEFAULT_TOLERANCES) -> list:
    """Integrate N runs (one environment and body) as one system; returns one Run per member."""
    require_online("6-DOF closed-loop simulations")
    loops = list(loops)
    body, env = loops[0].body, loops[0].env
    qsign = qsign or loops[0].readings.qsign
    arrays = _stack(loops)
    X0 = np.atleast_2d(np.asarray(X0, float))
    N, n = X0.shape

    limit = tolerances.sim_rigid_body_divergence

    disagreement = numpy_agreement(body, env, arrays, X0, qsign)
    if not disagreement <= AGREEMENT_TOLERANCE:  # the compiled field must be the loop O3 checks, or no run
        raise IntegrationError(f"the compiled 6-DOF field differs from pfp_loop.physical_rhs by {disagreement:.3g} "
                               f"(relative) at an initial state")

    field, rows = freezing_field(body, env, qsign), bounded(parameter_rows(arrays), limit)
    t_eval = np.linspace(0.0, float(t_final), tolerances.sim_rigid_body_samples)
    started = time.perf_counter()
    if tolerances.sim_precise_method == "DOP853":  # scipy's DOP853 step for step, compiled with the field
        sol = dop853(field.kernel, rows, N, X0.ravel(), float(t_final), rtol=tolerances.sim_precise_rtol,
                     atol=tolerances.sim_precise_atol, max_step=tolerances.sim_rigid_body_max_step, t_eval=t_eval)
    else:
        sol = solve_ivp(lambda t, y: field(t, y.reshape(N, n), rows).ravel(), (0.0, float(t_final)), X0.ravel(),
                        method=tolerances.sim_precise_method, rtol=tolerances.sim_precise_rtol,
                        atol=tolerances.sim_precise_atol, max_step=tolerances.sim_rigid_body_max_step, t_eval=t_eval)
    seconds = time.perf_counter() - started
    Y = sol.y.T.reshape(len(sol.t), N, n)
    status = "ok" if sol.status == 0 else f"integration stopped: {sol.message}"
    runs = []
    for k, (label, lp) in enumerate(zip(labels, loops)):
        diverged = np.abs(Y[:, k, 7:19]).max(axis=1) > limit
        member = f"diverged (|ν| or |I_w| > {limit:g}) at t = {sol.t[np.argmax(diverged)]:.3g} s" if diverged.any() \
            else status
        runs.append(Run(label, lp, sol.t, Y[:, k, :], member, seconds))
    return runs


def initial_state(loop: PfpLoop, angle: float, offset, axis=MAIN_AXIS):
    """R(0) = R̂0R∞ with R̂0 a rotation by ``angle`` about ``axis``; p(0) = p∞ − offset; ν = 0, I_w = 0."""
    q0 = qmul(from_axis_angle(np.array(axis), angle), np.array([float(v) for v in loop.q_inf]))
    p0 = np.array([float(v) for v in loop.p_inf]) - np.array(offset)
    parts = [q0, p0, np.zeros(6), np.zeros(6)]
    if loop.env.has_state:
        parts.append(np.array([float(w / k) for w, k in zip(loop.w_d, loop.env.K_diag)]))
    return np.concatenate(parts)


@shared_memo(maxsize=8)
def main_runs(loop: PfpLoop, t_final: float = 15.0, tolerances: Tolerances = DEFAULT_TOLERANCES):
    """The main run (0.4 rad, T = t_final) and the small run (0.05 rad, T = 8 s), batched."""
    X0 = [initial_state(loop, 0.4, (0.05, -0.04, 0.02)), initial_state(loop, 0.05, (0.005, -0.004, 0.002))]
    main, small = simulate_batch([loop, loop], X0, t_final, ["main run", "small run"], tolerances=tolerances)
    keep = small.t <= 8.0 + 1e-12
    small.t, small.X = small.t[keep], small.X[keep]
    return main, small


@shared_memo(maxsize=4)
def e3_runs(loop: PfpLoop, t_final: float = 20.0, tolerances: Tolerances = DEFAULT_TOLERANCES):
    """O10: E3 from R(0) = I, p(0) = (0.1, −0.05, 0.02), δ(0) = K⁻¹w_d, I_w(0) = 0, v(0) = 0, three ω(0)."""
    X0 = []
    for omega in E3_OMEGAS:
        X0.append(np.concatenate([[1.0, 0, 0, 0], [0.1, -0.05, 0.02], omega, [0, 0, 0], np.zeros(6),
                                  [float(w / k) for w, k in zip(loop.w_d, loop.env.K_diag)]]))
    return simulate_batch([loop] * 3, X0, t_final, [f"E3, ω(0) = {w}" for w in E3_OMEGAS], tolerances=tolerances)


def scan_runs(loops, labels, t_final: float = 8.0, tolerances: Tolerances = DEFAULT_TOLERANCES):
    """O26: the small initial condition for every loop of a scan (one environment), batched."""
    X0 = [initial_state(lp, 0.05, (0.005, -0.004, 0.002)) for lp in loops]
    return simulate_batch(loops, X0, t_final, labels, tolerances=tolerances)


def errors(run: Run) -> dict:
    """Position, orientation and wrench errors against T∞ and w_d along a run."""
    lp = run.loop
    q = run.quaternion()
    q_hat = qmul(q, qconj(np.array([float(v) for v in lp.q_inf])))
    angle = 2 * np.arctan2(np.linalg.norm(q_hat[:, 1:], axis=-1), np.abs(q_hat[:, 0]))
    p = run.X[:, 4:7]
    delta = run.X[:, 19:25] if lp.env.has_state else None
    w = lp.env.wrench(rotation(q), p, delta)
    return {"position": np.array([float(v) for v in lp.p_inf]) - p, "angle": angle,
            "wrench": np.array([float(v) for v in lp.w_d]) - w, "w": w, "q_hat": q_hat}
