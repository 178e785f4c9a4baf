"""Theorem 1 of paper 000 (the observer (10)–(12)) made checkable.

* ``theorem1_observer``: (10)–(12) instantiated from a McClamroch–Wang reduction.
* ``error_dynamics``: ė = M(w̄, u1, |u1|)e derived from the plant and the printed observer.
* ``condition2_matrix``: A(X) = ∇F̃ − [G2o; G1o]C̄ of condition (2), affine in w = ẋ2².
* ``assumption1``: R_i of Assumption 1(1) and the matching ∇R_i = L_iC̄ of 1(2).
* ``loop_coefficients``: the algebraic loop (48)+(49)+(51) as a·u1 − β|u1| = r.
"""

from __future__ import annotations

from dataclasses import dataclass
from lyapcert.core.affinity import shared_memo

import sympy

from lyapcert.exact.factoring import factor

from lyapcert.core.errors import ModelError
from lyapcert.papers.ecf.example import GAIN_SIGNS, S, EcfGains, ObserverReading, printed_controller, printed_observer

__all__ = ["CBAR", "theorem1_observer", "error_dynamics", "condition2_matrix", "assumption1", "LoopCoefficients",
           "loop_coefficients", "solve_loop"]

R = sympy.Rational
CBAR = sympy.Matrix([[2, 2]])  # (47) on [ẋ2; x2]


def _at_estimate(red, expr):
    return sympy.Matrix(expr).subs({red.x2[0]: S.xh, red.x2dot[0]: S.vh}, simultaneous=True)


def theorem1_observer(red, g: EcfGains, inj12: str, P1Cbar_t) -> dict:
    """(10)–(12) for an n − m = 1 reduction, solved for d/dt x̂2, d/dt v̂ and λ̂.

    ``P1Cbar_t`` is the scalar P1C̄ᵀ (first block row of P⁻¹ times C̄ᵀ), left symbolic.
    inj12 'with-H' multiplies the P1C̄ᵀC̄e term of (12) by Σ H|u_i| (here H|u1|, as (49) carries it).
    """
    Ce = (CBAR * sympy.Matrix([S.v - S.vh, S.x2 - S.xh]))[0, 0]
    Mb, Fb, TJ, T = (_at_estimate(red, A) for A in (red.Mbar, red.Fbar, red.TtJt, red.T))
    E1, E2 = red.E1, red.E2
    u = sympy.Matrix([S.u1, S.u2])
    xh_dot = S.vh + g.G1o * Ce
    row11 = (E1 * Mb * E2.T)[0, 0] * S.vh_dot + (E1 * Fb)[0, 0] - (E1 * TJ)[0, 0] * S.lamhat \
        - (E1 * Mb * E2.T)[0, 0] * g.G3o * Ce - (E1 * T.T * u)[0, 0]
    injection = P1Cbar_t * Ce * (g.H * S.abs_u if inj12 == "with-H" else 1)
    row12 = (E2 * Mb * E2.T)[0, 0] * (S.vh_dot - g.G2o * Ce - injection) + (E2 * Fb)[0, 0] - (E2 * T.T * u)[0, 0]
    vh_dot = sympy.solve(row12, S.vh_dot)[0]
    lamhat = sympy.solve(row11, S.lamhat)[0]
    return {"xhat2_dot": sympy.expand(xh_dot), "vhat_dot": sympy.expand(vh_dot), "lambdahat": sympy.expand(lamhat)}


def _plant_acceleration():
    """(44) ẍ2 as printed (O1 checks it against the derivation)."""
    return -R(1, 100) * S.v ** 3 - S.x2 + R(2, 100) * S.x2 * S.u1 + R(1, 100) * S.u2


@shared_memo(maxsize=64)  # bisections and synthesis ask for the same gains' M many times
def error_dynamics(g: EcfGains, reading: ObserverReading = ObserverReading()) -> dict:
    """ė for e = [ẋ2 − v̂; x2 − x̂2] with u free, and its factorisation ė = M(w̄, u1, |u1|)e.

    The cubic difference is rewritten exactly, ẋ2³ − v̂³ = 3w̄(ẋ2 − v̂) with 3w̄ = ẋ2² + ẋ2v̂ + v̂², after which
    ė is linear in e; M is read off as the Jacobian in e and the remainder ė − Me is returned for the exact check.
    """
    obs = printed_observer(g, reading)
    ev, ex = sympy.symbols("e_v e_x", real=True)
    edot = sympy.Matrix([_plant_acceleration() - obs["vhat_dot"], S.v - obs["xhat2_dot"]])
    wbar_of_state = (S.v ** 2 + S.v * S.vh + S.vh ** 2) / 3
    cubic = sympy.expand(edot[0]).coeff(S.v, 3)
    if sympy.expand(edot[0]).coeff(S.vh, 3) != -cubic:
        raise ModelError("the observer's cubic does not mirror the plant's: no exact factorisation")
    linear0 = sympy.expand(edot[0] - cubic * (S.v ** 3 - S.vh ** 3)) + cubic * 3 * S.w * (S.v - S.vh)
    linear = sympy.Matrix([linear0, edot[1]])
    in_e = linear.subs({S.v: S.vh + ev, S.x2: S.xh + ex}, simultaneous=True).applyfunc(sympy.expand)
    M = in_e.jacobian([ev, ex]).applyfunc(sympy.expand)
    remainder = (in_e - M * sympy.Matrix([ev, ex])).applyfunc(sympy.expand)
    exact = (edot - M.subs(S.w, wbar_of_state) * sympy.Matrix([S.v - S.vh, S.x2 - S.xh])).applyfunc(sympy.expand)
    return {"edot": edot, "M": M, "remainder": remainder, "exact_residual": exact, "wbar": wbar_of_state,
            "e": (ev, ex)}


