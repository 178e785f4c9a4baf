"""The polynomial (Bernstein) cover: its enclosures hold the exact values, halving keeps them, and its verdicts are
those of the interval cover, with witnesses in the claimed region."""

import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

import lyapcert.certify.region as region
from lyapcert.certify.bernstein import bernstein_form, cell_range, halve, polynomial_terms
from lyapcert.certify.region import Box, certify_below

sys.path.insert(0, str(Path(__file__).parents[1] / "benchmarks"))
from claims import polynomial_claims  # noqa: E402

x, y, z = sympy.symbols("x y z", real=True)
SYMBOLS = (x, y, z)

small = st.fractions(min_value=-3, max_value=3, max_denominator=7)
terms = st.dictionaries(st.tuples(*(st.integers(0, 3),) * 3), small, min_size=1, max_size=6)


def _polynomial(coefficients):
    return sum(sympy.Rational(c.numerator, c.denominator) * x**i * y**j * z**k
               for (i, j, k), c in coefficients.items())


def _exact_value(coefficients, point):
    return sum(c * point[0]**i * point[1]**j * point[2]**k for (i, j, k), c in coefficients.items())


def _form(coefficients, box):
    """The Bernstein form of a drawn polynomial on a drawn box (None for the zero polynomial)."""
    expr = _polynomial(coefficients)
    if expr == 0:
        return None
    form = bernstein_form(expr, SYMBOLS, *box)
    assert form is not None
    return form


@st.composite
def boxes(draw):
    lo = [draw(st.floats(-2, 1.5, allow_nan=False)) for _ in range(3)]
    width = [draw(st.floats(1e-3, 2)) for _ in range(3)]
    return np.array(lo), np.array(lo) + np.array(width)


@settings(max_examples=60, deadline=None)
@given(terms, boxes(), st.lists(st.tuples(st.integers(0, 2), st.booleans()), max_size=6),
       st.lists(st.floats(0, 1), min_size=3, max_size=3))
def test_every_halved_cell_encloses_the_exact_values_at_its_points(coefficients, box, path, where):
    form = _form(coefficients, box)
    if form is None:
        return
    cell, lo, hi = form.coefficients[:, None], box[0].copy(), box[1].copy()
    for axis, right in path:  # follow one path of halvings down the tree
        left_half, right_half = halve(cell, axis + 2)
        middle = (Fraction(lo[axis]) + Fraction(hi[axis])) / 2
        cell = right_half if right else left_half
        lo_f, hi_f = [Fraction(v) for v in lo], [Fraction(v) for v in hi]
        if right:
            lo_f[axis] = middle
        else:
            hi_f[axis] = middle
        lo, hi = lo_f, hi_f
    _assert_encloses(coefficients, form.degrees, cell, [Fraction(v) for v in lo], [Fraction(v) for v in hi], where)


def _assert_encloses(coefficients, degrees, cell, lo, hi, where):
    """The one cell's coefficients bound the exact value at a point of the exact cell [lo, hi], and each corner
    coefficient holds the exact value at its corner."""
    lower, upper = cell_range(cell)
    inner = [a + Fraction(w).limit_denominator(1000) * (b - a) for a, b, w in zip(lo, hi, where)]
    assert Fraction(lower[0]) <= _exact_value(coefficients, inner) <= Fraction(upper[0])
    for corner in np.ndindex(2, 2, 2):
        point = [b if bit else a for a, b, bit in zip(lo, hi, corner)]
        index = tuple(d if bit else 0 for d, bit in zip(degrees, corner))
        assert Fraction(cell[0][(0,) + index]) <= _exact_value(coefficients, point) <= Fraction(cell[1][(0,) + index])


def test_only_polynomials_with_rational_coefficients_take_the_polynomial_path():
    assert polynomial_terms(x**2 - y / 3, (x, y)) == {(2, 0): Fraction(1), (0, 1): Fraction(-1, 3)}
    for expr in (sympy.sin(x) * y, sympy.sqrt(2) * x, x / (1 + y**2), x * z):
        assert polynomial_terms(expr, (x, y)) is None
    box = Box.of({x: (-1, 1), y: (-1, 1)})
    assert certify_below(sympy.sin(x) - 2, box, 0).stats.method == "interval"
    assert certify_below(x**2 + y**2 - 3, box, 0).stats.method == "bernstein"


