"""A cell bound on λmax for a symmetric matrix that is a trigonometric polynomial of the box's coordinates (an arm's
inertia matrix, say): the cell bound of ``enclose_largest_eigenvalue(..., method="vertex")``.

Q(θ) = Σ_b A_b φ_b(θ), each φ_b a product of cos(mθ_k) and sin(mθ_k), is put in this canonical (Fourier) form with
exact coefficients once. On a cell with float centre c and half-widths h, Taylor's theorem gives

    Q(c + δ) = Q(c) + Σ_k ∂_kQ(c) δ_k + ½ Σ_kl ∂_klQ(c) δ_k δ_l + R₃,   |R₃,ij| ≤ ⅙ Σ_klm T_klm,ij h_k h_l h_m,

with T = Σ_b |A_b| m_k m_l m_m, since every derivative of φ_b is a product of sines and cosines times its
multipliers. In the float eigenvector basis W of Q(c):

* the quadratic and cubic terms are bounded entrywise by R', and a weighted Gershgorin step turns R' into a
  diagonal shift: yᵀ(WᵀRW)y ≤ Σ_a r_a y_a² with r_a = Σ_b R'_ab w_b / w_a, for any weights w > 0 (near the
  Perron vector of diag(λ) + R', which makes the top direction's shift of second order in R');
* λmax of the affine part Wᵀ(Q(c) + Σ_k ∂_kQ(c) δ_k)W + diag(r) is convex in δ, so its maximum over the cell is
  at one of the 2^d vertices; each vertex matrix is an interval matrix, bounded by its midpoint's eigenvalue, the
  eigensolver's backward error and Weyl's inequality with the radius;
* Ostrowski's theorem carries the bound from WᵀQW back to Q with ‖WᵀW − I‖.

The first order is exact at the vertices, so the bound is of second order in the cell's size. The eigenbasis keeps
the light directions of an ill-conditioned Q apart from the heavy ones, whose larger curvature would otherwise
swamp them. The derivatives at the centre are enclosed in outward-rounded interval arithmetic
(``certify.interval``) and every product in the basis change is a midpoint–radius product
(``certify.interval_matrix.matmul``).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache
from itertools import product

import numpy as np
import sympy

from lyapcert.certify.interval import Interval, interval_constant
from lyapcert.certify.interval_matrix import _mid_rad, matmul

__all__ = ["TrigForm", "trig_form", "vertex_top_bound"]

_EPS = np.finfo(float).eps
#: cells × basis functions per evaluation chunk: bounds the memory of one batch
_CHUNK = 1_000_000


@dataclass(frozen=True)
class TrigForm:
    """Q(θ) = Σ_b A_b φ_b(θ) with φ_b = Π_k (cos or sin)(m_bk θ_k)."""

    n: int
    multipliers: np.ndarray  # (basis, d) integers ≥ 0
    sine: np.ndarray  # (basis, d) True where the factor is a sine
    coefficients: Interval  # (basis, n·n), row-major entries of A_b
    third: np.ndarray  # (d, d, d, n, n): upper bounds of |∂³Q_ij/∂θ_k∂θ_l∂θ_m| over all θ


def _product_terms(kind1, m1, kind2, m2):
    """cos/sin(m1θ)·cos/sin(m2θ) as a sum of cos/sin of (m1 ± m2)θ: (kind, multiplier, weight) triples."""
    half = Fraction(1, 2)
    if kind1 == kind2 == "c":
        return [("c", m1 - m2, half), ("c", m1 + m2, half)]
    if kind1 == kind2 == "s":
        return [("c", m1 - m2, half), ("c", m1 + m2, -half)]
    if kind1 == "s":
        return [("s", m1 + m2, half), ("s", m1 - m2, half)]
    return [("s", m1 + m2, half), ("s", m2 - m1, half)]


def _times(series: dict, kind: str) -> dict:
    """A one-coordinate Fourier series {(kind, m): weight} times cos θ (kind "c") or sin θ ("s")."""
    out = {}
    for (k1, m1), a in series.items():
        for k, m, w in _product_terms(k1, m1, kind, 1):
            if m < 0:  # cos is even, sin odd
                m, w = -m, (w if k == "c" else -w)
            if k == "s" and m == 0:
                continue
            out[(k, m)] = out.get((k, m), 0) + a * w
    return {key: v for key, v in out.items() if v != 0}


@lru_cache(maxsize=None)
def _monomial_series(cos_power: int, sin_power: int) -> tuple:
    """cos^a θ · sin^b θ in its Fourier series, as ((kind, m, weight), ...)."""
    series = {("c", 0): Fraction(1)}
    for _ in range(cos_power):
        series = _times(series, "c")
    for _ in range(sin_power):
        series = _times(series, "s")
    return tuple((k, m, w) for (k, m), w in sorted(series.items()))


def trig_form(matrix, symbols) -> TrigForm | None:
    """The canonical form of a symmetric sympy matrix in the trigonometric monomials of ``symbols``, or None when
    an entry is not a polynomial in their cosines and sines (cos(2θ) or cos(θ1 + θ2) as written, another symbol, a
    non-constant coefficient): the caller then keeps its general bound."""
    matrix = sympy.Matrix(matrix)
    n, d = matrix.rows, len(symbols)
    cosines = sympy.symbols(f"_c0:{d}", real=True)
    sines = sympy.symbols(f"_s0:{d}", real=True)
    replace = {}
    for k, x in enumerate(symbols):
        replace[sympy.cos(x)] = cosines[k]
        replace[sympy.sin(x)] = sines[k]
    generators = list(cosines) + list(sines)
    coefficients = {}  # basis key -> {entry: exact coefficient}
    for i in range(n):
        for j in range(i, n):
            entry = sympy.expand(matrix[i, j].xreplace(replace))
            if entry.free_symbols & set(symbols):
                return None
            try:
                poly = sympy.Poly(entry, *generators)
            except sympy.PolynomialError:
                return None
            for monomial, coefficient in poly.terms():
                if coefficient.free_symbols:
                    return None
                exact = (Fraction(int(coefficient.p), int(coefficient.q)) if coefficient.is_Rational
                         else coefficient)
                parts = [_monomial_series(monomial[k], monomial[d + k]) for k in range(d)]
                for factors in product(*parts):
                    key = tuple((m, kind == "s") for kind, m, _ in factors)
                    weight = Fraction(1)
                    for _, _, w in factors:
                        weight *= w
                    slot = coefficients.setdefault(key, {})
                    slot[(i, j)] = slot.get((i, j), 0) + exact * (weight if isinstance(exact, Fraction)
                                                                  else sympy.Rational(weight.numerator,
                                                                                      weight.denominator))
    keys = [key for key, entries in coefficients.items() if any(v != 0 for v in entries.values())]
    if not keys:  # the zero matrix
        keys = [tuple((0, False) for _ in range(d))]
        coefficients = {keys[0]: {}}
    lo = np.zeros((len(keys), n * n))
    hi = np.zeros((len(keys), n * n))
    for b, key in enumerate(keys):
        for (i, j), value in coefficients[key].items():
            enclosure = interval_constant(value)
            for a, c in {(i, j), (j, i)}:
                lo[b, a * n + c], hi[b, a * n + c] = float(enclosure.lo), float(enclosure.hi)
    multipliers = np.array([[m for m, _ in key] for key in keys], dtype=float).reshape(len(keys), d)
    sine = np.array([[s for _, s in key] for key in keys], dtype=bool).reshape(len(keys), d)
    magnitude = np.maximum(np.abs(lo), np.abs(hi))
    third = np.einsum("bj,bk,bl,bm->klmj", magnitude, multipliers, multipliers, multipliers)
    third = np.nextafter(third * (1 + 4 * (len(keys) + 4) * _EPS), np.inf).reshape(d, d, d, n, n)
    return TrigForm(n, multipliers, sine, Interval(lo, hi), third)


def _derivatives_at(form: TrigForm, centres: np.ndarray):
    """Q, ∂_kQ and ∂_klQ at the exact float centres, enclosed: Intervals of shapes (cells, n, n), (cells, d, n, n)
    and (cells, d, d, n, n)."""
    cells, d = centres.shape
    n = form.n
    angle = Interval(centres[:, None, :]) * form.multipliers[None]  # (cells, basis, d), outward rounded
    cos, sin = angle.cos(), angle.sin()
    sine = form.sine[None]
    value = Interval(np.where(sine, sin.lo, cos.lo), np.where(sine, sin.hi, cos.hi))
    # d/dθ cos(mθ) = −m sin(mθ), d/dθ sin(mθ) = m cos(mθ); the second derivative is −m² times the value
    slope = Interval(np.where(sine, cos.lo, -sin.hi), np.where(sine, cos.hi, -sin.lo)) * form.multipliers[None]
    curvature = value * (-(form.multipliers ** 2))[None]

    def combine(factors):
        total = factors[0]
        for f in factors[1:]:
            total = total * f
        return matmul(total, form.coefficients)  # Σ_b φ_b A_b per cell: (cells, basis) · (basis, n²)

    def column(series, k):
        return Interval(series.lo[:, :, k], series.hi[:, :, k])

    Q = combine([column(value, k) for k in range(d)])
    slopes, curvatures = [], {}
    for k in range(d):
        slopes.append(combine([column(slope if j == k else value, j) for j in range(d)]))
        for m in range(k, d):
            if m == k:
                factors = [column(curvature if j == k else value, j) for j in range(d)]
            else:
                factors = [column(slope if j in (k, m) else value, j) for j in range(d)]
            curvatures[k, m] = curvatures[m, k] = combine(factors)

    def stack(intervals, shape):
        return Interval(np.stack([i.lo for i in intervals], axis=1).reshape(shape),
                        np.stack([i.hi for i in intervals], axis=1).reshape(shape))

    return (Interval(Q.lo.reshape(cells, n, n), Q.hi.reshape(cells, n, n)),
            stack(slopes, (cells, d, n, n)),
            stack([curvatures[k, m] for k in range(d) for m in range(d)], (cells, d, d, n, n)))


def _in_basis(W: Interval, X: Interval) -> Interval:
    """WᵀXW for stacks, broadcast over X's extra leading axes."""
    Wt = Interval(np.swapaxes(W.lo, -1, -2), np.swapaxes(W.hi, -1, -2))
    return matmul(matmul(Wt, X), W)


