"""Paper 003 (Battilotti–Lanari–Ortega), Sec. 4.1 with Theorem 2: set-point control
of a rigid robot from joint positions only, by passivity plus output injection.

Spec: shared/spec/passivity-output-injection.md §4 and obligations R1–R14.
This module only declares: model, controller, Lyapunov function, obligations.
"""

from functools import lru_cache
from types import SimpleNamespace

import numpy as np
import sympy

from lyapcert.checks.generic import (
    all_of, eigenvalue_exceeds_constant, identity, implication, logic, matrix_bound_at_vertices,
    negative_at_witness, vertex_lambda_min, vertex_spectral_norm,
)
from lyapcert.engine.confirmation import VSlice, lasalle_equilibria, plan_simulation, setpoint_plan, simulation_claim
from lyapcert.checks.arm_certificates import certified_gravity_norm, certified_gravity_shift_bound, certified_inertia_positive
from lyapcert.checks.arm_cover import cover_matrix_bound, cover_spectral_norm
from lyapcert.core.errors import GainFileError
from lyapcert.core.gainfile import Choice, Matrix, Scalar, Schema, Vector, square_of_size, vector_of_size
from lyapcert.models.mechanics import PLANAR_TWO_LINK_PLANTS, christoffel_coriolis, generic_manipulator, planar_two_link
from lyapcert.models.robot_table import arm_from_model_table, own_arm_fields, own_arm_table
from lyapcert.core.obligation import Kind, LaSalleRegion, Obligation, Proof
from lyapcert.exact.rational import positive_definite_certificate
from lyapcert.papers.passivity.rigid import (
    configuration_box, gravity_bound_radius, potential_search_radius, setpoint_objects,
)
from lyapcert.checks.potential import potential_positive, unique_critical_point
from lyapcert.core.results import Result, Verdict
from lyapcert.papers.passivity.rigid_synthesis import RIGID_SYNTHESIS

PROOF_ID = "rigid-position-feedback"

SCHEMA = Schema(
    {
        "model": {
            "plant": Choice("parameter set of the two-link arm", ("nominal", "true"), default="nominal"),
            **{p: Scalar(f"override of {p} (exact)", sign="positive", required=False) for p in ("m1", "m2", "l1", "l2", "g")},
            **own_arm_fields("the paper's 2-link arm",
                             "a joint's domain { joint = [lo, hi] } (the theorem's claims are global: R3–R13 read "
                             "every revolute joint over the full circle)"),
        },
        "target": {"qd": Vector("desired configuration qd [rad], one entry per joint, e.g. [\"pi/2\", 0]", None)},
        "gains": {
            "Kp": Matrix("proportional gain Kp, symmetric positive definite (n x n, or n diagonal entries)", None,
                         positive_definite=True),
            "lambda": Scalar("output-injection constant λ > 0 of (3.16)", sign="positive"),
            "k": Scalar("filter gain k > 0 of σ̇ = k(y − σ)", sign="positive"),
        },
        "constants": {"epsilon": Scalar("named margin ε of R5: Kp + ∂τg/∂q ⪰ εI", sign="positive", default="1/100")},
        "simulation": {
            "q0": Vector("initial configuration q(0), at rest (default: zero)", None, required=False),
            "sigma0": Choice("σ(0): 'output' = y(0), 'zero' = 0", ("output", "zero"), default="output"),
            "t_final": Scalar("shortest horizon [s] of the runs (default none): they take 10/|Re s_slow| of the target's linearisation, at least 40 s and at most tolerances.sim_max_horizon (300 s), and never less than this",
                              sign="positive", required=False),
        },
    },
    obligation_ids=tuple(f"R{i}" for i in range(1, 15)),
)

MODEL = planar_two_link()
Q = MODEL.q
FEATURES = (sympy.sin(Q[0]), sympy.sin(Q[0] + Q[1]))  # ∂τg/∂q is affine in these
INERTIA_FEATURES = (sympy.cos(Q[1]),)  # D is affine in this


