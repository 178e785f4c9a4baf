"""The compiled DOP853 against scipy's: the same steps (right-hand-side calls), samples and values to rounding."""

import numpy as np
import pytest
import sympy
from hypothesis import given, settings, strategies as st
from scipy.integrate import solve_ivp

from lyapcert.engine.compiled import compile_batch
from lyapcert.engine.dop853 import FINISHED, STEP_BUDGET, TOO_SMALL_STEP, dop853

t, x, v = sympy.symbols("t x v", real=True)
a11, a12, a21, a22, mu = sympy.symbols("a11 a12 a21 a22 mu", real=True)


@pytest.fixture(scope="module")
def van_der_pol():
    return compile_batch(t, [x, v], [mu], [v, mu * (1 - x ** 2) * v - x + sympy.sin(t) / 10])


@pytest.fixture(scope="module")
def linear():
    return compile_batch(t, [x, v], [a11, a12, a21, a22], [a11 * x + a12 * v, a21 * x + a22 * v])


def _scipy(batch, P, y0, t_final, **options):
    runs = P.shape[0]
    with np.errstate(all="ignore"):  # tiny states underflow scipy's error norm to 0/0, as they do ours
        return solve_ivp(lambda s, y: batch(s, y.reshape(runs, -1), P).ravel(), (0.0, t_final), y0,
                         method="DOP853", **options)


def test_stacked_runs_take_scipys_steps(van_der_pol):
    P = np.array([[3.0], [0.5], [8.0]])
    y0 = np.array([2.0, 0.0, 0.1, -1.0, -1.5, 2.0])
    t_eval = np.linspace(0.0, 15.0, 1501)
    ours = dop853(van_der_pol.kernel, P, 3, y0, 15.0, rtol=1e-9, atol=1e-11, t_eval=t_eval)
    theirs = _scipy(van_der_pol, P, y0, 15.0, rtol=1e-9, atol=1e-11, t_eval=t_eval)
    assert ours.status == FINISHED and theirs.status == 0
    assert ours.nfev == theirs.nfev  # every step accepted or rejected alike, every dense output alike
    np.testing.assert_array_equal(ours.t, theirs.t)
    np.testing.assert_allclose(ours.y, theirs.y, rtol=1e-10, atol=1e-12)


def test_max_step_and_the_final_sample(van_der_pol):
    P = np.array([[1.0]])
    t_eval = np.array([0.0, 0.25, 1.0, 2.0])
    ours = dop853(van_der_pol.kernel, P, 1, [1.0, 1.0], 2.0, rtol=1e-8, atol=1e-10, max_step=0.01,
                  t_eval=t_eval)
    theirs = _scipy(van_der_pol, P, np.array([1.0, 1.0]), 2.0, rtol=1e-8, atol=1e-10, max_step=0.01, t_eval=t_eval)
    assert ours.nfev == theirs.nfev and ours.steps >= 200
    np.testing.assert_allclose(ours.y, theirs.y, rtol=1e-12, atol=1e-14)
    assert ours.y[:, 0].tolist() == [1.0, 1.0]  # the first sample is the initial state itself


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-3, 3, allow_subnormal=False), min_size=4, max_size=4), st.floats(-2, 2, allow_subnormal=False), st.floats(-2, 2, allow_subnormal=False),
       st.sampled_from([1e-6, 1e-9, 1e-11]))
def test_random_linear_systems_agree_with_scipy(linear, entries, x0, v0, rtol):
    P = np.array([entries])
    y0 = np.array([x0, v0])
    ours = dop853(linear.kernel, P, 1, y0, 3.0, rtol=rtol, atol=rtol * 1e-2)
    theirs = _scipy(linear, P, y0, 3.0, rtol=rtol, atol=rtol * 1e-2, t_eval=[0.0, 3.0])
    assert ours.status == FINISHED
    assert abs(ours.nfev - theirs.nfev) <= 16  # a borderline accept/reject may flip under other rounding
    scale = max(1.0, float(np.max(np.abs(theirs.y))))
    np.testing.assert_allclose(ours.y, theirs.y, rtol=0, atol=1e-9 * scale)


