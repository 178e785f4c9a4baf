"""FLINT's zero test of trigonometric numerators against sympy's canonical form, which it stands in for."""

import sympy
from hypothesis import given, settings, strategies as st

from lyapcert.exact.identities import _canonical_numerator, check_zero
from lyapcert.exact.trig_polynomial import numerator_vanishes, trig_numerator
from symbolic_strategies import sums_of_products

x, y, z = sympy.symbols("x y z", real=True)
ATOMS = [x, y, z, sympy.sin(x), sympy.cos(x), sympy.sin(y), sympy.cos(y), sympy.sin(x + y), sympy.cos(2 * z),
         sympy.sin(x - z)]
PYTHAGORAS = sympy.sin(x) ** 2 + sympy.cos(x) ** 2 - 1


def _terms():
    return sums_of_products(ATOMS, bound=3, max_denominator=5, min_factors=0, max_terms=5)


@settings(max_examples=60, deadline=None)
@given(_terms(), _terms(), st.booleans())
def test_flint_decides_exactly_what_the_canonical_form_decides(a, b, make_zero):
    # half the cases are identities by construction: a multiple of sin² + cos² − 1 and an angle-sum rewrite
    expr = a * PYTHAGORAS + b * (sympy.sin(x + y) - sympy.sin(x) * sympy.cos(y) - sympy.cos(x) * sympy.sin(y))
    if not make_zero:
        expr = expr + a - b
    numerator = trig_numerator(expr)
    expected = _canonical_numerator(numerator) == 0
    assert numerator_vanishes(numerator) is expected
    if make_zero:
        assert expected


@settings(max_examples=40, deadline=None)
@given(_terms(), _terms())
def test_a_quotient_is_decided_by_its_numerator(a, b):
    expr = (a * PYTHAGORAS) / (b ** 2 + 1) + (b - b) / (x ** 2 + 1)
    assert numerator_vanishes(trig_numerator(expr)) is True
    assert check_zero(expr).status == "proved"


def test_what_flint_cannot_represent_is_left_to_sympy():
    assert numerator_vanishes(sympy.sqrt(2) * x) is None
    assert numerator_vanishes(sympy.Float("0.5") * x) is None
    assert numerator_vanishes(sympy.sin(x ** 2)) is None
    assert numerator_vanishes(sympy.Function("f")(x)) is None
    assert numerator_vanishes(sympy.Integer(0)) is True
    assert numerator_vanishes(sympy.Rational(1, 3)) is False


def test_a_false_identity_still_reports_sympys_residual_and_a_witness():
    outcome = check_zero(sympy.sin(x) ** 2 * sympy.cos(y) - sympy.cos(y) + sympy.cos(x) ** 2 * sympy.cos(y) + x / 10**9)
    assert outcome.status == "refuted"
    assert outcome.witness is not None
