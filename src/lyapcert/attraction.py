"""A region-of-attraction question stated directly: ẋ = f(x), a function V and an equilibrium x*.

``region_of_attraction("[-x2, x1 + (x1**2 - 1)*x2]", "3/2*x1**2 - x1*x2 + x2**2", ["x1", "x2"])``
brackets the largest level c of V − V(x*) whose sublevel set around x* is certified to lie in the region
of attraction (lyapcert.certify.roa), then checks the certified set by simulation
(lyapcert.engine.roa_runs). Text goes through the one safe expression reader.
"""

from __future__ import annotations

import sympy

from lyapcert.certify.roa import RoaBracket, roa_bracket
from lyapcert.core.errors import InputError
from lyapcert.core.expression_cost import bernstein_size, check_expression_cost, check_variable_count, degree_bound
from lyapcert.core.expression_reader import check_variable_name, read_expression
from lyapcert.core.gainfile import exact_number
from lyapcert.core.limits import MAX_BERNSTEIN_COEFFICIENTS, MAX_DEGREE, MAX_RUN_COORDINATES
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances

__all__ = ["ROA_FUNCTIONS", "region_of_attraction"]

#: the functions f and V may use: each has a rigorous interval form and a 50-digit interval re-evaluation
ROA_FUNCTIONS = {"sin": sympy.sin, "cos": sympy.cos, "tan": sympy.tan, "exp": sympy.exp, "log": sympy.log,
                 "sqrt": sympy.sqrt}


def _symbols(names) -> dict:
    if not names:
        raise InputError("--var: at least one state variable NAME is needed")
    check_variable_count(len(names), "--var")
    symbols = {}
    for name in names:
        check_variable_name(name, "--var")
        if name in symbols:
            raise InputError(f"--var: {name} is declared twice")
        symbols[name] = sympy.Symbol(name, real=True)
    return symbols


def _read(text, symbols: dict, field: str, matrix: bool = False):
    if isinstance(text, sympy.Basic):
        expr = text
    elif matrix and isinstance(text, (list, tuple)):
        return [_read(item, symbols, f"{field}[{i}]") for i, item in enumerate(text)]
    else:
        shape_error = InputError(f"{field}: expected a list [f1, f2, ...], one entry per --var, found {text!r}")
        if matrix and not (isinstance(text, str) and text.strip().startswith("[") and not text.strip().startswith("[[")):
            raise shape_error
        # a flat list is read as the one row of a matrix
        expr = read_expression(f"[{text}]" if matrix else text, symbols, field=field, functions=ROA_FUNCTIONS,
                               matrix=matrix, unknown_hint="; declare it with --var NAME")
    unknown = sorted(str(s) for s in expr.free_symbols if str(s) not in symbols)
    if unknown:
        raise InputError(f"{field}: unknown symbol(s) {', '.join(unknown)}; declare them with --var NAME")
    expr = expr.xreplace({s: symbols[str(s)] for s in expr.free_symbols})
    if matrix:
        if not isinstance(expr, sympy.MatrixBase) or min(expr.shape) != 1:
            raise InputError(f"{field}: expected a list [f1, f2, ...], one entry per --var, found {text!r}")
        expr = sympy.Matrix(expr)
        return list(expr)
    if isinstance(expr, sympy.MatrixBase):
        raise InputError(f"{field}: expected one expression, found a list")
    return expr


def _equilibrium(at, n: int) -> list:
    if at is None:
        return [sympy.Integer(0)] * n
    items = at.split(",") if isinstance(at, str) else list(at)
    if len(items) != n:
        raise InputError(f"--at: expected {n} comma-separated numbers (one per --var), found {at!r}")
    return [exact_number(item.strip() if isinstance(item, str) else item, f"--at entry {i + 1}")
            for i, item in enumerate(items)]


def _check_cost(rhs: list, V, symbols: list) -> None:
    """Refuse f, V or V̇ = ∇V·f above the stated degree, and polynomial W and V̇ whose shared Bernstein basis
    would exceed the stated size (lyapcert.core.limits)."""
    for i, fi in enumerate(rhs):
        check_expression_cost(fi, symbols, f"--f[{i}]")
    degrees_V = check_expression_cost(V, symbols, "--V")
    Vdot = sum((sympy.diff(V, s) * fi for s, fi in zip(symbols, rhs)), sympy.Integer(0))
    total, degrees_Vdot = degree_bound(Vdot, symbols)
    if total > MAX_DEGREE:
        raise InputError(f"--V and --f: expected V̇ = ∇V·f of degree at most {MAX_DEGREE} (MAX_DEGREE, counted "
                         f"without expanding), found degree {total}")
    if all(e.is_polynomial(*symbols) for e in [V, *rhs]):
        basis = [max(degrees_V.get(s, 0), degrees_Vdot.get(s, 0)) for s in symbols]
        if bernstein_size(basis) > MAX_BERNSTEIN_COEFFICIENTS:
            raise InputError(f"--V and --f: expected V and V̇ whose Bernstein forms have at most "
                             f"{MAX_BERNSTEIN_COEFFICIENTS} coefficients (MAX_BERNSTEIN_COEFFICIENTS: the product "
                             f"of degree + 1 over the variables), found {bernstein_size(basis)}")


