"""Paper 002's O20: the sign of Ḣ along the loop, in each reading of ṗ (the quadratic part of Ḣ in the
tracking and observer errors, its sign along an exact rational direction, and the n-link witness behind it).

``hdot_sign`` returns ``check(ctx) -> Result``, reading the context as the other factories in
``theorem_checks`` do.
"""

from __future__ import annotations

from fractions import Fraction

import mpmath
import numpy as np
import sympy

from lyapcert.certify.implicit import enclose_along
from lyapcert.certify.pointwise import rigorous_enclosure
from lyapcert.core.affinity import shared_memo
from lyapcert.exact.derivatives import hessian
from lyapcert.exact.rational import positive_definite_certificate
from lyapcert.core.results import Result, Verdict

__all__ = ["hdot_sign", "inertia_range", "one_dof_quadratic"]


def _rational(x, max_denominator=10**6):
    return Fraction(float(x)).limit_denominator(max_denominator)


def _point_dict(symbols, values):
    return {str(s): str(sympy.Rational(v.numerator, v.denominator)) for s, v in zip(symbols, values)}


# -- O20 ------------------------------------------------------------------------------------
@shared_memo(maxsize=None)
def one_dof_quadratic(o):
    """Ḣ = ζᵀSζ and ζ̇ = Aζ for a 1-DOF reduction, ζ = (E, Ė, q̃̇, Ed) (O20 and O33 share it)."""
    zeta = list(o.error_vector)
    Hdot = sympy.expand(o.along_loop(o.Hdot_along_loop()))  # the reduction's mass is the constant m
    S = (hessian(Hdot, zeta) / 2).applyfunc(sympy.cancel)
    A = o.along_loop(o.error_rates()).jacobian(zeta).applyfunc(sympy.cancel)
    return S, A


def inertia_range(ctx):
    inertia = ctx.result("O1").value
    return inertia["Mm"].lo, inertia["MM"].hi


def hdot_sign(reading: str, get_loop, get_one_dof, get_trajectory, get_radius):
    """O20: Ḣ ≤ 0 on {‖y‖ < r̄}: (a) 1-DOF LTI reduction, S(m) ⪯ 0 for m ∈ [Mm, MM];
    (b) n-link: the quadratic part of Ḣ at y = 0 along the trajectory, its top eigenvector
    scaled into B and Ḣ re-evaluated there with rigorous 50-digit intervals."""

    def check(ctx) -> Result:
        parts, witness = {}, None
        lo, hi = inertia_range(ctx)
        for i, reduced in enumerate(get_one_dof(ctx)):
            S, _ = one_dof_quadratic(reduced)
            m = reduced.Mn[0, 0]
            part = {"m_range": [str(lo), str(hi)], "found": None}
            for value in (lo, hi, (lo + hi) / 2):
                Sm = S.subs(m, sympy.Rational(value.numerator, value.denominator))
                holds, cert = positive_definite_certificate(-Sm, 0, label=f"−S(m = {float(value):.6g})")
                if not holds and Fraction(cert["value"]) < 0:
                    x = [Fraction(v) for v in cert["x"]]
                    hdot = -Fraction(cert["value"])
                    part["found"] = {"m": str(value), "zeta (E, Ė, q̃̇, Ed)": [str(v) for v in x], "Hdot": str(hdot)}
                    if witness is None:
                        witness = {"system": f"1-DOF reduction, gains of joint {i + 1}", "m": str(value),
                                   "zeta (E, Ė, q̃̇, Ed)": [str(v) for v in x], "Hdot (exact)": str(hdot)}
                    break
            parts[f"1-DOF joint {i + 1}"] = part
        o = get_loop(ctx)
        n2 = _n_link_witness(ctx, o, get_trajectory(ctx), get_radius(ctx))
        parts["n-link"] = n2
        if n2.get("witness"):
            witness = n2["witness"]
        if witness is not None:
            where = (f"n-link state with ‖y‖ = {n2['y_norm']:.3g}, Ḣ re-evaluated with 50-digit intervals"
                     if n2.get("witness") else "1-DOF reduction, exact rational state")
            # the region report (``roa --proof vobcde``): no level is certified, and H's level at the n-link
            # witness is an upper end of any that could be
            readings = [f"{name}: Ḣ = ζᵀS(m)ζ > 0 along an exact rational direction at m = "
                        f"{float(Fraction(part['found']['m'])):.6g}, so Ḣ > 0 arbitrarily near 0: no level either"
                        for name, part in parts.items()
                        if name.startswith("1-DOF") and part.get("found")]
            region = {"level_lower": None, "level_upper": n2.get("level_upper"), "witness": witness,
                      "also": readings}
            return Result(Verdict.REFUTED, "EXACT (1-DOF LDLᵀ direction) + REGION (rigorous re-evaluation)",
                          f"({reading}) Ḣ > 0 inside B ({where}); the quadratic part of Ḣ at y = 0 is indefinite, so "
                          "Ḣ > 0 arbitrarily close to y = 0: the step (46)–(56) 'Ḣ ≤ 0 on B' is false, and no "
                          "sublevel set of H is a certified region",
                          witness=witness, details={"parts": parts, **region})
        return Result(Verdict.INCONCLUSIVE, "REGION",
                      f"({reading}) no state with Ḣ > 0 found; a cover over the {4 * o.n + 1}-dimensional region "
                      "is beyond the budget", details={"parts": parts})

    return check


