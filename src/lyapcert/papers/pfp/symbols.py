"""Symbols and exact helpers shared by the paper-001 checks: the unit-sphere reduction, the symbolic
state of the loop and polynomial zero tests."""

from __future__ import annotations

import sympy

__all__ = ["QH", "NU", "PH", "IW", "WT", "SZ", "unit_reduce", "is_zero_vector", "z_symbols", "rat"]

QH = sympy.symbols("etah epsh1:4", real=True)  # q̂ = (η̂, ε̂)
NU = sympy.symbols("omega1:4 v1:4", real=True)
PH = sympy.symbols("ph1:4", real=True)
IW = sympy.symbols("Iw1:7", real=True)
WT = sympy.symbols("wt1:7", real=True)
SZ = sympy.symbols("s1:7", real=True)


def rat(value) -> sympy.Rational:
    return sympy.Rational(value.numerator, value.denominator) if hasattr(value, "numerator") else sympy.Rational(value)


def unit_reduce(expr, q=QH):
    """Remainder of a polynomial modulo η² + |ε|² − 1 (monic in η): zero iff the identity holds on the sphere."""
    expr = sympy.expand(expr)
    if expr == 0:
        return expr
    constraint = q[0] ** 2 + q[1] ** 2 + q[2] ** 2 + q[3] ** 2 - 1
    numerator, denominator = sympy.fraction(sympy.together(expr))
    return sympy.expand(sympy.rem(sympy.expand(numerator), constraint, q[0]))


def is_zero_vector(vector, *, on_sphere: bool = False, q=QH) -> bool:
    for entry in vector:
        value = unit_reduce(entry, q) if on_sphere else sympy.expand(entry)
        if value != 0:
            return False
    return True


def z_symbols():
    """(ν, ε̂, p̂, s, w̃) as 24 symbols, with η̂."""
    return list(NU) + list(QH[1:]) + list(PH) + list(SZ) + list(WT), QH[0]
