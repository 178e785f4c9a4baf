"""Simulation evidence for observer-based tracking (paper 002, Sec. 4): the runs
of every plant, update-law reading and initial condition, integrated once per
verification and shared by the obligations that read them (O30–O32), with a
Radau cross-check, and the paper-style figures.

Simulation is sample evidence: a claim about the runs holds numerically at most, and two floating-point
integrators that agree on a run are still two floating-point runs, no witness. A failure they show is
reported and leaves the claim inconclusive; it never proves.
"""

from __future__ import annotations

import time
from pathlib import Path
import multiprocessing
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import sympy

from lyapcert.engine.execution import in_worker_process
from lyapcert.papers.vobcde.tracking import PDOT_READINGS
from lyapcert.core.results import Result, Verdict
from lyapcert.engine.compiled import LinearSolve
from lyapcert.engine.simulate import monotonicity, simulate_compiled
from lyapcert.engine.simulate import envelope_test
from lyapcert.papers.vobcde.simulation import INITIAL_CONDITIONS, RunCase

__all__ = ["simulation_outcome", "assumption2_along_runs", "initial_state_in_region", "simulation_claims",
           "known_robot_simulation", "plot_figures", "simulation_report"]

CROSS_CHECK_KEYS = ("E", "Edot", "qtilde_dot")


def _cases(ctx):
    plants = ctx.plants
    cases = [RunCase(f"{plant}, {reading}, ic {ic}", plants[plant], reading, ic)
             for plant in plants for reading in PDOT_READINGS for ic in INITIAL_CONDITIONS]
    ic = ctx.variants["ic"]
    controls = [RunCase(f"control: nominal, {r}, ic {ic}, friction off", plants["nominal"], r, ic, friction=False)
                for r in ("p26", "p45")]
    d = ctx.constant_d
    shown = "(" + ", ".join(str(v).replace("-", "−") for v in d) + ")"
    controls += [RunCase(f"control: nominal, {r}, ic {ic}, friction off, constant d = {shown}", plants["nominal"], r, ic,
                         friction=False, constant_d=d) for r in ("p26", "p45")]
    return cases, controls


def _last_second_max(record, key):
    t = record.signals["t"]
    mask = t >= t[-1] - 1.0
    return float(np.max(np.abs(record.signals[key][mask])))


def _summary(record, phi, Vm, tolerance, tolerances) -> dict:
    s = record.signals
    t = s["t"]
    H = s["H"]
    i_up = int(np.argmax(np.diff(H))) if H.size > 1 else 0
    speed_i = int(np.argmax(s["speed"]))
    rate_norm = np.linalg.norm(s["d_rate"], axis=1)
    rate_i = int(np.argmax(rate_norm))
    return {
        "label": record.case.label, "plant": record.case.plant, "reading": record.case.reading, "ic": record.case.ic,
        "friction": record.case.friction, "constant_d": list(record.case.constant_d),
        "envelope": {k: envelope_test(t, s[k], tolerance, floor=tolerances.sim_window_floor)
                     for k in ("E", "Edot", "qtilde_dot", "Ed")},
        "last_second_max": {k: _last_second_max(record, k) for k in ("E", "Edot", "qtilde_dot", "Ed", "qhat_dot", "qdot")},
        "sup_speed": float(s["speed"][speed_i]), "t_sup_speed": float(t[speed_i]), "Vm": float(Vm),
        "H": {"H0": float(H[0]), "H_final": float(H[-1]), "t_max_increase": float(t[i_up]),
              **monotonicity(H, tolerances)},
        "lumped_d": {"min": s["lumped_d"].min(axis=0).tolist(), "max": s["lumped_d"].max(axis=0).tolist(),
                     "sup_rate": float(rate_norm[rate_i]), "t_sup_rate": float(t[rate_i])},
        "y0": float(np.linalg.norm(np.concatenate([s["Edot"][0], s["qtilde_dot"][0], s["E"][0],
                                                   phi @ s["Edot"][0] - s["Ed"][0]]))),
        "integrator": {"method": record.method, **record.stats, "seconds": record.seconds},
    }


_ACTIVE = {}  # the simulator of the running verification, inherited by forked workers