#: the step of the central differences of ``_quadratic_part``: Ḣ is a polynomial of low degree in the errors (but
#: for trig terms in E), so the stencil's truncation error is far below what the direction needs
HESSIAN_STEP = 1e-4


def _quadratic_part(Hdot, implicit, errors, t):
    """t ↦ the Hessian of Ḣ in the errors at errors = 0, in floats, where Ḣ holds the unknowns s = (q̈, u) that solve
    M s = r (M, r along the trajectory): central differences of Ḣ, with s solved numerically at every stencil point,
    never M⁻¹. It only points the witness search; the witness itself is re-evaluated rigorously."""
    s, k, h = list(implicit.unknowns), len(errors), HESSIAN_STEP
    arguments = [t] + list(errors)
    value = sympy.lambdify(arguments + s, Hdot, modules="numpy", cse=True)
    system = sympy.lambdify(arguments, [implicit.matrix.tolist(), list(implicit.rhs)], modules="numpy", cse=True)
    eye = np.eye(k)
    stencil = [np.zeros(k)] + [h * sign * eye[a] for a in range(k) for sign in (1, -1)]
    pairs = [(a, b) for a in range(k) for b in range(a + 1, k)]
    stencil += [h * (sa * eye[a] + sb * eye[b]) for a, b in pairs for sa, sb in ((1, 1), (1, -1), (-1, 1), (-1, -1))]
    points = np.array(stencil)  # (m, k)

    def broadcast(entry, m):
        return np.broadcast_to(np.asarray(entry, dtype=float), (m,))

    def quadratic(t_value):
        m = len(points)
        columns = [np.full(m, t_value)] + [points[:, i] for i in range(k)]
        M_rows, r_rows = system(*columns)
        M = np.stack([np.stack([broadcast(e, m) for e in row], axis=-1) for row in M_rows], axis=-2)
        r = np.stack([broadcast(e, m) for e in r_rows], axis=-1)
        solved = np.linalg.solve(M, r[..., None])[..., 0]
        f = broadcast(value(*columns, *solved.T), m)
        hess = np.empty((k, k))
        for a in range(k):
            hess[a, a] = (f[1 + 2 * a] - 2 * f[0] + f[2 + 2 * a]) / h**2
        base = 1 + 2 * k
        for index, (a, b) in enumerate(pairs):
            pp, pm, mp, mm = f[base + 4 * index: base + 4 * index + 4]
            hess[a, b] = hess[b, a] = (pp - pm - mp + mm) / (4 * h**2)
        return hess

    return quadratic


def _n_link_witness(ctx, o, trajectory, rbar) -> dict:
    t = trajectory.time
    errors = list(o.e) + list(o.ed) + list(o.w) + list(o.eps)
    along = {**dict(zip(o.vd, trajectory.derivative(1))), **dict(zip(o.ad, trajectory.derivative(2))),
             **{qi: qdi - ei for qi, qdi, ei in zip(o.q, trajectory.derivative(0), o.e)}}
    # a state (t, E, Ė, q̃̇, Ed) of the loop tracking qd(t); Ḣ holds the unknowns q̈ and u, and so does the system
    # that defines them, both written along the trajectory
    Hdot = o.Hdot_along_loop().xreplace(along)
    implicit = o.implicit.substituted(along, tuple(errors) + (t,))
    quadratic = _quadratic_part(Hdot, implicit, errors, t)
    best = None
    for t_star in np.linspace(float(trajectory.start), float(trajectory.end), 11):
        Hq = quadratic(t_star)
        w, V = np.linalg.eigh((Hq + Hq.T) / 2)
        if best is None or w[-1] > best[0]:
            best = (w[-1], V[:, -1], t_star)
    top, vector, t_star = best
    out = {"max_eigenvalue_of_quadratic_part": float(top / 2), "at_t": float(t_star)}
    if top <= 0:
        return out
    # scale the direction into B (‖y‖ well below r̄) and re-evaluate the full Ḣ rigorously
    g, k = o.gains, o.n
    radius_target = min(1e-3, rbar / 10) if rbar and rbar > 0 else 1e-3
    phi = np.array(g.phi, dtype=float)
    y = np.concatenate([vector[k:2 * k], vector[2 * k:3 * k], vector[:k], phi @ vector[k:2 * k] - vector[3 * k:]])
    scale = radius_target / np.linalg.norm(y)
    point = [_rational(v * scale, 10**9) for v in vector] + [_rational(t_star, 1000)]
    symbols = errors + [t]
    lower, upper = enclose_along(Hdot, implicit, dict(zip(symbols, point)))
    ynorm = float(np.linalg.norm(y * scale))
    out.update({"y_norm": ynorm, "Hdot_enclosure": [mpmath.nstr(lower, 12), mpmath.nstr(upper, 12)]})
    if lower > 0:
        # the level of H there, for the region report: no sublevel set of H at or above it has Ḣ < 0 throughout
        _, h_upper = rigorous_enclosure(o.H.xreplace(along), symbols, point)  # H holds no unknowns
        level = float(h_upper)
        level = level if level >= h_upper else float(np.nextafter(level, np.inf))
        out["level_upper"] = level
        out["witness"] = {"system": "n-link closed loop (nominal model, constant d), q = qd(t) − E",
                          "t": str(point[-1]), "state": _point_dict(symbols[:-1], point[:-1]),
                          "norm_y": ynorm, "Hdot_lower_bound": mpmath.nstr(lower, 12),
                          "Hdot_upper_bound": mpmath.nstr(upper, 12), "H_upper_bound": level}  # rounded up
    return out
