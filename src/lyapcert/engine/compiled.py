"""Compiled right-hand sides: sympy expressions turned into one machine-code loop
over a batch of runs.

A stacked simulation calls its vector field hundreds of thousands of times on a
handful of runs at once. Evaluated by numpy, every one of those calls pays about
a microsecond per operation per call, whatever the batch size; compiled, a call
costs a few microseconds in all. The expressions are the model's own (the same
sympy objects the proof checks read), with common subexpressions shared; only
their evaluation changes. numba compiles them with IEEE semantics (no fast-math)
and numpy's error model (a division by zero gives inf or nan, as numpy would,
and the caller's finiteness check decides).
"""

from __future__ import annotations

import functools
import time
from collections.abc import Sequence

import numpy as np
import sympy
from sympy.core.function import AppliedUndef
from sympy.printing.pycode import PythonCodePrinter

from lyapcert.core.errors import ModelError
from lyapcert.core.expression_reader import as_sympy

__all__ = ["BatchFunction", "assignments", "compile_batch", "compile_source"]

_MATH_NAMES = ("acos", "acosh", "asin", "asinh", "atan", "atan2", "atanh", "ceil", "copysign", "cos", "cosh", "exp",
               "floor", "log", "pi", "sin", "sinh", "sqrt", "tan", "tanh", "e")


class BatchFunction:
    """``f(t, X, P) -> Y`` with X of shape (k, len(states)), P of shape (k, len(parameters)) and Y of shape
    (k, len(expressions)): every row is one run. ``seconds_to_compile`` is the time numba took."""

    def __init__(self, kernel, n_out: int, source: str, seconds_to_compile: float):
        self._kernel, self.n_out, self.source = kernel, n_out, source
        self.seconds_to_compile = seconds_to_compile

    def __call__(self, t: float, X: np.ndarray, P: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        X, P = np.ascontiguousarray(X, dtype=float), np.ascontiguousarray(P, dtype=float)
        if out is None:
            out = np.empty((X.shape[0], self.n_out))
        self._kernel(float(t), X, P, out)
        return out


def _source(time_symbol, states, parameters, expressions) -> str:
    names = {time_symbol: "t", **{s: f"x_{i}" for i, s in enumerate(states)},
             **{p: f"p_{j}" for j, p in enumerate(parameters)}}
    lines = ["def kernel(t, X, P, out):", "    for i in range(X.shape[0]):"]
    lines += [f"        x_{j} = X[i, {j}]" for j in range(len(states))]
    lines += [f"        p_{j} = P[i, {j}]" for j in range(len(parameters))]
    lines += assignments([f"out[i, {j}]" for j in range(len(expressions))], expressions, names, indent="        ")
    return "\n".join(lines) + "\n"


def assignments(targets: Sequence[str], expressions: Sequence[sympy.Expr], names: dict, *, indent: str,
                prefix: str = "c_") -> list[str]:
    """Source lines that set each of ``targets`` to its expression, common subexpressions computed once.

    ``names`` maps every free symbol of the expressions to the variable that holds it in the generated code;
    a symbol outside it, an undefined function or a function without a compiled form is an error, named."""
    exprs = [as_sympy(e) for e in expressions]
    undefined = {f.func for e in exprs for f in e.atoms(AppliedUndef)}
    if undefined:
        raise ModelError(f"compiled source: undefined function(s) {', '.join(sorted(map(str, undefined)))}")
    stray = set().union(*(e.free_symbols for e in exprs)) - set(names) if exprs else set()
    if stray:
        raise ModelError(f"compiled source: free symbols without a variable: {', '.join(sorted(map(str, stray)))}")
    renamed = {symbol: sympy.Symbol(name, real=True) for symbol, name in names.items()}
    shared, reduced = sympy.cse([e.xreplace(renamed) for e in exprs], symbols=sympy.numbered_symbols(prefix))
    printer = PythonCodePrinter({"fully_qualified_modules": False, "standard": "python3"})
    lines = [f"{indent}{symbol} = {printer.doprint(value)}" for symbol, value in shared]
    lines += [f"{indent}{target} = {printer.doprint(value)}" for target, value in zip(targets, reduced)]
    unknown = set().union(*printer.module_imports.values()) - set(_MATH_NAMES) if printer.module_imports else set()
    if unknown:
        raise ModelError(f"compiled source: no compiled form for {', '.join(sorted(unknown))}")
    return lines


def compile_source(source: str, function: str, signature: str):
    """numba-compile ``function`` of our own generated source (the model's expressions, never outside text),
    with the project's settings: IEEE arithmetic (no fast-math) and numpy's error model. Returns the compiled
    function and the seconds numba took."""
    return _compile(source, function, signature)


@functools.lru_cache(maxsize=64)
def _compile(source: str, function: str = "kernel",
             signature: str = "(float64, float64[:, ::1], float64[:, ::1], float64[:, ::1])"):
    import math

    import numba

    namespace = {name: getattr(math, name) for name in _MATH_NAMES}
    namespace.update(isfinite=math.isfinite, inf=math.inf, np=np)
    code = compile(source, "<lyapcert.engine.compiled kernel>", "exec")
    exec(code, namespace)  # our own generated source (the model's expressions), never outside text
    started = time.perf_counter()
    # one signature, compiled here: a call with other types or layouts would compile again
    kernel = numba.njit(cache=False, fastmath=False, error_model="numpy")(namespace[function])
    kernel.compile(signature)
    return kernel, time.perf_counter() - started


def compile_batch(time_symbol: sympy.Symbol, states: Sequence[sympy.Symbol], parameters: Sequence[sympy.Symbol],
                  expressions: Sequence[sympy.Expr]) -> BatchFunction:
    """Compile ``expressions`` of (t, states, parameters) into a batched kernel. Any symbol outside those
    lists is an error, named, since a compiled kernel cannot look it up at call time."""
    undefined = {f.func for e in expressions for f in as_sympy(e).atoms(AppliedUndef)}
    if undefined:  # the generated source may name only math functions, states and parameters
        raise ModelError(f"compile_batch: undefined function(s) {', '.join(sorted(map(str, undefined)))}")
    free = set().union(*(as_sympy(e).free_symbols for e in expressions)) if expressions else set()
    stray = free - {time_symbol, *states, *parameters}
    if stray:
        raise ModelError(f"compile_batch: free symbols not among the time, states or parameters: "
                         f"{', '.join(sorted(map(str, stray)))}")
    source = _source(time_symbol, list(states), list(parameters), list(expressions))
    kernel, seconds = _compile(source)
    return BatchFunction(kernel, len(expressions), source, seconds)