def build(gains, tolerances):
    table = own_arm_table(gains)
    if table is None:
        parameters = dict(PLANAR_TWO_LINK_PLANTS[gains["model.plant"]])
        parameters.update({p: gains[f"model.{p}"] for p in PAPER_PARAMETERS if gains[f"model.{p}"] is not None})
        q0 = vector_of_size(gains, "simulation.q0", 2, default_zero=True)
        return setpoint_objects(MODEL, parameters, vector_of_size(gains, "target.qd", 2),
                                square_of_size(gains, "gains.Kp", 2), gains["gains.lambda"],
                                gains["gains.k"]) | {"symbolic": symbolic_instance(None), "own_arm": False, "q0": q0}
    for p in PAPER_PARAMETERS:
        if gains[f"model.{p}"] is not None:
            raise GainFileError(gains.path, f"model.{p}", "no value with an arm of your own (it overrides the paper's "
                                "2-link arm)", str(gains[f"model.{p}"]))
    arm = arm_from_model_table(table, gains.path)
    prismatic = [j for j in arm.description.dof if arm.description.joint(j).kind == "prismatic"]
    if prismatic:
        raise GainFileError(gains.path, "model", "an arm of revolute joints (the theorem's potential bounds read each "
                            "joint over the full circle)", f"prismatic joint '{prismatic[0]}'")
    model, n = arm.model, arm.model.n
    return setpoint_objects(model, {}, vector_of_size(gains, "target.qd", n), square_of_size(gains, "gains.Kp", n),
                            gains["gains.lambda"], gains["gains.k"]) | {
        "symbolic": symbolic_instance(n), "own_arm": True, "arm": arm,
        "q0": vector_of_size(gains, "simulation.q0", n, default_zero=True)}


PAPER_PARAMETERS = ("m1", "m2", "l1", "l2", "g")


@lru_cache(maxsize=4)
def symbolic_instance(joints: int | None):
    """Every parameter symbolic (R1, R2, R8–R11): for the paper's arm (``joints`` None) its masses, lengths and g;
    for an arm of your own, any arm of that many joints with symmetric D and Christoffel C (no arm's D is
    expanded). And qd, diagonal Kp, λ, k."""
    model = MODEL if joints is None else generic_manipulator(joints)
    n = model.n
    qd = sympy.Matrix(sympy.symbols(f"qd1:{n + 1}", real=True))
    kp = sympy.symbols(f"kp1:{n + 1}", positive=True)
    lam, k = sympy.symbols("lambda k", positive=True)
    return SimpleNamespace(**setpoint_objects(model, {}, qd, sympy.diag(*kp), lam, k))


def _for_arm(paper_check, arm_check):
    """The check of the paper's 2-link arm, or the one for an arm of your own."""
    return lambda ctx: (arm_check if ctx.own_arm else paper_check)(ctx)


def _joint_circle(ctx):
    """Every joint over the full circle: the theorem's claims hold for every configuration."""
    return configuration_box(ctx.model.q)


def _r11_residual(inj):
    """V̇^σ + k‖y − σ‖² along the loop (3.16): zero when R11 holds."""
    return inj.closed_loop.derivative(inj.lyapunov) + inj.k * (inj.innovation.T * inj.innovation)[0, 0]


def _r11_for_arm(ctx):
    """R11 for an arm of your own: the identity for any arm with symmetric D and Christoffel C, which holds for
    yours only when R1 proves its model has that structure (expanding your arm's own V̇^σ takes minutes)."""
    generic = identity(lambda c: _r11_residual(sym(c).injection),
                       "V̇^σ = −k‖y − σ‖² for any arm with symmetric D and Christoffel C")(ctx)
    structure = ctx.result("R1").verdict
    if generic.verdict is Verdict.PROVED and structure is not Verdict.PROVED:
        return Result(Verdict.INCONCLUSIVE, generic.method, f"{generic.message}; but R1 ({structure.value}) does not "
                      "establish that your arm's model has that structure", details={"identity": generic.to_dict()})
    generic.message += "; R1 proves your arm's model has that structure"
    return generic


def _r1_parts(ctx):
    """R1 for the paper's arm (symbolic masses and lengths), or for any n-joint arm with symmetric D and Christoffel
    C together with the exact check that your arm's model has that structure."""
    m = sym(ctx).model if ctx.own_arm else MODEL
    parts = {"skew": (lambda S: S + S.T)(m.D_dot - 2 * m.C),
             "euler-lagrange": m.C * sympy.Matrix(m.qdot) - m.euler_lagrange_velocity_terms()}
    if ctx.own_arm:
        arm = ctx.model
        parts["the arm's D is symmetric"] = arm.D - arm.D.T
        parts["the arm's C is the Christoffel matrix of its D"] = (
            arm.C - christoffel_coriolis(arm.D, arm.q, arm.qdot, simplify=False))
    return parts


