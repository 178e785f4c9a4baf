"""Obligations shared by the elastic-joint proofs (paper 003, Secs. 4.3 and 4.4): the
positivity conditions (i), (ii) under both readings, H_SF ⪰ εI (M2–M4) and the
unique root of (4.2) (M11), declared once and used by both proof modules.

A proof using them provides, in its context: ``ej`` (ElasticJoint), ``Kp``
(matrix), ``q`` (the single link's configuration symbol) and ``own_arm`` (an arm
of your own, whose checks are covers over every joint's circle).
"""

from __future__ import annotations

from fractions import Fraction

import sympy

import numpy as np

from lyapcert.certify.interval import Interval, compile_interval
from lyapcert.checks.arm_certificates import (certified_gravity_shift_bound, certified_inertia_positive,
                                              certified_potential_hessian)
from lyapcert.checks.arm_cover import cover_lambda_min_positive, cover_matrix_bound
from lyapcert.checks.generic import all_of, identity, matrix_bound_at_vertices, negative_at_witness
from lyapcert.papers.passivity.elastic_checks import (
    equilibrium_box_radius, matrix_positive_at, scalar_field_positive, storage_positive,
)
from lyapcert.papers.passivity.elastic_joint import ELASTIC_SINGLE_LINK, ElasticJoint, single_link
from lyapcert.core.errors import GainFileError, InputError
from lyapcert.core.gainfile import Scalar, Vector, vector_of_size
from lyapcert.exact.eigen import lambda_min_bracket
from lyapcert.models.mechanics import christoffel_coriolis
from lyapcert.models.robot_table import arm_from_model_table, own_arm_fields, own_arm_table
from lyapcert.papers.passivity.rigid import configuration_box, configuration_sup_norm
from lyapcert.core.obligation import Kind, Obligation
from lyapcert.core.results import Result, Verdict
from lyapcert.exact.rational import positive_definite_certificate, to_fraction
from lyapcert.checks.potential import unique_critical_point
from lyapcert.certify.region import Box

__all__ = ["MODEL_FIELDS", "ARM_ELASTIC_FIELDS", "arm_structure_claims", "for_arm", "resting_on_structure", "elastic_storage_proper", "root_equilibrium_box", "elastic_schema_sections", "series_stiffness", "elastic_instance", "positivity_obligations", "unique_root_obligation",
           "potential_quadratic_part", "schur_condition", "link_pm_check", "link_storage_positive"]

MODEL_FIELDS = {p: Scalar(f"{doc} (single-link example of the spec, an assumption)", sign="positive", default=v)
                for p, doc, v in (("D1", "link inertia D1 [kg m²]", ELASTIC_SINGLE_LINK["D1"]),
                                  ("D2", "motor inertia D2 [kg m²]", "1/2"),
                                  ("K", "joint stiffness K [N m/rad]", ELASTIC_SINGLE_LINK["K"]),
                                  ("mgl", "gravity constant mgl [N m] (τg = mgl sin q, q from hanging)",
                                   ELASTIC_SINGLE_LINK["mgl"]))}



#: the fields that give an arm of your own its joints' elastic side (with ``[model] urdf`` or ``dh``)
ARM_ELASTIC_FIELDS = {
    "stiffness": Vector("with your own arm: joint stiffness K [N m/rad], one entry per joint", None, required=False,
                        sign="positive"),
    "motor_inertia": Vector("with your own arm: motor inertia D2 [kg m²], one entry per joint", None, required=False,
                            sign="positive"),
}


def elastic_schema_sections(gains: dict, epsilon_doc: str, variants: dict, own_arm: bool = False) -> dict:
    """Gain-file sections shared by the elastic proofs: model, target, constants, simulation; ``own_arm``: the
    [model] table may name an arm of your own (URDF or DH) with its joints' stiffness and motor inertias."""
    model = dict(MODEL_FIELDS)
    simulation = {"t_final": Scalar("shortest horizon [s] of the runs (default none): they take 10/|Re s_slow| of the target's linearisation, at least 40 s and at most tolerances.sim_max_horizon (300 s), and never less than this",
                                    sign="positive", required=False)}
    if own_arm:
        model.update(own_arm_fields("the spec's single link",
                                    "a joint's domain { joint = [lo, hi] } (the theorem's claims are global: M2-global, "
                                    "M3-global, M4 and M11 read every revolute joint over the full circle)"))
        model.update(ARM_ELASTIC_FIELDS)
        simulation["q0"] = Vector("with your own arm: the configuration of links and motors at rest at t = 0 "
                                  "(default: zero)", None, required=False)
    return {
        "model": model,
        "target": {"qd": Vector("desired link configuration qd [rad], one entry per joint (the single link: from "
                                "hanging, spec §8: pi, upright)", None, default="pi", scalar_ok=True)},
        "gains": gains,
        "constants": {"epsilon": Scalar(epsilon_doc, sign="positive", default="1/100")},
        "variants": variants,
        "simulation": simulation,
    }


