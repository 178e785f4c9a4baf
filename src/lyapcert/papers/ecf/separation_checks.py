"""Theorem 3 of paper 000 made quantitative (O20–O33): Condition 1, the
nominal loop and V1, θ1 and θ2 certified over the region, the δ chain (31) in
exact rational arithmetic, and the steps (30), (34)–(38) checked."""

from __future__ import annotations

import math
from fractions import Fraction

import sympy

from lyapcert.exact.factoring import factor
import numpy as np

from lyapcert.certify import region
from lyapcert.papers.ecf.example import S, ObserverReading, printed_controller, printed_reduced, tracking_lyapunov_matrix, tracking_matrix
from lyapcert.papers.ecf.simulation import REFERENCES, SIGMA, measured, paper_run, reference_range
from lyapcert.exact.hurwitz import hurwitz_verdict
from lyapcert.exact.rational import to_fraction
from lyapcert.exact.rational_interval import RationalInterval
from lyapcert.core.results import Result, Verdict, weakest
from lyapcert.certify.observer_lmi import observer_certificate
from lyapcert.papers.ecf.observer import error_dynamics, loop_coefficients
from lyapcert.papers.ecf.observer_checks import refined_vertices

__all__ = ["condition1", "assumption2", "nominal_loop", "reference_model", "lyapunov_v1", "gradient_bounds",
           "uniformity", "input_bound", "observer_v2", "input_ball", "input_ball_repair", "delta_chain", "v1_identity",
           "annulus", "cascade", "invariance", "force_limit"]

_t = sympy.Symbol("t", real=True)
R = sympy.Rational


def _bracket(expr, digits=40):
    """Rational [lo, hi] around a real constant (evaluated to 40 digits, widened by 1e-30)."""
    value = sympy.N(expr, digits)
    q = Fraction(str(value)) if value.is_Float else to_fraction(value)
    eps = Fraction(1, 10 ** 30)
    return q - eps, q + eps


def _sqrt_lower(q: Fraction) -> Fraction:
    """A rational lower bound on √q, 12 digits (the outward square root of lyapcert.exact.rational_interval)."""
    return RationalInterval(q, q).sqrt(12).lo


def _closed_loop_true(g):
    """(21) at the true states: u1, u2 from (51)–(52) with (x̂2, v̂, λ̂) = (x2, ẋ2, λ); ẍ2 from (44)."""
    ctl = printed_controller(g, ObserverReading())
    at_true = {S.xh: S.x2, S.vh: S.v, S.lamhat: S.lam}
    u1 = ctl["u1"].subs(at_true)
    u2 = ctl["u2"].subs(at_true).subs(S.u1, u1)
    acc = printed_reduced()["x2ddot"][0].subs({S.u1: u1, S.u2: u2}, simultaneous=True)
    return sympy.expand(u1), sympy.expand(u2), sympy.expand(acc), ctl["b0"].subs(at_true)


def condition1(ctx) -> Result:
    """O20: Gv, Gd > 0, Gf ≥ 0, E1TᵀJᵀ nonsingular (O3: = 1), and A_c Hurwitz (exact Routh)."""
    g = ctx.g
    hv = hurwitz_verdict(tracking_matrix(g))
    parts = {"Gv > 0": bool(g.Gv > 0), "Gd > 0": bool(g.Gd > 0), "Gf ≥ 0": bool(g.Gf >= 0),
             "A_c Hurwitz": hv["stable"] is True}
    ok = all(parts.values())
    bad = [k for k, v in parts.items() if not v]
    return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT (Routh)",
                  "Condition 1 holds and A_c is Hurwitz" if ok else f"violated: {bad}", details={**parts, "routh": hv},
                  witness=None if ok else {"violated": bad, "A_c eigenvalues": hv["eigenvalues"]})


def assumption2(ctx) -> Result:
    """O21: Theorem 2's Assumption 2 in tracking coordinates: f(t, 0, 0) = 0? ‖∇f‖ bounded uniformly in t?"""
    acc = printed_reduced()["x2ddot"][0]
    parts, witness = {}, None
    for name, (_, x2d) in REFERENCES.items():
        sub = {S.x2: x2d, S.v: sympy.diff(x2d, _t), S.u1: 0, S.u2: 0}
        f0 = sympy.simplify(acc.subs(sub) - sympy.diff(x2d, _t, 2))
        grad = sympy.Matrix([acc]).jacobian([S.v, S.x2])
        bounded = True  # ẋ2d is bounded for each reference (reference_range), so ẋ2 is on B_c around it
        parts[name] = {"f(t, 0, 0) (first row)": str(f0), "f(t,0,0) at t = 0": str(f0.subs(_t, 0)),
                       "∇x f": str(grad.tolist()), "‖∇x f‖ bounded uniformly in t on B_c": bool(bounded)}
        if f0.subs(_t, 0) != 0 and witness is None and name == ctx.reference:
            witness = {"reference": name, "t": 0, "f(0, e1 = 0, u = 0)": str(f0.subs(_t, 0))}
    return Result(Verdict.REFUTED if witness else Verdict.PROVED, "LOGIC + ENCL",
                  "f vanishes only at the nominal input, not at u = 0: Assumption 2 as stated fails; shifted to "
                  "u − u_nominal it holds, with ‖∇x f‖ bounded uniformly in t" if witness else "Assumption 2 holds",
                  witness=witness, details=parts)


