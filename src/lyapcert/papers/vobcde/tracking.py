"""Trajectory tracking with a velocity observer and a disturbance observer
(paper 002, Sec. 3.2): controller (23), observers (24)–(27), the error
coordinates, Q (38), H (37) and the printed forms (35), (36), (46).

Everything is derived from one ``Manipulator`` (the nominal model the
controller uses). The plant of the proof is (2) with a constant lumped
disturbance d (Assumption 2). The desired trajectory enters as the free
signals qd, q̇d, q̈d (with d/dt qd = q̇d, ...), so every identity holds for every
trajectory; the simulation substitutes the actual qd(t).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import sympy

from lyapcert.core.errors import InputError, ModelError
from lyapcert.certify.implicit import ImplicitUnknowns
from lyapcert.models.dynamics import ClosedLoop
from lyapcert.models.mechanics import Manipulator
from lyapcert.core.expression_reader import as_sympy

__all__ = ["KnownRobotTracking", "PDOT_READINGS", "ObserverGains", "ObserverTracking", "one_dof_model", "pdot_parameters"]

#: Readings of the update law ṗ = φq̈d + βE (spec §5): β per reading.
PDOT_READINGS = ("p26", "p26-Minv", "p45", "p45-paren")


@dataclass(frozen=True)
class ObserverGains:
    Kp: sympy.Matrix
    Kv: sympy.Matrix
    L: sympy.Matrix
    phi: sympy.Matrix
    mu: sympy.Matrix
    psi: sympy.Matrix

    @staticmethod
    def diagonal_symbols(n: int) -> "ObserverGains":
        def diag(name):
            return sympy.diag(*sympy.symbols(f"{name}1:{n + 1}", positive=True))

        return ObserverGains(diag("kp"), diag("kv"), diag("l"), diag("phi"), diag("mu"), diag("psi"))


def pdot_parameters(reading: str, gains: ObserverGains):
    """(Bc, s) with βE = Bc·E + s·φu, u = Mn⁻¹KpE: every reading of ṗ = φq̈d + βE as parameters of one loop, so runs
    of every reading can be integrated side by side, and p26-Minv needs no Mn⁻¹ (u is solved for, never formed)."""
    n = gains.Kp.shape[0]
    if reading == "p26":
        return gains.phi * gains.Kp, 0
    if reading == "p26-Minv":
        return sympy.zeros(n, n), 1
    if reading == "p45":
        return gains.mu.inv() * gains.psi, 0
    if reading == "p45-paren":
        return gains.phi * gains.mu.inv() * gains.psi, 0
    raise InputError(f"pdot: expected one of {', '.join(PDOT_READINGS)}, found {reading!r}")


def _vector(name, n):
    return sympy.Matrix(sympy.symbols(f"{name}1:{n + 1}", real=True))


def one_dof_model() -> Manipulator:
    """The 1-DOF reduction of the spec (O19, O20a, O33): Mn = m, Cn = Gn = 0."""
    q, v, m = sympy.Symbol("q1", real=True), sympy.Symbol("qdot1", real=True), sympy.Symbol("m", positive=True)
    return Manipulator("1-DOF reduction", (q,), (v,), sympy.Matrix([[m]]), sympy.Integer(0), (m,))


class ObserverTracking:
    """Controller (23) + observers (24)–(27) on the nominal model, plant (2) with constant d."""

    def __init__(self, model: Manipulator, gains: ObserverGains, reading: str = "p26"):
        self.model, self.gains, self.reading = model, gains, reading
        n = self.n = model.n
        self.q, self.qdot = sympy.Matrix(model.q), sympy.Matrix(model.qdot)
        self.z, self.p = _vector("z", n), _vector("p", n)
        self.qd, self.vd, self.ad, self.jd = (_vector(s, n) for s in ("qd", "qdotd", "qddotd", "qdddotd"))
        self.d = _vector("d", n)  # the lumped disturbance of (2), constant (Assumption 2)
        # error coordinates E, Ė, q̃̇, Ed
        self.e, self.ed, self.w, self.eps = (_vector(s, n) for s in ("E", "Edot", "qtildedot", "Ed"))
        self.Mn = model.D
        self.Gn = model.tau_g
        # q̈ of the plant and u = Mn⁻¹KpE of (25) are unknowns defined by Mn q̈ = τ − Cn q̇ − Gn − d and Mn u = KpE:
        # solved numerically in a simulation, never by a symbolic Mn⁻¹ (see ``implicit``)
        self.qddot, self.u = _vector("qddot", n), _vector("u", n)
        self.pdot_parameters = pdot_parameters(reading, gains)

    # -- the paper's pieces, derived --------------------------------------------------------
    def coriolis(self, x) -> sympy.Matrix:
        """Cn(q, x): the model's Coriolis matrix with q̇ replaced by x."""
        return self.model.C.xreplace(dict(zip(self.model.qdot, list(x))))

    @property
    def qhat_dot(self):  # (24)
        return self.z + self.gains.L * self.q

    @property
    def dhat(self):  # (27)
        return self.p - self.gains.phi * self.qhat_dot

    @property
    def tau(self):  # (23)
        g, E = self.gains, self.qd - self.q
        return (self.Mn * self.ad + self.coriolis(self.qhat_dot) * self.vd + self.Gn
                + g.Kv * (self.vd - self.qhat_dot) + g.Kp * E + self.dhat)

    @property
    def zdot(self):  # (25), restored reading
        g = self.gains
        return self.ad - g.L * self.qhat_dot + self.u

    @property
    def pdot(self):  # (26)/(45), per reading
        return self.pdot_with(*self.pdot_parameters)

    def pdot_with(self, Bc, s):
        """ṗ = φq̈d + Bc·E + s·φu (see ``pdot_parameters``)."""
        return self.gains.phi * self.ad + Bc * (self.qd - self.q) + s * self.gains.phi * self.u

    @property
    def plant_force(self) -> sympy.Matrix:
        """The right-hand side of the nominal plant (2) solved for Mn q̈: τ − Cn q̇ − Gn − d."""
        return self.tau - self.model.C * self.qdot - self.Gn - self.d

    @cached_property
    def implicit(self) -> ImplicitUnknowns:
        """q̈ and u as the solution of diag(Mn, Mn)·(q̈, u) = (τ − Cn q̇ − Gn − d, KpE), in error coordinates."""
        rhs = sympy.Matrix.vstack(self.plant_force, self.gains.Kp * (self.qd - self.q))
        return ImplicitUnknowns(tuple(self.qddot) + tuple(self.u), sympy.diag(self.Mn, self.Mn),
                                self.in_error_coordinates(rhs), tuple(self.q))

    @cached_property
    def closed_loop(self) -> ClosedLoop:
        """(q, q̇, z, p) with the trajectory signals as states (d/dt qd = q̇d, ...). Its rates hold the unknowns
        q̈ and u of ``implicit``: a rate is an expression in the states and them, never in Mn⁻¹."""
        states = tuple(self.q) + tuple(self.qdot) + tuple(self.z) + tuple(self.p) + tuple(self.qd) + tuple(self.vd) + tuple(self.ad)
        rhs = sympy.Matrix.vstack(self.qdot, self.qddot, self.zdot, self.pdot, self.vd, self.ad, self.jd)
        return ClosedLoop(f"{self.model.name}, observer tracking ({self.reading})", states, rhs)

    # -- error coordinates ------------------------------------------------------------------
    @property
    def error_of_state(self) -> dict:
        """E, Ė, q̃̇, Ed as expressions in the loop's states (and d)."""
        return {"E": self.qd - self.q, "Edot": self.vd - self.qdot, "qtildedot": self.qdot - self.qhat_dot,
                "Ed": self.dhat - self.d}

    @property
    def state_of_error(self) -> dict:
        """The inverse map: loop states in terms of (q, E, Ė, q̃̇, Ed, q̇d, d)."""
        g = self.gains
        qdot = self.vd - self.ed
        qhat = qdot - self.w
        mapping = {}
        for names, values in ((self.qd, self.q + self.e), (self.qdot, qdot), (self.z, qhat - g.L * self.q),
                              (self.p, self.eps + self.d + g.phi * qhat)):
            mapping.update(dict(zip(names, values)))
        return mapping

    def in_error_coordinates(self, expr):
        return as_sympy(expr).xreplace(self.state_of_error)

    def in_states(self, expr):
        """Replace error coordinates by their state expressions."""
        m = {}
        for names, key in ((self.e, "E"), (self.ed, "Edot"), (self.w, "qtildedot"), (self.eps, "Ed")):
            m.update(dict(zip(names, self.error_of_state[key])))
        return as_sympy(expr).xreplace(m)

    def rate(self, expr_in_errors):
        """d/dt along the closed loop of an expression in (q, E, Ė, q̃̇, Ed, q̇d), in error coordinates. The result
        holds the unknowns q̈ and u of ``implicit``."""
        return self.in_error_coordinates(self.closed_loop.derivative(self.in_states(expr_in_errors)))

    def inertia_rate(self, h) -> sympy.Matrix:
        """Mn·ḣ along the loop without Mn⁻¹, for a vector h in error coordinates whose rate holds the unknowns only
        as c·q̈ + c′·u with numbers c, c′ (as Ë and q̃̈ do): then Mn(c·q̈ + c′·u) = c(τ − Cn q̇ − Gn − d) + c′KpE."""
        n, rates = self.n, sympy.Matrix([self.rate(v) for v in h])
        implicit = self.implicit
        coefficients = []
        for block in (self.qddot, self.u):
            J = rates.jacobian(list(block))
            c = J[0, 0]
            if not (c.is_number and J == c * sympy.eye(len(h), n)):
                raise ModelError(f"Mn·ḣ of {list(h)}: the rate holds {list(block)} other than as a number times "
                                 "them, so it would need Mn⁻¹")
            coefficients.append(c)
        free = rates.xreplace({s: 0 for s in implicit.unknowns})
        return (self.Mn * free + coefficients[0] * implicit.rhs[:n, :] + coefficients[1] * implicit.rhs[n:, :]
                ).applyfunc(sympy.expand)

    def along_loop(self, expr):
        """expr with q̈ and u solved for: only where Mn is a constant (the 1-DOF reduction's m), where that is a
        division by parameters; for an arm's Mn(q) it is refused (ModelError), as it would need Mn⁻¹."""
        return self.implicit.eliminate(expr)

    # -- Q, y, H -----------------------------------------------------------------------------
    @property
    def F(self):  # (44)
        return self.gains.phi * self.ed

    @property
    def y(self) -> sympy.Matrix:  # (29)
        return sympy.Matrix.vstack(self.ed, self.w, self.e, self.F - self.eps)

    @property
    def Q(self) -> sympy.Matrix:  # (38)
        n, g, Z = self.n, self.gains, sympy.zeros(self.n, self.n)
        return sympy.Matrix(sympy.BlockMatrix([[self.Mn, Z, Z, Z], [Z, self.Mn, Z, Z], [Z, Z, g.Kp, g.mu],
                                               [Z, Z, g.mu, g.mu]]))[:4 * n, :4 * n]

    @property
    def H(self):  # (37) as ½yᵀQy
        return (self.y.T * self.Q * self.y)[0, 0] / 2

    @property
    def H_printed(self):  # (37) as printed, term by term
        g, E, Ed_, F = self.gains, self.e, self.eps, self.F
        half = sympy.Rational(1, 2)
        return (half * (self.ed.T * self.Mn * self.ed)[0, 0] + half * (self.w.T * self.Mn * self.w)[0, 0]
                + half * (E.T * g.Kp * E)[0, 0] + half * (E.T * g.mu * (F - Ed_))[0, 0]
                + half * ((F - Ed_).T * g.mu * E)[0, 0] + half * ((F - Ed_).T * g.mu * (F - Ed_))[0, 0])

    # -- the paper's printed equations, in error coordinates -----------------------------------
    @property
    def qdot_in_errors(self):
        return self.vd - self.ed

    def eq35_rhs(self):
        """Right-hand side of (35): Mn q̃̈ = ..."""
        g, C, v = self.gains, self.coriolis, self.qdot_in_errors
        return (-C(v) * self.w - C(self.w) * self.ed + C(v) * self.ed + g.Kv * (self.ed + self.w)
                - self.Mn * g.L * self.w + self.eps)

    def eq36_rhs(self):
        """(36) solved for Mn Ë: −Cn(q,q̇)Ė + Cn(q,q̇d)q̃̇ − Kv q̃̇ − Kv Ė − Kp E − Ed."""
        g, C, v = self.gains, self.coriolis, self.qdot_in_errors
        return -C(v) * self.ed + C(self.vd) * self.w - g.Kv * self.w - g.Kv * self.ed - g.Kp * self.e - self.eps

    def eq46(self):
        """Ḣ as printed in (46)."""
        g, C, v, Ed, w, E = self.gains, self.coriolis, self.qdot_in_errors, self.ed, self.w, self.e

        def form(a, M, b):
            return (a.T * M * b)[0, 0]

        return (-form(Ed, g.Kv, Ed) + form(w, g.Kv, w) + form(Ed, C(self.vd), w) - form(w, self.Mn * g.L, w)
                + form(w, C(v), Ed) - form(w, C(w), Ed) - form(Ed, g.phi, Ed) - form(E, g.psi, E)
                + form(Ed, g.phi, w))

    def Hdot_along_loop(self):
        """Ḣ derived from the closed-loop vector field (states q, q̇, z, p; constant d); derived once. It holds the
        unknowns q̈ and u of ``implicit``."""
        return self._hdot

    @cached_property
    def _hdot(self):
        return self.rate(self.H)

    def error_rates(self) -> sympy.Matrix:
        """(Ė, Ë, q̃̈, Ėd) along the loop, in error coordinates, with the unknowns q̈ and u of ``implicit``."""
        return sympy.Matrix([self.rate(c) for c in list(self.e) + list(self.ed) + list(self.w) + list(self.eps)])

    @property
    def error_vector(self) -> sympy.Matrix:
        return sympy.Matrix.vstack(self.e, self.ed, self.w, self.eps)


