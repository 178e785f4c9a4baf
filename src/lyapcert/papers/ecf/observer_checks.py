"""Checks of Theorem 1 for paper 000's example (O6–O18): the observer's
structure against (10)–(12), Assumption 1, the error dynamics and condition (2)
as exact and LMI problems with their structural constraints."""

from __future__ import annotations

from fractions import Fraction

import sympy

from lyapcert.exact.factoring import factor

from lyapcert.core.errors import ModelError
from lyapcert.papers.ecf.example import GAIN_SIGNS, S, ObserverReading, example_reduction, printed_controller, printed_observer
from lyapcert.papers.ecf.observer import CBAR, assumption1, condition2_matrix, error_dynamics, loop_coefficients, theorem1_observer
from lyapcert.exact.hurwitz import hurwitz_verdict
from lyapcert.exact.identities import canonical_srepr, check_zero
from lyapcert.certify.observer_lmi import max_decay_certificate, observer_certificate, pointwise_hurwitz
from lyapcert.exact.rational import to_fraction
from lyapcert.core.results import Result, Verdict
from lyapcert.papers.ecf.simulation import reference_range

__all__ = ["structured", "output_map", "observer_instance", "controller_rows", "u1_cancellation", "assumption_1_1",
           "assumption_1_2", "error_factorisation", "condition2_global", "condition2_box", "refined_certificate",
           "decay_rate", "force_estimate", "loop_condition", "box_vertices", "refined_vertices"]


def structured(P):
    """P2C̄ᵀC̄ = 0 ⇔ P e1 ∥ C̄ᵀ (n − m = 1): one linear equation in P."""
    return [P[0, 0] * CBAR[0, 1] - P[1, 0] * CBAR[0, 0]]


def _structure(ctx):
    return structured if ctx.gains["variants.P_struct"] == "structured" else None


def output_map(ctx) -> Result:
    """O6: C̄ = [0 2]·(46) restricted to [ẋ2; x2] is [2 2], and C̄e = 2s."""
    y = sympy.Matrix([[1, 1, 0], [0, 1, 1]]) * sympy.Matrix([S.x2 ** 2, S.x2, S.v])
    ybar = (sympy.Matrix([[0, 2]]) * y)[0, 0]
    C = sympy.Matrix([[sympy.diff(ybar, S.v), sympy.diff(ybar, S.x2)]])
    nonlinear = sympy.expand(ybar - C[0] * S.v - C[1] * S.x2)
    Ce = (C * sympy.Matrix([S.v - S.vh, S.x2 - S.xh]))[0, 0]
    ok = C == CBAR and nonlinear == 0 and sympy.expand(Ce - 2 * S.s) == 0
    return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT (sympy)",
                  f"ȳ = {ybar}: C̄ = {C.tolist()}, C̄e − 2s = {sympy.expand(Ce - 2 * S.s)}", value={"Cbar": C.tolist()})


def observer_instance(ctx) -> Result:
    """O7: (10)–(12) instantiated for each accepted reduction and inj12 reading, row by row against (48)–(50)."""
    printed = printed_observer(ctx.g)
    P1C = sympy.Symbol("P1Cbar_t", real=True)
    parts, all_equal = {}, True
    for c, i in (tuple(p) for p in ctx.result("O1").value["accepted"]):
        red = example_reduction(c, i)
        for inj in ("printed", "with-H"):
            derived = theorem1_observer(red, ctx.g, inj, P1C)
            rows = {}
            for key in ("xhat2_dot", "vhat_dot", "lambdahat"):
                lhs, rhs = sympy.expand(derived[key]), sympy.expand(printed[key])
                diff = sympy.expand(lhs - rhs)
                rows[key] = {"difference": str(diff), "coefficient of s (derived)": str(factor(
                    sympy.diff(lhs, S.x2))), "coefficient of s (printed)": str(factor(sympy.diff(rhs, S.x2)))}
                all_equal = all_equal and diff == 0
            h_term = sympy.expand(derived["vhat_dot"]).coeff(S.abs_u)
            rows["H-term of (49) produced"] = inj == "with-H" and h_term != 0
            rows["matches (49) iff"] = str(sympy.solve(sympy.expand(derived["vhat_dot"] - printed["vhat_dot"]), P1C)) \
                if P1C in sympy.expand(derived["vhat_dot"] - printed["vhat_dot"]).free_symbols else "—"
            parts[f"{c}/{i}, inj12={inj}"] = rows
    return Result(Verdict.PROVED if all_equal else Verdict.REFUTED, "EXACT (sympy)",
                  "(48)–(50) are (10)–(12) for the example" if all_equal else
                  "(48)–(50) differ from (10)–(12) instantiated for the example (see the coefficients of s)",
                  witness=None if all_equal else {"rows": parts}, details={"readings": parts})


