"""sin, cos, exp and log in interval arithmetic hold mpmath's 50-digit values at any float, whatever numpy's math
library returns, and are no wider than the enclosures that trusted the library were."""

from fractions import Fraction

import flint
import mpmath
import numpy as np
import pytest
import sympy
from hypothesis import example, given, settings
from hypothesis import strategies as st

from lyapcert.certify import elementary
from lyapcert.certify.arb_elementary import directed_floats, outward_floats
from lyapcert.certify.interval import Interval, interval_constant

any_float = st.floats(allow_nan=False, allow_infinity=False)
tiny = st.floats(min_value=-1e-300, max_value=1e-300, allow_nan=False, allow_subnormal=True)
grid_range = st.floats(min_value=-elementary.DENSE_LIMIT, max_value=elementary.DENSE_LIMIT)
LARGEST = np.finfo(float).max
U = 2.0 ** -53

# the enclosures as they were: numpy's value widened by an error assumed of the library
LIBM_ABS, LIBM_REL = 4e-15, 16 * np.finfo(float).eps


def _libm_sin_width(x: float) -> float:
    return 2 * LIBM_ABS


def _libm_exp_width(x: float) -> float:
    value = float(np.exp(x))
    return float(np.nextafter(value * (1 + LIBM_REL), np.inf) - np.nextafter(value * (1 - LIBM_REL), -np.inf))


def _holds(enclosure: Interval, exact) -> bool:
    with mpmath.workdps(60):
        lower, upper = float(enclosure.lo), float(enclosure.hi)
        return (lower == -np.inf or mpmath.mpf(lower) <= exact) and (upper == np.inf or exact <= mpmath.mpf(upper))


def _exact(function: str, x: float):
    with mpmath.workdps(50):
        return getattr(mpmath, function)(mpmath.mpf(x))


@settings(max_examples=400, deadline=None)
@given(st.one_of(any_float, tiny, grid_range))
@example(0.0)
@example(-0.0)
@example(5e-324)
@example(np.pi)
@example(elementary.DENSE_LIMIT)
@example(np.nextafter(elementary.DENSE_LIMIT, np.inf))
@example(1e22)
@example(LARGEST)
@example(3 / 256)  # half-way between two grid points
def test_sin_and_cos_at_a_point_hold_the_50_digit_value(x):
    point = Interval(x)
    assert _holds(point.sin(), _exact("sin", x))
    assert _holds(point.cos(), _exact("cos", x))


@settings(max_examples=300, deadline=None)
@given(st.one_of(any_float, tiny))
@example(-745.1)
@example(-708.5)
@example(709.78)
@example(709.79)
def test_exp_at_a_point_holds_the_50_digit_value(x):
    enclosure = Interval(x).exp()
    exact = _exact("exp", x)
    if exact > LARGEST:
        assert float(enclosure.lo) == LARGEST and float(enclosure.hi) == np.inf
    else:
        assert _holds(enclosure, exact)
    assert float(enclosure.lo) >= 0


@settings(max_examples=300, deadline=None)
@given(st.floats(min_value=0, exclude_min=True, allow_infinity=False, allow_subnormal=True))
@example(5e-324)
@example(1.0)
@example(LARGEST)
def test_log_at_a_point_holds_the_50_digit_value(x):
    assert _holds(Interval(x).log(), _exact("log", x))


@st.composite
def interval_and_inner_point(draw):
    a = draw(st.floats(min_value=-1e7, max_value=1e7))
    b = a + draw(st.floats(min_value=0, max_value=8))
    t = draw(st.floats(min_value=0, max_value=1))
    return a, b, min(max(a + t * (b - a), a), b)


@settings(max_examples=300, deadline=None)
@given(interval_and_inner_point())
@example((1.0, 2.0, np.pi / 2))
@example((3.0, 3.5, np.pi))
def test_sin_and_cos_of_an_interval_hold_their_value_at_every_inner_point(case):
    a, b, p = case
    box = Interval(a, b)
    assert _holds(box.sin(), _exact("sin", p))
    assert _holds(box.cos(), _exact("cos", p))


@settings(max_examples=200, deadline=None)
@given(interval_and_inner_point())
def test_exp_of_an_interval_holds_its_value_at_every_inner_point(case):
    a, b, p = (v / 1e4 * 7 for v in case)  # within exp's range
    assert _holds(Interval(a, b).exp(), _exact("exp", p))


@settings(max_examples=300, deadline=None)
@given(st.floats(min_value=-1e6, max_value=1e6))
def test_sin_and_cos_are_no_wider_than_the_library_trusting_enclosures(x):
    point = Interval(x)
    for enclosure in (point.sin(), point.cos()):
        width = float(enclosure.hi - enclosure.lo)
        assert width <= _libm_sin_width(x) / 2
        assert width <= 32 * U  # a few ulps of 1


@settings(max_examples=300, deadline=None)
@given(st.floats(min_value=-745, max_value=709))
def test_exp_is_no_wider_than_the_library_trusting_enclosure(x):
    enclosure = Interval(x).exp()
    width = float(enclosure.hi - enclosure.lo)
    # where exp(x) is subnormal both are a few of the smallest steps apart
    assert width <= _libm_exp_width(x) + 8 * 5e-324


@settings(max_examples=200, deadline=None)
@given(st.floats(min_value=1e-300, max_value=1e300))
def test_log_is_no_wider_than_the_library_trusting_enclosure(x):
    enclosure = Interval(x).log()
    value = abs(float(np.log(x)))
    assert float(enclosure.hi - enclosure.lo) <= 2 * (LIBM_REL * value + LIBM_ABS)


