"""scipy's DOP853, step for step, as one compiled loop.

A stacked simulation takes tens of thousands of steps, twelve right-hand-side
calls each. With scipy's solver every call goes through Python (the solver's
bookkeeping, the wrappers, the array conversions), which costs several times
the compiled right-hand side itself. This is the same method as
``scipy.integrate.DOP853`` driven by ``solve_ivp``: the same tableau (read from
the installed scipy), the same initial step, the same error norm, step-size
control and dense output, and the same sampling of ``t_eval``. Only the order
of a few floating-point sums differs, so the runs agree with scipy's to
rounding, and a test holds them to it.

The right-hand side is a batched kernel of ``engine.compiled``, passed as a
first-class function, so one compiled loop serves every model; the loop itself
is ``engine.dop853_loop``. Its calls happen in the same order as scipy's, which
matters for a kernel that keeps state across calls (paper 000's freezing of a
member).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np


__all__ = ["Dop853Run", "dop853", "FINISHED", "TOO_SMALL_STEP", "STEP_BUDGET"]

#: solver outcomes, as scipy's OdeSolver reports them
FINISHED, TOO_SMALL_STEP, STEP_BUDGET = 0, -1, 2



@dataclass
class Dop853Run:
    """What ``solve_ivp`` returns of a run: the samples (``t``, ``y`` with one column per sample), how it ended
    (``status``: 0 finished, -1 step too small, 2 step budget spent), where (``t_last``) and what it cost."""

    t: np.ndarray
    y: np.ndarray  # (n, len(t))
    status: int
    t_last: float
    nfev: int
    steps: int

    @property
    def message(self) -> str:
        return {FINISHED: "The solver successfully reached the end of the integration interval.",
                TOO_SMALL_STEP: "Required step size is less than spacing between numbers.",
                STEP_BUDGET: "The step budget was spent."}[self.status]


@functools.lru_cache(maxsize=1)
def _tableau():
    from scipy.integrate import DOP853

    def array(a):
        return np.ascontiguousarray(a, dtype=float)

    return (array(DOP853.A), array(DOP853.B), array(DOP853.C), array(DOP853.E3), array(DOP853.E5),
            array(DOP853.D), array(DOP853.A_EXTRA), array(DOP853.C_EXTRA))


def dop853(kernel, P, runs: int, y0, t_final: float, *, rtol: float, atol: float, max_step: float = np.inf,
           t_eval=None, sample_slack: float = 0.0, max_steps: int | None = None) -> Dop853Run:
    """Integrate the ``runs`` stacked runs of a batched ``kernel`` (a
    :class:`~lyapcert.engine.compiled.BatchFunction`'s, with one parameter row of ``P`` per run) from t = 0 to
    ``t_final`` as ``solve_ivp(method="DOP853", t_eval=...)`` does. The kernel may keep state in P between calls
    (paper 000's field records its events there).

    ``sample_slack``: also take a sample up to that far past a step's end in that step. ``max_steps``: stop with
    status 2 after that many accepted steps. rtol below scipy's floor of 100 ε is raised to it, as scipy does."""
    from lyapcert.engine.dop853_loop import integrate  # compiled on first import, or read from numba's cache

    y0 = np.ascontiguousarray(y0, dtype=float).ravel()
    t_eval = np.ascontiguousarray(np.linspace(0.0, t_final, 2) if t_eval is None else t_eval, dtype=float)
    rtol = max(float(rtol), 100 * np.finfo(float).eps)
    budget = np.iinfo(np.int64).max if max_steps is None else int(max_steps)
    status, t_last, ys, samples, nfev, steps = integrate(kernel, P, int(runs), 0.0, float(t_final), y0, rtol,
                                                        float(atol), float(max_step), t_eval, float(sample_slack),
                                                        budget, *_tableau())
    return Dop853Run(t_eval[:samples].copy(), np.ascontiguousarray(ys[:samples].T), int(status), float(t_last),
                     int(nfev), int(steps))
