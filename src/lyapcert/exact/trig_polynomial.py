"""Exact zero test for trigonometric polynomials, in python-flint's multivariate rational polynomials.

The identity check (``exact.identities``) brings an expression to one fraction and asks whether its
numerator, a polynomial in the symbols and in sin/cos of the symbols, vanishes modulo sᵢ² + cᵢ² − 1.
sympy's ``expand`` of a numerator of a thousand operations takes seconds; FLINT's polynomial arithmetic
takes milliseconds and is exact, so it decides the same question first.
"""

from __future__ import annotations

import flint
import sympy

from lyapcert.core.expression_reader import as_sympy

__all__ = ["numerator_vanishes", "trig_numerator"]


class _NotPolynomial(Exception):
    """The numerator is not a polynomial with rational coefficients in symbols, sin(symbol), cos(symbol)."""


def trig_numerator(expr):
    """The numerator of ``expr`` over one denominator, with trig functions expanded into sin/cos of their
    arguments' terms: the expression whose canonical form ``exact.identities`` decides."""
    together = sympy.together(sympy.expand_trig(expr))
    numerator, _ = sympy.fraction(together)
    return sympy.expand_trig(numerator)


def numerator_vanishes(numerator) -> bool | None:
    """Whether ``numerator`` is zero modulo sᵢ² + cᵢ² − 1 (sᵢ = sin qᵢ, cᵢ = cos qᵢ, qᵢ a symbol).

    The relations have pairwise coprime leading monomials sᵢ² in a lexicographic order with every sᵢ first,
    so they are a Gröbner basis and the remainder of the division by them is the unique normal form: it is zero
    exactly when the numerator lies in the ideal, which is the test ``exact.identities`` applies to sympy's
    canonical form. ``None`` when the numerator is not a polynomial with rational coefficients in symbols and
    sin/cos of symbols (a float, π, a root, an undefined function): the caller decides it another way.

    Examples
    --------
    >>> x, y = sympy.symbols("x y")
    >>> numerator_vanishes(trig_numerator(sympy.sin(x + y) - sympy.sin(x)*sympy.cos(y) - sympy.cos(x)*sympy.sin(y)))
    True
    >>> numerator_vanishes(sympy.sin(x)**2 - 1)
    False
    >>> numerator_vanishes(sympy.sqrt(2)*x) is None
    True
    """
    numerator = as_sympy(numerator)
    try:
        angles = sorted({a.args[0] for a in numerator.atoms(sympy.sin, sympy.cos)}, key=sympy.default_sort_key)
        if any(not angle.is_Symbol for angle in angles):
            raise _NotPolynomial
        plain = sorted(numerator.free_symbols, key=sympy.default_sort_key)
        names = ([f"s{i}" for i in range(len(angles))] + [f"c{i}" for i in range(len(angles))]
                 + [f"x{i}" for i in range(len(plain))])
        if not names:
            return _rational(numerator) == 0
        context = flint.fmpq_mpoly_ctx.get(tuple(names), "lex")
        generators = context.gens()
        k = len(angles)
        variables = {sympy.sin(a): generators[i] for i, a in enumerate(angles)}
        variables |= {sympy.cos(a): generators[k + i] for i, a in enumerate(angles)}
        variables |= {s: generators[2 * k + i] for i, s in enumerate(plain)}
        polynomial = _convert(numerator, variables, context, {})
    except _NotPolynomial:
        return None
    for i in range(k):
        polynomial = polynomial % (generators[i] ** 2 + generators[k + i] ** 2 - 1)
    return polynomial.is_zero()


def _rational(number) -> flint.fmpq:
    if number.is_Integer:
        return flint.fmpq(int(number))
    if number.is_Rational:
        return flint.fmpq(int(number.p), int(number.q))
    raise _NotPolynomial


def _convert(node, variables, context, seen):
    known = seen.get(node)
    if known is not None:
        return known
    if node in variables:
        out = variables[node]
    elif node.is_Number:
        out = context.constant(_rational(node))
    elif node.is_Add:
        out = context.constant(0)
        for term in node.args:
            out = out + _convert(term, variables, context, seen)
    elif node.is_Mul:
        out = context.constant(1)
        for factor in node.args:
            out = out * _convert(factor, variables, context, seen)
    elif node.is_Pow and node.exp.is_Integer and node.exp >= 0:
        out = _convert(node.base, variables, context, seen) ** int(node.exp)
    else:
        raise _NotPolynomial
    seen[node] = out
    return out
