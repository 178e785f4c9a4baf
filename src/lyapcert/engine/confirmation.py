"""Simulation confirmation of a closed loop: runs from declared initial states,
convergence and monotonicity of V checked, linearisations reported, and
spurious equilibria found by a proof step confirmed by simulation.

Simulation is sample evidence: it can refute or hold numerically, never prove.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import sympy

from lyapcert.models.dynamics import ClosedLoop
from lyapcert.core.cache import ProcessMemo
from lyapcert.core.errors import IntegrationError
from lyapcert.core.obligation import Simulation
from lyapcert.core.results import Result, Verdict
from lyapcert.engine.run_plots import plot_runs
from lyapcert.engine.runner import run_obligations
from lyapcert.engine.simulate import Trajectory, horizon_from_linearisation, monotonicity, simulate
from lyapcert.exact.hurwitz import hurwitz_verdict

__all__ = ["RunSpec", "SimulationPlan", "VSlice", "integrator_text", "lasalle_equilibria", "plan_simulation", "run_plan",
           "setpoint_plan", "simulation_claim", "summarise_runs"]


@dataclass
class RunSpec:
    label: str
    loop: ClosedLoop
    x0: np.ndarray
    target: np.ndarray
    V: object  # sympy expression in loop.states
    t_final: float | None = None  # None: from the linearisation at the target


@dataclass
class VSlice:
    """V on a plane through the state space, for the figure: ``value`` is a sympy expression in the two
    ``coordinates`` over ``box`` ((lo, hi) each), with ``marks`` (label, (c1, c2)) such as a witness where V < 0
    and the spurious equilibria."""

    title: str
    coordinates: tuple
    value: object
    box: tuple
    marks: list = field(default_factory=list)


@dataclass
class SimulationPlan:
    runs: list
    error_labels: list
    error_of: object  # Trajectory -> array (len(t), k)
    title: str
    V_label: str = "V(t)"
    equilibria: list = field(default_factory=list)  # (label, loop, state, V) to confirm
    assumptions: dict = field(default_factory=dict)  # echoed in every report
    error_unit: str = ""  # of the error components, for the plot's axis
    torque: object = None  # the applied torque as a sympy Matrix in the loop's states (None: not drawn)
    torque_labels: list = field(default_factory=list)
    slice: VSlice | None = None  # V on a plane through a witness (None: not drawn)


def integrator_text(tolerances) -> str:
    """The integrator settings every run uses, as a report echoes them (all read from Tolerances)."""
    return (f"{tolerances.sim_method}, rtol {tolerances.sim_rtol:g}, atol {tolerances.sim_atol:g}, "
            f"divergence at |x| > {tolerances.sim_divergence_bound:g} (from Tolerances)")


def lasalle_equilibria(ctx, obligation_id: str) -> list:
    """The closed-loop equilibria other than the target that a refuted LaSalle step certified (its witness)."""
    result = ctx.results.get(obligation_id)
    if result is None or result.verdict is not Verdict.REFUTED:
        return []
    return list((result.witness or {}).get("equilibria", []))


def setpoint_plan(ctx, *, loop, V, start: tuple, near_target, lasalle: str, equilibrium_label, error_labels,
                  error_of, title: str, V_label: str, assumptions: dict, error_unit: str = "", torque=None,
                  torque_labels=(), slice: VSlice | None = None) -> SimulationPlan:
    """The confirmation runs of a set-point theorem: from the gain set's start (``start`` = (label, x0)) and from
    1e-3 of the target, to the horizon the gain set gives (or the linearisation's), plus a run from every
    spurious equilibrium the LaSalle obligation ``lasalle`` certified."""
    t_final = ctx.gains["simulation.t_final"]
    t_final = float(t_final) if t_final is not None else None
    label, x0 = start
    target = np.zeros(len(x0))
    runs = [RunSpec(label, loop, np.asarray(x0, dtype=float), target, V, t_final),
            RunSpec("within 1e-3 of the target", loop, np.asarray(near_target, dtype=float), target, V, t_final)]
    equilibria = [(equilibrium_label(e), loop, np.array(e["state"]), V) for e in lasalle_equilibria(ctx, lasalle)]
    return SimulationPlan(runs, error_labels, error_of, title, V_label, equilibria,
                          assumptions={**assumptions, "integrator": integrator_text(ctx.tolerances)},
                          error_unit=error_unit, torque=torque, torque_labels=list(torque_labels), slice=slice)


def _eigenvalues(loop, point):
    return np.linalg.eigvals(loop.linearisation(point))


def _along(expressions, states):
    """An evaluator of sympy expressions along a run: x of shape (len(t), n) -> (len(t), k)."""
    fn = sympy.lambdify(list(states), list(expressions), modules="numpy", cse=True)
    return lambda x: np.stack([np.broadcast_to(np.asarray(v, dtype=float), x.shape[:1]) for v in fn(*x.T)], axis=1)


def run_plan(plan: SimulationPlan, tolerances) -> dict:
    """Every run and every equilibrium of the plan. Each run's trajectory also carries V̇ along it (the loop's
    own derivative of V, evaluated on the samples) and, when the plan gives one, the applied torque: the
    figures read them from the runs, never from extra runs."""
    outcome = {"runs": [], "equilibria": [], "trajectories": [], "assumptions": plan.assumptions}
    along = {}
    for spec in plan.runs:
        eig = _eigenvalues(spec.loop, spec.target)
        horizon = spec.t_final or horizon_from_linearisation(eig, tolerances)
        trajectory = simulate(spec.loop, spec.x0, horizon, V=spec.V, tolerances=tolerances)
        key = (id(spec.loop), id(spec.V))
        if key not in along:
            along[key] = (_along([spec.loop.derivative(spec.V)], spec.loop.states),
                          _along(list(plan.torque), spec.loop.states) if plan.torque is not None else None)
        vdot, torque = along[key]
        with np.errstate(all="ignore"):
            trajectory.extras["Vdot"] = vdot(trajectory.x)[:, 0]
            if torque is not None:
                trajectory.extras["torque"] = torque(trajectory.x)
        final_error = float(np.linalg.norm(trajectory.final_state() - spec.target))
        mono = monotonicity(trajectory.V, tolerances)
        outcome["runs"].append({
            "label": spec.label, "x0": spec.x0.tolist(), "horizon": horizon, "method": trajectory.method,
            "rtol": trajectory.rtol, "atol": trajectory.atol, "final_error": final_error,
            "converged": final_error < tolerances.sim_converged_error, "V0": float(trajectory.V[0]),
            "V_final": float(trajectory.V[-1]), "monotonicity": mono,
            "linearisation_at_target": [complex(e) for e in eig], "seconds": trajectory.seconds,
            "diverged": trajectory.extras.get("diverged"),
        })
        outcome["trajectories"].append((spec.label, trajectory))
    for label, loop, state, V in plan.equilibria:
        state = np.asarray(state, dtype=float)
        eig = _eigenvalues(loop, state)
        residual = float(np.linalg.norm(loop.numeric_rhs()(0.0, state)))
        horizon = 5.0
        try:
            trajectory = simulate(loop, state, horizon, V=V, tolerances=tolerances, samples=201)
            drift = float(np.max(np.linalg.norm(trajectory.x - state, axis=1)))
        except IntegrationError as exc:
            drift, trajectory = float("inf"), None
            outcome.setdefault("errors", []).append(str(exc))
        outcome["equilibria"].append({
            "label": label, "state": state.tolist(), "rhs_residual": residual, "drift_over_horizon": drift,
            "horizon": horizon, "stays": drift < tolerances.sim_equilibrium_drift,
            "linearisation": [complex(e) for e in eig],
            "stable": bool(np.all(np.real(eig) < 0)),
        })
    return outcome


#: the runs of a plan in this process, so the figures of `simulate` and of an HTML report are drawn from the
#: runs the SIM obligation made, never from extra runs
_PLAN_RUNS = ProcessMemo(16)


def _plan_key(ctx, plan) -> tuple:
    """Everything the runs depend on: the proof, the gain file's digest, the tolerances, and each run's and each
    equilibrium's label and state."""
    runs = tuple((spec.label, tuple(float(v) for v in spec.x0), None if spec.t_final is None else float(spec.t_final),
                  tuple(float(v) for v in spec.target)) for spec in plan.runs)
    equilibria = tuple((label, tuple(float(v) for v in state)) for label, _, state, _ in plan.equilibria)
    return ctx.proof.id, ctx.gains.sha256, repr(ctx.tolerances), runs, equilibria


