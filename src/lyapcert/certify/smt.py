"""Independent cross-check of a claim f < C over a box with the cvc5 SMT solver
(optional extra: ``pip install lyapcert[smt]``).

The negation ∃x ∈ box: f(x) >= C is sent through cvc5's Python API in
QF_NRAT (nonlinear real arithmetic with sin, cos, exp, π). ``unsat`` agrees
with a proof; ``unknown`` (common with transcendentals) is inconclusive; a
``sat`` model is a counterexample only after lyapcert re-evaluates it.
"""

from __future__ import annotations

import time
from fractions import Fraction

import sympy
from lyapcert.core.expression_reader import as_sympy
from lyapcert.certify.pointwise import confirms

__all__ = ["Translator", "cvc5_available", "cross_check_below", "dreal_available", "dreal_check_below", "translate"]


def cvc5_available() -> bool:
    try:
        import cvc5  # noqa: F401
    except ImportError:
        return False
    return True


class Translator:
    def __init__(self, solver, variables):
        import cvc5

        self.cvc5, self.kind, self.solver, self.variables = cvc5, cvc5.Kind, solver, variables

    def __call__(self, expr):
        k, s = self.kind, self.solver
        if expr in self.variables:
            return self.variables[expr]
        if expr.is_Rational:
            return s.mkReal(f"{expr.p}/{expr.q}")
        if expr is sympy.pi:
            return s.mkPi()
        if expr.is_Float:
            f = Fraction(float(expr))
            return s.mkReal(f"{f.numerator}/{f.denominator}")
        if expr.is_Add:
            return s.mkTerm(k.ADD, *[self(a) for a in expr.args])
        if expr.is_Mul:
            return s.mkTerm(k.MULT, *[self(a) for a in expr.args])
        if expr.is_Pow and expr.exp.is_Integer:
            base, n = self(expr.base), int(expr.exp)
            power = base if abs(n) == 1 else s.mkTerm(k.MULT, *([base] * abs(n)))
            return power if n > 0 else s.mkTerm(k.DIVISION, s.mkReal(1), power)
        if expr.is_Pow and expr.exp == sympy.Rational(1, 2):
            return s.mkTerm(k.SQRT, self(expr.base))
        simple = {sympy.sin: k.SINE, sympy.cos: k.COSINE, sympy.exp: k.EXPONENTIAL}
        if expr.func in simple:
            return s.mkTerm(simple[expr.func], self(expr.args[0]))
        if expr.func is sympy.Abs:
            a = self(expr.args[0])
            return s.mkTerm(k.ITE, s.mkTerm(k.GEQ, a, s.mkReal(0)), a, s.mkTerm(k.NEG, a))
        raise TypeError(f"cvc5 translation does not support {expr.func.__name__}")


def cross_check_below(expr, box, threshold, *, strict: bool = True, timeout_ms: int = 10_000) -> dict:
    """Ask cvc5 whether some x in the box has f(x) >= C (f(x) > C when not strict)."""
    import cvc5

    solver = cvc5.Solver()
    solver.setLogic("QF_NRAT")
    solver.setOption("produce-models", "true")
    solver.setOption("tlimit-per", str(int(timeout_ms)))
    real = solver.getRealSort()
    variables = {s: solver.mkConst(real, str(s)) for s in box.symbols}
    translate = Translator(solver, variables)
    k = cvc5.Kind
    for s, lo, hi in zip(box.symbols, box.lower, box.upper):
        solver.assertFormula(solver.mkTerm(k.LEQ, translate(as_sympy(lo)), variables[s]))
        solver.assertFormula(solver.mkTerm(k.LEQ, variables[s], translate(as_sympy(hi))))
    relation = k.GEQ if strict else k.GT
    solver.assertFormula(solver.mkTerm(relation, translate(as_sympy(expr)), translate(as_sympy(threshold))))
    started = time.perf_counter()
    answer = solver.checkSat()
    seconds = time.perf_counter() - started
    out = {"solver": f"cvc5 {getattr(cvc5, '__version__', '')}".strip(), "seconds": seconds,
           "answer": "unsat" if answer.isUnsat() else "sat" if answer.isSat() else "unknown",
           "reason": "" if (answer.isSat() or answer.isUnsat()) else str(answer)}
    if answer.isSat():
        model = {}
        for s, term in variables.items():
            value = solver.getValue(term)
            try:
                model[str(s)] = float(Fraction(value.getRealValue()))
            except (RuntimeError, ValueError, TypeError):
                model[str(s)] = None
        out["model"] = model
    return out


