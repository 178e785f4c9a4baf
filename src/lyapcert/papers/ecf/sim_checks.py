"""Simulation obligations of paper 000 (O10 along runs, O19, O34–O38) and the
`lyapcert simulate` report with Figs. 1–3 plus observer-error and V traces.

Runs are cached per (gains, reading, reference, λd, horizon) so the three proofs
and their obligations share one paper run.
"""

from __future__ import annotations

import numpy as np
import sympy
from scipy.optimize import brentq

from lyapcert.papers.ecf.example import ObserverReading, tracking_lyapunov_matrix, tracking_matrix
from lyapcert.papers.ecf.simulation import (
    REFERENCES, cached_controller, cached_run, dae_run, initial_algebraic_values, paper_run,
    plant_reduced, run_key, run_settings, simulate_reduced,
)
from lyapcert.core.errors import ModelError
from lyapcert.core.expression_reader import as_sympy
from lyapcert.core.results import Result, Verdict
from lyapcert.engine.execution import batch_map
from lyapcert.engine.simulate import envelope_test
from lyapcert.certify.observer_lmi import max_decay_certificate, observer_certificate
from lyapcert.exact.hurwitz import hurwitz_verdict
from lyapcert.papers.ecf.example import S
from lyapcert.papers.ecf.observer import error_dynamics
from lyapcert.papers.ecf.observer_checks import refined_vertices
from lyapcert.papers.ecf.plots import paper_figures
from lyapcert.papers.ecf.transform_checks import reductions_match

__all__ = ["loop_along_runs", "a_posteriori", "initial_values", "figures_claim",
           "dae_cross_check", "sensitivity", "basin", "ecf_simulation_report"]



def _accepted(ctx):
    """Readings O1 accepts (computed here when the simulation runs without the proof's obligations)."""
    o1 = ctx.results.get("O1")
    if o1 is None:

        o1 = reductions_match(ctx)
    return [tuple(p) for p in o1.value["accepted"]]


def _settings_text(tolerances):
    d = run_settings(tolerances)
    return (f"{d['method']}, rtol {d['rtol']}, atol {d['atol']}, max_step {d['max_step']}, {d['samples']} samples; "
            f"loop margin {d['loop_margin']}; Baumgarte α = {d['baumgarte_alpha']}")


def loop_along_runs(ctx) -> Result:
    """O10 (SIM part): |κ| < 1 − 1e-3 at every sample of the paper run."""
    run = paper_run(ctx)
    kmax = float(np.max(np.abs(run.signals["kappa"])))
    ok = run.events[0] is None
    # an event of a floating-point run is not a state the loop provably reaches: reported, never a witness
    return Result(Verdict.HOLDS_NUMERICALLY if ok else Verdict.INCONCLUSIVE, "SIM",
                  f"max |κ| along the paper run = {kmax:.4g}" if ok else f"the floating-point paper run stops at the "
                  f"event {run.events[0]}; a floating-point run is no witness that the loop reaches it",
                  value={"max_abs_kappa": kmax}, details={"integrator": _settings_text(ctx.tolerances),
                                                          "event": run.events[0]})