def controller_rows(cubic: str):
    def check(ctx) -> Result:
        reading = ObserverReading(u2_cubic=cubic)
        printed = printed_controller(ctx.g, reading)
        parts, ok = {}, True
        for c, i in (tuple(p) for p in ctx.result("O1").value["accepted"]):
            red = example_reduction(c, i)
            u, _ = red.computed_torque([S.xh], [S.vh], [S.lamhat], [S.x2d], [S.v2d], [S.a2d], [S.lamd], ctx.g.Gv,
                                       ctx.g.Gd, ctx.g.Gf)
            u2_printed = printed["u2"].subs(S.u1, printed["u1"])
            residual = sympy.Matrix([u[0] - printed["u1"], u[1] - u2_printed]).applyfunc(sympy.expand)
            equal = check_zero(residual, tolerances=ctx.tolerances).status == "proved"
            parts[f"{c}/{i}"] = {"residual u1": str(residual[0]), "residual u2": str(residual[1]), "equal": equal}
            ok = ok and equal
        return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT (sympy)",
                      f"(51)–(52) with the {cubic} cubic ({reading.cubic}v̂³) " + ("equal" if ok else "differ from")
                      + " (22) solved for u", details={"readings": parts},
                      witness=None if ok else {"residuals": parts})
    return check


def u1_cancellation(ctx) -> Result:
    """O9: under (51)–(52), does u1 cancel from d/dt v̂ and from ẍ2?"""
    obs, ctl = printed_observer(ctx.g, ctx.reading), printed_controller(ctx.g, ctx.reading)
    vh_dot = sympy.expand(obs["vhat_dot"].subs(S.u2, ctl["u2"]))
    acc = sympy.expand((-sympy.Rational(1, 100) * S.v ** 3 - S.x2 + sympy.Rational(2, 100) * S.x2 * S.u1
                        + sympy.Rational(1, 100) * S.u2).subs(S.u2, ctl["u2"]))
    parts = {"d/dt v̂: coefficient of u1": str(factor(sympy.diff(vh_dot, S.u1))),
             "d/dt v̂: coefficient of |u1|": str(factor(sympy.diff(vh_dot, S.abs_u))),
             "ẍ2: coefficient of u1": str(factor(sympy.diff(acc, S.u1)))}
    cancels = sympy.diff(vh_dot, S.u1) == 0 and sympy.diff(vh_dot, S.abs_u) == 0 and sympy.diff(acc, S.u1) == 0
    return Result(Verdict.PROVED if cancels else Verdict.REFUTED, "EXACT (sympy)",
                  "u1 cancels from both" if cancels else
                  "u1 does not cancel: ẍ2 keeps 0.02(x2 − x̂2)u1 and d/dt v̂ keeps 4Hs|u1|", details=parts,
                  witness=None if cancels else parts)


def assumption_1_1(ctx) -> Result:
    """O11: the constraint P2C̄ᵀC̄ = 0 and R_i for every admissible P."""
    a1 = assumption1(ctx.model)
    ok = a1["second_row_zero"] == 0 and all(r["identity_residual"] == sympy.zeros(2, 1) for r in a1["R"])
    return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT (sympy)",
                  f"P⁻¹ = {a1['Pinv'].tolist()} (P2C̄ᵀ = 0 ⇔ {a1['structure']}), R_i = "
                  f"{[str(r['R']) for r in a1['R']]}, det P⁻¹ = {a1['admissible']['det']} > 0 needs pinv_a > pinv_c",
                  value={"R": [str(r["R"]) for r in a1["R"]], "structure": str(a1["structure"])})


