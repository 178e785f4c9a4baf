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

__all__ = ["ClosedLoop", "InputAffine", "MassMatrixLoop", "MassMatrixPlant"]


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

    def jacobian_at(self, point: dict) -> sympy.Matrix:
        """The exact Jacobian at a point (state symbol -> value; other symbols stay)."""
        return self.jacobian().subs(point)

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


def _exactly_zero(expr) -> bool:
    return sympy.expand(expr) == 0


@dataclass(frozen=True)
class MassMatrixLoop:
    """A closed loop in mass-matrix form, M(x) ẋ = F(x), never solved symbolically.

    A simulation solves M(x) ẋ = F(x) numerically at every evaluation. The time derivative of a function V along
    the loop needs V's *momentum form*: a row w with ∇V = wᵀM (for the mechanical storages, w is the velocity
    where M holds the inertia), so that V̇ = ∇V·M⁻¹F = wᵀF without M⁻¹. Each form is checked exactly before it
    is used. At a point, M is a constant matrix, so the Jacobian there is an exact linear solve."""

    name: str
    states: tuple
    mass: sympy.Matrix
    force: sympy.Matrix
    #: (V, w) pairs whose momentum forms the builder knows (derivative(V) finds them by V)
    momenta: tuple = ()

    def derivative(self, V, momentum=None) -> sympy.Expr:
        """dV/dt = wᵀF, after checking ∇V = wᵀM exactly (``momentum`` w; default: the one declared for V)."""
        V = as_sympy(V)
        if momentum is None:
            found = [w for known, w in self.momenta if sympy.expand(known - V) == 0]
            if not found:
                raise ModelError(f"{self.name}: no momentum form is declared for this function, so its derivative "
                                 "along the loop would need M⁻¹")
            momentum = found[0]
        w = sympy.Matrix(momentum).reshape(1, len(self.states))
        gradient = sympy.Matrix([[sympy.diff(V, s) for s in self.states]])
        residual = gradient - w * self.mass
        # M's entries, where V and w hold them as whole subexpressions, become symbols first: a residual that
        # vanishes identically in those symbols vanishes with the entries put back, and an arm's long entries are
        # then never expanded. Otherwise (an entry rewritten inside V) the residual is expanded as it is.
        entries = {e: sympy.Dummy() for e in set(self.mass) if not (e.is_number or e.is_Symbol)}
        if not all(_exactly_zero(e.xreplace(entries)) or _exactly_zero(e) for e in residual):
            raise ModelError(f"{self.name}: the momentum form does not satisfy ∇V = wᵀM")
        return (w * self.force)[0, 0]

    def jacobian_at(self, point: dict) -> sympy.Matrix:
        """The exact Jacobian of ẋ = M⁻¹F at a point: ∂ẋ/∂x_k = M⁻¹(∂F/∂x_k − ∂M/∂x_k ẋ), with M constant there.
        Refused (ValueError) where M is not rational: an arm's trigonometric entries at such a point are radicals,
        and the exact solve would take minutes for nothing a caller can decide exactly."""
        M = self.mass.subs(point)
        if not all(e.is_Rational for e in M):
            raise ValueError("M is not rational at this point: no exact Jacobian here")
        F = self.force.subs(point)
        xdot = M.LUsolve(F)
        columns = []
        for s in self.states:
            columns.append(M.LUsolve(sympy.diff(self.force, s).subs(point) - sympy.diff(self.mass, s).subs(point) * xdot))
        return sympy.Matrix.hstack(*columns).applyfunc(sympy.cancel)

    def linearisation(self, point) -> np.ndarray:
        """The Jacobian of ẋ = M⁻¹F at a point, numerically.

        Where M and F are built from analytic functions only (sums, products, integer powers, sin, cos, exp, …), by
        complex steps through the compiled M and F: column k is Im f(x + i·h·e_k) / h with f(x) = M(x)⁻¹F(x)
        solved numerically and h = 10⁻³⁰·(1 + |x_k|). No difference is taken, so it is exact to rounding, and
        neither ∂F/∂x nor ∂M/∂x is compiled (seconds for an arm's long entries). Otherwise from their compiled
        symbolic derivatives; where F vanishes exactly (an equilibrium), ẋ = 0 and the term of ∂M/∂x drops out."""
        x = np.asarray(point, dtype=float)
        if self._complex_step_applies:
            columns = []
            for k in range(x.size):
                h = 1e-30 * (1.0 + abs(x[k]))
                z = x.astype(complex)
                z[k] += 1j * h
                M = np.asarray(self._mass_function(*z), dtype=complex)
                F = np.asarray(self._force_function(*z), dtype=complex).ravel()
                columns.append(np.linalg.solve(M, F).imag / h)
            return np.stack(columns, axis=1)
        M = np.asarray(self._mass_function(*x), dtype=float)
        F = np.asarray(self._force_function(*x), dtype=float).ravel()
        if not F.any():
            return np.linalg.solve(M, np.asarray(self._force_jacobian_function(*x), dtype=float))
        return self.numeric_jacobian()(0.0, x)

    @cached_property
    def _complex_step_applies(self) -> bool:
        analytic = (sympy.sin, sympy.cos, sympy.tan, sympy.exp, sympy.sinh, sympy.cosh, sympy.tanh)
        atoms = sympy.Matrix(self.force).atoms(sympy.Pow, sympy.Function) | sympy.Matrix(self.mass).atoms(
            sympy.Pow, sympy.Function)
        # x**k, and constants such as √2 = 2**(1/2): no branch point a real point's complex step could cross
        powers = all(a.exp.is_Integer or (a.base.is_number and a.base.is_positive)
                     for a in atoms if isinstance(a, sympy.Pow))
        return powers and all(isinstance(a, analytic) for a in atoms if isinstance(a, sympy.Function))

    @cached_property
    def _mass_function(self):
        return sympy.lambdify(list(self.states), self.mass.tolist(), modules="numpy", cse=True)

    @cached_property
    def _force_function(self):
        return sympy.lambdify(list(self.states), list(self.force), modules="numpy", cse=True)

    @cached_property
    def _force_jacobian_function(self):
        return sympy.lambdify(list(self.states), self.force.jacobian(self.states).tolist(), modules="numpy", cse=True)

    @cached_property
    def _mass_derivative_function(self):
        return sympy.lambdify(list(self.states), [sympy.diff(self.mass, s).tolist() for s in self.states],
                              modules="numpy", cse=True)

    def numeric_rhs(self):
        mass, force = self._mass_function, self._force_function

        def f(t, x):
            return np.linalg.solve(np.asarray(mass(*x), dtype=float), np.asarray(force(*x), dtype=float).ravel())

        return f

    def numeric_jacobian(self):
        mass, force, d_force, d_mass = (self._mass_function, self._force_function, self._force_jacobian_function,
                                        self._mass_derivative_function)

        def J(t, x):
            M = np.asarray(mass(*x), dtype=float)
            xdot = np.linalg.solve(M, np.asarray(force(*x), dtype=float).ravel())
            dM = np.asarray(d_mass(*x), dtype=float)  # (k, i, j) = ∂M_ij/∂x_k
            return np.linalg.solve(M, np.asarray(d_force(*x), dtype=float) - np.einsum("kij,j->ik", dM, xdot))

        return J