def a_posteriori(ctx) -> Result:
    """O19: the box of (ẋ2, v̂, u1) the paper run visits on [t*, T]; earliest t* with a refined certificate."""

    run = paper_run(ctx)
    t = run.t
    structure = None
    tried = []
    for t_star in np.arange(0.0, float(t[-1]) - 1.0, 0.5):
        mask = t >= t_star
        W = float(max(np.abs(run.states["x2dot"][mask]).max(), np.abs(run.states["vhat"][mask]).max()))
        u_lo, u_hi = float(run.signals["u1"][mask].min()), float(run.signals["u1"][mask].max())
        # the visited box, widened by 1 % and rounded outward to 4 decimals
        Wq = sympy.Rational(str(np.ceil((W * 1.01 + 1e-3) * 1e4) / 1e4))
        lo = sympy.Rational(str(np.floor((u_lo - 0.01 * abs(u_lo) - 1e-3) * 1e4) / 1e4))
        hi = sympy.Rational(str(np.ceil((u_hi + 0.01 * abs(u_hi) + 1e-3) * 1e4) / 1e4))
        cert = observer_certificate(refined_vertices(ctx, Wq, lo, hi), structure=structure, tolerances=ctx.tolerances)
        tried.append({"t*": float(t_star), "W": str(Wq), "u1": [str(lo), str(hi)], "certificate": cert.feasible})
        if cert.feasible:
            _, best = max_decay_certificate(refined_vertices(ctx, Wq, lo, hi), structure=structure, iterations=10,
                                            tolerances=ctx.tolerances)
            P = np.array([[float(v) for v in row] for row in best.P])
            e = np.stack([run.states["x2dot"][:, 0] - run.states["vhat"][:, 0],
                          run.states["x2"][:, 0] - run.states["xhat2"][:, 0]], axis=1)
            V = np.einsum("ti,ij,tj->t", e, P, e)
            window = (t >= t_star) & (V > 1e-20)
            observed = float(-np.polyfit(t[window], np.log(V[window]), 1)[0]) if window.sum() > 10 else None
            return Result(Verdict.HOLDS_NUMERICALLY, "LMI on a SIM-visited box",
                          f"certificate from t* = {t_star:g} s on |ẋ2|, |v̂| ≤ {float(Wq):.4g}, u1 ∈ [{float(lo):.4g}, "
                          f"{float(hi):.4g}]: certified rate α* ≥ {float(best.alpha):.4g}, observed decay of eᵀPe "
                          f"{observed if observed is None else round(observed, 4)}",
                          value={"t_star": float(t_star), "alpha": best.alpha, "observed_rate": observed,
                                 "P": best.P}, details={"tried": tried},
                          certificates=best.certificates)
    return Result(Verdict.INCONCLUSIVE, "LMI on a SIM-visited box", "no t* admits a certificate",
                  details={"tried": tried})