def assumption_1_2(ctx) -> Result:
    """O12: ∇R_i = L_iC̄ over every admissible P; refuted by the component that cannot be matched."""
    a1 = assumption1(ctx.model)
    parts, failing = {}, None
    for k, r in enumerate(a1["R"], start=1):
        parts[f"R{k}"] = {"∇R": str(r["grad"].tolist()), "L forced by ∂/∂ẋ2": str(r["L"]),
                          "unmatched ∂/∂x2 component": str(r["unmatched"])}
        if r["unmatched"] != 0 and failing is None:
            failing = {"R": f"R{k}", "component": "∂R/∂x2 − L·C̄2", "value": str(r["unmatched"]),
                       "why nonzero for every admissible P": "it is a nonzero constant over (pinv_a − pinv_c), "
                       "and P⁻¹ ≻ 0 with P2C̄ᵀ = 0 forces pinv_a > pinv_c"}
    if failing:
        return Result(Verdict.REFUTED, "EXACT (sympy)", f"∇{failing['R']} = L·C̄ has no solution for any admissible "
                      f"P: {failing['component']} = {failing['value']} ≠ 0", witness=failing, details=parts)
    H_bound = max((abs(sympy.nsimplify(r["L"])) for r in a1["R"]), default=0)
    return Result(Verdict.PROVED, "EXACT (sympy)", f"solvable with ‖L_i‖ ≤ {H_bound}", details=parts)


def error_factorisation(ctx) -> Result:
    """O13: ė = M(w̄, u1, |u1|)e exactly, M affine in (w̄, u1, |u1|), w̄ ∈ [0, max(ẋ2², v̂²)], u2 absent."""
    ed = error_dynamics(ctx.g, ctx.reading)
    M = ed["M"]
    affine = all(sympy.diff(e, var, 2) == 0 for e in M for var in (S.w, S.u1, S.abs_u)) and not (
        set().union(*(e.free_symbols for e in M)) - {S.w, S.u1, S.abs_u})
    u2_free = all(sympy.diff(e, S.u2) == 0 for e in ed["edot"])
    m = sympy.Symbol("m", nonnegative=True)
    # 3w̄ = (ẋ2 + v̂/2)² + 3v̂²/4 ≥ 0 and 3 max(ẋ2², v̂²) − 3w̄ ≥ 0 (ẋ2v̂ ≤ max(ẋ2², v̂²))
    sos = sympy.expand(3 * ed["wbar"] - ((S.v + S.vh / 2) ** 2 + 3 * S.vh ** 2 / 4))
    exact = ed["exact_residual"] == sympy.zeros(2, 1) and ed["remainder"] == sympy.zeros(2, 1)
    ok = exact and affine and u2_free and sos == 0
    return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT (sympy)",
                  f"ė = M e with M = {M.tolist()}, w̄ = (ẋ2² + ẋ2v̂ + v̂²)/3", value={"M": str(M.tolist())},
                  details={"exact residual": str(ed["exact_residual"].T.tolist()), "affine": affine,
                           "u2 cancels": u2_free, "3w̄ − SOS": str(sos), "m": str(m)},
                  certificates=[{"type": "symbolic-identity", "label": "ė − M(w̄, u1, |u1|)e ≡ 0", "claim": "expression == 0",
                                 "expression": canonical_srepr(ed["edot"] - M.subs(S.w, ed["wbar"])
                                                           * sympy.Matrix([S.v - S.vh, S.x2 - S.xh]))}] if ok else [])


def _cert_details(cert):
    return cert.to_dict() if cert is not None else None


