"""A certified enclosure of the largest eigenvalue of a symmetric matrix function over a box.

sup_θ λmax(Q(θ)) is bracketed by a branch-and-bound cover (region's _Cover): each cell is bounded from above
to second order in its size near a maximiser, and the bracket's inner end is a rigorous lower bound at a point.
inf λmin(Q) is the same enclosure of −Q, negated.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import sympy

from lyapcert.certify.interval import Interval, compile_float, compile_interval, interval_constant
from lyapcert.certify.one_period import one_period_box
from lyapcert.certify.region import Box, Enclosure, _Cover, cell_matrices
from lyapcert.certify.trig_eigen_cover import trig_form, vertex_top_bound
from lyapcert.core import interrupt
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances

__all__ = ["enclose_largest_eigenvalue", "enclose_spectral_norm", "NormEnclosure", "VERTEX_MAX_COORDINATES"]

#: "auto" takes the vertex bound up to this many coordinates. It solves 2^d eigenvalue problems per cell and carries
#: d² curvatures, so from four coordinates on a cell costs several times a slope cell: measured on the DH chain of
#: five joints (four coordinates), 104 s against 27 s for the same cell budget, neither bracket closing
VERTEX_MAX_COORDINATES = 3


@dataclass(frozen=True)
class NormEnclosure:
    """sup_θ ‖A(θ)‖₂ of a symmetric A lies in [lower, upper]; ``argmax`` is where the inner end was found."""

    lower: float
    upper: float
    argmax: list
    status: str  # "proved" when both covers closed to their gap, else "inconclusive" (the bracket still holds)
    covers: tuple  # the Enclosures of λmax(A) and of λmax(−A); that of λmax(A) alone when asked to stop after it


def enclose_spectral_norm(matrix, box: Box, *, relative_gap: float | None = None,
                          tolerances: Tolerances = DEFAULT_TOLERANCES, progress=None) -> NormEnclosure:
    """sup over the box of ‖A(θ)‖₂ for symmetric A: ‖A‖₂ = max(λmax(A), λmax(−A)), each by
    :func:`enclose_largest_eigenvalue`."""
    matrix = sympy.Matrix(matrix)
    up = enclose_largest_eigenvalue(matrix, box, relative_gap=relative_gap, tolerances=tolerances, progress=progress)
    if interrupt.stop_reason() is not None:  # asked to stop (core.interrupt.keep_what_holds): the lower end holds
        return NormEnclosure(max(up.attained, 0.0), float("inf"), up.argmax, "inconclusive", (up,))
    down = enclose_largest_eigenvalue(-matrix, box, relative_gap=relative_gap, tolerances=tolerances, progress=progress)
    inner = up if up.attained >= down.attained else down
    return NormEnclosure(max(up.attained, down.attained, 0.0), max(up.upper, down.upper, 0.0), inner.argmax,
                         "proved" if up.status == down.status == "proved" else "inconclusive", (up, down))


def enclose_largest_eigenvalue(matrix, box: Box, *, relative_gap: float | None = None,
                               tolerances: Tolerances = DEFAULT_TOLERANCES, progress=None,
                               method: str = "slopes") -> Enclosure:
    """Certified enclosure of sup over the box of λmax(Q(θ)), Q symmetric: attained ≤ sup ≤ upper.

    Cells are bounded as in :func:`certify_matrix_lower_bound` (eigenvalues at the cell's centre, their
    floating-point error, and Weyl's inequality with the entrywise interval radius); a cell is closed once its
    bound is within ``relative_gap`` (default tolerances.enclosure_relative_gap) of the best value found. The
    attained end is the Rayleigh quotient of the best centre's top eigenvector, evaluated in interval arithmetic
    at that exact point, so it is a rigorous lower bound of sup λmax. The gap is relative to the value found
    (a value of 0 is never closed: the cell budget ends the cover, with a valid bracket). Only the coordinates Q depends on are
    covered (``argmax`` gives the others their lower bounds), and a side longer than a proven period of Q's
    spectrum only over one period (``certify.one_period``; stats.periods names them). inf λmin(Q) is −(the
    enclosure of −Q).

    ``method``: "slopes" bounds a cell as above; "vertex", for a Q that is a trigonometric polynomial of the
    coordinates (an arm's inertia matrix), uses ``certify.trig_eigen_cover``'s bound, second order in the cell's
    size with the first order exact at the cell's vertices (it falls back to "slopes" for any other Q); "auto" takes
    "vertex" up to VERTEX_MAX_COORDINATES coordinates and "slopes" beyond. The Enclosure's stats.method says which
    ran."""
    if method not in ("slopes", "vertex", "auto"):
        raise ValueError(f"method: expected 'slopes', 'vertex' or 'auto', found {method!r}")
    matrix = _upper_mirrored(sympy.Matrix(matrix), box)
    n = matrix.rows
    used = [i for i, s in enumerate(box.symbols) if matrix.has(s)]
    lo_all, hi_all = box.float_bounds
    if not used:  # a constant matrix: one cell, nothing to cover
        used = [0]
    sub = Box(tuple(box.symbols[i] for i in used), tuple(box.lower[i] for i in used), tuple(box.upper[i] for i in used))
    symbols = list(sub.symbols)
    entries = [matrix[i, j] for i in range(n) for j in range(n)]
    entry_fn = compile_interval(entries, symbols)
    vertex = method == "vertex" or (method == "auto" and len(used) <= VERTEX_MAX_COORDINATES)
    form = trig_form(matrix, symbols) if vertex else None
    # the mean-value form: Q(θ) ∈ Q(c) + Σ_k ∂Q/∂θ_k(cell)(θ_k − c_k), far tighter than the natural extension
    # on small cells, where the natural one pays for every repeated occurrence of θ
    slope_fn = None if form is not None else compile_interval([sympy.diff(e, x) for x in symbols for e in entries],
                                                               symbols)
    eps = np.finfo(float).eps
    gap_rel = tolerances.enclosure_relative_gap if relative_gap is None else relative_gap
    # a joint that turns more than once repeats Q's spectrum: cover one period of it
    one_period = one_period_box(matrix, sub, form)
    cover = _Cover(one_period.box, tolerances)
    cover.stats.periods = one_period.periods or None
    if form is not None:
        cover.stats.method = "vertex"
    best = {"value": -np.inf, "x": None, "vector": None, "discarded_upper": -np.inf}

    def bounds(lo, hi):
        if form is not None:
            upper, centre_matrix = vertex_top_bound(form, lo, hi)
            eigvals, eigvecs = np.linalg.eigh(centre_matrix)
            return upper, eigvals[:, -1], eigvecs[:, :, -1], 0.5 * (lo + hi)
        mid, c_mid, c_rad, natural = cell_matrices(entry_fn, n, lo, hi)
        slopes = slope_fn(*[Interval(lo[:, i], hi[:, i]) for i in range(len(symbols))])
        half = 0.5 * (hi - lo)
        d = len(symbols)
        s_mid = np.stack([0.5 * (e.lo + e.hi) for e in slopes], axis=1).reshape(-1, d, n, n)
        s_rad = np.stack([0.5 * (e.hi - e.lo) for e in slopes], axis=1).reshape(-1, d, n, n)
        mean_value = np.einsum("ckij,ck->cij", np.abs(s_mid) + s_rad, half)
        # the mean-value radius is about the exact centre value: add the centre's own enclosure radius
        mean_value = (mean_value + c_rad) * (1 + 4 * (d + 1) * eps)
        radius = np.minimum(natural, mean_value)
        eigvals, eigvecs = np.linalg.eigh(c_mid)
        error = 8 * n * eps * np.linalg.norm(c_mid, axis=(1, 2)) + np.linalg.norm(c_rad, axis=(1, 2))
        weyl = eigvals[:, -1] + error + np.linalg.norm(radius, axis=(1, 2)) * (1 + 4 * n * eps)
        upper = np.minimum(weyl, _second_order_top(c_mid, c_rad, s_mid, s_rad, half, eigvecs))
        return upper, eigvals[:, -1], eigvecs[:, :, -1], mid

    def decide(lo, hi):
        upper, top, vectors, mid = bounds(lo, hi)
        finite = np.isfinite(top)
        if finite.any():
            i = int(np.argmax(np.where(finite, top, -np.inf)))
            if top[i] > best["value"]:
                best.update(value=float(top[i]), x=mid[i].copy(), vector=vectors[i].copy())
        gap = gap_rel * abs(best["value"])  # relative to the value itself: a small λmin is bracketed as tightly
        done = upper <= best["value"] + gap
        if done.any():
            best["discarded_upper"] = max(best["discarded_upper"], float(upper[done].max()))
        return done, None

    status, info = cover.run(decide, None, progress)
    upper = best["discarded_upper"]
    if status == "inconclusive":
        upper = max(upper, float(bounds(*info)[0].max()))
    attained = _rayleigh_lower_bound(entry_fn, n, best["x"], best["vector"])
    argmax = [float(v) for v in lo_all]
    for k, i in enumerate(used):
        argmax[i] = float(best["x"][k])
    return Enclosure(attained, max(upper, attained), argmax, "proved" if status == "proved" else "inconclusive",
                     cover.stats)


def _second_order_top(a_mid, a_rad, s_mid, s_rad, half, vectors):
    """Per cell, an upper bound of λmax(Q(θ)) that is second order in the cell's size near a maximiser.

    Q(θ) ∈ A + Σ_k S_k δ_k with A the centre value (mid ± rad), S_k the slope ∂Q/∂θ_k enclosed over the cell and
    |δ_k| ≤ half_k. In the (float) eigenvector basis W = [v, V₂] of A's midpoint, B = WᵀQW splits into the
    scalar B₁₁ = vᵀQv, the column b = V₂ᵀQv and the block B₂₂ = V₂ᵀQV₂. Near a maximiser vᵀS_k v is small, so
    B₁₁'s range is of second order, and so is ‖b‖². When B₁₁ > λmax(B₂₂) on the whole cell, the Schur
    complement gives λmax(B) ≤ sup B₁₁ + ‖b‖² / (inf B₁₁ − sup λmax(B₂₂)); Ostrowski's theorem carries it back
    to Q with ‖WᵀW − I‖ (W is orthogonal only to rounding). Every product is bounded in mid-radius arithmetic with
    a rounding allowance. Where the condition fails the bound is +inf (the caller keeps Weyl's)."""
    cells, n, _ = a_mid.shape
    eps = np.finfo(float).eps
    rho = 2 * (n + 2) * eps  # relative rounding allowance of one bilinear form of length n

    def form(u, m, r, w):
        """u ᵀ X w for X = m ± r (batched over cells and any leading axes): (mid, radius)."""
        mid = np.einsum("ci,c...ij,cj->c...", u, m, w)
        rad = np.einsum("ci,c...ij,cj->c...", np.abs(u), r + rho * np.abs(m), np.abs(w))
        return mid, rad

    v = vectors[:, :, -1]
    b11, b11_rad = form(v, a_mid, a_rad, v)
    g, g_rad = form(v, s_mid, s_rad, v)  # (cells, d)
    spread = np.sum((np.abs(g) + g_rad) * half, axis=1)
    b11_hi, b11_lo = b11 + b11_rad + spread, b11 - b11_rad - spread
    if n == 1:
        return b11_hi * (1 + 2 * eps) + np.abs(b11_hi) * 2 * eps
    others = vectors[:, :, :-1]
    b_size = np.zeros(cells)
    for i in range(n - 1):
        u = others[:, :, i]
        m, r = form(u, a_mid, a_rad, v)
        gm, gr = form(u, s_mid, s_rad, v)
        bound = np.abs(m) + r + np.sum((np.abs(gm) + gr) * half, axis=1)
        b_size += bound * bound
    b_size *= 1 + 4 * n * eps
    block = np.einsum("cia,cij,cjb->cab", others, a_mid, others)
    block = 0.5 * (block + np.swapaxes(block, 1, 2))
    abs_o = np.abs(others)
    block_rad = np.einsum("cia,cij,cjb->cab", abs_o, a_rad + rho * np.abs(a_mid), abs_o)
    slope_block = np.einsum("cia,ckij,cjb->ckab", others, s_mid, others)
    slope_block_rad = np.einsum("cia,ckij,cjb->ckab", abs_o, s_rad + rho * np.abs(s_mid), abs_o)
    block_rad = block_rad + np.einsum("ckab,ck->cab", np.abs(slope_block) + slope_block_rad, half)
    top22 = (np.linalg.eigvalsh(block)[:, -1] + 8 * n * eps * np.linalg.norm(block, axis=(1, 2))
             + np.linalg.norm(block_rad, axis=(1, 2)) * (1 + 4 * n * eps))
    separation = b11_lo - top22
    with np.errstate(divide="ignore", invalid="ignore"):
        top_b = np.where(separation > 0, b11_hi + b_size / separation * (1 + 4 * eps), np.inf)
    top_b = top_b + np.abs(top_b) * 4 * eps
    gram = np.einsum("cia,cib->cab", vectors, vectors) - np.eye(n)
    f = np.linalg.norm(gram, axis=(1, 2)) + 2 * (n + 1) * n * eps
    with np.errstate(invalid="ignore"):
        return np.where(f < 0.5, np.where(top_b >= 0, top_b / (1 - f), top_b / (1 + f)), np.inf)


def _upper_mirrored(matrix, box: Box):
    """The matrix with its upper triangle mirrored: the entries of a symmetric matrix built by different routes
    (a Hessian's two orders of differentiation, say) need not be the same expression. Refused unless the two
    triangles agree in floating point at the box's centre and corners."""
    if matrix.rows != matrix.cols:
        raise ValueError(f"expected a square matrix, found {matrix.rows}x{matrix.cols}")
    difference = [matrix[i, j] - matrix[j, i] for i in range(matrix.rows) for j in range(i + 1, matrix.rows)
                  if matrix[i, j] != matrix[j, i]]
    if difference:
        lo, hi = box.float_bounds
        points = [0.5 * (lo + hi), lo, hi]
        scale = compile_float([sum(abs(e) for e in matrix) + 1], list(box.symbols))
        check = compile_float(difference, list(box.symbols))
        for point in points:
            if max(abs(float(np.asarray(v))) for v in check(*point)) > 1e-10 * float(np.asarray(scale(*point)[0])):
                raise ValueError("the matrix is not symmetric (its triangles differ at a corner of the box)")
    return sympy.Matrix(matrix.rows, matrix.cols, lambda i, j: matrix[min(i, j), max(i, j)])


def _rayleigh_lower_bound(entry_fn, n, point, vector) -> float:
    """A rigorous lower bound of λmax(Q(point)): the Rayleigh quotient vᵀQv / vᵀv in interval arithmetic, with
    the entries of Q enclosed at the exact (float) point."""
    entries = entry_fn(*[Interval(np.array([c])) for c in point])
    v = [interval_constant(Fraction(float(c))) for c in vector]
    numerator = interval_constant(0)
    for i in range(n):
        for j in range(n):
            numerator = numerator + v[i] * v[j] * Interval(entries[i * n + j].lo, entries[i * n + j].hi)
    norm2 = interval_constant(0)
    for c in v:
        norm2 = norm2 + c * c
    return float(np.min((numerator / norm2).lo))
