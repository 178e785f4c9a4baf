"""Exact Routh–Hurwitz: the characteristic polynomial is sympy's, and the verdict agrees with the eigenvalues."""

from fractions import Fraction

import numpy as np
import sympy
from hypothesis import given, settings, strategies as st

from lyapcert.exact.hurwitz import hurwitz_verdict

entries = st.fractions(min_value=-20, max_value=20, max_denominator=9)


@settings(max_examples=80, deadline=None)
@given(st.integers(1, 6).flatmap(lambda n: st.lists(st.lists(entries, min_size=n, max_size=n), min_size=n, max_size=n)),
       st.booleans())
def test_charpoly_is_sympys_and_the_verdict_is_the_eigenvalues(rows, with_a_float):
    M = sympy.Matrix([[sympy.Rational(v.numerator, v.denominator) for v in row] for row in rows])
    given_matrix = M
    if with_a_float:  # a float entry is read as nsimplify reads it, on the path that is not over ℚ
        given_matrix = M.copy()
        given_matrix[0, 0] = sympy.Float(float(M[0, 0]) + 0.5)
        M = given_matrix.applyfunc(sympy.nsimplify)
    out = hurwitz_verdict(given_matrix)
    lam = sympy.Symbol("lambda")
    expected = [Fraction(str(c)) for c in sympy.Poly(M.charpoly(lam).as_expr(), lam).all_coeffs()]
    assert out["charpoly"] == [str(c) for c in (expected if expected[0] > 0 else [-c for c in expected])]
    real = np.linalg.eigvals(np.array(M.tolist(), dtype=float)).real
    if out["stable"] is True:
        assert real.max() < 0
    elif out["stable"] is False and abs(real).min() > 1e-9:
        assert real.max() > 0