def condition2_global(structure_name: str):
    """O14: condition (2) on all of R², printed input reading: pointwise Hurwitz, then the recession LMI."""

    def check(ctx) -> Result:
        parts, verdicts, witness, certificates = {}, {}, None, []
        for sign in GAIN_SIGNS:
            c2 = condition2_matrix(ctx.model, ctx.g, sign)
            if not c2["affine_in_w"]:
                raise ModelError("A(X) is not affine in w = ẋ2²; the recession reduction does not apply")
            hw = pointwise_hurwitz(c2["A_w"], S.w)
            entry = {"A(w)": str(c2["A_w"].tolist()), "trace": str(hw["trace_poly"]), "det": str(hw["det_poly"])}
            if not hw["holds"]:
                wv = hw["witness_w"]
                point = {"w = ẋ2²": str(wv), "ẋ2": str(sympy.sqrt(wv)), "A": str(c2["A_w"].subs(S.w, wv).tolist()),
                         "trace": str(hw["trace"]), "det": str(hw["det"]),
                         "routh": hurwitz_verdict(c2["A_w"].subs(S.w, wv)) if wv.is_Rational else None}
                entry["not Hurwitz at"] = point
                verdicts[sign] = Verdict.REFUTED
                if sign == "printed":
                    witness = {"kind": "A(X) not Hurwitz, so no P ≻ 0 gives Sym(PA(X)) ≺ 0", **point}
            else:
                cert = observer_certificate([("w = 0", c2["A0"])], [c2["A1"]],
                                            structure=structured if structure_name == "structured" else None,
                                            tolerances=ctx.tolerances)
                entry["lmi"] = _cert_details(cert)
                if cert.feasible:
                    verdicts[sign] = Verdict.PROVED
                    if sign == "printed":
                        certificates.extend(cert.certificates)
                elif cert.structurally_infeasible or cert.certificates:
                    verdicts[sign] = Verdict.REFUTED
                    if sign == "printed":
                        witness = {"kind": "exact infeasibility", "reason": cert.structurally_infeasible or
                                   "rational Farkas certificate", "equalities": cert.equalities}
                        certificates.extend(cert.certificates)
                else:
                    verdicts[sign] = Verdict.INCONCLUSIVE
                    entry["reason"] = f"solver status {cert.status}, no exact infeasibility certificate"
            parts[f"gain_sign={sign}"] = entry
        verdict = verdicts["printed"]
        return Result(verdict, "EXACT + LMI (recession reduction)",
                      f"condition (2) for all (x2, ẋ2), P {structure_name}, printed signs: {verdict.value}; other signs: "
                      + ", ".join(f"{k}={v.value}" for k, v in verdicts.items() if k != "printed"),
                      witness=witness, certificates=certificates, details=parts)

    return check


def box_vertices(ctx, W, sign="printed"):
    c2 = condition2_matrix(ctx.model, ctx.g, sign)
    return [("w = 0", c2["A0"]), (f"w = {W}²", c2["A_w"].subs(S.w, W ** 2))]


def refined_vertices(ctx, W, u_lo, u_hi):
    """Vertices of M(w̄, u1, |u1|) over w̄ ∈ [0, W²] × u1 ∈ [u_lo, u_hi], split at u1 = 0 (fixed sign per piece)."""
    M = error_dynamics(ctx.g, ctx.reading)["M"]
    pieces = [(u_lo, min(u_hi, 0)), (max(u_lo, 0), u_hi)]
    out = []
    for lo, hi in pieces:
        if lo > hi:
            continue
        for u in sorted({lo, hi}):
            for wv in (0, W ** 2):
                out.append((f"w̄ = {wv}, u1 = {u}", M.subs({S.w: wv, S.u1: u, S.abs_u: abs(u)})))
    return out


def _q(x):
    """An exact sympy rational from a Fraction (nsimplify could return an irrational approximation)."""
    x = Fraction(x)
    return sympy.Rational(x.numerator, x.denominator)


def _largest(feasible, lo, hi, iterations=10):
    """Largest x in [lo, hi] with feasible(x) (assumed monotone), by bisection on exact rationals."""
    lo, hi = Fraction(lo), Fraction(hi)
    if feasible(hi):
        return hi
    if not feasible(lo):
        return None
    for _ in range(iterations):
        mid = (lo + hi) / 2
        if feasible(mid):
            lo = mid
        else:
            hi = mid
    return lo