def _plan(ctx):
    loop, V = ctx.injection.closed_loop, ctx.injection.lyapunov
    qd = np.array([float(v) for v in ctx.setpoint.qd])
    n = len(qd)

    def start(x1):
        sigma = x1 if ctx.gains["simulation.sigma0"] == "output" else np.zeros(n)
        return np.concatenate([x1, np.zeros(n), sigma])

    q0 = np.array([float(v) for v in ctx.q0])
    return setpoint_plan(
        ctx, loop=loop, V=V, start=(f"q(0) = {q0.round(4).tolist()}", start(q0 - qd)),
        near_target=start(np.full(n, 1e-3)), lasalle="R13",
        equilibrium_label=lambda e: f"q* = {np.round(e['q'], 6).tolist()}",
        error_labels=[f"q{i + 1} − qd{i + 1}" for i in range(n)], error_of=lambda tr: tr.x[:, :n],
        title="rigid arm, position feedback (3.16)", V_label="V^σ(t)",
        assumptions={"targets/ICs": "spec §8: start at rest", "sigma0": ctx.gains["simulation.sigma0"]},
        error_unit="rad", torque=ctx.injection.control + ctx.setpoint.tau_g_target,
        torque_labels=[f"τ{i + 1}" for i in range(n)], slice=_slice(ctx))


def _slice(ctx):
    """V^σ on the plane {x2 = 0, σ = x1} (at rest, filter settled), where it is λU(x1), with R7's witness
    (V^σ < 0 there: R12's state) and R13's spurious equilibria marked."""
    inj, sp = ctx.injection, ctx.setpoint
    x1 = list(sp.x1)
    states = list(inj.closed_loop.states)
    n = len(x1)
    if n != 2:
        return None  # a contour map needs a plane
    on_plane = dict(zip(states[n:2 * n], [0] * n)) | dict(zip(states[2 * n:], x1))
    marks = [("target", (0.0, 0.0))]
    r7 = ctx.results.get("R7")
    if r7 is not None and r7.verdict is Verdict.REFUTED and "x" in (r7.witness or {}):
        marks.append(("R7 witness: V^σ < 0", tuple(float(v) for v in r7.witness["x"])))
    marks += [(f"spurious equilibrium q* = {np.round(e['q'], 3).tolist()}", tuple(float(v) for v in e["x1"]))
              for e in lasalle_equilibria(ctx, "R13")]
    return VSlice("V^σ on the plane x2 = 0, σ = x1 (white: V^σ = 0)", tuple(x1), inj.lyapunov.subs(on_plane),
                  ((-np.pi, np.pi), (-np.pi, np.pi)), marks)


#: D(q) ⪰ d·I with d > 0 for every configuration (R7, and the properness of V^σ for `roa --proof`)
_inertia_positive = _for_arm(vertex_lambda_min(lambda ctx: ctx.model.D, lambda ctx: Q, lambda ctx: INERTIA_FEATURES,
                                               "D(q) ⪰ d·I with d > 0"),
                             certified_inertia_positive(lambda ctx: ctx.arm, "D(q) ⪰ d·I with d > 0"))


def _invariance_chain(ctx):
    """On an invariant subset of {V̇^σ = 0} = {σ = x1}: σ̇ = 0, so σ and x1 are constant and x2 = ẋ1 − σ̇ = 0;
    then ẋ2 = 0 and D ẋ2 = −∇U(x1): the loop is at (x1*, 0, x1*) with ∇U(x1*) = 0, a root of R13's map."""
    inj, sp = ctx.injection, ctx.setpoint
    n = len(sp.x1)
    force, sigma = inj.closed_loop.force, list(inj.sigma)
    on_set = dict(zip(sigma, sp.x1))
    at_rest = on_set | {v: 0 for v in sp.x2}
    return {"σ̇ = 0 on σ = x1": force[2 * n:, :].subs(on_set),
            "ẋ1 − σ̇ = x2 on σ = x1": (force[:n, :] - force[2 * n:, :]).subs(on_set) - sp.x2,
            "D ẋ2 = −∇U(x1) at x2 = 0, σ = x1": force[n:2 * n, :].subs(at_rest) + sp.potential_gradient}