def _check_smooth_at(rhs: list, V, symbols: list, at: list) -> None:
    """Refuse a V or f that is not real and finite at x*, with its derivatives up to those the local certificate
    reads (V̇ and its gradient and Hessian there): sqrt(x1) and log(x1**2 + x2**2) at 0 are not."""
    point = dict(zip(symbols, at))
    Vdot = sum((sympy.diff(V, s) * fi for s, fi in zip(symbols, rhs)), sympy.Integer(0))
    gradient = [sympy.diff(Vdot, s) for s in symbols]
    checks = [("--V", "V", V)] + [(f"--f[{i}]", f"f[{i}]", fi) for i, fi in enumerate(rhs)]
    checks += [("--V", f"∂V/∂{s}", sympy.diff(V, s)) for s in symbols]
    both = "--V and --f"
    checks += [(both, "V̇ = ∇V·f", Vdot)] + [(both, f"∂V̇/∂{s}", g) for s, g in zip(symbols, gradient)]
    checks += [(both, f"∂²V̇/∂{s}∂{t}", sympy.diff(g, t)) for s, g in zip(symbols, gradient) for t in symbols]
    for field, name, expr in checks:
        value = expr.xreplace(point)
        if not (value.is_extended_real is True and value.is_finite is True):
            raise InputError(f"{field}: expected a function real, finite and twice differentiable at x* "
                             f"(the local certificate needs them there), found {name} = {value} at x*")


def region_of_attraction(f, V, variables, *, at=None, relative_width: float = 1e-6, max_cells: int | None = None,
                         runs: int = 200, seed: int = 0, tolerances: Tolerances = DEFAULT_TOLERANCES,
                         progress=None) -> RoaBracket:
    """The certified bracket [c_lo, c_hi] of the largest provable level of V − V(x*).

    Parameters
    ----------
    f : str or list
        The right-hand side, ``"[f1, f2, ...]"`` (one entry per variable) or a list of expressions.
    V : str or sympy expression
        The Lyapunov function candidate.
    variables : list of str
        The state variables, in the order of ``f``.
    at : str or list, optional
        The equilibrium x* (default the origin); f(x*) must be exactly zero.
    relative_width : float
        The width (c_hi − c_lo)/c_hi to reach.
    runs : int
        Simulated starts inside and outside the certified set (0: no simulation).

    Examples
    --------
    >>> b = region_of_attraction("[-x2, x1 + (x1**2 - 1)*x2]", "3/2*x1**2 - x1*x2 + x2**2", ["x1", "x2"])
    >>> b.status, b.level_lower <= b.level_upper
    ('met', True)
    """
    if not 0 < relative_width < 1:
        raise InputError(f"--width: expected a number in (0, 1), found {relative_width!r}")
    if max_cells is not None and not max_cells >= 1:
        raise InputError(f"--max-cells: expected a positive number of cells, found {max_cells}")
    symbols = _symbols(variables)
    if not 0 <= runs <= MAX_RUN_COORDINATES // len(symbols):
        raise InputError(f"--runs: expected a count from 0 to {MAX_RUN_COORDINATES // len(symbols)} for "
                         f"{len(symbols)} variables (MAX_RUN_COORDINATES = {MAX_RUN_COORDINATES} runs × variables), "
                         f"found {runs}")
    rhs = _read(f, symbols, "--f", matrix=True)
    if len(rhs) != len(symbols):
        raise InputError(f"--f: expected {len(symbols)} entries (one per --var), found {len(rhs)}")
    function = _read(V, symbols, "--V")
    equilibrium = _equilibrium(at, len(symbols))
    _check_cost(rhs, function, list(symbols.values()))
    _check_smooth_at(rhs, function, list(symbols.values()), equilibrium)
    from lyapcert.engine.roa_runs import monte_carlo_check

    def simulated(model, bracket):
        return monte_carlo_check(model, bracket, runs=runs, seed=seed)

    monte_carlo = simulated if runs else None
    return roa_bracket(rhs, function, list(symbols.values()), equilibrium, relative_width=relative_width,
                       max_cells=max_cells, tolerances=tolerances, progress=progress, monte_carlo=monte_carlo,
                       seed=seed)
