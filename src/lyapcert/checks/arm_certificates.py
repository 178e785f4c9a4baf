"""The set-point obligations on an arm's constants, decided by the same joint-by-joint certificates as
``lyapcert arm`` (checks.arm_constants), over every joint's full circle: one certified path per constant.

* sup_q ‖∂τg/∂q(q)‖₂ (γ): ``arm_constants.gamma_bracket``, the gravity certificate's outer end and a rigorous
  Rayleigh quotient at the best configuration found for the inner one;
* inf_q λmin(D(q)) > 0: the inertia certificate of ``arm_constants`` (Mm), refuted only by its rigorous inner end;
* K + ∂τg/∂q(q) ⪰ εI for every q, with K diagonal: the gravity certificate of λmax(−∂τg/∂q − K) ≤ −ε, refuted by a
  configuration and a direction whose Rayleigh quotient, in 30-digit interval arithmetic, is below ε.

Where a certificate does not apply (a prismatic joint, a K that is not diagonal) or does not decide, the cover
check it replaces runs, so nothing an arm could prove before is lost.
"""

from __future__ import annotations

import dataclasses
from fractions import Fraction

import mpmath
import numpy as np
import sympy

from lyapcert.certify.gravity_certificate import certify_gravity_bound
from lyapcert.certify.pointwise import rigorous_enclosure
from lyapcert.certify.region import Box
from lyapcert.core.results import Result, Verdict
from lyapcert.exact.rational import to_fraction
from lyapcert.models.chain_gravity import gravity_chain
from lyapcert.models.chain_recursion import NotARevoluteChain, revolute_chain

__all__ = ["certified_gravity_norm", "certified_inertia_positive", "certified_gravity_shift_bound"]

#: the witness search for K + ∂τg/∂q ⪰ εI: seeded samples of the torus, then local descents from the best few
WITNESS_SAMPLES = 2048
WITNESS_STARTS = 16


def _on_the_circle(arm):
    """The arm with every joint over its full circle (the theorem's claims hold for every configuration)."""
    return dataclasses.replace(arm, domain=Box.of({q: (0, 2 * sympy.pi) for q in arm.model.q}))


def _memo(ctx, key, compute):
    """One certificate per constant and check context: R7 and the properness of V read the same Mm."""
    store = ctx.objects.setdefault("_arm_certificates", {})
    if key not in store:
        store[key] = compute()
    return store[key]


def certified_gravity_norm(get_arm, fallback):
    """Model constant γ = sup_q ‖∂τg/∂q(q)‖₂ by the gravity certificate; ``fallback`` (the covers) where it gives
    no outer end."""

    def check(ctx) -> Result:
        from lyapcert.checks.arm_constants import gamma_bracket

        arm = _on_the_circle(get_arm(ctx))
        bracket = _memo(ctx, "gamma", lambda: gamma_bracket(arm, relative_gap=ctx.tolerances.enclosure_relative_gap,
                                                            tolerances=ctx.tolerances, progress=ctx.progress))
        if bracket.upper is None or bracket.lower is None:
            result = fallback(ctx)
            result.details = {**(result.details or {}), "gravity certificate": bracket.to_dict()}
            return result
        lower, upper = Fraction(bracket.lower), Fraction(bracket.upper)
        how = ("the joint-by-joint gravity certificate" if bracket.method == "chain"
               else f"covers ({bracket.method})")
        return Result(
            Verdict.PROVED, f"ENCL ({how}, as lyapcert arm)",
            f"sup ‖∂τg/∂q‖₂ ∈ [{float(lower):.10g}, {float(upper):.10g}] {bracket.units}, attained near q = "
            f"({', '.join(f'{v:.6g}' for v in bracket.at.values())})"
            + ("" if bracket.status == "proved" else f" (open by more than the gap: {bracket.reason})"),
            value={"lower": lower, "upper": upper, "argmax": [repr(float(v)) for v in bracket.at.values()]},
            details={"gamma": bracket.to_dict()})

    return check


