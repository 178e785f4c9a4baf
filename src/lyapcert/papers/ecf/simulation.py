"""Simulation of paper 000's closed loop (Sec. IV), in reduced coordinates and
as the constrained DAE in q, with λ and λ̂ as algebraic quantities.

Both plants share one controller, lambdified from the sympy observer (49)–(50),
the loop (48)+(51) and (52): it reads only (x̂2, v̂), the measured innovation
s = ȳ/2 − x̂2 − v̂ and the reference. The loop a·u1 − β|u1| = r is solved on its
sign branches at every evaluation; a run stops being trusted (event) where
|κ| = |β/a| ≥ 1 − 1e-3. The DAE is index 1 with Baumgarte stabilisation:
[[M, −Jᵀ],[J, 0]][q̈; λ] = [u − F; −J̇q̇ − 2αφ̇ − α²φ].

Runs are vectorised: N initial states integrate as one system (shared steps),
so the basin scan costs about as much as one run. A reduced run integrates the
compiled field of papers.ecf.compiled, held at the start to the numpy
evaluation of the same expressions. A member whose error leaves the bound of
Tolerances.sim_reduced_error_bound is frozen and flagged.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from lyapcert.core.affinity import shared_memo

import numpy as np
import sympy
from scipy.integrate import DOP853, RK45, Radau

from lyapcert.core.errors import ModelError
from lyapcert.papers.ecf.example import (
    S, EcfGains, ObserverReading, example_reduction, printed_controller, printed_observer, printed_reduced,
)
from lyapcert.papers.ecf.observer import loop_coefficients
from lyapcert.core.expression_reader import as_sympy
from lyapcert.core.offline import require_online
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances
from lyapcert.papers.ecf.compiled import (
    FROZEN_FAR, FROZEN_NOT_UNIQUE, GAIN_SYMBOLS, PARAMETERS, compiled_field, field_source, kernel_row, memory_of,
)
from lyapcert.core.errors import IntegrationError
from lyapcert.engine.dop853 import STEP_BUDGET, TOO_SMALL_STEP, dop853
from lyapcert.papers.ecf.observer import solve_loop

__all__ = ["REFERENCES", "run_settings", "EcfController", "EcfRun", "simulate_reduced", "simulate_dae",
           "initial_algebraic_values", "measured", "plant_reduced", "run_key", "cached_controller", "cached_run",
           "cached_dae", "paper_run", "dae_run"]

#: the horizon of a run whose caller names none (the gain sets name theirs)
DEFAULT_HORIZON = 20.0


def run_settings(tolerances: Tolerances = DEFAULT_TOLERANCES) -> dict:
    """A run's integrator settings and thresholds, read from Tolerances (a run records them with its samples)."""
    d = tolerances
    return {"method": d.sim_precise_method, "rtol": d.sim_precise_rtol, "atol": d.sim_precise_atol,
            "max_step": d.sim_reduced_max_step, "t_final": DEFAULT_HORIZON, "samples": d.sim_reduced_samples,
            "loop_margin": d.sim_loop_solvability_margin, "divergence": d.sim_reduced_error_bound,
            "baumgarte_alpha": d.sim_baumgarte_alpha, "max_steps": d.sim_reduced_step_budget}


def _ramp(t):
    t = np.asarray(t, float)
    return t, np.ones_like(t), np.zeros_like(t)


def _const(t):
    t = np.asarray(t, float)
    return np.ones_like(t), np.zeros_like(t), np.zeros_like(t)


def _sin(t):
    t = np.asarray(t, float)
    return 1 + 0.5 * np.sin(t), 0.5 * np.cos(t), -0.5 * np.sin(t)


#: reference name -> (numeric (x2d, ẋ2d, ẍ2d)(t), sympy x2d(t))
_t = sympy.Symbol("t", real=True)
REFERENCES = {"ramp": (_ramp, _t), "const": (_const, sympy.Integer(1)),
              "sin": (_sin, 1 + sympy.sin(_t) / 2)}
