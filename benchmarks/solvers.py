"""lyapcert against the solvers that install here, on the same claims, side by side.

Run: python benchmarks/solvers.py [--runs N] [--timeout S]
Needs the optional solvers: pip install cvc5 z3-solver (dReal is used where `import dreal` works).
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

from lyapcert.region import Box, certify_below, certify_matrix_lower_bound  # noqa: E402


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

    from lyapcert.smt import _Translator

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
    tr = _Translator(solver, variables)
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
    # unsat of the relaxation proves the claim; sat may be spurious (relaxation), so it decides nothing
    return "proved" if answer == z3.unsat else "unknown" if answer == z3.unknown else "sat (relaxation)"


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
    for name, module, fn in (("cvc5", "cvc5", run_cvc5), ("z3 (poly relax.)", "z3", run_z3)):
        try:
            __import__(module)
            solvers[name] = lambda c, fn=fn: fn(c, args.timeout)
        except ImportError:
            print(f"{name}: not installed, skipped (pip install {module if module != 'z3' else 'z3-solver'})")
    try:
        import dreal  # noqa: F401

        print("dreal imports, but its runner is not wired into this benchmark yet")
    except Exception as exc:  # the PyPI wheel needs a libibex this machine lacks
        print(f"dreal: skipped ({type(exc).__name__}: {str(exc).splitlines()[0][:80]})")
    header = f"{'claim':<42} {'expected':<9}" + "".join(f" {n:>24}" for n in solvers) + f" {'ratio':>8}"
    print(header)
    print("-" * len(header))
    for claim in all_claims():
        cells, results = [], {}
        for name, fn in solvers.items():
            answer, median = measure(lambda: fn(claim), args.runs, args.timeout)
            results[name] = (answer, median)
            cells.append(f"{answer:>13} {median:9.3f}s")
        others = [t for n, (a, t) in results.items() if n != "lyapcert" and a in ("proved", "refuted")]
        ratio = f"{min(others) / results['lyapcert'][1]:7.1f}x" if others else "   only"
        print(f"{claim.name:<42} {claim.expected:<9}" + "".join(f" {c:>24}" for c in cells) + f" {ratio:>8}")
    print(f"\nratio: fastest other solver that decided the claim / lyapcert ('only': no other solver decided it)")
    print(f"peak resident memory of this process: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")


if __name__ == "__main__":
    main()