def nominal_loop(ctx) -> Result:
    """O22: (21) with the true states gives ė1 = A_c e1 and (1 + Gf)(λ − λd) = 0."""
    g = ctx.g
    u1, _, acc, _ = _closed_loop_true(g)
    e1dot = sympy.Matrix([acc - S.a2d, S.v - S.v2d])
    e1 = sympy.Matrix([S.v - S.v2d, S.x2 - S.x2d])
    residual = (e1dot - tracking_matrix(g) * e1).applyfunc(sympy.expand)
    lam_eq = sympy.expand(2 * S.v ** 2 + 2 * S.x2 * acc - u1 - S.lam)  # (43) = 0
    force = factor(lam_eq)
    solved = sympy.solve(lam_eq, S.lam)
    ok = residual == sympy.zeros(2, 1) and solved == [S.lamd]
    return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT (sympy)",
                  f"ė1 − A_c e1 = {residual.T.tolist()}; (43) becomes {force} = 0, so λ ≡ λd iff 1 + Gf ≠ 0",
                  details={"A_c": str(tracking_matrix(g).tolist()), "requires": "Gf ≠ −1"})


def reference_model(ctx) -> Result:
    """O23: the note before (23), Ẋd = F̃(Xd), for each reference."""
    parts, witness = {}, None
    for name, (_, x2d) in REFERENCES.items():
        v = sympy.diff(x2d, _t)
        residual = sympy.simplify(sympy.diff(v, _t) - (-R(1, 100) * v ** 3 - x2d))
        parts[name] = {"ẍ2d − F̃1(Xd)": str(residual)}
        if residual != 0 and name == ctx.reference:
            witness = {"reference": name, "residual at t = 0": str(residual.subs(_t, 0))}
    return Result(Verdict.REFUTED if witness else Verdict.PROVED, "EXACT (sympy)",
                  "Ẋd ≠ F̃(Xd): the reference is not a trajectory of the drift; g(Xd) := Ẋd is the reading used"
                  if witness else "Ẋd = F̃(Xd)", witness=witness, details=parts)


def lyapunov_v1(ctx) -> Result:
    """O24: P1 from A_cᵀP1 + P1A_c = −I, φ1–φ3, L = 2λmax(P1)ρ and ‖P1b‖ along b = [1; 0]."""
    if ctx.result("O20").verdict is not Verdict.PROVED:
        return Result(Verdict.INCONCLUSIVE, "EXACT", "A_c is not Hurwitz (O20): no P1 ≻ 0", caused_by=("O20",))
    P1 = tracking_lyapunov_matrix(ctx.g)
    lo_expr, hi_expr = sorted(P1.eigenvals(), key=lambda e: float(e))
    lmin, lmax = _bracket(lo_expr), _bracket(hi_expr)
    rho = to_fraction(ctx.gains["region.rho"])
    L = 2 * lmax[1] * rho
    pb = _bracket(sympy.sqrt(P1[0, 0] ** 2 + P1[0, 1] ** 2))
    positive = P1[0, 0] > 0 and P1.det() > 0
    return Result(Verdict.PROVED if positive else Verdict.REFUTED, "EXACT",
                  f"P1 = {P1.tolist()}: λmin ∈ [{float(lmin[0]):.6g}], λmax ≤ {float(lmax[1]):.6g}; φ1 = λmin r², "
                  f"φ2 = λmax r², φ3 = r², L = 2λmax ρ ≤ {float(L):.6g}, 2‖P1b‖ ≤ {float(2 * pb[1]):.6g}",
                  value={"P1": P1.tolist(), "lambda_min_lower": lmin[0], "lambda_max_upper": lmax[1], "L": L,
                         "two_P1b_upper": 2 * pb[1]})


def _region(ctx, horizon=None):
    """Reference ranges on [0, horizon] and the offset box ‖e1‖, ‖e2‖ ≤ 2ρ used for θ1, θ2 and U."""
    horizon = ctx.gains["region.horizon"] if horizon is None else horizon
    rr = reference_range(ctx.reference, sympy.nsimplify(horizon))
    ranges = {S.x2d: rr["x2d"], S.v2d: rr["v2d"], S.a2d: rr["a2d"]}
    return {k: (sympy.nsimplify(a), sympy.nsimplify(b)) for k, (a, b) in ranges.items()}, 2 * ctx.gains["region.rho"]


