"""pfp-candidate checks: the candidate SDP on M (O23), its logic (O24) and its regional check (O22)."""

from __future__ import annotations


import numpy as np

from lyapcert.papers.pfp.local_lmi import CANDIDATE_VARIABLES, candidate_grid, candidate_problem, grid_search
from lyapcert.papers.pfp.lyapunov import PParams
from lyapcert.papers.pfp.negativity import exact_hurwitz
from lyapcert.papers.pfp.region_check import region_check
from lyapcert.core.offline import logged_cache
from lyapcert.core.results import Result, Verdict
from lyapcert.core.timing import timed

__all__ = ["candidate_sdp", "candidate_logic", "candidate_region", "candidate_sublevel", "candidate_sublevel_runs",
           "best_candidate", "certificate_params"]


@logged_cache(maxsize=16)
def best_candidate(loop, points: int, tolerances):
    """O23's grid search; (point, solution, search record) of the best exact certificate, or (None, None, record)."""
    out = grid_search(lambda pt: candidate_problem(loop, *pt), candidate_grid(points), tolerances)
    if out["best"] is None:
        return None, None, out
    point, solution = out["best"]
    return point, solution, out


def candidate_params(point, solution) -> PParams:
    v = solution.values
    return PParams(v["beta"], v["rho"], v["delta_R"], v["delta_P"], v["lam_R"], v["lam_P"], point[0], point[1])


@timed
def candidate_sdp(ctx) -> Result:
    loop = ctx.loop
    points = int(ctx.gains["candidate.grid"])
    hv = exact_hurwitz(loop)
    if hv["stable"] is False:
        return Result(Verdict.REFUTED, "EXACT (Routh)", "no candidate certificate can exist: A_r is not Hurwitz "
                      "(exact Routh), and B0ᵀP_cB0 ≻ 0 with Sym(P_rA_r) ≺ 0 would make it Hurwitz; the grid is not "
                      "searched", witness={"charpoly of A_r": hv["charpoly"], "max Re eig (float)": hv["max_real_part"]})
    point, solution, out = best_candidate(loop, points, ctx.tolerances)
    details = {"grid": f"{points}×{points} (γ_R, γ_P), log-spaced, negative", "variables": [str(v) for v in
               CANDIDATE_VARIABLES], "lower bound": "1e-6", "constraints": "B0ᵀP_cB0 − 1e-3·I ⪰ tI, "
               "−B0ᵀSym(P_cF0)B0 ⪰ tI", "statuses": out["statuses"], "best float t": out["best float t"],
               "feasible grid points (exact)": sum(1 for r in out["rows"] if r["exact"] and r["t (float)"] and
                                                   r["t (float)"] > 0)}
    if solution is not None:
        problem = candidate_problem(loop, *point)
        eig = {F.label: float(np.linalg.eigvalsh(F.numeric({k: v for k, v in solution.values.items()})).min())
               for F in problem.inequalities}
        details["independent eigenvalue re-check (λmin of each block)"] = eig
        details["certificate"] = {"γ_R": str(point[0]), "γ_P": str(point[1]),
                                  **{k: str(v) for k, v in solution.values.items()}}
        ok = all(e > 0 for e in eig.values())
        return Result(Verdict.PROVED if ok else Verdict.HOLDS_NUMERICALLY, "LMI (exact rational LDLᵀ re-check)",
                      f"candidate certificate on M: B0ᵀP_cB0 ≻ 1e-3·I and B0ᵀSym(P_cF0)B0 ≺ 0 with common margin "
                      f"t = {float(solution.margin):.4g} at (γ_R, γ_P) = ({float(point[0]):.4g}, {float(point[1]):.4g})",
                      margin=solution.margin, certificates=solution.certificates, solver=solution.solver,
                      details=details)
    return Result(Verdict.INCONCLUSIVE, "LMI", "no exact certificate on the grid (A_r is Hurwitz, so a quadratic "
                  "certificate exists, but not necessarily with the candidate's pattern)", details=details)


