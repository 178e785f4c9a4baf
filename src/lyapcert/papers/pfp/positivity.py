"""pfp-theorem positivity checks (C1): the η̂ term (O11), (11) ⇒ P ≻ 0 (O12), the satisfiability of (11)
(O13) and positivity for the gain set's Π (O14)."""

from __future__ import annotations

import time
from fractions import Fraction

import numpy as np
import sympy

from lyapcert.papers.pfp.lyapunov import numeric_P, printed_params, sym_P
from lyapcert.papers.pfp.setting import cached_exact
from lyapcert.papers.pfp.symbols import QH, rat, unit_reduce
from lyapcert.models.quaternion import from_axis_angle, rotation, skew
from lyapcert.exact.rational import positive_definite_certificate
from lyapcert.core.results import Result, Verdict
from lyapcert.core.timing import timed
from lyapcert.certify.region import Box, certify_matrix_lower_bound
from lyapcert.models.contact_env import Environment
from lyapcert.models.quaternion import sym_rotation
from lyapcert.models.rigid_body import RigidBody
from lyapcert.papers.pfp.loop import PfpGains, PfpLoop

__all__ = ["eta_term_identity", "eta_sign", "condition11_implies_P", "condition11_satisfiable", "direct_positivity",
           "condition11", "satisfiability"]


def condition11(lam_M, gains, beta, delta, rho) -> dict:
    """The five inequalities of (11) as margins (positive: holds), exact when the inputs are."""
    k_I = max(gains.k_IP, gains.k_IR)
    return {"min{ρ,β}/(δ²λ_M) − max k_I": min(rho, beta) / (delta * delta * lam_M) - k_I,
            "ρk_FR − max k_I": rho * gains.k_FR - k_I, "βk_FP − max k_I": beta * gains.k_FP - k_I,
            "k_DP − ρλ_M": gains.k_DP - rho * lam_M, "k_DR − 2βλ_M": gains.k_DR - 2 * beta * lam_M}


def satisfiability(lam_M, gains) -> dict:
    """Does some Π > 0 satisfy (11)? δ only enters min{ρ,β}/(δ²λ_M), which grows without bound as δ → 0, so
    (11) is satisfiable iff max k_I/k_FR < k_DP/λ_M (an interval for ρ) and max k_I/k_FP < k_DR/(2λ_M) (for β)."""
    k_I = max(gains.k_IP, gains.k_IR)
    rho_lo, rho_hi = k_I / gains.k_FR, gains.k_DP / lam_M
    beta_lo, beta_hi = k_I / gains.k_FP, gains.k_DR / (2 * lam_M)
    out = {"ρ interval": (rho_lo, rho_hi), "β interval": (beta_lo, beta_hi),
           "satisfiable": rho_lo < rho_hi and beta_lo < beta_hi,
           "margins": {"k_DP/λ_M − max k_I/k_FR": rho_hi - rho_lo, "k_DR/(2λ_M) − max k_I/k_FP": beta_hi - beta_lo}}
    if out["satisfiable"]:
        rho, beta = (rho_lo + rho_hi) / 2, (beta_lo + beta_hi) / 2
        bound = min(rho, beta) / (k_I * lam_M)  # δ² < bound
        delta = Fraction(1)
        while delta * delta >= bound:
            delta /= 2
        out["Π"] = {"beta": beta, "rho": rho, "delta": delta}
    return out


# ------------------------------------------------------------------------------------------------ O11


@timed
def eta_term_identity(ctx) -> Result:
    c = sympy.Symbol("c", positive=True)
    eta, e = QH[0], QH[1:]
    expr = c * sum(x ** 2 for x in e) + c * (eta - 1) ** 2 - 2 * c * (1 - eta)
    ok = unit_reduce(expr) == 0
    return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT (remainder modulo η̂² + |ε̂|² − 1)",
                  "c|ε̂|² + c(η̂ − 1)² = 2c(1 − η̂) on the unit sphere: the ε̂-block of ½zᵀPz and the η̂ term of (9) "
                  "together are 2c(1 − η̂)" if ok else "the identity fails")


