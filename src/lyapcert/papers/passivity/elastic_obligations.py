"""Obligations shared by the elastic-joint proofs (paper 003, Secs. 4.3 and 4.4): the
positivity conditions (i), (ii) under both readings, H_SF ⪰ εI (M2–M4) and the
unique root of (4.2) (M11), declared once and used by both proof modules.

A proof using them provides, in its context: ``ej`` (ElasticJoint), ``Kp``
(matrix) and ``q`` (the link configuration symbol).
"""

from __future__ import annotations

from fractions import Fraction

import sympy

from lyapcert.checks.generic import all_of, identity, matrix_bound_at_vertices, negative_at_witness
from lyapcert.papers.passivity.elastic_checks import (
    equilibrium_box_radius, matrix_positive_at, scalar_field_positive, storage_positive,
)
from lyapcert.papers.passivity.elastic_joint import ELASTIC_SINGLE_LINK, ElasticJoint, single_link
from lyapcert.core.gainfile import Scalar
from lyapcert.core.obligation import Kind, Obligation
from lyapcert.core.results import Result, Verdict
from lyapcert.exact.rational import positive_definite_certificate, to_fraction
from lyapcert.checks.potential import unique_critical_point
from lyapcert.certify.region import Box

__all__ = ["MODEL_FIELDS", "elastic_schema_sections", "elastic_instance", "positivity_obligations", "unique_root_obligation",
           "potential_quadratic_part", "schur_condition", "link_pm_check", "link_storage_positive"]

MODEL_FIELDS = {p: Scalar(f"{doc} (single-link example of the spec, an assumption)", sign="positive", default=v)
                for p, doc, v in (("D1", "link inertia D1 [kg m²]", ELASTIC_SINGLE_LINK["D1"]),
                                  ("D2", "motor inertia D2 [kg m²]", "1/2"),
                                  ("K", "joint stiffness K [N m/rad]", ELASTIC_SINGLE_LINK["K"]),
                                  ("mgl", "gravity constant mgl [N m] (τg = mgl sin q, q from hanging)",
                                   ELASTIC_SINGLE_LINK["mgl"]))}



def elastic_schema_sections(gains: dict, epsilon_doc: str, variants: dict) -> dict:
    """Gain-file sections shared by the elastic proofs: model, target, constants, simulation."""
    return {
        "model": MODEL_FIELDS,
        "target": {"qd": Scalar("desired link angle qd [rad] from hanging (spec §8: pi, upright)", default="pi")},
        "gains": gains,
        "constants": {"epsilon": Scalar(epsilon_doc, sign="positive", default="1/100")},
        "variants": variants,
        "simulation": {"t_final": Scalar("horizon [s] (default: 10/|Re s_slow|, at least 40 s)", sign="positive",
                                         required=False)},
    }


def elastic_instance(gains) -> ElasticJoint:
    """The spec's single-link example with the gain file's [model] and [target]."""
    link = single_link(gains["model.D1"], gains["model.mgl"])
    return ElasticJoint(link, sympy.Matrix([[gains["model.D2"]]]), sympy.Matrix([[gains["model.K"]]]),
                        sympy.Matrix([gains["target.qd"]]))


def _q_box(ctx):
    return Box.of({ctx.q: (0, 2 * sympy.pi)})


def _at_target(ctx):
    return {ctx.q: ctx.ej.qd[0]}


def schur_condition(ctx):
    """Condition (ii) for n = 1: Kp + K − K²/(K + ∂τg/∂q)."""
    ej, Kp = ctx.ej, ctx.Kp[0, 0]
    A = ej.K[0, 0] + ej.link.gravity_jacobian[0, 0]
    return Kp + ej.K[0, 0] - ej.K[0, 0] ** 2 / A


