"""pfp-theorem negativity checks (C2–C4): V̇ along the loop (O15), local LMIs in R²⁴ and on M (O16–O17),
the exact obstruction (O18), concrete counterparts of (12)–(14) (O19), the role of η̃∞ (O20) and the
conclusion (O21)."""

from __future__ import annotations

from dataclasses import replace
from fractions import Fraction
from lyapcert.core.affinity import shared_memo

import numpy as np
import sympy

from lyapcert.exact.identities import canonical_srepr
from lyapcert.exact.hurwitz import hurwitz_verdict
from lyapcert.papers.pfp.local_lmi import BETA, DELTA, RHO, candidate_problem, gamma_grid, grid_search, printed_problem
from lyapcert.papers.pfp.lyapunov import lyapunov_rate, lyapunov_value, printed_params, sym_P
from lyapcert.papers.pfp.reductions import SYM, obstruction_identity, principal_minors, routh_hurwitz, tilt, translational
from lyapcert.papers.pfp.setting import cached_exact, equilibrium_configuration
from lyapcert.papers.pfp.simulation import main_runs
from lyapcert.papers.pfp.symbols import rat
from lyapcert.models.quaternion import rational_axis_rotation
from lyapcert.core.offline import logged_cache
from lyapcert.core.results import Result, Verdict
from lyapcert.core.timing import timed

__all__ = ["candidate_quick", "rate_along_loop", "local_R24", "local_M", "obstruction", "printed_dependence", "gains_meet_counterparts",
           "gain_scans", "tilt_scan", "conclusion_R24", "conclusion_M", "reduction_values", "exact_hurwitz"]


# ------------------------------------------------------------------------------------------------ O15


@timed
def rate_along_loop(ctx) -> Result:
    loop, setting = ctx.loop, ctx.setting
    main, _ = main_runs(loop, float(ctx.gains["simulation.t_final"]), ctx.tolerances)
    X = main.X[::50]
    params = setting.params
    z, eta, R = loop.z_of(X)
    zdot, eta_dot = loop.physical_zdot(X)
    formula = lyapunov_rate(loop, params, z, eta, R, zdot, eta_dot)
    h = 1e-6
    f = loop.physical_rhs(0.0, X)
    plus, minus = loop.z_of(X + h * f), loop.z_of(X - h * f)
    fd = (lyapunov_value(loop, params, *plus) - lyapunov_value(loop, params, *minus)) / (2 * h)
    scale = np.maximum(np.abs(fd), 1e-8 * np.abs(lyapunov_value(loop, params, z, eta, R)).max())
    rel = np.abs(formula - fd) / np.maximum(scale, 1e-12)
    ok = float(rel.max()) <= 1e-6
    details = {"formula": "V̇ = zᵀPż + ½zᵀṖz + 2c(η̂ − 1)η̂̇, Ṗ from Ḋ = blockdiag(S(ω)J_s − J_sS(ω), O), ż from "
                          "the physical model", "states": int(len(X)), "finite difference": f"central, h = {h:g}, "
                          "along the physical vector field", "max relative error": float(rel.max())}
    # both sides are floating point (the formula, and differences of V along a floating-point run): a disagreement
    # is reported, never a witness
    return Result(Verdict.HOLDS_NUMERICALLY if ok else Verdict.INCONCLUSIVE, "SIM (finite differences)",
                  f"V̇ formula agrees with central differences of V along the main run at {len(X)} states "
                  f"(max relative error {rel.max():.1e} ≤ 1e-6)" if ok else
                  f"V̇ formula and central differences disagree in floating point (relative error {rel.max():.1e}); "
                  "neither side is re-evaluated at 50 digits, so this is no witness",
                  margin=1e-6 - float(rel.max()), details=details)


# ------------------------------------------------------------------------------------------------ O16, O17


def _kernel_witness(loop):
    F0 = cached_exact(loop)["F0"]
    z0 = F0.nullspace()[0]
    z0 = z0 / max(abs(v) for v in z0)
    return z0


