"""Reusable obligation checks. Each factory returns ``check(ctx) -> Result``.

Proof modules wire these to their model objects through small getters
(``lambda ctx: ...``); the mathematics and the verdict rules live here.
"""

from __future__ import annotations

import functools

from fractions import Fraction

import sympy

from lyapcert.certify import pointwise

from lyapcert.certify import region
from lyapcert.certify.implicit import check_zero_along
from lyapcert.exact.eigen import lambda_min_bracket, spectral_norm_bracket
from lyapcert.core.cache import ProcessMemo
from lyapcert.core.errors import InternalInconsistency, ModelError
from lyapcert.exact.identities import canonical_srepr, check_zero
from lyapcert.certify.lmi import AffineMatrix, LmiProblem, solve_lmi
from lyapcert.exact.rational import positive_definite_certificate, to_fraction
from lyapcert.core.results import Result, Verdict, weakest
from lyapcert.certify.vertex import reduce_to_vertices

__all__ = [
    "identity",
    "logic",
    "vertex_spectral_norm",
    "eigenvalue_exceeds_constant",
    "matrix_bound_at_vertices",
    "vertex_lambda_min",
    "all_of",
    "negative_at_witness",
    "implication",
    "conclusion_from",
]

_STATUS = {
    "proved": Verdict.PROVED,
    "refuted": Verdict.REFUTED,
    "holds-numerically": Verdict.HOLDS_NUMERICALLY,
    "inconclusive": Verdict.INCONCLUSIVE,
}


def _srepr(expr) -> str:
    """The certificate text of an identity; a sweep over gains meets the same gain-free identities at every point.
    Matrices are mutable (unhashable), so they are printed afresh."""
    try:
        hash(expr)
    except TypeError:
        return canonical_srepr(expr)
    return _srepr_of_hashable(expr)


@functools.lru_cache(maxsize=1024)
def _srepr_of_hashable(expr) -> str:
    return canonical_srepr(expr)


def identity(get_expr, claim: str, along=None):
    """``get_expr(ctx)`` returns an expression (or matrix, or dict name -> expr)
    that the claim says is identically zero. With ``along(ctx)``, an ``ImplicitUnknowns``, the expressions may
    hold its unknowns (q̈ solving M(q)q̈ = ..., say), and the claim is that they vanish at the solution."""

    def check(ctx) -> Result:
        exprs = get_expr(ctx)
        if not isinstance(exprs, dict):
            exprs = {claim: exprs}
        implicit = along(ctx) if along is not None else None
        parts, verdicts, certificates, witness = {}, [], [], None
        for name, expr in exprs.items():
            outcome = (check_zero(expr, tolerances=ctx.tolerances) if implicit is None
                       else check_zero_along(expr, implicit, tolerances=ctx.tolerances))
            verdict = _STATUS[outcome.status]
            verdicts.append(verdict)
            parts[name] = {"verdict": verdict.value, "residual": outcome.residual}
            if verdict is Verdict.PROVED:
                certificates.append({"type": "symbolic-identity", "label": name, "claim": "expression == 0",
                                     "expression": _srepr(expr)})
            if verdict is Verdict.REFUTED and witness is None:
                witness = {"identity": name, "entry": outcome.entry, **outcome.witness}
        verdict = weakest(verdicts)
        message = {
            Verdict.PROVED: f"{claim}: holds exactly (canonical residual 0)",
            Verdict.REFUTED: f"{claim}: refuted, nonzero residual at the witness",
            Verdict.HOLDS_NUMERICALLY: f"{claim}: residual not reduced to 0 symbolically, zero at every probe",
            Verdict.INCONCLUSIVE: f"{claim}: not decided (a probe could not be evaluated)",
        }[verdict]
        method = "EXACT (sympy, canonical trig reduction)" + (
            "; refutations along the loop with its unknowns in interval arithmetic" if implicit is not None else "")
        return Result(verdict, method, message, witness=witness,
                      certificates=certificates, details={"parts": parts})

    return check


