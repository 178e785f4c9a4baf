"""Elastic-joint robots (paper 003, Sec. 4.2) in set-point error coordinates.

D1(ql)q̈l + C(ql,q̇l)q̇l + K(ql − qm) + τg(ql) = 0,   D2 q̈m − K(ql − qm) = τ.

x1 = ql − qd, x2 = q̇l, x3 = qm − qd − K⁻¹τg(qd), x4 = q̇m, u = τ − τg(qd). The
error model is derived from the physical equations (never typed in); the
printed form of the spec (§5) is kept separately as a claim to compare with.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import sympy

from lyapcert.models.dynamics import MassMatrixPlant
from lyapcert.models.mechanics import Manipulator

__all__ = ["ElasticJoint", "single_link", "ELASTIC_SINGLE_LINK"]

#: The spec's single-link example (§5; an assumption, the paper gives no numbers).
ELASTIC_SINGLE_LINK = {"D1": 1, "D2": sympy.Rational(1, 2), "K": 100, "mgl": 10}


def single_link(D1, mgl) -> Manipulator:
    """One link, q from the hanging position: G(q) = mgl(1 − cos q), τg = mgl sin q."""
    q, v = sympy.Symbol("q1", real=True), sympy.Symbol("qdot1", real=True)
    return Manipulator("single elastic link", (q,), (v,), sympy.Matrix([[D1]]), mgl * (1 - sympy.cos(q)))


def _vec(name, n):
    return sympy.Matrix(sympy.symbols(f"{name}_1:{n + 1}", real=True))


@dataclass(frozen=True)
class ElasticJoint:
    link: Manipulator  # D1, C, G of the link side
    D2: sympy.Matrix
    K: sympy.Matrix
    qd: sympy.Matrix
    #: the robot_table.Arm of an arm of your own, whose joint-by-joint certificates read its description
    arm: object = None

    @property
    def n(self):
        return self.link.n

    @cached_property
    def x(self):
        n = self.n
        return tuple(_vec(f"x{i}", n) for i in range(1, 5))

    @cached_property
    def u(self):
        return _vec("u", self.n)

    @property
    def states(self) -> tuple:
        return tuple(s for block in self.x for s in block)

    @cached_property
    def qm(self):
        return _vec("qm", self.n), _vec("qmdot", self.n)

    @cached_property
    def tau_g_target(self) -> sympy.Matrix:
        return self.link.tau_g.subs(dict(zip(self.link.q, self.qd)))

    @cached_property
    def motor_offset(self) -> sympy.Matrix:
        """qm at the desired state minus qd: K⁻¹τg(qd)."""
        return self.K.inv() * self.tau_g_target

    @cached_property
    def to_error(self) -> dict:
        x1, x2, x3, x4 = self.x
        qm, qmdot = self.qm
        subs = dict(zip(self.link.q, x1 + self.qd))
        subs.update(zip(self.link.qdot, x2))
        subs.update(zip(qm, x3 + self.qd + self.motor_offset))
        subs.update(zip(qmdot, x4))
        return subs

    def physical_force(self, tau) -> sympy.Matrix:
        """The right-hand sides of D1 q̈l = −Cq̇l − K(ql − qm) − τg(ql) and D2 q̈m = K(ql − qm) + τ for motor torque
        τ: the physical model in mass-matrix form (nothing inverted)."""
        link, (qm, _) = self.link, self.qm
        ql, qldot = sympy.Matrix(link.q), sympy.Matrix(link.qdot)
        spring = self.K * (ql - qm)
        return (-link.C * qldot - spring - link.tau_g).col_join(spring + sympy.Matrix(tau))

    @cached_property
    def mass(self) -> sympy.Matrix:
        """diag(I, D1(x1 + qd), I, D2): the mass matrix of the error model's rows (x1, x2, x3, x4)."""
        eye = sympy.eye(self.n)
        return sympy.diag(eye, self.D1, eye, self.D2)

    def mass_form_plant(self, output=None) -> MassMatrixPlant:
        """The error model, derived: τ = u + τg(qd) in the physical equations, in mass-matrix form
        diag(I, D1, I, D2)(ẋ1, ẋ2, ẋ3, ẋ4) = (x2, F2, x4, F4) + (0, 0, 0, I)u, with output x3 unless given."""
        x1, x2, x3, x4 = self.x
        n = self.n
        at_zero_input = self.physical_force(self.tau_g_target).subs(self.to_error)
        drift = sympy.Matrix.vstack(x2, at_zero_input[:n, :], x4, at_zero_input[n:, :])
        z = sympy.zeros(n, n)
        B = sympy.Matrix.vstack(z, z, z, sympy.eye(n))
        return MassMatrixPlant(self.states, tuple(self.u), self.mass, drift, B,
                               sympy.Matrix(x3 if output is None else output), tuple(x1) + tuple(x3))

    @cached_property
    def plant(self) -> MassMatrixPlant:
        return self.mass_form_plant()

    def with_output(self, output) -> MassMatrixPlant:
        return self.mass_form_plant(output)

    def momentum(self, V, kinetic_weight=1) -> sympy.Matrix:
        """w with ∇V = wᵀ diag(I, D1, I, D2) for V = kinetic_weight·½x2ᵀD1x2 + terms without x2: the gradient on
        the kinematic rows, kinetic_weight·x2 on the link's, and D2⁻¹∂V/∂x4 on the motor's (D2 a constant
        matrix). The loop checks the form exactly before using it."""
        x1, x2, x3, x4 = self.x
        grad = lambda block: sympy.Matrix([sympy.diff(V, s) for s in block])  # noqa: E731
        motor = self.D2.inv() * grad(x4)
        return sympy.Matrix([list(grad(x1)) + list(kinetic_weight * x2) + list(grad(x3)) + list(motor)])

    @cached_property
    def D1(self):
        return self.link.D.subs(self.to_error)

    @cached_property
    def tau_g(self):
        return self.link.tau_g.subs(self.to_error)

    def printed_premultiplied(self) -> sympy.Matrix:
        """§5 of the spec: the error model as printed (restored), f + g u with ẋ2 = −D1⁻¹(Cx2 + K(x1 − x3) + τg −
        τg(qd)) and ẋ4 = D2⁻¹(K(x1 − x3) + u), multiplied by diag(I, D1, I, D2): compared with the derived model
        without inverting D1."""
        x1, x2, x3, x4 = self.x
        C = self.link.C.subs(self.to_error)
        link_row = -(C * x2 + self.K * (x1 - x3) + self.tau_g - self.tau_g_target)
        motor_row = self.K * (x1 - x3) + self.u
        return sympy.Matrix.vstack(x2, link_row, x4, motor_row)

    def potential(self, Kp) -> sympy.Expr:
        """P_SF(x1, x3) = ½[x1;x3]ᵀ[[K, −K],[−K, K+Kp]][x1;x3] + G(x1+qd) − G(qd) − x1ᵀτg(qd)."""
        x1, _, x3, _ = self.x
        z = x1.col_join(x3)
        M = sympy.Matrix(sympy.BlockMatrix([[self.K, -self.K], [-self.K, self.K + Kp]]))
        G = self.link.potential
        return ((z.T * M * z)[0, 0] / 2 + G.subs(self.to_error) - G.subs(dict(zip(self.link.q, self.qd)))
                - (x1.T * self.tau_g_target)[0, 0])

    def potential_gradient(self, Kp) -> sympy.Matrix:
        x1, _, x3, _ = self.x
        P = self.potential(Kp)
        return sympy.Matrix([sympy.diff(P, s) for s in list(x1) + list(x3)])

    def equilibrium_equations(self, Kp) -> sympy.Matrix:
        """(4.2) as printed: K(x1 − x3) + τg(x1+qd) − τg(qd) = 0 and K(x3 − x1) + Kp x3 = 0."""
        x1, _, x3, _ = self.x
        return (self.K * (x1 - x3) + self.tau_g - self.tau_g_target).col_join(self.K * (x3 - x1) + Kp * x3)

    def hessian_in_q(self, Kp, extra=None) -> sympy.Matrix:
        """H_SF(q) = [[K + ∂τg/∂q(q), −K], [−K, K + Kp]] in the link configuration q (or, with
        ``extra`` = Kp, the V_OI Hessian [[K + Kp + ∂τg/∂q, −K], [−K, K]] of Sec. 4.4)."""
        J = self.link.gravity_jacobian
        if extra is None:
            return sympy.Matrix(sympy.BlockMatrix([[self.K + J, -self.K], [-self.K, self.K + Kp]]))
        return sympy.Matrix(sympy.BlockMatrix([[self.K + extra + J, -self.K], [-self.K, self.K]]))

    def storage(self, Kp) -> sympy.Expr:
        """V_SF = ½x2ᵀD1x2 + ½x4ᵀD2x4 + P_SF(x1, x3)."""
        _, x2, _, x4 = self.x
        return (x2.T * self.D1 * x2)[0, 0] / 2 + (x4.T * self.D2 * x4)[0, 0] / 2 + self.potential(Kp)

    def describe_equilibrium(self, x1, x3, extra_states):
        """Closed-loop equilibrium (x1*, 0, x3*, 0, controller states) with link position ql*."""
        x1 = [float(v) for v in x1]
        x3 = [float(v) for v in x3]
        zeros = [0.0] * self.n
        return {"x1": x1, "x3": x3, "ql": [a + float(b) for a, b in zip(x1, self.qd)],
                "state": x1 + zeros + x3 + zeros + list(extra_states(x1, x3)),
                "meaning": "closed-loop equilibrium with (x1*, x3*) ≠ 0 solving (4.2)"}
