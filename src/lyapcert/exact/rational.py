"""Exact rational linear algebra for certificates.

Positive definiteness of a symmetric rational matrix is decided exactly by an
LDLᵀ factorisation over the rationals (no pivoting: the pivots are ratios of
leading principal minors, so Q ≻ 0 iff every pivot is > 0, Sylvester's
criterion). A failed pivot yields an exact rational vector x with xᵀQx ≤ 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import flint
import numpy as np
import sympy

from lyapcert.core.expression_reader import as_sympy

__all__ = [
    "to_fraction",
    "fraction_matrix",
    "ldl",
    "LdlOutcome",
    "positive_definite_certificate",
    "verify_psd_certificate",
    "quadratic_form",
    "parse_fraction",
    "fraction_text",
]


def to_fraction(value) -> Fraction:
    """Exact conversion of an int, float, Fraction or rational sympy number."""
    if isinstance(value, Fraction):
        return value
    if isinstance(value, (int, np.integer)):
        return Fraction(int(value))
    if isinstance(value, (float, np.floating)):
        return Fraction(float(value))
    value = as_sympy(value)
    if value.is_Rational:
        return Fraction(int(value.p), int(value.q))
    raise ValueError(f"{value} is not rational")


def parse_fraction(text: str) -> Fraction:
    return Fraction(text)


def fraction_text(value: Fraction) -> str:
    return f"{value.numerator}/{value.denominator}"


def fraction_matrix(matrix) -> list[list[Fraction]]:
    if isinstance(matrix, sympy.MatrixBase):
        return [[to_fraction(matrix[i, j]) for j in range(matrix.cols)] for i in range(matrix.rows)]
    return [[to_fraction(v) for v in row] for row in matrix]


@dataclass
class LdlOutcome:
    positive_definite: bool
    L: list  # unit lower triangular (rows computed so far)
    D: list  # pivots computed so far
    failed_index: int | None  # first pivot <= 0, if any
    witness: list | None  # exact x with xᵀQx = D[failed_index] <= 0


def ldl(Q: Sequence[Sequence[Fraction]]) -> LdlOutcome:
    """Exact LDLᵀ of a symmetric rational matrix; stops at the first pivot <= 0.

    W[i][m] = L[i][m]·D[m] is kept beside L, and zero entries are skipped: the LMI blocks are sparse, and
    exact rational sums do not depend on the order or grouping of their terms, so the factors are the ones
    the textbook recurrence gives. The arithmetic is FLINT's exact rationals (fmpq), several times faster than
    Python's Fraction on the LMI blocks; the factors come back as Fractions."""
    n = len(Q)
    Q = [[_fmpq(v) for v in row] for row in Q]
    zero, one = flint.fmpq(0), flint.fmpq(1)
    L = [[one if i == j else zero for j in range(n)] for i in range(n)]
    W = [[None] * n for _ in range(n)]
    D = []
    for k in range(n):
        row_k = [(m, L[k][m]) for m in range(k) if L[k][m]]
        pivot = Q[k][k] - sum((W[k][m] * l_km for m, l_km in row_k), zero)
        if pivot <= 0:
            # x = L^{-T} e_k restricted to the leading (k+1) block gives xᵀQx = pivot.
            x = [zero] * n
            x[k] = one
            for i in range(k - 1, -1, -1):
                x[i] = -sum((L[m][i] * x[m] for m in range(i + 1, k + 1) if L[m][i] and x[m]), zero)
            D.append(pivot)
            return LdlOutcome(False, _fractions2(L), _fractions(D), k, _fractions(x))
        D.append(pivot)
        for i in range(k + 1, n):
            total = Q[i][k] - sum((W[i][m] * l_km for m, l_km in row_k if L[i][m]), zero)
            if total:
                L[i][k] = total / pivot
                W[i][k] = total
    return LdlOutcome(True, _fractions2(L), _fractions(D), None, None)


def _fmpq(value: Fraction) -> flint.fmpq:
    value = value if isinstance(value, Fraction) else to_fraction(value)
    return flint.fmpq(value.numerator, value.denominator)


def _fractions(values) -> list[Fraction]:
    return [Fraction(int(v.p), int(v.q)) for v in values]


def _fractions2(rows) -> list[list[Fraction]]:
    return [_fractions(row) for row in rows]


def quadratic_form(Q, x) -> Fraction:
    n = len(Q)
    return sum(x[i] * Q[i][j] * x[j] for i in range(n) for j in range(n))


def _shifted(Q, shift: Fraction):
    n = len(Q)
    return [[Q[i][j] - (shift if i == j else 0) for j in range(n)] for i in range(n)]