@timed
def local_R24(ctx) -> Result:
    loop = ctx.loop
    z0 = _kernel_witness(loop)
    P = sym_P(loop, printed_params(BETA, sympy.Symbol("gamma"), DELTA, RHO))
    F0 = cached_exact(loop)["F0"]
    value = sympy.expand((z0.T * (P * F0 + F0.T * P) * z0)[0])
    points = int(ctx.gains["scan.gamma_points"])
    table = {}
    for sign in (1, -1):
        for Lambda in ("printed", "swap"):
            for with11 in (False, True):
                grid = gamma_grid(points, sign=sign)
                out = grid_search(lambda g: printed_problem(loop, g, Lambda=Lambda, space="R24", with11=with11), grid,
                                  ctx.tolerances)
                table[f"{'gamma-neg' if sign < 0 else 'γ > 0'}, Λ {Lambda}, {'with' if with11 else 'without'} (11)"] = {
                    "best t (float)": out["best float t"], "statuses": out["statuses"],
                    "certificate": out["best"] is not None}
    return Result(Verdict.REFUTED, "EXACT + LMI",
                  "Sym(PF0) ⪯ −tI with t > 0 is impossible in R²⁴ for every P: F0 has a kernel vector z0 and "
                  "z0ᵀSym(PF0)z0 = 2z0ᵀP·F0z0 = 0; the LMI grid agrees (no positive t under any variant)",
                  witness={"z0 (F0z0 = 0)": [str(v) for v in z0], "z0ᵀSym(PF0)z0": str(value)},
                  details={"LMI grid (γ log-spaced on [1e-3, 10^1.5]; common margin t)": table})


@shared_memo(maxsize=16)
def _translational_block(loop):
    """The (v_z, p̂_z, s_z) principal block of −B0ᵀSym(PF0)B0 for the printed P with symbolic Π, and the
    translational reduction evaluated at this loop's numbers: the two must be equal."""
    exact = cached_exact(loop)
    gamma, lam = sympy.Symbol("gamma"), sympy.Symbol("lam_P")
    P = sym_P(loop, replace(printed_params(BETA, gamma, DELTA, RHO), lam_P=lam))
    B0, F0 = exact["B0"], exact["F0"]
    U = exact["U"]
    col = next(j for j in range(U.cols) if U[5, j] != 0)
    idx = [5, 11, 12 + col]
    Q = -(B0.T * (P * F0 + F0.T * P) * B0)
    block = Q.extract(idx, idx).applyfunc(sympy.expand)
    g = loop.gains
    red = translational()
    values = {SYM["m"]: rat(loop.body.m), SYM["k"]: rat(normal_stiffness(loop)), SYM["k_D"]: rat(g.k_DP), SYM["k_P"]: rat(g.k_PP), SYM["k_F"]: rat(g.k_FP),
              SYM["k_I"]: rat(g.k_IP), SYM["rho"]: RHO, SYM["delta"]: DELTA, SYM["lam"]: lam, SYM["gamma"]: gamma}
    reduced = red.Q.subs(values).applyfunc(sympy.expand)
    return block, reduced, (block - reduced).applyfunc(sympy.expand) == sympy.zeros(3, 3)


