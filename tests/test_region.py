"""Region engine soundness: proofs only when true, refutations re-evaluated, enclosures contain samples."""

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.certify.region import Box, certify_below, certify_matrix_lower_bound, enclose_max, high_precision_value

x, y = sympy.symbols("x y", real=True)
BOX = Box.of({x: (-2, 2), y: (-2, 2)})


def test_true_bound_is_proved_with_a_certified_upper_bound():
    f = sympy.sin(x) * sympy.cos(y) - x**2 / 10
    outcome = certify_below(f, BOX, sympy.Rational(10001, 10000))
    assert outcome.status == "proved"
    assert outcome.certified_upper < 1.0001


def test_a_claim_false_only_at_an_irrational_point_is_never_proved():
    # sup sin(x)cos(y) = 1 is attained only at x = pi/2 (no rational witness): not proved, not refuted.
    outcome = certify_below(sympy.sin(x) * sympy.cos(y), BOX, 1)
    assert outcome.status == "inconclusive"


@pytest.mark.parametrize("perturbation", [-sympy.Rational(1, 10**9), -sympy.Rational(1, 10**6)])
def test_claim_made_false_by_a_tiny_perturbation_is_refuted(perturbation):
    outcome = certify_below(sympy.sin(x) * sympy.cos(y), BOX, 1 + perturbation)
    assert outcome.status == "refuted"
    assert outcome.witness_value >= 1 + float(perturbation)
    # the witness is re-evaluated independently at high precision
    again = high_precision_value(sympy.sin(x) * sympy.cos(y), [x, y], outcome.witness_point)
    assert again == outcome.witness_value


@settings(max_examples=25, deadline=None)
@given(st.floats(-3, 3), st.floats(0.1, 3))
def test_enclosure_contains_every_sampled_value(shift, scale):
    f = sympy.sin(scale * x + shift) * y + sympy.cos(x * y) / 2
    enclosure = enclose_max(f, BOX)
    assert enclosure.attained <= enclosure.upper
    rng = np.random.default_rng(0)
    pts = rng.uniform(-2, 2, size=(2000, 2))
    values = np.sin(scale * pts[:, 0] + shift) * pts[:, 1] + np.cos(pts[:, 0] * pts[:, 1]) / 2
    assert values.max() <= enclosure.upper + 1e-12


def test_budget_exhaustion_is_inconclusive_with_undecided_volume():
    from lyapcert.core.tolerances import Tolerances

    tight = Tolerances(region_max_cells=50, witness_samples=16)
    f = x**2 + y**2  # touches the threshold 0 only at the origin: no finite cover proves f > -1e-12... upper form
    outcome = certify_below(-(x**2 + y**2), BOX, sympy.Rational(1, 10**12), tolerances=tight)
    assert outcome.status in ("inconclusive", "proved")
    if outcome.status == "inconclusive":
        assert 0 < outcome.stats.undecided_volume_fraction <= 1
        assert outcome.stats.worst_undecided_cell is not None


def test_matrix_lower_bound_proved_and_refuted_with_an_eigenvector_witness():
    q1, q2 = sympy.symbols("q1 q2", real=True)
    Q = sympy.Matrix([[30 - 11 * sympy.sin(q1) - 10 * sympy.sin(q1 + q2), -10 * sympy.sin(q1 + q2)],
                      [-10 * sympy.sin(q1 + q2), 30 - 10 * sympy.sin(q1 + q2)]])
    box = Box.of({q1: (0, 2 * sympy.pi), q2: (0, 2 * sympy.pi)})
    assert certify_matrix_lower_bound(Q, box, 1).status == "proved"
    refuted = certify_matrix_lower_bound(Q, box, 5)
    assert refuted.status == "refuted" and refuted.witness_value < 5


@pytest.mark.parametrize("threshold, expected", [(sympy.Rational(12, 10), "proved"), (sympy.Rational(9, 10), "refuted")])
def test_parallel_cover_gives_the_serial_result(threshold, expected):
    from lyapcert.certify.region import certify_below_parallel

    f = sympy.sin(x) * sympy.cos(y) + x * y / 10
    serial = certify_below_parallel(f, BOX, threshold, workers=1, pieces=8)
    parallel = certify_below_parallel(f, BOX, threshold, workers=2, pieces=8)
    assert serial.status == parallel.status == expected
    assert serial.certified_upper == parallel.certified_upper
    assert serial.witness_point == parallel.witness_point
    assert serial.stats.cells == parallel.stats.cells


