"""The vertex cell bound for trigonometric-polynomial matrices (certify.trig_eigen_cover): its canonical form is the
matrix, its cell bound is never below λmax anywhere in the cell, and the cover built on it brackets an arm's
inertia bounds as the slope cover does, tighter where that one runs out of cells."""

from __future__ import annotations

import numpy as np
import pytest
import sympy
from hypothesis import example, given, settings
from hypothesis import strategies as st

from lyapcert.certify.eigen_cover import enclose_largest_eigenvalue
from lyapcert.certify.region import Box
from lyapcert.certify.trig_eigen_cover import trig_form, vertex_top_bound

a, b = sympy.symbols("a b", real=True)
MONOMIALS = [sympy.Integer(1), sympy.cos(a), sympy.sin(a), sympy.cos(b), sympy.sin(b), sympy.cos(a) * sympy.sin(b),
             sympy.cos(a) ** 2, sympy.sin(a) * sympy.cos(a), sympy.cos(a) * sympy.cos(b) * sympy.sin(b),
             sympy.sin(b) ** 2 * sympy.cos(a)]

coefficient = st.fractions(min_value=-3, max_value=3, max_denominator=50)


@st.composite
def trig_matrices(draw, n=3):
    """A random symmetric n×n polynomial in cos and sin of a and b, made well-conditioned or not."""
    entries = {}
    for i in range(n):
        for j in range(i, n):
            terms = draw(st.lists(st.tuples(st.sampled_from(range(len(MONOMIALS))), coefficient), max_size=4))
            entries[i, j] = sum((sympy.Rational(c.numerator, c.denominator) * MONOMIALS[k] for k, c in terms),
                                sympy.Integer(0))
    return sympy.Matrix(n, n, lambda i, j: entries[min(i, j), max(i, j)])


def _evaluate(matrix, points):
    f = sympy.lambdify((a, b), matrix, "numpy")
    return np.array([np.array(f(*p), dtype=float) for p in points])


@settings(max_examples=80, deadline=None)
@given(trig_matrices(), st.floats(-3, 3), st.floats(-3, 3), st.floats(1e-3, 1.5), st.floats(1e-3, 1.5))
# −cos a at 0 is convex there (its quadratic term is what lifts the bound), and 3 sin a − sin 2a has no quadratic
# term at 0 but a cubic one of the sign that raises it above its tangent (the third-order bound lifts that one)
@example(sympy.Matrix([[-sympy.cos(a)]]), 0.0, 0.0, 1.0, 1.0)
@example(sympy.Matrix([[3 * sympy.sin(a) - 2 * sympy.sin(a) * sympy.cos(a)]]), 0.0, 0.0, 1.0, 1.0)
@example(sympy.Matrix([[2 - sympy.cos(a), sympy.sin(a) * sympy.cos(b)], [sympy.sin(a) * sympy.cos(b), 1]]),
         0.0, 0.0, 1.4, 1.4)
def test_the_cell_bound_is_never_below_lambda_max_in_the_cell(matrix, ca, cb, ha, hb):
    form = trig_form(matrix, [a, b])
    assert form is not None
    lo, hi = np.array([[ca - ha, cb - hb]]), np.array([[ca + ha, cb + hb]])
    upper, _ = vertex_top_bound(form, lo, hi)
    rng = np.random.default_rng(0)
    points = np.vstack([rng.uniform(lo[0], hi[0], (300, 2)), [[x, y] for x in (lo[0, 0], hi[0, 0])
                                                              for y in (lo[0, 1], hi[0, 1])]])
    values = np.linalg.eigvalsh(_evaluate(matrix, points))[:, -1]
    scale = 1 + np.max(np.abs(values))
    assert upper[0] >= values.max() - 1e-12 * scale


@settings(max_examples=30, deadline=None)
@given(trig_matrices(), st.floats(-3, 3), st.floats(-3, 3))
def test_the_canonical_form_is_the_matrix(matrix, x, y):
    """Q at a point from the form's own derivative evaluator (a zero-width cell's centre) equals the matrix."""
    form = trig_form(matrix, [a, b])
    _, centre = vertex_top_bound(form, np.array([[x, y]]), np.array([[x, y]]))
    assert np.allclose(centre[0], _evaluate(matrix, [(x, y)])[0], rtol=1e-12, atol=1e-12)


