"""lyapcert against the solvers that install here, on the same claims, side by side.

Run: python benchmarks/solvers.py [--runs N] [--timeout S]
Needs the optional solvers: pip install -e ".[bench]" (cvc5, z3-solver, codac; dReal is used where `import dreal` works).
Prints medians over N runs, ratios to the fastest other solver that decided the claim, and peak memory.
"""

import argparse
import resource
import statistics
import sys
import time
from pathlib import Path

import sympy

sys.path.insert(0, str(Path(__file__).parent))
from claims import MatrixClaim, all_claims  # noqa: E402

from lyapcert.certify.region import Box, certify_below, certify_matrix_lower_bound  # noqa: E402


def run_lyapcert(claim):
    box = Box.of(claim.bounds)
    if isinstance(claim, MatrixClaim):
        return certify_matrix_lower_bound(claim.matrix, box, claim.level).status
    return certify_below(claim.expr, box, 0, outside_ball=float(claim.inner_radius)).status


def _negated_scalar(claim):
    """∃x in the box with ‖x‖² >= r² and f(x) >= 0 (sat = counterexample)."""
    r2 = claim.inner_radius**2
    return claim.expr, sum(s**2 for s in claim.bounds) - r2


def _negated_matrix(claim):
    """∃θ, u with ‖u‖² = 1 and uᵀ(Q − level·I)u <= 0."""
    n = claim.matrix.rows
    u = sympy.Matrix(sympy.symbols(f"u0:{n}", real=True))
    form = sympy.expand((u.T * (claim.matrix - claim.level * sympy.eye(n)) * u)[0])
    return -form, sum(ui**2 for ui in u) - 1, list(u)


def run_cvc5(claim, timeout):
    import cvc5

    from lyapcert.certify.smt import Translator

    solver = cvc5.Solver()
    solver.setLogic("QF_NRAT")
    solver.setOption("tlimit-per", str(int(timeout * 1000)))
    k = cvc5.Kind
    extra = []
    if isinstance(claim, MatrixClaim):
        f, norm, extra = _negated_matrix(claim)
    else:
        f, norm = _negated_scalar(claim)
    symbols = list(claim.bounds) + extra
    variables = {s: solver.mkConst(solver.getRealSort(), str(s)) for s in symbols}
    tr = Translator(solver, variables)
    for s, (lo, hi) in claim.bounds.items():
        solver.assertFormula(solver.mkTerm(k.LEQ, tr(sympy.sympify(lo)), variables[s]))
        solver.assertFormula(solver.mkTerm(k.LEQ, variables[s], tr(sympy.sympify(hi))))
    zero = solver.mkReal(0)
    solver.assertFormula(solver.mkTerm(k.EQUAL if extra else k.GEQ, tr(norm), zero))
    solver.assertFormula(solver.mkTerm(k.GEQ, tr(f), zero))
    answer = solver.checkSat()
    return "proved" if answer.isUnsat() else "refuted" if answer.isSat() else "unknown"


def _relax_trig(expr, symbols):
    """Replace sin/cos of each variable (after trig expansion) by fresh variables on the unit circle."""
    expr = sympy.expand(sympy.expand_trig(expr))
    new, circle = {}, []
    for s in symbols:
        if expr.has(sympy.sin(s)) or expr.has(sympy.cos(s)):
            sv, cv = sympy.symbols(f"s_{s} c_{s}", real=True)
            new[sympy.sin(s)], new[sympy.cos(s)] = sv, cv
            circle.append(sv**2 + cv**2 - 1)
    relaxed = expr.xreplace(new)
    if relaxed.atoms(sympy.sin, sympy.cos):
        return None, None, None
    return relaxed, circle, [v for v in new.values()]


def run_z3(claim, timeout):
    import z3

    extra = []
    if isinstance(claim, MatrixClaim):
        f, norm, extra = _negated_matrix(claim)
    else:
        f, norm = _negated_scalar(claim)
    base = list(claim.bounds)
    f, circle, trig = _relax_trig(f, base)
    if f is None:
        return "unsupported"
    names = {s: z3.Real(str(s)) for s in base + extra + trig}

    def tr(e):
        e = sympy.sympify(e)
        if e in names:
            return names[e]
        if e.is_Rational:
            return z3.RealVal(f"{e.p}/{e.q}")
        if e.is_Add:
            return z3.Sum([tr(a) for a in e.args])
        if e.is_Mul:
            out = tr(e.args[0])
            for a in e.args[1:]:
                out = out * tr(a)
            return out
        if e.is_Pow and e.exp.is_Integer and e.exp > 0:
            out = tr(e.base)
            for _ in range(int(e.exp) - 1):
                out = out * tr(e.base)
            return out
        raise TypeError(f"z3 relaxation: unsupported {e}")

    solver = z3.SolverFor("QF_NRA")
    solver.set("timeout", int(timeout * 1000))
    for s, (lo, hi) in claim.bounds.items():
        lo_e, hi_e = sympy.sympify(lo), sympy.sympify(hi)
        if not (lo_e.is_Rational and hi_e.is_Rational):
            continue  # trig variables on the circle need no box: the relaxation covers every angle
        solver.add(tr(lo_e) <= names[s], names[s] <= tr(hi_e))
    for c in circle:
        solver.add(tr(c) == 0)
    solver.add(tr(norm) == 0 if extra else tr(norm) >= 0)
    solver.add(tr(f) >= 0)
    answer = solver.check()
    # unsat of the relaxation proves the claim; sat may be spurious when trigonometry was relaxed, so it then
    # decides nothing; without trigonometry there is no relaxation and sat is a counterexample
    if answer == z3.unsat:
        return "proved"
    if answer == z3.unknown:
        return "unknown"
    return "sat (relaxation)" if trig else "refuted"


