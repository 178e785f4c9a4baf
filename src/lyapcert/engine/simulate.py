"""Simulation of a ``ClosedLoop`` with scipy, and the checks made on a run.

The right-hand side is lambdified from the same sympy closed loop the proof
uses. A failed integration raises IntegrationError with the solver's message.
"""

from __future__ import annotations

import time
from types import SimpleNamespace
from dataclasses import dataclass, field

import numpy as np
import sympy
from scipy.integrate import solve_ivp

from lyapcert.engine.compiled import LinearSolve, compile_batch
from lyapcert.engine.dop853 import dop853
from lyapcert.engine.radau import EVENT as RADAU_EVENT, radau
from lyapcert.models.dynamics import ClosedLoop, MassMatrixLoop
from lyapcert.core.errors import IntegrationError
from lyapcert.core.offline import require_online
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances

__all__ = ["HorizonChoice", "Trajectory", "choose_horizon", "simulate", "simulate_compiled", "final_states", "monotonicity",
           "horizon_from_linearisation", "envelope_test"]


@dataclass
class Trajectory:
    loop_name: str
    states: tuple
    t: np.ndarray
    x: np.ndarray  # shape (len(t), n)
    V: np.ndarray | None
    method: str
    rtol: float
    atol: float
    nfev: int
    seconds: float
    extras: dict = field(default_factory=dict)

    def final_state(self) -> np.ndarray:
        return self.x[-1]


def simulate(loop: ClosedLoop, x0, t_final: float, *, V=None, method: str | None = None,
             tolerances: Tolerances = DEFAULT_TOLERANCES, samples: int = 2001, max_step: float = np.inf) -> Trajectory:
    """Integrate the loop from x0 over [0, t_final] (``method``: tolerances.sim_method unless given). A loop in
    mass-matrix form is compiled with its linear solve: M(x)ẋ = F(x) is solved numerically at every evaluation."""
    require_online("a closed-loop simulation")
    method = method or tolerances.sim_method
    if isinstance(loop, MassMatrixLoop):
        rows, solve = _mass_matrix_rows(loop)
        return simulate_compiled(loop.name, sympy.Symbol("_t"), loop.states, rows, x0, t_final, solve=solve, V=V,
                                 method=method, tolerances=tolerances, samples=samples, max_step=max_step)
    options = {"jac": loop.numeric_jacobian()} if method in ("Radau", "BDF", "LSODA") else {}
    V_fn = None if V is None else sympy.lambdify(list(loop.states), V, modules="numpy", cse=True)
    return _integrate(loop.name, loop.states, loop.numeric_rhs(), x0, t_final, method, tolerances, samples, max_step,
                      options, V_fn)


def final_states(loop: ClosedLoop, starts, t_final: float, *,
                 tolerances: Tolerances = DEFAULT_TOLERANCES) -> list:
    """The state at ``t_final`` of the loop's run from each start, None for a run that fails.

    All runs are stacked into one compiled DOP853 integration, with shared steps, so there is no Python per step
    or per run. The error norm then spans every run, which is why this serves a convergence census, not a
    trajectory of record. When the stacked integration fails, because one diverging run takes the step size down
    with it, every run is integrated alone with :func:`simulate`."""
    require_online("a closed-loop simulation")
    starts = np.atleast_2d(np.asarray(starts, dtype=float))
    if starts.size == 0:
        return []
    count, n = starts.shape
    rows, solve = _mass_matrix_rows(loop) if isinstance(loop, MassMatrixLoop) else (list(loop.rhs), None)
    kernel = compile_batch(sympy.Symbol("_t"), loop.states, (), rows, solve=solve)
    with np.errstate(all="ignore"):
        run = dop853(kernel.kernel, np.empty((count, 0)), count, starts, float(t_final), rtol=tolerances.sim_rtol,
                     atol=tolerances.sim_atol)
    if run.status == 0 and run.t.size and run.t[-1] == float(t_final) and np.isfinite(run.y[:, -1]).all():
        return list(run.y[:, -1].reshape(count, n))
    out = []
    for x0 in starts:
        try:
            out.append(simulate(loop, x0, t_final, tolerances=tolerances).final_state())
        except IntegrationError:
            out.append(None)
    return out


def _mass_matrix_rows(loop: MassMatrixLoop):
    """The rows of M(x)ẋ = F(x) for a compiled kernel: the rates themselves, solved numerically at every call."""
    rates = sympy.symbols(f"_xdot1:{len(loop.states) + 1}", real=True)
    return list(rates), LinearSolve(tuple(rates), loop.mass, loop.force)


