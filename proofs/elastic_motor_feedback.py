"""Paper 003 (Battilotti–Lanari–Ortega), Secs. 4.2–4.3 with Theorem 2: set-point
control of an elastic-joint robot from motor positions only.

Spec: shared/spec/passivity-output-injection.md §5–§6 and obligations M1–M12.
The shipped gain sets use the spec's single-link example; the structural identities
are also checked for a generic link (undefined G) and for the two-link arm. A gain
file's [model] may instead name an arm of your own (URDF or DH) with its joints'
stiffness and motor inertias: the identities then hold for any n-joint arm with
symmetric D and Christoffel C, and the bounds are covers over every joint's circle.
This module only declares.
"""

from functools import lru_cache

import numpy as np
import sympy

from lyapcert.checks.generic import identity
from lyapcert.engine.confirmation import plan_simulation, setpoint_plan, simulation_claim
from lyapcert.papers.passivity.elastic_checks import storage_positive
from lyapcert.papers.passivity.elastic_obligations import (
    arm_structure_claims, elastic_instance, elastic_schema_sections, elastic_storage_proper, positivity_obligations,
    potential_quadratic_part, resting_on_structure, root_equilibrium_box, unique_root_obligation,
)
from lyapcert.papers.passivity.elastic_feedback import (
    generic_elastic_arm, generic_single_link, motor_feedback, two_link_elastic,
)
from lyapcert.papers.passivity.elastic_synthesis import MOTOR_SYNTHESIS
from lyapcert.core.gainfile import Choice, Matrix, Scalar, Schema, square_of_size, vector_of_size
from lyapcert.core.obligation import Kind, LaSalleRegion, Obligation, Proof
from lyapcert.core.results import Verdict

PROOF_ID = "elastic-motor-feedback"

SCHEMA = Schema(
    elastic_schema_sections(
        gains={"Kp": Matrix("proportional gain Kp, symmetric positive definite (a number for the single link; n x n, "
                            "or n diagonal entries, for your arm)", None, positive_definite=True, scalar_ok=True),
               "lambda": Scalar("output-injection constant λ > 0 of (3.16)", sign="positive"),
               "k": Scalar("filter gain k > 0 of σ̇ = k(x3 − σ)", sign="positive")},
        epsilon_doc="named margin ε of M4: H_SF ⪰ εI",
        variants={"sigma0": Choice("σ(0): 'output' = x3(0), 'zero' = 0", ("output", "zero"), default="output")},
        own_arm=True,
    ),
    obligation_ids=("M1", "M2-global", "M2-at-target", "M3-global", "M3-at-target", "M4", "M5", "M6", "M7", "M8",
                    "M9", "M10", "M11", "M12"),
)


@lru_cache(maxsize=4)
def symbolic_instances(joints: int | None = None):
    """Every parameter symbolic: the generic link (undefined G) and the two-link arm for the spec's example
    (``joints`` None), or any arm of that many joints with symmetric D1 and Christoffel C for an arm of your own."""
    kp = sympy.Symbol("kp", positive=True)
    lam, k = sympy.symbols("lambda k", positive=True)
    arms = ((("generic link", generic_single_link()), ("two-link", two_link_elastic())) if joints is None
            else ((f"any {joints}-joint arm", generic_elastic_arm(joints)),))
    out = {}
    for name, ej in arms:
        Kp = sympy.eye(ej.n) * kp if ej.n == 1 else sympy.diag(*sympy.symbols(f"kp1:{ej.n + 1}", positive=True))
        out[name] = (ej, Kp, motor_feedback(ej, Kp, lam, k))
    return out


def build(gains, tolerances):
    ej, own_arm = elastic_instance(gains)
    n = ej.n
    Kp = square_of_size(gains, "gains.Kp", n)
    injection = motor_feedback(ej, Kp, gains["gains.lambda"], gains["gains.k"])
    return {"ej": ej, "Kp": Kp, "injection": injection, "q": ej.link.q[0], "own_arm": own_arm,
            "symbolic": symbolic_instances(n if own_arm else None),
            "q0": vector_of_size(gains, "simulation.q0", n, default_zero=True) if own_arm else sympy.zeros(1, 1)}


