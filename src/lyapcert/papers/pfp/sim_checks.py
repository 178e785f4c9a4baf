"""Simulation obligations of paper 001 (O10, O25, O26) and the `lyapcert simulate` report with its figures."""

from __future__ import annotations


import numpy as np

from lyapcert.papers.pfp.lyapunov import lyapunov_rate, lyapunov_value
from lyapcert.papers.pfp.model_checks import physical_equilibrium, loop_for_environment
from lyapcert.papers.pfp.negativity import exact_hurwitz, scan_table, tilt_table
from lyapcert.papers.pfp.simulation import e3_runs, errors, main_runs, scan_runs, settings_text
from lyapcert.models.quaternion import qconj, qmul
from lyapcert.core.offline import NOT_RUN_OFFLINE, is_offline
from lyapcert.core.results import Result, Verdict
from lyapcert.core.timing import timed
from lyapcert.engine.simulate import choose_horizon, monotonicity
from lyapcert.exact.hurwitz import right_half_plane
from lyapcert.papers.pfp.plots import run_figures

__all__ = ["e3_equilibria", "convergence", "scan_convergence", "certificate_along_runs", "pfp_simulation_report",
           "run_summary"]


# ------------------------------------------------------------------------------------------------ O10


@timed
def e3_equilibria(ctx) -> Result:
    loop = loop_for_environment(ctx.loop, "E3")
    runs = e3_runs(loop, tolerances=ctx.tolerances)
    finals = []
    for run in runs:
        e = errors(run)
        q = run.quaternion()[-1]
        finals.append({"run": run.label, "q(T)": q.tolist(), "p(T)": run.X[-1, 4:7].tolist(),
                       "|w(T) − w_d|": float(np.abs(e["wrench"][-1]).max()), "|ν(T)|": float(np.abs(run.X[-1, 7:13]).max()),
                       "status": run.status})
    q0 = runs[0].quaternion()[-1]
    spread = max(2 * np.arccos(min(1.0, abs(float(np.dot(q0, r.quaternion()[-1]))))) for r in runs)
    settled = all(f["|ν(T)|"] < 1e-6 and f["|w(T) − w_d|"] < 1e-6 for f in finals)
    # the family is exact: any configuration with δ = K⁻¹w_d and I_w = −K_I⁻¹K_Pd_T is an equilibrium
    p_shift = tuple(v + (1 if i == 0 else 0) * type(v)(1, 10) for i, v in enumerate(loop.p_inf))
    exact_a = physical_equilibrium(loop, loop.q_inf, loop.p_inf)
    exact_b = physical_equilibrium(loop, loop.q_inf, p_shift)
    details = {"runs": finals, "largest angle between final orientations [rad]": float(spread),
               "integrator": settings_text(ctx.tolerances), "exact equilibria (T_d and T_d + 0.1 m e1)": [exact_a, exact_b]}
    if exact_a["w(T) = w_d"] and exact_b["w(T) = w_d"] and settled:
        return Result(Verdict.REFUTED, "EXACT + SIM",
                      f"with full-rank E3, 'an equilibrium T∞ exists' does not pick out a point: every T with δ = K⁻¹w_d "
                      f"is an equilibrium (the witness: two of them, T_d and T_d + 0.1 m e1, checked exactly); in "
                      f"confirmation, the three runs settle (|ν| < 1e-6, |w − w_d| < 1e-6) at orientations up to "
                      f"{spread:.2e} rad apart, depending on ω(0)",
                      witness={"equilibria": [exact_a, exact_b], "final orientations": [f["q(T)"] for f in finals]},
                      details=details)
    return Result(Verdict.INCONCLUSIVE, "SIM", "the E3 runs did not settle within the horizon", details=details)


# ------------------------------------------------------------------------------------------------ O25