@timed
def eta_sign(ctx) -> Result:
    loop, setting = ctx.loop, ctx.setting
    g = loop.gains
    c = 2 * g.k_PR + setting.constants["beta"] * g.k_DR
    # q̂ = ±1 represent R̂ = I; at z = 0 only the η̂ term is left
    v_plus, v_minus = c * (1 - 1) ** 2, c * (-1 - 1) ** 2
    return Result(Verdict.REFUTED, "EXACT",
                  f"V is not a function of the physical state: at T∞ itself (z = 0) V = {v_plus} for q̂ = +1 and "
                  f"V = {v_minus} = 4c for q̂ = −1, the same R̂ = I. q̂ comes from the integrated q (continuous); "
                  "`qsign` chooses q̃ for the controller, not q̂, so neither reading selects one",
                  witness={"state": "R = R∞, p = p∞, ν = 0, s = 0, w̃ = 0", "V(q̂ = +1)": v_plus, "V(q̂ = −1)": v_minus,
                           "c": c},
                  details={"consequence": "V is positive definite on the double cover (q̂ ∈ S³) around q̂ = +1, "
                                          "not on the configuration space; 2c(1 − η̂) vanishes only at q̂ = +1"})


# ------------------------------------------------------------------------------------------------ O12


def _schur_chain(Lambda: str):
    """A symbolic proof of (11) ⇒ P ≻ 0 for every D ⪯ λ_M I, every E with ‖E‖ ≤ 1 and every γ ≠ 0.

    Schur on the ν-block: P ≻ 0 ⇐ Y − ½WᵀDW ≻ 0 ⇐ Y − (λ_M/2)WᵀW ≻ 0, which splits into a rotational
    block (ε̂, s_R, w̃_R) and a translational one (p̂, s_P, w̃_P). Eliminating w̃ and then s (with EᵀE ⪯ I)
    leaves two scalar inequalities (a − b)e' > d². With (11) written through positive slacks σ, each
    becomes a polynomial; it is positive if all its coefficients are. Returns (proved, details).
    """
    lam, beta, delta, kIR, kIP, kPR, kPP = sympy.symbols("lambda_M beta delta k_IR k_IP k_PR k_PP", positive=True)
    s = sympy.symbols("sigma1:7", positive=True)
    rho = sympy.Symbol("rho", positive=True)
    report = {}
    lam_R, lam_P = (rho, beta) if Lambda == "printed" else (beta, rho)
    # rotational block: uses k_IR < ρk_FR, λδ²k_IR < ρ (or β), k_DR > 2βλ
    kFR = (kIR + s[2]) / rho
    kDR = 2 * beta * lam + s[0]
    a = 2 * (2 * kPR + beta * kDR)
    b = lam / 2 * beta ** 2
    d = lam / 2 * beta * delta * kIR
    e = 2 * lam_R * kIR - lam / 2 * delta ** 2 * kIR ** 2 - kIR ** 2 / kFR
    subs = {rho: lam * delta ** 2 * kIR + s[3]}
    blocks = {"rotational": ((a - b) * e - d ** 2, e, subs)}
    kFP = (kIP + s[5]) / beta
    kDP = rho * lam + s[1]
    a = 2 * kPP + rho * kDP
    b = lam / 2 * rho ** 2
    d = lam / 2 * rho * delta * kIP
    e = 2 * lam_P * kIP - lam / 2 * delta ** 2 * kIP ** 2 - kIP ** 2 / kFP
    blocks["translational"] = ((a - b) * e - d ** 2, e, {beta: lam * delta ** 2 * kIP + s[4]})
    proved = True
    for name, (final, pivot, sub) in blocks.items():
        entry = {}
        for label, expr in (("s-pivot e'", pivot), ("(a − b)e' − d²", final)):
            num, den = sympy.fraction(sympy.together(sympy.expand(expr.subs(sub))))
            num, den = sympy.expand(num), sympy.expand(den)
            negative = [str(t) for t in sympy.Add.make_args(num) if t.as_coeff_Mul()[0] < 0]
            den_negative = [str(t) for t in sympy.Add.make_args(den) if t.as_coeff_Mul()[0] < 0]
            entry[label] = {"negative terms": negative[:6], "denominator sign-definite": not den_negative}
            proved &= not negative and not den_negative
        report[name] = entry
    return proved, report


def condition11_exact(lam_M, gains, beta, delta, rho) -> bool:
    return all(v > 0 for v in condition11(lam_M, gains, beta, delta, rho).values())


