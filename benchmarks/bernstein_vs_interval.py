"""The polynomial claims of benchmarks/claims.py decided twice in one run: by certify_below as it is (the
Bernstein cover first) and with the Bernstein form withheld (the witness search and the interval cover), the
two alternating, each time the median of --runs after one warm-up.

Run: python benchmarks/bernstein_vs_interval.py [--runs N]
"""

import argparse
import contextlib
import statistics
import sys
import time
from pathlib import Path
from unittest import mock

sys.path.insert(0, str(Path(__file__).parent))
from claims import all_claims, polynomial_claims  # noqa: E402

import lyapcert.certify.region as region  # noqa: E402


def decide(claim):
    return region.certify_below(claim.expr, region.Box.of(claim.bounds), 0, outside_ball=float(claim.inner_radius))


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    claims = [c for c in all_claims() if "Van der Pol (reversed), quadratic" in c.name] + polynomial_claims()
    print(f"{'claim':<48} {'interval cover':>22} {'Bernstein cover':>22} {'ratio':>7}")
    for claim in claims:
        times = {"interval": [], "bernstein": []}
        outcomes = {}
        for run in range(args.runs + 1):
            for method in ("interval", "bernstein"):
                with (mock.patch.object(region, "bernstein_form", lambda *a, **k: None) if method == "interval"
                      else contextlib.nullcontext()):
                    start = time.perf_counter()
                    outcomes[method] = decide(claim)
                    if run:  # the first run compiles and fills the per-process memos
                        times[method].append(time.perf_counter() - start)
        if outcomes["interval"].status != outcomes["bernstein"].status:
            print(f"{claim.name}: the two covers disagree: {outcomes['interval'].status} against "
                  f"{outcomes['bernstein'].status}")
            sys.exit(1)
        cells = {m: outcomes[m].stats.cells for m in outcomes}
        interval, bernstein = (statistics.median(times[m]) for m in ("interval", "bernstein"))
        print(f"{claim.name:<48} {interval * 1e3:9.2f} ms {cells['interval']:>7} c "
              f"{bernstein * 1e3:9.2f} ms {cells['bernstein']:>7} c {interval / bernstein:6.1f}x  "
              f"({outcomes['bernstein'].status})")


if __name__ == "__main__":
    main()
