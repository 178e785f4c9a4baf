"""Simulation confirmation of a closed loop: runs from declared initial states,
convergence and monotonicity of V checked, linearisations reported, and
spurious equilibria found by a proof step confirmed by simulation.

Simulation is sample evidence: it holds numerically at most, and a run refutes nothing by itself. A simulation
claim is refuted only by a witness checked independently of the runs: the target's linearisation with an
eigenvalue in the right half-plane (exact Routh–Hurwitz), an equilibrium other than the target that a proof step
certified (a LaSalle step's root enclosure), or a state of a run where V̇ > 0 in a 50-digit interval enclosure of
the loop's own V̇. A run that has not converged at its horizon, that leaves the divergence bound in floating point,
or along which V rises in floating point, is inconclusive, and says why (the slowest linearised mode at the target
and the horizon it would need).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import sympy

from lyapcert.certify.pointwise import outward_text, rigorous_enclosure
from lyapcert.models.dynamics import ClosedLoop
from lyapcert.core.cache import ProcessMemo
from lyapcert.core.errors import IntegrationError
from lyapcert.core.obligation import Simulation
from lyapcert.core.offline import NOT_RUN_OFFLINE, is_offline
from lyapcert.core.results import Result, Verdict
from lyapcert.engine.run_plots import plot_runs
from lyapcert.engine.runner import run_obligations
from lyapcert.engine.simulate import Trajectory, choose_horizon, monotonicity, simulate
from lyapcert.exact.hurwitz import hurwitz_verdict, right_half_plane

__all__ = ["CertifiedEquilibrium", "RunSpec", "SimulationPlan", "VSlice", "certified_equilibria", "integrator_text",
           "lasalle_equilibria", "plan_simulation", "run_plan", "setpoint_plan", "simulation_claim", "summarise_runs",
           "vdot_witness"]

#: how many sampled states of a failing run, those with the largest floating-point V̇ > 0, are re-evaluated at 50
#: digits in search of a witness
VDOT_CANDIDATES = 5


@dataclass
class RunSpec:
    label: str
    loop: ClosedLoop
    x0: np.ndarray
    target: np.ndarray
    V: object  # sympy expression in loop.states
    t_final: float | None = None  # the gain file's horizon, a floor (None: from the linearisation at the target)


@dataclass
class CertifiedEquilibrium:
    """A closed-loop equilibrium other than the target that a proof step certified: ``evidence`` names the step and
    its enclosure (the witness); the run started at ``state`` only confirms it."""

    label: str
    loop: object
    state: np.ndarray
    V: object
    evidence: dict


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
    equilibria: list = field(default_factory=list)  # CertifiedEquilibrium, to confirm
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


def certified_equilibria(ctx, obligation_id: str) -> list:
    """(equilibrium, evidence) for each equilibrium a refuted LaSalle step certified: the evidence is the step's id,
    its method and the root's enclosure (a box holding exactly one root, which excludes the target's)."""
    result = ctx.results.get(obligation_id)
    if result is None or result.verdict is not Verdict.REFUTED:
        return []
    witness = result.witness or {}
    boxes = list(witness.get("root_boxes") or [])
    return [(e, {"certified_by": obligation_id, "method": result.method,
                 "root_box": boxes[k] if k < len(boxes) else None})
            for k, e in enumerate(witness.get("equilibria", []))]


def setpoint_plan(ctx, *, loop, V, start: tuple, near_target, lasalle: str, equilibrium_label, error_labels,
                  error_of, title: str, V_label: str, assumptions: dict, error_unit: str = "", torque=None,
                  torque_labels=(), slice: VSlice | None = None) -> SimulationPlan:
    """The confirmation runs of a set-point theorem: from the gain set's start (``start`` = (label, x0)) and from
    1e-3 of the target, to the linearisation's horizon (never under the gain set's t_final), plus a run from every
    spurious equilibrium the LaSalle obligation ``lasalle`` certified."""
    t_final = ctx.gains["simulation.t_final"]
    t_final = float(t_final) if t_final is not None else None
    label, x0 = start
    target = np.zeros(len(x0))
    runs = [RunSpec(label, loop, np.asarray(x0, dtype=float), target, V, t_final),
            RunSpec("within 1e-3 of the target", loop, np.asarray(near_target, dtype=float), target, V, t_final)]
    equilibria = [CertifiedEquilibrium(equilibrium_label(e), loop, np.array(e["state"]), V, evidence)
                  for e, evidence in certified_equilibria(ctx, lasalle)]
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
        choice = choose_horizon(eig, spec.t_final, tolerances)
        horizon = choice.horizon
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
            "label": spec.label, "x0": spec.x0.tolist(), "horizon": horizon, "horizon_choice": choice.to_dict(),
            "method": trajectory.method,
            "rtol": trajectory.rtol, "atol": trajectory.atol, "final_error": final_error,
            "converged": final_error < tolerances.sim_converged_error,
            "needed_horizon": choice.needed(final_error, tolerances.sim_converged_error), "V0": float(trajectory.V[0]),
            "V_final": float(trajectory.V[-1]), "monotonicity": mono,
            "linearisation_at_target": [complex(e) for e in eig], "seconds": trajectory.seconds,
            "diverged": trajectory.extras.get("diverged"),
        })
        outcome["trajectories"].append((spec.label, trajectory))
    for equilibrium in plan.equilibria:
        label, loop, V = equilibrium.label, equilibrium.loop, equilibrium.V
        state = np.asarray(equilibrium.state, dtype=float)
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
    equilibria = tuple((e.label, tuple(float(v) for v in e.state)) for e in plan.equilibria)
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
            marks = [(e["label"], plan.error_of(_at_rest(equilibrium.state))[0]) for e, equilibrium in
                     zip(outcome["equilibria"], plan.equilibria)]
            return [plot_runs(outcome["trajectories"], path, title=title, error_labels=plan.error_labels,
                              error_of=plan.error_of, V_label=plan.V_label, equilibria=marks,
                              error_unit=plan.error_unit, torque_labels=plan.torque_labels, slice=plan.slice)]

        return {"title": plan.title, "lines": lines, "summary": summarise_runs(outcome),
                "assumptions": plan.assumptions, "plot": plot, "ok": not why, "why": why}

    return Simulation(report, figures="file")



def _exactly_unstable_target(plan) -> Result | None:
    """The linearisation at the target with an eigenvalue in the open right half-plane, decided exactly (Routh–Hurwitz
    over the rationals): the target is unstable, which refutes its asymptotic stability."""

    if not plan.runs:
        return None
    spec = plan.runs[0]
    at = dict(zip(spec.loop.states, [sympy.nsimplify(v) for v in spec.target]))
    try:
        verdict = hurwitz_verdict(spec.loop.jacobian_at(at).applyfunc(sympy.nsimplify))
    except (TypeError, ValueError, ZeroDivisionError):
        return None  # entries not rational: no exact decision here
    if not right_half_plane(verdict):
        return None
    return Result(Verdict.REFUTED, "EXACT (Routh–Hurwitz of the linearisation at the target)",
                  f"the target is an unstable equilibrium: the characteristic polynomial of the linearisation at the "
                  f"target has an eigenvalue in the open right half-plane, shown exactly (Routh–Hurwitz over the "
                  f"rationals; max Re λ ≈ {verdict['max_real_part']:.4g}), so the target is not asymptotically stable",
                  witness={"eigenvalues": [[e.real, e.imag] for e in verdict["eigenvalues"]],
                           "charpoly": verdict["charpoly"], "routh_first_column": verdict["first_column"]},
                  refutes_conclusion=True)


def _certified_equilibrium_refutation(plan, claim: str) -> Result | None:
    """The equilibria other than the target that a proof step certified: each is a witness that the target does not
    attract every state, so it is not globally asymptotically stable."""
    if not plan.equilibria:
        return None
    steps = sorted({e.evidence["certified_by"] for e in plan.equilibria})
    labels = ", ".join(e.label for e in plan.equilibria)
    count = len(plan.equilibria)
    return Result(Verdict.REFUTED, f"REGION ({', '.join(steps)}: certified closed-loop equilibria)",
                  f"{claim}: refuted; {count} closed-loop equilibri{'um' if count == 1 else 'a'} other than the target, "
                  f"certified by {', '.join(steps)} (a root enclosure that excludes the target's): {labels}; a loop "
                  "started at one stays there, so the target is not globally asymptotically stable",
                  witness={"equilibria": [{"label": e.label, "state": [float(v) for v in e.state], **e.evidence}
                                          for e in plan.equilibria]},
                  refutes_conclusion=True)


def _exact_refutation(plan, claim: str) -> Result | None:
    """A refutation that rests on no run: the unstable target first, else the certified equilibria."""
    unstable = _exactly_unstable_target(plan)
    if unstable is not None:
        if plan.equilibria:
            unstable.message += (f"; {len(plan.equilibria)} further equilibri{'um' if len(plan.equilibria) == 1 else 'a'} "
                                 f"certified by {', '.join(sorted({e.evidence['certified_by'] for e in plan.equilibria}))}")
        return unstable
    return _certified_equilibrium_refutation(plan, claim)


def _confirmation_text(outcome) -> str:
    """What the runs from the certified equilibria showed: confirmation, never the evidence itself."""
    parts = []
    for e in outcome["equilibria"]:
        if e["stays"]:
            parts.append(f"the run started at {e['label']} stays put (drift {e['drift_over_horizon']:.2e} over "
                         f"{e['horizon']:g} s)")
        else:
            parts.append(f"the run started at {e['label']} (its enclosure's midpoint) drifts "
                         f"{e['drift_over_horizon']:.2e} over {e['horizon']:g} s (an unstable equilibrium leaves a "
                         "point near it)")
    return ("; in simulation (confirmation only): " + "; ".join(parts)) if parts else ""


def vdot_witness(loop, V, trajectory, vdot_along, candidates: int = VDOT_CANDIDATES) -> dict | None:
    """A sampled state of a run where V̇ > 0 in a 50-digit interval enclosure of the loop's own V̇ (``loop.derivative``)
    at that exact state (the float sample read as the rational it is), or None. The candidates are the samples with
    the largest floating-point V̇ > 0 (``vdot_along``, the float V̇ along the run); the enclosure is independent of
    the compiled evaluator and of the integrator, so a positive lower end is a witness however the run was made."""
    values = np.asarray(vdot_along, dtype=float)
    positive = np.flatnonzero(np.isfinite(values) & (values > 0))
    if positive.size == 0:
        return None
    order = positive[np.argsort(values[positive])[::-1]][:candidates]
    rate = loop.derivative(V)
    states = list(loop.states)
    tried = []
    for k in order:
        point = [float(v) for v in trajectory.x[k]]
        try:
            lower, upper = rigorous_enclosure(rate, states, point)
        except (TypeError, ValueError, ZeroDivisionError) as exc:
            tried.append({"t": float(trajectory.t[k]), "not enclosed": str(exc)})
            continue
        tried.append({"t": float(trajectory.t[k]), "Vdot_float": float(values[k]),
                      "Vdot_enclosure": outward_text(lower, upper)})
        if lower > 0:
            return {"state": point, "t": float(trajectory.t[k]), "Vdot_enclosure": outward_text(lower, upper),
                    "Vdot_float": float(values[k]), "tried": tried}
    return {"state": None, "tried": tried}


def _slowest_mode_text(run, tolerance: float) -> str:
    """The slowest linearised mode at the target and the horizon a run still away from it would need
    (HorizonChoice.needed)."""
    choice = run["horizon_choice"]
    slow, needed = choice["slowest_real_part"], run["needed_horizon"]
    if needed is None:
        return (f"the slowest linearised mode at the target has Re s = {slow:.4g} ≥ 0 in floating point (no exact "
                "decision), so no horizon can be read from it")
    rate = abs(slow)
    cap = (f"; the linearisation's horizon {choice['from_linearisation']:.4g} s was capped at "
           f"{choice['cap (tolerances.sim_max_horizon)']:.4g} s (tolerances.sim_max_horizon)" if choice["capped"] else "")
    return (f"the slowest linearised mode at the target has Re s = {slow:.4g} (time constant {1 / rate:.4g} s): "
            f"coming within {tolerance:g} from {run['final_error']:.3g} at that rate needs a horizon of about "
            f"{needed:.4g} s{cap}")


def _from_runs(plan, outcome, claim: str, tolerances, details: dict) -> Result:
    """The verdict the runs alone support: holds-numerically, refuted by a state where V̇ > 0 at 50 digits (the
    Lyapunov step, not the conclusion), or inconclusive with the reason."""
    reasons, searched = [], {}
    for spec, run, (_, trajectory) in zip(plan.runs, outcome["runs"], outcome["trajectories"]):
        rises, diverged = not run["monotonicity"]["non_increasing"], run["diverged"]
        if not (rises or diverged or not run["converged"]):
            continue
        found = vdot_witness(spec.loop, spec.V, trajectory, trajectory.extras.get("Vdot", []))
        if found is not None:
            searched[run["label"]] = found["tried"]
        if found is not None and found["state"] is not None:
            details["vdot_search"] = searched
            return Result(Verdict.REFUTED, "SIM + 50-digit interval enclosure of V̇ at a state of a run",
                          f"{claim}: V̇ > 0 at a state of run '{run['label']}' (t = {found['t']:.4g} s): its 50-digit "
                          f"interval enclosure of the loop's own V̇ there is {found['Vdot_enclosure']}, so V is not "
                          "non-increasing along the loop (the Lyapunov step fails); by itself this does not refute the "
                          "target's asymptotic stability",
                          witness={"run": run["label"], "state": found["state"], "t": found["t"],
                                   "Vdot_enclosure": found["Vdot_enclosure"]},
                          details=details)
        mode = _slowest_mode_text(run, tolerances.sim_converged_error)
        enclosed = [c for c in (found or {}).get("tried", []) if "Vdot_enclosure" in c]
        largest = (f" (at the largest floating-point V̇ it is {max(enclosed, key=lambda c: c['Vdot_float'])['Vdot_enclosure']})"
                   if enclosed else "")
        no_witness = (f"no sampled state has V̇ > 0 in a 50-digit enclosure{largest}" if found is not None
                      else "the floating-point V̇ is not positive at any sample")
        if diverged:
            reasons.append(f"run '{run['label']}' leaves ‖x‖∞ ≤ {diverged['bound']:g} at t = {diverged['t']:.4g} s in "
                           f"floating point, which proves nothing by itself: {no_witness}, and the target's linearisation "
                           f"is not shown unstable exactly; {mode}")
        elif rises:
            reasons.append(f"V rises by up to {run['monotonicity']['max_increase']:.3g} along run '{run['label']}' in "
                           f"floating point (allowance {run['monotonicity']['allowance']:.3g}), but {no_witness}: "
                           "integration error, not a witness")
        if not run["converged"] and not diverged:
            reasons.append(f"run '{run['label']}' has not converged at its horizon ({run['final_error']:.3g} from the "
                           f"target after {run['horizon']:.4g} s, V from {run['V0']:.3g} to {run['V_final']:.3g}"
                           f"{', non-increasing' if not rises else ''}); {mode}")
    if searched:
        details["vdot_search"] = searched
    if reasons:
        return Result(Verdict.INCONCLUSIVE, "SIM", f"{claim}: inconclusive (no witness refutes it, and the runs do not "
                      "confirm it): " + "; ".join(reasons), details=details)
    worst = max(r["final_error"] for r in outcome["runs"])
    return Result(Verdict.HOLDS_NUMERICALLY, f"SIM (scipy {tolerances.sim_method}, rtol/atol from tolerances)",
                  f"{claim}: {len(outcome['runs'])} run(s) converge (max final error {worst:.2e}), V non-increasing",
                  margin=tolerances.sim_converged_error - worst, details=details)


def simulation_claim(get_plan, claim: str):
    """GAS in simulation: every run converges with V non-increasing. Refuted only by a witness that rests on no run
    (the target's linearisation unstable exactly, or an equilibrium other than the target certified by the plan's
    LaSalle step; the runs then only confirm it) or by a state of a run where V̇ > 0 at 50 digits. Offline (recheck)
    a refutation that rests on no run is re-derived without running anything."""

    def check(ctx) -> Result:
        plan = get_plan(ctx)
        exact = _exact_refutation(plan, claim)
        if exact is not None and is_offline():
            exact.details["simulation"] = NOT_RUN_OFFLINE
            return exact
        try:
            outcome = runs_of(ctx, plan)
        except IntegrationError as exc:
            if exact is not None:
                exact.details["simulation"] = f"integration failed: {exc}"
                return exact
            return Result(Verdict.INCONCLUSIVE, "SIM", f"{claim}: integration failed ({exc})")
        details = summarise_runs(outcome)
        target = max((max(z.real for z in r["linearisation_at_target"]) for r in outcome["runs"]), default=0.0)
        details["target_linearisation_max_real_part"] = target
        if exact is not None:
            exact.details.update(details)
            exact.message += _confirmation_text(outcome)
            return exact
        return _from_runs(plan, outcome, claim, ctx.tolerances, details)

    return check