def _interval_only(monkeypatch):
    monkeypatch.setattr(region, "bernstein_form", lambda *args, **kwargs: None)


@pytest.mark.parametrize("claim", polynomial_claims(), ids=lambda c: c.name)
def test_the_polynomial_cover_reaches_the_interval_covers_verdict(claim, monkeypatch):
    box = Box.of(claim.bounds)
    fast = certify_below(claim.expr, box, 0, outside_ball=float(claim.inner_radius))
    assert fast.stats.method == "bernstein"
    assert fast.status == claim.expected
    _interval_only(monkeypatch)
    slow = certify_below(claim.expr, box, 0, outside_ball=float(claim.inner_radius))
    assert slow.status == fast.status
    if fast.status == "proved":  # both bounds are rigorous: each is at least the true supremum
        assert fast.certified_upper < 0 and slow.certified_upper < 0
    else:
        point = fast.witness_point
        assert np.linalg.norm(point) >= float(claim.inner_radius)
        assert region.high_precision_value(claim.expr, list(box.symbols), point) >= 0


def test_a_claim_false_only_inside_the_excluded_ball_is_proved_not_refuted():
    # 1/100 − x² − y² is positive only for ‖(x, y)‖ < 1/10, inside the excluded ball of radius 1/5
    outcome = certify_below(sympy.Rational(1, 100) - x**2 - y**2, Box.of({x: (-1, 1), y: (-1, 1)}), 0,
                            outside_ball=0.2)
    assert (outcome.status, outcome.stats.method) == ("proved", "bernstein")
    assert outcome.certified_upper < 0


def test_a_refutation_lies_in_the_claimed_region_and_is_confirmed():
    # x² − 1/4 < 0 fails for |x| >= 1/2; the witness must lie outside the excluded ball of radius 0.3
    outcome = certify_below(x**2 - sympy.Rational(1, 4), Box.of({x: (-1, 1), y: (-1, 1)}), 0, outside_ball=0.3)
    assert outcome.status == "refuted"
    assert np.linalg.norm(outcome.witness_point) >= 0.3
    assert outcome.witness_point[0] ** 2 >= 0.25 and float(outcome.witness_value) >= 0


def test_a_bound_met_at_the_corners_is_proved_when_not_strict_and_never_when_strict():
    # x²y² − 1 <= 0 on [−1, 1]², with equality at the four corners: the corner coefficients stay exact. The
    # strict claim is false there, but a value equal to the threshold is never confirmed as a counterexample
    # (the re-evaluation asks for a margin), so it stays undecided
    box = Box.of({x: (-1, 1), y: (-1, 1)})
    outcome = certify_below(x**2 * y**2 - 1, box, 0, strict=False)
    assert (outcome.status, outcome.stats.method, outcome.certified_upper) == ("proved", "bernstein", 0.0)
    strict = certify_below(x**2 * y**2 - 1, box, 0, strict=True)
    assert strict.status == "inconclusive" and strict.stats.bernstein["stopped_by"] == "cell budget"


def test_a_claim_failing_on_the_axes_is_refuted_there():
    # −x²y² < −10⁻⁶ fails wherever x or y is 0
    outcome = certify_below(-(x**2) * y**2, Box.of({x: (-1, 1), y: (-1, 1)}), -sympy.Rational(1, 10**6))
    assert (outcome.status, outcome.stats.method) == ("refuted", "bernstein")
    assert outcome.witness_point[0] * outcome.witness_point[1] == 0


def test_the_cover_at_an_equilibrium_rests_on_the_local_certificate():
    # −x² − y² + x³ < 0 away from 0 on [−1/2, 1/2]²: the neighbourhood of 0 needs the Taylor certificate
    outcome = certify_below(-(x**2) - y**2 + x**3, Box.of({x: (-sympy.Rational(1, 2), sympy.Rational(1, 2)),
                                                           y: (-sympy.Rational(1, 2), sympy.Rational(1, 2))}),
                            0, equilibrium=True)
    assert (outcome.status, outcome.stats.method) == ("proved", "bernstein")
    assert outcome.stats.local["status"] == "proved" and outcome.stats.excluded_cells > 0