def condition2_box(ctx) -> Result:
    """O15: condition (2) on box(W) by vertex LMIs (printed inputs), the maximal decay, the largest certified W."""
    W = ctx.gains["region.W"]
    structure = _structure(ctx)
    base, best = max_decay_certificate(box_vertices(ctx, W), structure=structure, tolerances=ctx.tolerances)
    largest = _largest(lambda w: observer_certificate(box_vertices(ctx, _q(w)), structure=structure,
                                                      tolerances=ctx.tolerances).feasible, 0, 100)
    details = {"at W": _cert_details(base), "max decay": _cert_details(best),
               "largest certified W in [0, 100] (bisection)": largest}
    if base.feasible:
        return Result(Verdict.PROVED, "LMI (vertex reduction, exact re-check)",
                      f"Sym(PA) ⪯ −2εI on box(W = {W}) with ε = {float(base.epsilon):.4g} (P ⪰ I); decay α* ≥ "
                      f"{float(best.alpha):.4g}; largest certified W ≈ {float(largest) if largest else 0:.4g}",
                      margin=base.epsilon, value={"epsilon": base.epsilon, "alpha": best.alpha, "W_max": largest,
                                                   "P": best.P}, certificates=base.certificates, details=details)
    hw = [(label, hurwitz_verdict(A)) for label, A in box_vertices(ctx, W)]
    bad = next(((label, h) for label, h in hw if h["stable"] is False), None)
    if bad:
        return Result(Verdict.REFUTED, "EXACT (Routh)", f"A at {bad[0]} is not Hurwitz: no P exists",
                      witness={"vertex": bad[0], "charpoly": bad[1]["charpoly"]}, details=details)
    if base.certificates:
        return Result(Verdict.REFUTED, "LMI (Farkas)", "vertex LMIs infeasible, exact Farkas certificate",
                      certificates=base.certificates, details=details)
    return Result(Verdict.INCONCLUSIVE, "LMI", f"no certificate (solver status {base.status})", details=details)


def refined_certificate(ctx) -> Result:
    """O16: the exact error dynamics with the u1 terms, u1 ∈ [−U, U]; intervals of u1 admitting a certificate."""
    W, U = ctx.gains["region.W"], ctx.gains["region.u1_bound"]
    structure = _structure(ctx)
    base, best = max_decay_certificate(refined_vertices(ctx, W, -U, U), structure=structure, tolerances=ctx.tolerances)
    feasible = lambda lo, hi: observer_certificate(refined_vertices(ctx, W, lo, hi), structure=structure,  # noqa: E731
                                                   tolerances=ctx.tolerances).feasible
    upper = _largest(lambda u: feasible(0, _q(u)), 0, 4 * U, 8)
    lower = _largest(lambda u: feasible(-_q(u), 0), 0, 4 * U, 8)
    details = {"at W, U": _cert_details(base), "max decay": _cert_details(best),
               "u1 ∈ [0, U+] certified up to": upper, "u1 ∈ [−U−, 0] certified down to": None if lower is None else -lower}
    if base.feasible:
        return Result(Verdict.PROVED, "LMI (vertex reduction over (w̄, u1), exact re-check)",
                      f"common P on w̄ ∈ [0, {W}²], u1 ∈ [−{U}, {U}]: ε = {float(base.epsilon):.4g}, decay α* ≥ "
                      f"{float(best.alpha):.4g}", margin=base.epsilon,
                      value={"epsilon": base.epsilon, "alpha": best.alpha, "P": best.P, "P_base": base.P},
                      certificates=best.certificates, details=details)
    return Result(Verdict.REFUTED if base.certificates else Verdict.INCONCLUSIVE, "LMI",
                  f"no common certificate on u1 ∈ [−{U}, {U}] (status {base.status})",
                  certificates=base.certificates, details=details,
                  witness={"farkas": True} if base.certificates else None)


def decay_rate(ctx) -> Result:
    """O17: (13) with η = 2ε/λmax(P) (const) follows from the O16 certificate; the printed state-dependent η is not
    a constant exponent but is bounded below by the constant one."""
    o16 = ctx.result("O16")
    if o16.verdict is not Verdict.PROVED:
        return Result(Verdict.INCONCLUSIVE, "LOGIC", "O16 has no certificate: (13) is not established",
                      caused_by=("O16",) if o16.verdict is Verdict.REFUTED else ())
    alpha = to_fraction(o16.value["alpha"])
    P = sympy.Matrix(o16.value["P"])
    lam_max_upper = sympy.nsimplify(sympy.ceiling(max(sympy.Matrix(P).eigenvals()).evalf(30) * 10 ** 8)) / 10 ** 8
    return Result(Verdict.PROVED, "LOGIC (from the exact O16 certificate)",
                  f"Sym(PM) ⪯ −α*P with α* = {float(alpha):.4g} gives eᵀPe ≤ e0ᵀPe0·exp(−α*(t − t0)) while the state "
                  "stays in the certified box; with the printed η = 2εeᵀe/eᵀPe the exponent varies along the "
                  "trajectory, and η ≥ 2ε/λmax(P) is the constant that (13) can use",
                  value={"alpha_star": alpha, "eta_const_reading": "2ε/λmax(P)", "lambda_max_P_upper": lam_max_upper},
                  details={"requires": "the trajectory stays in w̄ ≤ W², |u1| ≤ U (O32)"})