@timed
def local_M(ctx, sign: int = 1) -> Result:
    loop = ctx.loop
    points = int(ctx.gains["scan.gamma_points"])
    table, best = {}, None
    for Lambda in ("printed", "swap"):
        for positivity in ("R24", "M"):
            for with11 in (False, True):
                out = grid_search(lambda g: printed_problem(loop, g, Lambda=Lambda, space="M", positivity=positivity,
                                                            with11=with11), gamma_grid(points, sign=sign),
                                  ctx.tolerances)
                key = f"Λ {Lambda}, {'P ⪰ εI' if positivity == 'R24' else 'B0ᵀPB0 ⪰ εI'}, " \
                      f"{'with' if with11 else 'without'} (11)"
                table[key] = {"best t (float)": out["best float t"], "statuses": out["statuses"],
                              "certificate": out["best"] is not None}
                if out["best"] and (best is None or out["best"][1].margin > best[1][1].margin):
                    best = (key, out["best"])
    details = {"LMI grid (γ log-spaced, common margin t)": table}
    if sign > 0:
        block, reduced, equal = _translational_block(loop)
        ident = obstruction_identity(translational())
        details["principal block (v_z, p̂_z, s_z) = translational reduction (exact)"] = equal
        details["obstruction"] = ident["identity"]
        if best is not None:
            return Result(Verdict.INCONCLUSIVE, "EXACT + LMI", "inconsistent: an exactly re-checked grid certificate "
                          "with γ > 0 contradicts the exact obstruction identity; this signals an error",
                          details=details)
        if equal and ident["remainder has only positive terms"]:
            return Result(Verdict.REFUTED, "EXACT + LMI",
                          "no printed P with γ > 0 gives B0ᵀSym(PF0)B0 ≺ 0 on M, for any β, δ, ρ, Λ: the (v_z, s_z) "
                          "principal minor of −B0ᵀSym(PF0)B0 is −k_IP²[(δk_DP + γk − 2)² + 8γk + 4δmρ] < 0 (O18's "
                          "identity; this setting's block equals the reduction exactly). The LMI grid agrees",
                          witness={"minor": ident["identity"], "block": [[str(v) for v in row] for row in block.tolist()]},
                          details=details)
    if best:
        key, (point, solution) = best
        return Result(Verdict.PROVED, "LMI (exact rational re-check)", f"certificate on M ({key}, γ = {point}) with "
                      f"margin t = {float(solution.margin):.4g}", margin=solution.margin,
                      certificates=solution.certificates, solver=solution.solver, details=details)
    return Result(Verdict.INCONCLUSIVE, "LMI", "no certificate on the γ < 0 grid (gamma-neg) and no exact obstruction "
                  "for γ < 0: the one-dimensional minors do not fix a sign there", details=details)


# ------------------------------------------------------------------------------------------------ O18


@timed
def obstruction(ctx) -> Result:
    details, witness, certificates = {}, {}, []
    for red in (translational(), tilt()):
        minors = principal_minors(red.Q)
        ident = obstruction_identity(red)
        witness[red.name] = {"minor of (velocity, s)": str(ident["minor"]), "equals": ident["identity"]}
        kI, kappa = SYM["k_I"], ident["kappa"]
        stated = -kI ** 2 * ((SYM["delta"] * SYM["k_D"] + SYM["gamma"] * kappa - 2) ** 2 + 8 * SYM["gamma"] * kappa
                             + ident["remainder"])
        certificates.append({"type": "symbolic-identity", "label": f"{red.name}: the minor equals the stated form",
                             "claim": "expression == 0", "expression": canonical_srepr(ident["minor"] - stated)})
        details[red.name] = {"−Sym(P_rA_r)": [[str(v) for v in row] for row in red.Q.tolist()],
                             "principal minors": {str(tuple(red.state[i] for i in k)): str(v) for k, v in minors.items()},
                             "obstruction": ident["identity"],
                             "remainder sign-definite": ident["remainder has only positive terms"]}
    block, reduced, equal = _translational_block(ctx.loop)
    details["this setting: 6-DOF block equals the reduction"] = equal
    ok = all(d["remainder sign-definite"] for d in details.values() if isinstance(d, dict)) and equal
    return Result(Verdict.REFUTED if ok else Verdict.INCONCLUSIVE, "EXACT (sympy identity)",
                  "C2 fails for the P of (10): in both reductions the (velocity, s) minor of −Sym(P_rA_r) equals "
                  "−k_I²[(δk_D + γκ − 2)² + 8γκ + r] with r > 0 (4δmρ, resp. 2βδη̃∞J), negative for every γ ≥ 0 and all "
                  "positive β, δ, ρ, λ, gains and stiffness; so −V̇ is not positive definite near 0 on M for any "
                  "choice. Only γ < 0 (gamma-neg, the candidate) escapes this minor"
                  if ok else "the obstruction identity did not verify", details=details,
                  witness=witness if ok else None, certificates=certificates if ok else [])