SIGMA = sympy.Symbol("s_meas", real=True)
#: the compiled field's reference codes
REFERENCE_CODES = tuple(REFERENCES)


def reference_range(name: str, horizon) -> dict:
    """Exact ranges of (x2d, ẋ2d, ẍ2d) over t ∈ [0, horizon] (the sine's full range, a sound cover for any horizon),
    and whether the reference is bounded on [0, ∞)."""
    half = sympy.Rational(1, 2)
    if name == "ramp":
        return {"x2d": (0, horizon), "v2d": (1, 1), "a2d": (0, 0), "bounded": False}
    if name == "const":
        return {"x2d": (1, 1), "v2d": (0, 0), "a2d": (0, 0), "bounded": True}
    if name == "sin":
        return {"x2d": (half, 3 * half), "v2d": (-half, half), "a2d": (-half, half), "bounded": True}
    raise KeyError(name)


def measured(expr):
    """Rewrite a controller expression in the measured innovation: x2 = s + x̂2 + v̂ − ẋ2 (ẋ2 must cancel)."""
    out = sympy.expand(as_sympy(expr).subs(S.x2, SIGMA + S.xh + S.vh - S.v))
    if S.v in out.free_symbols or S.x2 in out.free_symbols:
        raise ModelError("the controller reads the state beyond the innovation s")
    return out