def _plan(ctx):
    ej, n = ctx.ej, ctx.ej.n
    qd = np.array([float(v) for v in ej.qd])
    offset = np.array([float(v) for v in ej.motor_offset])
    q0 = np.array([float(v) for v in ctx.q0])
    x1, x3 = q0 - qd, q0 - qd - offset  # at rest with ql = qm = q0 (the single link: hanging, q0 = 0)
    sigma = x3 if ctx.gains["variants.sigma0"] == "output" else np.zeros(n)
    zeros, near = np.zeros(n), np.full(n, 1e-3)
    index = lambda block: [block * n + i for i in range(n)]  # noqa: E731 - the columns of x1, x3 and σ
    joint = (lambda i: "") if n == 1 else (lambda i: f"_{i + 1}")  # noqa: E731
    if ctx.own_arm:
        start, model = f"at rest, ql = qm = q0 = {q0.round(4).tolist()}", "your arm"
    else:
        start, model = "hanging at rest (ql = qm = 0)", "spec §5 single link (D1 = 1, D2 = 0.5, K = 100, mgl = 10 unless set)"
    return setpoint_plan(
        ctx, loop=ctx.injection.closed_loop, V=ctx.injection.lyapunov,
        start=(start, np.concatenate([x1, zeros, x3, zeros, sigma])),
        near_target=np.concatenate([near, zeros, near, zeros, near]), lasalle="M11",
        equilibrium_label=lambda e: f"(x1*, x3*) = {np.round(e['x1'] + e['x3'], 6).tolist()}",
        error_labels=([f"x1{joint(i)} = ql{joint(i)} − qd{joint(i)} (link)" for i in range(n)]
                      + [f"x3{joint(i)} (motor)" for i in range(n)] + [f"σ{joint(i)} (estimate of x3{joint(i)})" for i in range(n)]),
        error_of=lambda tr: tr.x[:, index(0) + index(2) + index(4)],
        title="elastic joint, motor-position feedback (3.16)", V_label="V^σ(t)",
        assumptions={"start": "spec §8: hanging at rest" if not ctx.own_arm else "at rest at q0",
                     "sigma0": ctx.gains["variants.sigma0"], "model": model})


def _error_model_claims(ctx):
    out = {f"{name}: derived = printed": ej.plant.force(ej.u) - ej.printed_premultiplied()
           for name, (ej, _, _) in ctx.symbolic.items()}
    if ctx.own_arm:
        out.update(arm_structure_claims(ctx.ej))
    else:
        out["instance: derived = printed"] = ctx.ej.plant.force(ctx.ej.u) - ctx.ej.printed_premultiplied()
    out["instance: f(0) = 0"] = ctx.ej.plant.drift.subs({s: 0 for s in ctx.ej.states})
    return out


def _storage_rate_claims(ctx):
    out = {}
    for name, (ej, Kp, inj) in ctx.symbolic.items():
        u = sympy.Matrix(ej.u)
        out[name] = inj.storage_rate(u) - (ej.x[3].T * (Kp * ej.x[2] + u))[0, 0]
    if not ctx.own_arm:
        ej, Kp, inj = ctx.ej, ctx.Kp, ctx.injection
        out["instance"] = inj.storage_rate(sympy.Matrix(ej.u)) - (ej.x[3].T * (Kp * ej.x[2] + sympy.Matrix(ej.u)))[0, 0]
    return out


def _lyapunov_rate_claims(ctx):
    loops = ([(name, inj) for name, (_, _, inj) in ctx.symbolic.items()] if ctx.own_arm
             else [("instance", ctx.injection), ("generic link", ctx.symbolic["generic link"][2])])
    return {name: inj.closed_loop.derivative(inj.lyapunov) + inj.k * (inj.innovation.T * inj.innovation)[0, 0]
            for name, inj in loops}


def _detectability_chain(ctx):
    """x4 ≡ 0 (so ẋ4 = 0) with u = u_SF gives (4.2b); then x3, x1 constant, x2 = 0, ẋ2 = 0 gives (4.2a)."""
    ej, Kp = ctx.ej, ctx.Kp
    x1, x2, x3, x4 = ej.x
    force = ej.plant.force(-Kp * x3)  # the rows of diag(I, D1, I, D2)·ẋ: D1ẋ2 and D2ẋ4 without inverting D1
    n = ej.n
    at_rest = {**{s: 0 for s in x2}, **{s: 0 for s in x4}}
    eq = ej.equilibrium_equations(Kp)
    return {"D2·ẋ4 |x4=0 = −(4.2b)": force[3 * n:, :].subs(at_rest) + eq[n:, :],
            "D1·ẋ2 |x2=0 = −(4.2a)": force[n:2 * n, :].subs(at_rest) + eq[:n, :],
            "(4.2b) fixes x1 = K⁻¹(K + Kp)x3 (K invertible), so x3 constant ⇒ x1 constant":
                eq[n:, :].subs(dict(zip(x1, ej.K.inv() * (ej.K + Kp) * x3)))}