def _run_group(cases, t_final, method, rtol, atol):
    return _ACTIVE["simulator"].run(cases, t_final, method=method, rtol=rtol, atol=atol)


def _groups(cases, controls, selected_ic):
    """Integration groups: a reading whose runs diverge forces tiny steps on everything stacked with it,
    so p26 (unstable for the paper's gains, O33) gets its own group; the Radau cross-check is a group too."""
    p26 = [c for c in cases if c.reading == "p26"]
    rest = [c for c in cases if c.reading != "p26"] + controls
    cross = [c for c in cases if c.reading == "p45" and c.ic == selected_ic]
    return [(p26, "DOP853"), (rest, "DOP853"), (cross, "Radau")]


def simulation_outcome(ctx) -> dict:
    """All runs, integrated once per context (DOP853, max_step 2e-4) plus a Radau cross-check of the
    proof's reading (p45) at the selected initial condition; groups run on up to two processes."""
    cache = ctx.objects.setdefault("_simulation_cache", {})
    if "outcome" in cache:
        return cache["outcome"]
    simulator = ctx.simulator.ensure()
    t_final = float(ctx.gains["simulation.t_final"])
    cases, controls = _cases(ctx)
    tol = ctx.tolerances
    groups = _groups(cases, controls, ctx.variants["ic"])
    ctx.progress(f"simulating {len(cases) + len(controls)} runs + {len(groups[-1][0])} Radau cross-checks "
                 f"(stacked, {min(2, len(groups))} processes)")
    started = time.perf_counter()
    _ACTIVE["simulator"] = simulator
    try:
        if in_worker_process():  # the cores are busy with other units already, and a worker must not fork
            results = []
            for i, (g, method) in enumerate(groups):
                results.append(_run_group(g, t_final, method, tol.sim_rtol, tol.sim_atol))
                ctx.progress(f"simulation group {i + 1}/{len(groups)} done ({time.perf_counter() - started:.0f} s)")
        else:
            with ProcessPoolExecutor(max_workers=2, mp_context=multiprocessing.get_context("fork")) as pool:
                futures = [pool.submit(_run_group, g, t_final, method, tol.sim_rtol, tol.sim_atol)
                           for g, method in groups]
                results = []
                for i, future in enumerate(futures):
                    results.append(future.result())
                    ctx.progress(f"simulation group {i + 1}/{len(futures)} done ({time.perf_counter() - started:.0f} s)")
    finally:
        _ACTIVE.clear()
    records = results[0] + results[1]
    phi = np.array(ctx.gains_obj.phi, dtype=float)
    Vm = float(ctx.gains["constants.Vm"])

    def summarise(record):
        return _summary(record, phi, Vm, float(ctx.gains["simulation.error_tolerance"]), tol)

    summaries = [summarise(r) for r in records]
    radau = {r.case.label: summarise(r) for r in results[2]}
    by_label = {r.case.label: r for r in records}
    cross = {label: {k: {"DOP853": _last_second_max(by_label[label], k), "Radau": s["last_second_max"][k]}
                     for k in CROSS_CHECK_KEYS + ("qdot",)} for label, s in radau.items()}
    agree = all(abs(v["DOP853"] - v["Radau"]) <= 1e-6 * max(1.0, abs(v["Radau"])) + 1e-9
                for entry in cross.values() for v in entry.values())
    order = {c.label: i for i, c in enumerate(cases + controls)}
    summaries.sort(key=lambda s: order[s["label"]])
    records.sort(key=lambda r: order[r.case.label])
    outcome = {"records": records, "summaries": summaries, "radau_summaries": radau, "cross_check": cross,
               "integrators_agree": agree,
               "t_final": t_final, "assumptions": ctx.simulation_assumptions,
               "controls": [c.label for c in controls], "seconds": time.perf_counter() - started}
    cache["outcome"] = outcome
    return outcome


def _main(summaries):
    return [s for s in summaries if not s["label"].startswith("control")]


def _d_spread(summary):
    return max(mx - mn for mn, mx in zip(summary["lumped_d"]["min"], summary["lumped_d"]["max"]))