def force_estimate(ctx) -> Result:
    """O18: λ̂ − λ exactly in terms of e, ė and the states; what e → 0 alone does not give."""
    obs = printed_observer(ctx.g, ctx.reading)
    lam_true = 2 * S.v ** 2 + 2 * S.x2 * S.a - S.u1  # (43)
    edv = sympy.Symbol("edot_v", real=True)
    diff = sympy.expand(obs["lambdahat"].subs(S.vh_dot, S.a - edv) - lam_true)
    ev, ex = S.v - S.vh, S.x2 - S.xh
    # λ̂ − λ = −2ev(ẋ2 + v̂) − 2ex·ẍ2 − 2x̂2·ė_v − 2x̂2·g3·G3o·s  (x̂2 = x2 − ex)
    claimed = -2 * ev * (S.v + S.vh) - 2 * ex * S.a - 2 * S.xh * edv - 2 * S.xh * ctx.reading.g3_factor * ctx.g.G3o * S.s
    residual = sympy.expand(diff - claimed)
    ok = residual == 0
    return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT (sympy) + LOGIC",
                  "λ̂ − λ = −2e_v(ẋ2 + v̂) − 2e_x ẍ2 − 2x̂2 ė_v − 2x̂2 G3o s: e → 0 alone does not give λ̂ → λ; it also "
                  "needs ė_v → 0 and x̂2·(ė_v, s) → 0, i.e. bounded x̂2, ẍ2 (or exponential decay of e faster than x̂2 "
                  "grows, as on the ramp)", details={"identity residual": str(residual)},
                  value={"extra requirement": "x̂2·ė_v → 0, x̂2·s → 0, ẍ2·e_x → 0"})


def loop_condition(ctx) -> Result:
    """O10 (region part): |κ| = |8GfH x̂2 s/(1 + Gf)| < 1 − 1e-3 on the Theorem-3 region, exactly."""
    loop = loop_coefficients(ctx.g, ctx.reading)
    kappa = factor(loop.kappa)

    horizon, rho = ctx.gains["region.horizon"], ctx.gains["region.rho"]
    rr = reference_range(ctx.reference, horizon)
    sup_ref = max(abs(sympy.nsimplify(v)) for v in rr["x2d"])
    xh_max = sup_ref + 2 * rho  # |x̂2 − x2d| ≤ ‖e1‖ + ‖e‖ < 2ρ on the region
    s_max = sympy.sqrt(2) * rho  # |s| = |C̄e|/2 ≤ √2‖e‖
    ratio = sympy.cancel(kappa / (S.xh * S.s))  # κ = c·x̂2·s with a constant c
    structure_ok = ratio.is_number
    bound = sympy.Abs(ratio) * xh_max * s_max
    ok = structure_ok and bool(bound < 1 - sympy.Rational(1, 1000))
    return Result(Verdict.PROVED if ok else Verdict.INCONCLUSIVE, "EXACT",
                  f"κ = {kappa}; on the region |x̂2| ≤ {xh_max}, |s| ≤ √2ρ: sup|κ| ≤ {sympy.N(bound, 6)} "
                  + ("< 1 − 1e-3: the loop has one root" if ok else "≥ 1 − 1e-3: the bound does not guarantee one root"),
                  margin=float(1 - bound) if ok else None, value={"kappa": str(kappa), "sup_kappa_bound": bound},
                  details={"requirement": "a·u1 − β|u1| = r has exactly one root for every r iff |β| < a; no hypothesis "
                           "of Theorems 1 or 3 bounds x̂2·s, so this is an extra requirement"})