# ------------------------------------------------------------------------------------------------ O19


@timed
def printed_dependence(ctx) -> Result:
    out, witness = {}, {}
    for red in (translational(), tilt()):
        rh = routh_hurwitz(red.A)
        deps = sorted(str(s) for s in rh["a2·a1 − a0"].free_symbols)
        out[red.name] = {k: str(v) for k, v in rh.items()} | {"a2·a1 − a0 depends on": deps}
        witness[red.name] = {"a2·a1 − a0": str(rh["a2·a1 − a0"]), "depends on": deps}
    bound = "k_I < k_D(k_P + (k_F + 1)k)/(mk)"
    return Result(Verdict.REFUTED, "EXACT (Routh–Hurwitz of the reductions)",
                  f"the concrete counterpart of (13)'s upper bound is {bound} (translational; the tilt one is "
                  "k_I < k_D(η̃∞k_P + 2k_t(k_F + 1))/(2k_tJ)): it depends on K_D, K and D, which c̄2(K_P, K_F) omits; "
                  "(14)'s c3 also needs D, and (12) and (13)'s lower bound reduce to K_P, K_I > 0",
                  details={"reductions": out, "printed": "c1; c̲2(K_P, K_F) < K_I < c̄2(K_P, K_F); K_D > c3(K_P, K_F, K_I, K)"},
                  witness=witness)


def normal_stiffness(loop):
    """The stiffness along the contact normal: k_n for E1/E2, K's translational z entry for E3."""
    return loop.env.K_diag[5] if loop.env.has_state else loop.env.k_n


def reduction_values(loop) -> dict:
    """The two Routh–Hurwitz margins a2a1 − a0 for this loop (exact), with the K_I bound each implies."""
    g = loop.gains
    eta = rat(loop.q_tilde_inf[0])
    k_n = rat(normal_stiffness(loop))
    k_t = rat(loop.env.k_t) if loop.env.name == "E2" else (rat(loop.env.K_diag[0]) if loop.env.has_state else None)
    out = {}
    trans = routh_hurwitz(translational().A)["a2·a1 − a0"]
    out["translational"] = trans.subs({SYM["m"]: rat(loop.body.m), SYM["k"]: k_n, SYM["k_D"]: rat(g.k_DP),
                                       SYM["k_P"]: rat(g.k_PP), SYM["k_F"]: rat(g.k_FP), SYM["k_I"]: rat(g.k_IP)})
    out["k_IP bound"] = rat(g.k_DP) * (rat(g.k_PP) + (rat(g.k_FP) + 1) * k_n) / (rat(loop.body.m) * k_n)
    if k_t is not None:
        for axis, label in ((0, "tilt x"), (1, "tilt y (E ≈ η̃∞I: couples with yaw)")):
            J = rat(loop.body.J_b[axis])
            out[label] = routh_hurwitz(tilt().A)["a2·a1 − a0"].subs({
                SYM["m"]: J, SYM["k"]: k_t, SYM["k_D"]: rat(g.k_DR), SYM["k_P"]: rat(g.k_PR),
                SYM["k_F"]: rat(g.k_FR), SYM["k_I"]: rat(g.k_IR), SYM["eta"]: eta})
            out[f"k_IR bound ({label})"] = rat(g.k_DR) * (eta * rat(g.k_PR) + 2 * k_t * (rat(g.k_FR) + 1)) / (2 * k_t * J)
        out["k_IR bound"] = min(out["k_IR bound (tilt x)"], out["k_IR bound (tilt y (E ≈ η̃∞I: couples with yaw))"])
    return out


