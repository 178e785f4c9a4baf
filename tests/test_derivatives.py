"""The Hessian taken in SymEngine is sympy's, entry for entry up to sympy's own simplification."""

import sympy
from hypothesis import given, settings, strategies as st

from lyapcert.exact.derivatives import _symengine_form, hessian
from symbolic_strategies import sums_of_products

x, y = sympy.symbols("x y", real=True)
t = sympy.Symbol("t")
ATOMS = [x, y, t, sympy.sin(x), sympy.cos(x - t), sympy.sin(x * y), x ** 3, sympy.pi * y, sympy.cos(2 * t) * y]


def _expressions():
    return sums_of_products(ATOMS, bound=4, max_denominator=7, min_factors=1, max_terms=4)


@settings(max_examples=40, deadline=None)
@given(_expressions(), st.sampled_from([None, {x: 0, y: 0}, {x: sympy.Rational(1, 3), y: -2}]))
def test_the_symengine_hessian_equals_sympys(expr, at):
    assert _symengine_form(expr, [x, y]) is not None  # these take the fast path
    ours = hessian(expr, [x, y], at=at)
    theirs = sympy.hessian(expr, [x, y])
    if at:
        theirs = theirs.xreplace(at)
    assert all(sympy.simplify(a - b) == 0 for a, b in zip(ours, theirs))
    assert ours.free_symbols <= expr.free_symbols  # the symbols come back with their assumptions


def test_what_symengine_might_not_keep_is_left_to_sympy():
    f = sympy.Function("f")
    for expr in (sympy.Float("0.1", 30) * x ** 2 * y, f(x) * y ** 2, sympy.Abs(x) * y ** 2,
                 sympy.Piecewise((x ** 2, x > 0), (y, True))):
        assert _symengine_form(expr, [x, y]) is None
        assert hessian(expr, [x, y]) == sympy.hessian(expr, [x, y])
    # two symbols of one name, told apart by their assumptions only, cannot be mapped back from SymEngine
    assert _symengine_form(x * sympy.Symbol("x") ** 2, [x]) is None