def condition11_float(s) -> np.ndarray:
    k_I = np.maximum(s["kIR"], s["kIP"])
    return ((np.minimum(s["rho"], s["beta"]) / (s["delta"] ** 2 * s["lam"]) > k_I) & (s["rho"] * s["kFR"] > k_I)
            & (s["beta"] * s["kFP"] > k_I) & (s["kDP"] > s["rho"] * s["lam"]) & (s["kDR"] > 2 * s["beta"] * s["lam"]))


def _rational_quaternion(q):
    """An exactly unit rational quaternion near q (stereographic coordinates t = ε/(1 + η) rounded)."""
    q = np.asarray(q, float)
    if q[0] < 0:
        q = -q
    t = [Fraction(float(x) / (1 + float(q[0]))).limit_denominator(10**6) for x in q[1:]]
    n2 = sum(x * x for x in t)
    return ((1 - n2) / (1 + n2), *(2 * x / (1 + n2) for x in t))


def _sample(rng, n, satisfy: bool, Lambda):
    """n random (D, G, Π, q̃∞) as floats; Π inside (11) when ``satisfy`` (else (11) violated)."""
    J = np.exp(rng.uniform(-4, 1, (n, 3)))
    m = np.exp(rng.uniform(-2, 2, n))
    qR = from_axis_angle(rng.normal(size=(n, 3)), rng.uniform(0, np.pi, n))
    R = rotation(qR)
    D = np.zeros((n, 6, 6))
    D[:, :3, :3] = R @ (J[:, :, None] * np.swapaxes(R, 1, 2))
    D[:, 3:, 3:] = m[:, None, None] * np.eye(3)
    lam = np.maximum(J.max(1), m)
    q = from_axis_angle(rng.normal(size=(n, 3)), rng.uniform(0, np.pi * 0.999, n))
    E = q[:, 0, None, None] * np.eye(3) - skew(q[:, 1:])
    k = np.exp(rng.uniform(-3, 4, (n, 4)))
    kD = np.exp(rng.uniform(-3, 5, (n, 2)))
    if satisfy:
        rho = rng.uniform(0, 1, n) * kD[:, 1] / lam
        beta = rng.uniform(0, 1, n) * kD[:, 0] / (2 * lam)
    else:
        rho, beta = np.exp(rng.uniform(-3, 3, (2, n)))
    delta = np.exp(rng.uniform(-4, 2, n))
    gamma = np.exp(rng.uniform(-4, 3, n))
    bound = np.minimum.reduce([np.minimum(rho, beta) / (delta ** 2 * lam), rho * k[:, 2], beta * k[:, 3]])
    kI = rng.uniform(0, 1, (n, 2)) * bound[:, None] if satisfy else np.exp(rng.uniform(-3, 3, (n, 2)))
    return dict(D=D, lam=lam, E=E, kDR=kD[:, 0], kDP=kD[:, 1], kPR=k[:, 0], kPP=k[:, 1], kFR=k[:, 2], kFP=k[:, 3],
                kIR=kI[:, 0], kIP=kI[:, 1], beta=beta, rho=rho, delta=delta, gamma=gamma, J=J, m=m, qR=qR, q=q)


def _P_batch(s, Lambda):
    n = len(s["beta"])
    KI = np.concatenate([np.repeat(s["kIR"][:, None], 3, 1), np.repeat(s["kIP"][:, None], 3, 1)], 1)
    KF = np.concatenate([np.repeat(s["kFR"][:, None], 3, 1), np.repeat(s["kFP"][:, None], 3, 1)], 1)
    lam_R, lam_P = (s["rho"], s["beta"]) if Lambda == "printed" else (s["beta"], s["rho"])
    lam = np.concatenate([np.repeat(lam_R[:, None], 3, 1), np.repeat(lam_P[:, None], 3, 1)], 1)
    P = np.zeros((n, 24, 24))
    D = s["D"]
    P[:, 0:6, 0:6] = 2 * D
    P[:, 0:6, 6:9] = s["beta"][:, None, None] * D[:, :, 0:3] @ s["E"]
    P[:, 0:6, 9:12] = -s["rho"][:, None, None] * D[:, :, 3:6]
    P[:, 0:6, 12:18] = -s["delta"][:, None, None] * D * KI[:, None, :]
    c = 2 * s["kPR"] + s["beta"] * s["kDR"]
    P[:, 6:9, 6:9] = 2 * c[:, None, None] * np.eye(3)
    P[:, 9:12, 9:12] = (2 * s["kPP"] + s["rho"] * s["kDP"])[:, None, None] * np.eye(3)
    idx = np.arange(6)
    P[:, 12 + idx, 12 + idx] = 2 * lam * KI
    P[:, 12 + idx, 18 + idx] = -s["gamma"][:, None] * KI
    P[:, 18 + idx, 18 + idx] = s["gamma"][:, None] ** 2 * KF
    return np.triu(P) + np.swapaxes(np.triu(P, 1), 1, 2)