@dataclass(frozen=True)
class MassMatrixPlant:
    """M(x) ẋ = F(x) + B u, y = h(x): an input-affine plant in mass-matrix form (nothing solved symbolically).

    ``unit_rows`` are the states whose row of M is the identity's (the kinematic rows ẋ_i = F_i): an output
    that depends only on them has ẏ = ∂h/∂x · F without M⁻¹."""

    states: tuple
    inputs: tuple
    mass: sympy.Matrix
    drift: sympy.Matrix  # F(x)
    input_matrix: sympy.Matrix  # B
    h: sympy.Matrix
    unit_rows: tuple

    def force(self, u) -> sympy.Matrix:
        return self.drift + self.input_matrix * sympy.Matrix(u)

    def loop(self, u, name="plant", momenta=()) -> MassMatrixLoop:
        return MassMatrixLoop(name, tuple(self.states), self.mass, self.force(u), tuple(momenta))

    def input_gain_row(self, V, momentum) -> sympy.Matrix:
        """L_gV = ∇V · M⁻¹B = wᵀB for V with momentum form w, after checking ∇V = wᵀM exactly."""
        self.loop(sympy.zeros(len(self.inputs), 1)).derivative(V, momentum)
        return sympy.Matrix(momentum).reshape(1, len(self.states)) * self.input_matrix

    def output_rate(self, u) -> sympy.Matrix:
        """ẏ along the plant with input u; refused unless h depends only on the kinematic rows."""
        other = [s for s in self.states if s not in self.unit_rows]
        if any(self.h.has(s) for s in other):
            raise ModelError("ẏ of an output that depends on the inertial rows would need M⁻¹")
        index = {s: i for i, s in enumerate(self.states)}
        eye = sympy.eye(len(self.states))
        if any(self.mass.row(index[s]) != eye.row(index[s]) for s in self.unit_rows):
            raise ModelError("a row declared kinematic is not the identity's row of M")
        rows = sympy.Matrix([self.force(u)[index[s]] for s in self.unit_rows])
        return self.h.jacobian(list(self.unit_rows)) * rows
