"""Claims stated directly, without a proof module.

``check_bound("x**2*sin(y) - 3", {"x": ("-1", "1"), "y": ("0", "pi")}, below=0)``
decides f < C over the box (``above`` for f > C), optionally only outside a
ball ‖x‖₂ < R. When f(0) = 0, C = 0 and 0 lies in the box, the neighbourhood of
the equilibrium is handled by the local Taylor certificate (lyapcert.local).
``check_matrix`` decides Q(θ) ⪰ margin·I (psd) or Q(θ) ⪯ −margin·I (nsd).
Both return a :class:`Result` whose verdict maps to the exit status of `verify`.
"""

from __future__ import annotations

import time

import sympy
from sympy.parsing.sympy_parser import parse_expr, standard_transformations

from .errors import InputError
from .gainfile import exact_number
from .region import Box, certify_below, certify_matrix_lower_bound
from .results import Result, Verdict
from .tolerances import DEFAULT_TOLERANCES, Tolerances

__all__ = ["check_bound", "check_matrix", "parse_claim_expression"]

_ALLOWED = {name: getattr(sympy, name) for name in ("sin", "cos", "tan", "exp", "log", "sqrt", "Abs", "pi", "E")}


def _symbols(variables: dict):
    if not variables:
        raise InputError("--var: at least one variable NAME=LO:HI is needed")
    symbols = {name: sympy.Symbol(name, real=True) for name in variables}
    bounds = {}
    for name, (lo, hi) in variables.items():
        lo_v, hi_v = exact_number(lo, f"--var {name} (lower)"), exact_number(hi, f"--var {name} (upper)")
        if not lo_v <= hi_v:
            raise InputError(f"--var {name}: lower bound {lo} is above upper bound {hi}")
        bounds[symbols[name]] = (lo_v, hi_v)
    return symbols, Box.of(bounds)


def parse_claim_expression(text, symbols: dict, what: str = "EXPR"):
    if not isinstance(text, str):
        return sympy.sympify(text)
    try:
        expr = parse_expr(text, local_dict={**_ALLOWED, **symbols}, transformations=standard_transformations)
    except (SyntaxError, TypeError, ValueError, AttributeError) as exc:
        raise InputError(f"{what}: cannot parse {text!r} ({exc})") from None
    if isinstance(expr, (list, tuple)):
        try:
            expr = sympy.Matrix(expr)
        except (TypeError, ValueError) as exc:
            raise InputError(f"{what}: expected a nested list [[...], [...]], found {text!r} ({exc})") from None
    unknown = sorted(str(s) for s in expr.free_symbols if s not in set(symbols.values()))
    if unknown:
        raise InputError(f"{what}: unknown symbol(s) {', '.join(unknown)}; declare them with --var NAME=LO:HI")
    return expr


def _verdict(status: str) -> Verdict:
    return {"proved": Verdict.PROVED, "refuted": Verdict.REFUTED}.get(status, Verdict.INCONCLUSIVE)


def check_bound(expr, variables: dict, *, below=None, above=None, outside_ball=None, strict: bool = True,
                tolerances: Tolerances = DEFAULT_TOLERANCES, progress=None, smt: bool = False,
                dreal: bool = False) -> Result:
    if (below is None) == (above is None):
        raise InputError("give exactly one of --below C and --above C")
    symbols, box = _symbols(variables)
    f = parse_claim_expression(expr, symbols)
    threshold = exact_number(below if below is not None else above, "--below/--above")
    g, c = (f, threshold) if below is not None else (-f, -threshold)
    ball = float(exact_number(outside_ball, "--outside-ball")) if outside_ball is not None else None
    origin = {s: 0 for s in box.symbols}
    contains_origin = all(lo <= 0 <= hi for lo, hi in zip(box.lower, box.upper))
    equilibrium = ball is None and c == 0 and contains_origin and sympy.simplify(g.subs(origin)) == 0
    started = time.perf_counter()
    outcome = certify_below(g, box, c, strict=strict, tolerances=tolerances, progress=progress,
                            outside_ball=ball, equilibrium=equilibrium)
    relation = ("<" if strict else "<=") if below is not None else (">" if strict else ">=")
    claim = f"{f} {relation} {threshold} on {box.to_dict()}" + (f" outside ‖x‖ < {ball}" if ball else "")
    bound = outcome.certified_upper
    if bound is not None and above is not None:
        bound = -bound
    witness = None
    if outcome.witness_point is not None:
        witness = {"point": dict(zip(map(str, box.symbols), outcome.witness_point)),
                   "value": str(outcome.witness_value if below is not None else -outcome.witness_value)}
    message = {"proved": f"{claim}: proved, certified bound {bound}",
               "refuted": f"{claim}: refuted at the witness",
               "inconclusive": f"{claim}: undecided ({outcome.stats.stopped_by}); "
                               f"undecided volume fraction {outcome.stats.undecided_volume_fraction:.3g}"}[outcome.status]
    details = {"cover": outcome.stats.to_dict()}
    if smt:
        details["cross_check"] = _smt_cross_check(g, box, c, strict, outcome, tolerances, ball, equilibrium)
    if dreal:
        details["dreal_cross_check"] = _dreal_cross_check(g, box, c, outcome, ball)
    return Result(_verdict(outcome.status), "REGION (interval branch and bound" +
                  (", local Taylor certificate at 0)" if equilibrium else ")"), message,
                  margin=(float(c) - outcome.certified_upper) if outcome.certified_upper is not None else None,
                  value={"certified_bound": bound}, witness=witness, details=details,
                  seconds=time.perf_counter() - started)