def simulate_compiled(name: str, time_symbol, states, rows, x0, t_final: float, *, solve: LinearSolve | None = None,
                      V=None, method: str | None = None, tolerances: Tolerances = DEFAULT_TOLERANCES,
                      samples: int = 2001, max_step: float = np.inf) -> Trajectory:
    """As :func:`simulate`, for ẋ = rows(t, x) compiled into one kernel, which may solve a linear system first
    (``solve``: q̈ from M(q)q̈ = b, numerically at every evaluation). An implicit method gets its Jacobian by
    finite differences, all columns in one vectorized kernel call."""
    require_online("a closed-loop simulation")
    method = method or tolerances.sim_method
    kernel = compile_batch(time_symbol, states, (), rows, solve=solve)
    no_parameters = np.empty((1, 0))

    def f(t, x):
        if x.ndim == 1:
            return kernel(t, x.reshape(1, -1), no_parameters).ravel()
        return kernel(t, x.T, np.empty((x.shape[1], 0))).T  # the difference quotients' columns, at once

    options = {"vectorized": True} if method in ("Radau", "BDF") else {}
    V_fn = None if V is None else sympy.lambdify(list(states), V, modules="numpy", cse=True)
    solve = None
    if method == "Radau":  # scipy's Radau step for step, compiled with the kernel: no Python per step

        def solve(t_eval, bound):
            run = radau(kernel.kernel, no_parameters, 1, x0, float(t_final), rtol=tolerances.sim_rtol,
                        atol=tolerances.sim_atol, max_step=max_step, t_eval=t_eval, divergence_bound=bound)
            hit = run.status == RADAU_EVENT
            return SimpleNamespace(t=run.t, y=run.y, status=run.status, success=run.status >= 0, message=run.message,
                                   nfev=run.nfev, t_events=[[run.t_event] if hit else []],
                                   y_events=[[run.y_event] if hit else []])

    return _integrate(name, tuple(states), f, x0, t_final, method, tolerances, samples, max_step, options, V_fn,
                      solve)


def _integrate(name, states, f, x0, t_final, method, tolerances, samples, max_step, options, V_fn,
               solve=None) -> Trajectory:
    """``solve(t_eval, bound)``: a compiled integrator standing in for solve_ivp, with the same result fields."""
    t_eval = np.linspace(0.0, float(t_final), samples)
    bound = tolerances.sim_divergence_bound

    def diverged(t, x):  # checked after each accepted step: it never changes the steps themselves
        return bound - np.max(np.abs(x))

    diverged.terminal = True
    started = time.perf_counter()
    with np.errstate(all="ignore"):  # a diverging run overflows; the solver then reports failure, handled below
        if solve is not None:
            solution = solve(t_eval, bound)
        else:
            solution = solve_ivp(f, (0.0, float(t_final)), np.asarray(x0, dtype=float), method=method,
                                 t_eval=t_eval, rtol=tolerances.sim_rtol, atol=tolerances.sim_atol, max_step=max_step,
                                 events=diverged, **options)
    seconds = time.perf_counter() - started
    extras = {}
    if solution.status == 1:  # the divergence event: the run ends at the bound, evidence, not a failure
        t_hit, x_hit = float(solution.t_events[0][0]), solution.y_events[0][0]
        extras["diverged"] = {"t": t_hit, "bound": bound, "max_abs_state": float(np.max(np.abs(x_hit)))}
        solution.t = np.append(solution.t, t_hit)
        solution.y = np.column_stack([solution.y, x_hit])
    if not solution.success:
        raise IntegrationError(f"{name}: solve_ivp ({method}) failed at t={solution.t[-1] if solution.t.size else 0.0}: {solution.message}")
    x = solution.y.T
    finite = np.isfinite(x).all(axis=1)
    if not finite.all():  # some solvers step on through an overflow: a non-finite state is a failed run
        raise IntegrationError(f"{name}: solve_ivp ({method}) failed at t={solution.t[np.argmin(finite)]:.6g}: "
                               "the state is no longer finite (the run diverged)")
    values = None
    if V_fn is not None:
        with np.errstate(all="ignore"):  # a diverging run may overflow V; monotonicity reads the values as they are
            values = np.asarray(V_fn(*x.T), dtype=float) * np.ones(x.shape[0])
    return Trajectory(name, states, solution.t, x, values, method, tolerances.sim_rtol, tolerances.sim_atol,
                      int(solution.nfev), seconds, extras)


