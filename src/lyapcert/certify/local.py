"""A certified neighbourhood of an equilibrium where f < 0 (f(0) = 0, ∇f(0) = 0).

No finite interval cover proves f < 0 near a point where f vanishes, so the
origin is handled by a local argument and the rest of the box by branch and
bound. Taylor's theorem with the remainder in Lagrange form gives, on the box
B_r = {‖x‖∞ ≤ r},

    f(x) = ½ xᵀHx + (1/6) Σ T_ijk(ξ) x_i x_j x_k,   ξ ∈ [0, x] ⊂ B_r,

so with λmax(H) ≤ −2c (exact rational bracket) and S = Σ_ijk sup_{B_r} |T_ijk|
(outward-rounded intervals), f(x) ≤ −c‖x‖∞² + (S/6)‖x‖∞³ < 0 for 0 < ‖x‖∞ ≤ r
whenever r < 6c/S. The radius r is reported; nothing is dropped silently.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import sympy

from lyapcert.exact.eigen import lambda_max_bracket
from lyapcert.core.expression_reader import as_sympy
from lyapcert.certify.interval import Interval, compile_interval
from lyapcert.certify.pointwise import confirms, high_precision_value

__all__ = ["LocalCertificate", "local_negativity"]


@dataclass
class LocalCertificate:
    status: str  # "proved" (radius > 0) or a reason it could not be built
    radius: float  # f < 0 on 0 < ‖x‖∞ <= radius
    curvature: Fraction | None  # c with ½xᵀHx <= −c‖x‖²
    third_order_bound: float | None  # S on B_radius
    hessian_lambda_max_upper: Fraction | None
    reason: str = ""
    witness: list | None = None  # a point x ≠ 0 with f(x) >= 0 (50-digit value in witness_value)
    witness_value: object = None

    def to_dict(self):
        return {"status": self.status, "radius": self.radius, "curvature": self.curvature,
                "third_order_bound": self.third_order_bound,
                "hessian_lambda_max_upper": self.hessian_lambda_max_upper, "reason": self.reason,
                "witness": self.witness, "witness_value": None if self.witness_value is None else str(self.witness_value)}


def _probe(expr, symbols, direction, max_radius):
    """f(t·d) >= 0 for some small t > 0? (then the claim f < 0 near 0 is false)."""
    d = np.asarray(direction, dtype=float)
    d = d / np.max(np.abs(d)) * max_radius
    for k in range(60):
        point = d * 2.0**-k
        if np.max(np.abs(point)) > 0 and confirms(expr, symbols, point, 0, at_least=True):
            return point.tolist(), high_precision_value(expr, symbols, point)
    return None, None


def _rational_hessian(H):
    """Rational H, or a rational approximation with its entrywise error bound."""
    n = H.rows
    exact = all(H[i, j].is_Rational for i in range(n) for j in range(n))
    if exact:
        return [[Fraction(int(H[i, j].p), int(H[i, j].q)) for j in range(n)] for i in range(n)], Fraction(0)
    approx = [[Fraction(str(sympy.N(H[i, j], 40))) for j in range(n)] for i in range(n)]
    for i in range(n):
        for j in range(i):
            approx[i][j] = approx[j][i]
    return approx, Fraction(1, 10**35)


def local_negativity(expr, symbols, max_radius: float, *, iterations: int = 40) -> LocalCertificate:
    symbols = list(symbols)
    n = len(symbols)
    origin = {s: 0 for s in symbols}
    expr = as_sympy(expr)
    if sympy.simplify(expr.subs(origin)) != 0:
        return LocalCertificate("not an equilibrium", 0.0, None, None, None, "f(0) ≠ 0")
    gradient = [sympy.diff(expr, s) for s in symbols]
    g0 = [sympy.simplify(g.subs(origin)) for g in gradient]
    if any(g != 0 for g in g0):
        point, value = _probe(expr, symbols, [float(g) for g in g0], max_radius)
        return LocalCertificate("not an equilibrium", 0.0, None, None, None, "∇f(0) ≠ 0: f increases along ∇f(0)",
                                point, value)
    H = sympy.Matrix(n, n, lambda i, j: sympy.diff(gradient[i], symbols[j]).subs(origin))
    H_rat, entry_error = _rational_hessian(H)
    top = lambda_max_bracket(H_rat, label="Hessian at the equilibrium")
    # Weyl: λmax(H) <= λmax(H_rat) + ‖H − H_rat‖_F
    upper = top.upper + entry_error * n
    if upper >= 0:
        H_float = np.array([[float(v) for v in row] for row in H_rat])
        eigenvalues, vectors = np.linalg.eigh(H_float)
        point, value = (_probe(expr, symbols, vectors[:, -1], max_radius) if eigenvalues[-1] > 0 else (None, None))
        return LocalCertificate("not strict", 0.0, None, None, upper,
                                f"λmax(Hessian) <= {float(upper):.3g} is not negative: no quadratic decrease",
                                point, value)
    c = -upper / 2
    third = [sympy.diff(expr, symbols[i], symbols[j], symbols[k])
             for i in range(n) for j in range(n) for k in range(n)]
    third_fn = compile_interval(third, symbols)
    r = float(max_radius)
    S = None
    for _ in range(iterations):
        box = [Interval(np.array([-r]), np.array([r])) for _ in symbols]
        values = third_fn(*box)
        S = float(sum(np.maximum(np.abs(v.lo), np.abs(v.hi))[0] for v in values))
        if not np.isfinite(S):
            r *= 0.5
            continue
        if S == 0 or r < 6 * float(c) / S * (1 - 1e-9):
            return LocalCertificate("proved", r, c, S, upper)
        r = min(r * 0.5, 0.9 * 6 * float(c) / S)
    return LocalCertificate("no radius", 0.0, c, S, upper, "remainder bound did not close")
