"""A gain sweep from the Python API: rigid-position-feedback at Kp = k·I for several k, every obligation but the
simulation claim, in one process. Prints the seconds of each point and its verdicts.

    python benchmarks/sweep.py                 # with the on-disk cache (as a user runs it)
    python benchmarks/sweep.py --no-cache      # nothing read from or written to the disk cache

The first point pays for the model's gain-independent work; the issue's target is the points after it.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-cache", action="store_true", help="bypass the on-disk cache")
    parser.add_argument("--gains", type=int, nargs="+", default=[10, 20, 30, 40, 50, 60], metavar="K",
                        help="the diagonal entries of Kp, one point each (default: 10 20 30 40 50 60)")
    args = parser.parse_args()
    if args.no_cache:
        os.environ["LYAPCERT_NO_CACHE"] = "1"
    from lyapcert.core.gainfile import parse_gain_text
    from lyapcert.engine.runner import verify
    from lyapcert.registry import gains_dir, get_proof

    proof = get_proof("rigid-position-feedback")
    base = (gains_dir() / "rigid-position-feedback.refuted.toml").read_text(encoding="utf-8")
    if "Kp = [10, 10]" not in base:
        raise SystemExit("benchmarks/sweep.py: the refuted gain set no longer has Kp = [10, 10]; update the sweep")
    selection = {o.id for o in proof.obligations if o.kind.name != "SIMULATION_CLAIM"}
    seconds = []
    for k in args.gains:
        gains = parse_gain_text(base.replace("Kp = [10, 10]", f"Kp = [{k}, {k}]"), proof.schema, proof.id)
        started = time.perf_counter()
        report = verify(proof, gains, only=selection)
        seconds.append(time.perf_counter() - started)
        verdicts = " ".join(f"{i}:{r.verdict.value}" for i, r in report.results.items())
        print(f"Kp = {k:>3} I  {seconds[-1]:6.2f} s  {verdicts}", flush=True)
    if len(seconds) > 1:
        rest = seconds[1:]
        print(f"first point {seconds[0]:.2f} s; after it: median {statistics.median(rest):.2f} s, "
              f"max {max(rest):.2f} s per point ({'cache bypassed' if args.no_cache else 'with the disk cache'})")


if __name__ == "__main__":
    main()