def initial_values(ctx) -> Result:
    """O35: λ(0), λ̂(0), u1(0) from the printed differential state under each reading, against λ(0) = 4, λ̂(0) = 3."""
    key = run_key(ctx)
    x0 = np.array(key[4])
    target = (float(ctx.gains["initial.lambda"]), float(ctx.gains["initial.lambdahat"]))
    tried = []
    for cubic in ("matched", "printed"):
        for g3 in (1, 2):
            reading = ObserverReading(u2_cubic=cubic, g3_factor=g3)
            values = initial_algebraic_values(cached_controller(key[0], reading), x0, reference=ctx.reference,
                                              lamd=float(ctx.lamd))
            for root in values["roots"]:
                tried.append({"lamhat0": "algebraic", "u2_cubic": cubic, "Habs": "abs-u1", "G3o factor": g3,
                              **root})
            # lag(τ): the controller sees a filter state λ̂_f(0) = 3; λ and the algebraic λ̂ follow from u1 with it
            lag = cached_controller(key[0], reading, 0.01)
            xh, vh, s = x0[2], x0[3], x0[0] + x0[1] - x0[2] - x0[3]
            ref = [np.array([float(np.asarray(r))]) for r in REFERENCES[ctx.reference][0](0.0)]
            out = lag.evaluate(np.array([xh]), np.array([vh]), np.array([s]), ref, float(ctx.lamd),
                               np.array([target[1]]))
            acc, lam_of = plant_reduced()
            u1, u2 = float(out["u1"][0]), float(out["u2"][0])
            a = float(acc(x0[0], x0[1], u1, u2))
            tried.append({"lamhat0": "lag(0.01)", "u2_cubic": cubic, "Habs": "abs-u1", "G3o factor": g3, "u1": u1,
                          "u2": u2, "lambdahat": target[1], "lambdahat (48)": float(out["lamhat"][0]),
                          "lambda": float(lam_of(x0[0], x0[1], u1, u2, a)), "note": "λ̂(0) = 3 imposed by the filter"})
    tried.extend(_norm_u_roots(key, x0, ctx))
    match = [r for r in tried if abs(r["lambda"] - target[0]) < 1e-6 and abs(r["lambdahat"] - target[1]) < 1e-6]
    if match:
        return Result(Verdict.HOLDS_NUMERICALLY, "SIM (algebraic solve)", f"reading(s) reproducing λ(0) = {target[0]:g}, "
                      f"λ̂(0) = {target[1]:g}: {match}", details={"tried": tried})
    # the floating-point solve found no match; the refutation is the exact one, every reading's every loop root
    # solved again from the exact initial state and compared at 50 digits
    exact = _exact_initial_values(ctx)
    details = {"tried (floating point)": tried, "exact": exact}
    target_exact = (as_sympy(ctx.gains["initial.lambda"]), as_sympy(ctx.gains["initial.lambdahat"]))
    close = [r for r in exact if abs(sympy.N(r["lambda"] - target_exact[0], 50)) < 1e-6
             and abs(sympy.N(r["lambdahat"] - target_exact[1], 50)) < 1e-6]
    if close:
        return Result(Verdict.INCONCLUSIVE, "EXACT (algebraic solve at t = 0)", "the floating-point solve finds no "
                      f"reading reproducing λ(0) = {target[0]:g}, λ̂(0) = {target[1]:g}, but the exact one does at "
                      f"{len(close)} root(s): the two disagree", details=_shown(details))
    consistent = next(r for r in exact if r["lamhat0"] == "algebraic" and r["u2_cubic"] == "matched"
                      and r["G3o factor"] == 1 and r["Habs"] == "abs-u1")
    return Result(Verdict.REFUTED, "EXACT (algebraic solve at t = 0)",
                  f"no reading reproduces λ(0) = {target[0]:g}, λ̂(0) = {target[1]:g}: each of the {len(exact)} loop "
                  f"roots of the readings tried, solved exactly from the printed initial state, is at least 1e-6 away "
                  f"(at 50 digits); the consistent values (default reading) are λ(0) = {float(consistent['lambda']):.6g}, "
                  f"λ̂(0) = {float(consistent['lambdahat']):.6g}, u1(0) = {float(consistent['u1']):.6g}",
                  witness={"consistent (exact)": _shown(consistent)}, details=_shown(details))


