"""How `lyapcert roa` grows with the number of states, on one family of polynomial systems.

Run: python benchmarks/roa_scaling.py [--max-states N] [--width W]

ẋᵢ = −xᵢ + xᵢ₊₁·xᵢ₊₂ (indices cyclic) with V = ‖x‖², for n = 3 … N: V̇ = −2‖x‖² + 2Σ xᵢxᵢ₊₁xᵢ₊₂, so the
level set first touches V̇ = 0 at isolated points. Prints, per n, the bracket, its width, the cells of the
covers, the seconds (median of --runs) and the status. No simulation (--runs of roa is 0 here).

--compare runs each n a second time, right after, with the polynomial (Bernstein) cover withheld, so that the
sublevel set is covered by interval forms as before it existed, and prints the ratio of the two times.
"""

import argparse
import contextlib
import statistics
import time
from unittest import mock

from lyapcert.attraction import region_of_attraction
from lyapcert.certify import roa


def system(n: int):
    names = [f"x{i + 1}" for i in range(n)]
    f = [f"-{names[i]} + {names[(i + 1) % n]}*{names[(i + 2) % n]}" for i in range(n)]
    return names, "[" + ", ".join(f) + "]", " + ".join(f"{v}**2" for v in names)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-states", type=int, default=6)
    parser.add_argument("--width", type=float, default=1e-6)
    parser.add_argument("--runs", type=int, default=1)
    parser.add_argument("--compare", action="store_true", help="also run each n with the interval cover only")
    args = parser.parse_args()
    print(f"{'n':>2} {'cover':>9} {'c_lo':>20} {'c_hi':>20} {'width':>8} {'cells':>9} {'seconds':>8}  status")
    for n in range(3, args.max_states + 1):
        names, f, V = system(n)
        times = {}
        for cover in ("bernstein", "interval") if args.compare else ("bernstein",):
            with (mock.patch.object(roa, "polynomial_degrees", lambda *a: None) if cover == "interval"
                  else contextlib.nullcontext()):
                times[cover], bracket = measure(f, V, names, args)
            print(row(n, cover, bracket, times[cover]), flush=True)
        if args.compare:
            print(f"{n:>2} {'ratio':>9} interval / Bernstein = {times['interval'] / times['bernstein']:.2f}", flush=True)


def measure(f, V, names, args):
    seconds = []
    for _ in range(args.runs):
        started = time.perf_counter()
        bracket = region_of_attraction(f, V, names, relative_width=args.width, runs=0)
        seconds.append(time.perf_counter() - started)
    return statistics.median(seconds), bracket


def row(n, cover, bracket, seconds):
    cells = sum(a["cells"] for a in bracket.attempts)
    lo = f"{bracket.level_lower:.15g}" if bracket.level_lower is not None else "-"
    hi = f"{bracket.level_upper:.15g}" if bracket.level_upper is not None else "-"
    width = f"{bracket.relative_width:.1e}" if bracket.relative_width is not None else "-"
    return (f"{n:>2} {cover:>9} {lo:>20} {hi:>20} {width:>8} {cells:>9} {seconds:>8.2f}  {bracket.status}"
            + (f" ({bracket.reason})" if bracket.reason else ""))

if __name__ == "__main__":
    main()
