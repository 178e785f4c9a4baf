"""Exact and rigorous evaluation of an expression at one point: the independent re-evaluation behind every
refutation (a float witness converted exactly to rationals, then enclosed by outward-rounded mpmath interval
arithmetic or evaluated with 50 digits, never by the compiled evaluator that found it)."""

from __future__ import annotations

import decimal
from fractions import Fraction

import mpmath
import sympy

from lyapcert.core.expression_reader import as_sympy

__all__ = ["rational_point", "rigorous_enclosure", "confirms", "high_precision_value", "outward_text"]


def rational_point(values) -> list[Fraction]:
    """Each coordinate exactly: a float as the double it is, a Fraction or a sympy rational as itself. A rational
    witness (a rationalised direction, say) is then enclosed at the point it is reported as, not at its nearest
    double."""
    out = []
    for v in values:
        if isinstance(v, Fraction):
            out.append(v)
        elif isinstance(v, sympy.Rational):
            out.append(Fraction(int(v.p), int(v.q)))
        elif isinstance(v, int) and not isinstance(v, bool):
            out.append(Fraction(v))
        else:
            out.append(Fraction(float(v)))
    return out


def rigorous_enclosure(expr, symbols, point, digits: int = 50, intervals=None, memo=None):
    """A rigorous enclosure of expr at the exact rational point (mpmath interval arithmetic,
    ``digits`` decimal digits, outward rounded); returns (lower, upper) as mpf. ``intervals`` maps further
    symbols to mpmath intervals that enclose their values (unknowns solved for at the point, say). Each distinct
    subexpression is enclosed once (a sympy tree shares them); ``memo``, a dict, shares that across expressions
    evaluated at the same point, symbols, intervals and digits."""
    iv = mpmath.iv
    subs = {s: v for s, v in zip(symbols, rational_point(point))}
    enclosed = dict(intervals or {})
    functions = {sympy.sin: iv.sin, sympy.cos: iv.cos, sympy.exp: iv.exp, sympy.log: iv.log, sympy.tan: iv.tan}

    known = {} if memo is None else memo

    def ev(node):
        value = known.get(node)
        if value is None:
            value = known[node] = _value(node)
        return value

    def _value(node):
        if node in subs:
            v = subs[node]
            return iv.mpf(v.numerator) / v.denominator
        if node in enclosed:
            return enclosed[node]
        if node.is_Rational:
            return iv.mpf(int(node.p)) / int(node.q)
        if node is sympy.pi:
            return iv.pi
        if node is sympy.E:
            return iv.e
        if node.is_Float:
            return iv.mpf(Fraction(float(node)).numerator) / Fraction(float(node)).denominator
        if node.is_Add:
            total = ev(node.args[0])
            for a in node.args[1:]:
                total = total + ev(a)
            return total
        if node.is_Mul:
            total = ev(node.args[0])
            for a in node.args[1:]:
                total = total * ev(a)
            return total
        if node.is_Pow:
            base = ev(node.base)
            if node.exp.is_Integer:
                return base ** int(node.exp)
            if node.exp == sympy.Rational(1, 2):
                return iv.sqrt(base)
            return iv.exp(ev(node.exp) * iv.log(base))
        if node.func is sympy.Abs:
            x = ev(node.args[0])
            lo, hi = x.a, x.b
            if lo >= 0:
                return x
            if hi <= 0:
                return -x
            return iv.mpf([0, max(-lo, hi)])
        if node.func in functions:
            return functions[node.func](ev(node.args[0]))
        raise TypeError(f"rigorous evaluation does not support {node.func.__name__}")

    saved = iv.dps
    iv.dps = digits
    try:
        value = ev(as_sympy(expr))
    finally:
        iv.dps = saved
    with mpmath.workdps(digits + 20):  # endpoints converted without rounding (they carry ~digits digits)
        return mpmath.mpf(value._mpi_[0]), mpmath.mpf(value._mpi_[1])


def confirms(expr, symbols, point, threshold, *, at_least: bool = True, strict: bool = False) -> bool:
    """Does the rigorous enclosure of expr at the point show expr >= threshold (at_least)
    or expr <= threshold (not at_least)? ``strict`` asks for > / <."""
    lower, upper = rigorous_enclosure(expr, symbols, point)
    with mpmath.workdps(60):
        c = mpmath.mpf(str(sympy.N(threshold, 60)))
        # the threshold's own 60-digit rounding is far below the 50-digit enclosure's width; widen by it
        slack = mpmath.mpf(10) ** -55 * max(1, abs(c))
        if at_least:
            return lower > c + slack if strict else lower >= c + slack
        return upper < c - slack if strict else upper <= c - slack


def high_precision_value(expr, symbols, point, digits: int = 50) -> mpmath.mpf:
    """Evaluate ``expr`` at an exact rational point with ``digits`` digits.

    This is the independent re-evaluation behind every refutation: the point
    is the float witness converted exactly to rationals, and sympy/mpmath
    evaluate the original expression (not the compiled evaluator).
    """
    subs = {s: sympy.Rational(v.numerator, v.denominator) for s, v in zip(symbols, rational_point(point))}
    value = as_sympy(expr).evalf(digits, subs=subs)
    return mpmath.mpf(str(value))


def outward_text(lower, upper, digits: int = 20) -> str:
    """"[a, b]" with a ≤ lower and b ≥ upper, each of ``digits`` significant decimal digits: an enclosure's
    endpoints (mpf, float, Fraction or int) written without rounding them inwards."""
    def exact(x) -> Fraction:
        if isinstance(x, mpmath.mpf):
            sign, mantissa, exponent, _ = x._mpf_
            if not mantissa and exponent:  # ±inf or nan
                raise ValueError(f"not a finite endpoint: {x}")
            value = Fraction(mantissa) * (Fraction(2) ** exponent)
            return -value if sign else value
        return Fraction(x)

    def rounded(x, rounding) -> str:
        value = exact(x)
        context = decimal.Context(prec=digits, rounding=rounding)
        text = context.divide(decimal.Decimal(value.numerator), decimal.Decimal(value.denominator))
        return str(text)

    return f"[{rounded(lower, decimal.ROUND_FLOOR)}, {rounded(upper, decimal.ROUND_CEILING)}]"
