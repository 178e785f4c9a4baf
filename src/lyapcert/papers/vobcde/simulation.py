"""Simulation of the observer-based tracking loop (paper 002, Sec. 4): the
controller and observers of ``ObserverTracking`` on a plant with its own
parameters, smoothed friction and an optional constant disturbance.

Runs of every plant, update-law reading and initial condition are stacked into
one ODE and integrated together: the vector field is the sympy expression
compiled into one loop over the runs (``compiled``), so k runs cost little
more than one. The
tolerances are divided by √k so that each run keeps at least the requested
accuracy under the solver's RMS error norm.
"""

from __future__ import annotations

import time
from types import SimpleNamespace
from dataclasses import dataclass, field

import numpy as np
import sympy
from scipy.integrate import solve_ivp
import mpmath
from scipy.sparse import block_diag

from lyapcert.engine.compiled import LinearSolve, compile_batch
from lyapcert.engine.dop853 import dop853
from lyapcert.engine.radau import radau
from lyapcert.core.errors import InputError, IntegrationError
from lyapcert.core.offline import require_online
from lyapcert.papers.vobcde.friction import joint_friction
from lyapcert.models.mechanics import Manipulator
from lyapcert.papers.vobcde.tracking import ObserverTracking, pdot_parameters
from lyapcert.models.trajectory import DesiredTrajectory
from lyapcert.core.expression_reader import as_sympy

__all__ = ["RunCase", "TrackingSimulator", "LazySimulator", "INITIAL_CONDITIONS"]

#: Radau's Jacobian of a stack of at most this many states is dense (block-sparse above it)
DENSE_JACOBIAN_STATES = 256

#: Initial conditions of spec §8 (not given in the paper).
INITIAL_CONDITIONS = ("matched", "rest", "zero")


@dataclass(frozen=True)
class RunCase:
    label: str
    plant: dict  # parameter name -> exact value
    reading: str
    ic: str = "matched"
    friction: bool = True
    constant_d: tuple = ()  # a constant disturbance added to the plant ((): none)


@dataclass
class RunRecord:
    case: RunCase
    t: np.ndarray
    signals: dict  # name -> array (len(t), n) or (len(t),)
    method: str
    seconds: float
    stats: dict = field(default_factory=dict)