def elastic_instance(gains) -> tuple[ElasticJoint, bool]:
    """The elastic-joint arm of a gain set, and whether it is an arm of your own: the spec's single-link example
    with the gain file's [model] and [target], or the URDF/DH arm its [model] names with per-joint stiffness and
    motor inertias."""
    table = own_arm_table(gains) if "urdf" in gains.values["model"] else None
    if table is None:
        link = single_link(gains["model.D1"], gains["model.mgl"])
        return ElasticJoint(link, sympy.Matrix([[gains["model.D2"]]]), sympy.Matrix([[gains["model.K"]]]),
                            vector_of_size(gains, "target.qd", 1)), False
    given = gains.raw.get("model", {})
    for p in MODEL_FIELDS:
        if p in given:
            raise GainFileError(gains.path, f"model.{p}", "no value with an arm of your own (it sets the spec's single "
                                "link; give stiffness and motor_inertia per joint)", str(given[p]))
    arm = arm_from_model_table(table, gains.path)
    prismatic = [j for j in arm.description.dof if arm.description.joint(j).kind == "prismatic"]
    if prismatic:
        raise GainFileError(gains.path, "model", "an arm of revolute joints (the theorem's potential bounds read each "
                            "joint over the full circle)", f"prismatic joint '{prismatic[0]}'")
    n = arm.model.n
    K = sympy.diag(*vector_of_size(gains, "model.stiffness", n))
    D2 = sympy.diag(*vector_of_size(gains, "model.motor_inertia", n))
    return ElasticJoint(arm.model, D2, K, vector_of_size(gains, "target.qd", n), arm), True


def arm_structure_claims(ej) -> dict:
    """For your arm: the exact check that its model has the structure the generic identities assume."""
    arm = ej.link
    return {"the arm's D is symmetric": arm.D - arm.D.T,
            "the arm's C is the Christoffel matrix of its D": arm.C - christoffel_coriolis(arm.D, arm.q, arm.qdot,
                                                                                          simplify=False)}


def resting_on_structure(premise: str, check):
    """An identity of the generic arm, for your arm: it holds for yours only when ``premise`` proves your arm's
    model has that structure (expanding your arm's own storage rates takes minutes). The spec's example is
    checked as is."""

    def run(ctx):
        result = check(ctx)
        if not ctx.own_arm:
            return result
        structure = ctx.result(premise).verdict
        if result.verdict is Verdict.PROVED and structure is not Verdict.PROVED:
            return Result(Verdict.INCONCLUSIVE, result.method, f"{result.message}; but {premise} "
                          f"({structure.value}) does not establish that your arm's model has that structure",
                          details={"identity": result.to_dict()})
        if result.verdict is Verdict.PROVED:
            result.message += f"; {premise} proves your arm's model has that structure"
        return result

    return run


def _q_box(ctx):
    return Box.of({ctx.q: (0, 2 * sympy.pi)})


def _at_target(ctx):
    return dict(zip(ctx.ej.link.q, ctx.ej.qd))


def _joint_circle(ctx):
    """Every joint over the full circle: the theorem's global claims hold for every configuration."""
    return configuration_box(ctx.ej.link.q)


def for_arm(paper_check, arm_check):
    """The check of the spec's single link, or the one for an arm of your own."""
    return lambda ctx: (arm_check if ctx.own_arm else paper_check)(ctx)


def _link_stiffness(ctx):
    """A(q) = K + ∂τg/∂q, condition (i)'s matrix."""
    return ctx.ej.K + ctx.ej.link.gravity_jacobian


def _at_target_box(ctx):
    """The configuration qd as a box of zero width (its trigonometric values enclosed, not rounded)."""
    return Box.of({q: (v, v) for q, v in zip(ctx.ej.link.q, ctx.ej.qd)})