class EcfController:
    """(49)–(52) with the loop solved; numeric, vectorised over members."""

    def __init__(self, g: EcfGains, reading: ObserverReading = ObserverReading(), lag: float | None = None):
        self.g, self.reading, self.lag = g, reading, lag
        obs, ctl = printed_observer(g, reading), printed_controller(g, reading)
        loop = loop_coefficients(g, reading)
        args = [S.xh, S.vh, SIGMA, S.x2d, S.v2d, S.a2d, S.lamd, S.u1, S.abs_u, S.lamhat]
        lam = lambda e: sympy.lambdify(args, measured(e), modules="numpy")  # noqa: E731
        self._a, self._beta, self._r = lam(loop.a), lam(loop.beta), lam(loop.r)
        self.lamhat_given_u1 = lam(loop.lamhat_of_u1)
        self._vh_dot = lam(obs["vhat_dot"].subs(S.u2, ctl["u2"]))
        self._xh_dot = lam(obs["xhat2_dot"])
        self._u1_given_lamhat = lam(ctl["u1"])
        self.u2_given_u1 = lam(ctl["u2"])
        self.kappa_expr = loop.kappa
        # the simulator's right-hand side: the same expressions, lambdified together so that their common
        # subexpressions are computed once per evaluation (two calls instead of seven)
        self._loop_terms = sympy.lambdify(args, [measured(e) for e in (loop.a, loop.beta, loop.r)],
                                          modules="numpy", cse=True)
        outputs = [measured(e) for e in (
            loop.lamhat_of_u1, ctl["u2"], obs["xhat2_dot"], obs["vhat_dot"].subs(S.u2, ctl["u2"]))]
        # one-member runs: the same expressions on Python floats (numpy's per-call overhead dominates there)
        self._loop_terms_float = sympy.lambdify(args, [measured(e) for e in (loop.a, loop.beta, loop.r)],
                                                modules="math", cse=True)
        self._outputs_float = sympy.lambdify(args, outputs, modules="math", cse=True)
        self._u1_given_lamhat_float = sympy.lambdify(args, measured(ctl["u1"]), modules="math", cse=True)
        self._outputs = sympy.lambdify(args, [measured(e) for e in (
            loop.lamhat_of_u1, ctl["u2"], obs["xhat2_dot"], obs["vhat_dot"].subs(S.u2, ctl["u2"]))],
            modules="numpy", cse=True)

    def field_parameters(self, lamd: float, margin: float, divergence: float) -> np.ndarray:
        """The compiled field's parameter vector (``ecf.compiled.PARAMETERS``) for this controller."""
        gains = [float(getattr(self.g, name)) for name in PARAMETERS[:7]]
        return np.array(gains + [float(lamd), float(self.lag) if self.lag is not None else 1.0, float(margin),
                                 float(divergence)])

    def evaluate(self, xh, vh, s, ref, lamd, lamhat_filtered=None,
                 loop_margin: float = DEFAULT_TOLERANCES.sim_loop_solvability_margin):
        """Returns dict of u1, u2, λ̂, d/dt x̂2, d/dt v̂, κ, unique (bool array: |κ| < 1 − loop_margin)."""
        x2d, v2d, a2d = ref
        base = (xh, vh, s, x2d, v2d, a2d, lamd)
        zero = np.zeros_like(np.asarray(xh, float))
        if self.lag is None:
            a, beta, r = (np.asarray(v) + zero for v in self._loop_terms(*base, zero, zero, zero))
            with np.errstate(all="ignore"):
                kappa = np.where(a != 0, beta / a, np.inf)
                u1 = np.where(r >= 0, r / (a - beta), r / (a + beta))
            unique = np.abs(kappa) < 1 - loop_margin
        else:
            u1 = self._u1_given_lamhat(*base, zero, zero, lamhat_filtered) + zero
            kappa, unique = zero, np.ones_like(zero, bool)
        absu = np.abs(u1)
        lamhat, u2, xh_dot, vh_dot = (np.asarray(v) + zero for v in self._outputs(*base, u1, absu, zero))
        return {"u1": u1, "u2": u2, "lamhat": lamhat, "xh_dot": xh_dot, "vh_dot": vh_dot, "kappa": kappa,
                "unique": unique}


    def evaluate_float(self, xh, vh, s, ref, lamd, lamhat_filtered=None,
                       loop_margin: float = DEFAULT_TOLERANCES.sim_loop_solvability_margin):
        """evaluate() for one member on Python floats: (u1, u2, λ̂, d/dt x̂2, d/dt v̂, unique).

        Arithmetic that overflows or divides by zero raises here where numpy returns inf or nan; the caller
        treats both alike (a non-finite derivative is an event)."""
        base = (xh, vh, s, *ref, lamd)
        if self.lag is None:
            a, beta, r = self._loop_terms_float(*base, 0.0, 0.0, 0.0)
            kappa = beta / a if a != 0 else math.inf
            u1 = r / (a - beta) if r >= 0 else r / (a + beta)
            unique = abs(kappa) < 1 - loop_margin
        else:
            u1 = self._u1_given_lamhat_float(*base, 0.0, 0.0, lamhat_filtered)
            unique = True
        lamhat, u2, xh_dot, vh_dot = self._outputs_float(*base, u1, abs(u1), 0.0)
        return u1, u2, lamhat, xh_dot, vh_dot, unique


def reading_field(reading: ObserverReading):
    """The compiled reduced-loop field for an observer reading: the controller's expressions with the gains as
    symbols, compiled once and shared by every gain set, reference and lag."""
    return _reading_compiled(reading)[0]


def reading_kernel(reading: ObserverReading):
    """The same field as a batched kernel with its event memory in the parameter row (ecf.compiled.kernel_row)."""
    return _reading_compiled(reading)[1]


@shared_memo(maxsize=8)
def _reading_compiled(reading: ObserverReading):
    g = EcfGains(*GAIN_SYMBOLS)
    obs, ctl = printed_observer(g, reading), printed_controller(g, reading)
    loop = loop_coefficients(g, reading)
    outputs = [measured(e) for e in (loop.lamhat_of_u1, ctl["u2"], obs["xhat2_dot"],
                                     obs["vhat_dot"].subs(S.u2, ctl["u2"]))]
    source = field_source([REFERENCES[name][1] for name in REFERENCE_CODES], _t, SIGMA,
                          [measured(e) for e in (loop.a, loop.beta, loop.r)], measured(ctl["u1"]), outputs,
                          printed_reduced()["x2ddot"][0])
    return compiled_field(source)