class TrackingSimulator:
    """One symbolic closed loop, parameterised by plant, β (Bc, s), friction switch and constant d."""

    def __init__(self, controller: ObserverTracking, plant_template: Manipulator, trajectory: DesiredTrajectory,
                 friction: dict, stiction: str = "sat"):
        self.controller, self.template, self.trajectory = controller, plant_template, trajectory
        self.friction, self.stiction = friction, stiction
        c, n = controller, controller.n
        self.n = n
        t = trajectory.time
        self.Bc = sympy.Matrix(n, n, sympy.symbols(f"Bc0:{n * n}", real=True))
        self.s_minv = sympy.Symbol("s_minv", real=True)
        self.friction_on = sympy.Symbol("friction_on", real=True)
        self.dc = sympy.Matrix(sympy.symbols(f"dc1:{n + 1}", real=True))
        self.plant_symbols = tuple(plant_template.parameters)
        self.parameters = tuple(self.Bc) + (self.s_minv, self.friction_on) + tuple(self.dc) + self.plant_symbols
        signals = {**dict(zip(c.qd, trajectory.derivative(0))), **dict(zip(c.vd, trajectory.derivative(1))),
                   **dict(zip(c.ad, trajectory.derivative(2)))}
        tau = c.tau
        plant_q = dict(zip(plant_template.q, c.q))
        plant_v = dict(zip(plant_template.qdot, c.qdot))
        Mp = plant_template.D.xreplace(plant_q)
        Cp = plant_template.C.xreplace({**plant_q, **plant_v})
        Gp = plant_template.tau_g.xreplace(plant_q)
        w = joint_friction(c.qdot, tau, friction["c1"], friction["c2"], friction["mu_f"], stiction)
        # the plant's q̈ solves Mp(q) q̈ = τ − Cp q̇ − Gp − w − d, and the observer's u = Mn⁻¹KpE of (25) solves
        # Mn(q) u = KpE, numerically at every evaluation: never Mp⁻¹ or Mn⁻¹
        qddot = sympy.Matrix(sympy.symbols(f"qddot1:{n + 1}", real=True))
        dynamics = LinearSolve(tuple(qddot), Mp, (tau - Cp * c.qdot - Gp - self.friction_on * w - self.dc).xreplace(signals))
        both = LinearSolve(tuple(qddot) + tuple(c.u), sympy.diag(Mp, c.Mn),
                           sympy.Matrix.vstack(dynamics.rhs, (c.gains.Kp * (c.qd - c.q)).xreplace(signals)))
        rhs = sympy.Matrix.vstack(c.qdot, qddot, c.zdot, c.pdot_with(self.Bc, self.s_minv)).xreplace(signals)
        self.states = tuple(c.q) + tuple(c.qdot) + tuple(c.z) + tuple(c.p)
        args = [t, *self.states, *self.parameters]
        self._rhs = compile_batch(t, self.states, self.parameters, list(rhs), solve=both)
        outputs = {"tau": tau, "qddot": qddot, "qhat_dot": c.qhat_dot, "dhat": c.dhat,
                   "lumped_d": tau - c.Mn * qddot - c.model.C * c.qdot - c.Gn}
        self._output_exprs = {k: v.xreplace(signals) for k, v in outputs.items()}
        self._args = args
        self._qddot = tuple(qddot)
        self._dynamics = {"M": sympy.lambdify(args, dynamics.matrix.tolist(), modules="numpy", cse=True),
                          "b": sympy.lambdify(args, list(dynamics.rhs), modules="numpy", cse=True)}
        self._dynamics_exprs = dynamics
        self._lumped_mp = None
        self._outputs = {k: sympy.lambdify(args + list(qddot), list(v), modules="numpy", cse=True)
                         for k, v in self._output_exprs.items()}
        self._H = sympy.lambdify([*c.q, *c.e, *c.ed, *c.w, *c.eps], c.H, modules="numpy", cse=True)
        self.qd_fn = [trajectory.numeric(k) for k in range(3)]

    def exact_parameters(self, case: RunCase) -> list:
        bc, s = pdot_parameters(case.reading, self.controller.gains)
        d = list(case.constant_d) or [0] * self.n
        plant = [as_sympy(case.plant[str(p)]) for p in self.plant_symbols]
        return [as_sympy(v) for v in list(bc) + [s, 1 if case.friction else 0] + d + plant]

    def parameter_values(self, case: RunCase) -> list:
        return [float(v) for v in self.exact_parameters(case)]

    def exact_initial_state(self, case: RunCase) -> list:
        """(q, q̇, z, p) at t = 0 as exact sympy numbers (spec §8): q̂̇(0) = q̇(0), d̂(0) = 0."""
        if case.ic not in INITIAL_CONDITIONS:
            raise InputError(f"ic: expected one of {', '.join(INITIAL_CONDITIONS)}, found {case.ic!r}")
        g, t = self.controller.gains, self.trajectory.time
        zero = sympy.zeros(self.n, 1)
        q0 = self.trajectory.derivative(0).subs(t, 0) if case.ic in ("matched", "rest") else zero
        v0 = self.trajectory.derivative(1).subs(t, 0) if case.ic == "matched" else zero
        z0 = v0 - g.L * q0
        p0 = g.phi * v0
        return list(q0) + list(v0) + list(z0) + list(p0)

    def initial_state(self, case: RunCase) -> np.ndarray:
        return np.array([float(v) for v in self.exact_initial_state(case)])

    def initial_error_norm(self, case: RunCase, digits: int = 50):
        """‖y(0)‖ = ‖(Ė, q̃̇, E, φĖ − Ed)(0)‖ from the sympy model at the exact initial state, to ``digits``
        digits (Ed(0) = d̂(0) − d(0), with the lumped d(0) of the run's plant and friction)."""
        n, g, t = self.n, self.controller.gains, self.trajectory.time
        x0 = self.exact_initial_state(case)
        if self._lumped_mp is None:  # the same sympy expressions as the simulation, evaluated by mpmath
            self._lumped_mp = tuple(sympy.lambdify(self._args + extra, expr, modules="mpmath") for extra, expr in (
                ([], self._dynamics_exprs.matrix.tolist()), ([], list(self._dynamics_exprs.rhs)),
                (list(self._qddot), list(self._output_exprs["lumped_d"]))))
        matrix_mp, rhs_mp, lumped_mp = self._lumped_mp
        with mpmath.workdps(digits + 10):
            values = [mpmath.mpf(sympy.N(v, digits + 10)) for v in [0] + x0 + self.exact_parameters(case)]
            qddot0 = mpmath.lu_solve(mpmath.matrix(matrix_mp(*values)), mpmath.matrix(rhs_mp(*values)))
            d0 = sympy.Matrix([sympy.Float(str(v), digits + 10) for v in lumped_mp(*values, *qddot0)])
        q0, v0 = sympy.Matrix(x0[:n]), sympy.Matrix(x0[n:2 * n])
        E0 = self.trajectory.derivative(0).subs(t, 0) - q0
        Edot0 = self.trajectory.derivative(1).subs(t, 0) - v0
        y0 = list(Edot0) + [0] * n + list(E0) + list(g.phi * Edot0 + d0)  # q̃̇(0) = 0, d̂(0) = 0
        return sympy.sqrt(sum(as_sympy(v) ** 2 for v in y0)).evalf(digits)

    def run(self, cases, t_final: float, *, method: str = "DOP853", rtol=1e-9, atol=1e-11, max_step=2e-4,
            samples_per_second: int = 1000, progress=None) -> list[RunRecord]:
        require_online("closed-loop tracking simulations")
        k, m = len(cases), 4 * self.n
        params = np.array([self.parameter_values(c) for c in cases]).T  # (P, k)
        rows = np.ascontiguousarray(params.T)  # (k, P): one run per row, as the compiled field reads them
        x0 = np.concatenate([self.initial_state(c) for c in cases])
        shrink = np.sqrt(k)  # per-run accuracy under the RMS norm of the stacked system
        calls = [0]
        next_report = [0.0]

        def f(t, x):
            calls[0] += 1
            if progress and t >= next_report[0]:
                progress(f"integrating {k} runs with {method}: t = {t:.2f} / {t_final:g} s")
                next_report[0] = t + 0.25
            if x.ndim == 1:
                return self._rhs(t, x.reshape(k, m), rows).ravel()
            # the finite-difference Jacobian's columns (vectorized call): every column is k runs, all of them
            # evaluated in one kernel call, with each run's own parameter row
            columns = x.shape[1]
            states = x.T.reshape(columns * k, m)
            return self._rhs(t, states, np.tile(rows, (columns, 1))).reshape(columns, k * m).T

        t_eval = np.linspace(0.0, t_final, int(round(t_final * samples_per_second)) + 1)
        options = {"rtol": rtol / shrink, "atol": atol / shrink, "t_eval": t_eval, "dense_output": False}
        if method == "Radau" and k * m <= DENSE_JACOBIAN_STATES:
            # a dense Jacobian by finite differences, all columns in one vectorized kernel call: for the few
            # runs of a cross-check, dense LU costs far less than the sparse one's per-step bookkeeping
            options["vectorized"] = True
        elif method == "Radau":
            options["jac_sparsity"] = block_diag([np.ones((m, m))] * k)
        else:
            options["max_step"] = max_step
        started = time.perf_counter()
        if method == "DOP853":  # scipy's DOP853 step for step, compiled with the field: no Python per call
            run = dop853(self._rhs.kernel, rows, k, x0, t_final, rtol=options["rtol"],
                         atol=options["atol"], max_step=max_step, t_eval=t_eval)
            solution = SimpleNamespace(t=run.t, y=run.y, status=run.status, message=run.message)
            calls[0] = run.nfev
        elif method == "Radau" and options.get("vectorized"):  # scipy's Radau with the dense Jacobian, compiled
            run = radau(self._rhs.kernel, rows, k, x0, t_final, rtol=options["rtol"], atol=options["atol"],
                        t_eval=t_eval)
            solution = SimpleNamespace(t=run.t, y=run.y, status=run.status, message=run.message)
            calls[0] = run.nfev + run.jacobian_calls  # as counted before: a Jacobian's columns were one call
        else:
            solution = solve_ivp(f, (0.0, t_final), x0, method=method, **options)
        seconds = time.perf_counter() - started
        if solution.status != 0:
            raise IntegrationError(f"{method}: {solution.message}")
        records = []
        for i, case in enumerate(cases):
            X = solution.y[i * m:(i + 1) * m]
            records.append(RunRecord(case, solution.t, self._signals(solution.t, X, params[:, i]), method, seconds,
                                     {"rhs_calls": calls[0], "steps": int(solution.t.size), "runs_stacked": k,
                                      "rtol": rtol / shrink, "atol": atol / shrink}))
        return records

    def _signals(self, t, X, params) -> dict:
        n = self.n
        q, qdot = X[:n].T, X[n:2 * n].T

        def along(values):  # an expression list evaluated on the samples, constants broadcast: (len(t), k)
            return np.stack([np.broadcast_to(np.asarray(v, dtype=float), t.shape) for v in values], axis=-1)

        M = np.stack([along(row) for row in self._dynamics["M"](t, *X, *params)], axis=1)  # (len(t), n, n)
        qddot = np.linalg.solve(M, along(self._dynamics["b"](t, *X, *params))[..., None])[..., 0]
        out = {k: along(fn(t, *X, *params, *qddot.T)) for k, fn in self._outputs.items()}
        qd, vd = self.qd_fn[0](t), self.qd_fn[1](t)
        E, Edot = qd - q, vd - qdot
        qtilde_dot = qdot - out["qhat_dot"]
        Ed = out["dhat"] - out["lumped_d"]
        H = self._H(*q.T, *E.T, *Edot.T, *qtilde_dot.T, *Ed.T)
        d_rate = np.gradient(out["lumped_d"], t, axis=0)
        return {"t": t, "q": q, "qdot": qdot, "qd": qd, "qdot_d": vd, "E": E, "Edot": Edot, "qtilde_dot": qtilde_dot,
                "qhat_dot": out["qhat_dot"], "dhat": out["dhat"], "lumped_d": out["lumped_d"], "Ed": Ed,
                "d_rate": d_rate, "tau": out["tau"], "speed": np.linalg.norm(qdot, axis=1),
                "H": np.broadcast_to(np.asarray(H, dtype=float), t.shape)}


class LazySimulator:
    """A TrackingSimulator built (and its loop compiled) only when a simulation obligation first runs."""

    def __init__(self, controller, plant_template, trajectory, friction, stiction):
        self.args, self._sim = (controller, plant_template, trajectory, friction, stiction), None

    def ensure(self) -> TrackingSimulator:
        if self._sim is None:
            self._sim = TrackingSimulator(*self.args)
        return self._sim

    def run(self, *args, **kwargs):
        return self.ensure().run(*args, **kwargs)
