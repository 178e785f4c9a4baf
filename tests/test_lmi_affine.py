"""AffineMatrix.from_sympy reads entries through their polynomial over ℚ; it must give exactly what the
derivative rule gives (d/dxᵢ for each coefficient, the entry at 0 for the constant) and refuse the same inputs."""

from fractions import Fraction

import pytest
import sympy
from hypothesis import given, settings, strategies as st

from lyapcert.certify.lmi import AffineMatrix
from lyapcert.core.errors import ModelError
from lyapcert.exact.rational import to_fraction

X = sympy.symbols("x0:3")


def by_derivatives(matrix, variables):
    zero = {v: 0 for v in variables}
    rows = lambda M: tuple(tuple(to_fraction(M[i, j]) for j in range(M.cols)) for i in range(M.rows))  # noqa: E731
    return rows(matrix.subs(zero)), {str(v): rows(matrix.diff(v).subs(zero)) for v in variables}


fractions = st.fractions(min_value=-10**6, max_value=10**6, max_denominator=10**6)


@st.composite
def affine_matrices(draw):
    n = draw(st.integers(1, 4))
    entries = {}
    for i in range(n):
        for j in range(i, n):
            c = sympy.Rational(draw(fractions))
            terms = [sympy.Rational(draw(fractions)) * v for v in X if draw(st.booleans())]
            # a product that cancels and a factored form: the reader must expand, not pattern-match
            entry = c + sum(terms) + (X[0] + 1) * (X[1] - 2) - X[0] * X[1] - 2 * X[0] + X[1]
            entries[i, j] = entries[j, i] = sympy.factor_terms(entry) if draw(st.booleans()) else entry
    return sympy.Matrix(n, n, lambda i, j: entries[i, j])


@settings(max_examples=60, deadline=None)
@given(affine_matrices())
def test_polynomial_reading_equals_derivative_rule(matrix):
    got = AffineMatrix.from_sympy("M", matrix, X)
    constant, coefficients = by_derivatives(matrix, X)
    assert got.constant == constant
    assert got.coefficients == coefficients
    assert all(isinstance(v, Fraction) for row in got.constant for v in row)


@pytest.mark.parametrize("entry, reason", [
    (X[0] ** 2, "not affine"), (X[0] * X[1], "not affine"), (sympy.sin(X[0]), "not affine"),
    (1 / (X[0] + 1), "not affine"), (sympy.sqrt(2) * X[0], "not rational"), (sympy.Symbol("k") * X[0], "not rational"),
    (sympy.Float(0.1) * X[0], "not rational"), (sympy.sqrt(2) + X[0], "not rational"), (sympy.pi, "not rational"),
])
def test_refusals_name_the_reason(entry, reason):
    with pytest.raises(ModelError, match=reason):
        AffineMatrix.from_sympy("M", sympy.Matrix([[entry, 0], [0, 1]]), X)


def test_asymmetric_matrix_is_refused():
    with pytest.raises(ModelError, match="not symmetric"):
        AffineMatrix.from_sympy("M", sympy.Matrix([[1, X[0]], [0, 1]]), X)
