"""Checks shared by the elastic-joint proofs (paper 003, Secs. 4.3–4.4): positivity
conditions under the `global` and `at-target` readings, the Schur-complement
relation between them, and strict positivity of V from a unique critical point.
"""

from __future__ import annotations

from fractions import Fraction

import sympy
import numpy as np

from lyapcert.core.errors import InputError, ModelError
from lyapcert.certify import pointwise

from lyapcert.certify import region
from lyapcert.exact.rational import positive_definite_certificate, to_fraction
from lyapcert.core.results import Result, Verdict
from lyapcert.exact.eigen import lambda_min_bracket
from lyapcert.papers.passivity.rigid import configuration_sup_norm

__all__ = ["matrix_positive_at", "scalar_field_positive", "storage_positive"]


def matrix_positive_at(get_matrix, get_point, get_level, claim: str):
    """A(q*) ⪰ level·I at one configuration q* (exact LDLᵀ, or an exact violating direction)."""

    def check(ctx) -> Result:
        A = sympy.Matrix(get_matrix(ctx)).subs(get_point(ctx))
        level = to_fraction(get_level(ctx))
        A = A.applyfunc(lambda e: sympy.nsimplify(sympy.simplify(e)))
        if any(not e.is_Rational for e in A):
            raise ModelError(f"{claim}: the matrix at the point is not rational ({A})")
        holds, cert = positive_definite_certificate(A, level, label=claim)
        if holds:
            return Result(Verdict.PROVED, "EXACT (LDLᵀ)", f"{claim}: holds with level {level}", certificates=[cert],
                          margin=min(Fraction(v) for v in cert["D"]))
        return Result(Verdict.REFUTED, "EXACT (direction)", f"{claim}: violated, xᵀ(A − εI)x = "
                      f"{float(Fraction(cert['value'])):.6g} ≤ 0", witness={"direction": cert["x"], "value": cert["value"],
                                                                            "point": {str(k): str(v) for k, v in get_point(ctx).items()}},
                      certificates=[cert])

    return check


def scalar_field_positive(get_expr, get_box, get_level, claim: str):
    """f(q) > level for every q in the box: certified enclosure of inf f; refuted by a point (50 digits)."""

    def check(ctx) -> Result:
        f, box = get_expr(ctx), get_box(ctx)
        level = float(get_level(ctx))
        enclosure = region.enclose_min(f, box, tolerances=ctx.tolerances)
        lower, attained = enclosure.upper, enclosure.attained  # enclose_min: 'upper' holds the certified lower bound
        value = {"certified_inf_lower": lower, "attained": attained, "argmin": enclosure.argmax}
        if enclosure.status == "proved" and lower > level:
            return Result(Verdict.PROVED, "ENCL (interval branch and bound)",
                          f"{claim}: inf ∈ [{lower:.10g}, {attained:.10g}] > {level:g}", margin=lower - level,
                          value=value, details={"enclosure": enclosure.to_dict()})
        symbols = list(box.symbols)
        if pointwise.confirms(f, symbols, enclosure.argmax, level, at_least=False):
            return Result(Verdict.REFUTED, "ENCL (value at the witness, rigorous 50-digit enclosure)",
                          f"{claim}: value {attained:.10g} ≤ {level:g} at {dict(zip(map(str, symbols), enclosure.argmax))}",
                          margin=attained - level, value=value,
                          witness={"point": dict(zip(map(str, symbols), enclosure.argmax)), "value": attained},
                          details={"enclosure": enclosure.to_dict()})
        return Result(Verdict.INCONCLUSIVE, "ENCL", f"{claim}: inf ∈ [{lower:.6g}, {attained:.6g}] undecided",
                      value=value, details={"enclosure": enclosure.to_dict()})

    return check


def storage_positive(uniform_id: str, unique_root_id: str, get_quadratic_part, get_gains_positive, claim: str):
    """V positive definite and proper: from a uniform Hessian bound (``uniform_id``), or else from a
    unique critical point (``unique_root_id``) of a potential whose quadratic part is positive definite
    (so it is proper, its minimum is attained at a critical point, hence at 0)."""

    def check(ctx) -> Result:
        gains_ok, gains_text = get_gains_positive(ctx)
        if not gains_ok:
            return Result(Verdict.REFUTED, "EXACT", f"{claim}: {gains_text}", witness={"gains": gains_text})
        uniform, unique = ctx.result(uniform_id).verdict, ctx.result(unique_root_id).verdict
        quadratic_ok, cert = positive_definite_certificate(get_quadratic_part(ctx), 0, label="quadratic part of P")
        details = {"premises": {uniform_id: uniform.value, unique_root_id: unique.value},
                   "quadratic_part_positive_definite": quadratic_ok}
        if uniform is Verdict.PROVED:
            return Result(Verdict.PROVED, "LOGIC", f"{claim}: {uniform_id} gives ∇²P ⪰ εI, so P ≥ (ε/2)‖·‖² ({gains_text})",
                          details=details)
        if unique is Verdict.PROVED and quadratic_ok:
            return Result(Verdict.PROVED, "LOGIC + EXACT (LDLᵀ)",
                          f"{claim}: P is proper (positive definite quadratic part, bounded G) and 0 is its only critical "
                          f"point ({unique_root_id}), so its global minimum is at 0 ({gains_text})",
                          certificates=[cert], details=details)
        if unique is Verdict.REFUTED:
            root = ctx.result(unique_root_id)
            return Result(Verdict.INCONCLUSIVE, "LOGIC",
                          f"{claim}: a second critical point exists ({unique_root_id}); positivity is not decided",
                          details=details | {"roots": root.witness})
        return Result(Verdict.INCONCLUSIVE, "LOGIC", f"{claim}: neither {uniform_id} nor {unique_root_id} is proved",
                      details=details)

    return check


def equilibrium_box_radius(ej, Kp, tolerances) -> float:
    """Every root of (4.2) lies in |x1|, |x3| ≤ R: (4.2b) gives x1 = K⁻¹(K + Kp)x3, then (4.2a) gives
    Kp x3 = −(τg(x1+qd) − τg(qd)), so ‖x3‖ ≤ 2 sup‖τg‖/λmin(Kp) and ‖x1‖ ≤ ‖K⁻¹(K+Kp)‖‖x3‖."""


    sup_tau = configuration_sup_norm(ej.link.tau_g, ej.link.q, tolerances)
    lam = float(lambda_min_bracket(Kp).lower)
    if lam <= 0:
        raise InputError("Kp must be positive definite for the a-priori root box")
    r3 = 2 * sup_tau / lam
    gain = float(np.linalg.norm(np.array((ej.K.inv() * (ej.K + Kp)).evalf(30), dtype=float), 2))
    return max(r3, gain * r3) * (1 + 1e-9) + 1e-9