def _dreal_cross_check(g, box, c, outcome, ball) -> dict:
    """dReal's answer where it imports; δ-sat counts only once lyapcert re-evaluates the model."""
    from .smt import dreal_available, dreal_check_below

    available, reason = dreal_available()
    if not available:
        return {"solver": "dReal", "answer": f"skipped: dreal does not import here ({reason})", "agrees": None}
    bounds = {s: (lo, hi) for s, lo, hi in zip(box.symbols, box.lower, box.upper)}
    answer = dreal_check_below(g, bounds, c, inner_radius=ball or 0)
    answer["agrees"] = None if answer["status"] == "inconclusive" else answer["status"] == outcome.status
    return answer


def _smt_cross_check(g, box, c, strict, outcome, tolerances, ball, equilibrium) -> dict:
    """cvc5's answer on the same claim, and whether it agrees with lyapcert's verdict."""
    from .region import high_precision_value
    from .smt import cross_check_below, cvc5_available

    if not cvc5_available():
        return {"solver": "cvc5", "answer": "not installed (pip install lyapcert[smt])", "agrees": None}
    if ball is not None or equilibrium:
        return {"solver": "cvc5", "answer": "not sent (the claim excludes a neighbourhood)", "agrees": None}
    answer = cross_check_below(g, box, c, strict=strict)
    if answer["answer"] == "sat" and all(v is not None for v in answer["model"].values()):
        point = [answer["model"][str(s)] for s in box.symbols]
        value = high_precision_value(g, list(box.symbols), point)
        answer["model_reevaluated"] = str(value)
        answer["model_is_counterexample"] = bool(value >= c if strict else value > c)
    expected = {"proved": "unsat", "refuted": "sat"}.get(outcome.status)
    answer["agrees"] = None if answer["answer"] == "unknown" or expected is None else answer["answer"] == expected
    return answer


def check_matrix(matrix, variables: dict, *, kind: str, margin=0, tolerances: Tolerances = DEFAULT_TOLERANCES,
                 progress=None) -> Result:
    if kind not in ("psd", "nsd"):
        raise InputError("--matrix needs --psd or --nsd")
    symbols, box = _symbols(variables)
    if isinstance(matrix, str):
        Q = parse_claim_expression(matrix, symbols, "--matrix")
        if not isinstance(Q, sympy.MatrixBase):
            raise InputError(f"--matrix: expected a nested list [[...], [...]], found {matrix!r}")
    else:
        Q = sympy.Matrix(matrix)
    if Q.rows != Q.cols:
        raise InputError(f"--matrix: expected a square matrix, found {Q.rows}x{Q.cols}")
    if sympy.simplify(Q - Q.T) != sympy.zeros(Q.rows, Q.cols):
        raise InputError("--matrix: expected a symmetric matrix")
    level = exact_number(margin, "--margin")
    target = Q if kind == "psd" else -Q
    started = time.perf_counter()
    outcome = certify_matrix_lower_bound(target, box, level, tolerances=tolerances, progress=progress)
    sign = "⪰" if kind == "psd" else "⪯ −"
    witness = None
    if outcome.witness_point is not None:
        witness = {"point": dict(zip(map(str, box.symbols), outcome.witness_point)), "direction": outcome.witness_vector,
                   "rayleigh_quotient": str(outcome.witness_value if kind == "psd" else -outcome.witness_value)}
    lower = outcome.certified_lower
    return Result(_verdict(outcome.status), "REGION (Weyl matrix cover)",
                  f"Q {sign}{level}·I on {box.to_dict()}: {outcome.status}" +
                  (f", certified λ{'min' if kind == 'psd' else 'max'} bound {lower if kind == 'psd' else -lower}"
                   if lower is not None else ""),
                  margin=(lower - float(level)) if lower is not None else None, witness=witness,
                  details={"cover": outcome.stats.to_dict()}, seconds=time.perf_counter() - started)