def runs_of(ctx, plan) -> dict:
    """run_plan(plan), once per process for the same proof, gain file, tolerances and runs."""
    key = _plan_key(ctx, plan)
    outcome = _PLAN_RUNS.get(key)
    if outcome is None:
        outcome = run_plan(plan, ctx.tolerances)
        _PLAN_RUNS.put(key, outcome)
    return outcome


def summarise_runs(outcome):
    def fix(value):
        if isinstance(value, complex):
            return [value.real, value.imag]
        if isinstance(value, list):
            return [fix(v) for v in value]
        if isinstance(value, dict):
            return {k: fix(v) for k, v in value.items()}
        return value

    return {"runs": fix(outcome["runs"]), "equilibria": fix(outcome["equilibria"]),
            "assumptions": outcome["assumptions"], "errors": outcome.get("errors", [])}


def _at_rest(state) -> Trajectory:
    """A one-sample trajectory at a state, for reading a plan's error components at an equilibrium."""
    x = np.asarray(state, dtype=float)[None, :]
    return Trajectory("equilibrium", (), np.zeros(1), x, None, "", 0.0, 0.0, 0, 0.0)


def plan_simulation(build_plan, needs: tuple = ()) -> Simulation:
    """The simulation hook of a proof confirmed by one SimulationPlan: the obligations in ``needs`` run first
    (the plan reads their results, e.g. the equilibria a LaSalle step found), then every run of the plan; the
    figure is one PNG."""

    def report(ctx) -> dict:
        run_obligations(ctx, set(needs))
        plan = build_plan(ctx)
        ctx.progress("integrating")
        outcome = runs_of(ctx, plan)
        lines = [f"{'run':<34} {'horizon':>8} {'final error':>12} {'converged':>10} {'V non-incr.':>12} "
                 f"{'slowest Re s':>13}"]
        for run in outcome["runs"]:
            slow = max(e.real for e in run["linearisation_at_target"])
            lines.append(f"{run['label'][:34]:<34} {run['horizon']:8.1f} {run['final_error']:12.3e} "
                         f"{str(run['converged']):>10} {str(run['monotonicity']['non_increasing']):>12} {slow:13.4g}")
        if outcome["equilibria"]:
            lines += ["", f"{'spurious equilibrium':<34} {'drift (5 s)':>12} {'stays':>6} {'stable':>7}  linearisation"]
            for e in outcome["equilibria"]:
                eig = ", ".join(f"{z.real:.3g}{z.imag:+.3g}j" for z in e["linearisation"])
                lines.append(f"{e['label'][:34]:<34} {e['drift_over_horizon']:12.2e} {str(e['stays']):>6} "
                             f"{str(e['stable']):>7}  {eig}")
        why = [f"run '{r['label']}' did not converge" for r in outcome["runs"] if not r["converged"]]
        why += [f"V increased along run '{r['label']}'" for r in outcome["runs"]
                if not r["monotonicity"]["non_increasing"]]
        why += [f"the spurious equilibrium {e['label']} stays put" for e in outcome["equilibria"] if e["stays"]]

        def plot(path, title):
            marks = [(e["label"], plan.error_of(_at_rest(state))[0]) for e, (_, _, state, _) in
                     zip(outcome["equilibria"], plan.equilibria)]
            return [plot_runs(outcome["trajectories"], path, title=title, error_labels=plan.error_labels,
                              error_of=plan.error_of, V_label=plan.V_label, equilibria=marks,
                              error_unit=plan.error_unit, torque_labels=plan.torque_labels, slice=plan.slice)]

        return {"title": plan.title, "lines": lines, "summary": summarise_runs(outcome),
                "assumptions": plan.assumptions, "plot": plot, "ok": not why, "why": why}

    return Simulation(report, figures="file")