def _exact_witness(s, k, Lambda):
    """Round sample k to rationals, re-check (11) and P ⊁ 0 exactly; None if rounding lost either."""
    f = lambda x: Fraction(float(x)).limit_denominator(10**6)  # noqa: E731
    q_rot = _rational_quaternion(s["qR"][k])
    q_t = _rational_quaternion(s["q"][k])
    body = RigidBody(tuple(f(x) for x in s["J"][k]), f(s["m"][k]))
    gains = PfpGains(*(f(s[n][k]) for n in ("kDR", "kDP", "kPR", "kPP", "kFR", "kFP", "kIR", "kIP")))
    loop = PfpLoop(body, Environment("E1"), q_t, (0, 0, 0), (0,) * 6, gains, (1, 0, 0, 0), (0, 0, 0))
    beta, rho, delta, gamma = (f(s[n][k]) for n in ("beta", "rho", "delta", "gamma"))
    if not condition11_exact(body.lambda_max, gains, beta, delta, rho):
        return None

    D = body.sym_inertia(sym_rotation([rat(v) for v in q_rot]))
    P = sym_P(loop, printed_params(beta, gamma, delta, rho, Lambda), D)
    holds, cert = positive_definite_certificate([[Fraction(int(x.p), int(x.q)) for x in row] for row in P.tolist()])
    if holds:
        return None
    return {"J_b": [str(x) for x in body.J_b], "m": str(body.m), "R(q)": [str(v) for v in q_rot],
            "q̃∞": [str(v) for v in q_t], "gains": [str(v) for v in gains.as_tuple()],
            "Π": {"beta": str(beta), "gamma": str(gamma), "delta": str(delta), "rho": str(rho)},
            "(11) holds exactly": True, "xᵀPx": cert["value"], "x": cert["x"]}


def condition11_implies_P(Lambda: str, samples: int = 20000):
    @timed
    def check(ctx) -> Result:
        proved, chain = _schur_chain(Lambda)
        rng = np.random.default_rng(ctx.tolerances.seed)
        s = _sample(rng, samples, True, Lambda)
        lmin = np.linalg.eigvalsh(_P_batch(s, Lambda))[:, 0]
        bad = np.flatnonzero(lmin <= 0)
        violated = _sample(rng, samples, False, Lambda)
        lmin_v = np.linalg.eigvalsh(_P_batch(violated, Lambda))[:, 0]
        outside = ~condition11_float(violated)
        necessity = {"samples with (11) violated": int(outside.sum()),
                     "of which P ≻ 0 (float eigenvalues)": int(((lmin_v > 0) & outside).sum())}
        details = {"Λ": Lambda, "Schur chain": chain, "samples with (11)": samples,
                   "samples with λmin(P) ≤ 0": int(bad.size), "min λmin(P) (float)": float(lmin.min()),
                   "necessity": necessity}
        witness = None
        for k in bad[:20]:
            witness = _exact_witness(s, k, Lambda)
            if witness:
                break
        if witness:
            return Result(Verdict.REFUTED, "EXACT + SIM", f"Λ = {Lambda}: (11) holds and P is not positive definite "
                          f"({bad.size} of {samples} samples; the witness re-checked exactly in rationals)",
                          witness=witness, details=details)
        if proved:
            return Result(Verdict.PROVED, "EXACT (Schur chain, polynomial positivity) + SIM",
                          f"Λ = {Lambda}: (11) ⇒ P ≻ 0 for every D ⪯ λ_MI, ‖E‖ ≤ 1, γ ≠ 0 (symbolic Schur chain; "
                          f"no counterexample in {samples} samples). (11) is not necessary: "
                          f"{necessity['of which P ≻ 0 (float eigenvalues)']} of {necessity['samples with (11) violated']}"
                          " samples outside (11) have P ≻ 0", details=details)
        return Result(Verdict.INCONCLUSIVE if not bad.size else Verdict.HOLDS_NUMERICALLY, "SIM",
                      f"Λ = {Lambda}: the Schur chain did not close; {bad.size} sampled failures could not be "
                      "re-checked exactly" if bad.size else f"Λ = {Lambda}: no counterexample in {samples} samples "
                      "(sampled; the Schur chain did not close)", details=details)
    return check