def logic(premises: tuple, argument: str, extra=None, refute_with=None):
    """An implication step: the conclusion holds as strongly as its weakest premise.

    A refuted premise makes the step inapplicable (inconclusive), not false,
    unless ``refute_with(ctx)`` turns the premise's witness into a witness
    against the conclusion itself (a Result, or None).
    ``extra(ctx) -> (Verdict, dict)`` adds a directly checked premise.
    """

    def check(ctx) -> Result:
        verdicts = {p: ctx.result(p).verdict for p in premises}
        details = {"premises": {p: v.value for p, v in verdicts.items()}, "argument": argument}
        extra_verdict = Verdict.PROVED
        if extra is not None:
            extra_verdict, extra_details = extra(ctx)
            details.update(extra_details)
        combined = weakest(list(verdicts.values()) + [extra_verdict])
        if combined is Verdict.REFUTED:
            failed = [p for p, v in verdicts.items() if v is Verdict.REFUTED]
            direct = refute_with(ctx) if refute_with is not None else None
            if direct is not None:
                direct.details.update(details)
                direct.caused_by = tuple(failed)
                return direct
            return Result(Verdict.INCONCLUSIVE, "LOGIC",
                          f"premise(s) {', '.join(failed) or 'direct check'} refuted: the argument does not apply",
                          details=details)
        return Result(combined, "LOGIC", f"{argument} (premises: {', '.join(premises) or 'none'})", details=details)

    return check


#: model constants computed in this process: (matrix, coordinates, features, box, tolerances) -> Result
_MODEL_CONSTANTS = ProcessMemo(256)


def vertex_spectral_norm(get_matrix, get_coordinates, get_features, get_box):
    """Model constant sup_q ‖A(q)‖₂: vertex reduction (exact brackets), interval cross-check."""

    def check(ctx) -> Result:
        A, coords, features, box = get_matrix(ctx), get_coordinates(ctx), get_features(ctx), get_box(ctx)
        if A != A.T:
            raise ModelError("matrix is not symmetric; the spectral-norm vertex reduction assumes symmetry")
        # a model constant: every gain set of one model asks for the same one, computed here once
        key = (sympy.ImmutableMatrix(A), tuple(coords), tuple(features), box, ctx.tolerances)
        known = _MODEL_CONSTANTS.get(key)
        if known is None:
            known = _spectral_norm_sup(A, coords, features, box, ctx.tolerances)
            _MODEL_CONSTANTS.put(key, known)
        return known

    return check


def _spectral_norm_sup(A, coords, features, box, tolerances) -> Result:
    reduction = reduce_to_vertices(A, coords, features)
    brackets = [spectral_norm_bracket(v.matrix, label=f"vertex {v.features}") for v in reduction.vertices]
    best = max(range(len(brackets)), key=lambda i: brackets[i].upper)
    lower = max(b.lower for b in brackets)
    upper = max(b.upper for b in brackets)
    norm_expr = _symmetric_spectral_norm_expr(A)
    cross = region.enclose_max(norm_expr, box, tolerances=tolerances)
    if cross.upper < float(lower) * (1 - 1e-9) or cross.attained > float(upper) * (1 + 1e-9):
        raise InternalInconsistency(
            f"vertex bracket [{float(lower)}, {float(upper)}] and interval enclosure "
            f"[{cross.attained}, {cross.upper}] disagree"
        )
    vertex = reduction.vertices[best]
    return Result(
        Verdict.PROVED, "ENCL (exact vertex reduction; interval branch and bound cross-check)",
        f"sup ‖·‖₂ ∈ [{float(lower):.10g}, {float(upper):.10g}], attained at q = "
        f"({', '.join(str(c) for c in vertex.configuration)})",
        value={"lower": lower, "upper": upper, "argmax": [str(c) for c in vertex.configuration]},
        certificates=[c for b in brackets for c in b.certificates if c["type"] == "ldl-positive-definite"],
        details={"vertex_reduction": reduction.to_dict(),
                 "vertex_norms": [{"features": list(v.features), "lower": br.lower, "upper": br.upper}
                                  for v, br in zip(reduction.vertices, brackets)],
                 "interval_cross_check": cross.to_dict()},
    )


