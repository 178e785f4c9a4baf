"""Checks on potentials U(x): positivity away from 0 and uniqueness of the
critical point ∇U = 0 (which is what LaSalle arguments for mechanical systems
reduce to: equilibria of the closed loop are critical points of U).
"""

from __future__ import annotations

import mpmath
import numpy as np

from lyapcert.certify import pointwise

from lyapcert.certify import region
from lyapcert.core.errors import InternalInconsistency
from lyapcert.core.results import Result, Verdict
from lyapcert.certify.roots import enclose_roots

__all__ = ["potential_positive", "unique_critical_point"]


def potential_positive(get_potential, get_variables, get_radius, sufficient: str):
    """U(x) > 0 for x ≠ 0 (and U proper). Proved through the premise ``sufficient``
    (a proved uniform Hessian bound); refuted by a point with U ≤ 0, x ≠ 0,
    re-evaluated at 50 digits; otherwise inconclusive."""

    def check(ctx) -> Result:
        premise = ctx.result(sufficient)
        if premise.verdict is Verdict.PROVED:
            return Result(Verdict.PROVED, "LOGIC",
                          f"{sufficient} gives ∇²U ⪰ εI everywhere, so U(x) ≥ (ε/2)‖x‖² (U(0) = 0, ∇U(0) = 0): "
                          "positive definite and proper", details={"premise": sufficient})
        U, variables = get_potential(ctx), list(get_variables(ctx))
        radius = float(get_radius(ctx))
        box = region.Box.of({v: (-radius, radius) for v in variables})
        # search for min U over the box away from the origin: maximise -U
        x, value, _ = region.search_max(-U, variables, box, ctx.tolerances)
        if value > 0 and np.linalg.norm(x) > 1e-6:
            exact = pointwise.high_precision_value(U, variables, x, ctx.tolerances.identity_probe_digits)
            if pointwise.confirms(U, variables, x, 0, at_least=False, strict=True):
                return Result(Verdict.REFUTED, "REGION (witness search, 50-digit re-evaluation)",
                              f"U = {mpmath.nstr(exact, 8)} < 0 at x ≠ 0: V is not positive definite",
                              margin=float(exact), witness={"x": [float(c) for c in x], "U": str(exact)},
                              details={"premise": sufficient, "search_radius": radius})
        return Result(Verdict.INCONCLUSIVE, "REGION", f"{sufficient} not proved and no point with U ≤ 0 found",
                      details={"premise": sufficient, "search_radius": radius})

    return check


def unique_critical_point(get_gradient, get_variables, get_radius, implied_by: str, describe_equilibrium):
    """∇U(x) = 0 only at x = 0: implied by ``implied_by`` (strong convexity) and
    checked independently by a certified Krawczyk enclosure of every root in
    the box |xᵢ| ≤ radius, which must contain every root. A certified root
    other than 0 refutes (it is a second equilibrium of the closed loop)."""

    def check(ctx) -> Result:
        F, variables = get_gradient(ctx), list(get_variables(ctx))
        radius = float(get_radius(ctx))
        box = region.Box.of({v: (-radius, radius) for v in variables})
        outcome = enclose_roots(F, box, tolerances=ctx.tolerances, progress=ctx.progress)
        origin = [0.0] * len(variables)
        spurious = [r for r in outcome.roots if not r.contains(origin)]
        implied = ctx.result(implied_by).verdict is Verdict.PROVED
        details = {"box_radius": radius, "cover": outcome.stats.to_dict(), "cover_status": outcome.status,
                   "roots": [r.to_dict() for r in outcome.roots], "implied_by": implied_by}
        if spurious:
            if implied:
                raise InternalInconsistency(f"{implied_by} proved but a second critical point was certified")
            equilibria = [describe_equilibrium(ctx, r.midpoint) for r in spurious]
            return Result(Verdict.REFUTED, "REGION (Krawczyk root enclosure)",
                          f"{len(spurious)} spurious equilibri{'um' if len(spurious) == 1 else 'a'} certified; "
                          "the closed loop is not globally asymptotically stable",
                          witness={"equilibria": equilibria, "root_boxes": [r.to_dict() for r in spurious]},
                          refutes_conclusion=True, details=details)
        if implied:
            return Result(Verdict.PROVED, "LOGIC + REGION",
                          f"unique critical point: implied by {implied_by}; Krawczyk cover "
                          f"{'agrees' if outcome.status == 'complete' else 'incomplete (budget)'}", details=details)
        if outcome.status == "complete":
            return Result(Verdict.PROVED, "REGION (Krawczyk root enclosure)",
                          "the only root of ∇U in the a-priori box is 0", details=details)
        return Result(Verdict.INCONCLUSIVE, "REGION", "root cover incomplete within budget", details=details)

    return check
