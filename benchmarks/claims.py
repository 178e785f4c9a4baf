"""The benchmark claims, stated once in sympy: f < 0 on a box outside a ball (annulus),
or a symmetric matrix ⪰ εI on a box."""

from dataclasses import dataclass

import sympy

from lyapcert.models.mechanics import PLANAR_TWO_LINK_PLANTS, planar_two_link


@dataclass
class ScalarClaim:
    name: str
    expr: object  # claim: expr < 0
    bounds: dict  # symbol -> (lo, hi)
    inner_radius: object  # claim holds where ‖x‖₂ >= inner_radius
    expected: str  # "proved" or "refuted" (what the claim is, by construction)


@dataclass
class MatrixClaim:
    name: str
    matrix: object
    bounds: dict
    level: object
    expected: str


def two_link_strict_lyapunov(eps, kp=40, kd=10):
    """V = ½q̇ᵀMq̇ + ½eᵀKpe + ε eᵀMq̇ for PD + gravity compensation at qd = (π/2, 0)."""
    m = planar_two_link().with_values(PLANAR_TWO_LINK_PLANTS["nominal"])
    e1, e2, v1, v2 = sympy.symbols("e1 e2 v1 v2", real=True)
    subs = {m.q[0]: e1 + sympy.pi / 2, m.q[1]: e2, m.qdot[0]: v1, m.qdot[1]: v2}
    M, C = m.D.subs(subs), m.C.subs(subs)
    e, v = sympy.Matrix([e1, e2]), sympy.Matrix([v1, v2])
    Kp, Kd = sympy.eye(2) * kp, sympy.eye(2) * kd
    qdd = M.LUsolve(-Kp * e - Kd * v - C * v).applyfunc(sympy.cancel)
    V = (v.T * M * v)[0] / 2 + (e.T * Kp * e)[0] / 2 + eps * (e.T * M * v)[0]
    states = (e1, e2, v1, v2)
    vdot = sum(sympy.diff(V, s) * f for s, f in zip(states, list(v) + list(qdd)))
    return sympy.simplify(sympy.cancel(sympy.expand(vdot))), {s: (-1, 1) for s in states}


def quadratic_lyapunov_vdot(states, rhs):
    """V = xᵀPx with AᵀP + PA = −I at the linearisation (exact rationals); returns V̇."""
    x = sympy.Matrix(states)
    A = sympy.Matrix(rhs).jacobian(states).subs({s: 0 for s in states})
    n = len(states)
    P = sympy.Matrix(n, n, lambda i, j: sympy.Symbol(f"p{min(i, j)}{max(i, j)}"))
    solution = sympy.solve(list(A.T * P + P * A + sympy.eye(n)), list(P.free_symbols), dict=True)[0]
    P = P.subs(solution)
    V = (x.T * P * x)[0]
    return sympy.expand(sum(sympy.diff(V, s) * f for s, f in zip(states, rhs)))


def cyclic_cubic(n):
    """ẋᵢ = −xᵢ + xᵢ₊₁xᵢ₊₂ (indices mod n), V = ½‖x‖²: V̇ = −‖x‖² + Σ xᵢxᵢ₊₁xᵢ₊₂ (cubic, one term per i)."""
    x = sympy.symbols(f"x1:{n + 1}", real=True)
    rhs = [-x[i] + x[(i + 1) % n] * x[(i + 2) % n] for i in range(n)]
    return x, quadratic_lyapunov_vdot(list(x), rhs)


def polynomial_claims():
    """Polynomial claims of 2 to 6 states, for the polynomial (Bernstein) path and the other solvers alike."""
    claims = []
    th, w = sympy.symbols("theta omega", real=True)
    claims.append(ScalarClaim("pendulum, sin ≈ x − x³/6, quadratic V",
                              quadratic_lyapunov_vdot([th, w], [w, -(th - th**3 / 6) - w]),
                              {th: (-1, 1), w: (-1, 1)}, sympy.Rational(1, 100), "proved"))
    x1, x2 = sympy.symbols("x1 x2", real=True)
    claims.append(ScalarClaim("Van der Pol (reversed), box 3 (must be refuted)",
                              quadratic_lyapunov_vdot([x1, x2], [-x2, x1 + (x1**2 - 1) * x2]),
                              {x1: (-3, 3), x2: (-3, 3)}, sympy.Rational(1, 100), "refuted"))
    for n in (3, 4, 5, 6):
        x, vdot = cyclic_cubic(n)
        claims.append(ScalarClaim(f"cyclic cubic, {n} states, quadratic V", vdot,
                                  {s: (-sympy.Rational(4, 5), sympy.Rational(4, 5)) for s in x},
                                  sympy.Rational(1, 10), "proved"))
    return claims


def all_claims():
    claims = []
    vdot, bounds = two_link_strict_lyapunov(sympy.Rational(1, 2))
    for r in ("0.05", "0.02", "0.01", "0.005"):
        claims.append(ScalarClaim(f"two-link PD+g, strict V, annulus r={r}", vdot, bounds, sympy.Rational(r), "proved"))
    vdot_bad, bounds = two_link_strict_lyapunov(sympy.Rational(5))
    claims.append(ScalarClaim("two-link PD+g, ε = 5 (must be refuted)", vdot_bad, bounds, sympy.Rational(1, 20), "refuted"))
    th, w = sympy.symbols("theta omega", real=True)
    claims.append(ScalarClaim("damped pendulum, quadratic V", quadratic_lyapunov_vdot([th, w], [w, -sympy.sin(th) - w]),
                              {th: (-1, 1), w: (-1, 1)}, sympy.Rational(1, 100), "proved"))
    x1, x2 = sympy.symbols("x1 x2", real=True)
    claims.append(ScalarClaim("Van der Pol (reversed), quadratic V",
                              quadratic_lyapunov_vdot([x1, x2], [-x2, x1 + (x1**2 - 1) * x2]),
                              {x1: (-sympy.Rational(4, 5), sympy.Rational(4, 5)),
                               x2: (-sympy.Rational(4, 5), sympy.Rational(4, 5))}, sympy.Rational(1, 100), "proved"))
    claims += polynomial_claims()
    m = planar_two_link().with_values(PLANAR_TWO_LINK_PLANTS["nominal"])
    claims.append(MatrixClaim("rigid R5: 40·I + ∂τg/∂q ⪰ I", sympy.eye(2) * 40 + m.gravity_jacobian,
                              {q: (0, 2 * sympy.pi) for q in m.q}, 1, "proved"))
    return claims