def _libm_sin_enclosure(x: float) -> Interval:
    value = float(np.sin(x))
    return Interval(value - LIBM_ABS, value + LIBM_ABS)


@pytest.mark.parametrize("x", [0.7, 2.5, -40.125, 1e5 + 0.3])
def test_enclosures_do_not_rest_on_numpys_math_library(monkeypatch, x):
    """A math library off by 1e-13 throws the library-trusting enclosure off the true value, not these."""
    true_sin, true_cos, true_exp, true_log = np.sin, np.cos, np.exp, np.log
    monkeypatch.setattr(np, "sin", lambda v, *a, **k: true_sin(v, *a, **k) + 1e-13)
    monkeypatch.setattr(np, "cos", lambda v, *a, **k: true_cos(v, *a, **k) - 1e-13)
    monkeypatch.setattr(np, "exp", lambda v, *a, **k: true_exp(v, *a, **k) * (1 + 1e-13))
    monkeypatch.setattr(np, "log", lambda v, *a, **k: true_log(v, *a, **k) + 1e-13)
    elementary.forget_values()  # the tables are filled afresh, under the faulty library
    assert not _holds(_libm_sin_enclosure(x), _exact("sin", x))
    point = Interval(x)
    assert _holds(point.sin(), _exact("sin", x))
    assert _holds(point.cos(), _exact("cos", x))
    assert _holds(point.exp(), _exact("exp", x))
    assert _holds(Interval(abs(x)).log(), _exact("log", abs(x)))


@settings(max_examples=300, deadline=None)
@given(st.integers(min_value=-10**30, max_value=10**30), st.integers(min_value=1, max_value=10**30),
       st.integers(min_value=-300, max_value=300))
def test_arb_balls_become_floats_on_either_side(numerator, denominator, scale):
    exact = Fraction(numerator, denominator) * Fraction(10) ** scale
    ball = flint.arb(flint.fmpq(exact.numerator, exact.denominator))
    lower, upper = directed_floats(ball)
    _encloses(lower, upper, exact)
    if np.isfinite(lower) and np.isfinite(upper):
        # the ball's own radius and the outward rounding: at most three steps apart (a step more where the two
        # ends straddle a power of two, below which the floats are twice as dense)
        stepped = lower
        for _ in range(3):
            stepped = np.nextafter(stepped, np.inf)
        assert stepped >= upper
    many_lower, many_upper = outward_floats([ball])
    _encloses(float(many_lower[0]), float(many_upper[0]), exact)


def _encloses(lower: float, upper: float, exact: Fraction) -> None:
    """lower ≤ exact ≤ upper, an end infinite only beyond the largest float."""
    largest = Fraction(float(np.finfo(float).max))
    assert (Fraction(lower) <= exact) if np.isfinite(lower) else exact < -largest
    assert (exact <= Fraction(upper)) if np.isfinite(upper) else exact > largest


@pytest.mark.parametrize("constant", [sympy.pi, sympy.E, sympy.sqrt(2), sympy.cos(sympy.Rational(1, 3)),
                                      sympy.log(3), sympy.exp(-2) * sympy.pi])
def test_constants_are_enclosed_between_neighbouring_floats(constant):
    enclosure = interval_constant(constant)
    with mpmath.workdps(50):
        exact = mpmath.mpf(sympy.N(constant, 50))
    assert _holds(enclosure, exact)
    assert float(np.nextafter(enclosure.lo, np.inf)) == float(enclosure.hi)


def test_wide_intervals_reach_both_extremes_and_far_ones_give_up():
    assert (float(Interval(0.0, 7.0).sin().lo), float(Interval(0.0, 7.0).sin().hi)) == (-1.0, 1.0)
    assert float(Interval(1.0, 2.0).sin().hi) == 1.0  # π/2 inside
    far = Interval(1e7, 1e7 + 1.0).cos()
    assert (float(far.lo), float(far.hi)) == (-1.0, 1.0)
    assert float(Interval(1e300).sin().hi - Interval(1e300).sin().lo) < 1e-15  # a point is enclosed, however far


def test_exp_beyond_its_range_is_taken_at_the_ends_of_it():
    with mpmath.workdps(50):
        assert mpmath.exp(elementary.EXP_UNDERFLOW) < mpmath.mpf(5e-324)
        assert mpmath.exp(elementary.EXP_OVERFLOW) > mpmath.mpf(LARGEST)
    far_below, far_above = Interval(-1e300).exp(), Interval(1e300).exp()
    assert float(far_below.lo) == 0.0 and 0.0 < float(far_below.hi) <= 1e-322
    assert (float(far_above.lo), float(far_above.hi)) == (LARGEST, np.inf)


def test_non_finite_ends_keep_what_is_known():
    from_minus_inf = Interval(-np.inf, 0.0).exp()
    assert float(from_minus_inf.lo) == 0.0 and 1.0 <= float(from_minus_inf.hi) <= 1.0 + 64 * U
    assert float(Interval(0.0, np.inf).exp().hi) == np.inf
    assert (float(Interval(np.nan).sin().lo), float(Interval(np.nan).sin().hi)) == (-1.0, 1.0)
    assert np.isnan(float(Interval(np.nan).exp().lo))
    assert float(Interval(-1.0, 2.0).log().lo) == -np.inf