@dataclass
class EcfRun:
    label: str
    t: np.ndarray
    states: dict  # name -> array (len(t), N)
    signals: dict  # x2d, v2d, lamd, u1, u2, lamhat, lam, kappa ...
    events: list  # per member: None or {"kind", "t"}
    settings: dict
    seconds: float
    extras: dict = field(default_factory=dict)


#: the references on Python floats, for one-member runs
_REFERENCES_FLOAT = {"ramp": lambda t: (t, 1.0, 0.0), "const": lambda t: (1.0, 0.0, 0.0),
                     "sin": lambda t: (1 + 0.5 * math.sin(t), 0.5 * math.cos(t), -0.5 * math.sin(t))}


def _reference(name):
    return REFERENCES[name][0]


@shared_memo(maxsize=1)
def plant_reduced():
    pr = printed_reduced()
    args = [S.x2, S.v, S.u1, S.u2]
    return (sympy.lambdify(args, pr["x2ddot"][0], modules="numpy"),
            sympy.lambdify(args + [S.a], sympy.solve(pr["(43)"], S.lam)[0], modules="numpy"))


@dataclass
class _Solution:
    t: np.ndarray
    y: np.ndarray
    stopped: str | None  # why the run ended before t_final, or None


def _budget_spent(settings, t) -> str:
    return f"step budget of {settings['max_steps']} steps exhausted at t = {t:.4g} (the run turned stiff)"


def _integrate(rhs, y0, t_final, settings, compiled=None):
    """Step a scipy solver, sampling the dense output on the t_eval grid, within a wall-clock budget.

    A run that turns stiff (explicit steps collapse, e.g. a diverging observer's cubic) is stopped at the budget
    and returned up to that time with the reason; the budget counts steps, so the cut is reproducible.
    Solver failure raises IntegrationError. ``compiled``: the field's kernel, its parameter row, the member count
    and the (frozen, kind, when) arrays to fill, integrated by the compiled DOP853 when that is the method: the
    same steps, without Python."""
    require_online("a closed-loop simulation of the reduced or DAE loop")

    t_eval = np.linspace(0.0, t_final, int(settings["samples"]))
    if compiled is not None and settings["method"] == "DOP853":
        kernel, row, members, memory = compiled
        run = dop853(kernel, row, 1, y0, t_final, rtol=settings["rtol"], atol=settings["atol"],
                     max_step=settings["max_step"], t_eval=t_eval, sample_slack=1e-12,
                     max_steps=int(settings["max_steps"]))
        for target, value in zip(memory, memory_of(row, members)):  # the events, as the field recorded them
            target[:] = value
        if run.status == TOO_SMALL_STEP:
            raise IntegrationError(f"DOP853 failed at t = {run.t_last:.4g}: {run.message}")
        return _Solution(run.t, run.y, _budget_spent(settings, run.t_last) if run.status == STEP_BUDGET else None)
    solver_class = {"DOP853": DOP853, "RK45": RK45, "Radau": Radau}[settings["method"]]
    with np.errstate(all="ignore"):
        solver = solver_class(rhs, 0.0, np.asarray(y0, float), t_final, rtol=settings["rtol"], atol=settings["atol"],
                              max_step=settings["max_step"])
        ts, ys, k, stopped, steps = [], [], 0, None, 0
        while solver.status == "running":
            t_old = solver.t
            message = solver.step()
            if solver.status == "failed":
                raise IntegrationError(f"{settings['method']} failed at t = {solver.t:.4g}: {message}")
            dense = None  # built only for a step that holds output samples: it costs extra evaluations
            while k < t_eval.size and t_eval[k] <= solver.t + 1e-12:
                if t_eval[k] >= t_old - 1e-12:
                    dense = dense or solver.dense_output()
                    ts.append(t_eval[k])
                    ys.append(dense(t_eval[k]))
                k += 1
            steps += 1
            if steps >= settings["max_steps"]:
                stopped = _budget_spent(settings, solver.t)
                break
    return _Solution(np.array(ts), np.array(ys).T, stopped)


