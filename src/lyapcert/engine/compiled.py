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
from dataclasses import dataclass

import numpy as np
import sympy
from sympy.core.function import AppliedUndef
from sympy.printing.pycode import PythonCodePrinter

from lyapcert.core.errors import ModelError
from lyapcert.core.expression_reader import as_sympy

__all__ = ["BatchFunction", "LinearSolve", "assignments", "compile_batch", "compile_source", "split_assignments"]

_MATH_NAMES = ("acos", "acosh", "asin", "asinh", "atan", "atan2", "atanh", "ceil", "copysign", "cos", "cosh", "exp",
               "floor", "log", "pi", "sin", "sinh", "sqrt", "tan", "tanh", "e")


class BatchFunction:
    """``f(t, X, P) -> Y`` with X of shape (k, len(states)), P of shape (k, len(parameters)) and Y of shape
    (k, len(expressions)): every row is one run. ``seconds_to_compile`` is the time numba took."""

    def __init__(self, kernel, n_out: int, source: str, seconds_to_compile: float):
        self._kernel, self.n_out, self.source = kernel, n_out, source
        self.seconds_to_compile = seconds_to_compile

    @property
    def kernel(self):
        """The compiled ``kernel(t, X, P, out)`` itself, for compiled callers (engine.dop853)."""
        return self._kernel

    def __call__(self, t: float, X: np.ndarray, P: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        X, P = np.ascontiguousarray(X, dtype=float), np.ascontiguousarray(P, dtype=float)
        if out is None:
            out = np.empty((X.shape[0], self.n_out))
        self._kernel(float(t), X, P, out)
        return out


@dataclass(frozen=True)
class LinearSolve:
    """Unknowns defined implicitly by ``matrix · unknowns = rhs`` and solved numerically at every call (Gaussian
    elimination with partial pivoting): how a simulation gets q̈ from M(q)q̈ = τ − C(q, q̇)q̇ − τg(q) without ever
    forming M⁻¹. The kernel's expressions may use the unknowns; a singular matrix gives inf or nan, as numpy would."""

    unknowns: tuple  # n sympy symbols
    matrix: sympy.Matrix  # n x n expressions of (t, states, parameters)
    rhs: sympy.Matrix  # n expressions of (t, states, parameters)

    def __post_init__(self):
        n = len(self.unknowns)
        if sympy.Matrix(self.matrix).shape != (n, n) or len(self.rhs) != n:
            raise ModelError(f"LinearSolve: expected a {n}x{n} matrix and {n} right-hand sides")
        used = set().union(*(as_sympy(e).free_symbols for e in list(self.matrix) + list(self.rhs)))
        if used & set(self.unknowns):
            raise ModelError("LinearSolve: the matrix and right-hand side must not use the unknowns")


def _source(time_symbol, states, parameters, expressions, solve: LinearSolve | None = None) -> str:
    names = {time_symbol: "t", **{s: f"x_{i}" for i, s in enumerate(states)},
             **{p: f"p_{j}" for j, p in enumerate(parameters)}}
    lines = ["def kernel(t, X, P, out):"]
    if solve is not None:
        n = len(solve.unknowns)
        names.update({u: f"s_{k}" for k, u in enumerate(solve.unknowns)})
        lines += [f"    A = np.empty(({n}, {n}))", f"    r = np.empty({n})"]
    lines += ["    for i in range(X.shape[0]):"]
    lines += [f"        x_{j} = X[i, {j}]" for j in range(len(states))]
    lines += [f"        p_{j} = P[i, {j}]" for j in range(len(parameters))]
    targets = [f"out[i, {j}]" for j in range(len(expressions))]
    if solve is None:
        lines += assignments(targets, expressions, names, indent="        ")
        return "\n".join(lines) + "\n"
    n = len(solve.unknowns)
    system_targets = [f"A[{r}, {c}]" for r in range(n) for c in range(n)] + [f"r[{k}]" for k in range(n)]
    before, after = split_assignments(system_targets + targets, list(solve.matrix) + list(solve.rhs) + list(expressions),
                                      names, set(solve.unknowns), indent="        ")
    lines += before + [f"        {line}" for line in _ELIMINATION.format(n=n).splitlines()]
    lines += [f"        s_{k} = r[{k}]" for k in range(n)] + after
    return "\n".join(lines) + "\n"


#: Gaussian elimination with partial pivoting of A s = r, in place (r ends as the solution)
_ELIMINATION = """for k in range({n}):
    pivot = k
    for m in range(k + 1, {n}):
        if abs(A[m, k]) > abs(A[pivot, k]):
            pivot = m
    if pivot != k:
        for c in range({n}):
            A[k, c], A[pivot, c] = A[pivot, c], A[k, c]
        r[k], r[pivot] = r[pivot], r[k]
    for m in range(k + 1, {n}):
        factor = A[m, k] / A[k, k]
        for c in range(k, {n}):
            A[m, c] -= factor * A[k, c]
        r[m] -= factor * r[k]
for k in range({n} - 1, -1, -1):
    total = r[k]
    for c in range(k + 1, {n}):
        total -= A[k, c] * r[c]
    r[k] = total / A[k, k]"""


def assignments(targets: Sequence[str], expressions: Sequence[sympy.Expr], names: dict, *, indent: str,
                prefix: str = "c_") -> list[str]:
    """Source lines that set each of ``targets`` to its expression, common subexpressions computed once.

    ``names`` maps every free symbol of the expressions to the variable that holds it in the generated code;
    a symbol outside it, an undefined function or a function without a compiled form is an error, named."""
    before, after = split_assignments(targets, expressions, names, set(), indent=indent, prefix=prefix)
    return before + after


def split_assignments(targets: Sequence[str], expressions: Sequence[sympy.Expr], names: dict, later: set, *,
                      indent: str, prefix: str = "c_") -> tuple[list[str], list[str]]:
    """As :func:`assignments`, split in two: the lines that need none of the symbols ``later`` (which the code
    between the two parts sets), and the rest, in an order that computes everything before its first use."""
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
    waiting = {renamed[s] for s in later}  # symbols set between the two parts, and what is computed from them
    before, after = [], []
    for symbol, value in shared:
        needs_later = bool(value.free_symbols & waiting)
        if needs_later:
            waiting.add(symbol)
        (after if needs_later else before).append(f"{indent}{symbol} = {printer.doprint(value)}")
    for target, value in zip(targets, reduced):
        (after if value.free_symbols & waiting else before).append(f"{indent}{target} = {printer.doprint(value)}")
    unknown = set().union(*printer.module_imports.values()) - set(_MATH_NAMES) if printer.module_imports else set()
    if unknown:
        raise ModelError(f"compiled source: no compiled form for {', '.join(sorted(unknown))}")
    return before, after


def compile_source(source: str, function: str, signature: str):
    """numba-compile ``function`` of our own generated source (the model's expressions, never outside text),
    with the project's settings: IEEE arithmetic (no fast-math) and numpy's error model. The source's other
    functions are compiled too, as functions ``function`` calls. Returns the compiled function and the seconds
    numba took."""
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
    jit = numba.njit(cache=False, fastmath=False, error_model="numpy")
    for name, value in list(namespace.items()):
        # the source's other functions become compiled functions that ``function`` calls (compiled when first
        # typed), not closures that numba would inline at every call site
        if name != function and getattr(getattr(value, "__code__", None), "co_filename", None) == code.co_filename:
            namespace[name] = jit(value)
    # one signature, compiled here: a call with other types or layouts would compile again
    kernel = jit(namespace[function])
    kernel.compile(signature)
    return kernel, time.perf_counter() - started


def compile_batch(time_symbol: sympy.Symbol, states: Sequence[sympy.Symbol], parameters: Sequence[sympy.Symbol],
                  expressions: Sequence[sympy.Expr], solve: LinearSolve | None = None) -> BatchFunction:
    """Compile ``expressions`` of (t, states, parameters) into a batched kernel. Any symbol outside those
    lists is an error, named, since a compiled kernel cannot look it up at call time. With ``solve``, the
    expressions may also use its unknowns, solved numerically in every row before they are evaluated."""
    source = batch_source(time_symbol, states, parameters, expressions, solve)
    kernel, seconds = _compile(source)
    return BatchFunction(kernel, len(expressions), source, seconds)


def batch_source(time_symbol: sympy.Symbol, states: Sequence[sympy.Symbol], parameters: Sequence[sympy.Symbol],
                 expressions: Sequence[sympy.Expr], solve: LinearSolve | None = None) -> str:
    """The source of :func:`compile_batch`'s ``kernel(t, X, P, out)``, checked as it checks it, not compiled:
    for a caller that compiles it inside a kernel of its own with :func:`compile_source`."""
    undefined = {f.func for e in expressions for f in as_sympy(e).atoms(AppliedUndef)}
    if undefined:  # the generated source may name only math functions, states and parameters
        raise ModelError(f"compile_batch: undefined function(s) {', '.join(sorted(map(str, undefined)))}")
    free = set().union(*(as_sympy(e).free_symbols for e in expressions)) if expressions else set()
    if solve is not None:
        free = (free - set(solve.unknowns)).union(*(as_sympy(e).free_symbols
                                                    for e in list(solve.matrix) + list(solve.rhs)))
    stray = free - {time_symbol, *states, *parameters}
    if stray:
        raise ModelError(f"compile_batch: free symbols not among the time, states or parameters: "
                         f"{', '.join(sorted(map(str, stray)))}")
    return _source(time_symbol, list(states), list(parameters), list(expressions), solve)
