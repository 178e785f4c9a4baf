"""Paper 003 (Battilotti–Lanari–Ortega), Secs. 4.2 and 4.4 with Theorem 3: set-point
control of an elastic-joint robot from link positions only, with the observer-like
controller σ̇ = η(y, σ) (the printed Sec. 4.4 instance, or the (3.17) reconstruction).

Spec: shared/spec/passivity-output-injection.md §3.3, §5–§6 and obligations L1–L14,
with the shared positivity obligations M2–M4 and M11. A gain file's [model] may name an
arm of your own (URDF or DH) with its joints' stiffness and motor inertias, as for
elastic-motor-feedback. This module only declares.
"""

from functools import lru_cache

import numpy as np
import sympy

from lyapcert.checks.generic import all_of, identity, implication, matrix_bound_at_vertices
from lyapcert.engine.confirmation import plan_simulation, setpoint_plan, simulation_claim
from lyapcert.papers.passivity.elastic_checks import matrix_positive_at
from lyapcert.papers.passivity.elastic_obligations import (
    arm_structure_claims, elastic_instance, elastic_schema_sections, elastic_storage_proper, for_arm, link_pm_check,
    link_storage_positive, positivity_obligations, resting_on_structure, root_equilibrium_box, unique_root_obligation,
)
from lyapcert.papers.passivity.elastic_feedback import (
    ETA_READINGS, LinkFeedback, generic_elastic_arm, generic_single_link, two_link_elastic,
)
from lyapcert.papers.passivity.rigid import configuration_box
from lyapcert.checks.arm_cover import cover_matrix_bound
from lyapcert.papers.passivity.elastic_synthesis import LINK_SYNTHESIS
from lyapcert.core.gainfile import Choice, Matrix, Scalar, Schema, square_of_size, vector_of_size
from lyapcert.core.obligation import Kind, LaSalleRegion, Obligation, Proof
from lyapcert.exact.rational import positive_definite_certificate
from lyapcert.certify.region import Box
from lyapcert.core.results import Verdict

PROOF_ID = "elastic-link-feedback"

SCHEMA = Schema(
    elastic_schema_sections(
        gains={"Kp": Matrix("gain Kp of u_SF = −Kp x3 − Kd x4, diagonal positive (a number for the single link; n "
                            "entries for your arm)", None, diagonal=True, positive_definite=True, scalar_ok=True),
               "Kd": Matrix("gain Kd of u_SF, diagonal positive (a number, or n entries)", None, diagonal=True,
                            positive_definite=True, scalar_ok=True),
               "lambda": Scalar("λ > 0 with P_m = P_OI − λP_SF ≻ 0 (L8)", sign="positive")},
        epsilon_doc="named margin ε of M4, L3, L5, L8",
        variants={"eta": Choice("reading of η: 'sec44' (printed instance) or 'derived' ((3.17) reconstruction)",
                                   ETA_READINGS, default="sec44")},
        own_arm=True,
    ),
    obligation_ids=("M2-global", "M2-at-target", "M3-global", "M3-at-target", "M4", "M11", "L1", "L2", "L3", "L4",
                    "L5", "L6", "L7", "L8", "L9-sec44", "L9-derived", "L10", "L11", "L12", "L13", "L14"),
)


def build(gains, tolerances):
    ej, own_arm = elastic_instance(gains)
    n = ej.n
    Kp, Kd = square_of_size(gains, "gains.Kp", n), square_of_size(gains, "gains.Kd", n)
    link = {r: LinkFeedback(ej, Kp, Kd, gains["gains.lambda"], r) for r in ETA_READINGS}
    return {"ej": ej, "Kp": Kp, "Kd": Kd, "q": ej.link.q[0], "links": link, "link": link[gains["variants.eta"]],
            "own_arm": own_arm,
            "q0": vector_of_size(gains, "simulation.q0", n, default_zero=True) if own_arm else sympy.zeros(1, 1)}