def simulate_reduced(controller: EcfController, x0, *, reference="ramp", lamd=10.0, label="run", settings=None,
                     lamhat0=None, tolerances: Tolerances = DEFAULT_TOLERANCES) -> EcfRun:
    """x0: array (4,) or (N, 4) of (x2, ẋ2, x̂2, v̂); with a lag, lamhat0 is the filter's initial state."""
    settings = {**run_settings(tolerances), **(settings or {})}
    margin = settings["loop_margin"]
    x0 = np.atleast_2d(np.asarray(x0, float))
    N = x0.shape[0]
    ref_of = _reference(reference)
    acc, lam_of = plant_reduced()
    lag = controller.lag
    width = 5 if lag is not None else 4
    frozen = np.zeros(N, bool)
    kind, when = np.zeros(N, np.int64), np.zeros(N)  # why and when a member was frozen (it may fall between samples)
    divergence = float(settings["divergence"])
    field = reading_field(controller.reading)
    p = controller.field_parameters(lamd, margin, divergence)
    code, lagged = REFERENCE_CODES.index(reference), lag is not None

    def rhs(t, y):
        return field(float(t), np.ascontiguousarray(y, dtype=float), N, p, code, lagged, frozen, kind, when)

    started = time.perf_counter()
    y0 = np.vstack([x0.T] + ([np.full((1, N), 3.0 if lamhat0 is None else lamhat0)] if lag is not None else [])).ravel()
    _hold_to_numpy(lambda *state: field(0.0, np.ascontiguousarray(y0, dtype=float), N, p, code, lagged, *state),
                   controller, y0, N, width, ref_of, float(lamd), margin, divergence)
    # a frozen member integrates on at zero derivative to t_final, so every run of a horizon has the same samples
    row = kernel_row(p, code, lagged, frozen, kind, when)
    sol = _integrate(rhs, y0, float(settings["t_final"]), settings,
                     compiled=(reading_kernel(controller.reading), row, N, (frozen, kind, when)))
    frozen_at = [{"kind": _freeze_kind(kind[k] == FROZEN_NOT_UNIQUE, kind[k] == FROZEN_FAR, divergence),
                  "t": float(when[k])} if frozen[k] else None for k in range(N)]
    Y = sol.y.reshape(width, N, -1).transpose(0, 2, 1)  # (width, T, N)
    t = sol.t
    x2, v, xh, vh = Y[:4]
    ref = [np.broadcast_to(np.asarray(r, float)[:, None] if np.ndim(r) else r, x2.shape) for r in ref_of(t)]
    s = x2 + v - xh - vh
    out = controller.evaluate(xh, vh, s, ref, lamd, Y[4] if lag is not None else None, margin)
    a = acc(x2, v, out["u1"], out["u2"])
    lam = lam_of(x2, v, out["u1"], out["u2"], a)
    events = _events(t, out["unique"], _spread(x2, v, xh, vh, ref) > settings["divergence"], sol.stopped,
                     settings["divergence"], frozen_at)
    signals = {"x2d": ref[0], "v2d": ref[1], "lamd": np.full_like(x2, lamd), "u1": out["u1"], "u2": out["u2"],
               "lamhat": out["lamhat"], "lam": lam, "kappa": out["kappa"]}
    if lag is not None:
        signals["lamhat_filtered"] = Y[4]
    return EcfRun(label, t, {"x2": x2, "x2dot": v, "xhat2": xh, "vhat": vh}, signals, events,
                  {**settings, "reference": reference, "lambda_d": lamd, "lag": lag, "plant": "reduced (43)–(44)"},
                  time.perf_counter() - started)