def vertex_top_bound(form: TrigForm, lo: np.ndarray, hi: np.ndarray):
    """Per cell [lo, hi], an upper bound of λmax(Q(θ)) over the cell, and Q's float midpoint at its centre (for
    the cover's best value): (upper, centre_midpoints)."""
    cells, d = lo.shape
    per_chunk = max(1, _CHUNK // max(1, form.multipliers.shape[0]))
    uppers, mids = [], []
    for start in range(0, cells, per_chunk):
        u, m = _vertex_top_bound(form, lo[start:start + per_chunk], hi[start:start + per_chunk])
        uppers.append(u)
        mids.append(m)
    return np.concatenate(uppers), np.concatenate(mids)


def _shift_weights(eigenvalues: np.ndarray, remainder: np.ndarray) -> np.ndarray:
    """Positive Gershgorin weights per cell (any positive weights give a valid shift; these make it small).

    max_a (λ_a + r_a) is smallest at the Perron vector of the Metzler matrix diag(λ) + R' (Collatz–Wielandt),
    where every λ_a + r_a equals its Perron root: the top direction then pays only Σ_b R'_ab² / (λ_top − λ_b), to
    second order. But with all of them equal the affine part's coupling has no
    separation left to act on, so the directions below the top are weighted twice over, which keeps their shifted
    diagonals about halfway below it. Where the Perron vector cannot be computed (a remainder too large to be
    finite), or is zero in a direction, the weights fall back to √(|λ_top| / (|λ_top| + λ_top − λ_a))."""
    cells, n = eigenvalues.shape
    top = eigenvalues[:, -1:]
    scale = np.maximum(np.abs(top), 1e-300)
    weights = np.sqrt(scale / (scale + np.maximum(top - eigenvalues, 0.0)))
    metzler = remainder + eigenvalues[:, :, None] * np.eye(n)
    finite = np.all(np.isfinite(metzler), axis=(1, 2))
    if finite.any():
        try:
            perron = np.abs(np.linalg.eigh(metzler[finite])[1][:, :, -1])
        except np.linalg.LinAlgError:  # no convergence: the fallback weights are as valid
            return weights
        lead = np.argmax(perron, axis=1)
        perron = perron / perron[np.arange(perron.shape[0]), lead][:, None]
        perron *= 2.0
        perron[np.arange(perron.shape[0]), lead] = 1.0
        usable = np.all(perron > 1e-6, axis=1) & np.all(np.isfinite(perron), axis=1)
        chosen = weights[finite]
        chosen[usable] = perron[usable]
        weights[finite] = chosen
    return weights


def _vertex_top_bound(form: TrigForm, lo: np.ndarray, hi: np.ndarray):
    cells, d = lo.shape
    n = form.n
    centre = 0.5 * (lo + hi)
    half = np.nextafter(np.maximum(hi - centre, centre - lo), np.inf)  # the cell lies within centre ± half
    Q, slopes, curvatures = _derivatives_at(form, centre)
    q_mid, _ = _mid_rad(Q)
    q_mid = 0.5 * (q_mid + np.swapaxes(q_mid, -1, -2))
    eigenvalues, vectors = np.linalg.eigh(q_mid)
    W = Interval(vectors)
    A = _in_basis(W, Q)
    G = _in_basis(Interval(vectors[:, None]), slopes)
    H = _in_basis(Interval(vectors[:, None, None]), curvatures)
    # the remainder beyond first order, entrywise in W's basis: the quadratic term with its exact centre
    # curvature, and the cubic term with the global third-derivative bound carried through |W|
    h_mid, h_rad = _mid_rad(H)
    quadratic = 0.5 * np.einsum("cklab,ck,cl->cab", np.abs(h_mid) + h_rad, half, half)
    cubic = np.einsum("klmij,ck,cl,cm->cij", form.third, half, half, half) / 6
    absW = np.abs(vectors)
    cubic = np.einsum("cia,cij,cjb->cab", absW, cubic, absW)
    remainder = (quadratic + cubic) * (1 + 8 * (d ** 3 + n * n) * _EPS)
    remainder = np.maximum(remainder, np.swapaxes(remainder, -1, -2))
    weights = _shift_weights(eigenvalues, remainder)
    shift = np.einsum("cab,cb->ca", remainder, weights) / weights * (1 + 4 * n * _EPS)
    # the affine part at every vertex, plus the shift: interval matrices (cells, vertices, n, n)
    signs = np.array(list(product((-1.0, 1.0), repeat=d)))  # (vertices, d)
    a_mid, a_rad = _mid_rad(A)
    g_mid, g_rad = _mid_rad(G)
    steps = signs[None] * half[:, None, :]  # (cells, vertices, d)
    vertex_mid = a_mid[:, None] + np.einsum("cvk,ckab->cvab", steps, g_mid)
    vertex_mid = vertex_mid + np.einsum("ca,ab->cab", shift, np.eye(n))[:, None]
    # the radius: A's and the slopes' own, and the float error of forming the midpoint sums
    magnitude = (np.abs(a_mid)[:, None] + np.einsum("cvk,ckab->cvab", np.abs(steps), np.abs(g_mid))
                 + shift[:, None, :, None] * np.eye(n))
    vertex_rad = (a_rad[:, None] + np.einsum("ck,ckab->cab", half, g_rad)[:, None]) * (1 + 4 * (d + 2) * _EPS) \
        + magnitude * (2 * (d + 3) * _EPS)
    # every member is symmetric (Q is, exactly): the symmetrised midpoint lies within the larger of the radius and
    # its transpose of each, plus the rounding of the symmetrisation
    vertex_mid = 0.5 * (vertex_mid + np.swapaxes(vertex_mid, -1, -2))
    vertex_rad = np.maximum(vertex_rad, np.swapaxes(vertex_rad, -1, -2)) + np.abs(vertex_mid) * _EPS
    top_mid = np.linalg.eigvalsh(vertex_mid)[..., -1]
    frobenius = np.sqrt(np.sum(vertex_mid ** 2, axis=(-1, -2)))
    radius = np.sqrt(np.sum(vertex_rad ** 2, axis=(-1, -2)))
    vertex_upper = top_mid + 8 * n * _EPS * frobenius + radius * (1 + 4 * n * _EPS)
    upper = vertex_upper.max(axis=1)
    upper = upper + np.abs(upper) * 4 * _EPS
    # Ostrowski: λ(WᵀQW) = θλ(Q) with θ within [1 − f, 1 + f], f ≥ ‖WᵀW − I‖₂
    gram = np.einsum("cia,cib->cab", vectors, vectors) - np.eye(n)
    f = np.sqrt(np.sum(gram ** 2, axis=(-1, -2))) + 2 * (n + 1) * n * _EPS
    with np.errstate(invalid="ignore", divide="ignore"):
        bound = np.where(upper >= 0, upper / (1 - f), upper / (1 + f))
    bound = np.where((f < 0.5) & np.isfinite(bound), bound, np.inf)
    return bound, q_mid
