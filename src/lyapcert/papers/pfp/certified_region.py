"""A certified sublevel set of V_c on M where V̇_c < 0: the rigorous counterpart of the sampled O22.

On M, V̇_c = yᵀG(ω, ε̂)y and V_c ≥ ½yᵀΠ(ε̂)y (``manifold_form``), y ∈ R^(12+r). So the 15-coordinate question
reduces to the six coordinates (ω, ε̂) that G and Π depend on:

1. **V̇_c < 0 on W × R⁹ \\ {0}**, W = {|ω_i| ≤ a_i, |ε̂_i| ≤ a_(3+i)}: every cell of a cover of W has G ≺ 0 for
   every member of its interval enclosure (``interval_matrix.certainly_negative_definite``: a congruence with
   (−G(centre))^(−1/2), which keeps definiteness, then a weighted Gershgorin test as sharp as Weyl's bound with
   the Perron bound of the radius). Cells that fail are halved along their widest scaled axis (branch and bound
   in 6, not 15, dimensions).
2. **The sublevel set stays inside W.** With Π(ε̂) ⪰ μΠ0 on W (Π0 = Π(0) exact, μ checked by the same
   preconditioned bound) and the face bound min{½yᵀΠ0y : y_i = a_i} = ½a_i²/(Π0⁻¹)_ii, V_c ≥ c on ∂W × R⁹ for
   c = ½μ·min_i a_i²/(Π0⁻¹)_ii. The component of {V_c < c} ∩ M through T∞ is then positively invariant, V_c > 0
   and V̇_c < 0 on it off T∞: a region of attraction relative to M.
3. The half-widths are a_i = s·√(Π0⁻¹)_ii (the bounding box of the ellipsoid ½yᵀΠ0y ≤ ½s²); s is doubled,
   then bisected to a 10% step, while μ exists and a cover closes within its budget.

An upper end comes from a witness: a state of M with V̇_c ≥ 0, found along rays and confirmed at 60 digits from
the sympy reconstruction F(z) (independent of the interval code), with η̃ > 0 so the controller's sign agrees.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import sympy

from lyapcert.certify import interval_matrix as im
from lyapcert.certify.interval import Interval, interval_constant
from lyapcert.exact.rational import positive_definite_certificate
from lyapcert.papers.pfp.lyapunov import sym_P
from lyapcert.papers.pfp.manifold_form import ManifoldForm
from lyapcert.papers.pfp.setting import cached_exact

__all__ = ["SublevelCertificate", "certify_sublevel", "exact_Pi0", "confirm_rate", "manifold_states",
           "physical_value_rate", "find_witness", "chart_metric"]


@dataclass
class SublevelCertificate:
    status: str  # "proved", or why no level could be certified
    level: Fraction | None = None  # V_c < level on M is certified
    scale: float = 0.0  # s
    half_widths: list = field(default_factory=list)  # a_i for (ω, ε̂)
    mu: Fraction | None = None
    cells: int = 0
    inner_ball_radius: float = 0.0  # a Euclidean ball of y inside {V_c < level}
    level_upper: float | None = None  # a witness's V_c (V̇_c ≥ 0 there)
    witness: dict | None = None
    attempts: list = field(default_factory=list)
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {"status": self.status, "level_lower": None if self.level is None else float(self.level),
                "level_lower_exact": None if self.level is None else str(self.level), "scale": self.scale,
                "half_widths (ω; ε̂)": self.half_widths, "mu": None if self.mu is None else float(self.mu),
                "cells": self.cells,
                "inner_ball_radius": self.inner_ball_radius, "level_upper": self.level_upper,
                "relative_width": (None if self.level_upper is None or not self.level else
                                   (self.level_upper - float(self.level)) / self.level_upper),
                "witness": self.witness, "attempts": self.attempts, "seconds": round(self.seconds, 3)}


@functools.lru_cache(maxsize=16)
def exact_Pi0(form: ManifoldForm) -> sympy.Matrix:
    """Π(0) = B0ᵀP(D∞)B0, exact (once per form: the level search, the chart metric and the runs all use it)."""
    B0 = cached_exact(form.loop)["B0"]
    return B0.T * sym_P(form.loop, form.params) * B0


def _inverse_diagonal(Pi0: sympy.Matrix, indices) -> list:
    from sympy.polys.matrices import DomainMatrix

    inverse = DomainMatrix.from_Matrix(Pi0).to_field().inv().to_Matrix()
    return [Fraction(int(inverse[i, i].p), int(inverse[i, i].q)) for i in indices]


def _negative_cover(form: ManifoldForm, half: np.ndarray, max_cells: int):
    """Cover W = [−half, half] (ω, ε̂) by cells on which every member of G's enclosure is negative definite.
    Returns (proved, cells examined)."""
    open_cells = [(-half, half)]
    examined = 0
    while open_cells:
        batch, open_cells = open_cells[:512], open_cells[512:]
        lo = np.array([c[0] for c in batch])
        hi = np.array([c[1] for c in batch])
        examined += len(batch)
        if examined > max_cells:
            return False, examined
        negative = im.certainly_negative_definite(form.enclose(lo, hi)["G"])
        for k in range(len(batch)):
            if negative[k]:
                continue
            width = (hi[k] - lo[k]) / half
            axis = int(np.argmax(width))
            if width[axis] < 1e-3:
                return False, examined
            cut = 0.5 * (lo[k][axis] + hi[k][axis])
            left_hi, right_lo = hi[k].copy(), lo[k].copy()
            left_hi[axis], right_lo[axis] = cut, cut
            open_cells += [(lo[k], left_hi), (right_lo, hi[k])]
    return True, examined


def _mu(form: ManifoldForm, half: np.ndarray, Pi0: sympy.Matrix) -> Fraction | None:
    """μ > 0 with Π(ε̂) ⪰ μΠ0 on W (μΠ0 − Π ⪯ 0 for every member of Π's enclosure), or None."""
    Pi = form.enclose(-half[None], half[None])["Pi"]
    P0 = im.constant_matrix(Pi0.tolist())
    T = np.linalg.inv(np.linalg.cholesky(np.array(Pi0.tolist(), float)).T)
    scaled = im.matmul(im.matmul(Interval(T.T, T.T), Pi), Interval(T, T))
    estimate = float(np.linalg.eigvalsh(0.5 * (scaled.lo + scaled.hi))[0, 0])
    for shrink in (0.99, 0.97, 0.93, 0.85, 0.7, 0.5):
        mu = Fraction(estimate * shrink).limit_denominator(10**9)
        if mu <= 0:
            return None
        if im.certainly_negative_definite(P0 * interval_constant(mu) - Pi)[0]:
            return mu
    return None


def _upper_lambda(form: ManifoldForm, half: np.ndarray) -> tuple:
    """(λmax bound of Π on W, bound of c(η̂ − 1)² on W): V_c ≤ ½λ|y|² + that on W × R⁹."""
    enclosed = form.enclose(-half[None], half[None])
    Pi = enclosed["Pi"]
    return float(im.lambda_max_upper(Interval(Pi.lo[0], Pi.hi[0])).upper), float(enclosed["eta_term"].hi[0])


def _round_down(value: Fraction, digits: int = 15) -> Fraction:
    """A short rational ≤ value (the certified level is reported to 15 significant digits, never above)."""
    if value <= 0:
        return value
    exponent = math.floor(math.log10(value)) - digits + 1
    unit = Fraction(10) ** exponent
    return math.floor(value / unit) * unit


@dataclass
class _Attempt:
    scale: float
    half: np.ndarray
    cells: int
    level: Fraction | None = None
    mu: Fraction | None = None
    reason: str = ""

    def to_dict(self) -> dict:
        return {"scale": self.scale, "cells": self.cells, "level": None if self.level is None else float(self.level),
                "reason": self.reason or "certified"}


def _attempt(form: ManifoldForm, scale: float, diag_inv, Pi0, max_cells: int) -> _Attempt:
    half = scale * np.sqrt(np.array([float(d) for d in diag_inv]))
    if float(np.sum(half[3:] ** 2)) >= 0.99:
        return _Attempt(scale, half, 0, reason="the ε̂ box reaches the chart's edge")
    if form.enclose(-half[None], half[None])["eta_tilde"].lo[0] <= 0:
        return _Attempt(scale, half, 0, reason="η̃ may vanish on W (the controller's sign could flip)")
    mu = _mu(form, half, Pi0)  # one enclosure: before the cover, which costs thousands
    if mu is None:
        return _Attempt(scale, half, 0, reason="no μ > 0 with Π ⪰ μΠ0 on W")
    ok, cells = _negative_cover(form, half, max_cells)
    if not ok:
        return _Attempt(scale, half, cells, reason="the cover of W ran out of cells")
    faces = min(Fraction(float(a)) ** 2 / d for a, d in zip(half, diag_inv))
    return _Attempt(scale, half, cells, _round_down(mu * faces / 2), mu)


def certify_sublevel(form: ManifoldForm, *, max_cells: int = 10000, relative_step: float = 0.1, progress=None,
                     witness_directions: int = 400, seed: int = 0) -> SublevelCertificate:
    """The largest level found by growing s (doubling, then bisection to ``relative_step``), with its evidence."""
    started = time.perf_counter()
    Pi0 = exact_Pi0(form)
    positive, _ = positive_definite_certificate(Pi0.tolist())
    out = SublevelCertificate("no level certified")
    if not positive:
        out.status = "Π0 = B0ᵀP_cB0 is not positive definite"
        return out
    diag_inv = _inverse_diagonal(Pi0, ManifoldForm.SHAPE_COORDINATES)
    best, failed, scale = None, None, 1e-3
    while True:
        attempt = _attempt(form, scale, diag_inv, Pi0, max_cells)
        out.attempts.append(attempt.to_dict())
        out.cells += attempt.cells
        if progress:
            progress(f"region on M: s = {scale:.4g}, {attempt.cells} cells: {attempt.reason or 'certified'}")
        if attempt.level is not None:
            best = attempt
        else:
            failed = scale
        if best is None:
            scale /= 4
            if scale < 1e-7:
                break
        elif failed is None:
            scale *= 2
        elif failed - best.scale <= relative_step * failed:
            break
        else:
            scale = 0.5 * (best.scale + failed)
    if best is not None:
        out.status, out.level, out.mu, out.scale = "proved", best.level, best.mu, best.scale
        out.half_widths = best.half.tolist()
        lam, eta_term = _upper_lambda(form, best.half)
        room = float(best.level) - eta_term
        radius = float(np.sqrt(2 * room / lam)) if room > 0 else 0.0
        out.inner_ball_radius = min(radius, float(np.min(best.half))) * (1 - 1e-9)
    out.witness, out.level_upper = find_witness(form, witness_directions, seed)
    out.seconds = time.perf_counter() - started
    return out


# --------------------------------------------------------------------------- states of M and a witness


def manifold_states(loop, Y: np.ndarray) -> np.ndarray:
    """Physical states X = (q, p, ν, I_w) of points y of M's chart (spec §3.6, as O22 samples them)."""
    U = np.array(cached_exact(loop)["U"].tolist(), float)
    from lyapcert.models.quaternion import qmul

    eps = Y[:, 6:9]
    eta = np.sqrt(1 - np.sum(eps ** 2, 1))
    q = qmul(np.concatenate([eta[:, None], eps], 1), np.array([float(v) for v in loop.q_inf]))
    p = np.array([float(v) for v in loop.p_inf]) - Y[:, 9:12]
    I_w = Y[:, 12:] @ U.T - loop.offset(eta)
    return np.concatenate([q, p, Y[:, 0:6], I_w], 1)


def physical_value_rate(form: ManifoldForm, Y):
    from lyapcert.papers.pfp.lyapunov import lyapunov_rate, lyapunov_value

    loop = form.loop
    X = manifold_states(loop, Y)
    z, eta, R = loop.z_of(X)
    z_dot, eta_dot = loop.physical_zdot(X)
    return lyapunov_value(loop, form.params, z, eta, R), lyapunov_rate(loop, form.params, z, eta, R, z_dot, eta_dot)


def chart_metric(form: ManifoldForm) -> np.ndarray:
    """T with ½yᵀΠ0y = ½|u|² for y = Tu: rays and starts drawn in u are spread evenly over V_c's levels near T∞."""
    return np.linalg.inv(np.linalg.cholesky(np.array(exact_Pi0(form).tolist(), float)).T)


def find_witness(form: ManifoldForm, directions: int, seed: int):
    """The state of lowest V_c with V̇_c ≥ 0 found along rays of M's chart, confirmed at 60 digits; (witness, V).

    A hit counts only where V_c has not exceeded its value there at any earlier sample of the same ray, so the
    sampled segment from T∞ lies in {V_c ≤ V_c(hit)} and the hit bounds the level of the component through T∞
    (the segment's samples are evidence of that, not a proof; the level's lower end never rests on it)."""
    T = chart_metric(form)
    rng = np.random.default_rng(seed)
    G0 = form.enclose(np.zeros((1, 6)), np.zeros((1, 6)))["G"]
    # first the directions where V̇_c's quadratic part is largest (±), then random ones
    top = np.linalg.eigh(T.T @ (0.5 * (G0.lo + G0.hi))[0] @ T)[1][:, ::-1][:, :3].T
    u = np.vstack([top, -top, rng.normal(size=(directions, form.dimension))]) if directions else top[:0]
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    highest = np.zeros(len(u))
    best = None
    for t in np.geomspace(1e-2, 1e2, 240):
        Y = (t * u) @ T.T
        inside = np.sum(Y[:, 6:9] ** 2, 1) < 0.98
        if not inside.any():
            break
        V, Vdot = physical_value_rate(form, np.where(inside[:, None], Y, 0.0))
        hit = inside & (Vdot >= 0) & (V >= highest)
        highest = np.maximum(highest, np.where(inside, V, highest))
        if hit.any():
            k = int(np.argmin(np.where(hit, V, np.inf)))
            if best is None or V[k] < best[1]:
                best = (Y[k], float(V[k]))
            u, highest = u[~hit], highest[~hit]  # keep searching the other rays for a lower hit
            if not len(u):
                break
    if best is None:
        return None, None
    confirmed = confirm_rate(form, best[0])
    if confirmed is None:
        return None, None
    return confirmed, confirmed["V_c (60 digits)"]


def confirm_rate(form: ManifoldForm, y) -> dict | None:
    """V_c and V̇_c at y from the sympy reconstruction at 60 digits, when V̇_c ≥ 0 and η̃ > 0 there."""
    values = rate_at(form, y)
    if not (values["Vdot"] >= 0 and values["eta_tilde"] > 0):
        return None
    return values["report"]


def rate_at(form: ManifoldForm, y) -> dict:
    """V and V̇ of the form's certificate at the point y of M's chart (read as rationals of denominator at most
    10¹²), from the sympy reconstruction ż = F(z)z at 60 digits, never from the compiled evaluator, with the
    controller's η̃ there: where η̃ > 0 the controller's `shortest` quaternion is the product one, and the
    reconstruction is the physical loop (pfp-model O3). Returns {"V", "Vdot", "eta_tilde"} (60-digit sympy Floats),
    the rational "point" and its "report"."""
    loop, params = form.loop, form.params
    digits = 60
    y = [sympy.Rational(Fraction(float(v)).limit_denominator(10**12)) for v in y]
    eps = y[6:9]
    # 80 digits from here on: the reconstruction's products stay numeric, and 60 of them are reported
    eta = sympy.Float(sympy.sqrt(1 - sum(e ** 2 for e in eps)).evalf(80), 80)
    U = cached_exact(loop)["U"]
    s = U * sympy.Matrix(y[12:])
    from lyapcert.models.quaternion import sym_qmul, sym_rotation

    q = sym_qmul([eta, *eps], [sympy.Rational(v) for v in loop.q_inf])
    R = sym_rotation(q)
    p = sympy.Matrix([sympy.Rational(v) for v in loop.p_inf]) - sympy.Matrix(y[9:12])
    w_tilde = sympy.Matrix([sympy.Rational(v) for v in loop.w_d]) - loop.env.sym_wrench(R, p)
    z = sympy.Matrix([*y[0:9], *y[9:12], *s, *w_tilde])
    F, D, _ = loop.sym_F(list(z), eta)
    P = sym_P(loop, params, D)
    omega = sympy.Matrix(y[0:3])
    Js = D[0:3, 0:3]
    Ddot = sympy.zeros(6, 6)
    from lyapcert.models.quaternion import sym_skew

    Ddot[0:3, 0:3] = sym_skew(omega) * Js - Js * sym_skew(omega)
    Pdot = sym_P(loop, params, Ddot) - sym_P(loop, params, sympy.zeros(6, 6))
    c = 2 * sympy.Rational(loop.gains.k_PR) + sympy.Rational(params.beta) * sympy.Rational(loop.gains.k_DR)
    eta_dot = -(sympy.Matrix(eps).T * omega)[0, 0] / 2
    V = (z.T * P * z)[0, 0] / 2 + c * (eta - 1) ** 2
    Vdot = (z.T * P * F * z)[0, 0] + (z.T * Pdot * z)[0, 0] / 2 + 2 * c * (eta - 1) * eta_dot
    eta_tilde = eta * sympy.Rational(loop.q_tilde_inf[0]) - sum(e * sympy.Rational(v) for e, v in
                                                                zip(eps, loop.q_tilde_inf[1:]))
    V_n, Vdot_n, eta_tilde_n = (sympy.N(v, digits) for v in (V, Vdot, eta_tilde))
    names = ["ω1", "ω2", "ω3", "v1", "v2", "v3", "ε̂1", "ε̂2", "ε̂3", "p̂1", "p̂2", "p̂3"] + [
        f"s_r{i + 1}" for i in range(len(y) - 12)]
    report = {"y": dict(zip(names, [float(v) for v in y])), "V_c (60 digits)": float(V_n),
              "V̇_c (60 digits)": float(Vdot_n), "V̇_c (60 digits, text)": str(Vdot_n), "η̃": float(eta_tilde_n)}
    return {"V": V_n, "Vdot": Vdot_n, "eta_tilde": eta_tilde_n, "point": y, "report": report}