def _schur_from_cover(premise: str, get_box, claim: str):
    """Condition (ii) for your arm, Kp + K − K A(q)⁻¹K ≻ 0 with A = K + ∂τg/∂q: where A ≻ 0 (``premise``), it
    holds at q exactly when H_SF(q) ≻ 0 (the Schur complement lemma), and H_SF has no inverse in it. So a cover
    of λmin(H_SF) decides it, and a configuration where H_SF is not positive definite refutes it."""
    hessian = cover_lambda_min_positive(lambda ctx: ctx.ej.hessian_in_q(ctx.Kp), get_box, "H_SF ≻ 0")
    if get_box is _joint_circle:  # every configuration: the gravity certificate of the Schur-reduced form
        hessian = certified_potential_hessian(lambda ctx: ctx.ej.arm, lambda ctx: ctx.ej.K, lambda ctx: ctx.Kp,
                                              lambda ctx: 0, "H_SF ≻ 0", hessian, strict=True)

    def check(ctx) -> Result:
        first = ctx.result(premise)
        if first.verdict is not Verdict.PROVED:
            return Result(Verdict.INCONCLUSIVE, "LOGIC", f"{claim}: needs A = K + ∂τg/∂q ≻ 0 ({premise} is "
                          f"{first.verdict.value}), so that A⁻¹ exists and the Schur complement lemma applies",
                          details={"premise": {premise: first.verdict.value}})
        cover = hessian(ctx)
        text = (f"{claim}: {premise} gives A ≻ 0, so (ii) ⇔ H_SF ≻ 0 (Schur complement lemma); {cover.message}")
        return Result(cover.verdict, f"LOGIC + {cover.method}", text, margin=cover.margin, value=cover.value,
                      witness=cover.witness, details={"premise": {premise: first.verdict.value},
                                                      "H_SF cover": cover.to_dict()})

    return check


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
               "inf_q λmin(K + ∂τg/∂q) > 0", Kind.HYPOTHESIS, "ENCL (interval; your arm: eigenvalue cover)",
               for_arm(scalar_field_positive(lambda ctx: ctx.ej.K[0, 0] + ctx.ej.link.gravity_jacobian[0, 0], _q_box,
                                              lambda ctx: 0, "K + ∂τg/∂q > 0 ∀q"),
                        certified_gravity_shift_bound(
                            lambda ctx: ctx.ej.arm, lambda ctx: ctx.ej.K, lambda ctx: 0, "K + ∂τg/∂q ≻ 0 ∀q",
                            cover_lambda_min_positive(_link_stiffness, _joint_circle, "K + ∂τg/∂q ≻ 0 ∀q"),
                            strict=True))),
    Obligation("M2-at-target", "Sec. 4.3 (i), reading 'at-target'", "K + ∂τg/∂q(qd) ≻ 0 at the target",
               "K + ∂τg/∂q(qd) ≻ 0", Kind.HYPOTHESIS, "EXACT (your arm: ENCL at qd)",
               for_arm(matrix_positive_at(_link_stiffness, _at_target, lambda ctx: 0, "K + ∂τg/∂q(qd) ≻ 0"),
                        cover_lambda_min_positive(_link_stiffness, _at_target_box, "K + ∂τg/∂q(qd) ≻ 0"))),
    Obligation("M3-global", "Sec. 4.3 (ii), reading 'global'", "Kp + K − K(K + ∂τg/∂q)⁻¹K ≻ 0 for every q",
               "inf_q [Kp + K − K²/(K + ∂τg/∂q)] > 0", Kind.HYPOTHESIS, "ENCL (your arm: LOGIC + ENCL)",
               for_arm(scalar_field_positive(schur_condition, _q_box, lambda ctx: 0, "Kp + K − K(K + ∂τg/∂q)⁻¹K > 0 ∀q"),
                        _schur_from_cover("M2-global", _joint_circle, "Kp + K − K(K + ∂τg/∂q)⁻¹K ≻ 0 ∀q")),
               depends_on=("M2-global",)),
    Obligation("M3-at-target", "Sec. 4.3 (ii), reading 'at-target'", "Kp + K − K(K + ∂τg/∂q(qd))⁻¹K ≻ 0",
               "Kp + K − K(K + ∂τg/∂q(qd))⁻¹K ≻ 0", Kind.HYPOTHESIS, "EXACT (your arm: LOGIC + ENCL at qd)",
               for_arm(matrix_positive_at(lambda ctx: sympy.Matrix([[schur_condition(ctx)]]), _at_target,
                                           lambda ctx: 0, "condition (ii) at qd"),
                        _schur_from_cover("M2-at-target", _at_target_box, "condition (ii) at qd")),
               depends_on=("M2-at-target",)),
    Obligation("M4", "Sec. 4.3, H_SF ⪰ εI", "the potential Hessian H_SF(q) = [[K + ∂τg/∂q, −K], [−K, K + Kp]] ⪰ εI for "
               "every q; pointwise, H_SF ≻ 0 ⇔ (i) ∧ (ii) (Schur complement, exact for the single link; the lemma for "
               "your arm). V_SF positive definite and proper and a unique root of (4.2) need this 'global' reading; "
               "'at-target' gives only a local minimum",
               "∀q: H_SF(q) − εI ⪰ 0", Kind.HYPOTHESIS, "LMI (vertices) + REGION, EXACT (your arm: REGION)",
               for_arm(all_of(matrix_bound_at_vertices(lambda ctx: ctx.ej.hessian_in_q(ctx.Kp), lambda ctx: [ctx.q],
                                                        lambda ctx: (sympy.cos(ctx.q),), _q_box,
                                                        lambda ctx: ctx.gains["constants.epsilon"], "H_SF ⪰ εI"),
                               identity(_schur_identity, "block LDLᵀ: H_SF ≅ diag(K + ∂τg/∂q, Schur complement)")),
                        certified_potential_hessian(
                            lambda ctx: ctx.ej.arm, lambda ctx: ctx.ej.K, lambda ctx: ctx.Kp,
                            lambda ctx: ctx.gains["constants.epsilon"], "H_SF ⪰ εI",
                            cover_matrix_bound(lambda ctx: ctx.ej.hessian_in_q(ctx.Kp), _joint_circle,
                                               lambda ctx: ctx.gains["constants.epsilon"], "H_SF ⪰ εI")))),
    )