def _invariance_chain(ctx):
    """On an invariant subset of {V̇^σ = 0} = {σ = x3}: σ̇ = 0, so σ and x3 are constant and x4 = ẋ3 − σ̇ = 0; then
    D2ẋ4 = 0 is (4.2b), which fixes x1 = K⁻¹(K + Kp)x3, so x1 is constant and x2 = 0; then D1ẋ2 = 0 is (4.2a):
    the loop is at (x1, 0, x3, 0, x3) with (x1, x3) a root of (4.2) (M11's map)."""
    ej, Kp, n = ctx.ej, ctx.Kp, ctx.ej.n
    x1, x2, x3, x4 = ej.x
    force, sigma = ctx.injection.closed_loop.force, list(ctx.injection.sigma)
    on_set = dict(zip(sigma, x3))
    rest = on_set | {s: 0 for s in list(x2) + list(x4)}
    eq = ej.equilibrium_equations(Kp)
    return {"σ̇ = 0 on σ = x3": force[4 * n:, :].subs(on_set),
            "ẋ3 − σ̇ = x4 on σ = x3": (force[2 * n:3 * n, :] - force[4 * n:, :]).subs(on_set) - x4,
            "D2ẋ4 = −(4.2b) at x2 = x4 = 0, σ = x3": force[3 * n:4 * n, :].subs(rest) + eq[n:, :],
            "(4.2b) fixes x1 = K⁻¹(K + Kp)x3": eq[n:, :].subs(dict(zip(x1, ej.K.inv() * (ej.K + Kp) * x3))),
            "D1ẋ2 = −(4.2a) at x2 = x4 = 0, σ = x3": force[n:2 * n, :].subs(rest) + eq[:n, :]}


def _root_state(ctx, lower, upper):
    x1_lo, x1_hi, x3_lo, x3_hi = root_equilibrium_box(ctx, lower, upper)
    zeros = [0.0] * ctx.ej.n
    return x1_lo + zeros + x3_lo + zeros + x3_lo, x1_hi + zeros + x3_hi + zeros + x3_hi


REGION = LaSalleRegion(
    rate="M8", equilibria="M11", lyapunov=lambda ctx: ctx.injection.lyapunov,
    loop=lambda ctx: ctx.injection.closed_loop, states=lambda ctx: ctx.injection.closed_loop.states,
    chain=_invariance_chain,
    proper=lambda ctx: elastic_storage_proper(ctx, ctx.injection.lam, lambda c: (
        c.injection.k > 0, f"k = {c.injection.k} > 0, so M8's V̇^σ = −k‖x3 − σ‖² ≤ 0: {c.injection.k > 0}")),
    state_of_root=_root_state,
    sample_scale=lambda ctx: ([np.pi] * ctx.ej.n + [1.0] * ctx.ej.n) * 2 + [np.pi] * ctx.ej.n)


