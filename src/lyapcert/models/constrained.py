"""Constrained manipulators M(q)q̈ + F(q, q̇) = u + Jᵀ(q)λ, φ(q) = 0, and the
McClamroch–Wang reduction to the unconstrained coordinates x2.

Everything is derived from φ and the choice of free coordinates: Q(x) solves
φ(Q(x)) = x1 for the eliminated coordinates, T = ∂Q/∂x, and (8)–(9)
M̄ = TᵀMT, F̄ = Tᵀ[F(Q, Tẋ) + MṪẋ] at x1 = ẋ1 = 0. Nothing is typed in.
The index-1 DAE with Baumgarte stabilisation used by the simulation is built
from the same object.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import sympy

from lyapcert.core.errors import ModelError

__all__ = ["ConstrainedManipulator", "Reduction", "eliminable_coordinates"]


def eliminable_coordinates(phi, q) -> list[int]:
    """Indices of coordinates that the scalar constraint φ is affine in with a nonzero constant coefficient."""
    out = []
    for i, qi in enumerate(q):
        coefficient = sympy.diff(phi, qi)
        if coefficient.is_number and coefficient != 0 and sympy.diff(phi, qi, 2) == 0:
            out.append(i)
    return out


@dataclass(frozen=True)
class ConstrainedManipulator:
    """(1)–(3): M(q)q̈ + F(q, q̇) = u + Jᵀλ, φ(q) = 0, y = y(q, q̇).

    ``M`` may depend on q̇ as well (a reading some OCR'd models need); the
    reduction then evaluates it at q̇ = Tẋ like F.
    """

    name: str
    q: tuple
    qdot: tuple
    M: sympy.Matrix
    F: sympy.Matrix
    phi: sympy.Matrix  # m × 1
    u: tuple
    lam: tuple
    output: sympy.Matrix | None = None

    @property
    def n(self) -> int:
        return len(self.q)

    @property
    def m(self) -> int:
        return self.phi.rows

    @cached_property
    def J(self) -> sympy.Matrix:
        return self.phi.jacobian(list(self.q))

    def dae_matrix(self) -> sympy.Matrix:
        """[[M, −Jᵀ],[J, 0]]: the index-1 system for (q̈, λ)."""
        m = self.m
        return sympy.Matrix(sympy.BlockMatrix([[self.M, -self.J.T], [self.J, sympy.zeros(m, m)]]))

    def dae_rhs(self, alpha) -> sympy.Matrix:
        """[u − F; −J̇q̇ − 2αφ̇ − α²φ] (Baumgarte: φ̈ + 2αφ̇ + α²φ = 0)."""
        qdot = sympy.Matrix(self.qdot)
        Jq = self.J * qdot
        Jdot_qdot = Jq.jacobian(list(self.q)) * qdot
        phidot = Jq
        return sympy.Matrix.vstack(sympy.Matrix(self.u) - self.F,
                                   -Jdot_qdot - 2 * alpha * phidot - alpha ** 2 * self.phi)

    def euler_lagrange_residual(self, potential, dissipation_force):
        """Printed M q̈ + F minus the Euler–Lagrange terms of T = ½q̇ᵀMq̇, a potential and a
        non-conservative force: zero iff F's velocity terms are those of the kinetic energy.
        Returns (residual, q̈ symbols)."""
        qddot = sympy.Matrix(sympy.symbols(f"qddot1:{self.n + 1}", real=True))
        qdot = list(self.qdot)
        kinetic = (sympy.Matrix(qdot).T * self.M * sympy.Matrix(qdot))[0, 0] / 2
        rows = []
        for i, qi in enumerate(self.q):
            p = sympy.diff(kinetic, qdot[i])
            ddt_p = sum(sympy.diff(p, qdot[j]) * qddot[j] + sympy.diff(p, self.q[j]) * qdot[j] for j in range(self.n))
            rows.append(ddt_p - sympy.diff(kinetic, qi) + sympy.diff(potential, qi) + dissipation_force[i])
        printed = self.M * qddot + self.F
        return (printed - sympy.Matrix(rows)).applyfunc(sympy.expand), qddot

    def reduce(self, free: tuple[int, ...]) -> "Reduction":
        return Reduction(self, tuple(free))


class Reduction:
    """McClamroch–Wang coordinates x = (x1, x2) with φ(Q(x)) ≡ x1 (x1 ∈ R^m, x2 ∈ R^{n−m})."""

    def __init__(self, robot: ConstrainedManipulator, free: tuple[int, ...]):
        n, m = robot.n, robot.m
        if len(free) != n - m or len(set(free)) != len(free) or not all(0 <= i < n for i in free):
            raise ModelError(f"reduction of {robot.name}: 'free' must name {n - m} distinct coordinate indices")
        self.robot, self.free = robot, free
        self.eliminated = tuple(i for i in range(n) if i not in free)
        self.x1 = tuple(sympy.symbols(f"x1_1:{m + 1}", real=True)) if m > 1 else (sympy.Symbol("x1", real=True),)
        names = [f"x2_{k + 1}" for k in range(n - m)] if n - m > 1 else ["x2"]
        self.x2 = tuple(sympy.Symbol(s, real=True) for s in names)
        self.x1dot = tuple(sympy.Symbol(f"{s}dot", real=True) for s in map(str, self.x1))
        self.x2dot = tuple(sympy.Symbol(f"{s}dot", real=True) for s in names)
        self.x2ddot = tuple(sympy.Symbol(f"{s}ddot", real=True) for s in names)
        q = robot.q
        unknowns = [q[i] for i in self.eliminated]
        on_free = {q[i]: x for i, x in zip(free, self.x2)}
        equations = [sympy.expand(robot.phi[k].subs(on_free)) - self.x1[k] for k in range(m)]
        solutions = sympy.solve(equations, unknowns, dict=True)
        if len(solutions) != 1:
            raise ModelError(f"reduction of {robot.name}: φ(q) = x1 has {len(solutions)} solutions for "
                             f"{unknowns}; choose free coordinates φ is affine in")
        solved = solutions[0]
        self.Q = sympy.Matrix([on_free[qi] if qi in on_free else solved[qi] for qi in q])
        self.x = self.x1 + self.x2
        self.xdot = self.x1dot + self.x2dot
        self.T_full = self.Q.jacobian(list(self.x))
        self.on_manifold = {**{s: 0 for s in self.x1}, **{s: 0 for s in self.x1dot}}

    @property
    def n(self):
        return self.robot.n

    @property
    def m(self):
        return self.robot.m

    def _at(self, expr):
        return sympy.Matrix(expr).subs(self.on_manifold).applyfunc(sympy.expand)

    def _to_x(self, expr):
        """Substitute q = Q(x), q̇ = T(x)ẋ."""
        qdot = self.T_full * sympy.Matrix(self.xdot)
        sub = {**dict(zip(self.robot.q, self.Q)), **dict(zip(self.robot.qdot, qdot))}
        return sympy.Matrix(expr).subs(sub, simultaneous=True)

    @cached_property
    def E1(self):
        return sympy.Matrix.hstack(sympy.eye(self.m), sympy.zeros(self.m, self.n - self.m))

    @cached_property
    def E2(self):
        return sympy.Matrix.hstack(sympy.zeros(self.n - self.m, self.m), sympy.eye(self.n - self.m))

    @cached_property
    def T(self):
        return self._at(self.T_full)

    @cached_property
    def Tdot_xdot(self):
        xdot = sympy.Matrix(self.xdot)
        return (self.T_full * xdot).jacobian(list(self.x)) * xdot

    @cached_property
    def Mbar(self):
        """(8) M̄ = TᵀM(Q)T on the manifold."""
        return self._at(self.T_full.T * self._to_x(self.robot.M) * self.T_full)

    @cached_property
    def Fbar(self):
        """(9) F̄ = Tᵀ[F(Q, Tẋ) + M(Q)Ṫẋ] on the manifold."""
        return self._at(self.T_full.T * (self._to_x(self.robot.F) + self._to_x(self.robot.M) * self.Tdot_xdot))

    @cached_property
    def TtJt_full(self):
        return self.T_full.T * self._to_x(self.robot.J).T

    @cached_property
    def TtJt(self):
        return self._at(self.TtJt_full)

    @cached_property
    def reduced_inertia(self):
        """E2M̄E2ᵀ."""
        return (self.E2 * self.Mbar * self.E2.T).applyfunc(sympy.cancel)

    def equations(self):
        """(4) and (5) as residuals 'lhs − rhs' in (x2, ẋ2, ẍ2, u, λ)."""
        xdd = sympy.Matrix(self.x2ddot)
        u, lam = sympy.Matrix(self.robot.u), sympy.Matrix(self.robot.lam)
        Tt = self.T.T
        eq4 = self.E1 * self.Mbar * self.E2.T * xdd + self.E1 * self.Fbar - self.E1 * Tt * u - self.E1 * self.TtJt * lam
        eq5 = self.E2 * self.Mbar * self.E2.T * xdd + self.E2 * self.Fbar - self.E2 * Tt * u - self.E2 * self.TtJt * lam
        return eq4.applyfunc(sympy.expand), eq5.applyfunc(sympy.expand)

    def solved(self) -> dict:
        """ẍ2 from (5) and λ from (4): {'x2ddot': Matrix, 'lambda': Matrix} (None where singular)."""
        eq4, eq5 = self.equations()
        unknowns = list(self.x2ddot) + list(self.robot.lam)
        solutions = sympy.solve(list(eq4) + list(eq5), unknowns, dict=True)
        if len(solutions) != 1:
            return {"x2ddot": None, "lambda": None}
        sol = solutions[0]
        return {"x2ddot": sympy.Matrix([sympy.cancel(sol[s]) for s in self.x2ddot]),
                "lambda": sympy.Matrix([sympy.cancel(sol[s]) for s in self.robot.lam])}

    def output(self):
        """(7): y(Q(x), T(x)ẋ) on the manifold."""
        if self.robot.output is None:
            return None
        return self._at(self._to_x(self.robot.output))

    def drift(self):
        """Theorem 1's F̃(X) = [−(E2M̄E2ᵀ)⁻¹E2F̄; ẋ2], X = [ẋ2; x2]."""
        top = -(self.reduced_inertia.inv() * self.E2 * self.Fbar).applyfunc(sympy.cancel)
        return sympy.Matrix.vstack(top, sympy.Matrix(self.x2dot))

    def input_map(self):
        """[(E2M̄E2ᵀ)⁻¹E2Tᵀ; 0]: how u enters the X equations (Assumption 1(1), (23))."""
        top = (self.reduced_inertia.inv() * self.E2 * self.T.T).applyfunc(sympy.cancel)
        return sympy.Matrix.vstack(top, sympy.zeros(self.n - self.m, self.n))

    def computed_torque(self, x2, x2dot, lam, x2d, x2d_dot, x2d_ddot, lamd, Gv, Gd, Gf, gf_on_rows="E1T"):
        """(21)/(22): u from TᵀU = M̄E2ᵀ(ẍ2d + Gv(ẋ2d − ẋ2) + Gd(x2d − x2)) + F̄ − TᵀJᵀλd + E1ᵀGfE1TᵀJᵀ(λ − λd),
        with the model evaluated at (x2, ẋ2) (true states for (21), estimates for (22))."""
        at = {**dict(zip(self.x2, x2)), **dict(zip(self.x2dot, x2dot))}
        b = sympy.Matrix(x2d_ddot) + Gv * (sympy.Matrix(x2d_dot) - sympy.Matrix(x2dot)) + Gd * (
            sympy.Matrix(x2d) - sympy.Matrix(x2))
        Mbar, Fbar, TtJt, T = (A.subs(at, simultaneous=True) for A in (self.Mbar, self.Fbar, self.TtJt, self.T))
        lam, lamd = sympy.Matrix(lam), sympy.Matrix(lamd)
        rhs = Mbar * self.E2.T * b + Fbar - TtJt * lamd + self.E1.T * Gf * self.E1 * TtJt * (lam - lamd)
        return (T.T.inv() * rhs).applyfunc(sympy.expand), b