def _codac_expression(e, variables):
    """sympy → codac 2 analytic expression (rational constants as outward-rounded codac Intervals)."""
    import codac

    from lyapcert.certify.smt import translate

    ops = {"rational": lambda p, q: codac.Interval(p) / codac.Interval(q),
           "pi": lambda: codac.Interval(codac.PI) if hasattr(codac, "PI") else codac.Interval(3.141592653589793),
           "add": lambda a, b: a + b, "mul": lambda a, b: a * b, "inv": lambda a: 1 / a,
           "sqrt": codac.sqrt, "sin": codac.sin, "cos": codac.cos, "exp": codac.exp}
    return translate(e, variables, ops)


def _codac_answer(claim, queue):
    """Pave the negation: an empty outer approximation proves the claim; a paver never refutes."""
    import codac

    extra = []
    if isinstance(claim, MatrixClaim):
        f, norm, extra = _negated_matrix(claim)
        target = codac.IntervalVector([[0, codac.oo], [0, 0]])
    else:
        f, norm = _negated_scalar(claim)
        target = codac.IntervalVector([[0, codac.oo], [0, codac.oo]])
    symbols = list(claim.bounds) + extra
    x = codac.VectorVar(len(symbols))
    variables = {s: x[i] for i, s in enumerate(symbols)}
    function = codac.AnalyticFunction([x], codac.vec(_codac_expression(f, variables), _codac_expression(norm, variables)))
    box = [[float(sympy.N(lo, 17)) - 1e-15, float(sympy.N(hi, 17)) + 1e-15] for lo, hi in claim.bounds.values()]
    box += [[-1, 1]] * len(extra)
    width = max(hi - lo for lo, hi in box)
    # boxes must get well below the excluded ball to separate it: r/64 lets codac prove every annulus
    eps = min(width * 1e-3, float(getattr(claim, "inner_radius", 1)) / 64 or width * 1e-3)
    paving = codac.pave(codac.IntervalVector(box), codac.CtcInverse(function, target), eps)
    outer = [b for b in paving.boxes(paving.outer) if not b.is_empty()]
    queue.put("proved" if not outer else "unknown")


def run_codac(claim, timeout):
    """codac's interval paver in a child process, killed at the time limit."""
    import multiprocessing

    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=_codac_answer, args=(claim, queue))
    child.start()
    child.join(timeout)
    if child.is_alive():
        child.kill()
        child.join()
        return "unknown"
    return queue.get() if not queue.empty() else "unsupported"


def run_dreal(claim, timeout):
    """dReal on the negation: unsat proves; δ-sat decides nothing until lyapcert re-evaluates the model."""
    from lyapcert.certify.smt import dreal_check_below

    if isinstance(claim, MatrixClaim):
        return "unsupported"
    return dreal_check_below(claim.expr, claim.bounds, 0, inner_radius=claim.inner_radius)["status"]


def measure(fn, runs, timeout):
    times, answer = [], None
    for _ in range(runs):
        start = time.perf_counter()
        answer = fn()
        times.append(time.perf_counter() - start)
        if answer in ("unknown", "unsupported") or times[-1] >= timeout:
            break  # a time-out's median is the time-out; do not repeat it
    return answer, statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--timeout", type=float, default=10.0, help="per-query limit of the external solvers [s]")
    args = parser.parse_args()
    solvers = {"lyapcert": lambda c: run_lyapcert(c)}
    for name, module, fn in (("cvc5", "cvc5", run_cvc5), ("z3 (poly relax.)", "z3", run_z3),
                             ("codac (paver)", "codac", run_codac)):
        try:
            __import__(module)
            solvers[name] = lambda c, fn=fn: fn(c, args.timeout)
        except ImportError:
            print(f"{name}: not installed, skipped (pip install {module if module != 'z3' else 'z3-solver'})")
    from lyapcert.certify.smt import dreal_available

    available, reason = dreal_available()
    if available:
        solvers["dReal (δ)"] = lambda c: run_dreal(c, args.timeout)
    else:
        print(f"dreal: skipped ({reason})")
    header = f"{'claim':<42} {'expected':<9}" + "".join(f" {n:>24}" for n in solvers) + f" {'ratio':>8}"
    print(header)
    print("-" * len(header))
    for claim in all_claims():
        cells, results = [], {}
        for name, fn in solvers.items():
            answer, median = measure(lambda: fn(claim), args.runs, args.timeout)
            results[name] = (answer, median)
            cells.append(f"{answer:>13} {median:9.4f}s")
        others = [t for n, (a, t) in results.items() if n != "lyapcert" and a in ("proved", "refuted")]
        ratio = f"{min(others) / results['lyapcert'][1]:7.1f}x" if others else "   only"
        print(f"{claim.name:<42} {claim.expected:<9}" + "".join(f" {c:>24}" for c in cells) + f" {ratio:>8}")
    print("\nratio: fastest other solver that decided the claim / lyapcert ('only': no other solver decided it)")
    print(f"peak resident memory of this process: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")


if __name__ == "__main__":
    main()
