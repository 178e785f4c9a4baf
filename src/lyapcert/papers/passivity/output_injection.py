"""Passivity plus output injection: Theorem 2 of Battilotti–Lanari–Ortega.

For ẋ = f(x) + g(x)u, y = h(x) with a storage V_SF (L_gV_SF = ẏᵀ, V̇_SF = −α_SF
along u = u_SF(y)), the dynamic output feedback (3.16)

    u = u_SF(y) − (1/λ)(y − σ),    σ̇ = k(y − σ)

is claimed to make (x, σ) = 0 globally asymptotically stable, with the
Lyapunov function V^σ = λ V_SF + ½‖y − σ‖². This module builds the closed
loop and every object the proof talks about; it derives nothing by hand.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import sympy

from lyapcert.core.errors import ModelError
from lyapcert.models.dynamics import ClosedLoop, InputAffine, MassMatrixLoop, MassMatrixPlant
from lyapcert.core.expression_reader import as_sympy

__all__ = ["OutputInjection"]


@dataclass(frozen=True)
class OutputInjection:
    plant: InputAffine | MassMatrixPlant
    storage: sympy.Expr  # V_SF(x)
    u_sf: sympy.Matrix  # u_SF(y), written in the plant states
    lam: sympy.Expr  # λ (a symbol or an exact number)
    k: sympy.Expr  # k
    sigma: tuple  # the controller states σ (symbols)
    #: with a mass-matrix plant: w with ∇V_SF = wᵀM (checked exactly wherever it is used)
    storage_momentum: sympy.Matrix | None = None

    @staticmethod
    def build(plant, storage, u_sf, lam, k, sigma_name: str = "sigma", storage_momentum=None) -> "OutputInjection":
        m = plant.h.rows
        sigma = sympy.symbols(f"{sigma_name}1:{m + 1}", real=True)
        if isinstance(plant, MassMatrixPlant) and storage_momentum is None:
            raise ModelError("a mass-matrix plant needs the storage's momentum form")
        return OutputInjection(plant, as_sympy(storage), sympy.Matrix(u_sf), as_sympy(lam), as_sympy(k), sigma,
                               None if storage_momentum is None else sympy.Matrix(storage_momentum))

    @property
    def _mass_form(self) -> bool:
        return isinstance(self.plant, MassMatrixPlant)

    @property
    def y(self) -> sympy.Matrix:
        return self.plant.h

    @property
    def innovation(self) -> sympy.Matrix:
        return self.y - sympy.Matrix(self.sigma)

    @property
    def control(self) -> sympy.Matrix:
        """u of (3.16)."""
        return self.u_sf - self.innovation / self.lam

    @cached_property
    def closed_loop(self) -> ClosedLoop | MassMatrixLoop:
        if self._mass_form:
            # V^σ = λV_SF + ½‖y − σ‖²: y depends on the kinematic rows only, where M is the identity's, so its
            # term's momentum is its gradient
            innovation_term = (self.innovation.T * self.innovation)[0, 0] / 2
            states = tuple(self.plant.states) + self.sigma
            momentum = (self.lam * self.storage_momentum.row_join(sympy.zeros(1, len(self.sigma)))
                        + sympy.Matrix([[sympy.diff(innovation_term, s) for s in states]]))
            mass = sympy.diag(self.plant.mass, sympy.eye(len(self.sigma)))
            force = self.plant.force(self.control).col_join(self.k * self.innovation)
            return MassMatrixLoop("output injection (3.16)", states, mass, force, ((self.lyapunov, momentum),))
        rhs = self.plant.rhs(self.control).col_join(self.k * self.innovation)
        return ClosedLoop("output injection (3.16)", tuple(self.plant.states) + self.sigma, rhs)

    @property
    def lyapunov(self) -> sympy.Expr:
        """V^σ = λ V_SF + ½‖y − σ‖² (T2.1)."""
        e = self.innovation
        return self.lam * self.storage + (e.T * e)[0, 0] / 2

    def storage_rate(self, u) -> sympy.Expr:
        """V̇_SF along the plant with input u (derived)."""
        if self._mass_form:
            return self.plant.loop(u).derivative(self.storage, self.storage_momentum)
        loop = ClosedLoop("plant", self.plant.states, self.plant.rhs(u))
        return loop.derivative(self.storage)

    def lgv(self) -> sympy.Matrix:
        """L_gV_SF = ∂V_SF/∂x · g(x) (a row)."""
        if self._mass_form:
            return self.plant.input_gain_row(self.storage, self.storage_momentum).applyfunc(sympy.cancel)
        grad = sympy.Matrix([[sympy.diff(self.storage, s) for s in self.plant.states]])
        return (grad * self.plant.g).applyfunc(sympy.cancel)

    def output_rate(self, u) -> sympy.Matrix:
        """ẏ along the plant with input u."""
        if self._mass_form:
            return self.plant.output_rate(u)
        return self.y.jacobian(self.plant.states) * self.plant.rhs(u)
