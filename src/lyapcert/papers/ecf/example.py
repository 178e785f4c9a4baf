"""The two-coordinate constrained example of paper 000 (Sec. IV), its OCR
readings, and the printed transformed model, observer (48)–(50) and
controller (51)–(52) as sympy expressions.

A reading is a named variant (spec §1): ``constraint`` and ``inertia`` pick
the plant; ``gain_sign``, ``Habs``, ``u2_cubic`` and the G3o factor pick the
printed observer/controller. The library derives the reduced model from each
plant (lyapcert.models.constrained) and compares it with the printed equations.
"""

from __future__ import annotations

from dataclasses import dataclass
from lyapcert.core.affinity import shared_memo

import sympy

from lyapcert.models.constrained import ConstrainedManipulator, eliminable_coordinates

__all__ = ["CONSTRAINTS", "INERTIAS", "GAIN_SIGNS", "S", "example_robot", "example_reduction", "printed_reduced",
           "ObserverReading", "printed_observer", "printed_controller", "EcfGains"]

R = sympy.Rational
q1, q2, q1dot, q2dot = sympy.symbols("q1 q2 q1dot q2dot", real=True)
U1, U2, LAM = sympy.symbols("u1 u2 lambda", real=True)

CONSTRAINTS = {"ocr": q1 ** 2 - q2, "swap": q1 - q2 ** 2, "swap-neg": q2 ** 2 - q1}
INERTIAS = {"ocr": 100 - 4 * q2dot ** 2, "pos": 100 - 4 * q2 ** 2}
GAIN_SIGNS = {"printed": (1, 1), "flip1": (-1, 1), "flip2": (1, -1), "flip12": (-1, -1)}  # (σ1 on G1o, σ2 on G2o)


class _Symbols:
    """Reduced-coordinate symbols shared by the printed equations, the observer and the simulation."""

    x2, v, a = sympy.symbols("x2 x2dot x2ddot", real=True)  # x2, ẋ2, ẍ2
    xh, vh, vh_dot = sympy.symbols("xhat2 vhat vhat_dot", real=True)  # x̂2, v̂ (estimate of ẋ2), d/dt v̂
    lamhat = sympy.Symbol("lambdahat", real=True)
    lam, u1, u2 = LAM, U1, U2
    abs_u = sympy.Symbol("abs_u", nonnegative=True)  # stands for |u1| (or ‖u‖) while the loop is solved
    x2d, v2d, a2d, lamd = sympy.symbols("x2d x2d_dot x2d_ddot lambda_d", real=True)
    w = sympy.Symbol("w", nonnegative=True)  # ẋ2² in ∇F̃, or w̄ = (ẋ2² + ẋ2v̂ + v̂²)/3 in the error dynamics

    @property
    def s(self):
        """The innovation s = x2 + ẋ2 − x̂2 − v̂ = C̄e/2."""
        return self.x2 + self.v - self.xh - self.vh


S = _Symbols()


def example_robot(constraint: str, inertia: str) -> ConstrainedManipulator:
    """(39)–(42) with the multiplier restored: q̈1 = u1 + λφ_q1, M22 q̈2 + q̇2³ + 100q2 − 4q2q̇2² = u2 + λφ_q2."""
    M = sympy.diag(1, INERTIAS[inertia])
    F = sympy.Matrix([0, q2dot ** 3 + 100 * q2 - 4 * q2 * q2dot ** 2])
    return ConstrainedManipulator(f"paper-000 example (constraint={constraint}, inertia={inertia})", (q1, q2),
                                  (q1dot, q2dot), M, F, sympy.Matrix([CONSTRAINTS[constraint]]), (U1, U2), (LAM,),
                                  sympy.Matrix([q1 + q2, q2 + q2dot]))


@shared_memo(maxsize=None)
def example_reduction(constraint: str, inertia: str):
    """The reduction eliminating the coordinate φ is affine in (so Q is unique)."""
    robot = example_robot(constraint, inertia)
    eliminated = eliminable_coordinates(robot.phi[0], robot.q)[0]
    return robot.reduce(tuple(i for i in range(robot.n) if i != eliminated))


def printed_reduced() -> dict:
    """(43)–(46) as printed: ẍ2 from (44), λ from (43) with (44) substituted, y of (46)."""
    x2, v = S.x2, S.v
    xddot = -R(1, 100) * v ** 3 - x2 + R(2, 100) * x2 * U1 + R(1, 100) * U2
    lam = sympy.expand(2 * v ** 2 + 2 * x2 * xddot - U1)
    y = sympy.Matrix([[1, 1, 0], [0, 1, 1]]) * sympy.Matrix([x2 ** 2, x2, v])
    return {"x2ddot": sympy.Matrix([xddot]), "lambda": sympy.Matrix([lam]), "y": y,
            "(43)": 2 * v ** 2 + 2 * x2 * S.a - U1 - LAM, "(44)": S.a - xddot}