@lru_cache(maxsize=None)
def symbolic(name, eta="sec44", joints=None):
    """Every parameter symbolic: the generic link, the two-link arm, or (``name`` "arm") any arm of ``joints``
    joints with symmetric D1 and Christoffel C."""
    ej = {"generic link": generic_single_link, "two-link": two_link_elastic}.get(name, lambda: generic_elastic_arm(joints))()
    n = ej.n
    diag = lambda s: sympy.diag(*sympy.symbols(f"{s}1:{n + 1}", positive=True))  # noqa: E731
    return LinkFeedback(ej, diag("kp"), diag("kd"), sympy.Symbol("lambda", positive=True), eta)


def _cases(ctx, *names, eta="sec44", instance=False):
    """The instances an identity is checked on: for the spec's link, the gain set's (``instance``) and the
    symbolic ``names``; for your arm, the gain set's (``instance``) and any arm of its many joints."""
    out = [("instance", ctx.links[eta])] if instance else []
    if ctx.own_arm:
        return out + [(f"any {ctx.ej.n}-joint arm", symbolic("arm", eta, ctx.ej.n))]
    return out + [(name, symbolic(name, eta)) for name in names]


def _theta_equation(lf):
    """(3.1): ϑ̇ = f21(y)ϑz + f22(y) + g2(y)u with f21 = [[0, I], [−D2⁻¹K, 0]], f22 = (0, D2⁻¹Ky), g2 = (0, D2⁻¹).
    The plant's ϑ rows are diag(I, D2)ϑ̇ (D2 the constant motor inertia), so (3.1) is compared multiplied by it."""
    ej, n = lf.ej, lf.ej.n
    u = sympy.Matrix(ej.u)
    force = ej.plant.force(u)
    f21 = sympy.Matrix(sympy.BlockMatrix([[sympy.zeros(n, n), sympy.eye(n)], [-ej.D2.inv() * ej.K, sympy.zeros(n, n)]]))
    f22 = sympy.zeros(n, 1).col_join(ej.D2.inv() * ej.K * lf.y)
    g2 = sympy.zeros(n, n).col_join(ej.D2.inv())
    motor_mass = sympy.diag(sympy.eye(n), ej.D2)
    return {"diag(I, D2)(ϑ̇ − f21ϑz − f22 − g2u) = 0": force[2 * n:, :] - motor_mass * (f21 * lf.theta_z + f22 + g2 * u),
            "g1 = 0": ej.plant.input_matrix[:2 * n, :]}


def _phi_claims(lf):
    ej = lf.ej
    x1, x2, x3, x4 = ej.x
    n = ej.n
    phi1 = (x2.T * ej.K).row_join(sympy.zeros(1, n))
    phi2 = -(x2.T * (ej.K * x1 + ej.tau_g - ej.tau_g_target))[0, 0]
    rate = lf.rate(lf.V0, lf.u_sf_state)
    origin = {s: 0 for s in list(x1) + list(x2)}
    return {"V̇⁰_SF = Φ1ϑz + Φ2": rate - (phi1 * lf.theta_z)[0, 0] - phi2,
            "Φ1(0,0) = 0": phi1.subs(origin), "Φ2(0,0) = 0": sympy.Matrix([phi2]).subs(origin)}


def _oi_claims(lf):
    ej = lf.ej
    x1, x2, x3, x4 = ej.x
    n = ej.n
    zero_u = sympy.zeros(n, 1)
    psi1 = (x2.T * ej.K).row_join(sympy.zeros(1, n))
    psi2 = -(x2.T * ((ej.K + lf.Kp) * x1 + ej.tau_g - ej.tau_g_target))[0, 0]
    origin = {s: 0 for s in list(x1) + list(x2)}
    return {"∂V_OI/∂x·[f + v_OI] = 0 (α_OI ≡ 0)": lf.rate(lf.V_OI, zero_u, lf.v_OI),
            "∂V⁰_OI/∂x·[f + v_OI] = Ψ1ϑz + Ψ2": lf.rate(lf.V0, zero_u, lf.v_OI) - (psi1 * lf.theta_z)[0, 0] - psi2,
            "Ψ2(0,0) = 0": sympy.Matrix([psi2]).subs(origin), "v_OI(0) = 0": lf.v_OI.subs({x1[i]: 0 for i in range(n)})}