def _symmetric_spectral_norm_expr(A):
    if A.shape == (2, 2):
        half_trace = (A[0, 0] + A[1, 1]) / 2
        radius = sympy.sqrt(((A[0, 0] - A[1, 1]) / 2) ** 2 + A[0, 1] ** 2)
        return sympy.Abs(half_trace) + radius
    # general n: Frobenius norm is an upper bound only; used as a cross-check ceiling
    return sympy.sqrt(sum(e**2 for e in A))


def eigenvalue_exceeds_constant(get_matrix, constant_id: str, claim: str):
    """λmin(K) > c where c is a model constant certified by obligation ``constant_id``."""

    def check(ctx) -> Result:
        K = get_matrix(ctx)
        bracket = lambda_min_bracket(K, label="gain")
        constant = ctx.result(constant_id)
        if constant.verdict is not Verdict.PROVED:
            return Result(Verdict.INCONCLUSIVE, "EXACT", f"{constant_id} is not proved; c is not certified")
        c_lo, c_hi = constant.value["lower"], constant.value["upper"]
        margin_lo, margin_hi = bracket.lower - c_hi, bracket.upper - c_lo
        value = {"lambda_min": bracket.to_dict(), "constant": {"lower": c_lo, "upper": c_hi}}
        if margin_lo > 0:
            return Result(Verdict.PROVED, "EXACT (rational brackets)", f"{claim}: holds with margin ≥ {float(margin_lo):.6g}",
                          margin=margin_lo, value=value, certificates=[bracket.certificates[0]])
        if margin_hi <= 0:
            witness = {"configuration": constant.value.get("argmax"),
                       "norm_at_configuration_at_least": c_lo, "lambda_min_at_most": bracket.upper}
            return Result(Verdict.REFUTED, "EXACT (rational brackets)",
                          f"{claim}: violated by {float(-margin_hi):.6g}", margin=margin_hi, value=value,
                          witness=witness, certificates=[bracket.certificates[1]])
        return Result(Verdict.INCONCLUSIVE, "EXACT", f"{claim}: brackets overlap", margin=margin_lo, value=value)

    return check


def vertex_lambda_min(get_matrix, get_coordinates, get_features, claim: str):
    """Model constant inf_q λmin(A(q)) by exact vertex reduction (concavity of λmin)."""

    def check(ctx) -> Result:
        A, coords, features = get_matrix(ctx), get_coordinates(ctx), get_features(ctx)
        reduction = reduce_to_vertices(A, coords, features)
        brackets = [lambda_min_bracket(v.matrix, label=f"vertex {v.features}") for v in reduction.vertices]
        worst = min(range(len(brackets)), key=lambda i: brackets[i].lower)
        lower, upper = min(b.lower for b in brackets), min(b.upper for b in brackets)
        verdict = Verdict.PROVED if lower > 0 else (Verdict.REFUTED if upper <= 0 else Verdict.INCONCLUSIVE)
        return Result(
            verdict, "ENCL (exact vertex reduction)",
            f"{claim}: inf λmin ∈ [{float(lower):.10g}, {float(upper):.10g}]",
            margin=lower, value={"lower": lower, "upper": upper,
                                 "argmin": [str(c) for c in reduction.vertices[worst].configuration]},
            certificates=[b.certificates[0] for b in brackets],
            details={"vertex_reduction": reduction.to_dict()},
        )

    return check