def _proper(ctx):
    """V^σ = λ(½x2ᵀDx2 + U(x1)) + ½‖x1 − σ‖² is proper when λ > 0, D ⪰ dI (d > 0), Kp ≻ 0 and G is bounded (every
    joint revolute: G is a trigonometric polynomial)."""
    inertia = _inertia_positive(ctx)
    kp_ok, _ = positive_definite_certificate(ctx.setpoint.Kp, 0, label="Kp")
    lam_ok, k_ok = ctx.injection.lam > 0, ctx.injection.k > 0
    text = (f"λ = {ctx.injection.lam} > 0: {lam_ok}; Kp ≻ 0 (exact LDLᵀ): {kp_ok}; {inertia.message} "
            f"({inertia.verdict.value}); G bounded (revolute joints); k = {ctx.injection.k} > 0, so R11's "
            f"V̇^σ = −k‖x1 − σ‖² ≤ 0: {k_ok}")
    return lam_ok and k_ok and kp_ok and inertia.verdict is Verdict.PROVED, text


def _root_state(ctx, lower, upper):
    """R13's root x1* is the closed-loop equilibrium (x1*, 0, x1*)."""
    n = len(lower)
    return list(lower) + [0.0] * n + list(lower), list(upper) + [0.0] * n + list(upper)


REGION = LaSalleRegion(
    rate="R11", equilibria="R13", lyapunov=lambda ctx: ctx.injection.lyapunov,
    loop=lambda ctx: ctx.injection.closed_loop, states=lambda ctx: ctx.injection.closed_loop.states,
    chain=_invariance_chain, proper=_proper, state_of_root=_root_state,
    sample_scale=lambda ctx: [np.pi] * len(ctx.setpoint.x1) + [1.0] * len(ctx.setpoint.x1) + [np.pi] * len(ctx.setpoint.x1))


sym = lambda ctx: ctx.symbolic  # noqa: E731 - getters keep the declarations below on one line each


def _x2_row(s):
    return s.setpoint.x2.T