def assumption2_along_runs():
    """O30: ḋ = 0 along the runs? The lumped d(t) = τ − Mn q̈ − Cn q̇ − Gn of each run. Both integrators (DOP853
    and the Radau cross-check) showing d varying along a run is reported, and leaves the claim inconclusive: a state
    where ḋ ≠ 0 at 50 digits would be a witness, but ḋ needs the third derivative of q through the plant's implicit
    solve and through the friction's sign and saturation, which no enclosure here evaluates."""

    def check(ctx) -> Result:
        outcome = simulation_outcome(ctx)
        rows = {s["label"]: s["lumped_d"] for s in outcome["summaries"]}
        controls = {s["label"]: s["lumped_d"]["sup_rate"] for s in outcome["summaries"] if s["label"].startswith("control")}
        details = {"runs": rows, "controls_sup_rate": controls}
        main = _main(outcome["summaries"])
        radau = outcome["radau_summaries"]
        checked = [s for s in main if s["label"] in radau]

        def varies(summary):
            scale = max(1.0, max(abs(v) for v in summary["lumped_d"]["max"] + summary["lumped_d"]["min"]))
            return _d_spread(summary) > 1e-1 * scale  # far above any integration error (cross-check: 1e-6)

        agreeing = [s for s in checked if varies(s) and varies(radau[s["label"]])]
        if agreeing:
            w = max(agreeing, key=_d_spread)
            r = radau[w["label"]]
            details["varying run"] = {"run": w["label"], "range_DOP853": [w["lumped_d"]["min"], w["lumped_d"]["max"]],
                                      "range_Radau": [r["lumped_d"]["min"], r["lumped_d"]["max"]],
                                      "t_sup_rate": w["lumped_d"]["t_sup_rate"]}
            return Result(Verdict.INCONCLUSIVE, "SIM (DOP853 and Radau agree on the run)",
                          f"along the run {w['label']} the lumped d ranges over "
                          f"{[f'[{a:.3g}, {b:.3g}]' for a, b in zip(w['lumped_d']['min'], w['lumped_d']['max'])]} "
                          f"(Radau: spread {_d_spread(r):.4g}), sup‖ḋ‖ ≈ {w['lumped_d']['sup_rate']:.4g}, in both "
                          "floating-point integrations (d depends on q̈ and on the friction); two agreeing floating-point "
                          "runs are no witness, and ḋ is not re-evaluated at a state at 50 digits",
                          margin=-_d_spread(w), details=details)
        if not any(varies(s) for s in main):
            return Result(Verdict.HOLDS_NUMERICALLY, "SIM", "the lumped disturbance is constant along every run",
                          details=details)
        return Result(Verdict.INCONCLUSIVE, "SIM", "d varies only on runs without an integrator cross-check",
                      details=details)

    return check


def initial_state_in_region(consts_name: str, get_radius):
    """O31: ‖y(0)‖ < r0 for the selected initial condition, both plants. ‖y(0)‖ is evaluated to 50 digits
    from the sympy model at the exact initial state; the simulation's float values of every ic are reported."""

    def check(ctx) -> Result:
        outcome = simulation_outcome(ctx)
        rbar, radius0 = get_radius(ctx, consts_name)
        table = {s["label"]: s["y0"] for s in _main(outcome["summaries"]) if s["reading"] == "p45"}
        if radius0 is None:
            return Result(Verdict.REFUTED, "EXACT arithmetic (r0) + initial states",
                          f"[{consts_name}] B is empty (r̄ ≤ 0 or κ ≤ 0): no initial state lies in B",
                          witness={"r0": None}, details={"y0_norms_float": table})
        ic = ctx.variants["ic"]
        simulator = ctx.simulator.ensure()
        exact = {f"{plant}, ic {ic}": simulator.initial_error_norm(RunCase(plant, ctx.plants[plant], "p45", ic))
                 for plant in ctx.plants}
        worst_label = max(exact, key=exact.get)
        worst = exact[worst_label]
        slack = sympy.Rational(1, 10**30) * (1 + worst)
        lo, hi = (sympy.Rational(radius0.lo.numerator, radius0.lo.denominator),
                  sympy.Rational(radius0.hi.numerator, radius0.hi.denominator))
        text = f"[{consts_name}] r0 ∈ {radius0}; max ‖y(0)‖ = {float(worst):.6g} ({worst_label}, 50 digits)"
        details = {"y0_norms_50_digits": {k: str(v) for k, v in exact.items()}, "y0_norms_float": table}
        if worst + slack < lo:
            return Result(Verdict.PROVED, "EXACT arithmetic (r0 bracket) vs 50-digit ‖y(0)‖", text + " < r0",
                          margin=float(lo - worst), details=details)
        if worst - slack > hi:
            return Result(Verdict.REFUTED, "EXACT arithmetic (r0 bracket) vs 50-digit ‖y(0)‖", text + " > r0: y(0) ∉ B",
                          margin=float(hi - worst), witness={"run": worst_label, "y0_norm": str(worst),
                                                             "r0": radius0.to_dict()}, details=details)
        return Result(Verdict.INCONCLUSIVE, "EXACT", text, details=details)

    return check


