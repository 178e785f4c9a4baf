"""Paper 002's model constants for an arm of your own (O1, O5), over its configuration domain.

The paper's two-link arm has closed forms (its inertia matrix is affine in cos q2, its Coriolis matrix 2 x 2); an arm
of n joints gets the same constants from covers:

* Mm = inf λmin(Mn) and MM = sup λmax(Mn): the joint-by-joint Gram certificate (``checks.inertia_enclosure``),
  with branch-and-bound eigenvalue covers where it does not apply or leaves a gap, the inner ends Rayleigh quotients
  evaluated in interval arithmetic at a point, so both ends are rigorous;
* the literal inf ‖Mn‖ = inf λmax(Mn): bracketed below by max_i inf M_ii (λmax ≥ every diagonal entry) and above by
  λmax at the configuration where λmin is least, both rigorous;
* sup |c_ijk| over the Christoffel symbols (interval covers), so Cm = n²·sup |c_ijk| as in Sec. 4;
* C* = sup_{q, ‖x‖ = 1} ‖Cn(q, x)‖₂: above by sup_q ‖[C_1 … C_n]‖₂ (Cn(q, x) = Σ_i x_i C_i, (C_i)_kj = c_ijk, and
  ‖Σ x_i C_i‖ ≤ ‖[C_1 … C_n]‖·‖x‖), from a cover of λmax(Σ_i C_i C_iᵀ); below by ‖Cn(q, x)w‖ / (‖x‖‖w‖) at the
  best (q, x, w) a power iteration finds, evaluated in 50-digit interval arithmetic. The bracket need not close.
"""

from __future__ import annotations

from dataclasses import replace
from fractions import Fraction

import numpy as np
import sympy

from lyapcert.certify import region
from lyapcert.certify.eigen_cover import enclose_largest_eigenvalue
from lyapcert.checks.inertia_enclosure import enclose_inertia_extreme
from lyapcert.checks.arm_constants import INERTIA_COVER
from lyapcert.certify.pointwise import rigorous_enclosure
from lyapcert.exact.rational import to_fraction
from lyapcert.exact.rational_interval import RationalInterval
from lyapcert.core.results import Result, Verdict
from lyapcert.papers.vobcde.constants import inertia_bound_verdict

__all__ = ["arm_inertia_bounds", "arm_coriolis_constants", "christoffel_entries"]


def _fraction(value: float) -> Fraction:
    return Fraction(float(value))


def _rational_point(symbols, values) -> dict:
    # the float itself, exactly: the point the cover's Rayleigh bound was evaluated at, inside the domain
    return {s: Fraction(float(v)) for s, v in zip(symbols, values)}


def arm_inertia_bounds(ctx, claimed_Mm) -> Result:
    """O1 for an arm of your own: the result has the value keys of the paper's O1 (Mm, MM, inf_norm, claimed_Mm)."""
    arm, model = ctx.arm, ctx.arm.model
    low = enclose_inertia_extreme(arm, False, tolerances=ctx.tolerances, method=INERTIA_COVER)
    high = enclose_inertia_extreme(arm, True, tolerances=ctx.tolerances, method=INERTIA_COVER)
    Mm = RationalInterval(_fraction(-low.upper), _fraction(-low.attained))
    MM = RationalInterval(_fraction(high.attained), _fraction(high.upper))
    diagonal = [region.enclose_min(model.D[i, i], arm.domain, tolerances=ctx.tolerances) for i in range(model.n)]
    at_min = _rational_point(arm.domain.symbols, low.argmax)
    top = enclose_largest_eigenvalue(model.D.xreplace({s: sympy.Rational(v.numerator, v.denominator)
                                                       for s, v in at_min.items()}), arm.domain,
                                     tolerances=ctx.tolerances)
    inf_norm = RationalInterval(max(_fraction(d.upper) for d in diagonal), _fraction(top.upper))
    claimed = to_fraction(claimed_Mm)
    value = {"Mm": Mm, "MM": MM, "inf_norm": inf_norm, "claimed_Mm": claimed}
    configuration = {str(s): str(v) for s, v in at_min.items()}
    details = {"MM_cells": high.stats.cells, "method": {"Mm": low.stats.method, "MM": high.stats.method},
               "Mm_cells": low.stats.cells, "status": {"Mm": low.status, "MM": high.status},
               "literal_inf_norm": "[max_i inf M_ii, λmax(Mn) where λmin is least]",
               "literal_reading_holds": True if claimed < inf_norm.lo else (False if claimed >= inf_norm.hi else None)}
    text = (f"inf λmin(Mn) ∈ {Mm}, sup λmax(Mn) ∈ {MM}, inf ‖Mn‖ ∈ {inf_norm} (over the arm's domain); "
            f"stated Mm = {float(claimed):g}")
    decided = inertia_bound_verdict(value, text, details, "ENCL (joint-by-joint Gram certificate or eigenvalue "
                                                          "covers of Mn over the domain)")
    if decided is not None:
        return decided
    if claimed > Mm.hi:
        return Result(Verdict.REFUTED, "ENCL (Rayleigh quotient at the witness, interval arithmetic)",
                      f"{text} > inf λmin(Mn): λmin(Mn(q*)) ≤ {float(Mm.hi):.6g} at q* = {configuration}",
                      margin=Mm.hi - claimed, value=value,
                      witness={"configuration": configuration, "lambda_min_upper_bound": str(Mm.hi)}, details=details)
    return Result(Verdict.INCONCLUSIVE, "ENCL", f"{text}: bracket contains the claim", value=value, details=details)


