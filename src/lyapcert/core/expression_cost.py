"""What an expression read from outside will cost a cover, bounded before any cover starts.

The reader (``core.expression_reader``) bounds the text; a short text can still ask for an enormous
polynomial: ``((x+1)**64)**64`` is 15 characters and of degree 4096, and a quadratic in 20 variables has a
Bernstein form of 3^20 coefficients. The degree is counted on the expression's tree, without expanding it,
as an upper bound of the expanded polynomial's: a power multiplies its base's degree, a product adds its
factors', a sum takes the largest; a function's value counts as degree one and its argument is held to the
same limit.
"""

from __future__ import annotations

import math

import sympy

from lyapcert.core.errors import InputError
from lyapcert.core.expression_reader import as_sympy
from lyapcert.core.limits import MAX_BERNSTEIN_COEFFICIENTS, MAX_CLAIM_VARIABLES, MAX_DEGREE

__all__ = ["degree_bound", "check_expression_cost", "check_variable_count", "bernstein_size"]


def degree_bound(expr, symbols) -> tuple[int, dict]:
    """(total degree, {symbol: degree}) bounds of ``expr`` as a polynomial in ``symbols``, from its tree; the
    largest degree found inside any function's argument is part of the total's bound."""
    wanted = set(symbols)
    memo: dict = {}
    inner = [0]  # the largest degree of any function's argument or non-integer power's base

    def visit(node):
        if node in memo:
            return memo[node]
        if node.is_Number or node.is_NumberSymbol or not node.free_symbols:
            result = (0, {})
        elif node.is_Symbol:
            result = (1, {node: 1} if node in wanted else {})
        elif node.is_Add:
            parts = [visit(a) for a in node.args]
            result = (max(p[0] for p in parts), _merge(parts, max))
        elif node.is_Mul:
            parts = [visit(a) for a in node.args]
            result = (sum(p[0] for p in parts), _merge(parts, lambda a, b: a + b))
        elif node.is_Pow and node.exp.is_Integer:
            k = abs(int(node.exp))
            total, each = visit(node.base)
            result = (k * total, {s: k * d for s, d in each.items()})
        elif node.is_Pow and node.exp.is_Rational:
            total, each = visit(node.base)
            inner[0] = max(inner[0], total)
            scale = abs(node.exp)
            result = (math.ceil(scale * total), {s: math.ceil(scale * d) for s, d in each.items()})
        else:  # a function (or a power with a symbolic exponent): degree one in each variable of its arguments
            for argument in node.args:
                inner[0] = max(inner[0], visit(argument)[0])
            result = (1, {s: 1 for s in node.free_symbols & wanted})
        memo[node] = result
        return result

    total, each = visit(as_sympy(expr))
    return max(total, inner[0]), each


def _merge(parts, combine) -> dict:
    merged: dict = {}
    for _, each in parts:
        for symbol, degree in each.items():
            merged[symbol] = combine(merged[symbol], degree) if symbol in merged else degree
    return merged


def bernstein_size(degrees) -> int:
    """Coefficients of a Bernstein form of these degrees: the product of (degree + 1)."""
    return math.prod(d + 1 for d in degrees)


def check_variable_count(count: int, field: str) -> None:
    if count > MAX_CLAIM_VARIABLES:
        raise InputError(f"{field}: expected at most {MAX_CLAIM_VARIABLES} variables (MAX_CLAIM_VARIABLES), "
                         f"found {count}")


def check_expression_cost(expr, symbols, field: str) -> dict:
    """Refuse, naming ``field``, an expression (or a matrix of them) above MAX_DEGREE, or a polynomial whose
    Bernstein form would exceed MAX_BERNSTEIN_COEFFICIENTS; returns its degree in each symbol (the largest
    over a matrix's entries)."""
    entries = list(expr) if isinstance(expr, sympy.MatrixBase) else [expr]
    degrees: dict = {}
    for entry in entries:
        total, each = degree_bound(entry, symbols)
        if total > MAX_DEGREE:
            raise InputError(f"{field}: expected an expression of degree at most {MAX_DEGREE} (MAX_DEGREE, counted "
                             f"without expanding), found degree {total}")
        for symbol, degree in each.items():
            degrees[symbol] = max(degrees.get(symbol, 0), degree)
        polynomial = as_sympy(entry).is_polynomial(*symbols)
        size = bernstein_size(each.get(s, 0) for s in symbols)
        if polynomial and size > MAX_BERNSTEIN_COEFFICIENTS:
            raise InputError(f"{field}: expected a polynomial whose Bernstein form has at most "
                             f"{MAX_BERNSTEIN_COEFFICIENTS} coefficients (MAX_BERNSTEIN_COEFFICIENTS: the product "
                             f"of degree + 1 over the variables), found {size}")
    return degrees