def positive_definite_certificate(Q, shift: Fraction = Fraction(0), label: str = "") -> tuple[bool, dict]:
    """Decide Q - shift·I ≻ 0 exactly. Returns (holds, certificate-or-witness dict).

    The certificate stores Q, the shift and the LDLᵀ factors, so that a
    re-check verifies L·D·Lᵀ = Q - shift·I and D > 0 without any solver.
    """
    Q = fraction_matrix(Q)
    shift = to_fraction(shift)
    outcome = ldl(_shifted(Q, shift))
    if outcome.positive_definite:
        return True, {
            "type": "ldl-positive-definite",
            "label": label,
            "claim": "matrix - shift*I = L diag(D) L^T with every D > 0, hence matrix > shift*I",
            "matrix": [[fraction_text(v) for v in row] for row in Q],
            "shift": fraction_text(shift),
            "L": [[fraction_text(v) for v in row] for row in outcome.L],
            "D": [fraction_text(v) for v in outcome.D],
        }
    x = outcome.witness
    value = quadratic_form(_shifted(Q, shift), x)
    return False, {
        "type": "nonpositive-direction",
        "label": label,
        "claim": "x^T (matrix - shift*I) x <= 0, hence matrix is not > shift*I",
        "matrix": [[fraction_text(v) for v in row] for row in Q],
        "shift": fraction_text(shift),
        "x": [fraction_text(v) for v in x],
        "value": fraction_text(value),
    }


def verify_psd_certificate(cert: dict) -> bool:
    """Re-check an ``ldl-positive-definite`` or ``nonpositive-direction`` certificate exactly."""
    Q = [[parse_fraction(v) for v in row] for row in cert["matrix"]]
    n = len(Q)
    if any(len(row) != n for row in Q) or any(Q[i][j] != Q[j][i] for i in range(n) for j in range(n)):
        return False
    shift = parse_fraction(cert["shift"])
    S = _shifted(Q, shift)
    if cert["type"] == "ldl-positive-definite":
        L = [[parse_fraction(v) for v in row] for row in cert["L"]]
        D = [parse_fraction(v) for v in cert["D"]]
        if len(L) != n or len(D) != n or any(d <= 0 for d in D):
            return False
        for i in range(n):
            if L[i][i] != 1 or any(L[i][j] != 0 for j in range(i + 1, n)):
                return False
        for i in range(n):
            for j in range(n):
                if sum(L[i][m] * D[m] * L[j][m] for m in range(n)) != S[i][j]:
                    return False
        return True
    if cert["type"] == "nonpositive-direction":
        x = [parse_fraction(v) for v in cert["x"]]
        if len(x) != n or all(v == 0 for v in x):
            return False
        value = quadratic_form(S, x)
        return value <= 0 and value == parse_fraction(cert["value"])
    return False


def positive_semidefinite(Q) -> bool:
    """Exact Q ⪰ 0 by LDLᵀ with diagonal pivoting: a zero pivot must leave a zero Schur complement."""
    S = [list(row) for row in fraction_matrix(Q)]
    while S:
        n = len(S)
        k = max(range(n), key=lambda i: S[i][i])
        pivot = S[k][k]
        if pivot < 0:
            return False
        if pivot == 0:
            return all(v == 0 for row in S for v in row)
        rest = [i for i in range(n) if i != k]
        S = [[S[i][j] - S[i][k] * S[k][j] / pivot for j in rest] for i in rest]
    return True


def frobenius_inner(A, B) -> Fraction:
    return sum(a * b for row_a, row_b in zip(A, B) for a, b in zip(row_a, row_b))


def verify_infeasibility_certificate(cert: dict) -> bool:
    """Farkas certificate for {x : F_j(x) ⪰ 0 ∀j}, F_j(x) = A0_j + Σ_i x_i A_ij: blocks Z_j ⪰ 0 with
    Σ_j ⟨A_ij, Z_j⟩ = 0 for every i and Σ_j ⟨A0_j, Z_j⟩ < 0. No x can then exist, since
    0 <= Σ_j ⟨F_j(x), Z_j⟩ = Σ_j ⟨A0_j, Z_j⟩ < 0."""
    blocks = cert["blocks"]
    parse = lambda M: [[parse_fraction(v) for v in row] for row in M]  # noqa: E731
    Z = [parse(b["Z"]) for b in blocks]
    A0 = [parse(b["constant"]) for b in blocks]
    if not all(positive_semidefinite(z) for z in Z):
        return False
    for name in cert["variables"]:
        if sum(frobenius_inner(parse(b["coefficients"][name]), z) for b, z in zip(blocks, Z)) != 0:
            return False
    return sum(frobenius_inner(a, z) for a, z in zip(A0, Z)) < 0
