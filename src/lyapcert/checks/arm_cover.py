"""The set-point obligations on a matrix function of an arm's configuration, decided by branch-and-bound covers:
for an arm of your own, whose matrices are long trigonometric expressions with no small set of features to
reduce to vertices (the paper's 2-link arm keeps its exact vertex reduction, ``checks.generic``).

* sup_q ‖A(q)‖₂ for symmetric A (the gravity constant γ): a rigorous bracket from the covers of λmax(A) and
  λmax(−A) (``certify.eigen_cover``); a cover that ends on its cell budget still gives a valid, wider bracket.
* inf_q λmin(D(q)) > 0 (the inertia matrix): the cover of λmax(−D).
* Q(q) ⪰ εI for every q: ``certify.region.certify_matrix_lower_bound``, whose refutation is a configuration and
  a direction re-evaluated at 50 digits.
"""

from __future__ import annotations

from fractions import Fraction

import sympy

from lyapcert.certify.eigen_cover import enclose_largest_eigenvalue, enclose_spectral_norm
from lyapcert.certify.region import certify_matrix_lower_bound
from lyapcert.core.errors import ModelError
from lyapcert.core.results import Result, Verdict
from lyapcert.exact.rational import to_fraction

__all__ = ["cover_spectral_norm", "cover_lambda_min_positive", "cover_matrix_bound"]


def _symmetric(A: sympy.Matrix) -> None:
    if any(sympy.expand(e) != 0 for e in (A - A.T)):
        raise ModelError("matrix is not symmetric; its spectral norm is not max(λmax(A), λmax(−A))")


def _named(box, point) -> dict:
    return {str(s): float(v) for s, v in zip(box.symbols, point)}


def cover_spectral_norm(get_matrix, get_box):
    """Model constant sup_q ‖A(q)‖₂ of a symmetric A, bracketed by two eigenvalue covers."""

    def check(ctx) -> Result:
        A, box = sympy.Matrix(get_matrix(ctx)), get_box(ctx)
        _symmetric(A)
        norm = enclose_spectral_norm(A, box, tolerances=ctx.tolerances)
        lower, upper = Fraction(norm.lower), Fraction(norm.upper)
        return Result(
            Verdict.PROVED, "ENCL (branch-and-bound covers of λmax(A) and λmax(−A))",
            f"sup ‖·‖₂ ∈ [{float(lower):.10g}, {float(upper):.10g}], attained near q = "
            f"({', '.join(f'{v:.6g}' for v in norm.argmax)})"
            + ("" if norm.status == "proved" else " (a cover ended on its cell budget: the bracket is wider, and still holds)"),
            value={"lower": lower, "upper": upper, "argmax": [repr(float(v)) for v in norm.argmax]},
            details={"cover of λmax(A)": norm.covers[0].to_dict(), "cover of λmax(−A)": norm.covers[1].to_dict()})

    return check


def cover_lambda_min_positive(get_matrix, get_box, claim: str):
    """inf_q λmin(D(q)) > 0, from the cover of λmax(−D): proved, refuted at a configuration, or inconclusive."""

    def check(ctx) -> Result:
        D, box = sympy.Matrix(get_matrix(ctx)), get_box(ctx)
        enclosure = enclose_largest_eigenvalue(-D, box, tolerances=ctx.tolerances)
        lower, upper = Fraction(-enclosure.upper), Fraction(-enclosure.attained)
        verdict = Verdict.PROVED if lower > 0 else (Verdict.REFUTED if upper <= 0 else Verdict.INCONCLUSIVE)
        return Result(verdict, "ENCL (branch-and-bound cover of λmax(−D))",
                      f"{claim}: inf λmin ∈ [{float(lower):.10g}, {float(upper):.10g}]", margin=lower,
                      value={"lower": lower, "upper": upper, "argmin": _named(box, enclosure.argmax)},
                      witness=None if verdict is not Verdict.REFUTED else {"configuration": _named(box, enclosure.argmax)},
                      details={"cover": enclosure.to_dict()})

    return check


def cover_matrix_bound(get_matrix, get_box, get_level, claim: str):
    """Q(q) ⪰ εI for every q in the box, by a Weyl cover; refuted by a configuration and direction where the
    Rayleigh quotient, at 50 digits, is below ε."""

    def check(ctx) -> Result:
        Q, box, level = sympy.Matrix(get_matrix(ctx)), get_box(ctx), to_fraction(get_level(ctx))
        outcome = certify_matrix_lower_bound(Q, box, level, tolerances=ctx.tolerances, progress=ctx.progress)
        details = {"cover": outcome.stats.to_dict()}
        if outcome.status == "proved":
            lower = Fraction(outcome.certified_lower)
            return Result(Verdict.PROVED, "REGION (Weyl cover, outward rounding)",
                          f"{claim}: λmin ≥ {float(lower):.6g} ≥ ε = {float(level):.6g} for every q",
                          margin=lower - level, value={"certified_lambda_min_lower": lower}, details=details)
        if outcome.status == "refuted":
            return Result(Verdict.REFUTED, "REGION (Weyl cover); 50-digit Rayleigh quotient at the witness",
                          f"{claim}: violated at q = ({', '.join(f'{v:.6g}' for v in outcome.witness_point)}): "
                          f"xᵀQx/xᵀx = {float(outcome.witness_value):.6g} < ε = {float(level):.6g}",
                          witness={"configuration": _named(box, outcome.witness_point),
                                   "direction": outcome.witness_vector, "rayleigh_quotient": str(outcome.witness_value)},
                          details=details)
        return Result(Verdict.INCONCLUSIVE, "REGION", f"{claim}: the cover ended on its cell budget", details=details)

    return check