def _h3_claims(lf):
    ej = lf.ej
    x2 = ej.x[1]
    zero_u = sympy.zeros(ej.n, 1)
    return {"L_gV⁰_SF = 0": ej.plant.input_gain_row(lf.V0, ej.momentum(lf.V0)).applyfunc(sympy.cancel),
            "L_fh = x2 (ϱ1 = 0, ϱ2 = x2)": ej.with_output(lf.y).output_rate(zero_u) - x2,
            "g1 = 0": ej.plant.input_matrix[:2 * ej.n, :]}


def _l5_claims(ctx):
    lf, ej = ctx.link, ctx.ej
    out = {"V_OI = V⁰_OI + ½ϑzᵀP_OIϑz + ϑzᵀζ_OI + ξ_OI": lf.V_OI - lf.V_OI_decomposed}
    if not ctx.own_arm:
        A = ej.link.gravity_jacobian[0, 0]
        K, Kp = ej.K[0, 0], ctx.Kp[0, 0]
        schur_ii = Kp + K - K**2 / (K + A)
        # the Schur complement of the V_OI Hessian is Kp + ∂τg/∂q = (ii) + A²/(K + A): (i) ∧ (ii) ⇒ L5 (n = 1)
        out["Kp + ∂τg/∂q = (ii) + (∂τg/∂q)²/(K + ∂τg/∂q)"] = (Kp + A) - schur_ii - A**2 / (K + A)
    return out


def _lyapunov_rate(lf):
    return lf.closed_loop.derivative(lf.lyapunov) - lf.claimed_rate


def _h4_chain(ctx):
    """Steps 1–5 of (H4) along σ2 ≡ 0, from the closed-loop equations (instance, and the generic link or any arm
    of your arm's many joints)."""
    out = {}
    for name, lf in _cases(ctx, "generic link", eta=ctx.link.eta, instance=True):
        ej, n = lf.ej, lf.ej.n
        x1, x2, x3, x4 = ej.x
        s1, s2 = lf.sigma
        eta = lf.eta_of()
        force = ej.plant.force(lf.u_sf_sigma)  # rows of diag(I, D1, I, D2)·ẋ
        no_s2 = {s: 0 for s in s2}
        eq = ej.equilibrium_equations(lf.Kp)
        out[f"{name}: 1. σ2 ≡ 0 ⇒ σ̇1 = 0"] = eta[:n, :].subs(no_s2)
        # 2. σ̇2 = 0 reads K(y − σ1) − Kpσ1 = 0, so y (hence x1) is constant and x2 = 0
        out[f"{name}: 2. D2σ̇2|σ2=0 = K(y − σ1) − Kpσ1"] = (ej.D2 * eta[n:, :].subs(no_s2)) - (ej.K * (x1 - s1) - lf.Kp * s1)
        # 3. x2 ≡ 0 in the link equation: ẋ2 = 0 ⇔ (4.2a), so x3 is a function of the constant x1, and x4 = 0
        at_rest = {**{s: 0 for s in x2}, **{s: 0 for s in x4}}
        out[f"{name}: 3. D1ẋ2|x2=0 = −(4.2a)"] = force[n:2 * n, :].subs(at_rest) + eq[:n, :]
        # 4. ẋ4 = 0 with u = −Kpσ1 reads K(x1 − x3) − Kpσ1 = 0; with step 2 this gives x3 = σ1
        motor = force[3 * n:, :].subs({**at_rest, **no_s2})
        out[f"{name}: 4. D2ẋ4 − D2σ̇2 = K(σ1 − x3)"] = motor - ej.D2 * eta[n:, :].subs(no_s2) - ej.K * (s1 - x3)
        # 5. with x3 = σ1, (4.2b) is step 2
        out[f"{name}: 5. (4.2b) at x3 = σ1 is −(step 2)"] = eq[n:, :].subs(dict(zip(x3, s1))) + (ej.K * (x1 - s1) - lf.Kp * s1)
    return out