def christoffel_entries(model) -> dict:
    """(i, j, k) -> c_ijk = ½(∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k), expanded, the zeros left out."""
    D, q, n = model.D, model.q, model.n
    half = sympy.Rational(1, 2)
    out = {}
    for i in range(n):
        for j in range(n):
            for k in range(n):
                c = sympy.expand(half * (sympy.diff(D[k, j], q[i]) + sympy.diff(D[k, i], q[j]) - sympy.diff(D[i, j], q[k])))
                if c != 0:
                    out[(i, j, k)] = c
    return out


#: the relative gap each sup |c_ijk| is closed to: Cm = n²·sup|c_ijk| is a bound the proof uses, not a value it needs
#: to nine digits, and each cover then costs a fraction of a second
SUP_GAP = 1e-6


def _sup_abs_by_class(symbols: dict, box, tolerances) -> dict:
    """(i, j, k) of one representative per class of Christoffel symbols equal up to sign (c_ijk = c_jik always) ->
    an enclosure of sup |c| as the larger of sup c and sup −c, each a cover over the coordinates c depends on only."""
    classes = {}
    for key, c in symbols.items():
        if c not in classes.values() and sympy.expand(-c) not in classes.values():
            classes[key] = c
    out = {}
    for key, c in classes.items():
        used = {s: (box.lower[i], box.upper[i]) for i, s in enumerate(box.symbols) if c.has(s)}
        sub = region.Box.of(used) if used else box
        up, down = (region.enclose_max(e, sub, tolerances=tolerances) for e in (c, -c))
        best = up if up.attained >= down.attained else down
        out[key] = region.Enclosure(best.attained, max(up.upper, down.upper), best.argmax,
                                    "proved" if up.status == down.status == "proved" else "inconclusive", best.stats)
    return out


def _best_direction(blocks, n, rng, starts=8, iterations=60):
    """A local maximiser (x, w) of ‖Σ x_i C_i w‖ over unit x, w (the trilinear power iteration), in floats."""
    best = (-1.0, None, None)
    for _ in range(starts):
        x = rng.normal(size=n)
        x /= np.linalg.norm(x)
        for _ in range(iterations):
            C = np.tensordot(x, blocks, axes=1)
            u, sigma, vt = np.linalg.svd(C)
            z, w = u[:, 0], vt[0]
            x = np.array([z @ blocks[i] @ w for i in range(n)])
            norm = np.linalg.norm(x)
            if norm == 0:
                break
            x /= norm
        value = float(np.linalg.norm(np.tensordot(x, blocks, axes=1) @ w))
        if value > best[0]:
            best = (value, x, w)
    return best


