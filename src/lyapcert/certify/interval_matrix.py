"""Interval matrices (stacks of them) and a rigorous bound on the largest eigenvalue of a symmetric one.

An interval matrix is an :class:`Interval` whose arrays end in two axes (rows, columns); leading axes are a
batch of cells. Products sum outward-rounded elementwise products, so they enclose the product of every pair of
member matrices. ``lambda_max_upper`` bounds λmax of every symmetric member: the midpoint's λmax is bounded
exactly (rational LDLᵀ of a shifted midpoint, a certificate anyone can re-check) and the radius is added by Weyl's
inequality, with ‖A − C‖₂ ≤ ρ(Rad) for |A − C| ≤ Rad entrywise and ρ(Rad) bounded by a Collatz–Wielandt
quotient in exact rationals.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from lyapcert.certify.interval import Interval, interval_constant
from lyapcert.exact.rational import positive_definite_certificate

__all__ = ["constant_matrix", "zeros", "identity", "part", "place", "matmul", "transpose", "symmetric_part",
           "LambdaMaxBound", "lambda_max_upper"]


def constant_matrix(rows) -> Interval:
    """A tight enclosure of a matrix of exact numbers (Fractions, ints, sympy rationals)."""
    cells = [[interval_constant(v) for v in row] for row in rows]
    return Interval(np.array([[c.lo for c in row] for row in cells], float),
                    np.array([[c.hi for c in row] for row in cells], float))


def zeros(batch: tuple, rows: int, columns: int) -> Interval:
    return Interval(np.zeros(batch + (rows, columns)), np.zeros(batch + (rows, columns)))


def identity(n: int) -> Interval:
    return Interval(np.eye(n), np.eye(n))


def part(matrix: Interval, key) -> Interval:
    return Interval(matrix.lo[key], matrix.hi[key])


def place(target: Interval, key, value) -> None:
    """target[key] = value, in place (value an Interval, broadcast)."""
    value = interval_constant(value) if not isinstance(value, Interval) else value
    target.lo[key] = value.lo
    target.hi[key] = value.hi


def transpose(matrix: Interval) -> Interval:
    return Interval(np.swapaxes(matrix.lo, -1, -2), np.swapaxes(matrix.hi, -1, -2))


def _mid_rad(x: Interval):
    """(m, r) with [lo, hi] ⊆ [m − r, m + r] exactly (r rounded up)."""
    lo, hi = np.asarray(x.lo, float), np.asarray(x.hi, float)
    m = 0.5 * (lo + hi)
    return m, np.nextafter(np.maximum(hi - m, m - lo), np.inf)


def matmul(a: Interval, b: Interval) -> Interval:
    """An enclosure of {AB : A ∈ a, B ∈ b} for stacks of interval matrices (broadcast over leading axes).

    Midpoint–radius form with BLAS products in round-to-nearest: AB ∈ A_mB_m ± (|A_m|B_r + A_r(|B_m| + B_r)), and
    the float error of every inner product of length k is at most γ_k·|x|ᵀ|y| (γ_k = ku/(1 − ku)) whatever the
    summation order, so the computed midpoint's error and the radius' own rounding are added explicitly, with an
    absolute term for underflow."""
    am, ar = _mid_rad(a)
    bm, br = _mid_rad(b)
    k = am.shape[-1]
    u = np.finfo(float).eps / 2
    gamma = (k + 2) * u / (1 - (k + 2) * u)
    with np.errstate(over="ignore", invalid="ignore"):
        centre = am @ bm
        abs_a = np.abs(am)
        magnitude = abs_a @ np.abs(bm)
        # a point factor (radius zero, as the constant matrices of a proof are) drops its terms of the spread
        a_point, b_point = not ar.any(), not br.any()
        spread = 0.0 if b_point else abs_a @ br
        if not a_point:
            spread = spread + ar @ (np.abs(bm) + br)
        radius = (spread * (1 + 2 * gamma) + magnitude * (2 * gamma)) * (1 + 4 * u) + k * 1e-300
        lo, hi = np.nextafter(centre - radius, -np.inf), np.nextafter(centre + radius, np.inf)
    bad = ~(np.isfinite(lo) & np.isfinite(hi))
    if bad.any():
        lo, hi = np.where(bad, -np.inf, lo), np.where(bad, np.inf, hi)
    return Interval(lo, hi)


def symmetric_part(matrix: Interval) -> Interval:
    return (matrix + transpose(matrix)) * 0.5


@dataclass(frozen=True)
class LambdaMaxBound:
    """λmax(A) ≤ upper for every symmetric A in the interval matrix (one cell)."""

    upper: Fraction
    midpoint_bound: Fraction  # λmax(C) < this, C the midpoint (exact LDLᵀ certificate)
    radius_bound: Fraction  # ρ(Rad) ≤ this
    certificate: dict | None  # LDLᵀ of −C + midpoint_bound·I, or None when the midpoint could not be bounded

    def to_dict(self) -> dict:
        return {"upper": float(self.upper), "midpoint λmax <": float(self.midpoint_bound),
                "radius ρ ≤": float(self.radius_bound)}


def _exact(array) -> list:
    return [[Fraction(float(v)) for v in row] for row in np.asarray(array)]


def _perron_bound(radius: list, guess: np.ndarray) -> Fraction:
    """ρ(Rad) ≤ max_i (Rad x)_i / x_i for any x > 0 (Collatz–Wielandt), in exact rationals."""
    x = [Fraction(float(v)).limit_denominator(10**6) + Fraction(1, 10**6) for v in np.abs(guess)]
    return max(sum(r * xj for r, xj in zip(row, x)) / xi for row, xi in zip(radius, x))


def lambda_max_upper(matrix: Interval) -> LambdaMaxBound:
    """A rigorous upper bound on λmax over the symmetric members of one interval matrix (n × n)."""
    lo, hi = np.asarray(matrix.lo, float), np.asarray(matrix.hi, float)
    centre = 0.5 * (lo + hi)
    centre = 0.5 * (centre + centre.T)  # exactly symmetric: the bound below is for this C
    rad = np.maximum(hi - centre, centre - lo)
    rad = np.maximum(rad, rad.T)
    C, radius = _exact(centre), _exact(rad)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        return LambdaMaxBound(Fraction(10**300), Fraction(10**300), Fraction(0), None)
    estimate = float(np.linalg.eigvalsh(centre)[-1])
    scale = max(1e-300, float(np.abs(centre).max()))
    slack = 1e-12 * scale
    for _ in range(12):
        shift = Fraction(estimate + slack)
        negated = [[-v for v in row] for row in C]
        ok, certificate = positive_definite_certificate(negated, -shift, label="−C + shift·I ≻ 0")
        if ok:
            break
        slack *= 100
    else:
        return LambdaMaxBound(Fraction(10**300), Fraction(10**300), Fraction(0), None)
    eigvecs = np.linalg.eigh(rad)[1] if rad.any() else np.ones((rad.shape[0], 1))
    rho = _perron_bound(radius, eigvecs[:, -1]) if rad.any() else Fraction(0)
    return LambdaMaxBound(shift + rho, shift, rho, certificate)


def certainly_negative_definite(matrices: Interval) -> np.ndarray:
    """For a stack of symmetric interval matrices (N, n, n): True where every symmetric member is negative definite.

    Each is first congruent-transformed by S = (−C)^(−1/2) of its float midpoint C (a congruence keeps the
    inertia, and the interval product encloses S A S for every member A), so the midpoint becomes ≈ −I. Then a
    weighted Gershgorin test: with weights x > 0, hi(H_ii)·x_i + Σ_(j≠i) mag(H_ij)·x_j < 0 for every row makes
    every member of diag(x)⁻¹H diag(x) strictly diagonally dominant with a negative diagonal, so its eigenvalues,
    which are H's, are negative. Sums are rounded up by an explicit allowance; no eigenvalue solver is trusted."""
    lo, hi = np.asarray(matrices.lo, float), np.asarray(matrices.hi, float)
    n = lo.shape[-1]
    finite = np.all(np.isfinite(lo) & np.isfinite(hi), axis=(-1, -2))
    mid = np.where(finite[:, None, None], 0.5 * (lo + hi), 0.0)
    mid = 0.5 * (mid + np.swapaxes(mid, -1, -2))
    w, v = np.linalg.eigh(mid)
    definite = finite & (w[:, -1] < 0)
    scale = 1.0 / np.sqrt(np.where(definite[:, None], -w, 1.0))
    S = np.einsum("nij,nj,nkj->nik", v, scale, v)
    S_iv = Interval(S, S)
    H = matmul(matmul(S_iv, Interval(np.where(finite[:, None, None], lo, 0.0),
                                     np.where(finite[:, None, None], hi, 0.0))), S_iv)
    magnitude = np.maximum(np.abs(H.lo), np.abs(H.hi))
    off = magnitude.copy()
    off[:, range(n), range(n)] = 0.0
    # weights: any x > 0 is sound; the Perron vector of off + diag(hi_ii − min hi) minimises the largest row ratio
    # (Collatz–Wielandt), which makes the test as sharp as Weyl's bound with the Perron bound of the radius
    top = H.hi[:, range(n), range(n)]
    shifted = off.copy()
    shifted[:, range(n), range(n)] = np.where(np.isfinite(top), top - np.min(top, axis=1, keepdims=True), 0.0)
    x = np.abs(np.linalg.eigh(0.5 * (shifted + np.swapaxes(shifted, -1, -2)))[1][:, :, -1]) + 1e-9
    eps = np.finfo(float).eps
    row = np.einsum("nij,nj->ni", off, x) * (1 + 4 * (n + 1) * eps) + 1e-300
    diagonal = H.hi[:, range(n), range(n)] * x
    diagonal = np.where(diagonal < 0, diagonal * (1 - 4 * eps), diagonal * (1 + 4 * eps))
    return definite & np.all(diagonal + row < 0, axis=-1)
