"""The compiled loop of engine.radau: scipy's Radau IIA with a dense finite-difference Jacobian, for a batched
kernel of engine.compiled passed as a first-class function.

A module of its own, imported only when a Radau run starts: its functions are compiled on import, or loaded
from numba's cache of this file's compilations, so the loop compiles once per installation, not once per process.
numba re-validates that cache by this file's stamp only: a cached function keeps the globals it was compiled
with and does not see changes in other files. So every constant the loop reads is written here, and everything
this file calls is defined here; tests/test_radau.py holds the constants to the installed scipy's.
"""

import numba
import numpy as np
from numba import types

# scipy.integrate._ivp: common.EPS, radau.NEWTON_MAXITER / MIN_FACTOR / MAX_FACTOR, common.NUM_JAC_*
EPS = 2.220446049250313e-16
NEWTON_MAXITER = 6
MIN_STEP_FACTOR, MAX_STEP_FACTOR = 0.2, 10.0
DIFF_REJECT, DIFF_SMALL, DIFF_BIG = EPS ** 0.875, EPS ** 0.75, EPS ** 0.25
MIN_FACTOR = 1e3 * EPS
FACTOR_INCREASE, FACTOR_DECREASE = 10.0, 0.1

_jit = numba.njit(cache=True, fastmath=False, error_model="numpy")


def _signature():
    f64, i64, vector, matrix = types.float64, types.int64, types.float64[::1], types.float64[:, ::1]
    rhs = types.FunctionType(types.void(f64, matrix, matrix, matrix))
    result = types.Tuple((i64, f64, matrix, i64, i64, i64, i64, i64, matrix, vector, f64, f64))
    return result(rhs, matrix, i64, f64, f64, vector, f64, f64, f64, vector, f64,
                  vector, vector, matrix, matrix, matrix, f64, f64, f64)


@_jit
def rhs(f, P, runs, t, y):
    width = y.size // runs
    out = np.empty((runs, width))
    f(t, y.reshape((runs, width)), P, out)
    return out.reshape(y.size)


@_jit
def times(M, X):  # M · X for the 3 × 3 transformations of the collocation system, as scipy's dot
    out = np.empty((M.shape[0], X.shape[1]))
    for i in range(M.shape[0]):
        for j in range(X.shape[1]):
            total = 0.0
            for r in range(M.shape[1]):
                total += M[i, r] * X[r, j]
            out[i, j] = total
    return out


@_jit
def rms_scaled(x, scale):  # scipy's norm(x / scale)
    total = 0.0
    for j in range(x.size):
        q = x[j] / scale[j]
        total += q * q
    return np.sqrt(total) / x.size ** 0.5


@_jit
def lu_factor(A):  # in place, partial pivoting with LAPACK's choice (first largest |re| + |im|)
    size = A.shape[0]
    piv = np.empty(size, np.int64)
    for k in range(size):
        p = k
        best = abs(A[k, k].real) + abs(A[k, k].imag)
        for i in range(k + 1, size):
            value = abs(A[i, k].real) + abs(A[i, k].imag)
            if value > best:
                best = value
                p = i
        piv[k] = p
        if p != k:
            for c in range(size):
                swap = A[k, c]
                A[k, c] = A[p, c]
                A[p, c] = swap
        if A[k, k] != 0:
            for i in range(k + 1, size):
                A[i, k] = A[i, k] / A[k, k]
                for c in range(k + 1, size):
                    A[i, c] -= A[i, k] * A[k, c]
    return piv


@_jit
def lu_solve(LU, piv, b):
    size = LU.shape[0]
    x = b.copy()
    for k in range(size):
        p = piv[k]
        if p != k:
            swap = x[k]
            x[k] = x[p]
            x[p] = swap
    for i in range(size):
        for c in range(i):
            x[i] -= LU[i, c] * x[c]
    for i in range(size - 1, -1, -1):
        for c in range(i + 1, size):
            x[i] -= LU[i, c] * x[c]
        x[i] = x[i] / LU[i, i]
    return x


@_jit
def columns_at(f, P, runs, t, y, h, which):  # f(y + h_j e_j) for the columns ``which``: scipy's one vectorized call
    out = np.empty((y.size, which.size))
    for a in range(which.size):
        j = which[a]
        shifted = y.copy()
        shifted[j] = y[j] + h[j]
        value = rhs(f, P, runs, t, shifted)
        for i in range(y.size):
            out[i, a] = value[i]
    return out