def _schur_identity(ctx):
    """[[I, 0], [K A⁻¹, I]] H [[I, A⁻¹K], [0, I]] = diag(A, K + Kp − K A⁻¹ K): M4 ⇔ (i) ∧ (ii) pointwise."""
    ej, Kp = ctx.ej, ctx.Kp
    A = ej.K + ej.link.gravity_jacobian
    n = ej.n
    L = sympy.Matrix(sympy.BlockMatrix([[sympy.eye(n), sympy.zeros(n, n)], [ej.K * A.inv(), sympy.eye(n)]]))
    return (L * ej.hessian_in_q(Kp) * L.T).applyfunc(sympy.cancel) - sympy.diag(A, ej.K + Kp - ej.K * A.inv() * ej.K)


def potential_quadratic_part(ctx):
    ej = ctx.ej
    return sympy.Matrix(sympy.BlockMatrix([[ej.K, -ej.K], [-ej.K, ej.K + ctx.Kp]]))


def positivity_obligations() -> tuple:
    return (
    Obligation("M2-global", "Sec. 4.3 (i), reading 'global'", "K + ∂τg/∂q(q) ≻ 0 for every configuration q",
               "inf_q λmin(K + ∂τg/∂q) > 0", Kind.HYPOTHESIS, "ENCL",
               scalar_field_positive(lambda ctx: ctx.ej.K[0, 0] + ctx.ej.link.gravity_jacobian[0, 0], _q_box,
                                     lambda ctx: 0, "K + ∂τg/∂q > 0 ∀q")),
    Obligation("M2-at-target", "Sec. 4.3 (i), reading 'at-target'", "K + ∂τg/∂q(qd) ≻ 0 at the target",
               "K + ∂τg/∂q(qd) ≻ 0", Kind.HYPOTHESIS, "EXACT",
               matrix_positive_at(lambda ctx: ctx.ej.K + ctx.ej.link.gravity_jacobian, _at_target, lambda ctx: 0,
                                  "K + ∂τg/∂q(qd) ≻ 0")),
    Obligation("M3-global", "Sec. 4.3 (ii), reading 'global'", "Kp + K − K(K + ∂τg/∂q)⁻¹K ≻ 0 for every q",
               "inf_q [Kp + K − K²/(K + ∂τg/∂q)] > 0", Kind.HYPOTHESIS, "ENCL",
               scalar_field_positive(schur_condition, _q_box, lambda ctx: 0, "Kp + K − K(K + ∂τg/∂q)⁻¹K > 0 ∀q"),
               depends_on=("M2-global",)),
    Obligation("M3-at-target", "Sec. 4.3 (ii), reading 'at-target'", "Kp + K − K(K + ∂τg/∂q(qd))⁻¹K ≻ 0",
               "Kp + K − K(K + ∂τg/∂q(qd))⁻¹K ≻ 0", Kind.HYPOTHESIS, "EXACT",
               matrix_positive_at(lambda ctx: sympy.Matrix([[schur_condition(ctx)]]), _at_target, lambda ctx: 0,
                                  "condition (ii) at qd"), depends_on=("M2-at-target",)),
    Obligation("M4", "Sec. 4.3, H_SF ⪰ εI", "the potential Hessian H_SF(q) = [[K + ∂τg/∂q, −K], [−K, K + Kp]] ⪰ εI for "
               "every q; pointwise, H_SF ≻ 0 ⇔ (i) ∧ (ii) (Schur complement, exact). V_SF positive definite and "
               "proper and a unique root of (4.2) need this 'global' reading; 'at-target' gives only a local minimum",
               "∀q: H_SF(q) − εI ⪰ 0", Kind.HYPOTHESIS, "LMI (vertices) + REGION, EXACT",
               all_of(matrix_bound_at_vertices(lambda ctx: ctx.ej.hessian_in_q(ctx.Kp), lambda ctx: [ctx.q],
                                               lambda ctx: (sympy.cos(ctx.q),), _q_box,
                                               lambda ctx: ctx.gains["constants.epsilon"], "H_SF ⪰ εI"),
                      identity(_schur_identity, "block LDLᵀ: H_SF ≅ diag(K + ∂τg/∂q, Schur complement)"))),
    )


