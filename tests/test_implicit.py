"""Identities along a loop whose unknowns solve M(q)s = r: proved only when they hold with s free (or M is a
constant), refuted only at a point where the interval solve of s excludes a zero residual, never proved by probes."""

from fractions import Fraction

import numpy as np
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.certify.implicit import ImplicitUnknowns, check_zero_along, enclose_along

q, x = sympy.symbols("q x", real=True)
s1, s2 = sympy.symbols("s1 s2", real=True)
M = sympy.Matrix([[2 + sympy.cos(q), 1], [1, 3]])
r = sympy.Matrix([x, sympy.sin(q)])
SYSTEM = ImplicitUnknowns((s1, s2), M, r, (q,))


def _solution(qv, xv):
    Mv = np.array([[2 + np.cos(qv), 1.0], [1.0, 3.0]])
    return np.linalg.solve(Mv, [xv, np.sin(qv)])


def test_an_identity_that_holds_only_at_the_solution_is_never_proved():
    outcome = check_zero_along(M * sympy.Matrix([s1, s2]) - r, SYSTEM)
    assert outcome.status == "holds-numerically"


def test_an_identity_with_the_unknowns_free_is_proved():
    assert check_zero_along((s1 + q) * x - x * q - x * s1, SYSTEM).status == "proved"


def test_a_false_identity_is_refuted_at_a_point_where_the_solve_confirms_it():
    outcome = check_zero_along(s1 - x / 3, SYSTEM)
    assert outcome.status == "refuted"
    point = {k: Fraction(v) for k, v in outcome.witness["point"].items()}
    solved = _solution(float(point["q"]), float(point["x"]))
    lo, hi = (float(v) for v in outcome.witness["residual"].strip("[]").split(","))
    assert abs(solved[0] - float(point["x"]) / 3 - lo) <= 1e-9 * max(1.0, abs(lo)) and lo <= hi
    assert abs(lo) > 1e-6


def test_a_constant_mass_is_eliminated_exactly():
    m = sympy.Symbol("m", positive=True)
    constant = ImplicitUnknowns((s1,), sympy.Matrix([[m]]), sympy.Matrix([x]), (q,))
    assert check_zero_along(m * s1 - x, constant).status == "proved"
    assert check_zero_along(s1 - x, constant).status == "refuted"


@settings(max_examples=40, deadline=None)
@given(st.integers(min_value=-3000, max_value=3000), st.integers(min_value=-3000, max_value=3000))
def test_the_interval_solve_encloses_the_solution(qn, xn):
    point = {q: Fraction(qn, 1024), x: Fraction(xn, 1024)}
    solved = _solution(qn / 1024, xn / 1024)
    for i, unknown in enumerate((s1, s2)):
        lo, hi = enclose_along(unknown, SYSTEM, point)
        slack = 1e-12 * max(1.0, abs(solved[i]))
        assert float(lo) - slack <= solved[i] <= float(hi) + slack
        assert float(hi - lo) < 1e-30 * max(1.0, abs(solved[i]))