# ------------------------------------------------------------------------------------------------ O13


@timed
def condition11_satisfiable(ctx) -> Result:
    loop = ctx.loop
    lam = loop.body.lambda_max
    out = satisfiability(lam, loop.gains)
    details = {"λ_M": lam, "ρ interval (max k_I/k_FR, k_DP/λ_M)": out["ρ interval"],
               "β interval (max k_I/k_FP, k_DR/(2λ_M))": out["β interval"], "margins": out["margins"]}
    if out["satisfiable"]:
        pi = out["Π"]
        margins = condition11(lam, loop.gains, pi["beta"], pi["delta"], pi["rho"])
        details["Π found"] = pi
        details["(11) margins at Π"] = margins
        return Result(Verdict.PROVED, "EXACT", f"(11) is satisfiable: e.g. β = {pi['beta']}, ρ = {pi['rho']}, "
                      f"δ = {pi['delta']} (any γ > 0); smallest margin {float(min(margins.values())):.4g}",
                      margin=min(out["margins"].values()), details=details)
    conflicts = [k for k, v in out["margins"].items() if v <= 0]
    return Result(Verdict.REFUTED, "EXACT", "(11) cannot hold for any Π > 0: " + "; ".join(
        f"{k} = {float(out['margins'][k]):.4g} ≤ 0" for k in conflicts), margin=min(out["margins"].values()),
        witness={"conflicting inequalities": conflicts}, details=details)


# ------------------------------------------------------------------------------------------------ O14


def direct_positivity(space: str):
    @timed
    def check(ctx) -> Result:
        loop, setting = ctx.loop, ctx.setting
        c = setting.constants
        P = sym_P(loop, setting.params)
        if space == "M":
            P = cached_exact(loop)["B0"].T * P * cached_exact(loop)["B0"]
        Q = [[Fraction(int(x.p), int(x.q)) for x in row] for row in P.tolist()]
        holds, cert = positive_definite_certificate(Q, label=f"P ({space})")
        lmin = float(np.linalg.eigvalsh(np.array(Q, float)).min())
        margins = condition11(loop.body.lambda_max, loop.gains, c["beta"], c["delta"], c["rho"])
        in11 = all(v > 0 for v in margins.values())
        details = {"λmin (float)": lmin, "(11) at Π": {k: float(v) for k, v in margins.items()}, "(11) holds": in11,
                   "D": "D(R∞); eigenvalues of D do not depend on R"}
        if space == "R24":
            rng = np.random.default_rng(ctx.tolerances.seed)
            R = rotation(from_axis_angle(rng.normal(size=(2000, 3)), rng.uniform(0, np.pi, 2000)))
            lm = np.linalg.eigvalsh(numeric_P(loop, setting.params, loop.body.inertia(R)))[:, 0]
            details["min λmin(P(D(R))) over 2000 sampled R (float, sampled)"] = float(lm.min())
        where = "R²⁴" if space == "R24" else "M (B0ᵀPB0)"
        note = " — while (11) fails" if holds and not in11 else ""
        if holds:
            return Result(Verdict.PROVED, "EXACT (rational LDLᵀ)", f"P ≻ 0 on {where} for Π = "
                          f"{ {k: str(v) for k, v in c.items()} }, Λ {setting.Lambda}{note}; λmin ≈ {lmin:.4g}",
                          margin=lmin, certificates=[cert], details=details)
        return Result(Verdict.REFUTED, "EXACT (rational LDLᵀ)", f"P is not positive definite on {where}: xᵀPx = "
                      f"{float(Fraction(cert['value'])):.4g} ≤ 0", margin=lmin,
                      witness={"x": cert["x"], "xᵀPx": cert["value"]}, details=details)
    return check


# ------------------------------------------------------------------------------------------------ O14-SO3