def run_summary(run, A_r_rate=None) -> dict:
    lp = run.loop
    z, eta, R = lp.z_of(run.X)
    norm = np.linalg.norm(z, axis=-1)
    e = errors(run)
    q_t = qmul(run.quaternion(), qconj(np.array([float(v) for v in lp.q_d])))
    half = len(run.t) // 2
    tail = norm[half:] > 1e-11
    rate = float(np.polyfit(run.t[half:][tail], np.log(norm[half:][tail]), 1)[0]) if tail.sum() > 10 else None
    envelope = np.maximum.accumulate(norm[::-1])[::-1]  # sup of |z| over [t, T]
    # decay demanded: 1e-3 of |z(0)|, or half the linear prediction's decade count on slow loops
    target = max(1e-3, float(np.exp(0.5 * A_r_rate * run.t[-1]))) if A_r_rate is not None and A_r_rate < 0 else 1e-3
    converged = bool(norm[-1] <= target * max(norm[0], 1e-12) and envelope[-1] <= envelope[0]
                     and (rate < 0 if rate is not None else norm[-1] < 1e-9) and run.status == "ok")
    return {"run": run.label, "status": run.status, "horizon": float(run.t[-1]), "|z(0)|": float(norm[0]),
            "|z(T)|": float(norm[-1]), "converged": converged, "required |z(T)|/|z(0)|": target,
            "final errors": {"|p̂|": float(np.abs(e["position"][-1]).max()), "angle(R̂)": float(e["angle"][-1]),
                             "|w − w_d|": float(np.abs(e["wrench"][-1]).max())},
            "fitted decay rate of |z| (second half)": rate, "max Re eig A_r": A_r_rate,
            "η̃ (product q ⊗ q_d*)": {"min": float(q_t[:, 0].min()), "changes sign": bool(
                (q_t[:, 0] > 0).any() and (q_t[:, 0] < 0).any())},
            "η̃ (shortest)": "≥ 0 by construction", "quaternion norm drift": run.norm_drift(), "seconds": run.seconds}


def _along(run, params):
    lp = run.loop
    z, eta, R = lp.z_of(run.X)
    zdot, eta_dot = lp.physical_zdot(run.X)
    V = lyapunov_value(lp, params, z, eta, R)
    Vd = lyapunov_rate(lp, params, z, eta, R, zdot, eta_dot)
    positive = Vd > 1e-9 * max(1.0, abs(V[0]))
    return V, Vd, {"monotonicity": monotonicity(V), "fraction of samples with V̇ > 0": float(positive.mean()),
                   "first time V̇ > 0": float(run.t[np.argmax(positive)]) if positive.any() else None}


def _unstable_on_M(hv: dict, claim: str) -> Result:
    """A_r with an eigenvalue in the open right half-plane, decided exactly: T∞ is unstable relative to M."""
    return Result(Verdict.REFUTED, "EXACT (Routh–Hurwitz of A_r) + SIM",
                  f"{claim}: A_r, the linearisation of the loop on M at T∞, has an eigenvalue in the open right "
                  f"half-plane, shown exactly (Routh–Hurwitz over the rationals; max Re eig ≈ {hv['max_real_part']:.4g}): "
                  "T∞ is unstable relative to M, so the loop does not converge to it",
                  witness={"A_r charpoly": hv["charpoly"], "routh_first_column": hv["first_column"],
                           "eigenvalues (float)": [[e.real, e.imag] for e in hv["eigenvalues"]]},
                  refutes_conclusion=True)


