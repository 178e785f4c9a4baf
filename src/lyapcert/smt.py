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

__all__ = ["cvc5_available", "cross_check_below"]


def cvc5_available() -> bool:
    try:
        import cvc5  # noqa: F401
    except ImportError:
        return False
    return True


class _Translator:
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
    translate = _Translator(solver, variables)
    k = cvc5.Kind
    for s, lo, hi in zip(box.symbols, box.lower, box.upper):
        solver.assertFormula(solver.mkTerm(k.LEQ, translate(sympy.sympify(lo)), variables[s]))
        solver.assertFormula(solver.mkTerm(k.LEQ, variables[s], translate(sympy.sympify(hi))))
    relation = k.GEQ if strict else k.GT
    solver.assertFormula(solver.mkTerm(relation, translate(sympy.sympify(expr)), translate(sympy.sympify(threshold))))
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