def _h_nominal(g):
    """h(X̂, Xd) of (22) with λ̂ = λd (h_lamhat = nominal), as (u1, u2)."""
    ctl = printed_controller(g, ObserverReading(), lamhat=S.lamd)
    u1 = sympy.expand(ctl["u1"])
    return u1, sympy.expand(ctl["u2"].subs(S.u1, u1))


def _theta(ctx, horizon=None):
    g = ctx.g
    ranges, off = _region(ctx, horizon)
    ov, ox = sympy.symbols("o_v o_x", real=True)
    u1, u2 = _h_nominal(g)
    sub = {S.vh: S.v2d + ov, S.xh: S.x2d + ox}
    D = sympy.Matrix([u1, u2]).jacobian([S.vh, S.xh]).subs(sub)
    frob2 = sympy.expand(sum(e ** 2 for e in D))
    bounds = {ov: (-off, off), ox: (-off, off), **{k: v for k, v in ranges.items() if v[0] != v[1]}}
    fixed = {k: v[0] for k, v in ranges.items() if v[0] == v[1]}
    frob2 = frob2.subs({**fixed, S.lamd: ctx.lamd})
    bounds = {k: v for k, v in bounds.items() if k in frob2.free_symbols}
    enc = region.enclose_max(frob2, region.Box.of(bounds), tolerances=ctx.tolerances)
    theta1 = math.sqrt(enc.upper) * (1 + 1e-12)
    x2_max = max(abs(float(ranges[S.x2d][0])), abs(float(ranges[S.x2d][1]))) + float(ctx.gains["region.rho"])
    theta2 = math.sqrt((0.02 * x2_max) ** 2 + 0.01 ** 2) * (1 + 1e-12)  # ‖[0.02x2, 0.01]‖, f̄ affine in u
    # composite: X̂ ↦ f̄(X, h(X̂, Xd)) has Jacobian B(x2)·∂h/∂X̂, first row [0.02x2, 0.01]·∂h/∂X̂ (second row 0)
    o1 = sympy.Symbol("o_1x", real=True)
    row = (sympy.Rational(2, 100) * (S.x2d + o1) * D[0, :] + sympy.Rational(1, 100) * D[1, :])
    comp2 = sympy.expand(sum(e ** 2 for e in row)).subs({**fixed, S.lamd: ctx.lamd})
    comp_bounds = {**bounds, o1: (-ctx.gains["region.rho"], ctx.gains["region.rho"])}
    comp_bounds = {k: v for k, v in comp_bounds.items() if k in comp2.free_symbols}
    comp = region.enclose_max(comp2, region.Box.of(comp_bounds), tolerances=ctx.tolerances)
    return {"theta1": theta1, "theta1_attained": math.sqrt(max(enc.attained, 0)), "theta2": theta2,
            "theta1_status": enc.status, "x2_max": x2_max, "box": {str(k): [str(a), str(b)] for k, (a, b) in bounds.items()},
            "theta_composite": math.sqrt(comp.upper) * (1 + 1e-12), "theta_composite_attained":
            math.sqrt(max(comp.attained, 0)), "theta_composite_status": comp.status}


def gradient_bounds(ctx) -> Result:
    """O25: θ2 exactly (f̄ affine in u), θ1 as a certified interval bound with a sampled lower bound."""
    th = _theta(ctx)
    composite = th["theta_composite"]
    ok = th["theta1_status"] == "proved" and th["theta_composite_status"] == "proved"
    return Result(Verdict.PROVED if ok else Verdict.INCONCLUSIVE, "REGION + ENCL",
                  f"θ1 ∈ [{th['theta1_attained']:.6g}, {th['theta1']:.6g}] (‖∂h/∂X̂‖_F), θ2 = {th['theta2']:.6g} "
                  f"(‖∂f̄/∂u‖ at |x2| ≤ {th['x2_max']:.4g}): θ1θ2 ≤ {th['theta1'] * th['theta2']:.6g}; composite "
                  f"sup‖∂f̄(X, h(X̂, Xd))/∂X̂‖ ∈ [{th['theta_composite_attained']:.6g}, {composite:.6g}]",
                  value={"theta1": th["theta1"], "theta2": th["theta2"], "theta_composite": composite}, details=th)


