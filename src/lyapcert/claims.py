"""Claims stated directly, without a proof module.

``check_bound("x**2*sin(y) - 3", {"x": ("-1", "1"), "y": ("0", "pi")}, below=0)``
decides f < C over the box (``above`` for f > C), optionally only outside a
ball ‖x‖₂ < R. When f(0) = 0, C = 0 and 0 lies in the box, the neighbourhood of
the equilibrium is handled by the local Taylor certificate (lyapcert.certify.local).
``check_matrix`` decides Q(θ) ⪰ margin·I (psd) or Q(θ) ⪯ −margin·I (nsd).
Both return a :class:`Result` whose verdict maps to the exit status of `verify`.
"""

from __future__ import annotations

import time
from itertools import islice, product

import numpy as np
import sympy
from lyapcert.core.errors import InputError
from lyapcert.core.expression_cost import check_expression_cost, check_variable_count
from lyapcert.core.expression_reader import CLAIM_FUNCTIONS, check_variable_name, read_expression
from lyapcert.core.gainfile import exact_number
from lyapcert.core.limits import MAX_CLAIM_MATRIX_SIZE
from lyapcert.certify.region import Box, certify_below, certify_matrix_lower_bound
from lyapcert.core.results import Result, Verdict
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances
from lyapcert.certify.interval import Interval, compile_interval, interval_constant
from lyapcert.certify.pointwise import high_precision_value
from lyapcert.certify.smt import cross_check_below, cvc5_available, dreal_available, dreal_check_below

__all__ = ["check_bound", "check_matrix", "parse_claim_expression"]


def _symbols(variables: dict):
    if not variables:
        raise InputError("--var: at least one variable NAME=LO:HI is needed")
    check_variable_count(len(variables), "--var")
    symbols = {check_variable_name(name, "--var"): sympy.Symbol(name, real=True) for name in variables}
    bounds = {}
    for name, (lo, hi) in variables.items():
        lo_v, hi_v = exact_number(lo, f"--var {name} (lower)"), exact_number(hi, f"--var {name} (upper)")
        if not lo_v <= hi_v:
            raise InputError(f"--var {name}: lower bound {lo} is above upper bound {hi}")
        bounds[symbols[name]] = (lo_v, hi_v)
    return symbols, Box.of(bounds)


def parse_claim_expression(text, symbols: dict, what: str = "EXPR", *, matrix: bool = False):
    """A claim's expression (or, with ``matrix``, its matrix) from the command line, through the one safe
    reader: the declared variables, numbers, pi, E, + - * / ** and the functions of CLAIM_FUNCTIONS."""
    if isinstance(text, sympy.Basic):  # from the Python API: already an expression
        expr = sympy.Matrix(text) if matrix and not isinstance(text, sympy.MatrixBase) else text
    else:
        expr = read_expression(text, symbols, field=what, functions=CLAIM_FUNCTIONS, matrix=matrix,
                               unknown_hint="; declare it with --var NAME=LO:HI")
    if matrix and not isinstance(expr, sympy.MatrixBase):
        raise InputError(f"{what}: expected a nested list [[...], [...]], found {text!r}")
    if not matrix and isinstance(expr, sympy.MatrixBase):
        raise InputError(f"{what}: expected one expression, found a matrix")
    unknown = sorted(str(s) for s in expr.free_symbols if s not in set(symbols.values()))
    if unknown:
        raise InputError(f"{what}: unknown symbol(s) {', '.join(unknown)}; declare them with --var NAME=LO:HI")
    check_expression_cost(expr, list(symbols.values()), what)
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
    ball = None
    if outside_ball is not None:
        radius = exact_number(outside_ball, "--outside-ball")
        if not radius > 0:
            raise InputError(f"--outside-ball: expected a radius R > 0, found {outside_ball}")
        ball = float(radius)
    origin = {s: 0 for s in box.symbols}
    contains_origin = all(lo <= 0 <= hi for lo, hi in zip(box.lower, box.upper))
    equilibrium = ball is None and c == 0 and contains_origin and sympy.simplify(g.subs(origin)) == 0
    started = time.perf_counter()
    relation = ("<" if strict else "<=") if below is not None else (">" if strict else ">=")
    claim = f"{f} {relation} {threshold} on {box.to_dict()}" + (f" outside ‖x‖ < {ball}" if ball else "")
    outside_domain = _domain_failure(f, box, claim, tolerances)
    if outside_domain is not None:
        outside_domain.seconds = time.perf_counter() - started
        return outside_domain
    outcome = certify_below(g, box, c, strict=strict, tolerances=tolerances, progress=progress,
                            outside_ball=ball, equilibrium=equilibrium)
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
    cover = "Bernstein" if outcome.stats.method == "bernstein" else "interval"
    return Result(_verdict(outcome.status), f"REGION ({cover} branch and bound" +
                  (", local Taylor certificate at 0)" if equilibrium else ")"), message,
                  margin=(float(c) - outcome.certified_upper) if outcome.certified_upper is not None else None,
                  value={"certified_bound": bound}, witness=witness, details=details,
                  seconds=time.perf_counter() - started)