def certified_inertia_positive(get_arm, claim: str):
    """inf_q λmin(D(q)) > 0 from the inertia certificate of ``lyapcert arm`` (Mm): proved, refuted at a
    configuration, or inconclusive."""

    def check(ctx) -> Result:
        from lyapcert.checks.arm_constants import arm_constants

        arm = _on_the_circle(get_arm(ctx))
        (bracket,) = _memo(ctx, "Mm", lambda: arm_constants(
            arm, relative_gap=ctx.tolerances.enclosure_relative_gap, tolerances=ctx.tolerances,
            progress=ctx.progress, names=("Mm",)))
        lower = None if bracket.lower is None else Fraction(bracket.lower)
        upper = None if bracket.upper is None else Fraction(bracket.upper)
        if lower is not None and lower > 0:
            verdict = Verdict.PROVED
        elif upper is not None and upper <= 0:
            verdict = Verdict.REFUTED
        else:
            verdict = Verdict.INCONCLUSIVE
        shown = (f"[{'−∞' if lower is None else f'{float(lower):.10g}'}, "
                 f"{'+∞' if upper is None else f'{float(upper):.10g}'}]")
        how = "the joint-by-joint inertia certificate" if bracket.method == "chain" else f"covers ({bracket.method})"
        return Result(verdict, f"ENCL ({how}, as lyapcert arm's Mm)",
                      f"{claim}: inf λmin ∈ {shown} {bracket.units}"
                      + ("" if bracket.status == "proved" else f" ({bracket.reason or bracket.status})"),
                      margin=lower, value={"lower": lower, "upper": upper, "argmin": bracket.at},
                      witness=None if verdict is not Verdict.REFUTED else {"configuration": bracket.at},
                      details={"Mm": bracket.to_dict()})

    return check


def certified_gravity_shift_bound(get_arm, get_matrix, get_level, claim: str, fallback, strict: bool = False):
    """K + ∂τg/∂q(q) ⪰ εI for every q, for the diagonal K that ``get_matrix`` gives: the gravity certificate of
    λmax(−∂τg/∂q − K) ≤ −ε proves it; a configuration and a direction whose Rayleigh quotient, enclosed at 30
    digits, is below ε refutes it (``strict``: ≻ εI, so a quotient at ε refutes too); otherwise, and for a K that is not diagonal or an arm that is not a revolute
    chain, ``fallback`` (the cover) decides."""

    def check(ctx) -> Result:
        arm = get_arm(ctx)
        K = sympy.Matrix(get_matrix(ctx))
        level = to_fraction(get_level(ctx))
        if not K.is_diagonal() or not all(x.is_Rational for x in K.diagonal()):
            return fallback(ctx)
        try:
            chain = gravity_chain(revolute_chain(arm.description), arm.gravity)
        except NotARevoluteChain:
            return fallback(ctx)
        diagonal = [sympy.Rational(x) for x in K.diagonal()]
        ctx.progress(f"{claim}: joint-by-joint gravity certificate of λmax(−∂τg/∂q − K) (SDP, exact and arb checks)")
        bound = certify_gravity_bound(chain, -1, shift=diagonal)
        details = {"gravity certificate": bound.to_dict()}
        lower = None if bound.status != "proved" else -Fraction(bound.bound)  # λmin(K + ∂τg/∂q) ≥ −bound
        if lower is not None and (lower > level if strict else lower >= level):
            return Result(Verdict.PROVED, "CERT (joint-by-joint gravity certificate, exact LDLᵀ and arb residuals)",
                          f"{claim}: λmin ≥ {float(lower):.6g} {'>' if strict else '≥'} {float(level):.6g} for every q",
                          margin=lower - level, value={"certified_lambda_min_lower": lower}, details=details)
        witness = _witness(chain, arm.model, [Fraction(int(x.p), int(x.q)) for x in diagonal], level, strict)
        if witness is not None:
            point, vector, quotient = witness
            names = [str(q) for q in arm.model.q]
            return Result(Verdict.REFUTED, "30-digit interval Rayleigh quotient at a configuration",
                          f"{claim}: violated at q = ({', '.join(f'{v:.6g}' for v in point)}): "
                          f"xᵀQx/xᵀx ≤ {float(quotient):.6g} {'≤' if strict else '<'} {float(level):.6g}",
                          witness={"configuration": dict(zip(names, [float(v) for v in point])),
                                   "direction": [float(v) for v in vector], "rayleigh_quotient_upper": str(quotient)},
                          details=details)
        result = fallback(ctx)
        result.details = {**(result.details or {}), **details}
        return result

    return check


def _witness(chain, model, exact_diagonal: list, level: Fraction, strict: bool):
    """A configuration and direction where xᵀ(K + ∂τg/∂q)x/xᵀx < ε, the quotient's upper end proved in 30-digit
    interval arithmetic on the model's own ∂τg/∂q; None where the search finds none."""
    import scipy.optimize

    n = chain.n
    diagonal = np.array([float(x) for x in exact_diagonal])
    rng = np.random.default_rng(0)
    samples = rng.uniform(-np.pi, np.pi, (WITNESS_SAMPLES, n))

    def least(points):
        return np.linalg.eigvalsh(chain.hessian(points) + np.diag(diagonal))[:, 0]

    values = least(samples)
    best, best_value = None, np.inf
    for start in samples[np.argsort(values)[:WITNESS_STARTS]]:
        found = scipy.optimize.minimize(lambda x: least(x)[0], start, method="L-BFGS-B")
        if found.fun < best_value:
            best, best_value = found.x, float(found.fun)
    if best is None or best_value > float(level) or (best_value == float(level) and not strict):
        return None
    _, vectors = np.linalg.eigh(chain.hessian(best)[0] + np.diag(diagonal))
    vector = vectors[:, 0]
    quotient = _rayleigh_upper(model, best, vector, exact_diagonal)
    return (best, vector, quotient) if (quotient <= level if strict else quotient < level) else None