@_jit
def minus(f_at, fy):
    out = np.empty(f_at.shape)
    for i in range(f_at.shape[0]):
        for a in range(f_at.shape[1]):
            out[i, a] = f_at[i, a] - fy[i]
    return out


@_jit
def column_max(diff, fy, f_at, which):  # scipy's max_diff and scale per column
    count = which.size
    max_diff = np.empty(count)
    scale = np.empty(count)
    for a in range(count):
        m = 0
        for i in range(diff.shape[0]):
            if abs(diff[i, a]) > abs(diff[m, a]):
                m = i
        max_diff[a] = abs(diff[m, a])
        scale[a] = max(abs(fy[m]), abs(f_at[m, a]))
    return max_diff, scale


@_jit
def num_jac(f, P, runs, t, y, fy, factor, atol):  # scipy's dense num_jac, with its adaptive increments
    size = y.size
    factor = factor.copy()
    y_scale = np.empty(size)
    h = np.empty(size)
    for j in range(size):
        sign = 1.0 if fy[j] >= 0 else -1.0
        y_scale[j] = sign * max(atol, abs(y[j]))
        h[j] = (y[j] + factor[j] * y_scale[j]) - y[j]
        while h[j] == 0:
            factor[j] *= 10
            h[j] = (y[j] + factor[j] * y_scale[j]) - y[j]
    every = np.arange(size)
    f_at = columns_at(f, P, runs, t, y, h, every)
    diff = minus(f_at, fy)
    calls = 1
    max_diff, scale = column_max(diff, fy, f_at, every)
    small = 0
    for j in range(size):
        if max_diff[j] < DIFF_REJECT * scale[j]:
            small += 1
    if small > 0:
        ind = np.empty(small, np.int64)
        a = 0
        for j in range(size):
            if max_diff[j] < DIFF_REJECT * scale[j]:
                ind[a] = j
                a += 1
        new_factor = np.empty(small)
        h_new = np.empty(size)
        for a in range(small):
            j = ind[a]
            new_factor[a] = FACTOR_INCREASE * factor[j]
            h_new[j] = (y[j] + new_factor[a] * y_scale[j]) - y[j]
        f_new_at = columns_at(f, P, runs, t, y, h_new, ind)
        diff_new = minus(f_new_at, fy)
        calls += 1
        max_diff_new, scale_new = column_max(diff_new, fy, f_new_at, ind)
        for a in range(small):
            j = ind[a]
            if max_diff[j] * scale_new[a] < max_diff_new[a] * scale[j]:
                factor[j] = new_factor[a]
                h[j] = h_new[j]
                for i in range(size):
                    diff[i, j] = diff_new[i, a]
                scale[j] = scale_new[a]
                max_diff[j] = max_diff_new[a]
    for j in range(size):
        for i in range(size):
            diff[i, j] /= h[j]
    for j in range(size):
        if max_diff[j] < DIFF_SMALL * scale[j]:
            factor[j] *= FACTOR_INCREASE
        elif max_diff[j] > DIFF_BIG * scale[j]:
            factor[j] *= FACTOR_DECREASE
        factor[j] = max(factor[j], MIN_FACTOR)
    return diff, factor, calls


@_jit
def predict_factor(h_abs, h_abs_old, error_norm, error_norm_old):  # negative "old": scipy's None
    if error_norm_old < 0 or h_abs_old < 0 or error_norm == 0:
        multiplier = 1.0
    else:
        multiplier = h_abs / h_abs_old * (error_norm_old / error_norm) ** 0.25
    return min(1.0, multiplier) * error_norm ** -0.25


@_jit
def dense(Q, y_old, t_old, h, at):
    x = (at - t_old) / h
    out = y_old.copy()
    for i in range(y_old.size):
        out[i] += Q[i, 0] * x + Q[i, 1] * (x * x) + Q[i, 2] * (x * x * x)
    return out


@_jit
def event_value(y, bound):
    largest = 0.0
    for j in range(y.size):
        largest = max(largest, abs(y[j]))
    return bound - largest