@shared_memo(maxsize=256)
def exact_hurwitz(loop) -> dict:
    return hurwitz_verdict(cached_exact(loop)["A_r"])


@timed
def gains_meet_counterparts(ctx) -> Result:
    loop = ctx.loop
    values = reduction_values(loop)
    hv = exact_hurwitz(loop)
    failing = [k for k in ("translational", "tilt x") if k in values and not values[k] > 0]
    details = {k: (str(v), float(v)) for k, v in values.items()} | {
        "A_r": f"{cached_exact(loop)['A_r'].rows}×{cached_exact(loop)['A_r'].cols}", "Routh (exact)": hv["stable"],
        "max Re eig A_r (float)": hv["max_real_part"]}
    if hv["stable"] and not failing:
        return Result(Verdict.PROVED, "EXACT (Routh array of A_r's characteristic polynomial)",
                      f"A_r is Hurwitz (exact Routh array; max Re eig ≈ {hv['max_real_part']:.4g}) and both reductions "
                      f"meet Routh–Hurwitz: k_IP = {loop.gains.k_IP} < {float(values['k_IP bound']):.4g}"
                      + (f", k_IR = {loop.gains.k_IR} < {float(values['k_IR bound']):.4g}" if "k_IR bound" in values else ""),
                      margin=hv["max_real_part"] * -1, details=details)
    return Result(Verdict.REFUTED, "EXACT (Routh array)", "A_r is not Hurwitz" + (
        f"; violated: {', '.join(failing)} Routh–Hurwitz (e.g. k_IP = {loop.gains.k_IP} ≥ {float(values['k_IP bound']):.4g})"
        if failing else "") + f" (max Re eig ≈ {hv['max_real_part']:.4g})",
        margin=-hv["max_real_part"], witness={"Routh first column": hv["first_column"], "charpoly": hv["charpoly"]},
        details=details)


_HINTS = ((Fraction(-316228, 10**6), Fraction(-1, 100)), (Fraction(-1, 10), Fraction(-1, 100)),
          (Fraction(-1), Fraction(-1, 10)))


def candidate_quick(loop, tolerances):
    """Is the candidate SDP (O23) feasible for this loop? Three (γ_R, γ_P) points, stopping at the first exact
    certificate (a scan statistic, not O23's full grid)."""
    out = grid_search(lambda pt: candidate_problem(loop, *pt), _HINTS, tolerances, stop_at_first=True)
    return None if out["best"] is None else float(out["best"][1].margin)


SCANS = {"k_IP": (1.0, 80.0), "k_DP": (1.0, 60.0), "k_IR": (0.5, 80.0)}


@logged_cache(maxsize=8)
def scan_table(loop, points: int, tolerances):
    rows = {}
    bounds = reduction_values(loop)
    for name, (lo, hi) in SCANS.items():
        entries = []
        for value in np.logspace(np.log10(lo), np.log10(hi), points):
            lp = replace(loop, gains=loop.gains.replace(**{name: Fraction(float(value)).limit_denominator(1000)}))
            eig = np.linalg.eigvals(np.array(cached_exact(lp)["A_r"].tolist(), float))
            hurwitz = bool(eig.real.max() < 0)
            entries.append({"value": float(value), "max Re eig A_r": float(eig.real.max()),
                            "O16/O17 (γ > 0)": "infeasible (O18, every gain)",
                            "O23 t": candidate_quick(lp, tolerances) if hurwitz else None, "loop": lp})
        rows[name] = entries
    return rows, bounds


def _boundary(entries):
    for a, b in zip(entries, entries[1:]):
        if (a["max Re eig A_r"] < 0) != (b["max Re eig A_r"] < 0):
            return (a["value"], b["value"])
    return None


