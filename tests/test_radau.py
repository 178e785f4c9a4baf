"""The compiled Radau against scipy's: the same calls, Jacobians, LU factorisations, samples, values and events."""

import numpy as np
import pytest
import sympy
from hypothesis import given, settings, strategies as st
from scipy.integrate import solve_ivp

from lyapcert.engine.compiled import compile_batch
from lyapcert.engine.radau import EVENT, FINISHED, TOO_SMALL_STEP, radau

t, x, v, mu, k1, k2 = sympy.symbols("t x v mu k1 k2", real=True)


@pytest.fixture(scope="module")
def van_der_pol():
    return compile_batch(t, [x, v], [mu], [v, mu * (1 - x ** 2) * v - x])


def _scipy(batch, P, y0, t_final, **options):
    runs = P.shape[0]

    def f(s, y):
        if y.ndim == 1:
            return batch(s, y.reshape(runs, -1), P).ravel()
        columns = y.shape[1]
        return batch(s, y.T.reshape(columns * runs, -1), np.tile(P, (columns, 1))).reshape(columns, -1).T

    with np.errstate(all="ignore"):  # tiny states underflow scipy's error norm, as they do ours
        return solve_ivp(f, (0.0, t_final), y0, method="Radau", vectorized=True, **options)


def test_a_stiff_stack_takes_scipys_steps(van_der_pol):
    P = np.array([[30.0], [1.0]])  # one stiff run and one mild one, stacked
    y0 = np.array([2.0, 0.0, 1.0, 0.5])
    t_eval = np.linspace(0.0, 20.0, 2001)
    ours = radau(van_der_pol.kernel, P, 2, y0, 20.0, rtol=1e-9, atol=1e-11, t_eval=t_eval)
    theirs = _scipy(van_der_pol, P, y0, 20.0, rtol=1e-9, atol=1e-11, t_eval=t_eval)
    assert ours.status == FINISHED and theirs.status == 0
    assert (ours.nfev, ours.jacobian_calls, ours.lu_factorisations) == (theirs.nfev, theirs.njev, theirs.nlu)
    np.testing.assert_array_equal(ours.t, theirs.t)
    np.testing.assert_allclose(ours.y, theirs.y, rtol=1e-10, atol=1e-12)


@settings(max_examples=20, deadline=None)
@given(st.floats(0.1, 200.0), st.floats(-2.5, 2.5, allow_subnormal=False), st.floats(-2.5, 2.5, allow_subnormal=False), st.sampled_from([1e-5, 1e-8, 1e-10]))
def test_random_van_der_pol_runs_agree_with_scipy(van_der_pol, stiffness, x0, v0, rtol):
    P = np.array([[stiffness]])
    y0 = np.array([x0, v0])
    ours = radau(van_der_pol.kernel, P, 1, y0, 5.0, rtol=rtol, atol=rtol * 1e-2, t_eval=np.array([0.0, 2.5, 5.0]))
    theirs = _scipy(van_der_pol, P, y0, 5.0, rtol=rtol, atol=rtol * 1e-2, t_eval=[0.0, 2.5, 5.0])
    assert ours.status == FINISHED
    assert abs(ours.nfev - theirs.nfev) <= 0.02 * theirs.nfev + 20  # a borderline decision may flip
    np.testing.assert_allclose(ours.y, theirs.y, rtol=0, atol=max(1e-6, 1e3 * rtol))


def test_the_divergence_event_is_found_where_scipy_finds_it():
    growth = compile_batch(t, [x, v], [], [v, x])  # x = cosh-like growth, past 1e3 near t = 7.6
    P = np.empty((1, 0))
    t_eval = np.linspace(0.0, 10.0, 101)
    ours = radau(growth.kernel, P, 1, [1.0, 0.0], 10.0, rtol=1e-9, atol=1e-11, t_eval=t_eval,
                 divergence_bound=1e3)

    def event(s, y):
        return 1e3 - np.max(np.abs(y))

    event.terminal = True
    theirs = _scipy(growth, P, np.array([1.0, 0.0]), 10.0, rtol=1e-9, atol=1e-11, t_eval=t_eval, events=event)
    assert theirs.status == 1 and ours.status == EVENT
    assert ours.t_event == pytest.approx(float(theirs.t_events[0][0]), rel=1e-12)
    np.testing.assert_allclose(ours.y_event, theirs.y_events[0][0], rtol=1e-10)
    np.testing.assert_array_equal(ours.t, theirs.t)
    np.testing.assert_allclose(ours.y, theirs.y, rtol=1e-10)
    assert np.max(np.abs(ours.y_event)) == pytest.approx(1e3, rel=1e-12)


def test_a_blow_up_fails_as_in_scipy():
    blow_up = compile_batch(t, [x], [], [x ** 2])
    P = np.empty((1, 0))
    ours = radau(blow_up.kernel, P, 1, [1.0], 2.0, rtol=1e-9, atol=1e-12)
    theirs = _scipy(blow_up, P, np.array([1.0]), 2.0, rtol=1e-9, atol=1e-12)
    assert theirs.status == -1 and ours.status == TOO_SMALL_STEP
    assert ours.t_last == pytest.approx(float(theirs.t[-1]), rel=1e-6)


def test_the_loops_constants_are_the_installed_scipys():
    """The compiled loop's file holds scipy's constants as literals (numba's cache keeps a file's globals)."""
    from scipy.integrate._ivp import common, radau as scipy_radau

    from lyapcert.engine import radau_loop

    assert radau_loop.EPS == common.EPS and radau_loop.NEWTON_MAXITER == scipy_radau.NEWTON_MAXITER
    assert (radau_loop.MIN_STEP_FACTOR, radau_loop.MAX_STEP_FACTOR) == (scipy_radau.MIN_FACTOR, scipy_radau.MAX_FACTOR)
    assert (radau_loop.DIFF_REJECT, radau_loop.DIFF_SMALL, radau_loop.DIFF_BIG, radau_loop.MIN_FACTOR) == (
        common.NUM_JAC_DIFF_REJECT, common.NUM_JAC_DIFF_SMALL, common.NUM_JAC_DIFF_BIG, common.NUM_JAC_MIN_FACTOR)
    assert (radau_loop.FACTOR_INCREASE, radau_loop.FACTOR_DECREASE) == (common.NUM_JAC_FACTOR_INCREASE,
                                                                        common.NUM_JAC_FACTOR_DECREASE)