def simulation_claims():
    """O32 (a)–(e): convergence envelopes, Assumption 1, H non-increasing, Ed → 0, figure scales."""

    def check(ctx) -> Result:
        outcome = simulation_outcome(ctx)
        main = _main(outcome["summaries"])
        failures = {"(a) errors → 0": [], "(b) ‖q̇‖ ≤ Vm": [], "(c) H non-increasing": [], "(d) Ed → 0": []}
        for s in main:
            if not all(s["envelope"][k]["passes"] for k in ("E", "Edot", "qtilde_dot")):
                failures["(a) errors → 0"].append(s["label"])
            if s["sup_speed"] > s["Vm"]:
                failures["(b) ‖q̇‖ ≤ Vm"].append(s["label"])
            if not s["H"]["non_increasing"]:
                failures["(c) H non-increasing"].append(s["label"])
            if not s["envelope"]["Ed"]["passes"]:
                failures["(d) Ed → 0"].append(s["label"])
        figures = {s["label"]: {"position error (Figs. 4–5, 12–13; axes ±2 rad)": s["last_second_max"]["E"],
                                "estimated velocity (Figs. 6–7, 14–15; axes ±15 rad/s)": s["last_second_max"]["qhat_dot"],
                                "velocity error Ė (Figs. 8–9, 16–17; axes ±1e-3 rad/s)": s["last_second_max"]["Edot"],
                                "velocity error q̃̇": s["last_second_max"]["qtilde_dot"]}
                   for s in main if s["ic"] == ctx.variants["ic"]}
        details = {"failures": failures, "figure_scales_last_second": figures, "cross_check": outcome["cross_check"],
                   "integrators_agree": outcome["integrators_agree"], "assumptions": outcome["assumptions"],
                   "runs": {s["label"]: {k: s[k] for k in ("last_second_max", "sup_speed", "H", "envelope")} for s in main}}
        counts = {k: len(v) for k, v in failures.items()}
        text = "; ".join(f"{k}: fails in {n}/{len(main)} runs" for k, n in counts.items())
        # (b) and (c) are claims at finite times, but a run on which both floating-point integrators show the
        # failure is still no witness: a state where Ḣ > 0 at 50 digits would be one, and Ḣ needs the third
        # derivative of q through the plant's implicit solve and its friction (sign, saturation), which no enclosure
        # here evaluates. The agreement is reported.
        radau = outcome["radau_summaries"]
        agreeing = [(s, radau[s["label"]]) for s in main if s["label"] in radau
                    and (not s["H"]["non_increasing"] and not radau[s["label"]]["H"]["non_increasing"]
                         or s["sup_speed"] > s["Vm"] and radau[s["label"]]["sup_speed"] > s["Vm"])]
        if agreeing:
            s, r = agreeing[0]
            details["both integrators show (b) or (c) failing"] = {
                "run": s["label"], "H_increase": s["H"]["max_increase"], "H_increase_Radau": r["H"]["max_increase"],
                "t": s["H"]["t_max_increase"], "sup_speed": s["sup_speed"], "sup_speed_Radau": r["sup_speed"],
                "t_sup_speed": s["t_sup_speed"]}
        if any(counts.values()):
            also = (f"; on the run {agreeing[0][0]['label']} DOP853 and Radau agree that H rises or ‖q̇‖ exceeds Vm, "
                    "but two floating-point runs are no witness" if agreeing else "")
            return Result(Verdict.INCONCLUSIVE, "SIM", text + " (finite-horizon evidence cannot refute a limit" + also
                          + ")", details=details)
        return Result(Verdict.HOLDS_NUMERICALLY, "SIM", "every run meets (a)–(d)", details=details)

    return check