class KnownRobotTracking:
    """Sec. 3.1: computed-torque-like controller (16) with measured velocity, plant (2) with d = 0."""

    def __init__(self, model: Manipulator, Kp, Kv):
        self.model, self.Kp, self.Kv = model, sympy.Matrix(Kp), sympy.Matrix(Kv)
        n = self.n = model.n
        self.q, self.qdot = sympy.Matrix(model.q), sympy.Matrix(model.qdot)
        self.qd, self.vd, self.ad, self.jd = (_vector(s, n) for s in ("qd", "qdotd", "qddotd", "qdddotd"))
        self.Mn, self.Gn = model.D, model.tau_g

    @property
    def E(self):
        return self.qd - self.q

    @property
    def Edot(self):
        return self.vd - self.qdot

    @property
    def tau(self):  # (16)
        return self.Mn * self.ad + self.model.C * self.vd + self.Gn + self.Kv * self.Edot + self.Kp * self.E

    def plant_dynamics(self, plant: Manipulator) -> tuple:
        """(M, b) with M(q)q̈ = b for a physical plant (its own Coriolis matrix) driven by the controller (16), in
        the controller's coordinates: a simulation solves it numerically, never through M⁻¹."""
        to_plant = {**dict(zip(self.q, plant.q)), **dict(zip(self.qdot, plant.qdot))}
        back = {v: k for k, v in to_plant.items()}
        b = self.tau.xreplace(to_plant) - plant.C * sympy.Matrix(plant.qdot) - plant.tau_g
        return plant.D.xreplace(back), b.xreplace(back)

    @property
    def inertia_times_error_acceleration(self):
        """Mn Ë along the loop without M⁻¹: Mn Ë = Mn q̈d − Mn q̈, and the plant (2) with d = 0 gives
        Mn q̈ = τ − Cn q̇ − Gn."""
        return self.Mn * self.ad - (self.tau - self.model.C * self.qdot - self.Gn)

    def error_equation_residual(self):
        """(17): Mn Ë + Cn Ė + Kv Ė + Kp E along the loop (must vanish), with Mn Ë written without M⁻¹."""
        return self.inertia_times_error_acceleration + self.model.C * self.Edot + self.Kv * self.Edot + self.Kp * self.E

    def lyapunov_rate(self):
        """V̇ of (18) along the loop, without M⁻¹: Ėᵀ(Mn Ë) + ½ĖᵀṀnĖ + ĖᵀKpE (Kp symmetric), with Ṁn the
        derivative of Mn(q) along q̇."""
        Ed, E = self.Edot, self.E
        return ((Ed.T * self.inertia_times_error_acceleration)[0, 0] + (Ed.T * self.model.D_dot * Ed)[0, 0] / 2
                + (Ed.T * self.Kp * E)[0, 0])

    @property
    def lyapunov(self):  # (18)
        return ((self.Edot.T * self.Mn * self.Edot)[0, 0] + (self.E.T * self.Kp * self.E)[0, 0]) / 2