OBLIGATIONS = (
    Obligation("M1", "Sec. 4.2", "the error model of §5 follows from the physical model with u = τ − τg(qd), and the "
               "desired state is an equilibrium for τ = τg(qd) (instance, generic link, two-link arm; both models in "
               "mass-matrix form, multiplied by diag(I, D1, I, D2), so D1 is never inverted)",
               "diag(I, D1, I, D2)(derived f + g u − printed) ≡ 0; f(0) = 0", Kind.PROOF_STEP, "EXACT",
               identity(_error_model_claims, "error model (§5)")),
    *positivity_obligations(),
    Obligation("M5", "(4.2)", "∇P_SF equals the left-hand sides of (4.2)", "∇P_SF − (4.2) ≡ 0", Kind.PROOF_STEP,
               "EXACT", identity(lambda ctx: {
                   "instance": ctx.ej.potential_gradient(ctx.Kp) - ctx.ej.equilibrium_equations(ctx.Kp),
                   **{name: ej.potential_gradient(Kp) - ej.equilibrium_equations(Kp)
                      for name, (ej, Kp, _) in ctx.symbolic.items()}}, "∇P_SF = (4.2)")),
    Obligation("M6", "Sec. 4.3, V̇_SF", "V̇_SF = x4ᵀ(Kp x3 + u) (generic link with undefined τg, two-link arm, instance; "
               "for your arm, any arm with symmetric D and Christoffel C, which M1 checks your arm's model has)",
               "V̇_SF − x4ᵀ(Kp x3 + u) ≡ 0", Kind.PROOF_STEP, "EXACT",
               resting_on_structure("M1", identity(_storage_rate_claims, "V̇_SF = x4ᵀ(Kp x3 + u)")), depends_on=("M1",)),
    Obligation("M7", "Thm 2 (H1), L_gV_SF = ẏᵀ", "L_gV_SF = x4ᵀ = ẏᵀ, and ẏ does not depend on u",
               "L_gV_SF − x4ᵀ ≡ 0; ∂ẏ/∂u ≡ 0", Kind.HYPOTHESIS, "EXACT",
               identity(lambda ctx: {
                   "L_gV_SF = x4ᵀ": ctx.injection.lgv() - ctx.ej.x[3].T,
                   "∂ẏ/∂u = 0": ctx.injection.output_rate(sympy.Matrix(ctx.ej.u)).jacobian(list(ctx.ej.u))},
                   "L_gV_SF = ẏᵀ")),
    Obligation("M8", "Thm 2 proof (T2.2)", "V̇^σ = −k‖x3 − σ‖² along the closed loop (3.16) (instance, generic link; "
               "for your arm, any arm with symmetric D and Christoffel C, which M1 checks your arm's model has)",
               "V̇^σ + k‖x3 − σ‖² ≡ 0", Kind.PROOF_STEP, "EXACT",
               resting_on_structure("M1", identity(_lyapunov_rate_claims, "V̇^σ = −k‖x3 − σ‖²")), depends_on=("M1",)),
    unique_root_obligation(lambda ctx, x1, x3: list(x3)),
    Obligation("M9", "Thm 2 proof (T2.1)", "λ > 0, k > 0 and V^σ = λV_SF + ½‖x3 − σ‖² positive definite and proper: "
               "from M4, or from M11 with the positive definite quadratic part of P_SF",
               "V^σ ≻ 0, V^σ → ∞", Kind.PROOF_STEP, "LOGIC",
               storage_positive("M4", "M11", potential_quadratic_part,
                                lambda ctx: (ctx.injection.lam > 0 and ctx.injection.k > 0,
                                             f"λ = {ctx.injection.lam}, k = {ctx.injection.k}; Theorem 2 admits every "
                                             "λ ∈ (0, ∞) and k ∈ (0, ∞) for these gains"),
                                "V^σ positive definite and proper"),
               depends_on=("M4", "M11")),
    Obligation("M10", "Sec. 4.3, detectability (H2)", "with u = u_SF: x4 ≡ 0 ⇒ (4.2b); x3 and hence x1 constant ⇒ x2 = 0 "
               "⇒ (4.2a), each step derived from the closed-loop equations", "x4 ≡ 0 ⇒ (x1, x3) solves (4.2)",
               Kind.PROOF_STEP, "EXACT, LOGIC", identity(_detectability_chain, "detectability chain")),
    Obligation("M12", "Thm 2 conclusion: (x, σ) = 0 GAS", "in simulation from hanging at rest (your arm: at rest at "
               "q0) the loop converges with "
               "V^σ non-increasing; every M11 root is confirmed as an equilibrium", "x(t), σ(t) → 0; V̇^σ ≤ 0",
               Kind.SIMULATION_CLAIM, "SIM", simulation_claim(_plan, "GAS of (3.16), motor feedback"),
               depends_on=("M11",), required=Verdict.HOLDS_NUMERICALLY),
)

PROOF = Proof(
    id=PROOF_ID,
    title="Elastic-joint robot, motor-position feedback: passivity + output injection (Theorem 2, Sec. 4.3)",
    paper="Battilotti, Lanari, Ortega, On the role of passivity and output injection in the output feedback "
          "stabilisation problem: application to robot control, Secs. 4.2–4.3 and Theorem 2",
    spec="shared/spec/passivity-output-injection.md §5–§6 (M1–M12)",
    schema=SCHEMA,
    build=build,
    obligations=OBLIGATIONS,
    synthesis=MOTOR_SYNTHESIS,
    simulation=plan_simulation(_plan, needs=("M11",)),
    conclusion="for every λ > 0 and k > 0 the point (x, σ) = 0 is globally asymptotically stable",
    region=REGION,
)