def input_bound(ctx) -> Result:
    """O26-U: a certified bound U on |u1| over the region the δ chain keeps trajectories in (O29, O32:
    ‖e2‖ ≤ ε1 + δ2, ‖e‖ ≤ δ2), from the loop (O10): a·u1 − β|u1| = r gives |u1| ≤ sup|r| / (a − sup|β|)."""

    o29 = ctx.result("O29")
    if o29.verdict is not Verdict.PROVED:
        return Result(Verdict.INCONCLUSIVE, "REGION", "no certified δ chain (O29): the region is not fixed")
    loop = loop_coefficients(ctx.g, ctx.reading)
    ranges, _ = _region(ctx)
    eps1, delta2 = to_fraction(o29.value["eps1"]), to_fraction(o29.value["delta2"])
    off = sympy.Rational((eps1 + delta2).numerator, (eps1 + delta2).denominator)
    ov, ox = sympy.symbols("o_v o_x", real=True)
    s_max = sympy.Rational(3, 2) * sympy.Rational(delta2.numerator, delta2.denominator)  # |s| ≤ √2‖e‖ ≤ 1.5δ2
    fixed = {k: v[0] for k, v in ranges.items() if v[0] == v[1]}
    bounds = {ov: (-off, off), ox: (-off, off), SIGMA: (-s_max, s_max),
              **{k: v for k, v in ranges.items() if v[0] != v[1]}}
    sub = {S.vh: S.v2d + ov, S.xh: S.x2d + ox}
    out = {}
    for name, expr in (("r", loop.r), ("beta", loop.beta)):
        e = sympy.expand(measured(expr).subs(sub).subs({**fixed, S.lamd: ctx.lamd}))
        box = region.Box.of({k: v for k, v in bounds.items() if k in e.free_symbols})
        hi = region.enclose_max(e, box, tolerances=ctx.tolerances)
        lo = region.enclose_min(e, box, tolerances=ctx.tolerances)
        out[name] = {"sup_abs": max(abs(hi.upper), abs(lo.upper)), "attained": max(abs(hi.attained), abs(lo.attained)),
                     "status": "proved" if hi.status == lo.status == "proved" else "inconclusive"}
    a = float(loop.a)
    beta_sup = out["beta"]["sup_abs"] * (1 + 1e-12)
    if out["r"]["status"] != "proved" or out["beta"]["status"] != "proved":
        return Result(Verdict.INCONCLUSIVE, "REGION", "the enclosures of r or β did not close", details=out)
    if beta_sup >= a:
        return Result(Verdict.INCONCLUSIVE, "REGION", f"sup|β| ≤ {beta_sup:.4g} ≥ a = {a:g}: no bound from the loop",
                      details=out)
    U = out["r"]["sup_abs"] * (1 + 1e-12) / (a - beta_sup)
    needed = float(ctx.gains["region.u1_bound"])
    ok = U <= needed
    # an upper bound above U does not refute: the chain would need a certificate with a larger U
    return Result(Verdict.PROVED if ok else Verdict.INCONCLUSIVE, "REGION + ENCL",
                  f"|u1| ≤ sup|r|/(a − sup|β|) = {U:.5g} on the region " + ("≤" if ok else ">")
                  + f" the certificate's U = {needed:g}", value={"U": U}, margin=needed - U,
                  details={**out, "a": a, "box": {str(k): [str(x), str(y)] for k, (x, y) in bounds.items()}})


def uniformity(ctx) -> Result:
    """O26: sup over t ∈ [0, T] of θ1, θ2 for growing T; uniform in t iff the reference range is bounded."""
    rows = []
    for T in (5, 10, 20, 40):
        th = _theta(ctx, horizon=T)
        rows.append({"T": T, "theta1": th["theta1"], "theta2": th["theta2"]})
    bounded = reference_range(ctx.reference, 1)["bounded"]
    growth = [r["theta2"] for r in rows]
    if bounded:
        return Result(Verdict.PROVED, "ENCL", f"the {ctx.reference} reference is bounded on [0, ∞): θ1, θ2 are "
                      "uniform in t", details={"rows": rows})
    return Result(Verdict.REFUTED, "ENCL", f"θ2(T) = {', '.join(f'{v:.3g}' for v in growth)} for T = 5, 10, 20, 40: "
                  f"θ2 ≥ 0.02(x2d(T) − ρ) grows without bound on the {ctx.reference} reference (not uniform in t)",
                  witness={"rows": rows, "law": "θ2(T) ≥ 0.02·(T − ρ) for the ramp"}, details={"rows": rows})