def test_a_matrix_that_is_no_polynomial_in_cos_and_sin_has_no_form():
    assert trig_form(sympy.Matrix([[sympy.cos(2 * a)]]), [a]) is None
    assert trig_form(sympy.Matrix([[sympy.exp(a)]]), [a]) is None
    assert trig_form(sympy.Matrix([[sympy.cos(a) * b]]), [a]) is None
    assert trig_form(sympy.Matrix([[sympy.cos(a + b)]]), [a, b]) is None
    # a constant that is not rational is enclosed, not refused
    assert trig_form(sympy.Matrix([[sympy.cos(sympy.Rational(157, 100)) * sympy.cos(a)]]), [a]) is not None


def test_vertex_and_slope_covers_bracket_the_same_inertia_bound():
    """The two-link arm of paper 002's form, D = [[p1 + 2p3 cos q2, p2 + p3 cos q2], [·, p2]]: both brackets hold
    inf λmin, and the vertex one closes to the gap."""
    q2 = sympy.Symbol("q2", real=True)
    p1, p2, p3 = sympy.Rational(7, 2), sympy.Rational(3, 5), sympy.Rational(9, 10)
    D = sympy.Matrix([[p1 + 2 * p3 * sympy.cos(q2), p2 + p3 * sympy.cos(q2)], [p2 + p3 * sympy.cos(q2), p2]])
    box = Box((q2,), (-sympy.pi,), (sympy.pi,))
    slopes = enclose_largest_eigenvalue(-D, box, relative_gap=1e-8)
    vertex = enclose_largest_eigenvalue(-D, box, relative_gap=1e-8, method="vertex")
    assert vertex.stats.method == "vertex" and vertex.status == "proved"
    true = min(np.linalg.eigvalsh(_evaluate(D.subs(q2, a), [(t, 0) for t in np.linspace(-np.pi, np.pi, 20001)]))[:, 0])
    for e in (slopes, vertex):
        assert -e.upper <= true + 1e-12 and -e.attained >= true - 1e-9
    assert max(-slopes.upper, -vertex.upper) <= min(-slopes.attained, -vertex.attained)


def test_an_unknown_method_is_refused():
    with pytest.raises(ValueError, match="method"):
        enclose_largest_eigenvalue(sympy.Matrix([[sympy.cos(a)]]), Box((a,), (0,), (1,)), method="taylor")


def test_auto_takes_the_vertex_bound_up_to_three_coordinates_only():
    from lyapcert.certify.eigen_cover import VERTEX_MAX_COORDINATES

    xs = sympy.symbols("x1:5", real=True)
    for d in (1, VERTEX_MAX_COORDINATES, VERTEX_MAX_COORDINATES + 1):
        Q = sympy.Matrix([[2 + sum(sympy.cos(x) for x in xs[:d]) / (2 * d)]])
        box = Box(tuple(xs[:d]), (-1,) * d, (1,) * d)
        e = enclose_largest_eigenvalue(Q, box, relative_gap=1e-3, method="auto")
        assert e.stats.method == ("vertex" if d <= VERTEX_MAX_COORDINATES else "interval")


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3), min_size=3, max_size=3),
       st.lists(st.one_of(st.floats(0, 1e3), st.just(np.inf)), min_size=9, max_size=9))
def test_the_gershgorin_weights_are_positive_and_finite_and_shift_validly(eigenvalues, remainder):
    from lyapcert.certify.trig_eigen_cover import _shift_weights

    lam = np.sort(np.array(eigenvalues))[None]
    R = np.array(remainder).reshape(1, 3, 3)
    R = np.maximum(R, np.swapaxes(R, -1, -2))
    w = _shift_weights(lam, R)
    assert w.shape == (1, 3) and np.all(np.isfinite(w)) and np.all(w > 0)
    if np.all(np.isfinite(R)):
        # any symmetric E with |E| ≤ R' lies below diag(r): check the extreme sign patterns
        shift = np.einsum("cab,cb->ca", R, w)[0] / w[0]
        for signs in np.ndindex(2, 2, 2):
            s = 2 * np.array(signs) - 1.0
            E = R[0] * np.outer(s, s)
            assert np.linalg.eigvalsh(np.diag(shift) - E)[0] >= -1e-9 * (1 + np.abs(R).max())
