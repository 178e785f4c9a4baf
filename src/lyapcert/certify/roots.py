"""Certified enclosure of every root of F: R^n -> R^n in a box (Krawczyk).

For a cell X with midpoint m and Y ≈ J(m)⁻¹, the Krawczyk operator
K(X) = m − Y F(m) + (I − Y J(X))(X − m) satisfies: every root in X lies in
K(X); if K(X) ⊂ int X there is exactly one root in X; if K(X) ∩ X = ∅ there
is none. Cells are tested inflated by 10 % (overlapping their neighbours), so
a root on a cell boundary is still certified. A cover is complete when every
cell is excluded or resolved; then the certified roots are all the roots.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import sympy

from lyapcert.certify.interval import Interval, compile_interval
from lyapcert.certify.region import Box, CoverStats
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances

__all__ = ["RootBox", "RootOutcome", "enclose_roots"]

_INFLATION = 1.1


@dataclass
class RootBox:
    lower: list  # K(X'): contains exactly one root
    upper: list
    cell_lower: list  # the inflated cell X' in which that root is unique
    cell_upper: list

    @property
    def midpoint(self):
        return [0.5 * (a + b) for a, b in zip(self.lower, self.upper)]

    def contains(self, point) -> bool:
        return all(a <= p <= b for a, b, p in zip(self.lower, self.upper, point))

    def to_dict(self):
        return {"lower": self.lower, "upper": self.upper, "unique_in": [self.cell_lower, self.cell_upper]}


@dataclass
class RootOutcome:
    status: str  # "complete" (every root certified) or "incomplete" (budget)
    roots: list = field(default_factory=list)  # distinct RootBox
    stats: CoverStats = field(default_factory=CoverStats)


def _interval_matvec(M, v):
    """M: n x n list of Interval, v: list of Interval -> list of Interval."""
    n = len(v)
    out = []
    for i in range(n):
        total = M[i][0] * v[0]
        for j in range(1, n):
            total = total + M[i][j] * v[j]
        out.append(total)
    return out


def enclose_roots(F, box: Box, *, tolerances: Tolerances = DEFAULT_TOLERANCES, min_width: float = 1e-9,
                  progress=None) -> RootOutcome:
    F = sympy.Matrix(F)
    symbols = list(box.symbols)
    n = len(symbols)
    J = F.jacobian(symbols)
    f_iv = compile_interval(list(F), symbols)
    j_iv = compile_interval(list(J), symbols)
    lo0, hi0 = box.float_bounds
    volume0 = float(np.prod(hi0 - lo0))
    lo, hi = lo0[None, :].copy(), hi0[None, :].copy()
    stats = CoverStats()
    found: list[RootBox] = []
    start = time.perf_counter()
    depth = 0
    krawczyk = _KrawczykOperator(f_iv, j_iv, n)
    while lo.shape[0]:
        stats.cells += lo.shape[0]
        cells = [Interval(lo[:, i], hi[:, i]) for i in range(n)]
        values = f_iv(*cells)
        excluded = np.zeros(lo.shape[0], dtype=bool)
        for v in values:
            excluded |= (v.lo > 0) | (v.hi < 0)
        mid = 0.5 * (lo + hi)
        rad = 0.5 * (hi - lo) * _INFLATION
        xlo, xhi = mid - rad, mid + rad
        klo, khi, good = krawczyk(xlo, xhi)
        inside = good & np.all((klo > xlo) & (khi < xhi), axis=1)
        disjoint = good & np.any((khi < xlo) | (klo > xhi), axis=1)
        resolved = ~excluded & inside
        if resolved.any():
            rlo, rhi = krawczyk.contract(klo[resolved], khi[resolved])
        for r, i in enumerate(np.flatnonzero(resolved)):
            candidate = RootBox(rlo[r].tolist(), rhi[r].tolist(), xlo[i].tolist(), xhi[i].tolist())
            if not any(_same_root(candidate, other) for other in found):
                found.append(candidate)
        done = excluded | disjoint | resolved
        lo, hi = lo[~done], hi[~done]
        if not lo.shape[0]:
            break
        too_small = np.max(hi - lo, axis=1) < min_width
        if too_small.any() or stats.cells + 2 * lo.shape[0] > tolerances.region_max_cells:  # cells, never seconds
            stats.undecided_cells = int(lo.shape[0])
            stats.undecided_volume_fraction = float(np.prod(hi - lo, axis=1).sum() / volume0)
            stats.stopped_by = "minimum width" if too_small.any() else "budget"
            stats.seconds = time.perf_counter() - start
            return RootOutcome("incomplete", found, stats)
        axis = np.argmax(hi - lo, axis=1)
        rows = np.arange(lo.shape[0])
        # split slightly off-centre so symmetric boxes do not put roots such as 0 on cell faces
        split = lo[rows, axis] + 0.4873 * (hi[rows, axis] - lo[rows, axis])
        lo_right, hi_left = lo.copy(), hi.copy()
        lo_right[rows, axis] = split
        hi_left[rows, axis] = split
        lo, hi = np.vstack([lo, lo_right]), np.vstack([hi_left, hi])
        depth += 1
        stats.max_depth = depth
        if progress:
            progress(f"root cover depth {depth}, {lo.shape[0]} open cells")
    stats.seconds = time.perf_counter() - start
    stats.stopped_by = "covered"
    return RootOutcome("complete", found, stats)


class _KrawczykOperator:
    """Vectorised K(X) for many boxes at once."""

    def __init__(self, f_iv, j_iv, n):
        self.f_iv, self.j_iv, self.n = f_iv, j_iv, n

    def __call__(self, xlo, xhi):
        n = self.n
        mid = 0.5 * (xlo + xhi)
        jac = self.j_iv(*[Interval(xlo[:, i], xhi[:, i]) for i in range(n)])
        jac_mid = self.j_iv(*[Interval(mid[:, i]) for i in range(n)])
        jm = np.stack([0.5 * (e.lo + e.hi) for e in jac_mid], axis=1).reshape(-1, n, n)
        with np.errstate(all="ignore"):
            good = np.isfinite(jm).all(axis=(1, 2)) & (np.abs(np.linalg.det(np.nan_to_num(jm))) > 1e-300)
            Y = np.where(good[:, None, None], np.linalg.inv(np.where(good[:, None, None], np.nan_to_num(jm), np.eye(n))), 0.0)
        f_mid = self.f_iv(*[Interval(mid[:, i]) for i in range(n)])
        Yiv = [[Interval(Y[:, i, j]) for j in range(n)] for i in range(n)]
        YF = _interval_matvec(Yiv, f_mid)
        Jiv = [[jac[i * n + j] for j in range(n)] for i in range(n)]
        YJ = [[None] * n for _ in range(n)]
        for i in range(n):
            for j in range(n):
                total = Yiv[i][0] * Jiv[0][j]
                for k in range(1, n):
                    total = total + Yiv[i][k] * Jiv[k][j]
                YJ[i][j] = Interval(float(i == j)) - total
        offset = [Interval(xlo[:, i] - mid[:, i], xhi[:, i] - mid[:, i]) for i in range(n)]
        correction = _interval_matvec(YJ, offset)
        K = [Interval(mid[:, i]) - YF[i] + correction[i] for i in range(n)]
        klo = np.stack([k.lo for k in K], axis=1)
        khi = np.stack([k.hi for k in K], axis=1)
        return klo, khi, good

    def contract(self, lo, hi, iterations: int = 30):
        """Iterate X <- K(X) ∩ X on boxes known to contain a root (stays sound)."""
        for _ in range(iterations):
            klo, khi, good = self(lo, hi)
            new_lo = np.where(good[:, None], np.maximum(lo, klo), lo)
            new_hi = np.where(good[:, None], np.minimum(hi, khi), hi)
            if np.all(new_hi - new_lo >= 0.999 * (hi - lo)):
                lo, hi = new_lo, new_hi
                break
            lo, hi = new_lo, new_hi
        return lo, hi


def _same_root(a: RootBox, b: RootBox) -> bool:
    """a's root lies in b's uniqueness cell (or vice versa): then they are the same root."""
    inside_b = all(bl <= al and ah <= bh for al, ah, bl, bh in zip(a.lower, a.upper, b.cell_lower, b.cell_upper))
    inside_a = all(al <= bl and bh <= ah for al, ah, bl, bh in zip(a.cell_lower, a.cell_upper, b.lower, b.upper))
    return inside_b or inside_a