def monotonicity(values: np.ndarray, tolerances: Tolerances = DEFAULT_TOLERANCES) -> dict:
    """Is V non-increasing within the integration-error allowance?"""
    steps = np.diff(values)
    allowance = tolerances.sim_v_increase_rel * max(1.0, float(abs(values[0])))
    increasing = steps > allowance
    return {
        "non_increasing": bool(not increasing.any()),
        "max_increase": float(steps.max()) if steps.size else 0.0,
        "allowance": allowance,
        "fraction_of_steps_increasing": float(increasing.mean()) if steps.size else 0.0,
        "first_increase_index": int(np.argmax(increasing)) if increasing.any() else None,
    }


def horizon_from_linearisation(eigenvalues, tolerances: Tolerances = DEFAULT_TOLERANCES) -> float:
    """At least sim_horizon_factor / |Re s_slow|, never under sim_min_horizon."""
    real = np.real(np.asarray(eigenvalues))
    stable = real[real < 0]
    if stable.size == 0:
        return tolerances.sim_min_horizon
    slow = float(np.max(stable))  # closest to the imaginary axis
    return max(tolerances.sim_min_horizon, tolerances.sim_horizon_factor / abs(slow))


@dataclass(frozen=True)
class HorizonChoice:
    """How long a run is integrated, and why: the linearisation's horizon (``wanted``), capped at
    tolerances.sim_max_horizon, and never under the gain file's ``floor`` (its simulation.t_final)."""

    horizon: float
    wanted: float  # sim_horizon_factor / |Re s_slow|, at least sim_min_horizon
    floor: float | None
    cap: float
    slowest_real_part: float  # max Re s of the linearisation at the target (floating point)

    @property
    def capped(self) -> bool:
        """The linearisation asked for more than the run got."""
        return self.wanted > self.horizon

    def needed(self, final_error: float, tolerance: float) -> float | None:
        """The horizon a run still ``final_error`` away at the end would need to come within ``tolerance`` at the
        slowest mode's rate (and never less than the linearisation's own horizon); None when no mode decays."""
        if not self.slowest_real_part < 0:
            return None
        rate = abs(self.slowest_real_part)
        onward = np.log(max(final_error, tolerance) / tolerance) / rate
        return float(max(self.wanted, self.horizon + onward))

    def to_dict(self) -> dict:
        return {"horizon": self.horizon, "from_linearisation": self.wanted, "floor (simulation.t_final)": self.floor,
                "cap (tolerances.sim_max_horizon)": self.cap, "capped": self.capped,
                "slowest_real_part": self.slowest_real_part}


def choose_horizon(eigenvalues, floor: float | None = None,
                   tolerances: Tolerances = DEFAULT_TOLERANCES) -> HorizonChoice:
    """The horizon of a run to the target whose linearisation has these eigenvalues: the linearisation's, capped at
    tolerances.sim_max_horizon, and at least ``floor`` (the gain file's simulation.t_final, even above the cap)."""
    real = np.real(np.asarray(eigenvalues, dtype=complex))
    slowest = float(np.max(real)) if real.size else float("nan")
    wanted = horizon_from_linearisation(eigenvalues, tolerances)
    horizon = min(wanted, tolerances.sim_max_horizon)
    if floor is not None:
        horizon = max(horizon, float(floor))
    return HorizonChoice(float(horizon), float(wanted), None if floor is None else float(floor),
                         float(tolerances.sim_max_horizon), slowest)


def envelope_test(t, values, tolerance, window=1.0, floor: float = 0.0) -> dict:
    """Max |value| per window must decrease from window to window and end below tolerance. Two consecutive
    maxima both below ``floor`` (tolerances.sim_window_floor: integration accuracy) need not decrease: there
    the maxima wander at the integrator's error floor, and asking more would fail a loop for converging fast."""
    edges = np.arange(t[0], t[-1] + 1e-12, window)
    if edges[-1] < t[-1] - 1e-9:
        edges = np.append(edges, t[-1])
    maxima = []
    for a, b in zip(edges[:-1], edges[1:]):
        mask = (t >= a) & (t <= b)
        maxima.append(float(np.max(np.abs(values[mask]))) if mask.any() else 0.0)
    decreasing = all(b < a or (a < floor and b < floor) for a, b in zip(maxima[:-1], maxima[1:]))
    return {"window_maxima": maxima, "decreasing": decreasing, "floor": floor, "last": maxima[-1],
            "below_tolerance": maxima[-1] < tolerance, "passes": decreasing and maxima[-1] < tolerance}