@timed
def convergence(ctx) -> Result:
    """O25: the main and small runs converge. Refuted only by A_r unstable exactly (then the runs confirm it; offline
    it re-derives without them); a run that has not converged by its horizon is inconclusive."""
    loop = ctx.loop
    hv = exact_hurwitz(loop)
    rate = hv["max_real_part"]
    claim = "q → q∞, p → p∞, w → w_d"
    if right_half_plane(hv) and is_offline():
        refuted = _unstable_on_M(hv, claim)
        refuted.details["simulation"] = NOT_RUN_OFFLINE
        return refuted
    main, small = main_runs(loop, float(ctx.gains["simulation.t_final"]), ctx.tolerances)
    rows = [run_summary(r, rate) for r in (main, small)]
    for r, run in zip(rows, (main, small)):
        r["V of the gain set's Π (not a certificate, O17)"] = _along(run, ctx.setting.params)[2]
    ok = all(r["converged"] and r["status"] == "ok" for r in rows)
    details = {"runs": rows, "integrator": settings_text(ctx.tolerances), "initial conditions": "spec §7 (main: 0.4 rad about "
               "(0.3, 1, 0.2), p(0) = p∞ − (0.05, −0.04, 0.02); small: 0.05 rad, p∞ − (0.005, −0.004, 0.002))",
               "A_r (exact Routh–Hurwitz)": {"stable": hv["stable"], "max Re eig": rate}}
    msg = ("; ".join(f"{r['run']}: |z| {r['|z(0)|']:.3g} → {r['|z(T)|']:.2e} in {r['horizon']:g} s, fitted rate "
                     f"{r['fitted decay rate of |z| (second half)']:.3g}/s (max Re eig A_r {rate:.3g})" if r[
                         'fitted decay rate of |z| (second half)'] is not None else f"{r['run']}: converged to round-off"
                     for r in rows))
    if ok:
        return Result(Verdict.HOLDS_NUMERICALLY, "SIM", f"{claim}: {msg}", details=details)
    failing = [{"run": r["run"], "initial state": run.X[0].tolist(), "|z(0)|": r["|z(0)|"], "|z(T)|": r["|z(T)|"],
                "horizon": r["horizon"], "status": r["status"]}
               for r, run in zip(rows, (main, small)) if not (r["converged"] and r["status"] == "ok")]
    details["runs that do not converge"] = failing
    if right_half_plane(hv):
        refuted = _unstable_on_M(hv, claim)
        refuted.message += f"; the runs confirm it: {msg}"
        refuted.details = details
        return refuted
    worst = max(failing, key=lambda f: f["|z(T)|"] / max(f["|z(0)|"], 1e-300))
    choice = choose_horizon(hv["eigenvalues"], worst["horizon"], ctx.tolerances)
    needed = choice.needed(worst["|z(T)|"] / max(worst["|z(0)|"], 1e-300), 1e-3)
    mode = (f"A_r's slowest mode has Re s = {rate:.4g}, so the run would need a horizon of about {needed:.4g} s"
            if needed is not None else f"A_r's slowest mode has Re s = {rate:.4g} ≥ 0 in floating point, and the "
            "exact Routh array shows no eigenvalue in the open right half-plane")
    return Result(Verdict.INCONCLUSIVE, "SIM", f"{claim}: inconclusive: a run has not converged at its horizon, and a "
                  f"finite horizon refutes no limit ({mode}): {msg}", details=details)


@timed
def scan_convergence(ctx) -> Result:
    if ctx.gains["simulation.scope"] != "full":
        return Result(Verdict.INCONCLUSIVE, "SIM", "not run: simulation.scope = main (set 'full' for the O26 scan runs)")
    loop = ctx.loop
    rows, _ = scan_table(loop, int(ctx.gains["scan.points"]), ctx.tolerances)
    tilts = tilt_table(loop, int(ctx.gains["scan.tilt_points"]), ctx.tolerances)
    entries = [(f"{name} = {e['value']:.4g}", e) for name, es in rows.items() for e in es] + \
        [(f"tilt = {t['tilt']:.3g}", t) for t in tilts]
    runs = scan_runs([e["loop"] for _, e in entries], [label for label, _ in entries], tolerances=ctx.tolerances)
    table, disagree = [], []
    for (label, entry), run in zip(entries, runs):
        z, _, _ = run.loop.z_of(run.X)
        norm = np.linalg.norm(z, axis=-1)
        half = len(run.t) // 2
        rate = float(np.polyfit(run.t[half:], np.log(np.maximum(norm[half:], 1e-300)), 1)[0])
        predicted = entry["max Re eig A_r"]
        table.append({"case": label, "max Re eig A_r": predicted, "|z(0)|": float(norm[0]), "|z(8 s)|": float(norm[-1]),
                      "fitted rate of |z| on [4, 8] s": rate, "status": run.status})
        if run.status.startswith("diverged"):
            rate = float("inf")
            table[-1]["fitted rate of |z| on [4, 8] s"] = "diverged"
        if abs(predicted) > 0.05 and (rate < 0) != (predicted < 0):
            disagree.append(label)
    # a fitted rate of a floating-point run is no witness: a disagreement with A_r's eigenvalues is reported, and
    # refutes nothing (A_r's own stability is decided exactly by O19–O21)
    return Result(Verdict.HOLDS_NUMERICALLY if not disagree else Verdict.INCONCLUSIVE, "SIM",
                  f"{len(table)} scan runs from the small initial condition (8 s): the sign of the fitted rate of |z| on "
                  f"[4, 8] s matches the sign of max Re eig(A_r) wherever |max Re eig| > 0.05" if not disagree else
                  f"the fitted rates of floating-point runs disagree in sign with A_r's eigenvalues at {disagree[:5]}; "
                  "a fitted rate is no witness, so this refutes nothing",
                  details={"runs": table, "integrator": settings_text(ctx.tolerances), "seconds": runs[0].seconds,
                           "disagreeing": disagree})