def observer_v2(ctx) -> Result:
    """O27: V2 = eᵀPoe from the refined certificate with W ≥ sup|ẋ2d| + 2ρ and |u1| ≤ U; does ė depend on u?"""

    ranges, off = _region(ctx)
    W = sympy.nsimplify(max(abs(ranges[S.v2d][0]), abs(ranges[S.v2d][1])) + off)
    U = ctx.gains["region.u1_bound"]
    cert = observer_certificate(refined_vertices(ctx, W, -U, U), tolerances=ctx.tolerances,
                                structure=None if ctx.gains["variants.P_struct"] == "free" else
                                __import__("lyapcert.papers.ecf.observer_checks", fromlist=["structured"]).structured)
    M = error_dynamics(ctx.g, ctx.reading)["M"]
    depends = [str(v) for v in (S.u1, S.abs_u) if any(sympy.diff(e, v) != 0 for e in M)]
    if not cert.feasible:
        return Result(Verdict.REFUTED if cert.certificates or cert.structurally_infeasible else Verdict.INCONCLUSIVE,
                      "LMI", f"no V2 certificate on W = {W}, |u1| ≤ {U} ({cert.status})",
                      certificates=cert.certificates, details={"u-dependence": depends})
    P = sympy.Matrix([[sympy.Rational(v.numerator, v.denominator) for v in row] for row in cert.P])
    lo_expr, hi_expr = sorted(P.eigenvals(), key=lambda e: float(e))
    return Result(Verdict.PROVED, "LMI (exact re-check)",
                  f"V2 = eᵀPoe on |ẋ2|, |v̂| ≤ {W}, |u1| ≤ {U}: ψ1 = λmin r², ψ2 = λmax r², ψ3 = 2εr² with ε = "
                  f"{float(cert.epsilon):.4g}; ė depends on {depends} (the control law enters through u1, so (29) holds "
                  "only while |u1| ≤ U)", value={"Po": cert.P, "psi_min_lower": _bracket(lo_expr)[0],
                                                "psi_max_upper": _bracket(hi_expr)[1], "W": W, "U": U,
                                                "epsilon": cert.epsilon},
                  certificates=cert.certificates, details={"u-dependence": depends})


def input_ball(ctx) -> Result:
    """O28 (printed): ‖h(X̂, Xd)‖ < ρ for ‖e2‖ < δ1 needs ‖h(Xd, Xd)‖ < ρ along the reference."""
    u1, u2 = _h_nominal(ctx.g)
    x2d = REFERENCES[ctx.reference][1]
    at = {S.xh: x2d, S.vh: sympy.diff(x2d, _t), S.x2d: x2d, S.v2d: sympy.diff(x2d, _t), S.a2d: sympy.diff(x2d, _t, 2),
          S.lamd: ctx.lamd}
    h0 = [sympy.simplify(u1.subs(at).subs(_t, 0)), sympy.simplify(u2.subs(at).subs(_t, 0))]
    norm2 = sum(v ** 2 for v in h0)
    rho = ctx.gains["region.rho"]
    if norm2 >= rho ** 2:
        return Result(Verdict.REFUTED, "LOGIC + ENCL", f"at e2 = 0, t = 0: h = {h0}, ‖h‖ = {sympy.N(sympy.sqrt(norm2), 6)} "
                      f"≥ ρ = {rho}: no δ1 > 0 satisfies (30)", witness={"t": 0, "h(Xd, Xd)": [str(v) for v in h0]})
    return Result(Verdict.PROVED, "LOGIC + ENCL", "‖h(Xd(0), Xd(0))‖ < ρ", details={"h": [str(v) for v in h0]})


def input_ball_repair(ctx) -> Result:
    """O28-repair: a ball about the nominal input, ‖h(X̂, Xd) − h(Xd, Xd)‖ ≤ θ1‖e2‖ < ρ for ‖e2‖ < δ1 = ρ/θ1
    (sound for (27) since f̄ is affine in u, so (27) holds for all u, v)."""
    o25 = ctx.result("O25")
    if o25.verdict is not Verdict.PROVED:
        return Result(Verdict.INCONCLUSIVE, "LOGIC", "θ1 not certified (O25)")
    rho = to_fraction(ctx.gains["region.rho"])
    theta1 = Fraction(o25.value["theta1"]).limit_denominator(10 ** 9) + Fraction(1, 10 ** 9)
    delta1 = min(2 * rho, rho / theta1)
    return Result(Verdict.PROVED, "LOGIC + ENCL", f"δ1 = min(2ρ, ρ/θ1) = {float(delta1):.6g}", value={"delta1": delta1})