def domain_conditions(expr) -> list:
    """(argument, strict) pairs such that ``expr`` is real exactly where every argument is >= 0 (strict:
    > 0): the radicands of square roots (even roots) and the arguments of logarithms."""
    conditions = []
    for node in sympy.preorder_traversal(expr):
        if isinstance(node, sympy.Pow) and node.exp.is_Rational and not node.exp.is_Integer and node.exp.q % 2 == 0:
            conditions.append((node.base, node.exp < 0))
        elif isinstance(node, sympy.log):
            conditions.append((node.args[0], True))
    return conditions


def _enclosure_lower(expr, box) -> float:
    """A rigorous lower bound of expr over the whole box (one interval evaluation, rounding outward)."""

    inputs = [Interval(interval_constant(lo).lo, interval_constant(hi).hi) for lo, hi in zip(box.lower, box.upper)]
    try:
        return float(np.min(compile_interval(expr, box.symbols)(*inputs).lo))
    except (TypeError, ValueError):
        return -np.inf


def _exact_corner_outside(argument, box, strict: bool, max_corners: int = 1024):
    """A corner of the box (or its centre) where the argument is exactly < 0 (strict: <= 0), decided in exact
    arithmetic; None if there is none among them."""
    symbols = list(box.symbols)
    centre = [tuple((lo + hi) / 2 for lo, hi in zip(box.lower, box.upper))]
    corners = islice(product(*[(lo, hi) for lo, hi in zip(box.lower, box.upper)]), max_corners)
    for point in centre + list(corners):
        value = argument.xreplace(dict(zip(symbols, point)))
        if value.is_negative or (strict and value.is_zero):
            return {str(s): str(v) for s, v in zip(symbols, point)}, value
    return None


def _domain_failure(f, box, claim: str, tolerances) -> Result | None:
    """None when f is certified real on the whole box; otherwise the refutation (a point where it is not
    real) or the reason it stays undecided. A claim about a function that is not real everywhere on the box
    is never proved."""
    for argument, strict in domain_conditions(f):
        what = f"{'log' if strict else 'sqrt'} argument {argument}"
        if _enclosure_lower(argument, box) > 0 or (not strict and _enclosure_lower(argument, box) >= 0):
            continue  # one rigorous enclosure over the whole box settles it
        corner = _exact_corner_outside(argument, box, strict)
        if corner is not None:
            point, value = corner
            return Result(Verdict.REFUTED, "REGION (domain of the function, exact at a corner)",
                          f"{claim}: refuted: the function is not real at the witness ({what} = {value} there)",
                          witness={"point": point, "value": f"{what} = {value}"},
                          details={"domain": {"argument": str(argument), "strict": strict}})
        outcome = certify_below(-argument, box, 0, strict=True, tolerances=tolerances)
        if outcome.status == "proved":
            continue
        if outcome.status != "refuted" and not strict:  # a radicand may touch 0; ask for a point below it
            outcome = certify_below(-argument, box, 0, strict=False, tolerances=tolerances)
            if outcome.status == "proved":
                continue
        if outcome.status == "refuted":
            point = dict(zip(map(str, box.symbols), outcome.witness_point))
            return Result(Verdict.REFUTED, "REGION (domain of the function)",
                          f"{claim}: refuted: the function is not real at the witness ({what} = "
                          f"{-outcome.witness_value} {'<=' if strict else '<'} 0 there)",
                          witness={"point": point, "value": f"{what} = {-outcome.witness_value}"},
                          details={"domain": {"argument": str(argument), "strict": strict}})
        return Result(Verdict.INCONCLUSIVE, "REGION (domain of the function)",
                      f"{claim}: undecided: the {what} could not be certified {'>' if strict else '>='} 0 on the "
                      f"whole box ({outcome.stats.stopped_by}), so the function may not be real everywhere",
                      details={"domain": {"argument": str(argument), "strict": strict}})
    return None


def _dreal_cross_check(g, box, c, outcome, ball) -> dict:
    """dReal's answer where it imports; δ-sat counts only once lyapcert re-evaluates the model."""

    available, reason = dreal_available()
    if not available:
        return {"solver": "dReal", "answer": f"skipped: dreal does not import here ({reason})", "agrees": None}
    bounds = {s: (lo, hi) for s, lo, hi in zip(box.symbols, box.lower, box.upper)}
    answer = dreal_check_below(g, bounds, c, inner_radius=ball or 0)
    answer["agrees"] = None if answer["status"] == "inconclusive" else answer["status"] == outcome.status
    return answer


def _smt_cross_check(g, box, c, strict, outcome, tolerances, ball, equilibrium) -> dict:
    """cvc5's answer on the same claim, and whether it agrees with lyapcert's verdict."""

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
        Q = parse_claim_expression(matrix, symbols, "--matrix", matrix=True)
        if not isinstance(Q, sympy.MatrixBase):
            raise InputError(f"--matrix: expected a nested list [[...], [...]], found {matrix!r}")
    else:
        Q = sympy.Matrix(matrix)
    if Q.rows != Q.cols:
        raise InputError(f"--matrix: expected a square matrix, found {Q.rows}x{Q.cols}")
    if Q.rows > MAX_CLAIM_MATRIX_SIZE:
        raise InputError(f"--matrix: expected at most {MAX_CLAIM_MATRIX_SIZE} rows (MAX_CLAIM_MATRIX_SIZE), "
                         f"found {Q.rows}")
    if not isinstance(matrix, str):  # read from text, its entries were held to the limits already
        check_expression_cost(Q, list(symbols.values()), "--matrix")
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
