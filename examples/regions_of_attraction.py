"""The region of attraction of every shipped set-point gain set (paper 003's rigid and elastic-joint proofs), by
LaSalle's principle from each proof's own results, as `lyapcert roa --proof ID --gains FILE` reports it.

Run: python examples/regions_of_attraction.py [--runs N]
"""

import argparse
import time
from pathlib import Path

from lyapcert.api import load_gains
from lyapcert.engine.lasalle import lasalle_region
from lyapcert.registry import get_proof

ROOT = Path(__file__).resolve().parents[1]
PROOFS = ("rigid-position-feedback", "elastic-motor-feedback", "elastic-link-feedback")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="simulated starts inside each certified set (default 5)")
    args = parser.parse_args()
    files = [f for proof in PROOFS for f in sorted((ROOT / "proofs" / "gains").glob(f"{proof}.*.toml"))]
    files.append(ROOT / "examples" / "rigid-hanging-weak-gain.toml")
    print(f"{'gain set':<52} {'status':<12} {'c* bracket':<44} {'simulated inside':>16} {'s':>6}")
    for path in files:
        gains = load_gains(path)
        started = time.perf_counter()
        bracket = lasalle_region(get_proof(gains.proof), gains, runs=args.runs)
        if bracket.status == "global":
            shown = "+inf (the whole state space)"
        elif bracket.level_lower is not None:
            shown = f"[{bracket.level_lower:.12g}, {bracket.level_upper:.12g}]"
        else:
            shown = bracket.reason[:44]
        mc = bracket.monte_carlo
        runs = f"{mc['converged_inside']}/{mc['runs_inside']}" if mc else "—"
        print(f"{gains.proof + '.' + gains.name:<52} {bracket.status:<12} {shown:<44} {runs:>16} "
              f"{time.perf_counter() - started:>6.1f}", flush=True)


if __name__ == "__main__":
    main()