def _h4_second(ctx):
    """u = 0 and y ≡ 0: x2 = ẏ = 0, then D1ẋ2 = K x3 must vanish, so x3 = 0 and x4 = ẋ3 = 0."""
    ej, n = ctx.ej, ctx.ej.n
    x1, x2, x3, x4 = ej.x
    force = ej.plant.force(sympy.zeros(n, 1))  # rows of diag(I, D1, I, D2)·ẋ
    at = {**{s: 0 for s in x1}, **{s: 0 for s in x2}}
    return {"D1ẋ2|y=0,x2=0 = K x3": force[n:2 * n, :].subs(at) - ej.K * x3,
            "K invertible": sympy.Matrix([0 if ej.K.det() != 0 else 1])}


def _plan(ctx):
    lf, ej, n = ctx.link, ctx.ej, ctx.ej.n
    qd = np.array([float(v) for v in ej.qd])
    offset = np.array([float(v) for v in ej.motor_offset])
    q0 = np.array([float(v) for v in ctx.q0])
    zeros = np.zeros(n)
    x0 = np.concatenate([q0 - qd, zeros, q0 - qd - offset, zeros, zeros, zeros])  # at rest, ql = qm = q0, σ(0) = 0
    near = np.concatenate([np.full(n, 1e-3), zeros, np.full(n, 1e-3), zeros, zeros, zeros])
    block = lambda b: [b * n + i for i in range(n)]  # noqa: E731 - the columns of x1, x3, σ1, x4, σ2
    joint = (lambda i: "") if n == 1 else (lambda i: f"_{i + 1}")  # noqa: E731
    labels = [f"x1{joint(i)} = ql{joint(i)} − qd{joint(i)} (link)" for i in range(n)]
    for name in ("x3 (motor)", "σ1 (estimate of x3)", "x4", "σ2 (estimate of x4)"):
        symbol, _, rest = name.partition(" ")
        labels += [f"{symbol}{joint(i)}{(' ' + rest) if rest else ''}" for i in range(n)]
    if ctx.own_arm:
        start, model, assumed = f"at rest, ql = qm = q0 = {q0.round(4).tolist()}, σ(0) = 0", "your arm", "at rest at q0, σ(0) = 0"
    else:
        start, assumed = "hanging at rest, σ(0) = 0", "spec §8: hanging at rest, σ(0) = 0"
        model = "spec §5 single link (D1 = 1, D2 = 0.5, K = 100, mgl = 10 unless set)"
    return setpoint_plan(
        ctx, loop=lf.closed_loop, V=lf.lyapunov, start=(start, x0), near_target=near, lasalle="M11",
        equilibrium_label=lambda e: f"(x1*, x3*) = {np.round(e['x1'] + e['x3'], 6).tolist()}",
        error_labels=labels, error_of=lambda tr: tr.x[:, block(0) + block(2) + block(4) + block(3) + block(5)],
        title=f"elastic joint, link-position feedback (η {lf.eta})", V_label="V^e(t)",
        assumptions={"start": assumed, "eta": lf.eta, "model": model})


def _pm_positive(ctx):
    """P_m ≻ 0 (V^e's controller term is positive definite) and Kd ≻ 0 (so L9's V̇^e = −λσ2ᵀKdσ2 ≤ 0), exactly."""
    holds, _ = positive_definite_certificate(ctx.link.P_m, 0, label="P_m")
    damped, _ = positive_definite_certificate(ctx.Kd, 0, label="Kd")
    return holds and damped, f"P_m ≻ 0 (exact LDLᵀ): {holds}; Kd ≻ 0, so L9's V̇^e = −λσ2ᵀKdσ2 ≤ 0: {damped}"


def _root_state(ctx, lower, upper):
    """M11's root (x1, x3) is the closed-loop equilibrium (x1, 0, x3, 0, σ1 = x3, σ2 = 0) (L11's chain)."""
    x1_lo, x1_hi, x3_lo, x3_hi = root_equilibrium_box(ctx, lower, upper)
    zeros = [0.0] * ctx.ej.n
    return x1_lo + zeros + x3_lo + zeros + x3_lo + zeros, x1_hi + zeros + x3_hi + zeros + x3_hi + zeros