def numpy_field(controller: EcfController, t: float, y, N: int, ref_of, lamd: float, margin: float,
                divergence: float):
    """The reduced loop's derivative by the numpy evaluation of the controller's expressions, and which members
    are at an event (loop not uniquely solvable, error above ``divergence``, non-finite derivative): the
    reference the compiled field is held to."""
    lag = controller.lag
    Y = np.asarray(y, float).reshape(5 if lag is not None else 4, N)
    x2, v, xh, vh = Y[:4]
    ref = ref_of(t)
    out = controller.evaluate(xh, vh, x2 + v - xh - vh, ref, lamd, Y[4] if lag is not None else None, margin)
    acc, _ = plant_reduced()
    d = [v, acc(x2, v, out["u1"], out["u2"]), out["xh_dot"], out["vh_dot"]]
    if lag is not None:
        d.append((out["lamhat"] - Y[4]) / lag)
    with np.errstate(all="ignore"):
        D = np.vstack([np.broadcast_to(np.asarray(c, float), (N,)) for c in d])
        event = (_spread(x2, v, xh, vh, ref) > divergence) | ~np.isfinite(D).all(axis=0) | ~out["unique"]
    return D, event


#: relative agreement the compiled field must show with the numpy evaluation before a run may start
FIELD_AGREEMENT = 1e-9


def _hold_to_numpy(field_at_start, controller, y0, N, width, ref_of, lamd, margin, divergence):
    frozen, kind, when = np.zeros(N, bool), np.zeros(N, np.int64), np.zeros(N)
    compiled = field_at_start(frozen, kind, when).reshape(width, N)
    reference, event = numpy_field(controller, 0.0, y0, N, ref_of, lamd, margin, divergence)
    if not np.array_equal(frozen, event):
        raise IntegrationError("the compiled field of the reduced loop and its numpy evaluation disagree on which "
                               "members start at an event")
    live = ~event
    scale = np.maximum(1.0, np.abs(reference[:, live]))
    gap = float(np.max(np.abs(compiled[:, live] - reference[:, live]) / scale)) if live.any() else 0.0
    if not gap <= FIELD_AGREEMENT:
        raise IntegrationError(f"the compiled field of the reduced loop differs from its numpy evaluation by {gap:.3g} "
                               "(relative) at an initial state")


def _spread(x2, v, xh, vh, ref):
    """Largest tracking or observer error; a member above the run's error bound is frozen and flagged."""
    return np.maximum.reduce([np.abs(x2 - ref[0]), np.abs(v - ref[1]), np.abs(xh - x2), np.abs(vh - v)])


def _freeze_kind(not_unique: bool, far: bool, bound: float) -> str:
    if not_unique:
        return "loop not uniquely solvable (|κ| ≥ 1 − 1e-3)"
    if far:
        return f"tracking or observer error above {bound:.0e}".replace("e+0", "e")
    return "non-finite derivative"


def _events(t, unique, diverged, stopped=None, bound=DEFAULT_TOLERANCES.sim_reduced_error_bound, frozen_at=None):
    """Per member: the first sampled event, else the integrator's freeze (between samples), else the stop."""
    events = []
    for k in range(unique.shape[1]):
        bad = np.flatnonzero(~unique[:, k])
        far = np.flatnonzero(diverged[:, k])
        if bad.size:
            events.append({"kind": _freeze_kind(True, False, bound), "t": float(t[bad[0]])})
        elif far.size:
            events.append({"kind": _freeze_kind(False, True, bound), "t": float(t[far[0]])})
        elif frozen_at is not None and frozen_at[k] is not None:
            events.append(frozen_at[k])
        elif stopped:
            events.append({"kind": stopped, "t": float(t[-1])})
        else:
            events.append(None)
    return events


