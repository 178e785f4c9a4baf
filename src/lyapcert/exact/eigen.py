"""Exact rational brackets of extreme eigenvalues of rational symmetric matrices.

``lambda_min_bracket(Q)`` returns rationals lo <= λmin(Q) <= hi with two
exact certificates: Q − lo·I = L D Lᵀ with D > 0 (so λmin > lo), and a
rational x with xᵀ(Q − hi·I)x <= 0 (so λmin <= hi).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from lyapcert.exact.rational import fraction_matrix, positive_definite_certificate

__all__ = ["Bracket", "lambda_min_bracket", "lambda_max_bracket", "spectral_norm_bracket"]


@dataclass(frozen=True)
class Bracket:
    lower: Fraction
    upper: Fraction
    certificates: tuple  # (certificate of lower, certificate of upper)

    def to_dict(self):
        return {"lower": self.lower, "upper": self.upper}

    def __neg__(self):
        return Bracket(-self.upper, -self.lower, self.certificates[::-1])


def _negate(Q):
    return [[-v for v in row] for row in Q]


def lambda_min_bracket(Q, relative_width: float = 1e-12, label: str = "") -> Bracket:
    Q = fraction_matrix(Q)
    n = len(Q)
    A = np.array([[float(v) for v in row] for row in Q])
    estimate = float(np.linalg.eigvalsh(A)[0])
    scale = max(1.0, float(np.abs(A).max()))
    width = relative_width * scale
    for _ in range(40):
        lo = Fraction(estimate - width).limit_denominator(10**15)
        hi = Fraction(estimate + width).limit_denominator(10**15)
        ok_lo, cert_lo = positive_definite_certificate(Q, lo, label=f"{label} λmin > lower")
        ok_hi, cert_hi = positive_definite_certificate(Q, hi, label=f"{label} λmin <= upper")
        if ok_lo and not ok_hi:
            return Bracket(lo, hi, (cert_lo, cert_hi))
        width *= 10
    raise ArithmeticError(f"could not bracket λmin of a {n}x{n} matrix")


def lambda_max_bracket(Q, relative_width: float = 1e-12, label: str = "") -> Bracket:
    return -lambda_min_bracket(_negate(fraction_matrix(Q)), relative_width, label=f"{label} (negated)")


def spectral_norm_bracket(Q, relative_width: float = 1e-12, label: str = "") -> Bracket:
    """‖Q‖₂ = max(λmax(Q), −λmin(Q)) for symmetric Q."""
    top = lambda_max_bracket(Q, relative_width, label)
    bottom = -lambda_min_bracket(Q, relative_width, label)  # bracket of −λmin
    lower = max(top.lower, bottom.lower)
    upper = max(top.upper, bottom.upper)
    return Bracket(lower, upper, top.certificates + bottom.certificates)