@dataclass(frozen=True)
class EcfGains:
    G1o: sympy.Expr
    G2o: sympy.Expr
    G3o: sympy.Expr
    H: sympy.Expr
    Gv: sympy.Expr
    Gd: sympy.Expr
    Gf: sympy.Expr

    @staticmethod
    def from_gainset(gains) -> "EcfGains":
        return EcfGains(*(sympy.nsimplify(gains[f"gains.{k}"]) for k in ("G1o", "G2o", "G3o", "H", "Gv", "Gd", "Gf")))


@dataclass(frozen=True)
class ObserverReading:
    """The printed observer/controller readings of spec §1."""

    gain_sign: str = "printed"
    Habs: str = "abs-u1"  # 'abs-u1': 4Hs|u1| in (49); 'norm-u': 4Hs‖u‖
    u2_cubic: str = "matched"  # 'printed' 0.001v̂³ in (52); 'matched' 0.01v̂³
    g3_factor: int = 1  # factor of G3o·s in (48): 1 as printed, 2 as (11) gives (C̄e = 2s)

    @property
    def cubic(self):
        return R(1, 1000) if self.u2_cubic == "printed" else R(1, 100)


def printed_observer(g: EcfGains, reading: ObserverReading = ObserverReading()) -> dict:
    """(50) d/dt x̂2, (49) d/dt v̂ with |u1| (or ‖u‖) as the symbol S.abs_u, and λ̂ from (48) in terms of S.vh_dot."""
    s1, s2 = GAIN_SIGNS[reading.gain_sign]
    s = S.s
    xh_dot = S.vh + s1 * 2 * g.G1o * s
    vh_dot = (-R(1, 100) * S.vh ** 3 - S.xh + R(2, 100) * S.xh * U1 + R(1, 100) * U2 + s2 * 2 * g.G2o * s
              + 4 * g.H * s * S.abs_u)
    lamhat = 2 * S.vh ** 2 + 2 * S.xh * S.vh_dot - U1 - 2 * S.xh * reading.g3_factor * g.G3o * s
    return {"xhat2_dot": xh_dot, "vhat_dot": vh_dot, "lambdahat": lamhat}


def printed_controller(g: EcfGains, reading: ObserverReading = ObserverReading(), lamhat=None) -> dict:
    """(51)–(52) with b0 = ẍ2d + Gv(ẋ2d − v̂) + Gd(x2d − x̂2)."""
    lamhat = S.lamhat if lamhat is None else lamhat
    b0 = S.a2d + g.Gv * (S.v2d - S.vh) + g.Gd * (S.x2d - S.xh)
    u1 = g.Gf * (lamhat - S.lamd) - S.lamd + 2 * S.xh * b0 + 2 * S.vh ** 2
    u2 = -2 * S.xh * U1 + 100 * (b0 + reading.cubic * S.vh ** 3 + S.xh)
    return {"u1": u1, "u2": u2, "b0": b0}


class PrintedModel:
    """(43)–(47) as printed, seen through the interface the Theorem-1 checks need (drift, input map)."""

    x2, x2dot = (S.x2,), (S.v,)

    def __init__(self):
        self.printed = printed_reduced()

    def drift(self):
        """F̃(X) = [ẍ2 at u = 0; ẋ2] from (44)."""
        return sympy.Matrix([self.printed["x2ddot"][0].subs({U1: 0, U2: 0}), S.v])

    def input_map(self):
        """[(E2M̄E2ᵀ)⁻¹E2Tᵀ; 0] read from (44): the u-coefficients of ẍ2."""
        acc = self.printed["x2ddot"][0]
        return sympy.Matrix([[sympy.diff(acc, U1), sympy.diff(acc, U2)], [0, 0]])


def tracking_matrix(g: "EcfGains") -> sympy.Matrix:
    """A_c of the tracking error e1 = (ė2, e2) under (21): ė1 = A_c e1 + b(·)."""
    return sympy.Matrix([[-g.Gv, -g.Gd], [1, 0]])


def tracking_lyapunov_matrix(g: "EcfGains") -> sympy.Matrix:
    """P1 with A_cᵀP1 + P1A_c = −I (exact; a 3-unknown linear system)."""
    p11, p12, p22 = sympy.symbols("p11 p12 p22")
    P = sympy.Matrix([[p11, p12], [p12, p22]])
    Ac = tracking_matrix(g)
    sol = sympy.solve(list(Ac.T * P + P * Ac + sympy.eye(2)), [p11, p12, p22], dict=True)[0]
    return P.subs(sol)
