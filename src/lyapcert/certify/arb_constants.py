"""Exact real constants (sympy numbers: rationals, π, e, square roots, cos, sin, exp and log of them, their
sums, products and integer powers) as arb balls of python-flint: midpoint-radius enclosures whose radii FLINT
proves, transcendental functions included. Nothing here assumes the accuracy of a math library.
"""

from __future__ import annotations

import flint
import sympy

__all__ = ["arb_of", "arb_matrix", "PRECISION_BITS"]

#: working precision of the enclosures: far more than the doubles the certificates are stated in
PRECISION_BITS = 128


def arb_of(value) -> flint.arb:
    """An arb ball holding ``value`` (an exact sympy number, int, Fraction or float); ValueError for anything else."""
    old = flint.ctx.prec
    flint.ctx.prec = max(old, PRECISION_BITS)
    try:
        return _arb(value)
    finally:
        flint.ctx.prec = old


def arb_matrix(matrix) -> list:
    """A sympy matrix as nested lists of arb balls (rows)."""
    m = sympy.Matrix(matrix)
    return [[arb_of(m[i, j]) for j in range(m.cols)] for i in range(m.rows)]


def _arb(value) -> flint.arb:
    if isinstance(value, bool):
        raise ValueError("not a number")
    if isinstance(value, int):
        return flint.arb(flint.fmpz(value))
    if isinstance(value, float):
        return flint.arb(value)
    if hasattr(value, "numerator") and hasattr(value, "denominator") and not isinstance(value, sympy.Basic):
        return flint.arb(flint.fmpq(int(value.numerator), int(value.denominator)))
    if not isinstance(value, sympy.Basic):
        raise ValueError(f"not an exact number: {value!r}")
    if value.is_Integer:
        return flint.arb(flint.fmpz(int(value)))
    if value.is_Rational:
        return flint.arb(flint.fmpq(int(value.p), int(value.q)))
    if value.is_Float:
        return flint.arb(sympy.Rational(value).p) / flint.arb(sympy.Rational(value).q)
    if value is sympy.pi:
        return flint.arb.pi()
    if value is sympy.E:
        return flint.arb.const_e()
    if isinstance(value, sympy.Add):
        total = flint.arb(0)
        for term in value.args:
            total += _arb(term)
        return total
    if isinstance(value, sympy.Mul):
        total = flint.arb(1)
        for factor in value.args:
            total *= _arb(factor)
        return total
    if isinstance(value, sympy.Pow):
        base, exponent = value.args
        if exponent.is_Integer:  # by products: arb's ** is a real power, NaN on a ball that holds 0
            power = _integer_power(_arb(base), abs(int(exponent)))
            return power if int(exponent) >= 0 else 1 / power
        if exponent == sympy.Rational(1, 2):
            return _arb(base).sqrt()
        if exponent == sympy.Rational(-1, 2):
            return 1 / _arb(base).sqrt()
        if exponent.is_Rational and _arb(base) > 0:
            return _arb(base) ** _arb(exponent)
    if isinstance(value, sympy.cos):
        return _arb(value.args[0]).cos()
    if isinstance(value, sympy.sin):
        return _arb(value.args[0]).sin()
    if isinstance(value, sympy.tan):
        return _arb(value.args[0]).tan()
    if isinstance(value, sympy.exp):
        return _arb(value.args[0]).exp()
    if isinstance(value, sympy.log) and len(value.args) == 1:
        return _arb(value.args[0]).log()
    if isinstance(value, (sympy.atan, sympy.asin, sympy.acos)):
        inner = _arb(value.args[0])
        return inner.atan() if isinstance(value, sympy.atan) else inner.asin() if isinstance(value, sympy.asin) \
            else inner.acos()
    raise ValueError(f"no arb enclosure for {sympy.srepr(value)[:80]}")


def _integer_power(base: flint.arb, exponent: int) -> flint.arb:
    result, square = flint.arb(1), base
    while exponent:
        if exponent & 1:
            result = result * square
        square = square * square
        exponent >>= 1
    return result