def series_stiffness(ej, Kp) -> sympy.Matrix:
    """K(K + Kp)⁻¹Kp = (K⁻¹ + Kp⁻¹)⁻¹: the link's stiffness at rest, the spring K in series with the gain Kp."""
    return (ej.K * (ej.K + Kp).inv() * Kp).applyfunc(sympy.nsimplify)


def _reduced_root_problem(ctx):
    """(4.2b) gives x3 = (K + Kp)⁻¹K x1 (constant matrices), and with it (4.2a) reads
    K(K + Kp)⁻¹Kp x1 + τg(x1 + qd) − τg(qd) = 0: the roots of (4.2) are those of this n-dimensional map."""
    ej, Kp = ctx.ej, ctx.Kp
    x1, _, x3, _ = ej.x
    motor = (ej.K + Kp).inv() * ej.K * x1
    return motor, series_stiffness(ej, Kp) * x1 + ej.tau_g - ej.tau_g_target


def _reduction_identities(ctx):
    motor, reduced = _reduced_root_problem(ctx)
    ej = ctx.ej
    eq = ej.equilibrium_equations(ctx.Kp).subs(dict(zip(ej.x[2], motor)))
    return {"(4.2b) at x3 = (K + Kp)⁻¹K x1": eq[ej.n:, :], "(4.2a) at x3 = (K + Kp)⁻¹K x1 − reduced map": eq[:ej.n, :] - reduced}


def _reduced_radius(ctx) -> float:
    """Every root of the reduced map has ‖x1‖ ≤ 2 sup‖τg‖ / λmin(K(K + Kp)⁻¹Kp)."""
    lam = float(lambda_min_bracket(series_stiffness(ctx.ej, ctx.Kp)).lower)
    if lam <= 0:
        raise InputError("K(K + Kp)⁻¹Kp must be positive definite for the a-priori root box")
    return 2 * configuration_sup_norm(ctx.ej.link.tau_g, ctx.ej.link.q, ctx.tolerances) / lam * (1 + 1e-9) + 1e-9


def unique_root_obligation(sigma_at_equilibrium) -> Obligation:
    """M11; ``sigma_at_equilibrium(ctx, x1, x3)`` gives the controller states at a root (x1, x3)."""

    def describe(ctx, mid):
        n = ctx.ej.n
        return ctx.ej.describe_equilibrium(mid[:n], mid[n:], lambda x1, x3: sigma_at_equilibrium(ctx, x1, x3))

    def describe_reduced(ctx, x1):
        motor = (ctx.ej.K + ctx.Kp).inv() * ctx.ej.K
        x3 = [float(v) for v in motor * sympy.Matrix([sympy.Float(v, 30) for v in x1])]
        return ctx.ej.describe_equilibrium(x1, x3, lambda a, b: sigma_at_equilibrium(ctx, a, b))

    paper = unique_critical_point(lambda ctx: ctx.ej.potential_gradient(ctx.Kp),
                                  lambda ctx: list(ctx.ej.x[0]) + list(ctx.ej.x[2]),
                                  lambda ctx: equilibrium_box_radius(ctx.ej, ctx.Kp, ctx.tolerances), "M4", describe)
    arm = all_of(identity(_reduction_identities, "(4.2) reduced to n equations in x1"),
                 unique_critical_point(lambda ctx: _reduced_root_problem(ctx)[1], lambda ctx: list(ctx.ej.x[0]),
                                       _reduced_radius, "M4", describe_reduced))
    return (
    Obligation("M11", "Sec. 4.3, unique root of (4.2) ([2])", "(4.2) has the unique root (x1, x3) = (0, 0): implied by M4; "
               "checked independently by a certified Krawczyk enclosure of every root in an a-priori box (for your "
               "arm, of the n equations in x1 that (4.2) reduces to exactly, x3 = (K + Kp)⁻¹K x1)",
               "∇P_SF(x1, x3) = 0 ⇒ (x1, x3) = 0", Kind.PROOF_STEP, "REGION",
               for_arm(paper, arm), depends_on=("M4",))
    )


