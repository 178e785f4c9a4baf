"""Benchmarks: one command, a table of timings (median of N runs) and peak memory.

Run: python benchmarks/run.py [--runs N] [--match TEXT]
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


def _six_dof_cases():
    """Paper 001's 24-state loop: the reconstruction check, one LMI in R²⁴, one candidate SDP on M (15×15), the
    exact A_r and a batched 6-DOF scan (98 runs of 8 s, integrated as one system)."""
    import numpy as np

    from lyapcert.core.gainfile import parse_gain_document
    from lyapcert.certify.lmi import solve_lmi
    from lyapcert.papers.pfp.local_lmi import candidate_problem, printed_problem
    from lyapcert.papers.pfp.lyapunov import reduced_matrix, tangent_basis
    from lyapcert.papers.pfp.model_checks import random_states
    from lyapcert.papers.pfp.negativity import scan_table, tilt_table
    from lyapcert.papers.pfp.simulation import scan_runs
    from lyapcert.registry import get_proof
    from lyapcert.core.tolerances import DEFAULT_TOLERANCES
    from fractions import Fraction

    proof = get_proof("pfp-theorem")
    loop = proof.build(parse_gain_document({"proof": proof.id, "name": "bench"}, proof.schema, proof.id), None)["loop"]
    states = random_states(loop, 400, np.random.default_rng(0))

    def reconstruction():
        z, eta, R = loop.z_of(states)
        return np.abs(loop.physical_zdot(states)[0] - loop.F_times_z(z, eta, R)).max()

    def exact_A_r():
        return reduced_matrix(loop.F0(), tangent_basis(loop)[0])

    entries = [e["loop"] for rows in scan_table(loop, 25, DEFAULT_TOLERANCES)[0].values() for e in rows]
    entries += [t["loop"] for t in tilt_table(loop, 23, DEFAULT_TOLERANCES)]
    return [
        ("24-state: ż vs F(z)z on 400 random physical states", reconstruction),
        ("24-state: exact F0, B0, A_r (15×15) in rationals", exact_A_r),
        ("24-state: one 24×24 LMI (O16, γ = 1/10) + exact re-check", lambda: solve_lmi(printed_problem(
            loop, Fraction(1, 10), space="R24"))),
        ("24-state: one candidate SDP on M (O23) + exact re-check", lambda: solve_lmi(candidate_problem(
            loop, Fraction(-1, 10), Fraction(-1, 100)))),
        ("24-state: 98 batched 6-DOF runs, 8 s each (O26)", lambda: scan_runs(entries, [str(i) for i in
                                                                                       range(len(entries))])),
    ]


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--match", default="", help="only the benchmarks whose name contains this text")
    args = parser.parse_args()

    from lyapcert.core.gainfile import load_gain_file
    from lyapcert.certify.region import Box, certify_matrix_lower_bound, enclose_max
    from lyapcert.registry import all_proofs, shipped_gain_files
    from lyapcert.certify.roots import enclose_roots
    from lyapcert.engine.runner import verify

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
    cases += _six_dof_cases()
    for proof in all_proofs().values():
        for path in shipped_gain_files(proof.id):
            gains = load_gain_file(path, proof.schema, proof.id)
            cases.append((f"verify {proof.id} {gains.name}", lambda p=proof, g=gains: verify(p, g)))
    print(f"{'benchmark':<62} {'median [s]':>11} {'min [s]':>9}")
    for name, fn in cases:
        if args.match and args.match not in name:
            continue
        heavy = name.startswith("verify") or "batched" in name
        median, fastest = _timed(fn, max(1, args.runs // 2) if heavy else args.runs)
        print(f"{name:<62} {median:11.4f} {fastest:9.4f}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\npeak resident memory: {peak:.0f} MiB (python {sys.version.split()[0]})")


if __name__ == "__main__":
    main()
