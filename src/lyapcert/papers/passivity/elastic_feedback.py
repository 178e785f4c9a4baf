"""Position feedback for elastic-joint robots (paper 003): Theorem 2 with the motor
position measured (Sec. 4.3) and Theorem 3 with the link position measured (Sec. 4.4).

Both build on ``ElasticJoint`` (the error model) and, for Theorem 2, on the
same ``OutputInjection`` as the rigid proof. Everything is derived from the
model: closed loops, storage functions, their rates.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import sympy

from lyapcert.core.errors import InputError
from lyapcert.models.dynamics import MassMatrixLoop
from lyapcert.papers.passivity.elastic_joint import ElasticJoint
from lyapcert.models.mechanics import Manipulator, generic_manipulator, planar_two_link
from lyapcert.papers.passivity.output_injection import OutputInjection

__all__ = ["motor_feedback", "LinkFeedback", "ETA_READINGS", "generic_elastic_arm", "generic_single_link",
           "two_link_elastic"]

#: Readings of η in Theorem 3 (spec §3.3): the printed Sec. 4.4 instance and the reconstruction from (3.17).
ETA_READINGS = ("sec44", "derived")


def motor_feedback(ej: ElasticJoint, Kp, lam, k) -> OutputInjection:
    """Theorem 2 with y = x3: u_SF = −Kp x3, controller (3.16), V^σ = λV_SF + ½‖x3 − σ‖²."""
    x3 = ej.x[2]
    storage = ej.storage(Kp)
    return OutputInjection.build(ej.with_output(x3), storage, -Kp * x3, lam, k, storage_momentum=ej.momentum(storage))


def generic_single_link() -> ElasticJoint:
    """n = 1 with D1, D2, K, qd symbolic and the potential G an undefined function (τg = G′)."""
    q = sympy.Symbol("q1", real=True)
    d1, d2, kk = sympy.symbols("d1 d2 k_s", positive=True)
    qd = sympy.Symbol("qd", real=True)
    link = Manipulator("generic elastic link", (q,), (sympy.Symbol("qdot1", real=True),), sympy.Matrix([[d1]]),
                       sympy.Function("G")(q))
    return ElasticJoint(link, sympy.Matrix([[d2]]), sympy.Matrix([[kk]]), sympy.Matrix([qd]))


def generic_elastic_arm(n: int) -> ElasticJoint:
    """Any n-joint arm with symmetric D1 and Christoffel C as the link side (``generic_manipulator``), with symbolic
    diagonal K and D2 and symbolic qd: an identity proved for it holds for every such elastic-joint arm."""
    K = sympy.diag(*sympy.symbols(f"k_s1:{n + 1}", positive=True))
    D2 = sympy.diag(*sympy.symbols(f"d2_1:{n + 1}", positive=True))
    return ElasticJoint(generic_manipulator(n), D2, K, sympy.Matrix(sympy.symbols(f"qd1:{n + 1}", real=True)))


def two_link_elastic() -> ElasticJoint:
    """The two-link arm of §4 as the link side, with symbolic diagonal K and D2 and symbolic qd."""
    link = planar_two_link()
    K = sympy.diag(*sympy.symbols("k_s1 k_s2", positive=True))
    D2 = sympy.diag(*sympy.symbols("d2_1 d2_2", positive=True))
    return ElasticJoint(link, D2, K, sympy.Matrix(sympy.symbols("qd1 qd2", real=True)))


@dataclass(frozen=True)
class LinkFeedback:
    """Theorem 3 with y = x1 (δ = (x1, x2), ϑz = (x3, x4)), u_SF = −Kp x3 − Kd x4 and the
    observer σ̇ = η(y, σ) of Sec. 4.4 (``sec44``) or of the (3.17) reconstruction (``derived``)."""

    ej: ElasticJoint
    Kp: sympy.Matrix
    Kd: sympy.Matrix
    lam: sympy.Expr
    eta: str = "sec44"

    @cached_property
    def sigma(self):
        n = self.ej.n
        return (sympy.Matrix(sympy.symbols(f"sigma1_1:{n + 1}", real=True)),
                sympy.Matrix(sympy.symbols(f"sigma2_1:{n + 1}", real=True)))

    @property
    def y(self):
        return self.ej.x[0]

    @property
    def theta_z(self):
        return self.ej.x[2].col_join(self.ej.x[3])

    @property
    def sigma_vector(self):
        return self.sigma[0].col_join(self.sigma[1])

    # -- (H1)–(H3) objects -------------------------------------------------------------------------
    @property
    def u_sf_state(self):
        x3, x4 = self.ej.x[2], self.ej.x[3]
        return -self.Kp * x3 - self.Kd * x4

    @property
    def u_sf_sigma(self):
        s1, s2 = self.sigma
        return -self.Kp * s1 - self.Kd * s2

    @property
    def P_SF(self):
        return sympy.diag(self.ej.K + self.Kp, self.ej.D2)

    @property
    def P_OI(self):
        return sympy.diag(self.ej.K, self.ej.D2)

    @property
    def P_m(self):
        """P_OI − λP_SF = blockdiag(K − λ(K + Kp), (1 − λ)D2)."""
        return (self.P_OI - self.lam * self.P_SF).applyfunc(sympy.simplify)

    @property
    def zeta_SF(self):
        return (-self.ej.K * self.y).col_join(sympy.zeros(self.ej.n, 1))

    def xi(self, Kextra):
        """ξ(y) = ½yᵀ(K + Kextra)y + G(y+qd) − G(qd) − yᵀτg(qd)."""
        ej, y = self.ej, self.y
        G = ej.link.potential
        return ((y.T * (ej.K + Kextra) * y)[0, 0] / 2 + G.subs(ej.to_error) - G.subs(dict(zip(ej.link.q, ej.qd)))
                - (y.T * ej.tau_g_target)[0, 0])

    @property
    def V0(self):
        x2 = self.ej.x[1]
        return (x2.T * self.ej.D1 * x2)[0, 0] / 2

    @property
    def V_SF(self):
        return self.ej.storage(self.Kp)

    @property
    def V_SF_decomposed(self):
        t = self.theta_z
        return self.V0 + (t.T * self.P_SF * t)[0, 0] / 2 + (t.T * self.zeta_SF)[0, 0] + self.xi(sympy.zeros(self.ej.n))

    @property
    def V_OI(self):
        ej = self.ej
        x1, x2, x3, x4 = ej.x
        z = x1.col_join(x3)
        M = sympy.Matrix(sympy.BlockMatrix([[ej.K + self.Kp, -ej.K], [-ej.K, ej.K]]))
        G = ej.link.potential
        return ((x2.T * ej.D1 * x2)[0, 0] / 2 + (x4.T * ej.D2 * x4)[0, 0] / 2 + (z.T * M * z)[0, 0] / 2
                + G.subs(ej.to_error) - G.subs(dict(zip(ej.link.q, ej.qd))) - (x1.T * ej.tau_g_target)[0, 0])

    @property
    def V_OI_decomposed(self):
        t = self.theta_z
        return self.V0 + (t.T * self.P_OI * t)[0, 0] / 2 + (t.T * self.zeta_SF)[0, 0] + self.xi(self.Kp)

    @property
    def v_OI(self):
        """The injection v_OI = (0, −D1⁻¹Kp x1, 0, 0) of the ẋ2 equation, multiplied by the plant's mass matrix
        diag(I, D1, I, D2): (0, −Kp x1, 0, 0), so D1 is never inverted."""
        n = self.ej.n
        z = sympy.zeros(n, 1)
        return sympy.Matrix.vstack(z, -self.Kp * self.y, z, z)

    def rate(self, V, u, extra=None):
        """∂V/∂x·[f + g u (+ extra)] along the plant (no controller), from V's momentum form (V = ½x2ᵀD1x2 +
        terms without x2): ``extra`` is an injection already multiplied by the mass matrix (as v_OI is)."""
        p = self.ej.plant
        force = p.force(u) + (extra if extra is not None else sympy.zeros(len(p.states), 1))
        loop = MassMatrixLoop("plant", tuple(p.states), p.mass, force)
        return loop.derivative(V, self.ej.momentum(V))

    # -- the controller -----------------------------------------------------------------------------
    def eta_of(self, reading=None):
        reading = reading or self.eta
        ej, lam = self.ej, self.lam
        s1, s2 = self.sigma
        u = self.u_sf_sigma
        if reading == "sec44":
            top = s2 + lam * (ej.K - lam * (ej.K + self.Kp)).inv() * self.Kp * s2
            bottom = ej.D2.inv() * (ej.K * (self.y - s1) + u) - lam * ((1 - lam) * ej.D2).inv() * self.Kd * s2
            return top.col_join(bottom)
        if reading == "derived":
            n = ej.n
            f21 = sympy.Matrix(sympy.BlockMatrix([[sympy.zeros(n, n), sympy.eye(n)], [-ej.D2.inv() * ej.K, sympy.zeros(n, n)]]))
            f22 = sympy.zeros(n, 1).col_join(ej.D2.inv() * ej.K * self.y)
            g2 = sympy.zeros(n, n).col_join(ej.D2.inv())
            # −α_SF(y, ϑz) = ϑzᵀ r1 ϑz + ϑzᵀ r2 + r3 with α_SF = x4ᵀKd x4 (L3): r1 = diag(0, −Kd), r2 = 0
            r1 = sympy.diag(sympy.zeros(n, n), -self.Kd)
            q1 = sympy.Matrix(sympy.BlockMatrix([[-self.Kp, -self.Kd]]))
            c = (r1 + r1.T) * self.sigma_vector - q1.T * g2.T * (self.P_SF * self.sigma_vector + self.zeta_SF)
            return f21 * self.sigma_vector + f22 + g2 * u + lam * self.P_m.inv() * c
        raise InputError(f"eta: expected one of {', '.join(ETA_READINGS)}, found {reading!r}")

    @cached_property
    def closed_loop(self) -> MassMatrixLoop:
        """The plant in mass-matrix form with σ̇ = η(y, σ) (unit rows): V^e's momentum form is declared, λx2 on
        the link's rows (V^e = λV_SF + terms without x2)."""
        p = self.ej.plant
        states = tuple(p.states) + tuple(self.sigma_vector)
        mass = sympy.diag(p.mass, sympy.eye(len(self.sigma_vector)))
        force = p.force(self.u_sf_sigma).col_join(self.eta_of())
        V = self.lyapunov
        on_plant = self.ej.momentum(V, kinetic_weight=self.lam)
        on_sigma = sympy.Matrix([[sympy.diff(V, s) for s in self.sigma_vector]])
        return MassMatrixLoop(f"elastic joint, link feedback ({self.eta})", states, mass, force,
                              ((V, on_plant.row_join(on_sigma)),))

    @property
    def lyapunov(self):
        """V^e = λV_SF + ½(ϑz − σ)ᵀP_m(ϑz − σ)."""
        e = self.theta_z - self.sigma_vector
        return self.lam * self.V_SF + (e.T * self.P_m * e)[0, 0] / 2

    @property
    def claimed_rate(self):
        s2 = self.sigma[1]
        return -self.lam * (s2.T * self.Kd * s2)[0, 0]