# ---------------------------------------------------------------- Theorem 3 (link feedback): L8, L9


def link_pm_check(ctx):
    """L8: P_m ⪰ εI (exact) and the admissible interval of λ for the gains: K, Kp and D2 diagonal, so
    P_m = blockdiag(K − λ(K + Kp), (1 − λ)D2) ≻ 0 joint by joint."""
    lf, ej = ctx.link, ctx.ej
    eps = to_fraction(ctx.gains["constants.epsilon"])
    joints = [tuple(to_fraction(M[i, i]) for M in (ej.K, ctx.Kp, ej.D2)) for i in range(ej.n)]
    lam = to_fraction(lf.lam)
    upper = min([K / (K + Kp) for K, Kp, _ in joints] + [Fraction(1)])
    margin_upper = min([(K - eps) / (K + Kp) for K, Kp, _ in joints] + [1 - eps / D2 for _, _, D2 in joints])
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


# ---------------------------------------------------------------- the region of attraction (`roa --proof`)


def _link_inertia_positive(ctx):
    """D1(q) ⪰ dI with d > 0: exact for a constant D1 (the spec's link), a cover over the circles for your arm."""
    D1 = ctx.ej.link.D
    if not D1.free_symbols & set(ctx.ej.link.q):
        holds, _ = positive_definite_certificate(D1, 0, label="D1")
        return holds, f"D1 = {D1.tolist()} ≻ 0 (exact LDLᵀ): {holds}"
    result = certified_inertia_positive(lambda c: c.ej.arm, "D1(q) ⪰ d·I with d > 0")(ctx)
    return result.verdict is Verdict.PROVED, f"{result.message} ({result.verdict.value})"


def elastic_storage_proper(ctx, lam, extra=None):
    """V = λV_SF + (a positive semidefinite quadratic in the controller's error) is proper when λ > 0, the
    quadratic part of P_SF is positive definite, D1 ⪰ dI and D2 ≻ 0 (exact), and G is bounded (revolute joints):
    ``extra`` (ctx -> (bool, text)) adds a proof's own premise (P_m ≻ 0, say)."""
    quadratic, _ = positive_definite_certificate(potential_quadratic_part(ctx), 0, label="quadratic part of P_SF")
    motors, _ = positive_definite_certificate(ctx.ej.D2, 0, label="D2")
    links, link_text = _link_inertia_positive(ctx)
    ok = lam > 0 and quadratic and motors and links
    text = (f"λ = {lam} > 0: {lam > 0}; [[K, −K], [−K, K + Kp]] ≻ 0 (exact): {quadratic}; D2 ≻ 0 (exact): {motors}; "
            f"{link_text}; G bounded (revolute joints)")
    if extra is not None:
        more, more_text = extra(ctx)
        ok, text = ok and more, f"{text}; {more_text}"
    return ok, text


def root_equilibrium_box(ctx, lower, upper):
    """M11's root box as a box of (x1, x3): for the spec's link the root is (x1, x3) itself; for your arm it is
    x1 of the reduced map, and x3 = (K + Kp)⁻¹K x1 is enclosed in interval arithmetic."""
    n = ctx.ej.n
    if len(lower) == 2 * n:
        return list(lower[:n]), list(upper[:n]), list(lower[n:]), list(upper[n:])
    x1 = list(ctx.ej.x[0])
    motor = compile_interval(list((ctx.ej.K + ctx.Kp).inv() * ctx.ej.K * sympy.Matrix(x1)), x1)
    values = motor(*[Interval(np.array([a]), np.array([b])) for a, b in zip(lower, upper)])
    return list(lower), list(upper), [float(v.lo[0]) for v in values], [float(v.hi[0]) for v in values]
