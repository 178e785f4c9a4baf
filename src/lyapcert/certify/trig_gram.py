"""Gram matrices of quadratic forms whose coefficients are trigonometric of degree one in each of g angles.

A form wᵀ F(θ) w with F(θ) = Σ_{m,m'} φ_m(θ) φ_m'(θ) F_{m,m'}, where φ runs over the 3^g products of
(1, cos θ_a, sin θ_a), is zᵀ F z with z = φ(θ) ⊗ w. Its values are fixed by the "harmonic coefficients"
C_h = Σ_{m,m'} c(m, m', h) F_{m,m'}, one w×w matrix per product of (1, cos θ_a, sin θ_a, cos 2θ_a, sin 2θ_a)
(cos² = (1 + cos 2θ)/2, sin² = (1 − cos 2θ)/2, cos·sin = sin 2θ/2). Two Gram matrices with the same harmonic
coefficients give the same form, and one that is positive semidefinite proves the form nonnegative, for every θ.

``harmonic_map`` is that linear map as a matrix on the row-major vector of the Gram matrix, keeping the upper
triangle of each symmetric C_h. Its entries are 1, ±1/2 and their products: dyadic, so exact in floating point.
Every harmonic is bounded by 1 in absolute value, and |φ(θ)|² = 2^g for every θ.
"""

from __future__ import annotations

import itertools
from functools import lru_cache

import numpy as np

__all__ = ["monomials", "harmonic_map"]

# (a, b) -> [(harmonic, coefficient)] for one angle: 0 = 1, 1 = cos, 2 = sin; harmonics 3 = cos 2θ, 4 = sin 2θ
_PRODUCT = {
    (0, 0): ((0, 1.0),), (0, 1): ((1, 1.0),), (0, 2): ((2, 1.0),),
    (1, 1): ((0, 0.5), (3, 0.5)), (2, 2): ((0, 0.5), (3, -0.5)), (1, 2): ((4, 0.5),),
}


def _product(a: int, b: int):
    return _PRODUCT[(min(a, b), max(a, b))]


@lru_cache(maxsize=None)
def monomials(angles: int) -> tuple:
    """The 3^g exponent tuples (0: 1, 1: cos, 2: sin per angle); index m of a tuple is Σ_a e_a 3^a."""
    return tuple(tuple(reversed(e)) for e in itertools.product(range(3), repeat=angles))


@lru_cache(maxsize=None)
def harmonic_map(angles: int, width: int) -> np.ndarray:
    """The matrix A with A·vec(F) = the upper triangles of every C_h, h over 5^g harmonics (row-major)."""
    basis = monomials(angles)
    count = len(basis)
    harmonics = {h: k for k, h in enumerate(itertools.product(range(5), repeat=angles))}
    upper = [(i, j) for i in range(width) for j in range(i, width)]
    rows = len(harmonics) * len(upper)
    A = np.zeros((rows, (count * width) ** 2))
    size = count * width
    for m, em in enumerate(basis):
        for mp, emp in enumerate(basis):
            for terms in itertools.product(*(_product(a, b) for a, b in zip(em, emp))):
                h = tuple(t[0] for t in terms)
                coefficient = float(np.prod([t[1] for t in terms]))
                for u, (i, j) in enumerate(upper):
                    row = harmonics[h] * len(upper) + u
                    # the (i, j) entry of C_h collects F[(m, i), (m', j)]; symmetric F makes C_h symmetric
                    A[row, (m * width + i) * size + mp * width + j] += coefficient
    return A