def test_a_polynomial_cover_out_of_cells_falls_back_to_the_interval_cover_and_says_so():
    from lyapcert.core.tolerances import DEFAULT_TOLERANCES

    # false only on a disc of radius about 3·10⁻⁵ around (1/3, 0), far below what 200 cells reach; the interval
    # path's witness search climbs to its top
    expr = sympy.Rational(1, 10**8) - (3 * x - 1) ** 2 - y**2
    outcome = certify_below(expr, Box.of({x: (-1, 1), y: (-1, 1)}), 0, tolerances=DEFAULT_TOLERANCES.with_(
        region_max_cells=200))
    assert (outcome.status, outcome.stats.method) == ("refuted", "interval")
    assert float(outcome.witness_value) > 0
    assert outcome.stats.bernstein is not None and outcome.stats.bernstein["stopped_by"] == "cell budget"


def test_the_bernstein_forms_kept_per_process_change_no_outcome():
    import dataclasses

    from lyapcert.certify import bernstein

    claims = [(-(x**2) - y**2 + x**3 * y / 4, 0.05), (x**2 - y**2 / 2, 0.1)]  # one proved, one refuted
    box = Box.of({x: (-1, 1), y: (-1, 1)})

    def decide():
        outcomes = [dataclasses.asdict(certify_below(f, box, 0, outside_ball=r)) for f, r in claims]
        for o in outcomes:
            o["stats"]["seconds"] = None
        return outcomes

    bernstein._bernstein_form.cache_clear()
    cold = decide()
    warm = decide()
    assert bernstein._bernstein_form.cache_info().hits >= 2
    assert [o["status"] for o in cold] == ["proved", "refuted"]
    assert cold == warm


@settings(max_examples=30, deadline=None)
@given(terms, st.fractions(min_value=-1, max_value=1, max_denominator=50),
       st.lists(st.fractions(min_value=-1, max_value=1, max_denominator=9), min_size=3, max_size=3))
def test_a_proof_holds_at_every_grid_point_and_a_witness_breaks_the_claim(coefficients, offset, probe):
    expr = _polynomial(coefficients)
    if expr == 0:
        return
    threshold = _exact_value(coefficients, probe) + offset  # near the polynomial's values, either side
    box = Box.of({s: (-1, 1) for s in SYMBOLS})
    outcome = certify_below(expr, box, sympy.Rational(threshold.numerator, threshold.denominator))
    if outcome.status == "proved":
        grid = [Fraction(k, 4) for k in range(-4, 5)]
        assert all(_exact_value(coefficients, (a, b, c)) < threshold for a in grid for b in grid for c in grid)
        assert Fraction(outcome.certified_upper) >= max(_exact_value(coefficients, (a, b, c))
                                                        for a in grid for b in grid for c in grid)
    elif outcome.status == "refuted":
        point = [Fraction(v) for v in outcome.witness_point]
        assert _exact_value(coefficients, point) >= threshold


@settings(max_examples=40, deadline=None)
@given(terms, boxes(), st.lists(st.integers(0, 7), min_size=1, max_size=4),
       st.lists(st.floats(0, 1), min_size=3, max_size=3))
def test_halving_every_axis_at_once_keeps_the_exact_values_enclosed(coefficients, box, children, where):
    from lyapcert.certify.bernstein import halve_every_axis

    form = _form(coefficients, box)
    if form is None:
        return
    cell, lo, hi = form.coefficients[:, None], box[0][None].copy(), box[1][None].copy()
    exact_lo, exact_hi = [Fraction(v) for v in box[0]], [Fraction(v) for v in box[1]]
    for child in children:  # down one chain of children, 8 per level
        cell, lo, hi = halve_every_axis(cell, lo, hi, form.degrees)
        cell, lo, hi = cell[:, child:child + 1], lo[child:child + 1], hi[child:child + 1]
        bits = [bool(child >> (2 - axis) & 1) for axis in range(3)]
        middles = [(a + b) / 2 for a, b in zip(exact_lo, exact_hi)]
        exact_lo = [m if bit else a for a, m, bit in zip(exact_lo, middles, bits)]
        exact_hi = [b if bit else m for b, m, bit in zip(exact_hi, middles, bits)]
    _assert_encloses(coefficients, form.degrees, cell, exact_lo, exact_hi, where)
