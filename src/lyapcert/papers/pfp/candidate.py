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

__all__ = ["candidate_sdp", "candidate_logic", "candidate_region", "best_candidate"]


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


@timed
def candidate_region(ctx) -> Result:
    loop = ctx.loop
    if exact_hurwitz(loop)["stable"] is False:
        return Result(Verdict.INCONCLUSIVE, "REGION", "no candidate certificate (O23: A_r is not Hurwitz)")
    point, solution, _ = best_candidate(loop, int(ctx.gains["candidate.grid"]), ctx.tolerances)
    if solution is None:
        return Result(Verdict.INCONCLUSIVE, "REGION", "no candidate certificate (O23) to check on the box")
    return region_check(ctx, candidate_params(point, solution), "candidate V_c (O23)")
