"""Bernstein enclosures of polynomials over boxes, for branch and bound.

A polynomial p of degree d = (d1, …, dn) on a box is written in the tensor Bernstein basis of that box; its
coefficients b_I bound its range: min b_I <= p <= max b_I on the box, with equality at the corners (the corner
coefficients are p's values there). Halving a cell along one axis is de Casteljau's algorithm at t = 1/2,
which only averages neighbouring coefficients.

Soundness model. The coefficients of the root box are computed exactly in rationals (from the polynomial's
rational coefficients and the rational box) and rounded outward to float intervals. De Casteljau at t = 1/2 is
a linear map S with nonnegative entries C(r, j)/2^r (exact in floats) whose rows sum to 1, so S·lo <= S·b <= S·hi
for every b in [lo, hi]. Each float dot product of k terms is within γ_k·max|x| of the exact one (Higham, §3.1),
and that bound, doubled, is subtracted from the lower ends and added to the upper ends before they are rounded
outward: every coefficient of every cell is an interval holding the exact Bernstein coefficient of that cell.
The coefficient a child shares with its parent at their common corner is copied, so corner values stay exact.
The cells' float bounds are rounded midpoints of the exact halvings; callers allow for that drift where a
cell's position decides it (a ball, a neighbourhood), and a witness is confirmed at its own float point.

Only polynomials with rational coefficients in the given symbols are taken (``bernstein_form`` returns None
otherwise); the root box is the outward float enclosure of the claim's box, which holds it.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from fractions import Fraction
from math import comb

import numpy as np
import sympy

__all__ = ["BernsteinForm", "bernstein_form", "cell_range", "children_per_cell", "halve", "halve_every_axis",
           "corners_farthest_first", "polynomial_degrees", "split_cells", "MAX_COVER_COEFFICIENTS",
           "past_coefficient_budget"]

#: interval coefficients one Bernstein cover computes in all (its cells times the coefficients of a cell): a
#: polynomial with many coefficients gets fewer cells, so the cover's time and memory stay bounded whatever the
#: degrees (at this budget, measured: at most about 1 GB and 20 s); past it the cover stops undecided, as it does
#: at its cell budget
MAX_COVER_COEFFICIENTS = 2**25

_INF = np.inf
_UNIT = np.finfo(float).eps / 2  # unit roundoff of round-to-nearest doubles
_TINY = np.finfo(float).smallest_subnormal
_OUTWARD = np.array([-_INF, _INF])  # lo rounds down, hi up


@dataclass(frozen=True)
class BernsteinForm:
    """The Bernstein coefficients of a polynomial on the root box [root_lo, root_hi] (float bounds, each an
    exact rational), as outward-rounded intervals, shape (d1 + 1, …, dn + 1)."""

    degrees: tuple
    coefficients: np.ndarray  # [0] lower, [1] upper ends, each of shape (d1 + 1, …, dn + 1)
    root_lo: np.ndarray
    root_hi: np.ndarray

    @functools.cached_property
    def corner_index(self) -> np.ndarray:
        """Where the 2^n corner coefficients (the values at the cell's corners) sit in a flattened tensor."""
        grid = np.array(np.meshgrid(*[[0, d] for d in self.degrees], indexing="ij")).reshape(len(self.degrees), -1)
        return np.ravel_multi_index(grid, tuple(d + 1 for d in self.degrees))


def polynomial_degrees(expr, symbols) -> tuple | None:
    """The degree of ``expr`` in each symbol, or None when it is not a polynomial with rational coefficients."""
    terms = polynomial_terms(expr, symbols)
    if terms is None:
        return None
    return tuple(max((m[i] for m in terms), default=0) for i in range(len(symbols)))


def polynomial_terms(expr, symbols) -> dict | None:
    """{exponent tuple: Fraction} of a polynomial with rational coefficients in ``symbols``, or None when the
    expression is not one (a function of the variables, a symbol that is not among them, an irrational
    coefficient)."""
    try:
        if not expr.is_polynomial(*symbols):
            return None
        poly = sympy.Poly(expr, *symbols)
    except (sympy.PolynomialError, sympy.GeneratorsError, TypeError, ValueError):
        return None
    if not (poly.domain.is_ZZ or poly.domain.is_QQ):
        return None
    return {monomial: Fraction(int(c.p), int(c.q)) for monomial, c in
            ((m, sympy.Rational(c)) for m, c in poly.terms())}


def _axis_matrix(degree: int, a: Fraction, b: Fraction) -> list:
    """The exact map from the power coefficients in x along one axis to the Bernstein coefficients of that axis on
    [a, b]: x = a + w t, then t^j = Σ_{i>=j} C(i, j)/C(d, j) B_i(t)."""
    w = b - a
    shift = [[Fraction(comb(k, j)) * a ** (k - j) * w ** j if j <= k else Fraction(0) for k in range(degree + 1)]
             for j in range(degree + 1)]  # t^j coefficient of (a + w t)^k
    to_bernstein = [[Fraction(comb(i, j), comb(degree, j)) if j <= i else Fraction(0) for j in range(degree + 1)]
                    for i in range(degree + 1)]
    return [[sum(to_bernstein[i][j] * shift[j][k] for j in range(degree + 1)) for k in range(degree + 1)]
            for i in range(degree + 1)]


def _outward(values: np.ndarray):
    """Float intervals [lo, hi] holding each exact Fraction of an object array."""
    flat = values.ravel()
    lo = np.empty(flat.size)
    hi = np.empty(flat.size)
    for k, v in enumerate(flat):
        f = float(v)
        exact = Fraction(f) if np.isfinite(f) else None
        lo[k] = f if exact is not None and exact <= v else np.nextafter(f, -_INF)
        hi[k] = f if exact is not None and exact >= v else np.nextafter(f, _INF)
    return lo.reshape(values.shape), hi.reshape(values.shape)


def bernstein_form(expr, symbols, root_lo, root_hi, degrees: tuple | None = None) -> BernsteinForm | None:
    """The Bernstein form of ``expr`` on the float box [root_lo, root_hi], or None when ``expr`` is not a
    polynomial with rational coefficients in ``symbols`` (or has a degree above the one asked for). ``degrees``
    asks for a basis of at least those degrees, so that forms of several polynomials share one tensor shape.
    Kept per process: a region search asks about the same polynomial on the same box many times."""
    key = (expr, tuple(symbols), tuple(map(float, root_lo)), tuple(map(float, root_hi)),
           None if degrees is None else tuple(degrees))
    try:
        hash(key)
    except TypeError:
        return _bernstein_form.__wrapped__(*key)
    return _bernstein_form(*key)


@functools.lru_cache(maxsize=256)
def _bernstein_form(expr, symbols: tuple, root_lo: tuple, root_hi: tuple, at_least: tuple | None = None):
    terms = polynomial_terms(expr, symbols)
    if terms is None:
        return None
    n = len(symbols)
    degrees = tuple(max((m[i] for m in terms), default=0) for i in range(n))
    if at_least is not None:
        degrees = tuple(max(d, e) for d, e in zip(degrees, at_least))
    coefficients = np.full(tuple(d + 1 for d in degrees), Fraction(0), dtype=object)
    for monomial, c in terms.items():
        coefficients[monomial] = c
    for axis, degree in enumerate(degrees):
        matrix = np.array(_axis_matrix(degree, Fraction(root_lo[axis]), Fraction(root_hi[axis])), dtype=object)
        coefficients = np.moveaxis(np.tensordot(matrix, coefficients, axes=([1], [axis])), 0, axis)
    return BernsteinForm(degrees, np.stack(_outward(coefficients)), np.array(root_lo, dtype=float), np.array(root_hi, dtype=float))


@functools.lru_cache(maxsize=64)
def _halving_matrix(degree: int) -> np.ndarray:
    """De Casteljau at t = 1/2 as one linear map: rows 0…d give the left half's coefficients, rows d+1…2d+1 the
    right half's. Entries C(r, j)/2^r are exact in floats, nonnegative, and each row sums to 1."""
    left = [[comb(r, j) / 2.0**r if j <= r else 0.0 for j in range(degree + 1)] for r in range(degree + 1)]
    right = [row[::-1] for row in left[::-1]]
    return np.array(left + right)


def _widened(product, error):
    """Float products (lo/hi on the leading axis) moved out by their error bound, then rounded outward."""
    product[0] -= error[0]
    product[1] += error[1]
    return np.nextafter(product, _OUTWARD.reshape((2,) + (1,) * (product.ndim - 1)))


def halve(coefficients, axis: int):
    """Both halves at t = 1/2 along tensor ``axis`` (counting the two leading axes: lo/hi and cell) of a batch
    of interval coefficient tensors ``coefficients[0] <= b <= coefficients[1]``: (left halves, right halves), each
    in the same layout.

    The halving matrix S is nonnegative, so S·lo <= S·b <= S·hi for every b in [lo, hi]. Each float dot product
    of k = d + 1 terms is within γ_k·(S|x|) of the exact one, γ_k = k·u/(1 − k·u), in any summation order,
    with or without fused multiply-adds (Higham, Accuracy and Stability, §3.1). The rows of S sum to 1, so
    γ_k·max|x| bounds it; that bound is doubled (it is itself computed in floats), an underflow allowance
    added, and the result rounded outward."""
    shape = coefficients.shape
    k = shape[axis]
    before, after = math.prod(shape[:axis]), math.prod(shape[axis + 1:])
    matrix = _halving_matrix(k - 1)
    gamma = k * _UNIT / (1 - k * _UNIT)
    x = coefficients.reshape(before, k, after)
    # each row of S sums to 1, so γ_k·(S|x|) <= γ_k·max|x| over the row's inputs
    error = (2 * gamma) * np.abs(x).max(axis=1, keepdims=True) + k * _TINY
    product = _widened((matrix @ x).reshape(2, -1, 2 * k, after), error.reshape(2, -1, 1, after))
    # the first coefficient of the left half and the last of the right are the parent's own (the value at that
    # corner): copied, not recomputed, they stay exact
    x = x.reshape(2, -1, k, after)
    product[:, :, 0], product[:, :, 2 * k - 1] = x[:, :, 0], x[:, :, k - 1]
    return (product[:, :, :k].reshape(shape), product[:, :, k:].reshape(shape))


@functools.lru_cache(maxsize=64)
def _level_map(degrees: tuple):
    """Halving along every axis at once, as one nonnegative linear map on the flattened coefficients: the
    Kronecker product of the axes' halving matrices, rows grouped by child (2^n blocks of K rows, child c's
    corner bits being ``bits[c]``). Also the rows that are unit vectors (a child's coefficient equal to one of
    the parent's: its shared corner), so that they can be copied exactly."""
    n = len(degrees)
    per_axis = [_halving_matrix(d).reshape(2, d + 1, d + 1) for d in degrees]  # [half][row][column]
    bits = np.array(list(np.ndindex(*(2,) * n)), dtype=bool).reshape(-1, n)
    blocks = []
    for child in bits:
        block = np.ones((1, 1))
        for axis, half in enumerate(child):
            block = np.kron(block, per_axis[axis][int(half)])
        blocks.append(block)
    matrix = np.vstack(blocks)
    unit = (np.count_nonzero(matrix, axis=1) == 1) & (matrix.max(axis=1) == 1.0)
    return matrix, np.flatnonzero(unit), np.argmax(matrix[unit], axis=1), bits


def halve_every_axis(coefficients, cell_lo, cell_hi, degrees: tuple):
    """Each cell of a batch cut into its 2^n halves along every axis at once, with the rounding of ``halve``:
    (coefficients, cell_lo, cell_hi) of the children, each cell's children consecutive."""
    matrix, unit_rows, unit_sources, bits = _level_map(degrees)
    count, size = coefficients.shape[1], matrix.shape[1]
    stacked = coefficients.shape[2:-len(degrees)]  # several polynomials of each cell, halved alike
    flat = coefficients.reshape(2, -1, size)
    gamma = size * _UNIT / (1 - size * _UNIT)
    # each row of the map sums to 1, so γ_K·(M|b|) <= γ_K·max|b| over the parent's coefficients
    error = (2 * gamma) * np.abs(flat).max(axis=2, keepdims=True) + size * _TINY
    product = _widened(flat @ matrix.T, error)
    product[:, :, unit_rows] = flat[:, :, unit_sources]
    if stacked:  # (lo/hi, cell, polynomial, child, …) to (lo/hi, cell, child, polynomial, …)
        product = product.reshape((2, count, math.prod(stacked), len(bits), size)).swapaxes(2, 3)
    children = product.reshape((2, count * len(bits)) + coefficients.shape[2:])
    middle = 0.5 * (cell_lo + cell_hi)
    child_lo = np.where(bits[None], middle[:, None], cell_lo[:, None]).reshape(-1, cell_lo.shape[1])
    child_hi = np.where(bits[None], cell_hi[:, None], middle[:, None]).reshape(-1, cell_lo.shape[1])
    return children, child_lo, child_hi


def cell_range(coefficients):
    """Per cell of a batch: a rigorous (lower, upper) of the polynomial over the cell."""
    flat = coefficients.reshape(2, coefficients.shape[1], -1)
    return flat[0].min(axis=1), flat[1].max(axis=1)


def choose_axes(coefficients, widths):
    """Per cell, the axis to halve: the one along which the coefficients vary most (their largest difference
    times the degree bounds the partial derivative's range in the cell's own scale), ties to the widest side.
    Axes of degree 0 never vary and are never chosen unless every axis is constant."""
    mid = 0.5 * (coefficients[0] + coefficients[1])
    n = mid.ndim - 1
    scores = np.zeros((mid.shape[0], n))
    for axis in range(n):
        degree = mid.shape[axis + 1] - 1
        if degree:
            step = np.abs(np.diff(mid, axis=axis + 1))
            scores[:, axis] = degree * step.reshape(mid.shape[0], -1).max(axis=1)
    scores = np.where(np.isfinite(scores), scores, 1e300)
    return np.argmax(scores + 1e-300 * widths, axis=1)


#: up to this many variables every cell is halved along every axis at each level: fewer levels, each of them
#: costing numpy's fixed overhead, at the price of some cells that one halving would have settled
SPLIT_ALL_UP_TO = 3


def _halve_along(coefficients, cell_lo, cell_hi, axis: int, first: int):
    left, right = halve(coefficients, first + axis)
    middle = 0.5 * (cell_lo[:, axis] + cell_hi[:, axis])
    left_hi, right_lo = cell_hi.copy(), cell_lo.copy()
    left_hi[:, axis], right_lo[:, axis] = middle, middle
    return (np.concatenate([left, right], axis=1), np.concatenate([cell_lo, right_lo]),
            np.concatenate([left_hi, cell_hi]))


def split_cells(coefficients, cell_lo, cell_hi, degrees: tuple, steering=None):
    """The next level of a Bernstein cover: every cell halved along every axis (up to SPLIT_ALL_UP_TO
    variables), or along the axis ``choose_axes`` picks from ``steering`` (a (lo/hi, cell, …) coefficient batch;
    by default ``coefficients`` itself). Returns (coefficients, cell_lo, cell_hi) of the children. The tensor
    axes of the variables are the last len(degrees) of ``coefficients``."""
    n = len(degrees)
    first = coefficients.ndim - n
    if n <= SPLIT_ALL_UP_TO:
        return halve_every_axis(coefficients, cell_lo, cell_hi, degrees)
    axes = choose_axes(coefficients if steering is None else steering, cell_hi - cell_lo)
    parts = [_halve_along(coefficients[:, axes == axis], cell_lo[axes == axis], cell_hi[axes == axis], axis, first)
             for axis in range(n) if (axes == axis).any()]
    return tuple(np.concatenate(x, axis=a) for x, a in zip(zip(*parts), (1, 0, 0)))


def corners_farthest_first(lo, hi):
    """The 2^n corners of the cell [lo, hi], farthest from 0 first."""
    corners = lo + np.array(list(np.ndindex(*(2,) * lo.size))) * (hi - lo)
    return list(corners[np.argsort(-np.linalg.norm(corners, axis=1))])


def children_per_cell(n: int) -> int:
    return 2**n if n <= SPLIT_ALL_UP_TO else 2


def past_coefficient_budget(cells: int, coefficients) -> bool:
    """Would ``cells`` cells in all, of the coefficient tensors of ``coefficients`` (lo/hi, cell, …), pass
    MAX_COVER_COEFFICIENTS?"""
    per_cell = math.prod(coefficients.shape[2:])
    return cells * per_cell > MAX_COVER_COEFFICIENTS