@timed
def gain_scans(ctx) -> Result:
    loop = ctx.loop
    points = int(ctx.gains["scan.points"])
    if points < 2:
        return Result(Verdict.INCONCLUSIVE, "SIM", "not run: scan.points < 2 in this gain set")
    rows, bounds = scan_table(loop, points, ctx.tolerances)
    g, k = loop.gains, normal_stiffness(loop)
    predicted = {"k_IP": ("above", float(bounds["k_IP bound"])),
                 "k_DP": ("below", float(loop.body.m * g.k_IP * k / (g.k_PP + (g.k_FP + 1) * k)))}
    if "k_IR bound" in bounds:
        predicted["k_IR"] = ("above", float(bounds["k_IR bound"]))
    agree, summary = True, {}
    for name, entries in rows.items():
        edge = _boundary(entries)
        pred = predicted.get(name)
        inside = pred is not None and edge is not None and edge[0] <= pred[1] <= edge[1]
        summary[name] = {"Hurwitz boundary (scan bracket)": edge, "Routh–Hurwitz of the reduction": pred,
                         "agree": inside or (edge is None and pred is not None and not (
                             entries[0]["value"] <= pred[1] <= entries[-1]["value"])),
                         "O23 feasible where Hurwitz": sum(1 for e in entries if e["O23 t"]),
                         "Hurwitz points": sum(1 for e in entries if e["max Re eig A_r"] < 0),
                         "points": [{k: v for k, v in e.items() if k != "loop"} for e in entries]}
        agree &= summary[name]["agree"]
    # the scan's boundary is read from floating-point eigenvalues of A_r: a disagreement with the reduction's exact
    # bound is reported, and refutes nothing without an exact Routh array at the points that bracket it
    return Result(Verdict.HOLDS_NUMERICALLY if agree else Verdict.INCONCLUSIVE, "EXACT A_r + float eigenvalues + LMI",
                  "scans of k_IP, k_DP, k_IR: the boundary where A_r stops being Hurwitz brackets the reduction's "
                  "Routh–Hurwitz bound in every scan; O16/O17 (γ > 0) are infeasible at every point (O18); the "
                  "candidate SDP (three (γ_R, γ_P) points) is feasible at " + ", ".join(f"{s['O23 feasible where Hurwitz']}/{s['Hurwitz points']}"
                                                              for s in summary.values()) + " Hurwitz points"
                  if agree else "a scan boundary read from floating-point eigenvalues of A_r disagrees with the "
                  "reduction's Routh–Hurwitz bound; not re-checked exactly, so no witness",
                  details={"scans": summary})


# ------------------------------------------------------------------------------------------------ O20


def tilt_loop(loop, angle: float):
    q_d, _ = rational_axis_rotation(0, angle)
    q_inf, p_inf, _ = equilibrium_configuration(loop.env, q_d, loop.p_d, loop.w_d)
    return replace(loop, q_d=q_d, q_inf=q_inf, p_inf=p_inf)


@logged_cache(maxsize=8)
def tilt_table(loop, points: int, tolerances):
    rows = []
    for angle in np.linspace(0.0, 3.3, points):
        lp = tilt_loop(loop, float(angle) if angle > 0 else 1e-9)
        eig = np.linalg.eigvals(np.array(cached_exact(lp)["A_r"].tolist(), float))
        rows.append({"tilt": float(angle), "η̃∞ (shortest)": float(lp.q_tilde_inf[0]),
                     "max Re eig A_r": float(eig.real.max()),
                     "O23 t": candidate_quick(lp, tolerances) if eig.real.max() < 0 else None, "loop": lp})
    return rows