@timed
def candidate_logic(ctx) -> Result:
    loop = ctx.loop
    hv = exact_hurwitz(loop)
    o9, o23 = ctx.result("O9"), ctx.result("O23")
    rests = {"O9": o9.verdict.value, "O23": o23.verdict.value, "A_r Hurwitz (exact Routh)": hv["stable"]}
    if o23.verdict is Verdict.PROVED and hv["stable"] is False:
        return Result(Verdict.REFUTED, "LOGIC", "inconsistent: a candidate certificate alongside a non-Hurwitz A_r "
                      "signals an error", details=rests)
    if o9.verdict is Verdict.PROVED and o23.verdict is Verdict.PROVED:
        return Result(Verdict.PROVED, "LOGIC", "T∞ is locally asymptotically stable relative to M: M is invariant "
                      "(O9), V_c restricted to M is ½xᵀ(B0ᵀP_cB0)x + O(|x|³) ≻ 0 and V̇_c = ½xᵀB0ᵀSym(P_cF0)B0x + "
                      "O(|x|³) ≺ 0 (O23); the η̂ term c(η̂ − 1)² is O(|ε̂|⁴). Consistent with A_r Hurwitz",
                      details=rests)
    if o23.verdict is Verdict.REFUTED:
        return Result(Verdict.REFUTED, "LOGIC", "the candidate's premise fails (O23)", caused_by=("O23",), details=rests)
    return Result(Verdict.INCONCLUSIVE, "LOGIC", "the candidate's premises are not both proved", details=rests)


def certificate_params(ctx):
    """(the O23 certificate's P_c constants, "") or (None, why there is none: "A_r is not Hurwitz" or "none")."""
    if exact_hurwitz(ctx.loop)["stable"] is False:
        return None, "A_r is not Hurwitz"
    point, solution, _ = best_candidate(ctx.loop, int(ctx.gains["candidate.grid"]), ctx.tolerances)
    return (None, "none") if solution is None else (candidate_params(point, solution), "")


@timed
def candidate_region(ctx) -> Result:
    params, why = certificate_params(ctx)
    if why == "A_r is not Hurwitz":
        return Result(Verdict.INCONCLUSIVE, "REGION", "no candidate certificate (O23: A_r is not Hurwitz)")
    if params is None:
        return Result(Verdict.INCONCLUSIVE, "REGION", "no candidate certificate (O23) to check on the box")
    return region_check(ctx, params, "candidate V_c (O23)")


def _runs_from_the_level(ctx, form, level: float, half, count: int = 12, t_final: float = 30.0) -> dict:
    """Monte-Carlo runs of the physical loop from states of M inside and just outside the certified level:
    evidence beside the proof, never part of it. A run converges when V_c(T) ≤ V_c(0)/10 without diverging."""
    from lyapcert.papers.pfp.certified_region import chart_metric, manifold_states, physical_value_rate
    from lyapcert.papers.pfp.lyapunov import lyapunov_value
    from lyapcert.papers.pfp.simulation import simulate_batch

    half = np.array(half)
    rng = np.random.default_rng(ctx.tolerances.seed)
    T = chart_metric(form)
    starts, targets = [], [0.9 * level] * count + [3.0 * level] * count
    for target in targets:
        for _ in range(200):  # inside: a start whose ω and ε̂ lie in W, as the certified set's do
            y = T @ rng.normal(size=form.dimension)
            for _ in range(3):  # V_c is nearly quadratic here: rescale onto the target level
                y *= np.sqrt(target / physical_value_rate(form, y[None])[0][0])
            if target > level or np.all(np.abs(y[list(form.SHAPE_COORDINATES)]) < half):
                break
        starts.append(y)
    Y = np.array(starts)
    V0 = physical_value_rate(form, Y)[0]
    runs = simulate_batch([ctx.loop] * len(Y), manifold_states(ctx.loop, Y), t_final,
                          [f"start {k}" for k in range(len(Y))], tolerances=ctx.tolerances)
    converged = []
    for run, v0 in zip(runs, V0):
        z, eta, R = ctx.loop.z_of(run.X[-1:])
        converged.append(run.status == "ok" and float(lyapunov_value(ctx.loop, form.params, z, eta, R)[0]) <= v0 / 10)
    inside, outside = converged[:count], converged[count:]
    return {"runs_inside": count, "converged_inside": int(sum(inside)), "runs_outside": count,
            "converged_outside": int(sum(outside)), "fraction_converged_outside": sum(outside) / count,
            "all_inside_converged": all(inside),
            "inside_failures": [Y[k].tolist() for k in range(count) if not inside[k]],
            "starts": "V_c(0) = 0.9·level inside W, and 3·level", "criterion": "V_c(T) ≤ V_c(0)/10, no divergence",
            "seed": ctx.tolerances.seed, "horizon": t_final}