# -- dReal (δ-complete) ---------------------------------------------------------------------------
def dreal_available() -> tuple[bool, str]:
    """(True, version) where ``import dreal`` works; (False, one-line reason) elsewhere (the PyPI
    wheel needs a system libibex that many machines lack)."""
    try:
        import dreal  # noqa: F401
    except Exception as exc:  # ImportError or the loader's OSError for a missing libibex
        return False, f"{type(exc).__name__}: {str(exc).splitlines()[0][:100]}"
    return True, getattr(dreal, "__version__", "dreal")


def translate(expr, variables: dict, ops: dict):
    """sympy → another solver's terms, by structural recursion. ``ops`` maps 'rational'(p, q), 'pi',
    'add'(a, b), 'mul'(a, b), 'inv'(a), 'sqrt', 'sin', 'cos', 'exp' to the target's constructors."""
    expr = as_sympy(expr)
    if expr in variables:
        return variables[expr]
    if expr.is_Rational:
        return ops["rational"](int(expr.p), int(expr.q))
    if expr is sympy.pi:
        return ops["pi"]()
    if expr.is_Add or expr.is_Mul:
        combine = ops["add"] if expr.is_Add else ops["mul"]
        out = translate(expr.args[0], variables, ops)
        for a in expr.args[1:]:
            out = combine(out, translate(a, variables, ops))
        return out
    if expr.is_Pow and expr.exp.is_Integer and expr.exp != 0:
        base = translate(expr.base, variables, ops)
        out = base
        for _ in range(abs(int(expr.exp)) - 1):
            out = ops["mul"](out, base)
        return out if expr.exp > 0 else ops["inv"](out)
    if expr.is_Pow and expr.exp == sympy.Rational(1, 2):
        return ops["sqrt"](translate(expr.base, variables, ops))
    for f, name in ((sympy.sin, "sin"), (sympy.cos, "cos"), (sympy.exp, "exp")):
        if expr.func is f:
            return ops[name](translate(expr.args[0], variables, ops))
    raise TypeError(f"translation does not support {expr.func.__name__}")


def _dreal_ops():
    import dreal

    return {"rational": lambda p, q: p / q, "pi": lambda: 3.141592653589793,
            "add": lambda a, b: a + b, "mul": lambda a, b: a * b, "inv": lambda a: 1 / a,
            "sqrt": dreal.sqrt, "sin": dreal.sin, "cos": dreal.cos, "exp": dreal.exp}


def _dreal_term(expr, variables):
    return translate(expr, variables, _dreal_ops())


def dreal_check_below(expr, bounds: dict, threshold, *, inner_radius=0, delta: float = 1e-3) -> dict:
    """Ask dReal for x in the box (‖x‖ ≥ inner_radius) with f(x) ≥ C.

    ``unsat`` proves f < C there. ``δ-sat`` only says a δ-weakening is satisfiable: it decides
    nothing until lyapcert re-evaluates the returned box's midpoint (status 'refuted' only then).
    """
    import dreal


    variables = {s: dreal.Variable(str(s)) for s in bounds}
    constraints = []
    for s, (lo, hi) in bounds.items():
        constraints += [variables[s] >= _dreal_term(lo, variables), variables[s] <= _dreal_term(hi, variables)]
    if inner_radius:
        constraints.append(sum(variables[s] ** 2 for s in bounds) >= float(inner_radius) ** 2)
    constraints.append(_dreal_term(expr, variables) >= _dreal_term(threshold, variables))
    started = time.perf_counter()
    box = dreal.CheckSatisfiability(dreal.And(*constraints), delta)
    seconds = time.perf_counter() - started
    if box is None:
        return {"solver": "dReal", "answer": "unsat", "status": "proved", "seconds": seconds}
    point = [box[variables[s]].mid() for s in bounds]
    counterexample = confirms(expr, list(bounds), point, threshold, at_least=True)
    return {"solver": "dReal", "answer": "delta-sat", "status": "refuted" if counterexample else "inconclusive",
            "model": dict(zip(map(str, bounds), point)), "model_is_counterexample": counterexample,
            "seconds": seconds, "delta": delta}