def matrix_bound_at_vertices(get_matrix, get_coordinates, get_features, get_box, get_level, claim: str):
    """Q(q) ⪰ ε·I for all q: margin-maximising LMI at the vertices (exact re-check),
    refutation by an exact rational direction, interval (Weyl) cover as cross-check."""

    def check(ctx) -> Result:
        Q, coords, features = get_matrix(ctx), get_coordinates(ctx), get_features(ctx)
        level = to_fraction(get_level(ctx))
        reduction = reduce_to_vertices(Q, coords, features)
        blocks = tuple(AffineMatrix.from_sympy(f"vertex {v.features}", v.matrix, []) for v in reduction.vertices)
        solution = solve_lmi(LmiProblem(variables=(), inequalities=blocks), ctx.tolerances)
        cross = region.certify_matrix_lower_bound(Q, get_box(ctx), level, tolerances=ctx.tolerances)
        details = {"vertex_reduction": reduction.to_dict(), "lmi_float_margin": solution.float_margin,
                   "region_cross_check": {"status": cross.status, "certified_lower": cross.certified_lower,
                                          "stats": cross.stats.to_dict()}}
        if solution.status == "optimal" and solution.exact_ok and solution.margin >= level:
            if cross.status == "refuted":
                raise InternalInconsistency(f"{claim}: LMI certificate and interval cover disagree")
            return Result(Verdict.PROVED, "LMI at vertices (Clarabel, exact LDLᵀ re-check); REGION cross-check",
                          f"{claim}: λmin ≥ {float(solution.margin):.6g} ≥ ε = {float(level):.6g} for every q",
                          margin=solution.margin - level, value={"certified_lambda_min_lower": solution.margin},
                          solver=solution.solver, certificates=solution.certificates, details=details)
        # Look for an exact violating direction at a vertex: exact arithmetic alone, whatever the solver said.
        for vertex, block in zip(reduction.vertices, blocks):
            holds, cert = positive_definite_certificate(block.exact({}), level, label=block.label)
            if not holds:
                if cross.status == "proved":
                    raise InternalInconsistency(f"{claim}: vertex witness and interval cover disagree")
                x = [float(Fraction(v)) for v in cert["x"]]
                return Result(
                    Verdict.REFUTED, "LMI at vertices; exact rational witness direction",
                    f"{claim}: violated at q = ({', '.join(map(str, vertex.configuration))}): "
                    f"xᵀ(Q − εI)x = {float(Fraction(cert['value'])):.6g} ≤ 0",
                    margin=solution.float_margin - float(level) if solution.float_margin is not None else None,
                    witness={"configuration": [str(c) for c in vertex.configuration], "direction": x,
                             "quadratic_form_minus_level": Fraction(cert["value"])},
                    solver=solution.solver, certificates=[cert], details=details,
                )
        if solution.status != "optimal":
            return Result(Verdict.INCONCLUSIVE, "LMI", f"solver status {solution.status}", solver=solution.solver,
                          details=details)
        return Result(Verdict.HOLDS_NUMERICALLY if solution.float_margin and solution.float_margin > float(level) else Verdict.INCONCLUSIVE,
                      "LMI", f"{claim}: no exact certificate at the requested margin",
                      margin=solution.float_margin - float(level) if solution.float_margin is not None else None,
                      solver=solution.solver, details=details)

    return check


def negative_at_witness(get_expr, get_symbols, get_point, premise: str, claim: str):
    """Refute 'expr > 0 away from 0' at a point derived from ``premise``'s witness,
    re-evaluated with 50 digits; None when no such point is available."""

    def refute(ctx):
        point = get_point(ctx, ctx.result(premise).witness or {})
        if point is None:
            return None
        expr, symbols = get_expr(ctx), list(get_symbols(ctx))
        value = pointwise.high_precision_value(expr, symbols, point, ctx.tolerances.identity_probe_digits)
        if not pointwise.confirms(expr, symbols, point, 0, at_least=False, strict=True):
            return None
        return Result(Verdict.REFUTED, "LOGIC + 50-digit re-evaluation",
                      f"{claim}: value {float(value):.6g} < 0 at a nonzero state (from the witness of {premise})",
                      margin=float(value), witness={"state": [float(c) for c in point], "value": str(value)})

    return refute


