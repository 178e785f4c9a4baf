"""Enclosure property: every interval result contains the exact result at every sampled point."""

import math
from fractions import Fraction

import numpy as np
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.certify.interval import Interval, compile_interval, interval_constant

finite = st.floats(min_value=-50, max_value=50, allow_nan=False, allow_infinity=False)


@st.composite
def interval_and_point(draw):
    a, b = sorted((draw(finite), draw(finite)))
    t = draw(st.floats(min_value=0, max_value=1))
    return a, b, min(max(a + t * (b - a), a), b)


def _encloses(iv: Interval, exact: Fraction) -> bool:
    lo, hi = float(iv.lo), float(iv.hi)
    return (lo == -math.inf or Fraction(lo) <= exact) and (hi == math.inf or exact <= Fraction(hi))


def _contains(iv: Interval, value: float, slack: float = 0.0) -> bool:
    return float(iv.lo) - slack <= value <= float(iv.hi) + slack


@settings(max_examples=300, deadline=None)
@given(interval_and_point(), interval_and_point())
def test_arithmetic_encloses_exact_rational_results(x, y):
    (a, b, p), (c, d, r) = x, y
    X, Y = Interval(a, b), Interval(c, d)
    P, R = Fraction(p), Fraction(r)
    for iv, exact in ((X + Y, P + R), (X - Y, P - R), (X * Y, P * R), (X.sqr(), P * P), (X.pow_int(3), P**3)):
        assert _encloses(iv, exact)
    if R != 0:
        assert _encloses(X / Y, P / R)


@settings(max_examples=300, deadline=None)
@given(interval_and_point())
def test_transcendental_enclosures_contain_high_precision_values(x):
    a, b, p = x
    X = Interval(a, b)
    exact = {name: float(getattr(sympy, name)(sympy.Rational(Fraction(p))).evalf(40)) for name in ("sin", "cos")}
    assert _contains(X.sin(), exact["sin"]) and _contains(X.cos(), exact["cos"])
    if p < 30:
        assert _contains(X.exp(), float(sympy.exp(sympy.Rational(Fraction(p))).evalf(40)))
    if a >= 0:
        assert _contains(X.sqrt(), math.sqrt(p))


def test_sin_of_a_wide_interval_reaches_its_extrema():
    iv = Interval(0.0, 2.0).sin()
    assert float(iv.hi) == 1.0 and float(iv.lo) <= math.sin(0.0)


@settings(max_examples=60, deadline=None)
@given(st.lists(interval_and_point(), min_size=2, max_size=2))
def test_compiled_expression_encloses_its_samples(boxes):
    x, y = sympy.symbols("x y")
    expr = sympy.sin(x) * y**2 - sympy.cos(x + y) / 3 + sympy.Rational(1, 7) * x * y + sympy.Abs(x - y)
    f = compile_interval(expr, [x, y])
    (a, b, p), (c, d, r) = boxes
    iv = f(Interval(np.array([a]), np.array([b])), Interval(np.array([c]), np.array([d])))
    value = float(expr.subs({x: sympy.Rational(Fraction(p)), y: sympy.Rational(Fraction(r))}).evalf(40))
    assert float(iv.lo[0]) <= value <= float(iv.hi[0])


def test_constants_enclose_their_exact_value():
    for value in (sympy.pi, sympy.Rational(1, 3), sympy.sqrt(2), sympy.Rational(981, 100)):
        iv = interval_constant(value)
        assert sympy.Rational(float(iv.lo)) <= value <= sympy.Rational(float(iv.hi))


@settings(max_examples=200, deadline=None)
@given(st.floats(-1e6, 1e6), st.floats(0, 1e6), st.floats(0, 1))
def test_sqrt_encloses_every_real_root_and_has_none_where_the_argument_is_negative(lo, width, where):
    hi = lo + width
    root = Interval(lo, hi).sqrt()
    if hi < 0:
        assert np.isnan(root.lo) and np.isnan(root.hi)
        return
    x = max(0.0, lo + where * (hi - lo))
    assert root.lo <= math.sqrt(x) <= root.hi
