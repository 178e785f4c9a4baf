"""Set-point regulation of a rigid manipulator in error coordinates (paper 003, Sec. 4.1).

x1 = q − qd, x2 = q̇, u = τ − τg(qd). The error model is derived from the
physical model (never typed in); the paper's printed f and g of (4.1) are kept
separately as claims to compare against.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import sympy

from lyapcert.models.dynamics import MassMatrixPlant
from lyapcert.models.mechanics import Manipulator
from lyapcert.core.expression_reader import as_sympy

__all__ = ["RigidSetpoint"]

@dataclass(frozen=True)
class RigidSetpoint:
    model: Manipulator
    qd: sympy.Matrix
    Kp: sympy.Matrix

    @cached_property
    def x1(self):
        return sympy.Matrix(sympy.symbols(f"x1_1:{self.model.n + 1}", real=True))

    @cached_property
    def x2(self):
        return sympy.Matrix(sympy.symbols(f"x2_1:{self.model.n + 1}", real=True))

    @cached_property
    def u(self):
        return sympy.Matrix(sympy.symbols(f"u1:{self.model.n + 1}", real=True))

    @property
    def states(self) -> tuple:
        return tuple(self.x1) + tuple(self.x2)

    @cached_property
    def to_error(self) -> dict:
        """q -> x1 + qd, q̇ -> x2."""
        subs = {q: x + d for q, x, d in zip(self.model.q, self.x1, self.qd)}
        subs.update({v: x for v, x in zip(self.model.qdot, self.x2)})
        return subs

    def at_target(self, expr):
        return as_sympy(expr).subs(dict(zip(self.model.q, self.qd)))

    @cached_property
    def tau_g_target(self) -> sympy.Matrix:
        return self.at_target(self.model.tau_g)

    @cached_property
    def D(self) -> sympy.Matrix:
        return self.model.D.subs(self.to_error)

    @cached_property
    def C(self) -> sympy.Matrix:
        return self.model.C.subs(self.to_error)

    @cached_property
    def tau_g(self) -> sympy.Matrix:
        return self.model.tau_g.subs(self.to_error)

    @cached_property
    def mass_form_plant(self) -> MassMatrixPlant:
        """D q̈ + C q̇ + τg = τ with τ = u + τg(qd), in error coordinates and mass-matrix form: diag(I, D(x1 + qd))
        times (ẋ1, ẋ2) equals (x2, −Cx2 − τg(x1 + qd) + τg(qd) + u). Nothing is inverted."""
        n = self.model.n
        mass = sympy.diag(sympy.eye(n), self.D)
        drift = self.x2.col_join(-self.C * self.x2 - self.tau_g + self.tau_g_target)
        return MassMatrixPlant(self.states, tuple(self.u), mass, drift, sympy.zeros(n, n).col_join(sympy.eye(n)),
                               self.x1, tuple(self.x1))

    @property
    def storage_momentum(self) -> sympy.Matrix:
        """w with ∇V_SF = wᵀ diag(I, D): (∂V_SF/∂x1, x2) (V_SF = ½x2ᵀDx2 + U(x1), D symmetric)."""
        return sympy.Matrix([[sympy.diff(self.storage, x) for x in self.x1] + list(self.x2)])

    def printed_plant_premultiplied(self, u_reading: str = "restored") -> sympy.Matrix:
        """diag(I, D) times (4.1) as printed: f2 = −D⁻¹[Cx2 + τg − τg(qd)] and g2 = D⁻¹ become −[…] and I, so the
        printed model is compared with the derived one without inverting D."""
        f = self.x2.col_join(-(self.C * self.x2 + self.tau_g - self.tau_g_target))
        u = self.u + 2 * self.tau_g_target if u_reading == "printed" else self.u
        return f + sympy.zeros(self.model.n, self.model.n).col_join(sympy.eye(self.model.n)) * u

    @cached_property
    def potential(self) -> sympy.Expr:
        """U(x1) = ½x1ᵀKp x1 + G(x1+qd) − G(qd) − x1ᵀτg(qd)."""
        G = self.model.potential
        quad = (self.x1.T * self.Kp * self.x1)[0, 0] / 2
        return quad + G.subs(self.to_error) - self.at_target(G) - (self.x1.T * self.tau_g_target)[0, 0]

    @cached_property
    def storage(self) -> sympy.Expr:
        """V_SF = ½x2ᵀD(x1+qd)x2 + U(x1)."""
        return (self.x2.T * self.D * self.x2)[0, 0] / 2 + self.potential

    @cached_property
    def potential_gradient(self) -> sympy.Matrix:
        return sympy.Matrix([sympy.diff(self.potential, x) for x in self.x1])

    @cached_property
    def potential_hessian(self) -> sympy.Matrix:
        return self.potential_gradient.jacobian(list(self.x1))

    @property
    def u_sf(self) -> sympy.Matrix:
        return -self.Kp * self.x1