@numba.njit(_signature(), cache=True, fastmath=False, error_model="numpy")
def integrate(f, P, runs, t0, t_bound, y0, rtol, atol, max_step, t_eval, bound,
              C, E, T, TI, P_DENSE, MU_REAL, MU_COMPLEX_RE, MU_COMPLEX_IM):
    dim = y0.size
    mu_complex = complex(MU_COMPLEX_RE, MU_COMPLEX_IM)
    ti_complex = np.empty(3, np.complex128)
    for i in range(3):
        ti_complex[i] = complex(TI[1, i], TI[2, i])
    ys = np.empty((t_eval.size, dim))
    t = t0
    y = y0.copy()
    fy = rhs(f, P, runs, t, y)
    nfev = 1
    # select_initial_step for an error estimator of order 3
    interval = abs(t_bound - t0)
    scale = np.empty(dim)
    for j in range(dim):
        scale[j] = atol + abs(y[j]) * rtol
    d0 = rms_scaled(y, scale)
    d1 = rms_scaled(fy, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    f1 = rhs(f, P, runs, t0 + h0, y + h0 * fy)
    nfev += 1
    d2 = rms_scaled(f1 - fy, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 4.0)
    h_abs_state = min(100 * h0, h1, interval, max_step)
    h_abs_old_state = -1.0
    error_norm_old_state = -1.0
    newton_tol = max(10 * EPS / rtol, min(0.03, rtol ** 0.5))
    J, jac_factor, jac_calls = num_jac(f, P, runs, t, y, fy, np.full(dim, EPS ** 0.5), atol)
    current_jac = True
    LU_real = np.empty((dim, dim))
    LU_complex = np.empty((dim, dim), np.complex128)
    piv_real = np.empty(dim, np.int64)
    piv_complex = np.empty(dim, np.int64)
    have_lu = False
    have_sol = False
    Q = np.zeros((dim, 3))
    sol_t_old = t0
    sol_h = 1.0
    sol_y_old = y.copy()
    g = event_value(y, bound)
    sample = 0
    steps = 0
    status = 0
    n_lu = 0
    Z = np.zeros((3, dim))
    while t < t_bound:
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        if h_abs_state > max_step:
            h_abs = max_step
            h_abs_old = -1.0
            error_norm_old = -1.0
        elif h_abs_state < min_step:
            h_abs = min_step
            h_abs_old = -1.0
            error_norm_old = -1.0
        else:
            h_abs = h_abs_state
            h_abs_old = h_abs_old_state
            error_norm_old = error_norm_old_state
        rejected = False
        accepted = False
        n_iter = 0
        rate = -1.0
        error_norm = 0.0
        safety = 0.0
        t_new = t
        y_new = y
        h = 0.0
        while not accepted:
            if h_abs < min_step:
                status = -1
                break
            t_new = t + h_abs
            if t_new - t_bound > 0:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            Z0 = np.zeros((3, dim))
            if have_sol:
                for s in range(3):
                    guess = dense(Q, sol_y_old, sol_t_old, sol_h, t + h * C[s])
                    for j in range(dim):
                        Z0[s, j] = guess[j] - y[j]
            for j in range(dim):
                scale[j] = atol + abs(y[j]) * rtol
            converged = False
            while not converged:
                if not have_lu:
                    for i in range(dim):
                        for c in range(dim):
                            LU_real[i, c] = -J[i, c]
                            LU_complex[i, c] = -J[i, c]
                        LU_real[i, i] += MU_REAL / h
                        LU_complex[i, i] += mu_complex / h
                    piv_real = lu_factor(LU_real)
                    piv_complex = lu_factor(LU_complex)
                    n_lu += 2
                    have_lu = True
                # solve_collocation_system
                m_real = MU_REAL / h
                m_complex = mu_complex / h
                W = times(TI, Z0)
                Z = Z0.copy()
                F = np.empty((3, dim))
                dW = np.empty((3, dim))
                dW_norm_old = -1.0
                converged = False
                rate = -1.0
                n_iter = 0
                for k in range(NEWTON_MAXITER):
                    n_iter = k + 1
                    finite = True
                    for i in range(3):
                        value = rhs(f, P, runs, t + h * C[i], y + Z[i])
                        nfev += 1
                        for j in range(dim):
                            F[i, j] = value[j]
                            if not np.isfinite(value[j]):
                                finite = False
                    if not finite:
                        break
                    f_real = np.empty(dim)
                    f_complex = np.empty(dim, np.complex128)
                    for j in range(dim):
                        total = 0.0
                        total_c = 0.0 + 0.0j
                        for r in range(3):
                            total += F[r, j] * TI[0, r]
                            total_c += F[r, j] * ti_complex[r]
                        f_real[j] = total - m_real * W[0, j]
                        f_complex[j] = total_c - m_complex * (W[1, j] + 1j * W[2, j])
                    dW_real = lu_solve(LU_real, piv_real, f_real)
                    dW_complex = lu_solve(LU_complex, piv_complex, f_complex)
                    squares = 0.0
                    for j in range(dim):
                        dW[0, j] = dW_real[j]
                        dW[1, j] = dW_complex[j].real
                        dW[2, j] = dW_complex[j].imag
                        for i in range(3):
                            q = dW[i, j] / scale[j]
                            squares += q * q
                    dW_norm = np.sqrt(squares) / (3 * dim) ** 0.5
                    if dW_norm_old >= 0:
                        rate = dW_norm / dW_norm_old
                    if rate >= 0 and (rate >= 1 or rate ** (NEWTON_MAXITER - k) / (1 - rate) * dW_norm > newton_tol):
                        break
                    W += dW
                    Z = times(T, W)
                    if dW_norm == 0 or (rate >= 0 and rate / (1 - rate) * dW_norm < newton_tol):
                        converged = True
                        break
                    dW_norm_old = dW_norm
                if not converged:
                    if current_jac:
                        break
                    J, jac_factor, calls = num_jac(f, P, runs, t, y, fy, jac_factor, atol)
                    jac_calls += calls
                    current_jac = True
                    have_lu = False
            if not converged:
                h_abs *= 0.5
                have_lu = False
                continue
            y_new = y + Z[2]
            ZE = np.empty(dim)
            for j in range(dim):
                total = 0.0
                for r in range(3):
                    total += Z[r, j] * E[r]
                ZE[j] = total / h
            error = lu_solve(LU_real, piv_real, fy + ZE)
            for j in range(dim):
                scale[j] = atol + max(abs(y[j]), abs(y_new[j])) * rtol
            error_norm = rms_scaled(error, scale)
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            if rejected and error_norm > 1:
                error = lu_solve(LU_real, piv_real, rhs(f, P, runs, t, y + error) + ZE)
                nfev += 1
                error_norm = rms_scaled(error, scale)
            if error_norm > 1:
                factor = predict_factor(h_abs, h_abs_old, error_norm, error_norm_old)
                h_abs *= max(MIN_STEP_FACTOR, safety * factor)
                have_lu = False
                rejected = True
            else:
                accepted = True
        if status == -1:
            break
        steps += 1
        recompute_jac = n_iter > 2 and rate > 1e-3
        factor = predict_factor(h_abs, h_abs_old, error_norm, error_norm_old)
        factor = min(MAX_STEP_FACTOR, safety * factor)
        if not recompute_jac and factor < 1.2:
            factor = 1.0
        else:
            have_lu = False
        f_new = rhs(f, P, runs, t_new, y_new)
        nfev += 1
        if recompute_jac:
            J, jac_factor, calls = num_jac(f, P, runs, t_new, y_new, f_new, jac_factor, atol)
            jac_calls += calls
            current_jac = True
        else:
            current_jac = False
        h_abs_old_state = h_abs_state
        error_norm_old_state = error_norm
        h_abs_state = h_abs * factor
        # the step's dense output: Q = Z^T P
        for i in range(dim):
            for c in range(3):
                total = 0.0
                for r in range(3):
                    total += Z[r, i] * P_DENSE[r, c]
                Q[i, c] = total
        sol_t_old = t
        sol_h = t_new - t
        sol_y_old = y.copy()
        have_sol = True
        g_new = event_value(y_new, bound)
        if (g <= 0 and g_new >= 0) or (g >= 0 and g_new <= 0):
            t = t_new
            y = y_new
            fy = f_new
            status = 1  # the caller finds the root on this step's dense output, as solve_ivp does
            break
        g = g_new
        while sample < t_eval.size and t_eval[sample] <= t_new:
            ys[sample] = dense(Q, sol_y_old, sol_t_old, sol_h, t_eval[sample])
            sample += 1
        t = t_new
        y = y_new
        fy = f_new
    return status, t, ys, sample, nfev, jac_calls, n_lu, steps, Q, sol_y_old, sol_t_old, sol_h
