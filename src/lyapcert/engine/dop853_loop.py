"""The compiled loop of engine.dop853: scipy's DOP853 for a batched kernel of engine.compiled, passed as a
first-class function.

A module of its own, imported only when a DOP853 run starts: its functions are compiled on import, or loaded from
numba's cache of this file's compilations, so the loop compiles once per installation, not once per process.
numba re-validates that cache by this file's stamp only: a cached function keeps the globals it was compiled with
and does not see changes in other files. So every constant the loop reads is written here, and everything this
file calls is defined here (the two loops' small helpers are repeated on purpose); tests/test_dop853.py holds
the constants to the installed scipy's.
"""

import numba
import numpy as np
from numba import types

SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0  # scipy.integrate._ivp.rk's
ERROR_EXPONENT = -1.0 / 8.0  # DOP853's error estimator is of order 7

_jit = numba.njit(cache=True, fastmath=False, error_model="numpy")


def _signature():
    f64, i64, vector, matrix = types.float64, types.int64, types.float64[::1], types.float64[:, ::1]
    rhs = types.FunctionType(types.void(f64, matrix, matrix, matrix))
    tableau = (matrix, vector, vector, vector, vector, matrix, matrix, vector)
    result = types.Tuple((i64, f64, matrix, i64, i64, i64))
    return result(rhs, matrix, i64, f64, f64, vector, f64, f64, f64, vector, f64, i64, *tableau)


@_jit
def rhs(f, P, runs, t, y):
    width = y.size // runs
    out = np.empty((runs, width))
    f(t, y.reshape((runs, width)), P, out)
    return out.reshape(y.size)


@_jit
def rms_scaled(x, scale):  # scipy's norm(x / scale): np.linalg.norm(x / scale) / sqrt(size)
    total = 0.0
    for j in range(x.size):
        q = x[j] / scale[j]
        total += q * q
    return np.sqrt(total) / x.size ** 0.5


@_jit
def combine(K, rows, a, y, h, out):  # out = y + (sum of a[r] K[r] over the first rows stages) h, as scipy
    for j in range(y.size):
        total = 0.0
        for r in range(rows):  # zero coefficients too: 0 inf is nan in scipy's dot, and must stay so
            total += a[r] * K[r, j]
        out[j] = y[j] + total * h
    return out


@numba.njit(_signature(), cache=True, fastmath=False, error_model="numpy")
def integrate(f, P, runs, t0, t_bound, y0, rtol, atol, max_step, t_eval, slack, max_steps,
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
    fy = rhs(f, P, runs, t, y)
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
    f1 = rhs(f, P, runs, t0 + h0, y1)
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
                K[s] = rhs(f, P, runs, t + C[s] * h, combine(K, s, A[s], y, h, np.empty(dim)))
            nfev += stages - 1
            y_new = combine(K, stages, B, y, h, np.empty(dim))
            f_new = rhs(f, P, runs, t + h, y_new)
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
                K[s] = rhs(f, P, runs, t + CX[e] * h, combine(K, s, AX[e], y, h, np.empty(dim)))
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