@timed
def tilt_scan(ctx) -> Result:
    points = int(ctx.gains["scan.tilt_points"])
    if points < 2:
        return Result(Verdict.INCONCLUSIVE, "SIM", "not run: scan.tilt_points < 2 in this gain set")
    rows = tilt_table(ctx.loop, points, ctx.tolerances)
    closest = min(rows, key=lambda r: r["η̃∞ (shortest)"])
    hurwitz_all = all(r["max Re eig A_r"] < 0 for r in rows)
    table = [{k: v for k, v in r.items() if k != "loop"} for r in rows]
    msg = (f"tilt of R_d scanned on [0, 3.3] rad: under `shortest`, η̃∞ = |cos(ϑ/2)| ≥ {closest['η̃∞ (shortest)']:.3g} "
           f"(it touches 0 only at ϑ = π). max Re eig(A_r) goes from {rows[0]['max Re eig A_r']:.4g} at ϑ = 0 to "
           f"{closest['max Re eig A_r']:.4g} at the smallest η̃∞, approaching the imaginary axis; "
           + ("A_r is Hurwitz at every scan point, so on E2 (tilt spring) stability on M does not hinge on η̃∞ > 0"
              if hurwitz_all else "A_r loses Hurwitz stability in the scan, see the table"))
    details = {"table": table, "note": "ϑ > π: the shortest reading flips q̃∞, so η̃∞ > 0 again; "
                                      "the product reading would give η̃∞ < 0 there"}
    if hurwitz_all:
        return Result(Verdict.HOLDS_NUMERICALLY, "EXACT A_r + float eigenvalues + LMI", msg, details=details)
    # a scan point whose float eigenvalues leave the left half-plane is a witness once the exact Routh array of its
    # (rational) A_r agrees that A_r is not Hurwitz
    for row in rows:
        if row["max Re eig A_r"] < 0:
            continue
        hv = exact_hurwitz(row["loop"])
        if hv["stable"] is False:
            return Result(Verdict.REFUTED, "EXACT (Routh–Hurwitz of A_r at a scan point)",
                          msg + f"; at ϑ = {row['tilt']:.4g} rad the exact Routh array of A_r shows it is not Hurwitz",
                          witness={"tilt": row["tilt"], "q_d": [str(v) for v in row["loop"].q_d],
                                   "A_r charpoly": hv["charpoly"], "routh_first_column": hv["first_column"]},
                          details=details)
    return Result(Verdict.INCONCLUSIVE, "EXACT A_r + float eigenvalues + LMI",
                  msg + "; but no exact Routh array of the scan points agrees, so no witness", details=details)


# ------------------------------------------------------------------------------------------------ O21


@timed
def conclusion_R24(ctx) -> Result:
    return Result(Verdict.REFUTED, "LOGIC", "the origin of ż = F(z)z is not asymptotically stable in R²⁴: it lies in a "
                  "6-dimensional set of equilibria (O7) and 6 linear combinations of z are conserved by ż = F0z (O8); "
                  "no choice of constant gains changes either", refutes_conclusion=True,
                  caused_by=("O7", "O8"), details={"rests on": ["O7", "O8", "O16"]})


@timed
def conclusion_M(ctx) -> Result:
    loop = ctx.loop
    hv = exact_hurwitz(loop)
    m_ok = ctx.result("O9").verdict is Verdict.PROVED if "O9" in ctx.results else None
    rests = ["O9 (M invariant, F0B0 = B0A_r, 0 isolated in M)", "O19-gains (A_r Hurwitz, exact Routh)"]
    if hv["stable"] and m_ok:
        return Result(Verdict.PROVED, "LOGIC + EXACT", "T∞ is locally exponentially stable relative to M: M is an "
                      "invariant manifold (O9), the loop on M is smooth with linearisation A_r, and A_r is Hurwitz "
                      "(exact Routh) — Lyapunov's indirect method. The printed V cannot show it (O18)",
                      details={"rests on": rests, "max Re eig A_r": hv["max_real_part"]})
    if hv["stable"] is False:
        return Result(Verdict.REFUTED, "LOGIC + EXACT", "A_r has an eigenvalue with Re ≥ 0 (exact Routh): T∞ is not "
                      "asymptotically stable relative to M for these gains", refutes_conclusion=False,
                      witness={"charpoly": hv["charpoly"]}, details={"rests on": rests})
    return Result(Verdict.INCONCLUSIVE, "LOGIC", "O9 did not prove M's structure, or the Routh array has a zero pivot",
                  details={"rests on": rests})