def simulate_dae(controller: EcfController, reduction, x0, *, reference="ramp", lamd=10.0, label="DAE",
                 settings=None, tolerances: Tolerances = DEFAULT_TOLERANCES) -> EcfRun:
    """The constrained robot in q with the same controller; q(0) = Q(0, x2(0)), q̇(0) = Tẋ(0)."""
    settings = {**run_settings(tolerances), **(settings or {})}
    margin = settings["loop_margin"]
    robot = reduction.robot
    alpha = settings["baumgarte_alpha"]
    qs, qds, us = list(robot.q), list(robot.qdot), list(robot.u)
    A_fn = sympy.lambdify(qs + qds, robot.dae_matrix(), modules="numpy")
    b_fn = sympy.lambdify(qs + qds + us, robot.dae_rhs(alpha), modules="numpy")
    ybar = (sympy.Matrix([[0, 2]]) * robot.output)[0, 0] / 2  # ȳ/2 = x2 + ẋ2 on the manifold
    y_fn = sympy.lambdify(qs + qds, ybar, modules="numpy")
    phi_fn = sympy.lambdify(qs, robot.phi[0], modules="numpy")
    x2_of_q = sympy.lambdify(qs, robot.q[reduction.free[0]], modules="numpy")
    Q0 = sympy.lambdify(list(reduction.x2), reduction.Q.subs({x: 0 for x in reduction.x1}), modules="numpy")
    T0 = sympy.lambdify(list(reduction.x2), reduction.T, modules="numpy")
    ref_of = _reference(reference)
    x2_0, v_0, xh0, vh0 = (float(c) for c in x0)
    q0 = np.asarray(Q0(x2_0), float).ravel()
    qd0 = (np.asarray(T0(x2_0), float) @ np.array([0.0, v_0])).ravel()

    def algebra(t, y):
        q, qd, xh, vh = y[:2], y[2:4], y[4], y[5]
        s = y_fn(*q, *qd) - xh - vh
        out = controller.evaluate(np.array([xh]), np.array([vh]), np.array([s]), [np.array([r]) for r in ref_of(t)],
                                  lamd, None, margin)
        u = (float(out["u1"][0]), float(out["u2"][0]))
        sol = np.linalg.solve(np.asarray(A_fn(*q, *qd), float), np.asarray(b_fn(*q, *qd, *u), float).ravel())
        return sol, out

    ref_float = _REFERENCES_FLOAT[reference]

    def rhs(t, y):
        q, qd, xh, vh = y[:2], y[2:4], float(y[4]), float(y[5])
        try:
            u1, u2, _, xh_dot, vh_dot, _ = controller.evaluate_float(
                xh, vh, float(y_fn(*q, *qd)) - xh - vh, ref_float(t), lamd, None, margin)
        except (OverflowError, ZeroDivisionError, ValueError):  # numpy's inf/nan, as the solver would see them
            sol, out = algebra(t, y)
            return np.concatenate([y[2:4], sol[:2], out["xh_dot"], out["vh_dot"]])
        sol = np.linalg.solve(np.asarray(A_fn(*q, *qd), float), np.asarray(b_fn(*q, *qd, u1, u2), float).ravel())
        return np.array([y[2], y[3], sol[0], sol[1], xh_dot, vh_dot])

    started = time.perf_counter()
    sol = _integrate(rhs, np.concatenate([q0, qd0, [xh0, vh0]]), float(settings["t_final"]), settings)
    lam, drift, lamhat, unique = [], [], [], []
    for k in range(sol.t.size):
        algebraic, out = algebra(sol.t[k], sol.y[:, k])
        lam.append(algebraic[2])
        lamhat.append(out["lamhat"][0])
        unique.append(out["unique"][0])
        drift.append(phi_fn(*sol.y[:2, k]))
    x2 = x2_of_q(*sol.y[:2])
    return EcfRun(label, sol.t, {"q1": sol.y[0], "q2": sol.y[1], "x2": np.asarray(x2, float) + 0 * sol.t,
                                 "xhat2": sol.y[4], "vhat": sol.y[5]},
                  {"lam": np.array(lam), "lamhat": np.array(lamhat), "constraint": np.array(drift)},
                  _events(sol.t, np.array(unique)[:, None], np.zeros((sol.t.size, 1), bool), sol.stopped),
                  {**settings, "reference": reference, "lambda_d": lamd, "plant": f"DAE in q ({robot.name})"},
                  time.perf_counter() - started)


