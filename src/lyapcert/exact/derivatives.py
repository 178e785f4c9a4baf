"""Exact symbolic derivatives, taken in SymEngine where it represents the expression faithfully.

sympy differentiates a loop's Ḣ (two thousand operations) in seconds per Hessian entry; SymEngine, sympy's C++
sibling, takes the same exact derivatives in milliseconds. An expression with anything but rationals, π, symbols,
field operations, powers, sin and cos (a sympy Float, whose precision SymEngine may not keep, a function it does
not know) is differentiated by sympy.
"""

from __future__ import annotations

import sympy
from symengine.lib.symengine_wrapper import sympy2symengine

from lyapcert.core.expression_reader import as_sympy

__all__ = ["hessian"]


def hessian(expr, variables, at: dict | None = None) -> sympy.Matrix:
    """The Hessian of ``expr`` in ``variables``, exact, as a sympy matrix; with ``at`` (symbol -> rational), the
    Hessian there.

    Each first derivative is taken once and differentiated again along its row (``sympy.hessian`` takes both
    derivatives afresh for every entry).

    Examples
    --------
    >>> x, y = sympy.symbols("x y")
    >>> hessian(x**2 * y + sympy.sin(y), [x, y])
    Matrix([
    [2*y,     2*x],
    [2*x, -sin(y)]])
    >>> hessian(x**2 * y + sympy.sin(y), [x, y], at={x: 0, y: 0})
    Matrix([
    [0, 0],
    [0, 0]])
    """
    variables, at = list(variables), {k: as_sympy(v) for k, v in (at or {}).items()}
    engine = _symengine_form(expr, variables)
    if engine is None or not all(isinstance(v, sympy.Rational) for v in at.values()):
        return _rows(sympy.diff, as_sympy(expr), variables, lambda e: e.xreplace(at) if at else e)
    engine_expr, engine_vars, symbols = engine
    engine_at = {_engine(k): _engine(v) for k, v in at.items()}
    return _rows(lambda e, v: e.diff(v), engine_expr, engine_vars,
                 lambda e: (e.xreplace(engine_at) if at else e)._sympy_().xreplace(symbols))


def _rows(diff, expr, variables, back) -> sympy.Matrix:
    first = [diff(expr, v) for v in variables]
    n = len(variables)
    out = sympy.zeros(n, n)
    for i in range(n):
        for j in range(i, n):
            out[i, j] = out[j, i] = back(diff(first[i], variables[j]))
    return out


#: the node types SymEngine represents exactly as sympy does: rational numbers (sympy's Integer, Half, One, …
#: among them), π, symbols, field operations, powers, sin and cos
_FAITHFUL = (sympy.Symbol, sympy.Rational, sympy.core.numbers.Pi, sympy.Add, sympy.Mul, sympy.Pow, sympy.sin,
             sympy.cos)


def _symengine_form(expr, variables):
    expr = as_sympy(expr)
    if not all(isinstance(node, _FAITHFUL) for node in sympy.preorder_traversal(expr)):
        return None
    if not all(isinstance(v, sympy.Symbol) for v in variables):
        return None
    # SymEngine keeps a symbol's name, not its assumptions: names must tell the symbols apart to map them back
    symbols = expr.free_symbols | set(variables)
    by_name = {s.name: s for s in symbols}
    if len(by_name) < len(symbols):
        return None
    plain = {sympy.Symbol(name): s for name, s in by_name.items() if sympy.Symbol(name) != s}
    return _engine(expr), [_engine(v) for v in variables], plain


def _engine(expr: sympy.Basic):
    """SymEngine's form of a sympy object: its converter of sympy trees, which parses no text."""
    return sympy2symengine(expr, True)
