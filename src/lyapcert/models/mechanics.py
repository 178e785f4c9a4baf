"""Rigid n-link manipulators as sympy objects.

D(q) q̈ + C(q, q̇) q̇ + τg(q) = τ, with C from the Christoffel symbols of D
(c_ijk = ½(∂D_kj/∂q_i + ∂D_ki/∂q_j − ∂D_ij/∂q_k), C_kj = Σ_i c_ijk q̇_i) and
τg = ∂G/∂q from the potential G. Parameters are symbols; ``with_values``
substitutes exact numbers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from lyapcert.core.affinity import shared_memo

import sympy
from lyapcert.core.expression_reader import as_sympy

__all__ = ["Manipulator", "christoffel_coriolis", "generic_manipulator", "planar_two_link", "PLANAR_TWO_LINK_PLANTS",
           "two_link_printed_coriolis", "with_coriolis"]


def christoffel_coriolis(D, q, qdot, simplify: bool = True):
    """C(q, q̇) from the Christoffel symbols of D; derived once per (D, q, q̇) in a process (a fresh copy each call).

    ``simplify=False`` leaves each entry as the Christoffel sum: for an arm of many joints, simplifying those
    sums costs minutes and changes nothing they state."""
    return _christoffel_coriolis(sympy.ImmutableMatrix(D), tuple(q), tuple(qdot), simplify).as_mutable()


@shared_memo(maxsize=64)
def _christoffel_coriolis(D, q, qdot, simplify):
    n = len(q)
    C = sympy.zeros(n, n)
    for k in range(n):
        for j in range(n):
            C[k, j] = sum(
                sympy.Rational(1, 2) * (sympy.diff(D[k, j], q[i]) + sympy.diff(D[k, i], q[j]) - sympy.diff(D[i, j], q[k])) * qdot[i]
                for i in range(n)
            )
    return sympy.ImmutableMatrix(C.applyfunc(sympy.simplify) if simplify else C)


@dataclass(frozen=True)
class Manipulator:
    name: str
    q: tuple
    qdot: tuple
    D: sympy.Matrix
    potential: sympy.Expr
    parameters: tuple = ()  # parameter symbols
    values: dict = field(default_factory=dict)  # parameter -> exact value (empty: symbolic)
    coriolis: sympy.Matrix | None = None  # None: Christoffel
    simplify_coriolis: bool = True  # whether the Christoffel entries are simplified (see christoffel_coriolis)

    @property
    def n(self) -> int:
        return len(self.q)

    @property
    def C(self) -> sympy.Matrix:
        if self.coriolis is not None:
            return self.coriolis
        return christoffel_coriolis(self.D, self.q, self.qdot, self.simplify_coriolis)

    @property
    def tau_g(self) -> sympy.Matrix:
        return sympy.Matrix([sympy.diff(self.potential, qi) for qi in self.q])

    @property
    def gravity_jacobian(self) -> sympy.Matrix:
        return self.tau_g.jacobian(self.q)

    @property
    def D_dot(self) -> sympy.Matrix:
        return sum((self.D.diff(qi) * vi for qi, vi in zip(self.q, self.qdot)), sympy.zeros(self.n, self.n))

    def euler_lagrange_velocity_terms(self) -> sympy.Matrix:
        """d/dt(∂T/∂q̇) − ∂T/∂q minus D q̈, for T = ½ q̇ᵀ D q̇ (derived, not typed)."""
        qdot = sympy.Matrix(self.qdot)
        T = (qdot.T * self.D * qdot)[0, 0] / 2
        momentum = sympy.Matrix([sympy.diff(T, v) for v in self.qdot])
        return momentum.jacobian(self.q) * qdot - sympy.Matrix([sympy.diff(T, qi) for qi in self.q])

    def with_values(self, values: dict) -> "Manipulator":
        subs = {p: as_sympy(values[str(p)]) for p in self.parameters if str(p) in values}
        coriolis = self.C.subs(subs)
        return Manipulator(
            self.name, self.q, self.qdot, self.D.subs(subs), self.potential.subs(subs), self.parameters,
            {str(k): v for k, v in subs.items()}, coriolis, self.simplify_coriolis,
        )


#: Parameter sets of the planar two-link arm (paper 002, Sec. 4; spec 003 §4).
PLANAR_TWO_LINK_PLANTS = {
    "nominal": {"m1": "1/2", "m2": "7/10", "l1": "1", "l2": "3/2", "g": "981/100"},
    "true": {"m1": "7/10", "m2": "9/10", "l1": "6/5", "l2": "17/10", "g": "981/100"},
}


def planar_two_link() -> Manipulator:
    """Point masses at the link tips, angles from the horizontal, symbolic parameters."""
    q1, q2 = sympy.symbols("q1 q2", real=True)
    v1, v2 = sympy.symbols("qdot1 qdot2", real=True)
    m1, m2, l1, l2, g = sympy.symbols("m1 m2 l1 l2 g", positive=True)
    c2 = sympy.cos(q2)
    D = sympy.Matrix(
        [
            [m2 * l2**2 + 2 * m2 * l1 * l2 * c2 + (m1 + m2) * l1**2, m2 * l2**2 + m2 * l1 * l2 * c2],
            [m2 * l2**2 + m2 * l1 * l2 * c2, m2 * l2**2],
        ]
    )
    G = (m1 + m2) * g * l1 * sympy.sin(q1) + m2 * g * l2 * sympy.sin(q1 + q2)
    return Manipulator("planar two-link arm", (q1, q2), (v1, v2), D, G, (m1, m2, l1, l2, g))


def two_link_printed_coriolis(model: Manipulator) -> sympy.Matrix:
    """The Coriolis matrix as printed in Sec. 4 of paper 002 (signs restored):
    C11 = −h q̇2, C12 = −h q̇2, C21 = h q̇1, C22 = 0 with h = m2 l1 l2 sin q2.
    (The Christoffel matrix has C12 = −h(q̇1 + q̇2).) A claim to check, not a model."""
    m2, l1, l2 = (next(p for p in model.parameters if str(p) == name) for name in ("m2", "l1", "l2"))
    q2 = model.q[1]
    v1, v2 = model.qdot
    h = m2 * l1 * l2 * sympy.sin(q2)
    return sympy.Matrix([[-h * v2, -h * v2], [h * v1, 0]])


def with_coriolis(model: Manipulator, coriolis: sympy.Matrix, name: str) -> Manipulator:
    return Manipulator(f"{model.name} ({name} Coriolis)", model.q, model.qdot, model.D, model.potential,
                       model.parameters, dict(model.values), coriolis)


def generic_manipulator(n: int) -> Manipulator:
    """An n-joint arm known only by its structure: D(q) a symmetric matrix of undefined functions Mij(q), the
    potential an undefined function P(q), C the Christoffel matrix of D. An identity proved for it holds for
    every arm of that structure, whatever its kinematics and inertias: no arm's D is ever expanded."""
    q = sympy.symbols(f"q1:{n + 1}", real=True)
    qdot = sympy.symbols(f"qdot1:{n + 1}", real=True)
    entry = {(i, j): sympy.Function(f"M{i + 1}{j + 1}")(*q) for i in range(n) for j in range(i, n)}
    D = sympy.Matrix(n, n, lambda i, j: entry[(min(i, j), max(i, j))])
    return Manipulator(f"any {n}-joint arm (symmetric D, Christoffel C)", q, qdot, D, sympy.Function("P")(*q),
                       simplify_coriolis=False)
