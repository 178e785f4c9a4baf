"""Set-point regulation of a rigid manipulator in error coordinates (paper 003, Sec. 4.1).

x1 = q − qd, x2 = q̇, u = τ − τg(qd). The error model is derived from the
physical model (never typed in); the paper's printed f and g of (4.1) are kept
separately as claims to compare against.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import sympy

from lyapcert.models.dynamics import InputAffine
from lyapcert.models.mechanics import Manipulator
from lyapcert.core.expression_reader import as_sympy

__all__ = ["RigidSetpoint"]

#: error-coordinate plants by model and target (insertion order: the oldest is dropped first)
_PLANTS: dict = {}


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
    def plant(self) -> InputAffine:
        """Derived from D q̈ + C q̇ + τg = τ with τ = u + τg(qd). It does not depend on Kp, so the gain sets of one
        model and target (a sweep) share one derivation; it is read, never changed."""
        m = self.model
        key = (sympy.ImmutableMatrix(m.D), m.potential, None if m.coriolis is None else sympy.ImmutableMatrix(m.coriolis),
               m.simplify_coriolis, tuple(m.q), tuple(m.qdot), sympy.ImmutableMatrix(self.qd))
        known = _PLANTS.get(key)
        if known is None:
            qdd = m.forward_dynamics(self.u + self.tau_g_target)
            rhs = self.x2.col_join(qdd.subs(self.to_error))
            known = _PLANTS[key] = InputAffine.from_rhs(self.states, tuple(self.u), rhs, self.x1)
            while len(_PLANTS) > 16:
                _PLANTS.pop(next(iter(_PLANTS)))
        return known

    def printed_plant(self, u_reading: str = "restored") -> sympy.Matrix:
        """(4.1) as printed, f + g u; u_reading 'printed' takes u = τ + τg(qd) (OCR)."""
        n = self.model.n
        Dinv = self.D.inv()
        f = self.x2.col_join(-Dinv * (self.C * self.x2 + self.tau_g - self.tau_g_target))
        g = sympy.zeros(n, n).col_join(Dinv)
        if u_reading == "printed":
            # The printed u_p = τ + τg(qd) equals u + 2τg(qd) in terms of the derived input
            # u = τ − τg(qd), for the same physical torque τ.
            return f + g * (self.u + 2 * self.tau_g_target)
        return f + g * self.u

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
