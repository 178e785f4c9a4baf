"""lyapcert's certified region of attraction beside Drake's RegionOfAttraction, on the same f and V.

Run: pip install -e ".[roa-bench]" && python benchmarks/roa_drake.py [--runs N] [--width W]

Drake returns one level ρ from a floating-point SOS program; lyapcert returns a bracket [c_lo, c_hi] with c_lo
proved and c_hi witnessed. For each case the V is Drake's own: the default quadratic Lyapunov function of the
linearisation where Drake picks it (read back from its answer and given to lyapcert as exact rationals of the
same floats), or the stated one. Prints both levels, both median times over N runs, and where Drake's level
lies: inside the bracket, below it (sound but conservative), or above it (then lyapcert's witness is a point
of Drake's claimed region where V̇ >= 0, re-evaluated at 50 digits).
"""

import argparse
import statistics
import sys
import time
from fractions import Fraction

import numpy as np
import sympy

try:
    from pydrake.symbolic import Variable, Polynomial
    from pydrake.systems.analysis import RegionOfAttraction, RegionOfAttractionOptions
    from pydrake.systems.primitives import SymbolicVectorSystem
except ImportError:
    sys.exit('this benchmark needs Drake: pip install -e ".[roa-bench]"')

from lyapcert.attraction import region_of_attraction  # noqa: E402
from lyapcert.core.expression_reader import read_expression  # noqa: E402

#: name, variables, f (text both tools read), V (None: Drake's default quadratic V)
CASES = [
    ("time-reversed Van der Pol", ["x1", "x2"], ["-x2", "x1 + (x1**2 - 1)*x2"], None),
    ("damped pendulum, cubic sin", ["x1", "x2"], ["x2", "-(x1 - x1**3/6) - x2"], None),
    ("ring, c* = 1", ["x1", "x2"], ["-x1 + x1*(x1**2 + x2**2)", "-x2 + x2*(x1**2 + x2**2)"], "x1**2 + x2**2"),
    ("3-state polynomial", ["x1", "x2", "x3"], ["-x1 + x2*x3", "-x2 + x1*x3", "-x3 + x1*x2"], "x1**2 + x2**2 + x3**2"),
]


def _drake_expression(text, variables):
    """The text read by lyapcert's safe reader, then rebuilt node by node in Drake's symbolic types."""
    names = {name: sympy.Symbol(name, real=True) for name in variables}
    expr = read_expression(text, names, field="case")

    def build(node):
        if node.is_Symbol:
            return variables[str(node)]
        if node.is_Rational:
            return float(node.p) / float(node.q)
        if node.is_Add:
            total = build(node.args[0])
            for arg in node.args[1:]:
                total = total + build(arg)
            return total
        if node.is_Mul:
            total = build(node.args[0])
            for arg in node.args[1:]:
                total = total * build(arg)
            return total
        if node.is_Pow and node.exp.is_Integer and node.exp > 0:
            return build(node.base) ** int(node.exp)
        raise ValueError(f"not a polynomial node: {node}")

    return build(expr)


def run_drake(names, f_texts, V_text):
    variables = {name: Variable(name) for name in names}
    x = [variables[n] for n in names]
    system = SymbolicVectorSystem(state=x, dynamics=[_drake_expression(t, variables) for t in f_texts])
    context = system.CreateDefaultContext()
    context.SetContinuousState(np.zeros(len(names)))
    options = RegionOfAttractionOptions()
    options.state_variables = np.array(x)
    if V_text is not None:
        options.lyapunov_candidate = _drake_expression(V_text, variables)
    started = time.perf_counter()
    scaled = RegionOfAttraction(system, context, options)  # V/ρ: the region is scaled <= 1
    seconds = time.perf_counter() - started
    return scaled, x, seconds


def drake_level_and_V(scaled, x, V_text):
    """(ρ, V as exact text) from Drake's scaled answer V/ρ."""
    probe = {v: 0.1 * (i + 1) for i, v in enumerate(x)}
    if V_text is not None:
        variables = {str(v): v for v in x}
        V = _drake_expression(V_text, variables)
        return V.Evaluate(probe) / scaled.Evaluate(probe), V_text
    # Drake's default V is xᵀPx with AᵀP + PA = −I: read its coefficients back from V/ρ, scaled so that
    # the level is ρ for V itself (Drake's own normalisation of the default V is its business)
    polynomial = Polynomial(scaled, x)
    terms = []
    for monomial, coefficient in polynomial.monomial_to_coefficient_map().items():
        value = Fraction(float(coefficient.Evaluate()))
        powers = [f"{v}**{monomial.degree(v)}" for v in x if monomial.degree(v)]
        terms.append(f"({value})*" + "*".join(powers))
    return 1.0, " + ".join(terms)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--width", type=float, default=1e-9)
    args = parser.parse_args()
    print(f"{'case':<28} {'Drake level':>20} {'Drake s':>8} {'lyapcert [c_lo, c_hi]':>45} {'width':>8} "
          f"{'lyapcert s':>10}  Drake's level")
    for name, names, f_texts, V_text in CASES:
        drake_seconds = []
        for _ in range(args.runs):
            scaled, x, seconds = run_drake(names, f_texts, V_text)
            drake_seconds.append(seconds)
        rho, V_exact = drake_level_and_V(scaled, x, V_text)
        ours_seconds = []
        for _ in range(args.runs):
            started = time.perf_counter()
            bracket = region_of_attraction("[" + ", ".join(f_texts) + "]", V_exact, names, relative_width=args.width,
                                           runs=0)
            ours_seconds.append(time.perf_counter() - started)
        lo, hi = bracket.level_lower, bracket.level_upper
        if lo is None or hi is None:
            where = f"no bracket ({bracket.status}: {bracket.reason})"
        elif rho > hi:
            where = f"ABOVE: V̇ >= 0 at {bracket.witness}, inside Drake's region"
        elif rho < lo:
            where = f"below (conservative by {(lo - rho) / lo:.2e})"
        else:
            where = "inside the bracket"
        bracket_text = f"[{lo:.15g}, {hi:.15g}]" if lo is not None and hi is not None else "-"
        width = f"{bracket.relative_width:.1e}" if bracket.relative_width is not None else "-"
        print(f"{name:<28} {rho:>20.15g} {statistics.median(drake_seconds):>8.3f} {bracket_text:>45} {width:>8} "
              f"{statistics.median(ours_seconds):>10.3f}  {where}")
        if V_text is None:
            print(f"{'':<28} V (Drake's default, exact): {V_exact}")


if __name__ == "__main__":
    main()