OBLIGATIONS = (
    Obligation("R1", "Sec. 4.1, skew-symmetry of Ḋ − 2C",
               "Ḋ − 2C is skew-symmetric and C(q, q̇)q̇ is the Euler–Lagrange Coriolis vector (symbolic masses, lengths)",
               "(Ḋ − 2C) + (Ḋ − 2C)ᵀ ≡ 0;  C q̇ ≡ d/dt ∂T/∂q̇ − ∂T/∂q − D q̈", Kind.HYPOTHESIS, "EXACT",
               identity(_r1_parts, "Ḋ − 2C skew and Cq̇ Euler–Lagrange")),
    Obligation("R2", "(4.1)", "the error model (4.1) with u = τ − τg(qd), derived from the physical model, equals f + g u "
               "(both in mass-matrix form: multiplied by diag(I, D), so D is never inverted)",
               "ẋ = f(x) + g(x)u with f = (x2, −D⁻¹[Cx2 + τg(x1+qd) − τg(qd)]), g = (0, D⁻¹): "
               "diag(I, D)(f + g u) = (x2, −[Cx2 + τg(x1+qd) − τg(qd)] + u)", Kind.PROOF_STEP, "EXACT",
               identity(lambda ctx: sym(ctx).setpoint.mass_form_plant.force(sym(ctx).setpoint.u)
                        - sym(ctx).setpoint.printed_plant_premultiplied(), "derived error model = printed (4.1)")),
    Obligation("R3", "Sec. 4.1, γ of ‖τg(q1) − τg(q2)‖ ≤ γ‖q1 − q2‖", "the model constant γ = sup_q ‖∂τg/∂q(q)‖₂",
               "γ = sup_q ‖∂τg/∂q‖₂", Kind.MODEL_CONSTANT, "ENCL",
               _for_arm(vertex_spectral_norm(lambda ctx: ctx.model.gravity_jacobian, lambda ctx: Q, lambda ctx: FEATURES,
                                             lambda ctx: configuration_box(Q)),
                        certified_gravity_norm(lambda ctx: ctx.arm,
                                               cover_spectral_norm(lambda ctx: ctx.model.gravity_jacobian,
                                                                   _joint_circle)))),
    Obligation("R4", "Sec. 4.1, λmin(Kp) > γ", "the paper's sufficient condition λmin(Kp) > γ", "λmin(Kp) − γ > 0",
               Kind.HYPOTHESIS, "EXACT", eigenvalue_exceeds_constant(lambda ctx: ctx.setpoint.Kp, "R3", "λmin(Kp) > γ"),
               depends_on=("R3",)),
    Obligation("R5", "Sec. 4.1, ∇²U ≻ 0 (the property λmin(Kp) > γ is meant to ensure)",
               "Kp + ∂τg/∂q(q) ⪰ εI for every configuration q", "∀q: Kp + ∂τg/∂q(q) − εI ⪰ 0", Kind.HYPOTHESIS,
               "LMI (vertices) + REGION",
               _for_arm(matrix_bound_at_vertices(lambda ctx: ctx.setpoint.Kp + ctx.model.gravity_jacobian, lambda ctx: Q,
                                                 lambda ctx: FEATURES, lambda ctx: configuration_box(Q),
                                                 lambda ctx: ctx.gains["constants.epsilon"], "Kp + ∂τg/∂q ⪰ εI"),
                        certified_gravity_shift_bound(
                            lambda ctx: ctx.arm, lambda ctx: ctx.setpoint.Kp, lambda ctx: ctx.gains["constants.epsilon"],
                            "Kp + ∂τg/∂q ⪰ εI",
                            cover_matrix_bound(lambda ctx: ctx.setpoint.Kp + ctx.model.gravity_jacobian, _joint_circle,
                                               lambda ctx: ctx.gains["constants.epsilon"], "Kp + ∂τg/∂q ⪰ εI")))),
    Obligation("R6", "Sec. 4.1, λmin(Kp) > γ ⇒ ∇²U ≻ 0", "R4 implies R5 (Weyl; ∂τg/∂q symmetric)",
               "λmin(Kp + A) ≥ λmin(Kp) − ‖A‖₂ ≥ λmin(Kp) − γ", Kind.PROOF_STEP, "LOGIC",
               implication(("R4",), "R5", "Weyl's inequality for symmetric Kp and ∂τg/∂q",
                           identity(lambda ctx: ctx.model.gravity_jacobian - ctx.model.gravity_jacobian.T,
                                    "∂τg/∂q symmetric"),
                           conclusion_margin=lambda ctx: ctx.gains["constants.epsilon"]),
               depends_on=("R4", "R5")),
    Obligation("R7", "Thm 2 (H1), V_SF positive definite and proper",
               "V_SF is positive definite with its unique global minimum at 0 and proper (from R5 and D ⪰ d·I, d > 0)",
               "V_SF ≥ ½ d‖x2‖² + (ε/2)‖x1‖²", Kind.HYPOTHESIS, "LOGIC, REGION",
               all_of(_inertia_positive,
                      potential_positive(lambda ctx: ctx.setpoint.potential, lambda ctx: ctx.setpoint.x1,
                                         potential_search_radius, "R5")),
               depends_on=("R5",)),
    Obligation("R8", "Sec. 4.1, V̇_SF = x2ᵀ(Kp x1 + u)", "passivity identity along (4.1), symbolic parameters, diagonal Kp",
               "V̇_SF − x2ᵀ(Kp x1 + u) ≡ 0", Kind.PROOF_STEP, "EXACT",
               identity(lambda ctx: sym(ctx).injection.storage_rate(sym(ctx).setpoint.u)
                        - (_x2_row(sym(ctx)) * (sym(ctx).setpoint.Kp * sym(ctx).setpoint.x1 + sym(ctx).setpoint.u))[0, 0],
                        "V̇_SF = x2ᵀ(Kp x1 + u)")),
    Obligation("R9", "Sec. 4.1 / Thm 2 (H1), L_gV_SF = ẏᵀ", "L_gV_SF = x2ᵀ = ẏᵀ, and ẏ does not depend on u",
               "L_gV_SF − x2ᵀ ≡ 0; ∂ẏ/∂u ≡ 0", Kind.HYPOTHESIS, "EXACT",
               identity(lambda ctx: {
                   "L_gV_SF = x2ᵀ": sym(ctx).injection.lgv() - _x2_row(sym(ctx)),
                   "∂ẏ/∂u = 0": sym(ctx).injection.output_rate(sym(ctx).setpoint.u).jacobian(list(sym(ctx).setpoint.u)),
               }, "L_gV_SF = ẏᵀ")),
    Obligation("R10", "Sec. 4.1, u_SF = −Kp x1 gives α_SF = 0", "along u = u_SF(y) = −Kp x1, V̇_SF ≡ 0",
               "V̇_SF|_{u = −Kp x1} ≡ 0", Kind.HYPOTHESIS, "EXACT",
               identity(lambda ctx: sym(ctx).injection.storage_rate(sym(ctx).setpoint.u_sf), "α_SF = 0")),
    Obligation("R11", "Thm 2 proof (T2.2), V̇^σ = −k‖y − σ‖²",
               "along the closed loop (3.16), V̇^σ = −k‖x1 − σ‖² (symbolic parameters, and the gain-set instance; for "
               "an arm of your own, any arm with symmetric D and Christoffel C, which R1 checks your arm's model has)",
               "V̇^σ + k‖x1 − σ‖² ≡ 0", Kind.PROOF_STEP, "EXACT",
               _for_arm(identity(lambda ctx: {"symbolic": _r11_residual(sym(ctx).injection),
                                              "instance": _r11_residual(ctx.injection)}, "V̇^σ = −k‖y − σ‖²"),
                        _r11_for_arm), depends_on=("R1",)),
    Obligation("R12", "Thm 2 proof (T2.1)", "λ > 0, k > 0 and V^σ = λV_SF + ½‖y − σ‖² positive definite and proper in (x, σ)",
               "V^σ ≻ 0, V^σ → ∞", Kind.PROOF_STEP, "LOGIC",
               logic(("R7",), "V^σ = λV_SF + ½‖y − σ‖² with λ > 0 is positive definite and proper when V_SF is",
                     lambda ctx: (Verdict.PROVED if ctx.injection.lam > 0 and ctx.injection.k > 0 else Verdict.REFUTED,
                                  {"lambda": ctx.injection.lam, "k": ctx.injection.k}),
                     refute_with=negative_at_witness(
                         lambda ctx: ctx.injection.lyapunov, lambda ctx: ctx.injection.closed_loop.states,
                         lambda ctx, w: (w["x"] + [0.0] * len(w["x"]) + w["x"]) if "x" in w else None,
                         "R7", "V^σ positive definite")),
               depends_on=("R7",)),
    Obligation("R13", "Thm 2 proof (T2.3) and (H2), LaSalle",
               "the largest invariant set in {V̇^σ = 0} is the origin: ∇U(x1) = 0 only at x1 = 0",
               "Kp x1 + τg(x1 + qd) − τg(qd) = 0 ⇒ x1 = 0", Kind.PROOF_STEP, "REGION",
               unique_critical_point(lambda ctx: ctx.setpoint.potential_gradient, lambda ctx: ctx.setpoint.x1,
                                     gravity_bound_radius, "R5",
                                     lambda ctx, x1: ctx.describe_equilibrium(x1)),
               depends_on=("R5",)),
    Obligation("R14", "Thm 2 conclusion: (x, σ) = 0 GAS", "in simulation from the spec's initial conditions the loop "
               "converges with V^σ non-increasing; every R13 equilibrium is confirmed", "x(t), σ(t) → 0; V̇^σ ≤ 0",
               Kind.SIMULATION_CLAIM, "SIM", simulation_claim(_plan, "GAS of (3.16)"), depends_on=("R13",),
               required=Verdict.HOLDS_NUMERICALLY),
)

PROOF = Proof(
    id=PROOF_ID,
    title="Rigid robot, joint-position feedback: passivity + output injection (Theorem 2)",
    paper="Battilotti, Lanari, Ortega, On the role of passivity and output injection in the output feedback "
          "stabilisation problem: application to robot control, Sec. 4.1 and Theorem 2",
    spec="shared/spec/passivity-output-injection.md §4, §7 (R1–R14)",
    schema=SCHEMA,
    build=build,
    obligations=OBLIGATIONS,
    synthesis=RIGID_SYNTHESIS,
    simulation=plan_simulation(_plan, needs=("R7", "R13")),
    conclusion="for every λ > 0 and k > 0 the point (x, σ) = 0 is globally asymptotically stable",
    region=REGION,
)
