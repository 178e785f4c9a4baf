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

import sympy

from lyapcert.models.dynamics import ClosedLoop, InputAffine
from lyapcert.core.expression_reader import as_sympy

__all__ = ["OutputInjection"]


@dataclass(frozen=True)
class OutputInjection:
    plant: InputAffine
    storage: sympy.Expr  # V_SF(x)
    u_sf: sympy.Matrix  # u_SF(y), written in the plant states
    lam: sympy.Expr  # λ (a symbol or an exact number)
    k: sympy.Expr  # k
    sigma: tuple  # the controller states σ (symbols)

    @staticmethod
    def build(plant: InputAffine, storage, u_sf, lam, k, sigma_name: str = "sigma") -> "OutputInjection":
        m = plant.h.rows
        sigma = sympy.symbols(f"{sigma_name}1:{m + 1}", real=True)
        return OutputInjection(plant, as_sympy(storage), sympy.Matrix(u_sf), as_sympy(lam), as_sympy(k), sigma)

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

    @property
    def closed_loop(self) -> ClosedLoop:
        rhs = self.plant.rhs(self.control).col_join(self.k * self.innovation)
        return ClosedLoop("output injection (3.16)", tuple(self.plant.states) + self.sigma, rhs)

    @property
    def lyapunov(self) -> sympy.Expr:
        """V^σ = λ V_SF + ½‖y − σ‖² (T2.1)."""
        e = self.innovation
        return self.lam * self.storage + (e.T * e)[0, 0] / 2

    def storage_rate(self, u) -> sympy.Expr:
        """V̇_SF along the plant with input u (derived)."""
        loop = ClosedLoop("plant", self.plant.states, self.plant.rhs(u))
        return loop.derivative(self.storage)

    def lgv(self) -> sympy.Matrix:
        """L_gV_SF = ∂V_SF/∂x · g(x) (a row)."""
        grad = sympy.Matrix([[sympy.diff(self.storage, s) for s in self.plant.states]])
        return (grad * self.plant.g).applyfunc(sympy.cancel)

    def output_rate(self, u) -> sympy.Matrix:
        """ẏ along the plant with input u."""
        return self.y.jacobian(self.plant.states) * self.plant.rhs(u)
