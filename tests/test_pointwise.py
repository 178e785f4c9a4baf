"""The independent re-evaluation behind a refutation encloses the point it is given, exactly."""

from fractions import Fraction

import mpmath
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.certify.pointwise import outward_text, rational_point, rigorous_enclosure

x = sympy.Symbol("x", real=True)


@settings(max_examples=200, deadline=None)
@given(st.fractions(min_value=-1000, max_value=1000, max_denominator=10 ** 12))
def test_a_rational_point_is_enclosed_as_itself_not_as_its_nearest_double(value):
    """x − value encloses 0 at x = value; at the nearest double it need not, so the enclosure's width says which
    point was evaluated."""
    assert rational_point([value]) == [value]
    assert rational_point([sympy.Rational(value.numerator, value.denominator)]) == [value]
    lower, upper = rigorous_enclosure(x - sympy.Rational(value.numerator, value.denominator), [x], [value])
    assert lower <= 0 <= upper and upper - lower < mpmath.mpf(10) ** -40 * max(1, abs(value))


@settings(max_examples=200, deadline=None)
@given(st.floats(min_value=-1e6, max_value=1e6, allow_nan=False))
def test_a_float_point_is_the_double_it_is(value):
    assert rational_point([value]) == [Fraction(value)]
    assert rational_point([3]) == [Fraction(3)]


def test_one_third_is_not_its_double():
    third = Fraction(1, 3)
    lower, upper = rigorous_enclosure(3 * x - 1, [x], [third])
    assert lower <= 0 <= upper
    lower_double, upper_double = rigorous_enclosure(3 * x - 1, [x], [float(third)])
    assert not (lower_double <= 0 <= upper_double)  # the double 1/3 is not one third: 3·x − 1 ≠ 0 there


def test_a_factorisation_starts_from_the_same_random_state_and_puts_it_back():
    """sympy's multivariate factorisation draws random evaluation points; ours starts from one fixed state, so its
    time cannot depend on what ran before, and the caller's generator is left as it was."""
    from sympy.core import random as sympy_random

    from lyapcert.exact.factoring import factor

    y, z = sympy.symbols("y z")
    expr = sympy.expand((x * y - z + 3) * (x ** 2 + y * z - 1) * (x - y ** 2 * z))
    sympy_random.rng.seed(12345)
    before = sympy_random.rng.getstate()
    assert sympy.expand(factor(expr) - expr) == 0 and len(factor(expr).args) == 3
    assert sympy_random.rng.getstate() == before
    draws = []
    real_randint = sympy_random.rng.randint

    def spy(a, b):
        draws.append((a, b))
        return real_randint(a, b)

    sympy_random.rng.randint = spy
    try:
        first = [None]
        sympy_random.rng.seed(1)
        factor(expr)
        first = list(draws)
        draws.clear()
        sympy_random.rng.seed(2)
        factor(expr)
        assert draws == first  # the same draws whatever the caller's state
    finally:
        del sympy_random.rng.randint


endpoint = st.one_of(st.fractions(min_value=-10 ** 6, max_value=10 ** 6, max_denominator=10 ** 30),
                     st.floats(min_value=-1e300, max_value=1e300, allow_nan=False),
                     st.floats(min_value=-1e6, max_value=1e6).map(lambda v: mpmath.mpf(v) / 3))


def _exact(v) -> Fraction:
    if isinstance(v, mpmath.mpf):
        sign, mantissa, exponent, _ = v._mpf_
        return (-1) ** sign * Fraction(mantissa) * Fraction(2) ** exponent
    return Fraction(v)


def _decade(v: Fraction) -> int:
    """e with 10^e ≤ |v| < 10^(e+1)."""
    e = len(str(abs(v.numerator))) - len(str(v.denominator))
    while Fraction(10) ** e > abs(v):
        e -= 1
    while Fraction(10) ** (e + 1) <= abs(v):
        e += 1
    return e


@settings(max_examples=300, deadline=None)
@given(endpoint, endpoint, st.integers(3, 25))
def test_an_enclosure_is_written_outwards_and_no_wider_than_its_last_digit(a, b, digits):
    lower, upper = sorted([a, b], key=_exact)
    text = outward_text(lower, upper, digits)
    left, right = (Fraction(part) for part in text.strip("[]").split(", "))
    lo, hi = _exact(lower), _exact(upper)
    assert left <= lo and right >= hi
    for written, value in ((left, lo), (right, hi)):  # within one unit of the last digit written
        if value != 0:
            assert abs(written - value) < Fraction(10) ** (_decade(value) - digits + 1)