def _exactly_unstable_target(plan) -> Result | None:
    """An exact Routh–Hurwitz sign change of the linearisation at the target refutes GAS outright."""

    if not plan.runs:
        return None
    spec = plan.runs[0]
    at = dict(zip(spec.loop.states, [sympy.nsimplify(v) for v in spec.target]))
    try:
        verdict = hurwitz_verdict(spec.loop.jacobian_at(at).applyfunc(sympy.nsimplify))
    except (TypeError, ValueError, ZeroDivisionError):
        return None  # entries not rational: leave it to the simulation
    if verdict["stable"] is not False:
        return None
    return Result(Verdict.REFUTED, "EXACT (Routh–Hurwitz of the linearisation at the target)",
                  f"the target is an unstable equilibrium: the Routh array of the linearisation changes sign "
                  f"(max Re λ ≈ {verdict['max_real_part']:.4g}), so the loop is not asymptotically stable",
                  witness={"eigenvalues": [[e.real, e.imag] for e in verdict["eigenvalues"]],
                           "charpoly": verdict["charpoly"], "routh_first_column": verdict["first_column"]},
                  refutes_conclusion=True)


def simulation_claim(get_plan, claim: str):
    """GAS in simulation: every run converges with V non-increasing; every
    spurious equilibrium supplied by the plan is confirmed (refutes GAS)."""

    def check(ctx) -> Result:
        plan = get_plan(ctx)
        unstable = _exactly_unstable_target(plan)
        try:
            outcome = runs_of(ctx, plan)
        except IntegrationError as exc:
            if unstable is not None:
                unstable.details["simulation"] = f"integration failed: {exc}"
                return unstable
            return Result(Verdict.INCONCLUSIVE, "SIM", f"{claim}: integration failed ({exc})")
        details = summarise_runs(outcome)
        if unstable is not None:
            stays = [e["label"] for e in outcome["equilibria"] if e["stays"]]
            unstable.details.update(details)
            if stays:
                unstable.message += f"; spurious equilibria confirmed in simulation: {', '.join(stays)}"
            return unstable
        confirmed = [e for e in outcome["equilibria"] if e["stays"]]
        unstable_target = max((max(z.real for z in r["linearisation_at_target"]) for r in outcome["runs"]), default=0)
        target_note = (f"; the target itself is unstable (linearisation eigenvalue with Re = {unstable_target:.4g})"
                       if unstable_target > 0 else "")
        details["target_linearisation_max_real_part"] = unstable_target
        if confirmed:
            e = confirmed[0]
            return Result(Verdict.REFUTED, f"SIM (scipy {ctx.tolerances.sim_method})",
                          f"{claim}: refuted; the loop started at the spurious equilibrium {e['label']} stays there "
                          f"(drift {e['drift_over_horizon']:.2e} over {e['horizon']} s){target_note}",
                          witness={"initial_state": e["state"], "drift": e["drift_over_horizon"],
                                   "linearisation": details["equilibria"][0]["linearisation"]},
                          refutes_conclusion=True, details=details)
        for run in outcome["runs"]:
            if run["diverged"]:
                d = run["diverged"]
                return Result(Verdict.REFUTED, "SIM", f"{claim}: run {run['label']} diverges: its state leaves "
                              f"‖x‖∞ ≤ {d['bound']:g} at t = {d['t']:.4g} s",
                              witness={"initial_state": run["x0"], "diverged": d},
                              refutes_conclusion=True, details=details)
            if not run["monotonicity"]["non_increasing"]:
                return Result(Verdict.REFUTED, "SIM", f"{claim}: V increases along run {run['label']}",
                              margin=-run["monotonicity"]["max_increase"],
                              witness={"initial_state": run["x0"], "max_increase": run["monotonicity"]["max_increase"]},
                              refutes_conclusion=True, details=details)
            if not run["converged"]:
                return Result(Verdict.REFUTED, "SIM", f"{claim}: run {run['label']} does not converge "
                              f"(final error {run['final_error']:.3g} after {run['horizon']:.3g} s)",
                              witness={"initial_state": run["x0"], "final_error": run["final_error"]},
                              refutes_conclusion=True, details=details)
        worst = max(r["final_error"] for r in outcome["runs"])
        return Result(Verdict.HOLDS_NUMERICALLY, f"SIM (scipy {ctx.tolerances.sim_method}, rtol/atol from tolerances)",
                      f"{claim}: {len(outcome['runs'])} run(s) converge (max final error {worst:.2e}), V non-increasing",
                      margin=ctx.tolerances.sim_converged_error - worst, details=details)

    return check