def all_of(*checks, method: str | None = None):
    """Conjunction of several checks: weakest verdict, merged evidence."""

    def check(ctx) -> Result:
        results = [c(ctx) for c in checks]
        verdict = weakest(r.verdict for r in results)
        first_bad = next((r for r in results if r.verdict is verdict), results[0])
        witness = next((r.witness for r in results if r.witness), None)
        margins = [r.margin for r in results if r.margin is not None]
        return Result(
            verdict, method or " + ".join(r.method for r in results),
            " | ".join(r.message for r in results),
            margin=min(margins) if margins else None, witness=witness,
            certificates=[c for r in results for c in r.certificates],
            refutes_conclusion=any(r.refutes_conclusion for r in results),
            details={f"part{i + 1}": r.to_dict() for i, r in enumerate(results)},
            value=first_bad.value,
        )

    return check


def implication(premises: tuple, conclusion: str, argument: str, side_condition=None, conclusion_margin=None):
    """The step 'premises ⇒ conclusion' is valid when its side condition holds.

    Its verdict is that of the side condition (e.g. a symmetry identity), not
    of the premises: the step can be valid while its premise fails. If every
    premise is proved and the conclusion refuted, two checks disagree, unless
    the conclusion asks for a margin the step does not give: with
    ``conclusion_margin(ctx)`` = m, a premise proved with a certified margin
    below m leaves the conclusion's refutation consistent (the step gives > 0,
    not ≥ m), and the report says so.
    """

    def check(ctx) -> Result:
        side = side_condition(ctx) if side_condition else Result(Verdict.PROVED, "LOGIC", "no side condition")
        premise_verdicts = {p: ctx.result(p).verdict.value for p in premises}
        applies = all(v == Verdict.PROVED.value for v in premise_verdicts.values())
        note = ""
        if applies and conclusion in ctx.results and ctx.result(conclusion).verdict is Verdict.REFUTED:
            margins = [ctx.result(p).margin for p in premises]
            needed = conclusion_margin(ctx) if conclusion_margin else None
            if needed is None or any(m is None for m in margins) or not min(margins) < needed:
                raise InternalInconsistency(f"{'+'.join(premises)} proved, {conclusion} refuted, but {argument}")
            note = (f"; {conclusion} is refuted only at its margin: the premises' certified margin "
                    f"{float(min(margins)):.6g} is below the {float(needed):.6g} it asks for")
        return Result(side.verdict, f"LOGIC ({side.method})",
                      f"{argument}; {'applies' if applies else 'does not apply'} here "
                      f"({', '.join(f'{k} {v}' for k, v in premise_verdicts.items())}){note}",
                      certificates=side.certificates, witness=side.witness,
                      details={"premises": premise_verdicts, "applies": applies, "side_condition": side.to_dict()})

    return check


def conclusion_from(premises: tuple, argument: str, side_condition=None):
    """A conclusion reached by an argument from premises: proved only when every premise is proved and the
    argument's side condition holds. A premise that is not proved leaves the conclusion inconclusive (the
    argument does not establish it here), never proved; it is not refuted either, which needs a witness."""

    def check(ctx) -> Result:
        premise_verdicts = {p: ctx.result(p).verdict for p in premises}
        missing = [p for p, v in premise_verdicts.items() if v is not Verdict.PROVED]
        if missing:
            return Result(Verdict.INCONCLUSIVE, "LOGIC",
                          f"{argument}: does not apply here, its premise(s) "
                          + ", ".join(f"{p} ({premise_verdicts[p].value})" for p in missing) + " not proved",
                          details={"premises": {p: v.value for p, v in premise_verdicts.items()}, "applies": False})
        side = side_condition(ctx) if side_condition else Result(Verdict.PROVED, "LOGIC", "no side condition")
        message = (f"{argument}; applies here ({', '.join(premises)} proved)" if side.verdict is Verdict.PROVED else
                   f"{argument}: {', '.join(premises)} proved, but not its side condition: {side.message}")
        return Result(side.verdict, f"LOGIC ({side.method})", message,
                      margin=side.margin, certificates=side.certificates, witness=side.witness,
                      details={"premises": {p: v.value for p, v in premise_verdicts.items()}, "applies": True,
                               "side_condition": side.to_dict()})

    return check