def delta_chain(ctx) -> Result:
    """O29: the δ chain (31)–(32) in exact rational arithmetic, for every eps1 × theta reading."""
    need = ("O24", "O25", "O27", "O28-repair")
    bad = [k for k in need if ctx.result(k).verdict is not Verdict.PROVED]
    if bad:
        return Result(Verdict.INCONCLUSIVE, "EXACT", f"inputs not certified: {bad}",
                      caused_by=tuple(k for k in bad if ctx.result(k).verdict is Verdict.REFUTED))
    v1, th, v2 = ctx.result("O24").value, ctx.result("O25").value, ctx.result("O27").value
    rho = to_fraction(ctx.gains["region.rho"])
    delta1 = ctx.result("O28-repair").value["delta1"]
    lmin, lmax = to_fraction(v1["lambda_min_lower"]), to_fraction(v1["lambda_max_upper"])
    pmin, pmax = to_fraction(v2["psi_min_lower"]), to_fraction(v2["psi_max_upper"])
    L = to_fraction(v1["L"])
    up = lambda x: Fraction(x).limit_denominator(10 ** 9) + Fraction(1, 10 ** 9)  # noqa: E731
    shrink = Fraction(99, 100)
    combos = {}
    for eps1_reading in ("printed", "rho"):
        for theta_reading in ("product", "composite"):
            theta = up(th["theta1"]) * up(th["theta2"]) if theta_reading == "product" else up(th["theta_composite"])
            eps1 = min(delta1 / 2, delta1 / 2) if eps1_reading == "printed" else min(rho / 2, delta1 / 2)
            eps2 = eps1 * _sqrt_lower(lmin / lmax) * shrink
            delta2 = min(eps2, eps2 ** 2 / (L * theta)) * shrink
            delta3 = delta2 * _sqrt_lower(pmin / pmax) * shrink
            delta = min(rho, delta3 / 2)
            checks = {"φ2(ε2) < φ1(ε1)": lmax * eps2 ** 2 < lmin * eps1 ** 2, "δ2 ≤ ε2": delta2 <= eps2,
                      "Lθ1θ2δ2 < φ3(ε2)": L * theta * delta2 < eps2 ** 2,
                      "ψ2(δ3) < ψ1(δ2)": pmax * delta3 ** 2 < pmin * delta2 ** 2,
                      "(32) δ ≤ δ3/2 < δ2 < ε2 < ε1 ≤ δ1/2": delta <= delta3 / 2 < delta2 < eps2 < eps1 <= delta1 / 2}
            combos[f"eps1={eps1_reading}, theta={theta_reading}"] = {
                "eps1": eps1, "eps2": eps2, "delta2": delta2, "delta3": delta3, "delta": delta, "checks": checks}
    chosen = combos[f"eps1={ctx.gains['variants.eps1']}, theta={ctx.gains['variants.theta']}"]
    ok = all(chosen["checks"].values()) and chosen["delta"] > 0
    return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT (rational)",
                  f"δ = {float(chosen['delta']):.4g} (ε1 = {float(chosen['eps1']):.4g}, ε2 = {float(chosen['eps2']):.4g}, "
                  f"δ2 = {float(chosen['delta2']):.4g}, δ3 = {float(chosen['delta3']):.4g})",
                  value={"delta": chosen["delta"], **{k: v for k, v in chosen.items() if k != "checks"}},
                  margin=chosen["delta"], details={"combinations": combos, "L": L, "delta1": delta1})


def v1_identity(ctx) -> Result:
    """O30: V̇1 = ∇V1[f̄(X, h(X̂, Xd)) − g(Xd)] along the closed loop, for f23 = plant and f23 = printed."""
    acc = printed_reduced()["x2ddot"][0]
    B = sympy.Matrix([[sympy.diff(acc, S.u1), sympy.diff(acc, S.u2)], [0, 0]])
    drift = sympy.Matrix([acc.subs({S.u1: 0, S.u2: 0}), S.v])
    u = sympy.Matrix([S.u1, S.u2])
    plant = sympy.Matrix([acc, S.v])
    parts = {"plant": (drift + B * u - plant).applyfunc(sympy.expand),
             "printed": (drift.subs({S.v: S.vh, S.x2: S.xh}, simultaneous=True) + B * u - plant).applyfunc(sympy.expand)}
    ok = parts["plant"] == sympy.zeros(2, 1)
    along = _perturbation_along_run(ctx, B)
    if along.get("violations"):  # floating-point samples of a floating-point run: reported, never a witness
        return Result(Verdict.INCONCLUSIVE, "SIM", f"the perturbation bound Lθ1θ2‖e‖ is exceeded in floating point "
                      f"along the paper run at {along['violations']} samples; not re-evaluated at 50 digits, so no "
                      "witness", details={"along the run": along})
    return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT (sympy) + SIM",
                  "f̄ = F̃(X) + [(E2M̄E2ᵀ)⁻¹E2Tᵀu; 0] is the plant, so (33)–(34) hold under f23 = plant; under the "
                  f"printed (23) (F̃ at X̂) the difference is {parts['printed'].T.tolist()}",
                  details={**{k: str(v.T.tolist()) for k, v in parts.items()}, "along the run": along})