def initial_algebraic_values(controller: EcfController, x0, *, reference="ramp", lamd=10.0) -> dict:
    """λ(0), λ̂(0), u1(0) from the differential state alone, with every loop root (not only a unique one)."""

    x2, v, xh, vh = (float(c) for c in x0)
    ref = [float(np.asarray(r)) for r in _reference(reference)(0.0)]
    s = x2 + v - xh - vh
    one = lambda f, *extra: float(np.asarray(f(xh, vh, s, *ref, lamd, *extra)))  # noqa: E731
    acc, lam_of = plant_reduced()
    roots = solve_loop(one(controller._a, 0, 0, 0), one(controller._beta, 0, 0, 0), one(controller._r, 0, 0, 0))
    out = []
    for u1 in roots:
        u2 = one(controller.u2_given_u1, u1, abs(u1), 0)
        a = float(acc(x2, v, u1, u2))
        out.append({"u1": u1, "u2": u2, "lambdahat": one(controller.lamhat_given_u1, u1, abs(u1), 0),
                    "lambda": float(lam_of(x2, v, u1, u2, a))})
    return {"roots": out, "s": s}


# ---------------------------------------------------------------- the paper run, shared by the proofs


def run_key(ctx):
    """What a paper run depends on: the gains, the reference, λd, the horizon and the initial state."""
    g = ctx.g
    return (tuple(str(getattr(g, k)) for k in ("G1o", "G2o", "G3o", "H", "Gv", "Gd", "Gf")), ctx.reference,
            str(ctx.lamd), float(ctx.gains["simulation.t_final"]),
            tuple(float(ctx.gains[f"initial.{k}"]) for k in ("x2", "x2dot", "xhat2", "vhat")))


@shared_memo(maxsize=None)
def cached_controller(gains_key, reading=ObserverReading(), lag=None):
    return EcfController(EcfGains(*(sympy.nsimplify(v) for v in gains_key)), reading, lag)


@shared_memo(maxsize=16)
def cached_run(key, reading=ObserverReading(), lag=None, reference=None, lamd=None, t_final=None, divergence=None,
               tolerances: Tolerances = DEFAULT_TOLERANCES):
    gains_key, ref, lamd0, t0, x0 = key
    settings = {"t_final": t_final or t0} | ({"divergence": divergence} if divergence is not None else {})
    return simulate_reduced(cached_controller(gains_key, reading, lag), np.array(x0), reference=reference or ref,
                            lamd=float(lamd0 if lamd is None else lamd), settings=settings, label="paper run",
                            tolerances=tolerances)


@shared_memo(maxsize=4)
def cached_dae(key, pair, tolerances: Tolerances = DEFAULT_TOLERANCES):
    gains_key, ref, lamd0, t0, x0 = key
    return simulate_dae(cached_controller(gains_key), example_reduction(*pair), np.array(x0), reference=ref,
                        lamd=float(lamd0), settings={"t_final": t0}, label=f"DAE {pair[0]}/{pair[1]}",
                        tolerances=tolerances)


def paper_run(ctx):
    """The gain set's paper run, integrated once per process and shared by the three proofs of paper 000."""
    return cached_run(run_key(ctx), tolerances=ctx.tolerances)


def dae_run(ctx, pair):
    return cached_dae(run_key(ctx), tuple(pair), ctx.tolerances)
