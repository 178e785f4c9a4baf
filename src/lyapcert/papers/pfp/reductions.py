"""One-dimensional contact reductions of paper 001's loop on M (O18, O19(a)).

Along the normal translation (mass m, stiffness k) and the tilt about x (inertia J, stiffness k_t,
E acting as η̃∞ on that axis) the loop restricted to M has state x = (velocity, position error, s) and
the printed P of (10) restricts to a 3×3 matrix. With generic positive symbols these give
−Sym(P_rA_r) in closed form, its principal minors and the Routh–Hurwitz conditions of A_r.
The 6-DOF matrices of a concrete setting contain them as principal blocks (checked in O18).
"""

from __future__ import annotations

import itertools

import sympy

from lyapcert.exact.factoring import factor

__all__ = ["Reduction", "translational", "tilt", "principal_minors", "routh_hurwitz", "obstruction_identity", "SYM"]

SYM = dict(zip(("m", "k", "k_D", "k_P", "k_F", "k_I", "rho", "beta", "delta", "lam", "gamma", "eta"),
               sympy.symbols("m k k_D k_P k_F k_I rho beta delta lambda gamma eta", positive=True)))


class Reduction:
    def __init__(self, name, A, P, state):
        self.name, self.A, self.P, self.state = name, A, P, state
        self.Q = (-(P * A + A.T * P)).applyfunc(sympy.expand)


def translational() -> Reduction:
    """x = (v, p̂, s) along the normal; w̃ = kp̂ on M; λ is the Λ entry of the translational s."""
    m, k, kD, kP, kF, kI, rho, delta, lam, gamma = (SYM[n] for n in ("m", "k", "k_D", "k_P", "k_F", "k_I", "rho",
                                                                    "delta", "lam", "gamma"))
    A = sympy.Matrix([[-kD / m, (kP + (kF + 1) * k) / m, kI / m], [-1, 0, 0], [0, k, 0]])
    P = sympy.Matrix([[2 * m, -rho * m, -delta * m * kI],
                      [-rho * m, 2 * kP + rho * kD + gamma ** 2 * kF * k ** 2, -gamma * kI * k],
                      [-delta * m * kI, -gamma * kI * k, 2 * lam * kI]])
    return Reduction("translational (normal)", A, P, ("v", "p̂", "s"))


def tilt() -> Reduction:
    """x = (ω, ε̂, s) about the x axis; w̃ = −2k_tε̂ on M; η = η̃∞ (Eε̂ = η̃∞ε̂ on this axis); m plays J."""
    J, k, kD, kP, kF, kI, beta, delta, lam, gamma, eta = (SYM[n] for n in ("m", "k", "k_D", "k_P", "k_F", "k_I", "beta",
                                                                          "delta", "lam", "gamma", "eta"))
    A = sympy.Matrix([[-kD / J, (-kP * eta - 2 * (kF + 1) * k) / J, kI / J], [sympy.Rational(1, 2), 0, 0], [0, -2 * k, 0]])
    P = sympy.Matrix([[2 * J, beta * J * eta, -delta * J * kI],
                      [beta * J * eta, 2 * (2 * kP + beta * kD) + 4 * gamma ** 2 * kF * k ** 2, 2 * gamma * kI * k],
                      [-delta * J * kI, 2 * gamma * kI * k, 2 * lam * kI]])
    return Reduction("tilt (about x)", A, P, ("ω", "ε̂", "s"))


def principal_minors(Q) -> dict:
    out = {}
    for size in (1, 2, 3):
        for idx in itertools.combinations(range(Q.rows), size):
            out[idx] = factor(Q.extract(list(idx), list(idx)).det())
    return out


def routh_hurwitz(A) -> dict:
    """Characteristic polynomial s³ + a2s² + a1s + a0 and the conditions a2, a1, a0 > 0, a2a1 > a0."""
    s = sympy.Symbol("s")
    poly = sympy.Poly(sympy.expand((s * sympy.eye(3) - A).det()), s)
    _, a2, a1, a0 = [factor(c) for c in poly.all_coeffs()]
    return {"a2": a2, "a1": a1, "a0": a0, "a2·a1 − a0": factor(a2 * a1 - a0)}


def obstruction_identity(reduction: Reduction):
    """The (velocity, s) minor of −Sym(P_rA_r) as −k_I²[(δk_D + γκ − 2)² + 8γκ + 4δ·r], with κ the reduction's
    stiffness (k_n, or k_t for the tilt) and r ≥ 0 a remainder; verified exactly. For γ ≥ 0 the bracket is positive,
    so the minor is negative and −Sym(P_rA_r) ⊁ 0 for every β, δ, ρ, λ > 0 and every positive gain."""
    kD, kI, delta, gamma = SYM["k_D"], SYM["k_I"], SYM["delta"], SYM["gamma"]
    kappa = SYM["k"]
    minor = sympy.expand(reduction.Q.extract([0, 2], [0, 2]).det())
    bracket = sympy.expand(-minor / kI ** 2)
    square = sympy.expand((delta * kD + gamma * kappa - 2) ** 2 + 8 * gamma * kappa)
    remainder = factor(sympy.expand(bracket - square))
    terms = sympy.Add.make_args(sympy.expand(remainder))
    nonnegative = all(t.as_coeff_Mul()[0] > 0 for t in terms) if remainder != 0 else True
    return {"minor": factor(minor), "identity": f"minor = −k_I²[(δk_D + γκ − 2)² + 8γκ + {remainder}]",
            "kappa": kappa, "remainder": remainder, "remainder has only positive terms": nonnegative}