def _rayleigh_upper(model, point, vector, diagonal) -> Fraction:
    """An upper bound of vᵀ(K + ∂τg/∂q(point))v / vᵀv in 30-digit interval arithmetic, at the exact floats."""
    H, q = model.gravity_jacobian, list(model.q)
    n = model.n
    memo = {}
    iv = mpmath.iv
    saved = iv.dps
    iv.dps = 30
    try:
        v = [_interval(Fraction(float(c))) for c in vector]
        form = iv.mpf(0)
        for i in range(n):
            for j in range(n):
                lower, upper = rigorous_enclosure(H[i, j], q, point, digits=30, memo=memo)
                entry = iv.mpf([lower, upper]) + (_interval(diagonal[i]) if i == j else 0)
                form += v[i] * v[j] * entry
        quotient = form / sum((c * c for c in v), iv.mpf(0))
        top = mpmath.mpf(quotient.b)
        if not mpmath.isfinite(top):  # an unbounded enclosure witnesses nothing
            return Fraction(10) ** 300
        sign, mantissa, exponent, _ = top._mpf_  # the upper end, exactly
        return (-1) ** sign * Fraction(int(mantissa)) * Fraction(2) ** int(exponent)
    finally:
        iv.dps = saved


def _interval(x: Fraction):
    """An exact rational as a (tight, outward-rounded) interval at the current precision."""
    return mpmath.iv.mpf(x.numerator) / x.denominator


def certified_potential_hessian(get_arm, get_K, get_Kp, get_level, claim: str, fallback, strict: bool = False):
    """H(q) = [[K + ∂τg/∂q(q), −K], [−K, K + Kp]] ⪰ εI for every q (≻ with ``strict``), K and Kp diagonal.

    With P = K + Kp − εI ≻ 0 (diagonal, checked exactly), the Schur complement lemma makes H − εI ⪰ 0 (≻ 0) at q
    exactly when ∂τg/∂q(q) + Δ ⪰ 0 (≻ 0), Δ = K − εI − K P⁻¹ K, a diagonal matrix of exact rationals: the gravity
    certificate with that shift decides it for every q, and a configuration and direction where the quotient of
    ∂τg/∂q + Δ is below 0 refutes it. Where P is not positive definite, or K or Kp is not diagonal, ``fallback``
    decides."""

    def check(ctx) -> Result:
        K, Kp = sympy.Matrix(get_K(ctx)), sympy.Matrix(get_Kp(ctx))
        level = to_fraction(get_level(ctx))
        if not (K.is_diagonal() and Kp.is_diagonal()) or not all(x.is_Rational for x in [*K.diagonal(), *Kp.diagonal()]):
            return fallback(ctx)
        eps = sympy.Rational(level.numerator, level.denominator)
        P = [k + kp - eps for k, kp in zip(K.diagonal(), Kp.diagonal())]
        if any(p <= 0 for p in P):
            return fallback(ctx)
        shift = sympy.diag(*[k - eps - k * k / p for k, p in zip(K.diagonal(), P)])
        reduced = certified_gravity_shift_bound(get_arm, lambda c: shift, lambda c: 0,
                                                f"{claim} ⇔ ∂τg/∂q + Δ {'≻' if strict else '⪰'} 0 (Schur complement)",
                                                fallback, strict=strict)
        result = reduced(ctx)
        if result.verdict in (Verdict.PROVED, Verdict.REFUTED) and "gravity certificate" in (result.details or {}) \
                and result.method.startswith(("CERT", "30-digit")):
            result.message = (f"{claim}: K + Kp − εI ≻ 0 (exact), so by the Schur complement lemma it holds at q "
                              f"exactly when ∂τg/∂q(q) + Δ {'≻' if strict else '⪰'} 0 with Δ = K − εI − K(K + Kp − εI)⁻¹K = "
                              f"diag({', '.join(str(x) for x in shift.diagonal())}); " + result.message)
            result.details = {**result.details, "schur shift": [str(x) for x in shift.diagonal()]}
            if result.verdict is Verdict.PROVED:
                result.margin = None  # the reduced form's margin is not H's distance to εI
        return result

    return check
