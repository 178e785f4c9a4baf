"""Obligation checks for observer-based tracking proofs (paper 002, Sec. 3.2).

Each factory returns ``check(ctx) -> Result``. They read, from the context:
``loops`` (reading -> ObserverTracking on the nominal model), ``one_dof``
(reading -> per-joint 1-DOF reductions), ``trajectory``, ``gain_scalars`` and
the results of the constant obligations (O1, O5, O6, O7, O15).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import sympy

from lyapcert.certify.implicit import check_zero_along
from lyapcert.certify.eigen_cover import enclose_largest_eigenvalue
from lyapcert.exact.eigen import lambda_min_bracket
from lyapcert.exact.hurwitz import hurwitz_verdict
from lyapcert.exact.identities import check_zero
from lyapcert.papers.vobcde.conditions import conditions, q_bounds, r0, radius, sign_text
from lyapcert.papers.vobcde.constants import vertex_extremes, trig_features
from lyapcert.papers.vobcde.hdot_checks import inertia_range, one_dof_quadratic
from lyapcert.exact.rational import positive_definite_certificate, to_fraction
from lyapcert.exact.rational_interval import RationalInterval
from lyapcert.core.results import Result, Verdict
from lyapcert.models.trajectory import sup_norm

__all__ = [
    "joint_satisfiability", "realises_43b", "inertia_term_bound", "implications_52_54",
    "condition_margins", "region_nonempty", "q_matrix_positive", "q_bound_claims", "assumption1_on_region",
    "linearised_stability", "sign_interval",
]


def sign_interval(iv: RationalInterval, strict=True) -> Verdict:
    if iv.lo > 0 or (not strict and iv.lo >= 0):
        return Verdict.PROVED
    if iv.hi < 0 or (strict and iv.hi <= 0):
        return Verdict.REFUTED
    return Verdict.INCONCLUSIVE


# -- O17 ------------------------------------------------------------------------------------
def joint_satisfiability(get_loop):
    """(43a)–(43c) as linear equations in the unknowns X = μ(Ḟ − d̂̇) and F."""

    def check(ctx) -> Result:
        o = get_loop(ctx)
        n, g = o.n, o.gains
        X = sympy.Matrix(sympy.symbols(f"X1:{n + 1}"))
        F = sympy.Matrix(sympy.symbols(f"F1:{n + 1}"))
        a = X + g.mu * o.ed - o.w + g.phi.inv() * F
        b = X + g.psi * o.e
        c = X + g.mu * o.ed - o.w + o.ed
        unknowns = list(X) + list(F)
        joint = sympy.linsolve(list(a) + list(b) + list(c), unknowns)
        from_ac = sympy.linsolve(list(a) + list(c), unknowns)
        F_from_ac = None
        if from_ac != sympy.EmptySet:
            sol = dict(zip(unknowns, next(iter(from_ac))))
            F_from_ac = [sympy.simplify(sol[f]) for f in F]
        details = {"solution_of_a_and_c": {"F": [str(f) for f in F_from_ac] if F_from_ac else None},
                   "F_equals_phi_Edot": F_from_ac is not None and all(
                       sympy.simplify(fa - fe) == 0 for fa, fe in zip(F_from_ac, g.phi * o.ed))}
        if joint != sympy.EmptySet:
            return Result(Verdict.PROVED, "EXACT (linsolve over the field of functions)",
                          f"(43a)–(43c) have the common solution {joint}", details=details)
        # b and c fix X twice: their difference must vanish for every state; exhibit a state where it does not
        residual = (g.psi * o.e) - (g.mu * o.ed - o.w + o.ed)
        point = {s: 0 for s in list(o.e) + list(o.ed)} | {o.w[0]: 1} | {s: 0 for s in list(o.w)[1:]}
        value = residual.subs(point)
        return Result(Verdict.REFUTED, "EXACT (linsolve: inconsistent)",
                      "(43a)–(43c) have no common solution for all (E, Ė, q̃̇): (b) and (c) force "
                      "ψE = (μ + I)Ė − q̃̇, which fails e.g. at E = Ė = 0, q̃̇ = e₁; (a) and (c) alone give F = φĖ",
                      witness={"state": {str(k): v for k, v in point.items()},
                               "residual_of_b_minus_c": [str(v) for v in value]}, details=details)

    return check


# -- O18 ------------------------------------------------------------------------------------
def realises_43b(get_loop):
    """Along the loop with F = φĖ and d̂ = p − φq̂̇: does μ(Ḟ − d̂̇) + ψE vanish identically?"""

    def check(ctx) -> Result:
        o = get_loop(ctx)
        g = o.gains
        Fdot = g.phi * sympy.Matrix([o.rate(v) for v in o.ed])
        dhat_dot = sympy.Matrix([o.rate(v) for v in o.eps])  # Ėd = d̂̇ (d constant)
        expr = g.mu * (Fdot - dhat_dot) + g.psi * o.e  # holds the loop's unknowns q̈ and u (Mn q̈ = ..., Mn u = KpE)
        outcome = check_zero_along(expr, o.implicit, tolerances=ctx.tolerances)
        verdict = {"proved": Verdict.PROVED, "refuted": Verdict.REFUTED,
                   "holds-numerically": Verdict.HOLDS_NUMERICALLY}.get(outcome.status, Verdict.INCONCLUSIVE)
        msg = {Verdict.PROVED: f"({o.reading}) (44)–(45) realise (43b) identically",
               Verdict.REFUTED: f"({o.reading}) μ(Ḟ − d̂̇) + ψE ≢ 0 along the closed loop: (44)–(45) do not realise (43b)",
               Verdict.HOLDS_NUMERICALLY: f"({o.reading}) residual zero at every probe",
               Verdict.INCONCLUSIVE: f"({o.reading}) not decided: {outcome.residual}"}[verdict]
        witness = {"entry": outcome.entry, **outcome.witness} if outcome.witness else None
        return Result(verdict, "EXACT (sympy along the closed-loop vector field)", msg, witness=witness,
                      details={"residual": outcome.residual})

    return check


# -- O21 ------------------------------------------------------------------------------------
def _own_arm_extremes(ctx, A) -> dict:
    """inf λmin(A(q)) over an arm's domain by an eigenvalue cover (the vertex reduction is the two-link arm's)."""
    low = enclose_largest_eigenvalue(-A, ctx.arm.domain, tolerances=ctx.tolerances)
    where = {str(s): str(Fraction(float(v))) for s, v in zip(ctx.arm.domain.symbols, low.argmax)}  # where it was bounded
    return {"lambda_min": RationalInterval(Fraction(-low.upper), Fraction(-low.attained)), "argmin": where,
            "certificates": []}


def inertia_term_bound(get_loop, consts_name: str):
    """(47): q̃̇ᵀ(Mn L − Kv)q̃̇ ≥ (Mm Lm − KvM)‖q̃̇‖² for all q, i.e. inf λmin(sym(Mn L) − Kv) ≥ MmLm − KvM;
    plus the φ, ψ terms and the C terms (bounded through their transposes)."""

    def check(ctx) -> Result:
        o = get_loop(ctx)
        g = o.gains
        constants = ctx.result("O7").value[consts_name]
        s = ctx.gain_scalars
        target = constants["Mm"] * s["Lm"] - s["KvM"]
        A = ((o.Mn * g.L + (o.Mn * g.L).T) / 2 - g.Kv).applyfunc(sympy.expand)
        ext = _own_arm_extremes(ctx, A) if ctx.own_arm else vertex_extremes(A, list(o.q), trig_features(o.model))
        inf = ext["lambda_min"]
        o = ctx.structural  # the C-term identities: for an arm of your own, any arm of its structure (O2)
        C, v = o.coriolis, o.qdot_in_errors
        c_terms = ((o.ed.T * C(o.vd) * o.w) + (o.w.T * C(v) * o.ed) - (o.w.T * C(o.w) * o.ed))[0, 0]
        transposed = (o.ed.T * (C(v).T + C(o.vd) - C(o.w).T) * o.w)[0, 0]
        as_printed = (o.ed.T * (C(v) + C(o.vd) - C(o.w)) * o.w)[0, 0]
        c_exact = check_zero(c_terms - transposed, tolerances=ctx.tolerances).status
        c_printed = check_zero(c_terms - as_printed, tolerances=ctx.tolerances).status
        scalar_L = g.L.is_diagonal() and len(set(g.L.diagonal())) == 1
        details = {"inf_lambda_min(sym(Mn L) − Kv)": inf.to_dict(), "MmLm − KvM": target.to_dict(),
                   "L_is_scalar": scalar_L, "C_terms_equal_transposed_form": c_exact,
                   "C_terms_equal_EdotT_T_qtildedot_as_printed": c_printed,
                   "phi_psi_terms": "ĖᵀφĖ ≥ φmin‖Ė‖², EᵀψE ≥ ψm‖E‖² by definition of λmin (symmetric φ, ψ)"}
        note = ("; the C terms of (46) are Ėᵀ(Cn(q,q̇)ᵀ + Cn(q,q̇d) − Cn(q,q̃̇)ᵀ)q̃̇ (transposed), bounded by "
                "the same ‖·‖ sum" + ("" if c_printed == "proved" else ", not ĖᵀTq̃̇ as printed"))
        scalar_Kv = g.Kv.is_diagonal() and len(set(g.Kv.diagonal())) == 1
        if scalar_L and scalar_Kv:
            # λmin(l·Mn − kv·I) = l·λmin(Mn) − kv exactly: the bound holds iff Mm ≤ inf λmin(Mn) (O1)
            inertia = ctx.result("O1").value["Mm"]
            details["structure"] = "L = l·I, Kv = kv·I: reduces to Mm ≤ inf λmin(Mn)"
            margin = (inertia - constants["Mm"]) * s["Lm"]
        else:
            margin = inf - target
        verdict = sign_interval(margin, strict=False)
        if c_exact != "proved":
            verdict = Verdict.INCONCLUSIVE
        if verdict is Verdict.REFUTED and ctx.own_arm:
            return Result(Verdict.REFUTED, "ENCL (eigenvalue cover, Rayleigh quotient at the witness)",
                          f"[{consts_name}] inf λmin(sym(MnL) − Kv) ∈ {inf} < MmLm − KvM ∈ {target}: the bound of (47) "
                          f"fails at q = {ext['argmin']}{note}", margin=margin.hi, value={"inf": inf, "target": target},
                          witness={"configuration": ext["argmin"]}, details=details)
        if verdict is Verdict.REFUTED:
            vertex = ext["argmin"]
            level = target.hi
            holds, cert = positive_definite_certificate(vertex.matrix, level, label="sym(Mn L) − Kv − (MmLm − KvM)I")
            return Result(Verdict.REFUTED, "EXACT (vertex reduction) + exact direction",
                          f"[{consts_name}] inf λmin(sym(MnL) − Kv) ∈ {inf} < MmLm − KvM ∈ {target}: the bound of (47) "
                          f"fails at q = ({', '.join(map(str, vertex.configuration))}){note}",
                          margin=margin.hi, value={"inf": inf, "target": target},
                          witness={"configuration": [str(c) for c in vertex.configuration], "direction": cert.get("x")},
                          certificates=[cert], details=details)
        return Result(verdict, "EXACT (vertex reduction, identities)",
                      f"[{consts_name}] inf λmin(sym(MnL) − Kv) ∈ {inf} vs MmLm − KvM ∈ {target}{note}",
                      margin=margin.lo, value={"inf": inf, "target": target}, certificates=ext["certificates"],
                      details=details)

    return check


# -- O24 ------------------------------------------------------------------------------------
def implications_52_54():
    """(52) Kvm > Cm²(2Vm + b)²/(2κ); (53) Kvm > (9/2)(CmVm)²/κ; (54) condition 1; (65) b < r̄."""

    def check(ctx) -> Result:
        Kvm, Cm, Vm, kappa, b, Mm, Lm, KvM = sympy.symbols("Kvm Cm Vm kappa b Mm Lm KvM", positive=True)
        rhs52 = Cm**2 * (2 * Vm + b) ** 2 / (2 * kappa)
        rhs53 = sympy.Rational(9, 2) * (Cm * Vm) ** 2 / kappa
        facts = {
            "(53) is (52) at ‖q̃̇‖ = Vm": check_zero(rhs52.subs(b, Vm) - rhs53).status,
            # (54): Lm > ((9/2)(CmVm)²/Kvm + KvM)/Mm  ⇔  Kvm·(MmLm − KvM) > (9/2)(CmVm)²  ⇔ (53), κ = MmLm − KvM > 0
            "(54) ⇔ (53) given κ > 0": check_zero(
                (Mm * Lm - (sympy.Rational(9, 2) * (Cm * Vm) ** 2 / Kvm + KvM)) * Kvm
                - (Kvm * (Mm * Lm - KvM) - sympy.Rational(9, 2) * (Cm * Vm) ** 2)).status,
            "(52) is increasing in ‖q̃̇‖, so (53) ∧ ‖q̃̇‖ ≤ Vm ⇒ (52)": check_zero(
                sympy.diff(rhs52, b) - Cm**2 * (2 * Vm + b) / kappa).status,
            "(65) ⇒ (52): at ‖q̃̇‖ = r̄ = √(2Kvmκ)/Cm − 2Vm the two sides of (52) are equal": check_zero(
                rhs52.subs(b, sympy.sqrt(2 * Kvm * kappa) / Cm - 2 * Vm) - Kvm).status,
        }
        # (52) ⇒ (53) fails: exact counterexample, ‖q̃̇‖ = 0 < Vm
        point = {Kvm: 3, Cm: 1, Vm: 1, kappa: 1, b: 0}
        holds52 = bool(Kvm.subs(point) > rhs52.subs(point))
        holds53 = bool(Kvm.subs(point) > rhs53.subs(point))
        ok = all(v == "proved" for v in facts.values())
        message = ("'(52), thus (53)' does not follow: (52) at ‖q̃̇‖ = 0 holds while (53) fails "
                   "(Kvm = 3, Cm = Vm = κ = 1). The valid direction is (53) ∧ ‖q̃̇‖ ≤ Vm ⇒ (52), and nothing "
                   "bounds ‖q̃̇‖ by Vm; (65) ⇒ (52) holds, so (55) needs the region (65), not condition 1 alone")
        details = {"facts": facts, "implications": {"(52) ⇒ (53)": "fails (witness)",
                                                    "(53) ∧ ‖q̃̇‖ ≤ Vm ⇒ (52)": "holds",
                                                    "(65) ⇒ (52)": "holds (r̄ > 0)"},
                   "needed_where": {"(55) Ḣ ≤ −δ‖q̃̇‖²": "(52) along the solution, supplied by (65) on B",
                                    "condition 1 (54)": "only guarantees (52) while ‖q̃̇‖ ≤ Vm"}}
        if not ok:
            return Result(Verdict.INCONCLUSIVE, "EXACT, LOGIC", "an auxiliary identity did not reduce", details=details)
        if holds52 and not holds53:
            return Result(Verdict.REFUTED, "EXACT, LOGIC", message,
                          witness={"values": {str(k): v for k, v in point.items()}, "(52)": holds52, "(53)": holds53},
                          details=details)
        raise AssertionError("the counterexample to (52) ⇒ (53) no longer is one")

    return check


# -- O26, O27 -------------------------------------------------------------------------------
def condition_margins(consts_name: str):
    def check(ctx) -> Result:
        constants = ctx.result("O7").value[consts_name]
        margins = conditions(constants, ctx.gain_scalars)
        v1, v2 = sign_interval(margins["condition 1"]), sign_interval(margins["condition 2"])
        verdict = Verdict.REFUTED if Verdict.REFUTED in (v1, v2) else (
            Verdict.PROVED if v1 is v2 is Verdict.PROVED else Verdict.INCONCLUSIVE)
        text = (f"[{consts_name}] condition 1: Lm − RHS ∈ {margins['condition 1']} ({sign_text(margins['condition 1'])}); "
                f"condition 2: Lm − RHS ∈ {margins['condition 2']} ({sign_text(margins['condition 2'])})")
        failed = [name for name, v in (("condition 1", v1), ("condition 2", v2)) if v is Verdict.REFUTED]
        return Result(verdict, "EXACT (rational interval arithmetic on certified constants)", text,
                      margin=min(margins["condition 1"].lo, margins["condition 2"].lo),
                      value={k: v for k, v in margins.items()},
                      witness={"violated": failed, "constants": {k: v.to_dict() for k, v in constants.items()}}
                      if failed else None,
                      details={"constants": {k: v.to_dict() for k, v in constants.items()}})

    return check


def region_report(ctx, consts_name: str) -> dict:
    constants = ctx.result("O7").value[consts_name]
    s = ctx.gain_scalars
    qb = ctx.result("O15").value
    out = {}
    for reading in ("consistent", "literal"):
        for gain in ("Kvm", "KvM"):
            r = radius(constants, s, reading, gain)
            entry = {"kappa": r["kappa"].to_dict(), "rbar": r["rbar"].to_dict() if r["rbar"] else None,
                     "nonempty": r["nonempty"]}
            if r["rbar"] is not None and r["rbar"].sign() == 1:
                entry["r0_exact_q"] = r0(r["rbar"], qb["qm"], qb["qM"]).to_dict()
                entry["r0_claimed_q"] = r0(r["rbar"], qb["claimed_qm"], qb["claimed_qM"]).to_dict()
            out[f"{reading}, {gain} in the root"] = entry
    return out


def region_radius(ctx, consts_name: str):
    """(r̄, r0) under the selected region reading (Kvm in the root, (65)); None if B is empty/undecided."""
    constants = ctx.result("O7").value[consts_name]
    r = radius(constants, ctx.gain_scalars, ctx.variants["region"], "Kvm")
    if r["rbar"] is None or r["rbar"].sign() != 1:
        return None, None
    qb = ctx.result("O15").value
    return r["rbar"], r0(r["rbar"], qb["qm"], qb["qM"])


def region_nonempty(consts_name: str):
    def check(ctx) -> Result:
        table = region_report(ctx, consts_name)
        reading = ctx.variants["region"]
        selected = [table[f"{reading}, {g} in the root"] for g in ("Kvm", "KvM")]
        flags = [e["nonempty"] for e in selected]
        verdict = Verdict.PROVED if all(f is True for f in flags) else (
            Verdict.REFUTED if any(f is False for f in flags) else Verdict.INCONCLUSIVE)
        main = selected[0]
        rb = main["rbar"]
        text = (f"[{consts_name}, {reading}] κ = MmLm − KvM ≈ {main['kappa']['approx']:.6g}, "
                + (f"r̄ ≈ {rb['approx']:.6g}" if rb else "r̄ undefined (κ ≤ 0)")
                + (f", r0 ≈ {main['r0_exact_q']['approx']:.6g} (exact qm, qM), "
                   f"{main['r0_claimed_q']['approx']:.6g} (claimed qm, qM)" if "r0_exact_q" in main else "")
                + ("" if verdict is not Verdict.REFUTED else ": B is empty"))
        return Result(verdict, "EXACT (rational interval arithmetic, outward-rounded roots)", text,
                      margin=rb["lower"] if rb else main["kappa"]["lower"],
                      witness={"rbar": rb, "kappa": main["kappa"]} if verdict is Verdict.REFUTED else None,
                      details={"readings": table})

    return check


# -- O14, O15 -------------------------------------------------------------------------------
def q_matrix_positive(get_gains):
    def check(ctx) -> Result:
        g = get_gains(ctx)
        epsilon = to_fraction(ctx.gains["constants.epsilon"])
        inertia = ctx.result("O1").value
        n = g.Kp.shape[0]
        block = sympy.Matrix(sympy.BlockMatrix([[g.Kp, g.mu], [g.mu, g.mu]]))[:2 * n, :2 * n]
        ok_block, cert_block = positive_definite_certificate(block, epsilon, label="[[Kp, μ], [μ, μ]] − εI")
        ok_39, cert_39 = positive_definite_certificate(g.Kp - g.mu, 0, label="Kp − μ (39)")
        ok_mu, cert_mu = positive_definite_certificate(g.mu, 0, label="μ")
        mn_ok = inertia["Mm"].lo >= epsilon
        block_min = lambda_min_bracket(block, label="block").lower
        parts = {"Mn ⪰ εI (O1)": mn_ok, "block ⪰ εI": ok_block, "(39) Kp ≻ μ": ok_39, "μ ≻ 0": ok_mu}
        certs = [cert_block, cert_39, cert_mu]
        if all(parts.values()):
            return Result(Verdict.PROVED, "EXACT (LDLᵀ)", f"Q ⪰ εI with ε = {epsilon}: every block certified",
                          margin=min(inertia["Mm"].lo, block_min) - epsilon, certificates=certs, details=parts)
        failed = [k for k, v in parts.items() if not v]
        witness = next(({"part": k, "direction": c.get("x"), "value": c.get("value")}
                        for k, c in zip(("block ⪰ εI", "(39) Kp ≻ μ", "μ ≻ 0"), certs) if c["type"] != "ldl-positive-definite"),
                       {"part": "Mn ⪰ εI", "Mm": inertia["Mm"].to_dict()})
        return Result(Verdict.REFUTED, "EXACT (LDLᵀ direction)", f"fails: {', '.join(failed)}", witness=witness,
                      certificates=certs, details=parts)

    return check


def q_bound_claims(get_gains):
    def check(ctx) -> Result:
        g = get_gains(ctx)
        inertia = ctx.result("O1").value
        qb = q_bounds(g, inertia)
        text = (f"exact qm ∈ {qb['qm']}, qM ∈ {qb['qM']}; claimed min{{Mm, Kpm, μm}} ∈ {qb['claimed_qm']}, "
                f"max{{MM, KpM, μM}} ∈ {qb['claimed_qM']} (Mm, MM computed, O1)")
        value = {k: v for k, v in qb.items() if k not in ("block", "certificates")}
        bad_m = qb["claimed_qm"].lo > qb["qm"].hi
        bad_M = qb["claimed_qM"].hi < qb["qM"].lo
        if bad_m or bad_M:
            level = qb["claimed_qM"].hi if bad_M else qb["claimed_qm"].lo
            matrix = qb["block"] if (bad_M and qb["block_max"].lo > qb["claimed_qM"].hi) or (bad_m and qb["block_min"].hi < level) else None
            cert = None
            if matrix is not None:
                if bad_M:
                    _, cert = positive_definite_certificate(sympy.eye(matrix.shape[0]) * sympy.Rational(level.numerator, level.denominator) - matrix, 0, label="qM I − block")
                else:
                    _, cert = positive_definite_certificate(matrix, level, label="block − qm I")
            return Result(Verdict.REFUTED, "EXACT (eigenvalue brackets, LDLᵀ direction)",
                          f"{text}: the claimed {'qM is below λmax(Q)' if bad_M else 'qm is above λmin(Q)'}, so (42) "
                          "does not hold with the claimed values", value=value,
                          witness={"direction": [float(Fraction(v)) for v in cert["x"]] if cert else None,
                                   "quadratic_form": cert.get("value") if cert else None},
                          certificates=[cert] if cert else [], details={"block": str(qb["block"])})
        exact_equal = qb["claimed_qm"] == qb["qm"] and qb["claimed_qM"] == qb["qM"]
        return Result(Verdict.PROVED, "EXACT (eigenvalue brackets)",
                      f"{text}: the claimed values bound λ(Q) {'(equal)' if exact_equal else 'conservatively'}",
                      value=value, certificates=qb["certificates"])

    return check


# -- O28b -----------------------------------------------------------------------------------
def assumption1_on_region(consts_name: str = "paper"):
    """Does ‖q̇‖ ≤ Vm follow on B? Witness: Ė = −s q̇d(t*)/‖q̇d(t*)‖, Ed = φĖ (so ‖y‖ = s < r̄)."""

    def check(ctx) -> Result:
        rbar, _ = region_radius(ctx, consts_name)
        speed = ctx.result("O6").value
        Vm = ctx.result("O7").value[consts_name]["Vm"]
        if rbar is None:
            return Result(Verdict.PROVED, "LOGIC", f"[{consts_name}] B is empty: Assumption 1 on B holds vacuously")
        bound = speed["sup_qdot_d"] + rbar
        if bound.hi <= Vm.lo:
            return Result(Verdict.PROVED, "EXACT", f"[{consts_name}] sup‖q̇d‖ + r̄ ∈ {bound} ≤ Vm: ‖q̇‖ ≤ Vm on B",
                          margin=Vm.lo - bound.hi)
        trajectory = ctx.trajectory
        t_star = Fraction(ctx.result("O6").witness["t"] if ctx.result("O6").witness else
                          ctx.result("O6").details["norm"]["argmax"][0]).limit_denominator(10**6)
        t_exact = sympy.Rational(t_star.numerator, t_star.denominator)
        vd = trajectory.derivative(1).subs(trajectory.time, t_exact)
        s = Fraction(rbar.lo) * Fraction(9, 10)
        s_exact = sympy.Rational(s.numerator, s.denominator)
        vd_norm = sympy.sqrt(sum(v**2 for v in vd))
        qdot = vd + s_exact * vd / vd_norm  # q̇ = q̇d − Ė with Ė = −s q̇d/‖q̇d‖
        speed_sq = sympy.expand(sum(v**2 for v in qdot))
        value = speed_sq.evalf(50)
        vm = Vm.hi
        if value > sympy.Rational(vm.numerator, vm.denominator) ** 2 * (1 + sympy.Rational(1, 10**30)):
            return Result(Verdict.REFUTED, "EXACT (50-digit evaluation at an exact state in B)",
                          f"[{consts_name}] Assumption 1 does not follow on B: at t = {float(t_star):.6g} s, Ė = "
                          f"−{float(s):.4g}·q̇d/‖q̇d‖ (‖y‖ = {float(s):.4g} < r̄ ≈ {rbar.mid:.4g}) gives ‖q̇‖ = "
                          f"{float(sympy.sqrt(value)):.6g} > Vm = {float(vm):g}; it stays a hypothesis on the solution",
                          margin=float(vm) - float(sympy.sqrt(value)),
                          witness={"t": str(t_exact), "Edot": [float((-s_exact * v / vd_norm).evalf(20)) for v in vd],
                                   "Ed": "φĖ (so F − Ed = 0)", "y_norm": str(s_exact),
                                   "qdot_norm": str(sympy.sqrt(value).evalf(20))},
                          details={"sup_qdot_d_plus_rbar": bound.to_dict()})
        return Result(Verdict.INCONCLUSIVE, "EXACT", f"[{consts_name}] no witness at the sampled time")

    return check


# -- O33 ------------------------------------------------------------------------------------
def linearised_stability(reading: str, get_one_dof):
    def check(ctx) -> Result:
        lo, hi = inertia_range(ctx)
        parts, stable_all, worst = {}, True, None
        for i, reduced in enumerate(get_one_dof(ctx)):
            _, A = one_dof_quadratic(reduced)
            m = reduced.Mn[0, 0]
            for value in (lo, hi):
                verdict = hurwitz_verdict(A.subs(m, sympy.Rational(value.numerator, value.denominator)))
                key = f"joint {i + 1}, m = {float(value):.6g}"
                parts[key] = {"stable": verdict["stable"], "max_real_part": verdict["max_real_part"],
                              "eigenvalues": [str(complex(round(e.real, 6), round(e.imag, 6))) for e in verdict["eigenvalues"]],
                              "routh_first_column": verdict["first_column"]}
                if verdict["stable"] is not True:
                    stable_all = False if verdict["stable"] is False else stable_all
                    worst = worst or (key, verdict)
        if stable_all and worst is None:
            return Result(Verdict.PROVED, "EXACT (Routh–Hurwitz in rationals)",
                          f"({reading}) the 1-DOF linear closed loop is exponentially stable at m = Mm and m = MM",
                          details={"cases": parts})
        if worst is not None and worst[1]["stable"] is False:
            return Result(Verdict.REFUTED, "EXACT (Routh–Hurwitz sign change)",
                          f"({reading}) the 1-DOF closed loop is unstable at {worst[0]} "
                          f"(max Re λ = {worst[1]['max_real_part']:.6g})", refutes_conclusion=True,
                          witness={"case": worst[0], "eigenvalues": parts[worst[0]]["eigenvalues"]},
                          details={"cases": parts})
        return Result(Verdict.INCONCLUSIVE, "EXACT", f"({reading}) zero Routh pivot", details={"cases": parts})

    return check


# -- O10 ------------------------------------------------------------------------------------
def known_robot_limit_premises(get_tracking, get_trajectory, get_inertia_premise):
    """Side conditions of the repaired Sec. 3.1 argument: Mn(q) ≻ 0 at every q (``get_inertia_premise``: ctx ->
    (holds, why)), Kp, Kv ≻ 0 and bounded q̇d, q̈d, q⃛d (for all t ≥ 0: the trajectory is periodic, so one period
    suffices). Then V̇ = −ĖᵀKvĖ bounds E, Ė; Ė ∈ L₂ and Ë bounded give Ė → 0 (Barbalat); E⃛ bounded makes Ë
    uniformly continuous, so Ë → 0; (17) then gives KpE → 0. Without Mn ≻ 0, V bounds nothing and the
    argument does not apply, whatever the gains."""

    def check(ctx) -> Result:
        k, trajectory = get_tracking(ctx), get_trajectory(ctx)
        ok_d, why_d = get_inertia_premise(ctx)
        ok_p, cert_p = positive_definite_certificate(k.Kp, 0, label="Kp")
        ok_v, cert_v = positive_definite_certificate(k.Kv, 0, label="Kv")
        bounds = {order: sup_norm(trajectory, order, over_period=True, tolerances=ctx.tolerances)
                  for order in (1, 2, 3)}
        bounded = all(b["certified"] and np.isfinite(b["norm"]["upper"]) for b in bounds.values())
        details = {"gap_in_paper": "'From (17), E → 0' needs lim Ë = 0, which the paper does not show",
                   "repair": "Barbalat on Ė (Ë uniformly continuous because E⃛ is bounded)",
                   "inertia_positive_definite": why_d,
                   "sup_derivatives_over_one_period": {f"order {o}": b["norm"]["upper"] for o, b in bounds.items()}}
        if ok_d and ok_p and ok_v and bounded:
            return Result(Verdict.PROVED, "LOGIC + EXACT (LDLᵀ) + ENCL (q̇d, q̈d, q⃛d bounded over a period)",
                          "Mn(q) ≻ 0 at every q, Kp, Kv ≻ 0 and qd has bounded derivatives up to order 3: the "
                          "repaired argument applies", certificates=[cert_p, cert_v], details=details)
        failed = [name for name, ok in (("Mn(q) ≻ 0 at every q", ok_d), ("Kp ≻ 0", ok_p), ("Kv ≻ 0", ok_v),
                                        ("bounded derivatives", bounded)) if not ok]
        # a gain that is not positive definite is a witness (its LDLᵀ); an Mn not shown positive definite is not
        verdict = Verdict.REFUTED if not (ok_p and ok_v) else Verdict.INCONCLUSIVE
        return Result(verdict, "LOGIC", f"side condition(s) fail: {', '.join(failed)}",
                      witness={"failed": failed} if verdict is Verdict.REFUTED else None,
                      certificates=[cert_p, cert_v], details=details)

    return check
