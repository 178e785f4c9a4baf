"""scipy's Radau IIA (order 5), step for step, as one compiled loop.

The cross-checks and the precise tracking runs integrate with Radau, whose
Python bookkeeping per step (the Newton iterations of the collocation system,
the finite-difference Jacobian, the LU factors) costs far more than the
compiled right-hand side. This is ``scipy.integrate.Radau`` as ``solve_ivp``
drives it with a dense finite-difference Jacobian: the same tableau and
transformation (read from the installed scipy), initial step, Newton
iteration and its stopping rules, adaptive difference increments (scipy's
``num_jac``), step-size prediction, Jacobian reuse, dense output, t_eval
sampling and event detection. LU factors are Gaussian elimination with
LAPACK's pivot choice; sums may be ordered differently, so runs agree with
scipy's to rounding, and a test holds them to it.

The right-hand side is a batched kernel of ``engine.compiled``, passed as a
first-class function; the loop itself is ``engine.radau_loop``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np


__all__ = ["RadauRun", "radau", "FINISHED", "TOO_SMALL_STEP", "EVENT"]

FINISHED, TOO_SMALL_STEP, EVENT = 0, -1, 1

@dataclass
class RadauRun:
    """A run as ``solve_ivp(method="Radau", t_eval=..., events=...)`` reports it: samples ``t`` and ``y`` (one column
    per sample), ``status`` (0 finished, -1 step too small, 1 the divergence event), ``t_last``, the event's time
    and state when there was one, and the cost (``nfev`` single calls, ``jacobian_calls`` column batches, LU
    factorisations and steps)."""

    t: np.ndarray
    y: np.ndarray
    status: int
    t_last: float
    nfev: int
    jacobian_calls: int
    lu_factorisations: int
    steps: int
    t_event: float | None = None
    y_event: np.ndarray | None = None

    @property
    def message(self) -> str:
        return {FINISHED: "The solver successfully reached the end of the integration interval.",
                TOO_SMALL_STEP: "Required step size is less than spacing between numbers.",
                EVENT: "A termination event occurred."}[self.status]


@functools.lru_cache(maxsize=1)
def _tableau():
    from scipy.integrate._ivp import radau as scipy_radau

    def array(a):
        return np.ascontiguousarray(a, dtype=float)

    mu = complex(scipy_radau.MU_COMPLEX)
    return (array(scipy_radau.C), array(scipy_radau.E), array(scipy_radau.T), array(scipy_radau.TI),
            array(scipy_radau.P), float(scipy_radau.MU_REAL), mu.real, mu.imag)


def radau(kernel, P, runs: int, y0, t_final: float, *, rtol: float, atol: float, max_step: float = np.inf,
          t_eval=None, divergence_bound: float = np.inf) -> RadauRun:
    """Integrate the ``runs`` stacked runs of a batched ``kernel`` (with their parameter rows ``P``) from t = 0 to
    ``t_final`` as ``solve_ivp(method="Radau", t_eval=..., vectorized=True)`` does, with its terminal event
    ``divergence_bound − max|y|`` (no event for an infinite bound): the event's time is found by brentq on the
    step's dense output, as scipy finds it."""
    from lyapcert.engine.radau_loop import integrate  # compiled on first import, or read from numba's cache

    y0 = np.ascontiguousarray(y0, dtype=float).ravel()
    t_eval = np.ascontiguousarray(np.linspace(0.0, t_final, 2) if t_eval is None else t_eval, dtype=float)
    rtol = max(float(rtol), 100 * np.finfo(float).eps)
    P = np.ascontiguousarray(P, dtype=float)
    (status, t_last, ys, samples, nfev, jac_calls, n_lu, steps, Q, y_old, t_old,
     h) = integrate(kernel, P, int(runs), 0.0, float(t_final), y0, rtol, float(atol), float(max_step), t_eval,
                    float(divergence_bound), *_tableau())
    t_out, y_out = t_eval[:samples].copy(), ys[:samples]
    t_event = y_event = None
    if status == EVENT:
        from scipy.optimize import brentq

        def dense(at):
            x = (at - t_old) / h
            return y_old + Q @ np.array([x, x * x, x * x * x])

        eps = np.finfo(float).eps
        t_event = float(brentq(lambda at: divergence_bound - np.max(np.abs(dense(at))), t_old, t_last,
                               xtol=4 * eps, rtol=4 * eps))
        y_event = dense(t_event)
        later = t_eval[samples:]
        within = later[later <= t_event]
        t_out = np.concatenate([t_out, within])
        y_out = np.vstack([y_out] + [dense(at)[None, :] for at in within])
        t_last = t_event
    return RadauRun(t_out, np.ascontiguousarray(y_out.T), int(status), float(t_last), int(nfev), int(jac_calls),
                    int(n_lu), int(steps), t_event, y_event)