def _shown(value):
    """Exact sympy numbers as text (and their 20-digit values), for a report."""
    if isinstance(value, dict):
        return {k: _shown(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_shown(v) for v in value]
    if isinstance(value, sympy.Basic):
        return value if value.is_Rational else {"exact": str(value), "value": str(sympy.N(value, 20))}
    return value


def _exact_initial_values(ctx) -> list:
    """λ(0), λ̂(0), u1(0) of every reading and every root of its loop, from the exact initial state (the gain file's
    rationals, the reference at t = 0): the loop a·u1 − β|u1| = r solved on its sign branches in rational arithmetic,
    the lag(0.01) reading with λ̂(0) = 3 imposed, and the norm-u loop a·u1 − β‖u‖ = r (u2 affine in u1) from its
    squared quadratic with sympy's exact roots, each kept where a·u1 − r has β's sign."""
    from lyapcert.papers.ecf.example import LAM, U1, U2, printed_controller, printed_reduced
    from lyapcert.papers.ecf.observer import loop_coefficients
    from lyapcert.papers.ecf.simulation import SIGMA, measured

    g = cached_controller(run_key(ctx)[0]).g
    x2, v, xh, vh = (as_sympy(ctx.gains[f"initial.{k}"]) for k in ("x2", "x2dot", "xhat2", "vhat"))
    x2d = REFERENCES[ctx.reference][1]
    t = next(iter(x2d.free_symbols), sympy.Symbol("t"))
    point = {S.xh: xh, S.vh: vh, SIGMA: x2 + v - xh - vh, S.x2d: x2d.subs(t, 0), S.v2d: sympy.diff(x2d, t).subs(t, 0),
             S.a2d: sympy.diff(x2d, t, 2).subs(t, 0), S.lamd: as_sympy(ctx.lamd)}
    plant = printed_reduced()
    lam_of = sympy.solve(plant["(43)"], LAM)[0]

    def lam(u1, u2):
        acc = plant["x2ddot"][0].subs({S.x2: x2, S.v: v, U1: u1, U2: u2})
        return sympy.expand(lam_of.subs({S.x2: x2, S.v: v, U1: u1, U2: u2, S.a: acc}))

    rows = []
    for cubic in ("matched", "printed"):
        for g3 in (1, 2):
            reading = ObserverReading(u2_cubic=cubic, g3_factor=g3)
            loop, ctl = loop_coefficients(g, reading), printed_controller(g, reading)
            a, beta, r = (measured(e).subs(point) for e in (loop.a, loop.beta, loop.r))
            u2_of = measured(ctl["u2"]).subs(point)
            for sign in (1, -1):
                slope = a - beta * sign
                if slope == 0:
                    continue
                u1 = r / slope
                if (u1 >= 0) != (sign > 0):
                    continue
                u2 = u2_of.subs(U1, u1)
                lamhat = measured(loop.lamhat_of_u1).subs(point).subs({U1: u1, S.abs_u: abs(u1)})
                rows.append({"lamhat0": "algebraic", "u2_cubic": cubic, "Habs": "abs-u1", "G3o factor": g3,
                             "u1": u1, "u2": u2, "lambdahat": lamhat, "lambda": lam(u1, u2)})
            lamhat = as_sympy(ctx.gains["initial.lambdahat"])
            u1 = measured(ctl["u1"]).subs(point).subs(S.lamhat, lamhat)
            u2 = u2_of.subs(U1, u1)
            rows.append({"lamhat0": "lag(0.01)", "u2_cubic": cubic, "Habs": "abs-u1", "G3o factor": g3, "u1": u1,
                         "u2": u2, "lambdahat": lamhat, "lambda": lam(u1, u2)})
    reading = ObserverReading()
    loop, ctl = loop_coefficients(g, reading), printed_controller(g, reading)
    a, beta, r = (measured(e).subs(point) for e in (loop.a, loop.beta, loop.r))
    u2_of = measured(ctl["u2"]).subs(point)
    if sympy.degree(u2_of, U1) > 1 or beta == 0:
        raise ModelError("the norm-u loop is not a quadratic in u1 here")
    u = sympy.Symbol("u", real=True)
    norm2 = u**2 + u2_of.subs(U1, u) ** 2
    for u1 in sympy.solve(sympy.expand((a * u - r) ** 2 - beta**2 * norm2), u):
        if not u1.is_real or sympy.sign(sympy.N(a * u1 - r, 50)) not in (0, sympy.sign(beta)):
            continue
        u2 = u2_of.subs(U1, u1)
        lamhat = measured(loop.lamhat_of_u1).subs(point).subs({U1: u1, S.abs_u: sympy.sqrt(norm2.subs(u, u1))})
        rows.append({"lamhat0": "algebraic", "u2_cubic": "matched", "Habs": "norm-u", "G3o factor": 1, "u1": u1,
                     "u2": u2, "lambdahat": lamhat, "lambda": lam(u1, u2)})
    return rows


def _norm_u_roots(key, x0, ctx):
    """Habs = norm-u at t = 0: a·u1 − β‖u‖ = r with ‖u‖ = √(u1² + u2(u1)²) is nonlinear in u1; every sign change
    on a grid over [−1e4, 1e4] is refined by brentq and each root reported."""

    c = cached_controller(key[0])
    xh, vh, s = x0[2], x0[3], x0[0] + x0[1] - x0[2] - x0[3]
    ref = [float(np.asarray(r)) for r in REFERENCES[ctx.reference][0](0.0)]
    base = (xh, vh, s, *ref, float(ctx.lamd))
    a, beta, r = (float(np.asarray(f(*base, 0, 0, 0))) for f in (c._a, c._beta, c._r))
    norm = lambda u: float(np.hypot(u, float(np.asarray(c.u2_given_u1(*base, u, 0, 0)))))  # noqa: E731  (u2 has no |u1|)
    g = lambda u: a * u - beta * norm(u) - r  # noqa: E731
    grid = np.concatenate([-np.logspace(4, -4, 400), [0.0], np.logspace(-4, 4, 400)])
    values = [g(u) for u in grid]
    acc, lam_of = plant_reduced()
    out = []
    for u_lo, u_hi, g_lo, g_hi in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
        if g_lo == 0 or g_lo * g_hi < 0:
            u1 = brentq(g, u_lo, u_hi, xtol=1e-14) if g_lo != 0 else u_lo
            u2 = float(np.asarray(c.u2_given_u1(*base, u1, 0, 0)))
            acc_value = float(acc(x0[0], x0[1], u1, u2))
            out.append({"lamhat0": "algebraic", "u2_cubic": "matched", "Habs": "norm-u", "G3o factor": 1, "u1": u1,
                        "u2": u2, "lambdahat": float(np.asarray(c.lamhat_given_u1(*base, u1, norm(u1), 0))),
                        "lambda": float(lam_of(x0[0], x0[1], u1, u2, acc_value))})
    return out


def _errors(run, k=0):
    st, sg = run.states, run.signals
    return {"x̂2 − x2": st["xhat2"][:, k] - st["x2"][:, k], "x2 − x2d": st["x2"][:, k] - sg["x2d"][:, k],
            "v̂ − ẋ2": st["vhat"][:, k] - st["x2dot"][:, k], "ẋ2 − ẋ2d": st["x2dot"][:, k] - sg["v2d"][:, k],
            "λ̂ − λ": sg["lamhat"][:, k] - sg["lam"][:, k], "λ − λd": sg["lam"][:, k] - sg["lamd"][:, k]}


def _envelope(t, values, tolerances):
    return envelope_test(t, np.maximum(np.abs(values), 0), tolerances.sim_converged_error,
                         floor=tolerances.sim_window_floor)


def figures_claim(ctx) -> Result:
    """O36: Figs. 1–3 as an envelope test on each error of the paper run, with settling times and ranges."""
    run = paper_run(ctx)
    t = run.t
    parts, ok = {}, run.events[0] is None
    for name, values in _errors(run).items():
        env = _envelope(t, values, ctx.tolerances)
        big = np.flatnonzero(np.abs(values) > 0.02 * max(1e-12, float(np.abs(values).max())))
        parts[name] = {"passes": env["passes"], "last window max": env["last"],
                       "settling time (2 %)": float(t[big[-1]]) if big.size else 0.0}
        ok = ok and env["passes"]
    ranges = {k: [float(np.min(run.signals[k])), float(np.max(run.signals[k]))] for k in ("lam", "lamhat", "u1", "kappa")}
    decay = _observer_decay(ctx, run)
    failing = [k for k, v in parts.items() if not v["passes"]]
    # a floating-point run that stops at an event, or whose errors are not below 1e-3 by its horizon, refutes no
    # limit: the figures' claim is then unconfirmed, not refuted
    why = (f"the floating-point paper run stops at the event {run.events[0]}" if run.events[0] is not None else
           f"by the horizon ({float(t[-1]):g} s) the per-second maxima of {failing} have not decreased to below 1e-3")
    return Result(Verdict.HOLDS_NUMERICALLY if ok else Verdict.INCONCLUSIVE, "SIM",
                  "every error's per-second maximum decreases and ends below 1e-3" if ok else
                  f"envelope fails for {failing}: {why}; a floating-point run is no witness",
                  details={"errors": parts, "ranges": ranges, "observer decay": decay,
                           "integrator": _settings_text(ctx.tolerances), "failing": failing, "event": run.events[0]})


def _observer_decay(ctx, run):
    """Observed decay rate of ‖e‖ (log-linear fit where 1e-9 < ‖e‖, after 2 s) against the linearised prediction:
    −max Re λ of M(w̄, u1, |u1|) at the run's final state."""

    st = run.states
    ev, ex = st["x2dot"][:, 0] - st["vhat"][:, 0], st["x2"][:, 0] - st["xhat2"][:, 0]
    norm = np.hypot(ev, ex)
    window = (run.t > 2.0) & (norm > 1e-9)
    observed = float(-np.polyfit(run.t[window], np.log(norm[window]), 1)[0]) if window.sum() > 20 else None
    M = error_dynamics(ctx.g, ctx.reading)["M"]
    v, vh, u1 = st["x2dot"][-1, 0], st["vhat"][-1, 0], run.signals["u1"][-1, 0]
    at = {S.w: (v * v + v * vh + vh * vh) / 3, S.u1: u1, S.abs_u: abs(u1)}
    eig = np.linalg.eigvals(np.array(M.subs(at).evalf(), dtype=float))
    return {"observed rate of ‖e‖ [1/s]": observed, "linearised prediction −max Re λ(M) at the final state":
            float(-max(e.real for e in eig)), "final u1": float(u1)}


def dae_cross_check(ctx) -> Result:
    """O37: the DAE in q against the reduced run, for each reading O1 accepts."""
    run = paper_run(ctx)
    parts, ok = {}, True
    for pair in _accepted(ctx):
        d = dae_run(ctx, pair)
        gap_x = float(np.max(np.abs(d.states["x2"] - run.states["x2"][:, 0])))
        gap_l = float(np.max(np.abs(d.signals["lam"] - run.signals["lam"][:, 0])))
        drift = float(np.max(np.abs(d.signals["constraint"])))
        parts[f"{pair[0]}/{pair[1]}"] = {"max|q2 − x2|": gap_x, "max|λ_DAE − λ|": gap_l, "max|φ(q)|": drift}
        ok = ok and gap_x < 1e-6 and gap_l < 1e-5 and drift < 1e-8
    if not parts:
        return Result(Verdict.INCONCLUSIVE, "SIM", "no reading accepted by O1: no DAE to compare")
    disagreeing = {k: v for k, v in parts.items()
                   if not (v["max|q2 − x2|"] < 1e-6 and v["max|λ_DAE − λ|"] < 1e-5 and v["max|φ(q)|"] < 1e-8)}
    # two floating-point runs that disagree show that one of them (or both) is not the loop's solution, not which:
    # reported, never a witness (the reductions themselves are compared exactly by O1)
    return Result(Verdict.HOLDS_NUMERICALLY if ok else Verdict.INCONCLUSIVE, "SIM (DAE, Baumgarte)",
                  f"DAE against reduced run: {parts} (tolerances 1e-6 in x2, 1e-5 in λ, 1e-8 in φ)" +
                  ("" if ok else f"; the two floating-point runs disagree for {list(disagreeing)} (horizon "
                   f"{float(run.t[-1]):g} s{', the reduced run stops at the event ' + str(run.events[0]) if run.events[0] else ''}): "
                   "no witness"), details=parts)


def _sensitivity_runs(ctx):
    key = run_key(ctx)
    gk = key[0]
    zero_H = tuple(list(gk[:3]) + ["0"] + list(gk[4:]))
    cases = [("H = 0", (zero_H, *key[1:]), {}), ("λd = 0", key, {"lamd": 0.0}), ("λd = 4", key, {"lamd": 4.0}),
             ("const, T = 40", key, {"reference": "const", "t_final": 40.0}),
             ("sin, T = 40", key, {"reference": "sin", "t_final": 40.0}),
             ("ramp, T = 60", key, {"reference": "ramp", "t_final": 60.0}),
             ("u2_cubic = printed", key, {"reading": ObserverReading(u2_cubic="printed")}),
             ("lag(0.01)", key, {"lag": 0.01})]
    for g1, g2 in (("-1", "9/2"), ("1", "4"), ("2", "6"), ("1/2", "3"), ("5", "5")):  # spec §8 observer gains
        cases.append((f"observer ({g1}, {g2})", ((g1, g2, *gk[2:]), *key[1:]), {}))
    ctx.progress(f"{len(cases)} sensitivity runs")
    return batch_map(sensitivity_row, [(label, k, options, ctx.tolerances) for label, k, options in cases],
                     names=[f"sensitivity run {label}" for label, _, _ in cases])


def sensitivity_row(label, key, options, tolerances):
    """One sensitivity run's row (a unit of a batch: plain arguments, plain data back)."""
    try:
        run = cached_run(key, **options, divergence=tolerances.sim_record_divergence_bound, tolerances=tolerances)
        errs = _errors(run)
        final = {name: float(abs(v[-1])) for name, v in errs.items()}
        return {"case": label, "event": run.events[0], "final |errors|": final,
                "max |κ|": float(np.max(np.abs(run.signals["kappa"]))), "seconds": round(run.seconds, 2)}
    except Exception as exc:  # an integration failure is a result of the run, reported
        return {"case": label, "integration failed": str(exc)}


def sensitivity(ctx) -> Result:
    """O38: sensitivity runs, no expected outcome: every run is recorded with its events."""
    if ctx.gains["simulation.scope"] != "full":
        return Result(Verdict.INCONCLUSIVE, "SIM", "not run: the gain set asks for simulation.scope = paper-run")
    runs = _sensitivity_runs(ctx)
    failed = [r["case"] for r in runs if "integration failed" in r]
    return Result(Verdict.INCONCLUSIVE if failed else Verdict.HOLDS_NUMERICALLY, "SIM",
                  f"{len(runs)} sensitivity runs recorded" + (f"; integration failed for {failed}" if failed else ""),
                  details={"runs": runs})


def basin(ctx) -> Result:
    """O34: 24 seeded directions per radius, ‖e1(0)‖ = ‖e(0)‖ = r, r ∈ {δ/2 (certified), 0.25, 0.5, 1, 2, 4}."""
    if ctx.gains["simulation.scope"] == "paper-run":
        return Result(Verdict.INCONCLUSIVE, "SIM", "not run: the gain set asks for simulation.scope = paper-run")
    o29 = ctx.results.get("O29")
    delta = float(o29.value["delta"]) if o29 is not None and o29.value and o29.value.get("delta") else None
    radii = ([delta / 2] if delta else []) + [0.25, 0.5, 1.0, 2.0, 4.0]
    rng = np.random.default_rng(20261212)
    x2d0, v2d0, _ = (float(np.asarray(r)) for r in REFERENCES[ctx.reference][0](0.0))
    x0, labels = [], []
    for r in radii:
        for _ in range(24):
            d1, d2 = rng.normal(size=2), rng.normal(size=2)
            e1 = r * d1 / np.linalg.norm(d1)
            e = r * d2 / np.linalg.norm(d2)
            v, x2 = v2d0 + e1[0], x2d0 + e1[1]
            x0.append([x2, v, x2 - e[1], v - e[0]])
            labels.append(r)
    run = simulate_reduced(cached_controller(run_key(ctx)[0]), np.array(x0), reference=ctx.reference, lamd=float(ctx.lamd),
                           settings={"t_final": float(ctx.gains["simulation.t_final"])}, label="basin",
                           tolerances=ctx.tolerances)
    rows = []
    certified_ok = True
    for r in radii:
        idx = [k for k, lab in enumerate(labels) if lab == r]
        converged, events = 0, 0
        for k in idx:
            err = max(abs(run.states["x2"][-1, k] - run.signals["x2d"][-1, k]),
                      abs(run.states["xhat2"][-1, k] - run.states["x2"][-1, k]))
            if run.events[k] is not None:
                events += 1
            elif err < 1e-3:
                converged += 1
        rows.append({"r": r, "converged": converged, "loop/divergence events": events, "runs": len(idx),
                     "r / δ": r / delta if delta else None})
        if delta and r == delta / 2 and converged < len(idx):
            certified_ok = False
    # without a certified δ there is no claim to test; the scan is then a report. A run inside δ that is not within
    # 1e-3 by its horizon (or stops at an event) is a floating-point run short of a limit: no witness either
    verdict = Verdict.HOLDS_NUMERICALLY if delta and certified_ok else Verdict.INCONCLUSIVE
    text = "; ".join(f"r = {row['r']:.3g}: {row['converged']}/{row['runs']} converge" for row in rows)
    return Result(verdict, "SIM (vectorised, seed 20261212)",
                  text if not delta or certified_ok else f"{text}; runs from r = δ/2 inside the certified region have "
                  "not converged by the horizon in floating point, which refutes no limit",
                  details={"radii": rows, "certified delta": delta})


def ecf_simulation_report(ctx) -> dict:
    """`lyapcert simulate`: the paper run, its DAE cross-check and the sensitivity runs, with figures."""
    run = paper_run(ctx)
    lines = [f"paper run ({run.settings['plant']}), reference {ctx.reference}, λd = {float(ctx.lamd):g}: "
             f"{'no event' if run.events[0] is None else run.events[0]}  ({run.seconds:.1f} s)"]
    for name, values in _errors(run).items():
        env = _envelope(run.t, values, ctx.tolerances)
        lines.append(f"  {name:10s} final {abs(values[-1]):.3e}  envelope {'passes' if env['passes'] else 'fails'}")
    daes = []
    for pair in _accepted(ctx):
        d = dae_run(ctx, pair)
        daes.append(d)
        lines.append(f"DAE {pair[0]}/{pair[1]}: max|q2 − x2| = {np.max(np.abs(d.states['x2'] - run.states['x2'][:, 0])):.3e}, "
                     f"max|λ_DAE − λ| = {np.max(np.abs(d.signals['lam'] - run.signals['lam'][:, 0])):.3e}, "
                     f"max|φ| = {np.max(np.abs(d.signals['constraint'])):.3e}")
    sens = _sensitivity_runs(ctx) if ctx.gains["simulation.scope"] == "full" else []
    for row in sens:
        lines.append(f"sensitivity {row['case']:20s} " + (f"failed: {row['integration failed']}"
                     if "integration failed" in row else
                     f"event {row['event']}, final |x2 − x2d| = {row['final |errors|']['x2 − x2d']:.2e}, "
                     f"|λ − λd| = {row['final |errors|']['λ − λd']:.2e}"))
    why = [] if run.events[0] is None else [f"the paper run stopped: {run.events[0]['kind']} at t = {run.events[0]['t']:.4g}"]
    why += [f"{name} leaves the envelope" for name, values in _errors(run).items()
            if not _envelope(run.t, values, ctx.tolerances)["passes"]]
    ok = not why

    def plot(directory, title):

        P1 = tracking_lyapunov_matrix(ctx.g).evalf() if hurwitz_verdict(tracking_matrix(ctx.g))["stable"] else None
        return paper_figures(run, daes, directory, title, P1=None if P1 is None else P1.tolist())

    return {"lines": lines, "summary": {"paper_run": {"events": run.events, "settings": run.settings},
                                         "sensitivity": sens},
            "assumptions": {"integrator": _settings_text(ctx.tolerances), "readings": "u2_cubic = matched (O8), Habs = abs-u1, "
                            "gain_sign = printed, G3o factor as printed, λ̂ algebraic",
                            "initial state": str(run_key(ctx)[4])},
            "plot": plot, "ok": ok, "why": why}
