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

The right-hand side is a numba-compiled function passed as a first-class
function, so the loop compiles once per calling convention and process, not
once per model. Its calls happen in the same order as scipy's, which matters
for a field that keeps state across calls (paper 000's freezing of a member).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from lyapcert.engine.compiled import compile_source

__all__ = ["Dop853Run", "dop853", "FINISHED", "TOO_SMALL_STEP", "STEP_BUDGET"]

#: solver outcomes, as scipy's OdeSolver reports them
FINISHED, TOO_SMALL_STEP, STEP_BUDGET = 0, -1, 2

_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_ERROR_EXPONENT = -1.0 / 8.0  # DOP853's error estimator is of order 7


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


#: the integrator's source: one loop for every right-hand side of one calling convention (``{context}``: the
#: arguments after f, which must not reuse the loop's own names; ``{call}``: the body of ``rhs``, which returns ẏ as a
#: new 1-d array). The helpers are compiled functions of their own, called, not inlined: numba inlines closures
#: at every call site, which made the loop take several times as long to compile
_SOURCE = """
def rhs(f, {context}, t, y):
{call}


def rms_scaled(x, scale):  # scipy's norm(x / scale): np.linalg.norm(x / scale) / sqrt(size)
    total = 0.0
    for j in range(x.size):
        q = x[j] / scale[j]
        total += q * q
    return np.sqrt(total) / x.size ** 0.5


def combine(K, rows, a, y, h, out):  # out = y + (sum of a[r] K[r] over the first rows stages) h, as scipy
    for j in range(y.size):
        total = 0.0
        for r in range(rows):  # zero coefficients too: 0 inf is nan in scipy's dot, and must stay so
            total += a[r] * K[r, j]
        out[j] = y[j] + total * h
    return out


def integrate(f, {context}, t0, t_bound, y0, rtol, atol, max_step, t_eval, slack, max_steps,
              A, B, C, E3, E5, D, AX, CX):
    dim = y0.size
    stages = B.size
    extra = AX.shape[0]
    K = np.empty((stages + 1 + extra, dim))
    ys = np.empty((t_eval.size, dim))
    scale = np.empty(dim)
    F = np.empty((7, dim))
    t = t0
    y = y0.copy()
    fy = rhs(f, {context}, t, y)
    nfev = 1
    # the initial step of Hairer, Norsett and Wanner, Sec. II.4, as scipy's select_initial_step has it
    interval = abs(t_bound - t0)
    for j in range(dim):
        scale[j] = atol + abs(y[j]) * rtol
    d0 = rms_scaled(y, scale)
    d1 = rms_scaled(fy, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    y1 = np.empty(dim)
    for j in range(dim):
        y1[j] = y[j] + h0 * fy[j]
    f1 = rhs(f, {context}, t0 + h0, y1)
    nfev += 1
    for j in range(dim):
        y1[j] = f1[j] - fy[j]
    d2 = rms_scaled(y1, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    h_abs = min(100 * h0, h1, interval, max_step)
    sample = 0
    steps = 0
    status = 0
    while t < t_bound:
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        accepted = False
        rejected = False
        h = 0.0
        t_new = t
        y_new = y
        f_new = fy
        while not accepted:
            if h_abs < min_step:
                status = -1
                break
            t_new = t + h_abs
            if t_new - t_bound > 0:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            K[0] = fy
            for s in range(1, stages):
                K[s] = rhs(f, {context}, t + C[s] * h, combine(K, s, A[s], y, h, np.empty(dim)))
            nfev += stages - 1
            y_new = combine(K, stages, B, y, h, np.empty(dim))
            f_new = rhs(f, {context}, t + h, y_new)
            nfev += 1
            K[stages] = f_new
            e5 = 0.0
            e3 = 0.0
            for j in range(dim):
                sc = atol + max(abs(y[j]), abs(y_new[j])) * rtol
                a5 = 0.0
                a3 = 0.0
                for r in range(stages + 1):
                    a5 += E5[r] * K[r, j]
                    a3 += E3[r] * K[r, j]
                a5 /= sc
                a3 /= sc
                e5 += a5 * a5
                e3 += a3 * a3
            e5 = np.sqrt(e5) ** 2  # scipy squares np.linalg.norm
            e3 = np.sqrt(e3) ** 2
            if e5 == 0 and e3 == 0:
                error_norm = 0.0
            else:
                error_norm = abs(h) * e5 / np.sqrt((e5 + 0.01 * e3) * dim)
            if error_norm < 1:
                if error_norm == 0:
                    factor = MAX_FACTOR
                else:
                    factor = min(MAX_FACTOR, SAFETY * error_norm ** ERROR_EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                accepted = True
            else:
                shrink = SAFETY * error_norm ** ERROR_EXPONENT
                # Python's max(0.2, nan) is 0.2: a non-finite error shrinks the step, as in scipy
                h_abs *= shrink if shrink > MIN_FACTOR else MIN_FACTOR
                rejected = True
        if status == -1:
            break
        steps += 1
        # the samples in (t, t_new] (and up to slack past it), from the step's dense output
        last = sample
        while last < t_eval.size and t_eval[last] <= t_new + slack:
            last += 1
        if last > sample:
            for e in range(extra):
                s = stages + 1 + e
                K[s] = rhs(f, {context}, t + CX[e] * h, combine(K, s, AX[e], y, h, np.empty(dim)))
            nfev += extra
            for j in range(dim):
                delta = y_new[j] - y[j]
                F[0, j] = delta
                F[1, j] = h * K[0, j] - delta
                F[2, j] = 2 * delta - h * (f_new[j] + K[0, j])
                for i in range(D.shape[0]):
                    total = 0.0
                    for r in range(K.shape[0]):
                        total += D[i, r] * K[r, j]
                    F[3 + i, j] = h * total
            for k in range(sample, last):
                x = (t_eval[k] - t) / h
                for j in range(dim):
                    value = 0.0
                    for i in range(7):
                        value += F[6 - i, j]
                        if i % 2 == 0:
                            value *= x
                        else:
                            value *= 1 - x
                    ys[k, j] = value + y[j]
            sample = last
        t = t_new
        y = y_new
        fy = f_new
        if steps >= max_steps:  # after the step's samples, as the step-budget loops it replaces did
            status = 2
            break
    return status, t, ys, sample, nfev, steps
"""

#: the calling conventions: a batched kernel ``f(t, X, P, out)`` of compiled.py (X read as runs × width), and
#: paper 000's reduced field ``f(t, y, n, p, reference, lagged, frozen, kind, when) -> ẏ`` with its event memory
CALLING_CONVENTIONS = {
    "kernel": ("P, runs", """    width = y.size // runs
    out = np.empty((runs, width))
    f(t, y.reshape((runs, width)), P, out)
    return out.reshape(y.size)"""),
    "field": ("n, p, reference, lagged, frozen, kind, when", """    return f(t, y, n, p, reference, lagged, frozen, kind, when)"""),
}


def _signature(convention: str):
    from numba import types

    f64, i64, vector, matrix = types.float64, types.int64, types.float64[::1], types.float64[:, ::1]
    if convention == "kernel":
        rhs = types.FunctionType(types.void(f64, matrix, matrix, matrix))
        context = (matrix, i64)
    else:
        rhs = types.FunctionType(vector(f64, vector, i64, vector, i64, types.boolean, types.boolean[::1],
                                        types.int64[::1], vector))
        context = (i64, vector, i64, types.boolean, types.boolean[::1], types.int64[::1], vector)
    tableau = (matrix, vector, vector, vector, vector, matrix, matrix, vector)
    result = types.Tuple((i64, f64, matrix, i64, i64, i64))
    return result(rhs, *context, f64, f64, vector, f64, f64, f64, vector, f64, i64, *tableau)


@functools.lru_cache(maxsize=None)
def _integrator(convention: str):
    """The integrator of one calling convention, compiled once per process: the right-hand side is a
    first-class function argument, so every kernel of that convention shares it."""
    context, call = CALLING_CONVENTIONS[convention]
    source = _SOURCE.replace("{context}", context).replace("{call}", call)
    constants = {"SAFETY": _SAFETY, "MIN_FACTOR": _MIN_FACTOR, "MAX_FACTOR": _MAX_FACTOR,
                 "ERROR_EXPONENT": _ERROR_EXPONENT}
    integrate = compile_source(source, "integrate", _signature(convention), constants)[0]
    integrate.disable_compile()  # a kernel must convert to the function type, not compile a copy of the loop
    return integrate


def dop853(convention: str, f, context: tuple, y0, t_final: float, *, rtol: float, atol: float,
           max_step: float = np.inf, t_eval=None, sample_slack: float = 0.0, max_steps: int | None = None) -> Dop853Run:
    """Integrate from t = 0 to ``t_final`` as ``solve_ivp(method="DOP853", t_eval=...)`` does, with the compiled
    right-hand side ``f`` of ``convention`` and its ``context`` (the arguments after the state):

    - ``"kernel"``: a :class:`~lyapcert.engine.compiled.BatchFunction`'s kernel, context ``(P, runs)``: the state
      holds ``runs`` stacked runs, each with its row of P;
    - ``"field"``: paper 000's reduced field, context ``(n, p, reference, lagged, frozen, kind, when)``.

    ``sample_slack``: also take a sample up to that far past a step's end in that step. ``max_steps``: stop with
    status 2 after that many accepted steps. rtol below scipy's floor of 100 ε is raised to it, as scipy does."""
    integrate = _integrator(convention)
    y0 = np.ascontiguousarray(y0, dtype=float).ravel()
    t_eval = np.ascontiguousarray(np.linspace(0.0, t_final, 2) if t_eval is None else t_eval, dtype=float)
    rtol = max(float(rtol), 100 * np.finfo(float).eps)
    budget = np.iinfo(np.int64).max if max_steps is None else int(max_steps)
    status, t_last, ys, samples, nfev, steps = integrate(f, *context, 0.0, float(t_final), y0, rtol, float(atol),
                                                        float(max_step), t_eval, float(sample_slack), budget,
                                                        *_tableau())
    return Dop853Run(t_eval[:samples].copy(), np.ascontiguousarray(ys[:samples].T), int(status), float(t_last),
                     int(nfev), int(steps))
