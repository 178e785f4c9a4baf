"""Paper 000's observer error: its region over the parameters (O16-region), the bracket of the largest scaled box
with a quadratic certificate, both ends re-checked here in exact arithmetic."""

from __future__ import annotations

import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import pytest
import sympy
from hypothesis import example, given, settings
from hypothesis import strategies as st

from lyapcert.core.gainfile import load_gain_file
from lyapcert.core.results import Verdict
from lyapcert.engine.runner import build_context, run_obligations
from lyapcert.exact.rational import verify_infeasibility_certificate
from lyapcert.papers.ecf.observer_checks import refined_vertices
from lyapcert.papers.ecf.parameter_region import RELATIVE_WIDTH, search_scale
from lyapcert.registry import get_proof

GAINS = Path(__file__).resolve().parents[1] / "proofs" / "gains"


@settings(max_examples=60, deadline=None)
@given(threshold=st.fractions(min_value=Fraction(1, 1000), max_value=Fraction(5000)),
       band=st.sampled_from([Fraction(0), Fraction(1, 10 ** 7), Fraction(1, 10 ** 4), Fraction(1, 10)]))
@example(threshold=Fraction(91, 100), band=Fraction(1, 10))  # undecided at s = 1 itself: both ends lie beyond it
@example(threshold=Fraction(1), band=Fraction(0))
@example(threshold=Fraction(2), band=Fraction(0))  # undecided exactly where the doubling lands
def test_the_search_brackets_any_threshold_and_stops_where_the_decision_does(threshold, band):
    """A monotone decision with threshold s* and a band around it where it decides neither way: the bracket holds
    s*, its ends are decided ones, and it closes to the width unless the band stops it first."""

    def trial(s):
        if s < threshold * (1 - band):
            return "certified", s
        if s >= threshold * (1 + band) and s > threshold:
            return "infeasible", s
        return "undecided", s

    found = search_scale(trial)
    lo, lo_ev, hi, hi_ev, stop = found.lo, found.lo_evidence, found.hi, found.hi_evidence, found.stop
    assert lo is not None and hi is not None
    assert lo < threshold <= hi and lo_ev == lo and hi_ev == hi
    assert trial(lo)[0] == "certified" and trial(hi)[0] == "infeasible"
    if stop == "width":
        assert hi - lo <= RELATIVE_WIDTH * hi
    else:
        assert stop.startswith("undecided") and band > 0


def test_the_search_says_so_when_even_the_nominal_point_fails_or_nothing_bounds_it():
    none_lo = search_scale(lambda s: ("infeasible", s))
    assert none_lo.lo is None and none_lo.hi == 0 and none_lo.stop == "not certified at s = 0"
    unbounded = search_scale(lambda s: ("certified", s), cap=Fraction(64))
    assert unbounded.lo == 64 and unbounded.hi is None and "no upper end" in unbounded.stop


def _region(name):
    proof = get_proof("ecf-observer")
    ctx = build_context(proof, load_gain_file(GAINS / f"ecf-observer.{name}.toml", proof.schema, proof.id))
    run_obligations(ctx, {"O16-region"})
    return ctx, ctx.results["O16-region"]


def _negative_definite(matrix) -> bool:
    """Sylvester's criterion on −matrix, in exact rationals."""
    m = -matrix
    return all(m[:k, :k].det() > 0 for k in range(1, m.rows + 1))


def test_both_ends_re_check_exactly_on_the_suggested_gains():
    ctx, result = _region("suggested-1-4")
    assert result.verdict is Verdict.PROVED
    d = result.details
    lo, hi = Fraction(result.value["s_lo"]), Fraction(result.value["s_hi"])
    assert 1 <= lo < hi and d["level_lower"] <= lo and d["level_upper"] >= hi
    assert (hi - lo) / hi < 1e-5 and d["relative_width"] == pytest.approx(float((hi - lo) / hi))
    # the lower end: the recorded P makes Sym(PM) negative definite at every vertex of B(s_lo), exactly
    P = sympy.Matrix([[sympy.Rational(Fraction(v).numerator, Fraction(v).denominator) for v in row]
                      for row in d["P at s_lo"]])
    assert _negative_definite(-P)
    W, U = Fraction(ctx.gains["region.W"]), Fraction(ctx.gains["region.u1_bound"])
    w, u = sympy.Rational(lo * W), sympy.Rational(lo * U)
    vertices = refined_vertices(ctx, w, -u, u)
    assert len(vertices) == 8
    for _, M in vertices:
        assert _negative_definite(P * M + M.T * P)
    # the upper end: an exact Farkas certificate among the recorded ones
    farkas = [c for c in result.certificates if isinstance(c, dict) and c.get("type") == "lmi-infeasibility"]
    assert len(farkas) == 1 and verify_infeasibility_certificate(farkas[0])
    # and it speaks of B(s_hi): its vertex blocks carry the box's corners
    labels = [b["label"] for b in farkas[0]["blocks"]]
    assert any(str(sympy.Rational(hi * U)) in label for label in labels), labels


def test_the_paper_gains_have_no_box_at_all():
    _, result = _region("paper")
    assert result.verdict is Verdict.REFUTED
    assert result.details["stop"] == "not certified at s = 0" and result.details["level_upper"] == 0
    assert [t["status"] for t in result.details["trials"]] == ["infeasible", "infeasible"]
    assert verify_infeasibility_certificate(result.certificates[0])


@pytest.mark.parametrize("name, code", [("paper", 3), ("synthesized", 0)])
def test_roa_reports_the_parameter_box(tmp_path, name, code):
    out = tmp_path / "roa.json"
    done = subprocess.run([sys.executable, "-m", "lyapcert", "roa", "--proof", "ecf-observer", "--gains",
                           str(GAINS / f"ecf-observer.{name}.toml"), "--json", str(out)], capture_output=True, text=True)
    assert done.returncode == code, done.stderr
    body = json.loads(out.read_text())
    assert body["obligation"] == "O16-region" and "level:     s, the scale of the box" in done.stdout
    if name == "paper":
        assert body["level_lower"] is None and "proved:    no box" in done.stdout and body["monte_carlo"] is None
    else:
        assert 1 < body["level_lower"] < body["level_upper"] and body["relative_width"] < 1e-5
        runs = body["monte_carlo"]
        assert runs["converged_inside"] == runs["runs_inside"] == 12
        assert "exact Farkas certificate" in done.stdout


def test_the_runs_read_the_region_in_any_recorded_form():
    """O16-region-runs reads s_lo and s_hi as Fractions, as text, or as a JSON result's {"float", "exact"} form."""
    from lyapcert.papers.ecf.parameter_region import _exact

    for value in (Fraction(22239, 827), "22239/827", {"float": 22239 / 827, "exact": "22239/827"}):
        assert _exact(value) == Fraction(22239, 827)
