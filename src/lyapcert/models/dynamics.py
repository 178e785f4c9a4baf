"""Closed loops ẋ = F(t, x) as sympy objects: time derivatives along them,
linearisation, and the lambdified right-hand side used for simulation.

The same ``ClosedLoop`` object feeds the proof checks and the simulator.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import sympy
from lyapcert.core.errors import ModelError
from lyapcert.core.expression_reader import as_sympy

__all__ = ["ClosedLoop", "InputAffine"]


@dataclass(frozen=True)
class ClosedLoop:
    name: str
    states: tuple  # sympy symbols
    rhs: sympy.Matrix  # ẋ
    time: sympy.Symbol | None = None

    def derivative(self, V) -> sympy.Expr:
        """dV/dt along the loop: ∂V/∂t + ∇V · F, derived (never typed in)."""
        V = as_sympy(V)
        total = sum((sympy.diff(V, s) * f for s, f in zip(self.states, self.rhs)), sympy.Integer(0))
        if self.time is not None:
            total += sympy.diff(V, self.time)
        return total

    def jacobian(self) -> sympy.Matrix:
        return self.rhs.jacobian(self.states)

    def linearisation(self, point) -> np.ndarray:
        subs = dict(zip(self.states, point))
        return np.array(self.jacobian().subs(subs).evalf(30), dtype=float)

    @cached_property
    def _numeric(self):
        args = ([self.time] if self.time is not None else [sympy.Symbol("_t")]) + list(self.states)
        rhs = sympy.lambdify(args, list(self.rhs), modules="numpy", cse=True)
        jac = sympy.lambdify(args, self.jacobian().tolist(), modules="numpy", cse=True)
        return rhs, jac

    def numeric_rhs(self):
        rhs, _ = self._numeric

        def f(t, x):
            return np.asarray(rhs(t, *x), dtype=float).ravel()

        return f

    def numeric_jacobian(self):
        _, jac = self._numeric

        def J(t, x):
            return np.asarray(jac(t, *x), dtype=float)

        return J


@dataclass(frozen=True)
class InputAffine:
    """ẋ = f(x) + g(x) u, y = h(x): the form (3.1)/(1.1) of output-feedback theorems."""

    states: tuple
    inputs: tuple
    f: sympy.Matrix
    g: sympy.Matrix
    h: sympy.Matrix

    @staticmethod
    def from_rhs(states, inputs, rhs, output) -> "InputAffine":
        """Split a derived right-hand side into f and g; refuses non-affine input dependence."""
        rhs = sympy.Matrix(rhs)
        g = rhs.jacobian(inputs).applyfunc(sympy.cancel)
        if any(sympy.cancel(sympy.diff(e, u)) != 0 for e in g for u in inputs):
            raise ModelError("the dynamics are not affine in the input")
        f = rhs.subs({u: 0 for u in inputs}).applyfunc(sympy.cancel)
        return InputAffine(tuple(states), tuple(inputs), f, g, sympy.Matrix(output))

    def rhs(self, u) -> sympy.Matrix:
        return self.f + self.g * sympy.Matrix(u)