def known_robot_simulation(get_tracking, get_trajectory, get_plant, ics=("rest", "zero")):
    """O10 (SIM): the Sec. 3.1 controller on the physical nominal plant (Christoffel Coriolis), d = 0;
    E and Ė envelopes."""

    def check(ctx) -> Result:

        k, trajectory = get_tracking(ctx), get_trajectory(ctx)
        n = k.n
        signals = {**dict(zip(k.qd, trajectory.derivative(0))), **dict(zip(k.vd, trajectory.derivative(1))),
                   **dict(zip(k.ad, trajectory.derivative(2)))}
        M, b = k.plant_dynamics(get_plant(ctx))
        qddot = sympy.symbols(f"qddot1:{n + 1}", real=True)
        dynamics = LinearSolve(qddot, M, b.xreplace(signals))  # q̈ solved numerically, never through M⁻¹
        rows = list(k.qdot) + list(qddot)
        t_final = float(ctx.gains["simulation.t_final"])
        qd, vd = trajectory.numeric(0), trajectory.numeric(1)
        runs, ok = {}, True
        for ic in ics:
            x0 = np.concatenate([qd(0.0)[0] if ic == "rest" else np.zeros(n), np.zeros(n)])
            # Radau, not tolerances.sim_method: the envelope test reads window maxima down to 1e-10, where
            # LSODA's error floor makes the last windows stop decreasing
            run = simulate_compiled("Sec. 3.1 closed loop", trajectory.time, tuple(k.q) + tuple(k.qdot), rows, x0,
                                    t_final, solve=dynamics, method="Radau", tolerances=ctx.tolerances, samples=5001)
            E = qd(run.t) - run.x[:, :n]
            Ed = vd(run.t) - run.x[:, n:]
            tolerance = float(ctx.gains["simulation.error_tolerance"])
            floor = ctx.tolerances.sim_window_floor
            env = {"E": envelope_test(run.t, E, tolerance, floor=floor), "Edot": envelope_test(run.t, Ed, tolerance, floor=floor)}
            runs[f"ic {ic}"] = {"envelope": env, "seconds": run.seconds}
            ok &= env["E"]["passes"] and env["Edot"]["passes"]
        if ok:
            return Result(Verdict.HOLDS_NUMERICALLY, "SIM (Radau)",
                          f"E, Ė envelopes decrease to below tolerance in every run ({', '.join(ics)})", details={"runs": runs})
        return Result(Verdict.INCONCLUSIVE, "SIM (Radau)",
                      "not every envelope decreased below the tolerance within the horizon", details={"runs": runs})

    return check


