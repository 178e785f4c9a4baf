"""Benchmarks: one command, a table of timings (median of N runs) and peak memory.

Run: python benchmarks/run.py [--runs N]
"""

import argparse
import resource
import statistics
import sys
import time

import sympy


def _timed(fn, runs):
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()

    from lyapcert.gainfile import load_gain_file
    from lyapcert.region import Box, certify_matrix_lower_bound, enclose_max
    from lyapcert.registry import all_proofs, shipped_gain_files
    from lyapcert.roots import enclose_roots
    from lyapcert.runner import verify

    q1, q2 = sympy.symbols("q1 q2", real=True)
    box = Box.of({q1: (0, 2 * sympy.pi), q2: (0, 2 * sympy.pi)})
    a, b = sympy.Rational(11772, 1000), sympy.Rational(103005, 10000)
    hessian = sympy.Matrix([[40 - a * sympy.sin(q1) - b * sympy.sin(q1 + q2), -b * sympy.sin(q1 + q2)],
                            [-b * sympy.sin(q1 + q2), 40 - b * sympy.sin(q1 + q2)]])
    x, y = sympy.symbols("x y", real=True)
    cases = [
        ("matrix cover: 2-link Hessian ⪰ 11 I (Weyl)", lambda: certify_matrix_lower_bound(hessian, box, 11)),
        ("enclosure: sup ‖τg‖² of the 2-link arm", lambda: enclose_max((a * sympy.cos(q1) + b * sympy.cos(q1 + q2)) ** 2
                                                                        + (b * sympy.cos(q1 + q2)) ** 2, box)),
        ("Krawczyk: all roots of 10x − 11.8 sin x − 10.3 sin(x+y)", lambda: enclose_roots(
            sympy.Matrix([10 * x - a * sympy.sin(x) - b * sympy.sin(x + y), 10 * y - b * sympy.sin(x + y)]),
            Box.of({x: (-5, 5), y: (-5, 5)}))),
    ]
    for proof in all_proofs().values():
        for path in shipped_gain_files(proof.id):
            gains = load_gain_file(path, proof.schema, proof.id)
            cases.append((f"verify {proof.id} {gains.name}", lambda p=proof, g=gains: verify(p, g)))
    print(f"{'benchmark':<62} {'median [s]':>11} {'min [s]':>9}")
    for name, fn in cases:
        median, fastest = _timed(fn, args.runs if not name.startswith("verify") else max(1, args.runs // 2))
        print(f"{name:<62} {median:11.4f} {fastest:9.4f}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\npeak resident memory: {peak:.0f} MiB (python {sys.version.split()[0]})")


if __name__ == "__main__":
    main()