def _candidate_form(ctx):
    """The manifold form of the O23 certificate, or (None, why not)."""
    from lyapcert.papers.pfp.manifold_form import manifold_form

    if ctx.loop.env.has_state:
        return None, "E3: M is R²⁴ and V_c certifies a conserved level set"
    params, why = certificate_params(ctx)
    if why == "A_r is not Hurwitz":
        return None, "no candidate certificate (O23: A_r is not Hurwitz)"
    if params is None:
        return None, "no candidate certificate (O23) to bound a region with"
    return manifold_form(ctx.loop, params), ""


@timed
def candidate_sublevel(ctx) -> Result:
    """O22-sublevel: the certified level (no simulation, so a saved result re-derives offline)."""
    from lyapcert.papers.pfp.certified_region import certify_sublevel

    form, why = _candidate_form(ctx)
    if form is None:
        return Result(Verdict.INCONCLUSIVE, "REGION", why)
    certificate = certify_sublevel(form, progress=getattr(ctx, "progress", None), seed=ctx.tolerances.seed)
    details = {"method": "V̇_c = yᵀG(ω, ε̂)y on M; G ≺ 0 on a 6-dimensional cover of W (interval enclosures, "
               "preconditioned weighted Gershgorin); V_c ≥ level on ∂W × R⁹ (Π ⪰ μΠ0, exact face bounds)",
               "controller sign": "η̃ > 0 on W, so `shortest` is the product reading that pfp-model O3 proves",
               **certificate.to_dict()}
    if certificate.level is None:
        return Result(Verdict.INCONCLUSIVE, "REGION", f"no level certified: {certificate.status}", details=details)
    upper = ("no state with V̇_c ≥ 0 found along the witness rays" if certificate.level_upper is None else
             f"a state with V̇_c ≥ 0 at V_c = {certificate.level_upper:.6g} (60 digits)")
    return Result(Verdict.PROVED, "REGION (rigorous cover)",
                  f"V_c > 0 and V̇_c < 0 on {{V_c < {float(certificate.level):.6g}}} ∩ M around T∞ (certified; "
                  f"ω, ε̂ within {np.round(certificate.half_widths, 4).tolist()}); {upper}",
                  margin=float(certificate.level), witness=certificate.witness, details=details)


@timed
def candidate_sublevel_runs(ctx) -> Result:
    """O22-sublevel-runs: runs of the physical loop from inside the certified level (and from above it)."""
    region = ctx.result("O22-sublevel")
    if region.verdict is not Verdict.PROVED:
        return Result(Verdict.INCONCLUSIVE, "SIM", "no certified level to start from (O22-sublevel)")
    form, why = _candidate_form(ctx)
    if form is None:
        return Result(Verdict.INCONCLUSIVE, "SIM", why)
    runs = _runs_from_the_level(ctx, form, float(region.details["level_lower"]), region.details["half_widths (ω; ε̂)"])
    text = (f"{runs['converged_inside']}/{runs['runs_inside']} runs from V_c = 0.9·level inside W converge; "
            f"{runs['converged_outside']}/{runs['runs_outside']} from 3·level do")
    if not runs["all_inside_converged"]:  # a floating-point run short of V_c(0)/10 at its horizon is no witness
        return Result(Verdict.INCONCLUSIVE, "SIM", f"a run from inside the certified level has not reached "
                      f"V_c(T) ≤ V_c(0)/10 by its horizon ({runs['horizon']:g} s) in floating point ({text}); a finite "
                      "horizon refutes no limit, and the level itself is certified (O22-sublevel)",
                      details={"runs": runs, "start y of the first such run": runs["inside_failures"][0]})
    return Result(Verdict.HOLDS_NUMERICALLY, "SIM", text, details={"runs": runs})
