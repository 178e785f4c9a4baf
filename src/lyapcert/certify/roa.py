"""A certified region of attraction: the largest level c of V for which V̇ < 0 on the sublevel set around x*.

Coordinates are shifted so that x* = 0: W(z) = V(x* + z) − V(x*) and D(z) = ∇V·f at x* + z. For a level c
and a box B = {‖z‖∞ ≤ R}, the claim is proved when

* W > c on the faces of B (so the connected component K_c of {W ≤ c} that holds 0 lies inside B), and
* every cell of a cover of B is decided: W > c on it, or D < 0 on it, or D − μ(W − c) < 0 on it for some
  μ ≥ 0 (where W ≤ c this gives D < 0; μ is picked per cell, any choice is sound), or it lies in the
  neighbourhood of 0 where the Taylor certificate (lyapcert.certify.local) gives D < 0 away from 0.

K_c is then compact and forward invariant, 0 is its only point with V̇ = 0, and every run started in it
converges to x*. The multiplier term is what lets a level just below the supremum be proved: where the
level set touches {V̇ = 0}, D alone has no sign on a cell but D − μ(W − c) is negative by μ·(c* − c).

The upper end is a witness ẑ with D(ẑ) ≥ 0, confirmed by 50-digit interval arithmetic at the exact
rational point, found by minimising W on {D ≥ 0} and polishing the Lagrange conditions by Newton's method.
The segment from 0 to ẑ lies in {W ≤ c_hi}, c_hi being a certified upper bound of W on that segment, so
ẑ ∈ K_{c_hi} and no level from c_hi on is provable. Levels are those of V − V(x*) throughout.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from fractions import Fraction

import mpmath
import numpy as np
import sympy
from scipy import optimize

from lyapcert.certify.bernstein import (bernstein_form, children_per_cell, past_coefficient_budget, polynomial_degrees,
                                       split_cells)
from lyapcert.certify.interval import Interval, compile_float, compile_interval
from lyapcert.certify.local import local_negativity
from lyapcert.certify.pointwise import confirms, rigorous_enclosure
from lyapcert.certify.region import Box, ClaimedRegion, bisect_until_decided, enclose_max
from lyapcert.core.errors import InputError
from lyapcert.core.expression_reader import as_sympy
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances

__all__ = ["RoaBracket", "roa_bracket"]

#: the witness search looks in the boxes ‖z‖∞ <= 2^k for k up to this
_SEARCH_OCTAVES = 10
_SEARCH_SAMPLES = 4096


@dataclass
class RoaBracket:
    """c_lo <= c* <= c_hi for the levels of V − V(x*); see the module docstring for what each end rests on."""

    level_lower: float | None  # proved (None: no level could be proved)
    level_upper: float | None  # witnessed (None: no witness found)
    relative_width: float | None
    status: str  # "met", "budget" (requested width not reached), "no witness", "no local certificate"
    reason: str
    witness: dict | None  # name -> value of x̂ (float of the exact rational point used)
    witness_values: dict | None  # V(x̂) − V(x*) and V̇(x̂), 50-digit enclosures as text
    domain_half_width: float | None  # B = {‖x − x*‖∞ <= R}, with V − V(x*) > c_lo on its faces
    inner_ball_radius: float | None  # a Euclidean ball about x* inside the certified set (certified)
    local: dict | None
    attempts: list = field(default_factory=list)  # every level tried: level, outcome, cells, seconds
    monte_carlo: dict | None = None
    seconds: float = 0.0
    model: object = field(default=None, repr=False, compare=False)  # the shifted W, D (for figures; not saved)
    runs: object = field(default=None, repr=False, compare=False)  # simulated starts and outcomes (not saved)

    def to_dict(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k not in ("model", "runs")}


class _Shifted:
    """W, D and their compiled forms in the shifted coordinates."""

    def __init__(self, f, V, symbols, at):
        self.symbols, self.at = list(symbols), list(at)
        shift = {s: s + a for s, a in zip(self.symbols, at)}
        origin = {s: a for s, a in zip(self.symbols, at)}
        self.V_at = V.subs(origin)
        self.W = V.xreplace(shift) - self.V_at
        Vdot = sum(sympy.diff(V, s) * fi for s, fi in zip(self.symbols, f))
        self.D = Vdot.xreplace(shift)
        self.f = [fi.xreplace(shift) for fi in f]
        self.gradW = [sympy.diff(self.W, s) for s in self.symbols]
        self.gradD = [sympy.diff(self.D, s) for s in self.symbols]
        self.interval = compile_interval([self.W, self.D] + self.gradW + self.gradD, self.symbols)
        self.at_centre = compile_interval([self.W, self.D], self.symbols)
        self.float_WD = compile_float([self.W, self.D], self.symbols)
        self.float_grads = compile_float(self.gradW + self.gradD, self.symbols)
        self.float_f = compile_float(self.f, self.symbols)
        self.lagrange = None  # compiled on first use (_lagrange_system)
        # polynomial W and D (rational coefficients) are covered by their Bernstein forms, in one shared basis
        degrees = [polynomial_degrees(e, tuple(self.symbols)) for e in (self.W, self.D)]
        self.degrees = None if None in degrees else tuple(max(a, b) for a, b in zip(*degrees))
        self._W_interval = None  # W and ∇W alone, compiled on first use (W_enclosure)

    def W_enclosure(self, lo, hi):
        """W on each cell (natural ∩ centred forms), without D and the multiplier form."""
        if self._W_interval is None:
            self._W_interval = (compile_interval([self.W] + self.gradW, self.symbols), compile_interval(self.W, self.symbols))
        program, at_point = self._W_interval
        out = program(*[Interval(lo[:, i], hi[:, i]) for i in range(self.n)])
        mid = 0.5 * (lo + hi)
        return out[0].intersect(_centred(at_point(*[Interval(mid[:, i]) for i in range(self.n)]), out[1:], lo, hi, mid))

    def bernstein(self, R: float):
        """The Bernstein coefficients of W and D on ‖z‖∞ <= R, stacked: (lo/hi, 1 cell, W/D, d1 + 1, …)."""
        root_lo, root_hi = np.full(self.n, -float(R)), np.full(self.n, float(R))
        forms = [bernstein_form(e, tuple(self.symbols), root_lo, root_hi, self.degrees) for e in (self.W, self.D)]
        return np.stack([f.coefficients for f in forms], axis=1)[:, None]

    @property
    def n(self):
        return len(self.symbols)

    def values(self, points):
        with np.errstate(all="ignore"):
            W, D = self.float_WD(*points.T)
        shape = (points.shape[0],)
        return np.broadcast_to(np.asarray(W, float), shape), np.broadcast_to(np.asarray(D, float), shape)


def _centred(value_mid, grads, lo, hi, mid):
    total = value_mid
    for i, g in enumerate(grads):
        total = total + g * Interval(lo[:, i] - mid[:, i], hi[:, i] - mid[:, i])
    return total


def _cell_enclosures(model: _Shifted, lo, hi, level):
    """W, D and the best multiplier form D − μ(W − c) on each cell (natural ∩ centred forms)."""
    n = model.n
    cells = [Interval(lo[:, i], hi[:, i]) for i in range(n)]
    mid = 0.5 * (lo + hi)
    out = model.interval(*cells)
    W_nat, D_nat, gW, gD = out[0], out[1], out[2:2 + n], out[2 + n:]
    W_mid, D_mid = model.at_centre(*[Interval(mid[:, i]) for i in range(n)])
    W = W_nat.intersect(_centred(W_mid, gW, lo, hi, mid))
    D = D_nat.intersect(_centred(D_mid, gD, lo, hi, mid))
    # μ from the gradients at the centre: the Lagrange multiplier where the level set touches V̇ = 0
    gW_mid = np.stack([g.mid for g in gW], axis=1)
    gD_mid = np.stack([g.mid for g in gD], axis=1)
    with np.errstate(all="ignore"):
        mu = np.einsum("ij,ij->i", gD_mid, gW_mid) / np.einsum("ij,ij->i", gW_mid, gW_mid)
    mu = np.where(np.isfinite(mu) & (mu > 0), mu, 0.0)
    mu_iv = Interval(mu)
    h_mid = D_mid - mu_iv * (W_mid - level)
    h_grads = [gd - mu_iv * gw for gd, gw in zip(gD, gW)]
    h = (D_nat - mu_iv * (W_nat - level)).intersect(_centred(h_mid, h_grads, lo, hi, mid))
    sensitivity = np.stack([np.maximum(np.abs(g.lo), np.abs(g.hi)) for g in h_grads], axis=1)
    return W, D, h, sensitivity


@dataclass
class _LevelOutcome:
    status: str  # "proved", "refuted", "inconclusive", "domain"
    cells: int
    seconds: float
    witness: np.ndarray | None = None
    reason: str = ""
    method: str = "interval"  # the cover of the sublevel set: "bernstein" (polynomial W and D) or "interval"


def _cover(decide, lo0, hi0, max_cells, choose_axis):
    """Bisect cells until ``decide`` settles them all; (status, cells, the refuting cell's midpoint or None)."""
    status, cells, _, payload = bisect_until_decided(decide, lo0, hi0, max_cells, choose_axis)
    return status, cells, 0.5 * (payload[0] + payload[1]) if status == "refuted" else None


def _faces_exceed(model: _Shifted, level: float, R: float, max_cells: int):
    """W > level on every face of the box ‖z‖∞ <= R ("proved": K_level lies inside it)? "refuted" when a face
    cell lies in {W <= level}, "inconclusive" when the budget ends first."""
    n = model.n
    cells = 0
    for axis in range(n):
        for side in (-R, R):
            lo, hi = np.full(n, -R), np.full(n, R)
            lo[axis] = hi[axis] = side

            def decide(lo_c, hi_c):
                W = model.W_enclosure(lo_c, hi_c)
                done = W.lo > level
                return done, (int(np.argmax(W.hi <= level)) if (W.hi <= level).any() else None)

            status, used, _ = _cover(decide, lo, hi, max_cells, lambda l, h: np.argmax(h - l, axis=1))
            cells += used
            if status != "proved":
                return status, cells  # "refuted": a face cell lies in {W <= level}; "inconclusive": budget
    return "proved", cells


def _confirmed_witness(model: _Shifted, point, level=None) -> bool:
    """D(point) >= 0 (and W(point) <= level when given), by 50-digit interval arithmetic at the rational point."""
    if not confirms(model.D, model.symbols, point, 0, at_least=True):
        return False
    return level is None or confirms(model.W, model.symbols, point, level, at_least=False)


def prove_level(model: _Shifted, level: float, R: float, local_radius: float, max_cells: int) -> _LevelOutcome:
    """V̇ < 0 on K_level minus x*, with K_level inside ‖z‖∞ <= R."""
    started = time.perf_counter()
    faces, cells = _faces_exceed(model, level, R, max_cells)
    if faces == "inconclusive":  # a larger box would not help
        return _LevelOutcome("inconclusive", cells, time.perf_counter() - started,
                             reason=f"cell budget on the faces of ‖x − x*‖∞ <= {R:g}")
    if faces != "proved":
        return _LevelOutcome("domain", cells, time.perf_counter() - started,
                             reason=f"V − V(x*) <= {level:.6g} somewhere on the faces of ‖x − x*‖∞ <= {R:g}")

    if model.degrees is not None:
        status, used, info = _bernstein_level_cover(model, level, R, local_radius, max_cells - cells)
        return _level_outcome(model, level, status, cells + used, info, started, "bernstein")

    def decide(lo, hi):
        W, D, h, sensitivity = _cell_enclosures(model, lo, hi, level)
        done = (W.lo > level) | (D.hi < 0) | (h.hi < 0)
        if local_radius > 0:
            done |= np.all(np.maximum(np.abs(lo), np.abs(hi)) <= local_radius, axis=1)
        bad = (W.hi <= level) & (D.lo >= 0) & ~done
        return done, (int(np.argmax(bad)) if bad.any() else None), sensitivity

    status, used, info = _cover(decide, np.full(model.n, -R), np.full(model.n, R), max_cells, None)
    return _level_outcome(model, level, status, cells + used, info, started)


def _level_outcome(model: _Shifted, level: float, status: str, cells: int, info, started: float,
                   method: str = "interval") -> _LevelOutcome:
    seconds = time.perf_counter() - started
    if status == "refuted":
        if _confirmed_witness(model, info, level):
            return _LevelOutcome("refuted", cells, seconds, witness=info, method=method)
        return _LevelOutcome("inconclusive", cells, seconds, reason="a cell with V̇ >= 0 was not confirmed at its centre",
                             method=method)
    return _LevelOutcome(status, cells, seconds, reason="" if status == "proved" else "cell budget", method=method)


def _bernstein_level_cover(model: _Shifted, level: float, R: float, local_radius: float, max_cells: int):
    """The cover of prove_level on Bernstein coefficients, for polynomial W and D: a cell is decided when all of W's
    coefficients exceed the level, or all of D's are negative, or all of D − μ(W − c)'s are (the coefficients of
    a linear combination are that combination of the coefficients, in the shared basis), or it lies in the local
    certificate's neighbourhood. (status, cells, the refuting cell's midpoint or None), as _cover."""
    n = model.n
    coefficients = model.bernstein(R)
    cell_lo, cell_hi = np.full((1, n), -float(R)), np.full((1, n), float(R))
    scale = np.finfo(float).eps * float(R)
    local = ClaimedRegion(local_radius)
    cells = depth = 0
    down, up = (lambda x: np.nextafter(x, -np.inf)), (lambda x: np.nextafter(x, np.inf))
    while coefficients.shape[1]:
        count = coefficients.shape[1]
        cells += count
        flat = coefficients.reshape(2, count, 2, -1)
        W_lo, W_hi = flat[0, :, 0].min(axis=1), flat[1, :, 0].max(axis=1)
        D_lo, D_hi = flat[0, :, 1].min(axis=1), flat[1, :, 1].max(axis=1)
        mid = 0.5 * (cell_lo + cell_hi)
        with np.errstate(all="ignore"):
            grads = [np.broadcast_to(np.asarray(g, float), (count,)) for g in model.float_grads(*mid.T)]
            gW, gD = np.stack(grads[:n], axis=1), np.stack(grads[n:], axis=1)
            mu = np.einsum("ij,ij->i", gD, gW) / np.einsum("ij,ij->i", gW, gW)
        mu = np.where(np.isfinite(mu) & (mu > 0), mu, 0.0)[:, None]
        # D − μ(W − c) <= D_hi − μ·(W_lo − c), each operation rounded outward (μ >= 0)
        h_hi = up(flat[1, :, 1] - down(mu * down(flat[0, :, 0] - level))).max(axis=1)
        done = (W_lo > level) | (D_hi < 0) | (h_hi < 0)
        # the float bounds may lie inside the exact cell's by (depth + 1)·n half-ulps
        done |= local.settled(cell_lo, cell_hi, pad=(depth + 1) * n * scale)
        bad = (W_hi <= level) & (D_lo >= 0) & ~done
        if bad.any():
            i = int(np.argmax(bad))
            return "refuted", cells, 0.5 * (cell_lo[i] + cell_hi[i])
        keep = ~done
        coefficients, cell_lo, cell_hi = coefficients[:, keep], cell_lo[keep], cell_hi[keep]
        if not coefficients.shape[1]:
            break
        following = cells + children_per_cell(n) * coefficients.shape[1]
        if following > max_cells or past_coefficient_budget(following, coefficients):
            return "inconclusive", cells, None
        coefficients, cell_lo, cell_hi = split_cells(coefficients, cell_lo, cell_hi, model.degrees,
                                                     steering=coefficients[:, :, 1])
        depth += 1
    return "proved", cells, None


# ----------------------------------------------------------------------------------------------- the witness


def _candidates(model: _Shifted, local_radius: float, seed: int):
    """Sampled points with D >= 0 outside the local neighbourhood, lowest W first, from the first box
    ‖z‖∞ <= 2^k that has any (and the next one, which may hold lower levels)."""
    rng = np.random.default_rng(seed)
    found = []
    first = None
    for k in range(-4, _SEARCH_OCTAVES + 1):
        R = 2.0 ** k
        if R <= local_radius:
            continue
        points = R * (2 * rng.random((_SEARCH_SAMPLES, model.n)) - 1)
        W, D = model.values(points)
        keep = (D >= 0) & np.isfinite(W) & (np.max(np.abs(points), axis=1) > local_radius)
        if keep.any():
            found.append((W[keep], points[keep]))
            first = k if first is None else first
            if k >= first + 1:
                break
    if not found:
        return np.zeros((0, model.n))
    W = np.concatenate([w for w, _ in found])
    points = np.vstack([p for _, p in found])
    return points[np.argsort(W)[:12]]


def _minimise_level(model: _Shifted, start):
    """A local minimiser of W subject to D >= 0 (SLSQP), or None."""
    def fun(z):
        return float(model.values(z[None, :])[0][0])

    def constraint(z):
        return float(model.values(z[None, :])[1][0])

    def jac_fun(z):
        return np.array(model.float_grads(*z)[:model.n], float)

    def jac_con(z):
        return np.array(model.float_grads(*z)[model.n:], float)

    with np.errstate(all="ignore"):
        result = optimize.minimize(fun, start, jac=jac_fun, method="SLSQP",
                                   constraints=[{"type": "ineq", "fun": constraint, "jac": jac_con}],
                                   options={"ftol": 1e-15, "maxiter": 200})
    z = result.x
    if not np.all(np.isfinite(z)) or constraint(z) < -1e-6 * max(1.0, abs(fun(z))):
        return None
    return z


def _lagrange_system(model: _Shifted):
    """∇W − λ∇D and D with their Jacobian in (z, λ), compiled for mpmath once per model."""
    if model.lagrange is None:
        lam = sympy.Symbol("lagrange_multiplier")
        equations = [gw - lam * gd for gw, gd in zip(model.gradW, model.gradD)] + [model.D]
        unknowns = model.symbols + [lam]
        jacobian = sympy.Matrix(equations).jacobian(unknowns)
        model.lagrange = (sympy.lambdify(unknowns, equations, modules="mpmath"),
                          sympy.lambdify(unknowns, jacobian, modules="mpmath"))
    return model.lagrange


def _newton_polish(model: _Shifted, z):
    """Newton's method on ∇W = λ∇D, D = 0 at 40 digits: the touching point to far below float precision."""
    n = model.n
    F, J = _lagrange_system(model)
    gW = np.array(model.float_grads(*z)[:n], float)
    gD = np.array(model.float_grads(*z)[n:], float)
    denominator = float(gD @ gD)
    if denominator == 0:
        return z
    with mpmath.workdps(40):
        x = mpmath.matrix([mpmath.mpf(float(v)) for v in z] + [mpmath.mpf(float(gW @ gD / denominator))])
        try:
            for _ in range(30):
                step = mpmath.lu_solve(mpmath.matrix(J(*x)), mpmath.matrix(F(*x)))
                x = x - step
                if mpmath.norm(step) <= mpmath.mpf(10) ** -35 * (1 + mpmath.norm(x)):
                    break
        except (ZeroDivisionError, ValueError):
            return z
        polished = np.array([float(x[i]) for i in range(n)])
    if not np.all(np.isfinite(polished)) or np.linalg.norm(polished - z) > 1e-3 * max(1.0, np.linalg.norm(z)):
        return z  # Newton went elsewhere: keep the minimiser
    return polished


def _push_into_witness(model: _Shifted, z):
    """The nearest float point along ∇D at which D >= 0 is confirmed, or None."""
    gD = np.array(model.float_grads(*z)[model.n:], float)
    norm = float(np.linalg.norm(gD))
    if _confirmed_witness(model, z):
        return z
    if norm == 0 or not np.isfinite(norm):
        return None
    scale = max(1.0, float(np.max(np.abs(z))))
    for k in range(40):
        candidate = z + gD / norm * scale * 2.0 ** (k - 50)
        if _confirmed_witness(model, candidate):
            return candidate
    return None


def _segment_level(model: _Shifted, point, tolerances: Tolerances):
    """A certified upper bound of W on the segment from 0 to the exact rational point."""
    t = sympy.Symbol("segment_parameter", real=True)
    exact = [sympy.Rational(Fraction(float(v)).numerator, Fraction(float(v)).denominator) for v in point]
    along = model.W.xreplace({s: t * e for s, e in zip(model.symbols, exact)})
    box = Box((t,), (sympy.Integer(0),), (sympy.Integer(1),))
    tight = replace(tolerances, enclosure_relative_gap=1e-13)
    return enclose_max(along, box, tolerances=tight).upper


@dataclass
class _Witness:
    point: np.ndarray
    level: float  # certified: W on the segment from 0 to point is at most this


def find_witness(model: _Shifted, local_radius: float, tolerances: Tolerances, starts=None, seed: int = 0):
    """The lowest-level confirmed witness from the sampled (or given) starting points, or None."""
    starts = _candidates(model, local_radius, seed) if starts is None else starts
    confirmed = []
    for start in starts:
        z = _minimise_level(model, start)
        if z is None or np.max(np.abs(z)) <= local_radius:
            continue
        z = _push_into_witness(model, _newton_polish(model, z))
        if z is not None:
            confirmed.append(z)
    if not confirmed:
        return None
    # the certified segment level (a cover, so the costly part) for the lowest point only: it is at
    # least W there, and equal to it where the sublevel set is star-shaped about x*
    W, _ = model.values(np.array(confirmed))
    best = confirmed[int(np.argmin(W))]
    return _Witness(best, _segment_level(model, best, tolerances))


# -------------------------------------------------------------------------------------------- the bracket


def _inner_ball(model: _Shifted, level: float, R: float, max_cells: int, steps: int = 10) -> float:
    """The largest radius ρ (bisection) with W < level proved on the Euclidean ball ‖z‖₂ <= ρ."""
    def proved(rho):
        def decide(lo, hi):
            W = model.W_enclosure(lo, hi)
            done = (W.hi < level) | (_nearest(lo, hi) > rho)
            bad = (W.lo >= level) & ~done
            return done, (int(np.argmax(bad)) if bad.any() else None)

        status, _, _ = _cover(decide, np.full(model.n, -rho), np.full(model.n, rho), max_cells,
                              lambda l, h: np.argmax(h - l, axis=1))
        return status == "proved"

    low, high = 0.0, R
    for _ in range(steps):
        middle = 0.5 * (low + high)
        if proved(middle):
            low = middle
        else:
            high = middle
    return low


def _nearest(lo, hi):
    """Per cell, the Euclidean distance from 0 to the cell's nearest point."""
    return np.sqrt(np.sum(np.where(lo > 0, lo, np.where(hi < 0, hi, 0.0)) ** 2, axis=1))


def _witness_report(model: _Shifted, at, point):
    names = [str(s) for s in model.symbols]
    exact = [Fraction(int(a.p), int(a.q)) + Fraction(float(v)) if a.is_Rational else float(a) + float(v)
             for a, v in zip(at, point)]
    W = rigorous_enclosure(model.W, model.symbols, point)
    D = rigorous_enclosure(model.D, model.symbols, point)
    return ({name: float(value) for name, value in zip(names, exact)},
            {"V - V(x*)": [mpmath.nstr(W[0], 20), mpmath.nstr(W[1], 20)],
             "Vdot": [mpmath.nstr(D[0], 20), mpmath.nstr(D[1], 20)]})


def _prove_in_growing_box(model: _Shifted, level: float, R: float, radius: float, max_cells: int, attempts: list,
                          say):
    """prove_level in ‖z‖∞ <= R, doubling R while the level set reaches the box's faces (up to 2^10); every try
    is recorded in ``attempts``. Returns the last outcome and its half-width."""
    while True:
        say(f"proving level {level:.12g} in ‖z‖∞ <= {R:.4g}")
        outcome = prove_level(model, level, R, radius, max_cells)
        attempts.append({"level": level, "half_width": R, "outcome": outcome.status, "cells": outcome.cells,
                         "cover": outcome.method,
                         "seconds": round(outcome.seconds, 4), "reason": outcome.reason})
        if outcome.status != "domain" or R >= 2.0 ** _SEARCH_OCTAVES:
            return outcome, R
        R *= 2


def _levels_without_witness(model: _Shifted, radius: float, max_cells: int, attempts: list, say):
    """With no witness the supremum may be infinite: prove the levels 10^k, k = −2 … 6, in turn, until one
    fails (its box doubling up to 2^10), and return the largest proved with its box half-width."""
    proved, half_width = None, None
    R = 1.0
    for k in range(-2, 7):
        level = 10.0 ** k
        outcome, R = _prove_in_growing_box(model, level, R, radius, max_cells, attempts, say)
        if outcome.status != "proved":
            break
        proved, half_width = level, R
    return proved, half_width


def roa_bracket(f, V, symbols, at, *, relative_width: float = 1e-6, max_cells: int | None = None,
                tolerances: Tolerances = DEFAULT_TOLERANCES, progress=None, monte_carlo=None,
                seed: int = 0) -> RoaBracket:
    """Bracket c* = sup{c : V̇ < 0 on K_c ∖ {x*}} (see the module docstring).

    ``f``: the right-hand side (sympy expressions, one per symbol); ``V``: sympy expression; ``at``: x*
    (exact numbers, f(x*) = 0). ``monte_carlo(model, bracket)`` may add a simulation check."""
    started = time.perf_counter()
    say = progress or (lambda message: None)
    max_cells = max_cells or tolerances.region_max_cells
    symbols = list(symbols)
    at = [sympy.Rational(repr(a)) if isinstance(a, float) else as_sympy(a) for a in at]
    residual = [sympy.simplify(fi.subs(dict(zip(symbols, at)))) for fi in f]
    if any(r != 0 for r in residual):
        raise InputError(f"--at: f(x*) = {[str(r) for r in residual]} is not zero: x* is not an equilibrium")
    model = _Shifted(f, V, symbols, at)
    attempts = []

    def finish(lower, upper, status, reason, witness=None, R=None, local=None):
        width = (upper - lower) / abs(upper) if lower is not None and upper not in (None, 0) else None
        wit, values = _witness_report(model, at, witness.point) if witness is not None else (None, None)
        bracket = RoaBracket(lower, upper, width, status, reason, wit, values, R, None, local, attempts, model=model)
        if lower is not None and lower > 0:
            say("inner ball")
            bracket.inner_ball_radius = _inner_ball(model, lower, R, min(max_cells, 50_000))
        if monte_carlo is not None and lower is not None and lower > 0:
            say("simulating")
            bracket.monte_carlo = monte_carlo(model, bracket)
        bracket.seconds = time.perf_counter() - started
        return bracket

    say("local certificate at x*")
    local = local_negativity(model.D, symbols, 1.0)
    local_dict = local.to_dict()
    if local.status != "proved":
        return finish(None, None, "no local certificate",
                      f"V̇ is not certified negative near x* ({local.status}: {local.reason})", local=local_dict)
    radius = local.radius
    say("witness search")
    witness = find_witness(model, radius, tolerances, seed=seed)
    if witness is None:
        lower, R = _levels_without_witness(model, radius, max_cells, attempts, say)
        return finish(lower, None, "no witness", f"no point with V̇ >= 0 found in ‖x − x*‖∞ <= 2^{_SEARCH_OCTAVES}"
                      + (f"; proved every level tried up to {lower:g}" if lower is not None else "; no level proved"),
                      R=R, local=local_dict)
    for _ in range(8):  # a lower witness found by the cover replaces the current one
        upper = witness.level
        R = 1.5 * float(np.max(np.abs(witness.point)))
        proved_level, outcome = None, None
        for k in range(12):
            slack = relative_width * 0.5 * 10.0 ** k
            if slack >= 1:
                break
            level = upper * (1 - slack)
            outcome, R = _prove_in_growing_box(model, level, R, radius, max_cells, attempts, say)
            if outcome.status in ("proved", "refuted"):
                proved_level = level if outcome.status == "proved" else None
                break
        if outcome is not None and outcome.status == "refuted":
            lower_witness = find_witness(model, radius, tolerances, starts=[outcome.witness])
            if lower_witness is not None and lower_witness.level < witness.level:
                witness = lower_witness
                continue
            level_of_cell = _segment_level(model, outcome.witness, tolerances)
            if level_of_cell < witness.level:
                witness = _Witness(outcome.witness, level_of_cell)
                continue
            return finish(None, upper, "budget", "a lower witness was found but could not be placed", witness, R,
                          local_dict)
        if proved_level is None:
            return finish(None, upper, "budget", "no level was proved within the cell budget", witness, R, local_dict)
        width = (upper - proved_level) / upper
        met = width <= relative_width * (1 + 1e-9)
        return finish(proved_level, upper, "met" if met else "budget",
                      "" if met else f"the requested width {relative_width:g} was not reached within the cell budget",
                      witness, R, local_dict)
    return finish(None, witness.level, "budget", "the witness kept moving down", witness, None, local_dict)