def plot_figures(outcome, directory: Path, *, ic: str, title: str) -> list[Path]:
    """One PNG per figure group of the paper (positions, position errors, velocities, velocity errors)
    plus H(t): rows are (plant, joint), columns the ṗ readings, friction on, initial condition ``ic``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    directory.mkdir(parents=True, exist_ok=True)
    chosen = [r for r in outcome["records"] if r.case.ic == ic and r.case.friction and not r.case.constant_d]
    plants = list(dict.fromkeys(r.case.label.split(",")[0] for r in chosen))
    readings = list(dict.fromkeys(r.case.reading for r in chosen))
    grid = {(r.case.label.split(",")[0], r.case.reading): r for r in chosen}
    n = chosen[0].signals["q"].shape[1]
    groups = {
        "positions": ("q, qd [rad]", "Figs. 2–3, 10–11", lambda s, j: [(s["q"][:, j], "q"), (s["qd"][:, j], "qd")]),
        "position_errors": ("E [rad]", "Figs. 4–5, 12–13", lambda s, j: [(s["E"][:, j], "E")]),
        "velocities": ("q̇, estimate [rad/s]", "Figs. 6–7, 14–15",
                       lambda s, j: [(s["qdot"][:, j], "q̇"), (s["qhat_dot"][:, j], "estimate")]),
        "velocity_errors": ("Ė, q̃̇ [rad/s]", "Figs. 8–9, 16–17",
                            lambda s, j: [(s["Edot"][:, j], "Ė"), (s["qtilde_dot"][:, j], "q̃̇")]),
    }
    paths = []
    rows = [(p, j) for p in plants for j in range(n)]
    for name, (ylabel, figures, series) in groups.items():
        fig, axes = plt.subplots(len(rows), len(readings), figsize=(4.2 * len(readings), 2.3 * len(rows)),
                                 squeeze=False, sharex=True)
        for r, (plant, j) in enumerate(rows):
            for c, reading in enumerate(readings):
                ax, record = axes[r][c], grid[(plant, reading)]
                for values, label in series(record.signals, j):
                    ax.plot(record.signals["t"], values, label=label, lw=0.8)
                ax.set_title(f"{plant}, ṗ {reading}, joint {j + 1}", fontsize=8)
                if c == 0:
                    ax.set_ylabel(ylabel, fontsize=8)
                ax.tick_params(labelsize=7)
                ax.grid(alpha=0.3)
                if r == 0 and c == 0:
                    ax.legend(fontsize=7)
        for ax in axes[-1]:
            ax.set_xlabel("t [s]", fontsize=8)
        fig.suptitle(f"{title} — {name.replace('_', ' ')} (paper {figures}), ic {ic}", fontsize=10)
        fig.tight_layout()
        path = directory / f"{name}.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        paths.append(path)
    fig, axes = plt.subplots(1, len(plants), figsize=(6 * len(plants), 3.8), squeeze=False)
    for c, plant in enumerate(plants):
        ax = axes[0][c]
        for reading in readings:
            record = grid[(plant, reading)]
            ax.semilogy(record.signals["t"], np.maximum(record.signals["H"], 1e-300), label=f"ṗ {reading}", lw=0.8)
        ax.set_title(f"{plant}: H(t) = ½yᵀQy (F = φĖ, Ed = d̂ − d)", fontsize=9)
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{title} — H along the runs, ic {ic}", fontsize=10)
    fig.tight_layout()
    path = directory / "H.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    paths.append(path)
    return paths


def simulation_report(ctx) -> dict:
    """For ``lyapcert simulate``: the run table, a JSON summary and the figure writer."""
    outcome = simulation_outcome(ctx)
    lines = [f"{'run':<58} {'|E|':>9} {'|Ė|':>9} {'|q̃̇|':>9} {'|Ed|':>9} {'sup‖q̇‖':>8} {'H↑ frac':>8} {'sup‖ḋ‖':>9} {'‖y(0)‖':>8}",
             "  (last-second maxima; figures: E ±2 rad, estimate ±15 rad/s, velocity error ±1e-3 rad/s)"]
    for s in outcome["summaries"]:
        m = s["last_second_max"]
        lines.append(f"{s['label'][:58]:<58} {m['E']:9.3g} {m['Edot']:9.3g} {m['qtilde_dot']:9.3g} {m['Ed']:9.3g} "
                     f"{s['sup_speed']:8.3g} {s['H']['fraction_of_steps_increasing']:8.3f} {s['lumped_d']['sup_rate']:9.3g} "
                     f"{s['y0']:8.3g}")
    lines.append("")
    lines.append("Radau cross-check (last-second maxima): "
                 + ("agree" if outcome["integrators_agree"] else "DISAGREE") + " — "
                 + "; ".join(f"{label}: |E| {v['E']['DOP853']:.6g} vs {v['E']['Radau']:.6g}"
                             for label, v in outcome["cross_check"].items()))
    main = [s for s in outcome["summaries"] if not s["label"].startswith("control")]
    why = [f"{s['label']}: {k} leaves the figure's envelope" for s in main for k in ("E", "Edot", "qtilde_dot")
           if not s["envelope"][k]["passes"]]
    why += [f"{s['label']}: H increases" for s in main if not s["H"]["non_increasing"]]
    ok = not why
    return {"lines": lines, "summary": {"runs": outcome["summaries"], "cross_check": outcome["cross_check"],
                                        "integrators_agree": outcome["integrators_agree"],
                                        "assumptions": outcome["assumptions"], "seconds": outcome["seconds"]},
            "assumptions": outcome["assumptions"],
            "plot": lambda directory, title: plot_figures(outcome, Path(directory), ic=ctx.variants["ic"], title=title),
            "ok": ok, "why": why}