def arm_coriolis_constants(ctx, claimed_Cm) -> Result:
    """O5 for an arm of your own: the result has the value keys of the paper's O5 (sup_cijk, n2_sup_cijk, C_star,
    claimed_Cm)."""
    arm, model = ctx.arm, ctx.arm.model
    n, box, q = model.n, arm.domain, list(model.q)
    symbols = christoffel_entries(model)
    sups = _sup_abs_by_class(symbols, box, replace(ctx.tolerances, enclosure_relative_gap=SUP_GAP))
    sup_c = RationalInterval(max((_fraction(e.attained) for e in sups.values()), default=Fraction(0)),
                             max((_fraction(e.upper) for e in sups.values()), default=Fraction(0)))
    n2 = sup_c * (n * n)
    blocks = [sympy.Matrix(n, n, lambda k, j, i=i: symbols.get((i, j, k), 0)) for i in range(n)]
    gram = sum((B * B.T for B in blocks), sympy.zeros(n, n))  # not expanded: the cover compiles it as it is
    unfolding = enclose_largest_eigenvalue(gram, box, tolerances=ctx.tolerances)
    upper = Fraction(float(np.sqrt(unfolding.upper)) * (1 + 1e-12))  # the factor covers the float root's rounding
    # the inner end: the best (q, x, w) of a power iteration at seeded configurations, evaluated rigorously
    rng = np.random.default_rng(ctx.tolerances.seed)
    numeric = sympy.lambdify(q, [B.tolist() for B in blocks], modules="numpy", cse=True)
    lo, hi = box.float_bounds
    candidates = [np.array(unfolding.argmax, dtype=float)] + [lo + rng.random(n) * (hi - lo) for _ in range(32)]
    found = max(((_best_direction(np.array(numeric(*c), dtype=float), n, rng), c) for c in candidates),
                key=lambda item: item[0][0])
    (_, x, w), where = found
    xs, ws = sympy.symbols(f"x1:{n + 1}", real=True), sympy.symbols(f"w1:{n + 1}", real=True)
    C = sum((xi * B for xi, B in zip(xs, blocks)), sympy.zeros(n, n))
    image = C * sympy.Matrix(ws)
    ratio = (image.T * image)[0, 0] / (sum(v**2 for v in xs) * sum(v**2 for v in ws))
    point = [Fraction(float(v)) for v in list(where) + list(x) + list(w)]  # exact: q stays inside the domain
    squared_lower, _ = rigorous_enclosure(ratio, q + list(xs) + list(ws), point)
    lower = Fraction(float(np.sqrt(max(float(squared_lower), 0.0))) * (1 - 1e-12))
    C_star = RationalInterval(min(lower, upper), upper)
    claimed = to_fraction(claimed_Cm)
    value = {"sup_cijk": sup_c, "n2_sup_cijk": n2, "C_star": C_star, "claimed_Cm": claimed}
    # every upper end is rigorous whether or not its cover closed its gap: the claim needs only those
    witness_point = {"q": [float(v) for v in where], "x": [float(v) for v in x], "w": [float(v) for v in w]}
    details = {"cijk_sup": {f"c{i + 1}{j + 1}{k + 1}": e.to_dict() for (i, j, k), e in sups.items()},
               "C_star_upper": "sup_q ‖[C_1 … C_n]‖₂ (a cover of λmax(Σ C_i C_iᵀ)); the lower end at a point",
               "C_star_lower_at": witness_point, "unfolding_cells": unfolding.stats.cells}
    text = f"sup|c_ijk| ∈ {sup_c}, n²·sup|c_ijk| ∈ {n2}, C* ∈ {C_star}; stated Cm = {float(claimed):g}"
    if claimed >= C_star.hi:
        return Result(Verdict.PROVED, "ENCL (interval covers of the Christoffel symbols and of ‖[C_1 … C_n]‖)",
                      f"{text}: ‖Cn(q,x)‖ ≤ Cm‖x‖ holds", margin=claimed - C_star.hi, value=value, details=details)
    if claimed < C_star.lo:
        return Result(Verdict.REFUTED, "ENCL (‖Cn(q,x)w‖/(‖x‖‖w‖) at the witness, 50-digit intervals)",
                      f"{text}: Property 3 fails at the witness", margin=claimed - C_star.lo, value=value,
                      witness=witness_point, details=details)
    return Result(Verdict.INCONCLUSIVE, "ENCL", f"{text}: undecided (the bracket of C* contains the claim)",
                  value=value, details=details)