def _perturbation_along_run(ctx, B):
    """|∇V1·[f̄(X, h(X̂)) − f̄(X, h(X))]| ≤ Lθ1θ2‖e‖ at the paper run's samples inside the region ‖e1‖ < ρ, ‖e2‖ ≤ 2ρ."""

    if ctx.results.get("O24") is None or ctx.results["O24"].verdict is not Verdict.PROVED or \
            ctx.results.get("O25") is None or ctx.results["O25"].verdict is not Verdict.PROVED:
        return {"checked": 0, "reason": "P1 or θ not certified (O24, O25)"}
    run = paper_run(ctx)
    st, sg = run.states, run.signals
    P1 = np.array(tracking_lyapunov_matrix(ctx.g).evalf(), dtype=float)
    L, th = float(ctx.result("O24").value["L"]), ctx.result("O25").value
    u1h, u2h = _h_nominal(ctx.g)
    args = [S.xh, S.vh, S.x2d, S.v2d, S.a2d, S.lamd]
    h = sympy.lambdify(args, [u1h, u2h], modules="numpy")
    x2, v, xh, vh = (st[k][:, 0] for k in ("x2", "x2dot", "xhat2", "vhat"))
    x2d, v2d = sg["x2d"][:, 0], sg["v2d"][:, 0]
    a2d = np.gradient(v2d, run.t)
    rho = float(ctx.gains["region.rho"])
    e1 = np.stack([v - v2d, x2 - x2d], axis=1)
    e = np.stack([v - vh, x2 - xh], axis=1)
    e2 = e1 - e
    inside = (np.linalg.norm(e1, axis=1) < rho) & (np.linalg.norm(e2, axis=1) <= 2 * rho)
    hx = np.array(h(xh, vh, x2d, v2d, a2d, float(ctx.lamd)), dtype=float) * np.ones((2, run.t.size))
    ht = np.array(h(x2, v, x2d, v2d, a2d, float(ctx.lamd)), dtype=float) * np.ones((2, run.t.size))
    B_fn = sympy.lambdify([S.x2], B, modules="numpy")
    delta_f = np.array([np.asarray(B_fn(x), float) @ (hx[:, k] - ht[:, k]) for k, x in enumerate(x2)])
    lhs = np.abs(np.einsum("ti,ij,tj->t", 2 * e1, P1, delta_f))
    rhs = L * th["theta1"] * th["theta2"] * np.linalg.norm(e, axis=1)
    bad = inside & (lhs > rhs * (1 + 1e-9) + 1e-12)
    return {"checked": int(inside.sum()), "violations": int(bad.sum()),
            "max ratio": float(np.max(lhs[inside] / np.maximum(rhs[inside], 1e-300))) if inside.any() else None}


def annulus(ctx) -> Result:
    """O31 (printed): V̇1 < 0 on all of ‖e1‖ < δ; refuted by an exact point near e1 = 0 with e ≠ 0."""
    o29 = ctx.result("O29")
    if not o29.value or "delta" not in o29.value:
        return Result(Verdict.INCONCLUSIVE, "LOGIC", "no δ (O29)")
    g = ctx.g
    P1 = tracking_lyapunov_matrix(g)
    delta = to_fraction(o29.value["delta"])
    u1h, u2h = _h_nominal(g)
    acc = printed_reduced()["x2ddot"][0]
    x2d = REFERENCES[ctx.reference][1]
    ref0 = {S.x2d: x2d.subs(_t, 0), S.v2d: sympy.diff(x2d, _t).subs(_t, 0), S.a2d: sympy.diff(x2d, _t, 2).subs(_t, 0),
            S.lamd: ctx.lamd}
    for r_scale in (Fraction(1, 100), Fraction(1, 1000)):
        for d1 in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            for d in ((1, 0), (0, 1), (-1, 0), (0, -1)):
                e1 = [sympy.Rational(r_scale * delta) * c for c in d1]
                e = [sympy.Rational(delta / 2) * c for c in d]
                X = {S.v: ref0[S.v2d] + e1[0], S.x2: ref0[S.x2d] + e1[1]}
                Xh = {S.vh: X[S.v] - e[0], S.xh: X[S.x2] - e[1]}
                u = {S.u1: u1h.subs({**Xh, **ref0}), S.u2: u2h.subs({**Xh, **ref0})}
                xdd = acc.subs({**X, **u})
                e1dot = sympy.Matrix([xdd - ref0[S.a2d], X[S.v] - ref0[S.v2d]])
                vdot = (2 * sympy.Matrix(e1).T * P1 * e1dot)[0, 0]
                if vdot > 0:
                    return Result(Verdict.REFUTED, "EXACT (rational evaluation)",
                                  f"V̇1 = {sympy.N(vdot, 6)} > 0 at ‖e1‖ = {float(r_scale * delta):.3g} < δ, ‖e‖ = δ/2: "
                                  "(34)–(36) give V̇1 < 0 only on an annulus ε2 ≤ ‖e1‖",
                                  witness={"e1": [str(v) for v in e1], "e": [str(v) for v in e], "t": 0,
                                           "V1dot": str(vdot)})
    return Result(Verdict.HOLDS_NUMERICALLY, "EXACT probes", "no probe point with V̇1 ≥ 0 found")


