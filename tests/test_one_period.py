"""Cutting a box to one period of a matrix function's spectrum (certify.one_period): every point of the whole box has
a point of the cut box with the same eigenvalues, sides without a proven period stay whole, and a cover over a
joint's second turn brackets the same constant."""

from __future__ import annotations

import numpy as np
import sympy
from hypothesis import example, given, settings
from hypothesis import strategies as st

from lyapcert.certify.eigen_cover import enclose_largest_eigenvalue
from lyapcert.certify.one_period import one_period_box
from lyapcert.certify.region import Box
from lyapcert.certify.trig_eigen_cover import trig_form

a, b = sympy.symbols("a b", real=True)
# factors of θ in powers of cos θ and sin θ (trig_form's input), and others: multiplier 2 as written, period 4π
POLYNOMIAL_FACTORS = [lambda x: sympy.Integer(1), sympy.cos, sympy.sin, lambda x: sympy.cos(x) ** 2,
                      lambda x: sympy.sin(x) * sympy.cos(x), lambda x: sympy.sin(x) ** 2 * sympy.cos(x)]
OTHER_FACTORS = [lambda x: sympy.cos(2 * x), lambda x: sympy.sin(2 * x), lambda x: sympy.cos(x / 2)]


@st.composite
def trig_matrices(draw, polynomial: bool, n=3):
    """A random symmetric n×n matrix, each entry a sum of products of a factor of a and one of b."""
    factors = POLYNOMIAL_FACTORS + ([] if polynomial else OTHER_FACTORS)
    entries = {}
    for i in range(n):
        for j in range(i, n):
            terms = draw(st.lists(st.tuples(st.sampled_from(range(len(factors))), st.sampled_from(range(len(factors))),
                                            st.integers(-3, 3)), max_size=3))
            entries[i, j] = sum((c * factors[p](a) * factors[q](b) for p, q, c in terms), sympy.Integer(0))
    return sympy.Matrix(n, n, lambda i, j: entries[min(i, j), max(i, j)])


@st.composite
def matrices_and_forms(draw):
    """(matrix, whether to hand cut_box its Fourier form)."""
    with_form = draw(st.booleans())
    return draw(trig_matrices(polynomial=with_form)), with_form


def _spectrum(matrix, point):
    return np.linalg.eigvalsh(np.array(matrix.subs({a: point[0], b: point[1]}).evalf(30), dtype=float))


# written in powers of cos and sin, as trig_form takes them: cos²a − sin²a is cos 2a
SIGN_SYMMETRIC = sympy.Matrix([[sympy.cos(a) ** 2 - sympy.sin(a) ** 2, sympy.sin(a)],
                               [sympy.sin(a), 2 + sympy.cos(a) ** 2]])


@settings(max_examples=60, deadline=None)
@given(matrices_and_forms(), st.lists(st.floats(-6.5, 6.5), min_size=4, max_size=4))
@example((SIGN_SYMMETRIC, True), [5.0, 1.0, -6.0, 0.5])
def test_every_point_of_the_box_has_a_point_of_the_cut_box_with_its_spectrum(matrix_and_form, points):
    matrix, with_form = matrix_and_form
    box = Box((a, b), (-2 * sympy.pi, sympy.Rational(-13, 2)), (2 * sympy.pi, sympy.Rational(13, 2)))
    form = trig_form(matrix, [a, b]) if with_form else None
    assert form is not None or not with_form
    cut = one_period_box(matrix, box, form).box
    lo, hi = cut.float_bounds
    for point in (points[:2], points[2:]):
        point = [float(np.clip(point[0], -2 * np.pi, 2 * np.pi)), point[1]]
        folded = []
        for k, (x, lower, upper) in enumerate(zip(point, cut.lower, cut.upper)):
            period = float(upper - lower) if upper != box.upper[k] else None
            folded.append(float(lower) + (x - float(lower)) % period if period else x)
        assert np.all(np.array(folded) >= lo - 1e-9) and np.all(np.array(folded) <= hi + 1e-9)
        assert np.allclose(_spectrum(matrix, point), _spectrum(matrix, folded), atol=1e-9)


def test_the_period_proofs_and_what_they_refuse():
    box = Box((a, b), (-2 * sympy.pi, sympy.Integer(-4)), (2 * sympy.pi, sympy.Integer(4)))
    # structural: 2π in a; b's side is longer than 2π only just (8 > 2π), so it is cut too
    plain = sympy.Matrix([[sympy.cos(a) + sympy.sin(b), 1], [1, sympy.cos(2 * a)]])
    cut = one_period_box(plain, box)
    assert cut.periods == {"a": "2*pi", "b": "2*pi"}
    assert cut.box.upper == (0, -4 + 2 * sympy.pi)
    # not periodic in a (θ·cos θ, cos(θ/2)): its side stays whole
    for entry in (a * sympy.cos(a), sympy.cos(a / 2)):
        assert "a" not in one_period_box(sympy.Matrix([[entry]]), box).periods
    # from the Fourier form: a's multipliers are 0, 2 and 4, so the period is 2π/2
    even = sympy.Matrix([[sympy.cos(a) ** 2 + sympy.cos(a) ** 4 * sympy.cos(b)]])
    assert trig_form(even, [a, b]) is not None
    assert one_period_box(even, box, trig_form(even, [a, b])).periods["a"] == "pi"
    # signs: the off-diagonal sin a flips with a → a + π and the diagonal keeps, so S = diag(1, −1) makes it π
    cut = one_period_box(SIGN_SYMMETRIC, box, trig_form(SIGN_SYMMETRIC, [a, b]))
    assert cut.periods["a"] == "pi, with signs [1, -1]"
    # a diagonal cos a flips too, and no signs can flip a diagonal entry: 2π only
    mixed = SIGN_SYMMETRIC + sympy.Matrix([[sympy.cos(a), 0], [0, 0]])
    assert one_period_box(mixed, box, trig_form(mixed, [a, b])).periods["a"] == "2*pi"
    # a side shorter than the period stays whole
    short = Box((a,), (sympy.Integer(-3),), (sympy.Integer(3),))
    assert one_period_box(plain.subs(b, 0), short).periods == {}


def test_a_cover_over_a_second_turn_brackets_the_same_constant():
    c, s = sympy.cos, sympy.sin
    inertia = sympy.Matrix([[sympy.Rational(3, 2) + c(b), sympy.Rational(1, 2) + c(b) / 2 + s(a) * s(b) / 10],
                            [sympy.Rational(1, 2) + c(b) / 2 + s(a) * s(b) / 10, sympy.Rational(1, 2)]])
    one_turn = Box((a, b), (-sympy.pi, -sympy.pi), (sympy.pi, sympy.pi))
    two_turns = Box((a, b), (-2 * sympy.pi, -2 * sympy.pi), (2 * sympy.pi, 2 * sympy.pi))
    for method in ("slopes", "vertex"):
        whole = enclose_largest_eigenvalue(-inertia, one_turn, relative_gap=1e-8, method=method)
        turned = enclose_largest_eigenvalue(-inertia, two_turns, relative_gap=1e-8, method=method)
        assert whole.status == turned.status == "proved"
        assert turned.stats.periods and set(turned.stats.periods) == {"a", "b"}
        assert max(whole.attained, turned.attained) <= min(whole.upper, turned.upper)
        lo, hi = two_turns.float_bounds
        assert np.all(np.array(turned.argmax) >= lo) and np.all(np.array(turned.argmax) <= hi)