def unique_root_obligation(sigma_at_equilibrium) -> Obligation:
    """M11; ``sigma_at_equilibrium(ctx, x1, x3)`` gives the controller states at a root (x1, x3)."""

    def describe(ctx, mid):
        n = ctx.ej.n
        return ctx.ej.describe_equilibrium(mid[:n], mid[n:], lambda x1, x3: sigma_at_equilibrium(ctx, x1, x3))

    return (
    Obligation("M11", "Sec. 4.3, unique root of (4.2) ([2])", "(4.2) has the unique root (x1, x3) = (0, 0): implied by M4; "
               "checked independently by a certified Krawczyk enclosure of every root in an a-priori box",
               "∇P_SF(x1, x3) = 0 ⇒ (x1, x3) = 0", Kind.PROOF_STEP, "REGION",
               unique_critical_point(lambda ctx: ctx.ej.potential_gradient(ctx.Kp),
                                     lambda ctx: list(ctx.ej.x[0]) + list(ctx.ej.x[2]),
                                     lambda ctx: equilibrium_box_radius(ctx.ej, ctx.Kp, ctx.tolerances), "M4",
                                     describe),
               depends_on=("M4",))
    )


# ---------------------------------------------------------------- Theorem 3 (link feedback): L8, L9


def link_pm_check(ctx):
    """L8: P_m ⪰ εI (exact) and the admissible interval of λ for the gains (per-joint scalars)."""
    lf, ej = ctx.link, ctx.ej
    eps = to_fraction(ctx.gains["constants.epsilon"])
    K, Kp, D2 = (to_fraction(M[0, 0]) for M in (ej.K, ctx.Kp, ej.D2))
    lam = to_fraction(lf.lam)
    upper = min(K / (K + Kp), Fraction(1))
    margin_upper = min((K - eps) / (K + Kp), 1 - eps / D2)
    holds, cert = positive_definite_certificate(lf.P_m, eps, label="P_m − εI")
    value = {"lambda": lam, "admissible_lambda": [0, upper], "admissible_with_margin": [0, margin_upper]}
    text = f"λ = {lam} ∈ (0, {float(upper):.6g}) is required (K/(K + Kp) and 1); with margin ε: λ < {float(margin_upper):.6g}"
    if holds:
        return Result(Verdict.PROVED, "EXACT (LDLᵀ)", f"P_m ⪰ εI: {text}", margin=upper - lam, value=value,
                      certificates=[cert])
    return Result(Verdict.REFUTED, "EXACT (direction)", f"P_m is not ⪰ εI: {text}", margin=upper - lam, value=value,
                  witness={"direction": cert["x"], "value": cert["value"]}, certificates=[cert])


def _ve_negative_at_pm_direction(ctx):
    """L8's direction d with dᵀP_m d ≤ 0 gives the state x = 0, σ = −d where V^e = ½dᵀP_m d (50 digits)."""

    def point(ctx, witness):
        d = [Fraction(v) for v in witness.get("direction", [])]
        if not d:
            return None
        return [0.0] * len(ctx.ej.states) + [-float(v) for v in d]

    return negative_at_witness(lambda c: c.link.lyapunov, lambda c: c.link.closed_loop.states, point, "L8",
                               "V^e positive definite")(ctx)


def link_storage_positive(ctx):
    """L9: V^e positive definite and proper; refuted directly at L8's direction when L8 is refuted."""
    if ctx.results["L8"].verdict is Verdict.REFUTED:
        direct = _ve_negative_at_pm_direction(ctx)
        if direct is not None:
            direct.caused_by = ("L8",)
            return direct
    return storage_positive("M4", "M11", potential_quadratic_part,
                            lambda c: (c.link.lam > 0 and c.results["L8"].verdict is Verdict.PROVED,
                                       f"λ = {c.link.lam}, L8 {c.results['L8'].verdict.value}"),
                            "V^e positive definite and proper")(ctx)
