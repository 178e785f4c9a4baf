"""Exact Hurwitz stability of a rational matrix: Routh array of its
characteristic polynomial in exact rationals (no floating point, no eigenvalues)."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import sympy
from sympy.polys.matrices import DomainMatrix

__all__ = ["hurwitz_verdict", "right_half_plane"]


def _routh_first_column(coefficients):
    """First column of the Routh array; None if a zero pivot occurs (marginal case)."""
    n = len(coefficients) - 1
    rows = [coefficients[0::2], coefficients[1::2]]
    width = len(rows[0])
    rows = [r + [Fraction(0)] * (width - len(r)) for r in rows]
    for _ in range(n - 1):
        upper, lower = rows[-2], rows[-1]
        if lower[0] == 0:
            return None
        new = [(lower[0] * upper[j + 1] - upper[0] * lower[j + 1]) / lower[0] for j in range(width - 1)] + [Fraction(0)]
        rows.append(new)
    return [r[0] for r in rows[: n + 1]]


def hurwitz_verdict(matrix) -> dict:
    """{'stable': True/False/None, 'first_column', 'charpoly', 'eigenvalues' (float, for the report)}.

    stable is True iff every Routh first-column entry is positive (all eigenvalues
    in the open left half-plane), False if a sign change or a non-positive
    coefficient shows an eigenvalue with Re ≥ 0, None for a zero pivot.
    """
    M = sympy.Matrix(matrix).applyfunc(lambda e: e if e.is_Rational else sympy.nsimplify(e))
    if all(e.is_Rational for e in M):  # over ℚ: DomainMatrix's charpoly, the same exact coefficients, faster
        coefficients = [Fraction(int(c.numerator), int(c.denominator))
                        for c in DomainMatrix.from_Matrix(M).convert_to(sympy.QQ).charpoly()]
    else:
        lam = sympy.Symbol("lambda")
        poly = sympy.Poly(M.charpoly(lam).as_expr(), lam)
        coefficients = [Fraction(int(sympy.fraction(c)[0]), int(sympy.fraction(c)[1])) for c in poly.all_coeffs()]
    if coefficients[0] < 0:
        coefficients = [-c for c in coefficients]
    eigenvalues = np.linalg.eigvals(np.array(M.evalf(30).tolist(), dtype=float))
    if any(c <= 0 for c in coefficients):
        stable, column = False, None
    else:
        column = _routh_first_column(coefficients)
        stable = None if column is None else all(c > 0 for c in column)
    return {"stable": stable, "first_column": [str(c) for c in column] if column else None,
            "charpoly": [str(c) for c in coefficients],
            "eigenvalues": [complex(e) for e in eigenvalues],
            "max_real_part": float(max(e.real for e in eigenvalues))}


def right_half_plane(verdict: dict) -> bool:
    """Does a hurwitz_verdict show, exactly, an eigenvalue with Re > 0? A negative coefficient of the characteristic
    polynomial (its leading coefficient positive) or a sign change in a complete Routh column does. A zero
    coefficient or pivot alone leaves an eigenvalue on the imaginary axis possible: not Hurwitz, but not shown
    unstable either (the linearisation then decides nothing)."""
    if any(Fraction(c) < 0 for c in verdict["charpoly"]):
        return True
    column = verdict["first_column"]
    return column is not None and any(Fraction(c) < 0 for c in column)
