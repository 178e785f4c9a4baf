"""Paper 001's certified region on M (pfp-candidate O22-sublevel): level, cells and seconds per shipped gain set.

Run: python benchmarks/pfp_region.py [--runs N] [--compare] [--set NAME ...]

For every shipped pfp-candidate set with an O23 certificate, certifies the sublevel set {V_c < c} ∩ M (15
coordinates of M, a cover in the 6 that V̇_c's matrix depends on) and prints the level, the half-widths' scale
s, the cells of all covers and the seconds (median of --runs; the O23 grid search is not timed). The witness
search and the simulation runs of the obligation are not part of these seconds.

--compare runs each set a second time, right after, with each cell decided by Weyl's bound instead (the midpoint's
λmax bounded by an exact rational LDLᵀ, plus the Perron bound of the radius, after the same preconditioning), and
prints both levels and the ratio of the two times.
"""

import argparse
import statistics
import time
from unittest import mock

import numpy as np

from lyapcert.certify import interval_matrix as im
from lyapcert.certify.interval import Interval
from lyapcert.core.gainfile import load_gain_file
from lyapcert.core.tolerances import DEFAULT_TOLERANCES
from lyapcert.papers.pfp.candidate import best_candidate, candidate_params
from lyapcert.papers.pfp.certified_region import certify_sublevel
from lyapcert.papers.pfp.manifold_form import manifold_form
from lyapcert.papers.pfp.negativity import exact_hurwitz
from lyapcert.registry import gains_dir, get_proof


def weyl_cells(matrices: Interval) -> np.ndarray:
    """The baseline per-cell test: preconditioned, then λmax(mid) by exact LDLᵀ plus ρ(radius) (Weyl)."""
    lo, hi = matrices.lo, matrices.hi
    mid = 0.5 * (lo + hi)
    w, v = np.linalg.eigh(0.5 * (mid + np.swapaxes(mid, -1, -2)))
    out = np.zeros(len(lo), bool)
    for k in range(len(lo)):
        if w[k, -1] >= 0:
            continue
        S = v[k] @ np.diag(1 / np.sqrt(-w[k])) @ v[k].T
        H = im.matmul(im.matmul(Interval(S, S), Interval(lo[k], hi[k])), Interval(S, S))
        out[k] = im.lambda_max_upper(H).upper < 0
    return out


def forms(names):
    proof = get_proof("pfp-candidate")
    for path in sorted(gains_dir().glob("pfp-candidate.*.toml")):
        if names and path.name.split(".")[1] not in names:
            continue
        gains = load_gain_file(path, proof.schema, proof.id)
        loop = proof.build(gains, None)["loop"]
        if exact_hurwitz(loop)["stable"] is False:
            continue
        point, solution, _ = best_candidate(loop, int(gains["candidate.grid"]), DEFAULT_TOLERANCES)
        if solution is not None:
            yield path.name.split(".")[1], manifold_form(loop, candidate_params(point, solution))


def timed(form, runs):
    seconds, out = [], None
    for _ in range(runs):
        started = time.perf_counter()
        out = certify_sublevel(form, witness_directions=0)
        seconds.append(time.perf_counter() - started)
    return out, statistics.median(seconds)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1)
    parser.add_argument("--compare", action="store_true", help="also decide each cell by Weyl's bound, and compare")
    parser.add_argument("--set", action="append", metavar="NAME", help="only this shipped set (repeatable), e.g. gb")
    args = parser.parse_args()
    print(f"{'set':>12} {'test':>10} {'level':>14} {'s':>7} {'cells':>7} {'seconds':>8}")
    for name, form in forms(args.set):
        out, seconds = timed(form, args.runs)
        print(f"{name:>12} {'gershgorin':>10} {float(out.level or 0):>14.6g} {out.scale:>7.4g} {out.cells:>7} "
              f"{seconds:>8.2f}", flush=True)
        if args.compare:
            with mock.patch.object(im, "certainly_negative_definite", weyl_cells):
                base, base_seconds = timed(form, args.runs)
            print(f"{name:>12} {'weyl':>10} {float(base.level or 0):>14.6g} {base.scale:>7.4g} {base.cells:>7} "
                  f"{base_seconds:>8.2f}   time ratio weyl / gershgorin {base_seconds / seconds:.2f}", flush=True)


if __name__ == "__main__":
    main()