@settings(max_examples=60, deadline=None)
@given(st.floats(-10, 10), st.floats(-10, 10))
def test_rigorous_reevaluation_encloses_an_independent_80_digit_value(a, b):
    from fractions import Fraction

    from lyapcert.certify.region import rigorous_enclosure

    f = sympy.sin(x) * sympy.exp(y / 7) - sympy.cos(x * y) / 3 + sympy.sqrt(x**2 + 1) + sympy.pi * sympy.Abs(x - y)
    lower, upper = rigorous_enclosure(f, [x, y], [a, b])
    exact = f.evalf(80, subs={x: sympy.Rational(Fraction(a)), y: sympy.Rational(Fraction(b))})
    import mpmath

    with mpmath.workdps(80):
        value = mpmath.mpf(str(exact))
        assert lower <= value <= upper
        assert upper - lower < mpmath.mpf(10) ** -40


def test_the_compiled_programs_kept_per_process_change_no_outcome():
    """compile_interval and compile_float keep each expression's program; a claim decided with them cleared and
    again with them warm gives the same outcome, bound, witness and cover."""
    import dataclasses

    import sympy

    from lyapcert.certify import interval
    from lyapcert.certify.region import Box, certify_below

    x, y = sympy.symbols("x y", real=True)
    # one proved, one refuted; not polynomials, so that the interval programs decide them
    claims = [(-(x**2) - y**2 + sympy.sin(x)**3 * y / 4, 0.05), (sympy.sin(x)**2 - y**2 / 2, 0.1)]
    box = Box.of({x: (-1, 1), y: (-1, 1)})

    def decide():
        return [dataclasses.asdict(certify_below(f, box, 0, outside_ball=r)) for f, r in claims]

    interval._compiled_interval.cache_clear()
    interval._compiled_float.cache_clear()
    cold = decide()
    assert interval._compiled_interval.cache_info().currsize > 0
    warm = decide()
    assert interval._compiled_interval.cache_info().hits > 0

    def without_time(outcomes):
        for o in outcomes:
            o["stats"]["seconds"] = None
        return outcomes

    assert without_time(cold) == without_time(warm)
    assert [o["status"] for o in cold] == ["proved", "refuted"]


# sup of sin(x)cos(y) − x²/10 on [−2, 2]² is about 0.7943 (y = 0, cos x = x/5)
@pytest.mark.parametrize("threshold, expected", [(sympy.Rational(4, 5), "proved"), (sympy.Rational(79, 100), "refuted")])
def test_halving_every_axis_at_once_reaches_the_verdict_of_one_cut_per_level(threshold, expected, monkeypatch):
    """The claim cover halves every open cell along every axis (up to four variables); one cut per level along
    the most sensitive axis decides the same claims, with more levels."""
    import lyapcert.certify.region as region

    x, y = sympy.symbols("x y", real=True)
    f = sympy.sin(x) * sympy.cos(y) - x**2 / 10
    box = Box.of({x: (-2, 2), y: (-2, 2)})
    every = certify_below(f, box, threshold)
    monkeypatch.setattr(region, "_CLAIM_SPLIT_EVERY_AXIS_UP_TO", 0)
    one = certify_below(f, box, threshold)
    assert every.status == one.status == expected
    if expected == "proved":
        assert every.certified_upper < float(threshold) and one.certified_upper < float(threshold)
        assert every.stats.max_depth < one.stats.max_depth


def test_a_cover_refutation_reports_a_witness_of_the_claimed_region_not_of_the_excluded_ball():
    """cos²x + sin²x − 10‖x‖² >= 0 only for ‖x‖ <= 0.316…; outside the ball of radius 0.3 the claim < 0 fails on a
    thin ring. With one random sample the search misses it and the cover finds a cell wholly >= 0 that straddles
    the ball: its centre lies inside the ball, so the witness must be another point of it, outside."""
    from lyapcert.core.tolerances import DEFAULT_TOLERANCES

    x, y = sympy.symbols("x y", real=True)
    f = sympy.cos(x) ** 2 + sympy.sin(x) ** 2 - 10 * (x**2 + y**2)
    outcome = certify_below(f, Box.of({x: (-1, 1), y: (-1, 1)}), 0, outside_ball=0.3,
                            tolerances=DEFAULT_TOLERANCES.with_(witness_samples=1))
    assert outcome.status == "refuted" and outcome.stats.method == "interval"
    assert np.linalg.norm(outcome.witness_point) >= 0.3
    assert high_precision_value(f, [x, y], outcome.witness_point) >= 0