def certificate_along_runs(params_of, label: str):
    """V and V̇ of a certificate along the main and small runs (O25 for a certificate)."""
    @timed
    def check(ctx) -> Result:
        params = params_of(ctx)
        if params is None:
            return Result(Verdict.INCONCLUSIVE, "SIM", f"no {label} to evaluate")
        main, small = main_runs(ctx.loop, float(ctx.gains["simulation.t_final"]), ctx.tolerances)
        rows = {}
        for run in (main, small):
            _, _, info = _along(run, params)
            rows[run.label] = info
        clean = all(r["first time V̇ > 0"] is None for r in rows.values())
        # V̇ here is the floating-point formula along floating-point runs: a positive value is reported, not a
        # witness (O22 re-evaluates V̇ of the certificate at 60 digits; O23's region is certified, O22-sublevel)
        return Result(Verdict.HOLDS_NUMERICALLY if clean else Verdict.INCONCLUSIVE, "SIM",
                      f"{label}: V̇ < 0 along both runs" if clean else f"{label}: V̇ > 0 in floating point along a run "
                      f"(main run: first at t = {rows['main run']['first time V̇ > 0']}, fraction "
                      f"{rows['main run']['fraction of samples with V̇ > 0']:.3f}); not re-evaluated at 50 digits, so "
                      "no witness", details={"runs": rows})
    return check


# ------------------------------------------------------------------------------------------------ simulate


def pfp_simulation_report(ctx, certificate=None) -> dict:
    loop = ctx.loop
    main, small = main_runs(loop, float(ctx.gains["simulation.t_final"]), ctx.tolerances)
    rate = exact_hurwitz(loop)["max_real_part"]
    rows = [run_summary(r, rate) for r in (main, small)]
    lines = []
    for r in rows:
        lines.append(f"{r['run']:10s} T = {r['horizon']:g} s: |z| {r['|z(0)|']:.3g} → {r['|z(T)|']:.2e}, "
                     f"|p̂| {r['final errors']['|p̂|']:.1e}, angle {r['final errors']['angle(R̂)']:.1e} rad, "
                     f"|w − w_d| {r['final errors']['|w − w_d|']:.1e}, norm drift {r['quaternion norm drift']:.1e}, "
                     f"η̃(product) min {r['η̃ (product q ⊗ q_d*)']['min']:.3f}")
    curves = {"V (gain set's Π)": _along(main, ctx.setting.params)[:2]}
    if certificate is not None:
        curves[certificate[0]] = _along(main, certificate[1])[:2]
    ok = all(r["converged"] for r in rows)

    def plot(directory, title):

        return run_figures(main, curves, directory, title)

    return {"lines": lines, "summary": {"runs": rows}, "assumptions": {
        "integrator": settings_text(ctx.tolerances), "readings": loop.readings.describe(), "setting": "; ".join(ctx.setting.describe())},
        "plot": plot, "ok": ok, "why": [f"run {r['run']} did not converge" for r in rows if not r["converged"]]}
