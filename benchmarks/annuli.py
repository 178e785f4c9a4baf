"""The trigonometric annulus claims of benchmarks/claims.py decided --repeat times each in one process, for timing
the interval cover as a whole process (run it from two checkouts side by side to compare them).

Run: python benchmarks/annuli.py [--repeat N]
"""

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from claims import all_claims  # noqa: E402

from lyapcert.certify.region import Box, certify_below  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=20)
    args = parser.parse_args()
    for claim in all_claims():
        if "annulus" not in claim.name:
            continue
        box = Box.of(claim.bounds)
        for _ in range(args.repeat):
            outcome = certify_below(claim.expr, box, 0, outside_ball=float(claim.inner_radius))
        print(f"{claim.name}: {outcome.status}, {outcome.stats.cells} cells")


if __name__ == "__main__":
    main()