def orientation_cover(loop, params, *, on_M: bool, tolerances, progress=None):
    """Certify λmin(P(D(R))) ≥ level for every orientation R: the rotational block J_s = RJ_bRᵀ of D is the only
    configuration dependence of P, and ZYX Euler angles (ψ, θ, φ) ∈ [−π, π] × [−π/2, π/2] × [−π, π] reach every R,
    so a matrix cover of that 3-box (region engine: eigenvalues at cell centres plus Weyl's bound) covers SO(3)."""

    phi, theta, psi = sympy.symbols("phi theta psi", real=True)
    c, s = sympy.cos, sympy.sin
    Rz = sympy.Matrix([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
    Ry = sympy.Matrix([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
    Rx = sympy.Matrix([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
    D = loop.body.sym_inertia(Rz * Ry * Rx)
    P = sym_P(loop, params, D)
    P0 = sym_P(loop, params)
    if on_M:
        B0 = cached_exact(loop)["B0"]
        P, P0 = B0.T * P * B0, B0.T * P0 * B0
    centre = float(np.linalg.eigvalsh(np.array(P0.tolist(), float)).min())
    level = sympy.Rational(Fraction(max(centre, 0) / 4).limit_denominator(10**6)) if centre > 0 else sympy.Rational(1, 10**6)
    box = Box.of({psi: (-sympy.pi, sympy.pi), theta: (-sympy.pi / 2, sympy.pi / 2), phi: (-sympy.pi, sympy.pi)})
    return certify_matrix_lower_bound(P, box, level, tolerances=tolerances, progress=progress), level, centre


def positivity_all_orientations(ctx) -> Result:
    """P(D(R)) ≻ 0 for every R: by LOGIC from O12-printed when the gain set's Π meets (11) exactly (the Schur chain
    holds for every D ⪯ λ_MI, and every D(R) is one); otherwise by a budgeted orientation cover."""
    started = time.perf_counter()
    loop, setting = ctx.loop, ctx.setting
    c = setting.constants
    margins = condition11(loop.body.lambda_max, loop.gains, c["beta"], c["delta"], c["rho"])
    o12 = ctx.results.get("O12-printed")
    # the chain eliminates w̃ through γ²K_F, so it needs γ ≠ 0 (with γ = 0 the w̃ block of P is zero)
    if setting.Lambda == "printed" and c["gamma"] != 0 and all(v > 0 for v in margins.values()) and o12 is not None \
            and o12.verdict is Verdict.PROVED:
        result = Result(Verdict.PROVED, "LOGIC + EXACT", "P(D(R)) ≻ 0 for every orientation R: the gain set's Π meets "
                        f"(11) exactly (smallest margin {float(min(margins.values())):.4g}) and O12-printed proves "
                        "(11) ⇒ P ≻ 0 for every D ⪯ λ_MI, which every D(R) is",
                        margin=min(margins.values()), caused_by=(), details={"(11) margins": margins,
                                                                              "rests on": ["O12-printed"]})
        result.seconds = time.perf_counter() - started
        return result
    outcome, level, centre = orientation_cover(loop, setting.params, on_M=False,
                                               tolerances=ctx.tolerances.with_(region_max_cells=20000),
                                               progress=ctx.progress)
    details = {"cover": outcome.stats.to_dict() if hasattr(outcome.stats, "to_dict") else str(outcome.stats),
               "level": str(level), "λmin(P) at R∞ (float)": centre,
               "region": "all of SO(3): ZYX Euler angles (ψ, θ, φ) ∈ [−π, π] × [−π/2, π/2] × [−π, π]"}
    if outcome.status == "proved":
        result = Result(Verdict.PROVED, "REGION (matrix cover, Weyl)", f"P(D(R)) ⪰ {float(level):.4g}·I for every "
                        f"orientation R (certified cover of SO(3) by Euler-angle cells; inf λmin ≥ "
                        f"{outcome.certified_lower:.4g})", margin=outcome.certified_lower, details=details)
    elif outcome.status == "refuted":
        result = Result(Verdict.REFUTED, "REGION (matrix cover) + high-precision re-evaluation",
                        f"P(D(R)) is not ⪰ {float(level):.3g}·I at some orientation (Rayleigh quotient "
                        f"{float(outcome.witness_value):.4g} at the witness, 50 digits)",
                        witness={"(ψ, θ, φ)": outcome.witness_point, "x": outcome.witness_vector,
                                 "xᵀPx/xᵀx": float(outcome.witness_value)}, details=details)
    else:
        result = Result(Verdict.INCONCLUSIVE, "REGION", "(11) does not hold at the gain set's Π, and the orientation "
                        "cover (Weyl bound with the Frobenius norm of the 24×24 radius) stayed undecided within "
                        "20 000 cells", details=details)
    result.seconds = time.perf_counter() - started
    return result