#: on an invariant subset of {V̇^e = 0} = {σ2 = 0} the (H4) chain of L11 puts the loop at such an equilibrium
REGION = LaSalleRegion(
    rate=lambda gains: f"L9-{gains['variants.eta']}", equilibria="M11", lyapunov=lambda ctx: ctx.link.lyapunov,
    loop=lambda ctx: ctx.link.closed_loop, states=lambda ctx: ctx.link.closed_loop.states, chain=_h4_chain,
    proper=lambda ctx: elastic_storage_proper(ctx, ctx.link.lam, _pm_positive), state_of_root=_root_state,
    sample_scale=lambda ctx: ([np.pi] * ctx.ej.n + [1.0] * ctx.ej.n) * 3)


def _obligations():
    out = [
        *positivity_obligations(),
        unique_root_obligation(lambda ctx, x1, x3: list(x3) + [0.0] * len(x3)),
        Obligation("L1", "(3.1), Sec. 4.4", "the structure (3.1): f21, f22, g2 as printed and g1 = 0; the ϑ-equation is "
                   "affine in ϑz with coefficients depending on y only (instance, generic link, two-link arm; for "
                   "your arm, any arm of as many joints, and the exact check that your arm's D is symmetric and its C "
                   "the Christoffel matrix, which L3, L4, L6 and L9 rest on)",
                   "ϑ̇ − (f21(y)ϑz + f22(y) + g2u) ≡ 0; g1 ≡ 0", Kind.HYPOTHESIS, "EXACT",
                   identity(lambda ctx: {**{f"{name}: {k}": v for name, lf in _cases(ctx, "generic link", "two-link",
                                                                                     instance=True)
                                            for k, v in _theta_equation(lf).items()},
                                         **(arm_structure_claims(ctx.ej) if ctx.own_arm else {})},
                            "(3.1) structure")),
        Obligation("L2", "Thm 3 (H1), decomposition", "V_SF = V⁰_SF + ½ϑzᵀP_SFϑz + ϑzᵀζ_SF(y) + ξ_SF(y) and "
                   "u_SF = q1ϑz + q2 with q1 = −(Kp Kd), q2 = 0", "V_SF − decomposition ≡ 0; q2(0) = 0", Kind.HYPOTHESIS,
                   "EXACT", identity(lambda ctx: {
                       "V_SF decomposition": ctx.link.V_SF - ctx.link.V_SF_decomposed,
                       "u_SF = q1ϑz + q2": ctx.link.u_sf_state - (-ctx.Kp).row_join(-ctx.Kd) * ctx.link.theta_z,
                       **{f"{name}: V_SF decomposition": lf.V_SF - lf.V_SF_decomposed
                          for name, lf in _cases(ctx, "generic link")}},
                       "(H1) decomposition")),
        Obligation("L3", "Thm 3 (H1), V̇_SF = −α_SF", "V̇_SF = −x4ᵀKd x4 along u_SF, and Kd ⪰ εI", "V̇_SF + x4ᵀKd x4 ≡ 0; "
                   "Kd − εI ⪰ 0", Kind.HYPOTHESIS, "EXACT",
                   all_of(resting_on_structure("L1", identity(
                       lambda ctx: {name: lf.rate(lf.V_SF, lf.u_sf_state) + (lf.ej.x[3].T * lf.Kd * lf.ej.x[3])[0, 0]
                                    for name, lf in _cases(ctx, "generic link", "two-link", instance=not ctx.own_arm)},
                       "V̇_SF = −x4ᵀKd x4")),
                          matrix_positive_at(lambda ctx: ctx.Kd, lambda ctx: {}, lambda ctx: ctx.gains["constants.epsilon"],
                                             "Kd ⪰ εI")), depends_on=("L1",)),
        Obligation("L4", "Thm 3 (H1), V̇⁰_SF", "V̇⁰_SF = Φ1ϑz + Φ2 with Φ1 = (x2ᵀK, 0), Φ2 = −x2ᵀ[Kx1 + τg(x1+qd) − τg(qd)], "
                   "Φj(0, 0) = 0", "V̇⁰_SF − Φ1ϑz − Φ2 ≡ 0", Kind.HYPOTHESIS, "EXACT",
                   resting_on_structure("L1", identity(
                       lambda ctx: {f"{name}: {k}": v for name, lf in _cases(ctx, "generic link", instance=not ctx.own_arm)
                                    for k, v in _phi_claims(lf).items()}, "(H1) Φ decomposition")), depends_on=("L1",)),
        Obligation("L5", "Thm 3 (H2), V_OI", "V_OI decomposes with P_OI, ζ_OI, ξ_OI and is positive definite and proper: "
                   "[[K + Kp + ∂τg/∂q, −K], [−K, K]] ⪰ εI for every q. For n = 1 its Schur complement Kp + ∂τg/∂q "
                   "equals (ii) + (∂τg/∂q)²/(K + ∂τg/∂q), so the Sec. 4.3 conditions (i) ∧ (ii) imply it, as the paper asserts",
                   "∀q: Hessian of V_OI − εI ⪰ 0", Kind.HYPOTHESIS, "LMI (vertices) + REGION, EXACT",
                   all_of(for_arm(matrix_bound_at_vertices(lambda ctx: ctx.ej.hessian_in_q(ctx.Kp, extra=ctx.Kp),
                                                            lambda ctx: [ctx.q], lambda ctx: (sympy.cos(ctx.q),),
                                                            lambda ctx: Box.of({ctx.q: (0, 2 * sympy.pi)}),
                                                            lambda ctx: ctx.gains["constants.epsilon"], "V_OI Hessian ⪰ εI"),
                                   cover_matrix_bound(lambda ctx: ctx.ej.hessian_in_q(ctx.Kp, extra=ctx.Kp),
                                                      lambda ctx: configuration_box(ctx.ej.link.q),
                                                      lambda ctx: ctx.gains["constants.epsilon"], "V_OI Hessian ⪰ εI")),
                          identity(_l5_claims, "V_OI decomposition and the Schur relation to (ii)"))),
        Obligation("L6", "Thm 3 (H2), injection", "∂V_OI/∂x·[f + v_OI] = −α_OI with α_OI ≡ 0, and ∂V⁰_OI/∂x·[f + v_OI] = "
                   "Ψ1ϑz + Ψ2 with Ψj(0, 0) = 0 (instance and generic link)", "∂V_OI/∂x·[f + v_OI] ≡ 0", Kind.HYPOTHESIS,
                   "EXACT", resting_on_structure("L1", identity(
                       lambda ctx: {f"{name}: {k}": v for name, lf in _cases(ctx, "generic link", instance=not ctx.own_arm)
                                    for k, v in _oi_claims(lf).items()}, "(H2) identities")), depends_on=("L1",)),
        Obligation("L7", "Thm 3 (H3)", "g1 = 0, L_gV⁰_SF = 0, L_fh = x2 (ϱ1 = 0, ϱ2 = x2, ϱ2(0, 0) = 0)",
                   "L_gV⁰_SF ≡ 0; L_fh − x2 ≡ 0", Kind.HYPOTHESIS, "EXACT",
                   identity(lambda ctx: {f"{name}: {k}": v for name, lf in _cases(ctx, "two-link", instance=True)
                                         for k, v in _h3_claims(lf).items()}, "(H3)")),
        Obligation("L8", "(2.14), Thm 1, P_m ≻ 0", "P_m = P_OI − λP_SF = blockdiag(K − λ(K + Kp), (1 − λ)D2) ⪰ εI; the "
                   "admissible interval of λ for the gains", "P_m − εI ⪰ 0", Kind.HYPOTHESIS, "EXACT", link_pm_check),
    ]
    for eta in ETA_READINGS:
        out.append(Obligation(f"L9-{eta}", "Thm 3 proof, V̇^e", f"V̇^e = −λσ2ᵀKdσ2 along the closed loop with η read as "
                              f"{eta} (instance, generic link with undefined τg, two-link arm with symbolic gains)",
                              "V̇^e + λσ2ᵀKdσ2 ≡ 0", Kind.PROOF_STEP, "EXACT",
                              resting_on_structure("L1", identity(
                                  lambda ctx, eta=eta: {name: _lyapunov_rate(lf) for name, lf in _cases(
                                      ctx, "generic link", "two-link", eta=eta, instance=not ctx.own_arm)},
                                  f"V̇^e = −λσ2ᵀKdσ2 ({eta})")), slow=eta == "derived", depends_on=("L1",)))
    out += [
        Obligation("L10", "Thm 3, V^e", "V^e = λV_SF + ½(ϑz − σ)ᵀP_m(ϑz − σ) is positive definite and proper: V_SF from "
                   "M4 (or M11 with a positive definite quadratic part) and P_m ≻ 0 (L8)", "V^e ≻ 0, V^e → ∞",
                   Kind.PROOF_STEP, "LOGIC",
                   link_storage_positive, depends_on=("M4", "M11", "L8")),
        Obligation("L11", "Thm 3 (H4), first part", "along σ2 ≡ 0 the closed-loop equations force σ1 constant, y constant "
                   "and x2 = 0, x3 constant and x4 = 0, x3 = σ1, so (x1, x3) solves (4.2); M11 then gives 0",
                   "σ2 ≡ 0 ⇒ (x1, x3) ∈ roots of (4.2) ⇒ 0", Kind.PROOF_STEP, "EXACT, LOGIC",
                   implication(("M11",), "L11", "the (H4) chain ends in the unique root of (4.2)",
                               identity(_h4_chain, "(H4) chain")), depends_on=("M11",)),
        Obligation("L12", "Thm 3 (H4), second part", "with u = 0, y ≡ 0 implies x = 0", "y ≡ 0, u = 0 ⇒ x = 0",
                   Kind.PROOF_STEP, "EXACT, LOGIC", identity(_h4_second, "u = 0, y ≡ 0 ⇒ x = 0")),
        Obligation("L13", "Sec. 4.4 vs (3.17)", "the sec44 and derived readings of η coincide (instance, generic link, "
                   "two-link arm)", "η_sec44 − η_derived ≡ 0", Kind.PROOF_STEP, "EXACT",
                   identity(lambda ctx: {name: lf.eta_of("sec44") - lf.eta_of("derived")
                                         for name, lf in _cases(ctx, "generic link", "two-link", instance=True)},
                            "η readings coincide")),
        Obligation("L14", "Thm 3 conclusion: GAS", "in simulation from hanging at rest (your arm: at rest at q0; σ(0) = 0) the "
                   "loop converges with "
                   "V^e non-increasing; every M11 root is confirmed as an equilibrium", "x(t), σ(t) → 0; V̇^e ≤ 0",
                   Kind.SIMULATION_CLAIM, "SIM", simulation_claim(_plan, "GAS, link feedback"), depends_on=("M11",),
                   required=Verdict.HOLDS_NUMERICALLY),
    ]
    return tuple(out)


OBLIGATIONS = _obligations()

PROOF = Proof(
    id=PROOF_ID,
    title="Elastic-joint robot, link-position feedback: passivity + output injection (Theorem 3, Sec. 4.4)",
    paper="Battilotti, Lanari, Ortega, On the role of passivity and output injection in the output feedback "
          "stabilisation problem: application to robot control, Secs. 4.2, 4.4 and Theorem 3",
    spec="shared/spec/passivity-output-injection.md §3.3, §5–§6 (L1–L14, with M2–M4 and M11)",
    schema=SCHEMA,
    build=build,
    obligations=OBLIGATIONS,
    synthesis=LINK_SYNTHESIS,
    simulation=plan_simulation(_plan, needs=("M11",)),
    conclusion="with u = u_SF(y, σ) and σ̇ = η(y, σ), the closed loop is globally asymptotically stable",
    region=REGION,
)