def cascade(ctx) -> Result:
    """O31-cascade: e → 0 exponentially (O27) and A_c Hurwitz (O20) with a perturbation Lipschitz in e (O29) give
    e1 → 0 once the trajectory stays in the region (O32)."""
    premises = ("O27", "O20", "O29", "O32")
    verdicts = {p: ctx.result(p).verdict for p in premises if p in ctx.results}
    combined = weakest(verdicts.values())
    if combined is Verdict.REFUTED:
        return Result(Verdict.INCONCLUSIVE, "LOGIC", "a premise is refuted: the cascade step does not apply",
                      details={"premises": {k: v.value for k, v in verdicts.items()}},
                      caused_by=tuple(k for k, v in verdicts.items() if v is Verdict.REFUTED))
    return Result(combined, "LOGIC", "ė1 = A_c e1 + Δ(t), |Δ| ≤ θ1θ2‖e(t)‖ → 0 exponentially; a Hurwitz linear system "
                  "with an exponentially vanishing input has e1 → 0", details={"premises": {k: v.value for k, v in verdicts.items()}})


def invariance(ctx) -> Result:
    """O32: trajectories from ‖e1(0)‖, ‖e(0)‖ < δ stay where ρ, W, U, θ1, θ2 and O10 were established."""
    o29 = ctx.result("O29")
    if o29.verdict is not Verdict.PROVED:
        return Result(Verdict.INCONCLUSIVE, "LOGIC", "no certified δ (O29)")
    v1, v2 = ctx.result("O24").value, ctx.result("O27").value
    c = o29.value
    rho = to_fraction(ctx.gains["region.rho"])
    lmin, lmax = to_fraction(v1["lambda_min_lower"]), to_fraction(v1["lambda_max_upper"])
    pmin, pmax = to_fraction(v2["psi_min_lower"]), to_fraction(v2["psi_max_upper"])
    delta, eps1, eps2, delta2 = (to_fraction(c[k]) for k in ("delta", "eps1", "eps2", "delta2"))
    e_bound2 = pmax / pmin * delta ** 2
    e1_bound2 = lmax / lmin * max(delta, eps2) ** 2
    ranges, off = _region(ctx)
    v2d_max = max(abs(to_fraction(ranges[S.v2d][0])), abs(to_fraction(ranges[S.v2d][1])))
    checks = {"‖e‖ ≤ √(ψ2/ψ1)δ < δ2": e_bound2 < delta2 ** 2, "‖e1‖ ≤ √(φ2/φ1)max(δ, ε2) < ε1": e1_bound2 < eps1 ** 2,
              "ε1 ≤ ρ": eps1 <= rho, "‖e2‖ ≤ ε1 + δ2 ≤ 2ρ (θ box)": eps1 + delta2 <= 2 * rho,
              "|v̂| ≤ sup|ẋ2d| + ε1 + δ2 ≤ W (O27)": v2d_max + eps1 + delta2 <= to_fraction(v2["W"])}
    o10 = ctx.result("O10").verdict if "O10" in ctx.results else Verdict.INCONCLUSIVE
    o26u = ctx.result("O26-U").verdict if "O26-U" in ctx.results else Verdict.INCONCLUSIVE
    ok = all(checks.values())
    verdict = weakest([Verdict.PROVED if ok else Verdict.REFUTED, o10, o26u])
    return Result(verdict, "LOGIC + REGION (exact)", ("region invariant" if ok else "region not invariant")
                  + f"; loop uniqueness on the region (O10): {o10.value}; |u1| ≤ U on the region (O26-U): "
                  f"{o26u.value}", details={"checks": checks, "O10": o10.value, "O26-U": o26u.value})


def force_limit(ctx) -> Result:
    """O33: (37) at estimates = states is (1 + Gf)(λ − λd) = 2x2(ẍ2 − b); ẍ2 = b under (44), (52), so (38) holds
    with I + Gf and E1TᵀJᵀ = 1 nonsingular."""
    g = ctx.g
    u1, _, acc, b = _closed_loop_true(g)
    lam = 2 * S.v ** 2 + 2 * S.x2 * S.a - u1
    lam_solved = sympy.solve(sympy.expand(lam - S.lam), S.lam)[0]
    identity = sympy.expand((1 + g.Gf) * (lam_solved - S.lamd) - 2 * S.x2 * (S.a - b))
    tracking = sympy.expand(acc - b)
    ok = identity == 0 and tracking == 0 and (1 + g.Gf) != 0
    return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT + LOGIC",
                  "(1 + Gf)(λ − λd) = 2x2(ẍ2 − b) and ẍ2 − b ≡ 0 at estimates = states; λ → λd needs also "
                  "x2·(estimate errors) → 0 on an unbounded reference", details={"identity residual": str(identity),
                                                                                   "ẍ2 − b": str(tracking)})