def test_a_blow_up_fails_where_scipy_does():
    blow_up = compile_batch(t, [x], [], [x ** 2])  # x = 1/(1 − t) leaves every bound before t = 1
    P = np.empty((1, 0))
    ours = dop853(blow_up.kernel, P, 1, [1.0], 2.0, rtol=1e-9, atol=1e-12)
    theirs = _scipy(blow_up, P, np.array([1.0]), 2.0, rtol=1e-9, atol=1e-12)
    assert theirs.status == -1 and ours.status == TOO_SMALL_STEP
    assert "step size" in ours.message
    assert ours.t_last == pytest.approx(float(theirs.t[-1]), rel=1e-9)
    assert abs(ours.t_last - 1.0) < 1e-6  # at the pole


def test_the_step_budget_stops_after_its_steps_samples(van_der_pol):
    P = np.array([[1.0]])
    t_eval = np.linspace(0.0, 2.0, 201)
    run = dop853(van_der_pol.kernel, P, 1, [1.0, 1.0], 2.0, rtol=1e-9, atol=1e-11, max_step=0.01,
                 t_eval=t_eval, max_steps=30)
    assert run.status == STEP_BUDGET and run.steps == 30
    assert run.t_last == pytest.approx(0.30, abs=1e-9) and run.t[-1] <= run.t_last
    assert run.y.shape == (2, run.t.size)


def test_a_kernel_may_keep_memory_in_its_parameter_row():
    """Paper 000's field records a member's event in its parameter row: the calls come in scipy's order, so the
    events (and the frozen members' values) are scipy's."""
    import numba

    @numba.njit
    def freezing(s, X, P, out):  # each member grows until it passes P[0, 0]; then it freezes, and says when
        for k in range(X.shape[1]):
            if P[0, 1 + k] != 0.0:
                out[0, k] = 0.0
            elif X[0, k] > P[0, 0]:
                P[0, 1 + k], P[0, 3 + k] = 1.0, s
                out[0, k] = 0.0
            else:
                out[0, k] = X[0, k]

    freezing.compile("(float64, float64[:, ::1], float64[:, ::1], float64[:, ::1])")
    row = np.array([[2.0, 0.0, 0.0, 0.0, 0.0]])
    t_eval = np.linspace(0.0, 3.0, 31)
    run = dop853(freezing, row, 1, [1.0, 0.5], 3.0, rtol=1e-9, atol=1e-12, t_eval=t_eval)
    scipy_row = np.array([[2.0, 0.0, 0.0, 0.0, 0.0]])

    def f(s, y):
        out = np.empty((1, 2))
        freezing(s, y.reshape(1, 2), scipy_row, out)
        return out.ravel()

    theirs = solve_ivp(f, (0.0, 3.0), np.array([1.0, 0.5]), method="DOP853", rtol=1e-9, atol=1e-12, t_eval=t_eval)
    assert run.status == FINISHED and row[0, 1:3].tolist() == [1.0, 1.0]
    assert run.nfev == theirs.nfev
    # the step sizes agree to the rounding of the error estimate (its coefficients cancel), about 1e-8
    np.testing.assert_allclose(row[0, 3:], scipy_row[0, 3:], rtol=1e-7)
    assert np.log(2.0) < row[0, 3] < row[0, 4] and np.log(4.0) < row[0, 4]  # past the crossing, at an evaluation
    np.testing.assert_allclose(run.y, theirs.y, rtol=1e-7)  # frozen where the member froze


def test_the_loops_constants_are_the_installed_scipys():
    """The compiled loop's file holds scipy's constants as literals (numba's cache keeps a file's globals)."""
    from scipy.integrate import DOP853
    from scipy.integrate._ivp import rk

    from lyapcert.engine import dop853_loop

    assert (dop853_loop.SAFETY, dop853_loop.MIN_FACTOR, dop853_loop.MAX_FACTOR) == (rk.SAFETY, rk.MIN_FACTOR,
                                                                                   rk.MAX_FACTOR)
    assert dop853_loop.ERROR_EXPONENT == -1 / (DOP853.error_estimator_order + 1)