def condition2_matrix(red, g: EcfGains, gain_sign: str = "printed") -> dict:
    """A(X) = ∇F̃(X) − [σ2G2o; σ1G1o]C̄ with ∇ = [∂/∂ẋ2, ∂/∂x2]; returns A in w = ẋ2² and its affine parts."""
    s1, s2 = GAIN_SIGNS[gain_sign]
    drift = red.drift()
    X = [red.x2dot[0], red.x2[0]]
    A = drift.jacobian(X) - sympy.Matrix([[s2 * g.G2o], [s1 * g.G1o]]) * CBAR
    v = red.x2dot[0]
    A_w = A.applyfunc(lambda e: sympy.expand(e).subs(v ** 2, S.w))
    affine = all(not (entry.free_symbols & {v}) for entry in A_w) and all(
        sympy.diff(entry, S.w, 2) == 0 for entry in A_w)
    return {"A": A, "A_w": A_w, "A0": A_w.subs(S.w, 0), "A1": A_w.diff(S.w), "affine_in_w": affine}


def assumption1(red) -> dict:
    """Assumption 1 over every P with P⁻¹ = [[a, b], [b, c]] ≻ 0 and P2C̄ᵀC̄ = 0.

    Returns the structural constraint, R_i, and for 1(2) the matching of ∇R_i with L_iC̄ (∇ on [ẋ2; x2]).
    """
    a, b, c = sympy.symbols("pinv_a pinv_b pinv_c", real=True)
    Pinv = sympy.Matrix([[a, b], [b, c]])
    structure = sympy.solve(list((Pinv[1, :] * CBAR.T)), b, dict=True)[0]  # P2C̄ᵀ = 0
    Pinv_s = Pinv.subs(structure)
    column = (Pinv_s * CBAR.T).applyfunc(sympy.expand)
    B = red.input_map()
    X = [red.x2dot[0], red.x2[0]]
    R_list, matching = [], []
    for i in range(B.cols):
        Ri = sympy.cancel(B[0, i] / column[0])
        lhs = B[:, i] - column * Ri
        grad = sympy.Matrix([[sympy.diff(Ri, x) for x in X]])
        Li = sympy.cancel(grad[0] / CBAR[0])  # forced by the first component
        unmatched = sympy.cancel(grad[1] - Li * CBAR[1])
        R_list.append({"R": Ri, "identity_residual": lhs.applyfunc(sympy.cancel), "grad": grad, "L": Li,
                       "unmatched": unmatched})
        matching.append(unmatched)
    return {"Pinv": Pinv_s, "structure": structure, "second_row_zero": column[1], "R": R_list,
            "admissible": {"det": factor(Pinv_s.det()), "a": a, "c": c}}


@dataclass(frozen=True)
class LoopCoefficients:
    """u1 from (51) with λ̂ from (48) and d/dt v̂ from (49)/(52): a·u1 − β·|u1| = r."""

    a: sympy.Expr
    beta: sympy.Expr
    r: sympy.Expr
    lamhat_of_u1: sympy.Expr  # λ̂ as a function of (u1, |u1|) and the state
    vhat_dot_of_u1: sympy.Expr

    @property
    def kappa(self):
        """Loop parameter κ = β/a: the loop has exactly one root for every r iff |κ| < 1."""
        return sympy.cancel(self.beta / self.a)


@shared_memo(maxsize=64)
def loop_coefficients(g: EcfGains, reading: ObserverReading = ObserverReading()) -> LoopCoefficients:
    obs = printed_observer(g, reading)
    ctl = printed_controller(g, reading)
    vh_dot = sympy.expand(obs["vhat_dot"].subs(S.u2, ctl["u2"]))
    lamhat = sympy.expand(obs["lambdahat"].subs(S.vh_dot, vh_dot))
    residual = sympy.expand(S.u1 - ctl["u1"].subs(S.lamhat, lamhat))
    for var in (S.u1, S.abs_u):
        if sympy.diff(residual, var, 2) != 0:
            raise ModelError("the loop is not affine in u1 and |u1| under this reading")
    a = sympy.expand(sympy.diff(residual, S.u1))
    beta = sympy.expand(-sympy.diff(residual, S.abs_u))
    r = sympy.expand(-residual.subs({S.u1: 0, S.abs_u: 0}))
    return LoopCoefficients(a, beta, r, lamhat, vh_dot)


def solve_loop(a: float, beta: float, r: float):
    """All real roots of a·u − β|u| = r (floats): one per consistent sign branch."""
    roots = []
    for sign in (1.0, -1.0):
        slope = a - beta * sign
        if slope != 0:
            u = r / slope
            if (u >= 0 and sign > 0) or (u < 0 and sign < 0):
                roots.append(u)
    return roots
