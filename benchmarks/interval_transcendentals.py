"""What proved sin, cos, exp and log cost the interval evaluator: each workload run three ways in one process,
alternating, the median of --runs after one warm-up.

    python benchmarks/interval_transcendentals.py [--runs N] [--joints N] [--boxes N]

- ``libm``: the evaluator as it was, numpy's sin, cos, exp and log widened by an assumed error of 4e-15
  (absolute) or 16 eps (relative); kept here only, to compare against.
- ``arb cold``: the evaluator as it is (certify.elementary: arguments reduced to a grid whose sin, cos and exp are
  arb balls, and a proved rounding bound), every table and store of arb values emptied before each run, as in a
  fresh worker.
- ``arb warm``: the same with the tables as the previous run left them.

Workloads: one evaluation of sin and cos, and of exp, of intervals of random angles, 1, 250 and 5000 at a time (a
cover's calls are mostly of the first two sizes; each run repeats the evaluation 200 times); the interval
evaluation of an arm's M(q) (the DH chain of benchmarks/arm_constants.py) over --boxes random cells; the cover of
λmin(M) over the joint box by slopes and by vertices (certify.eigen_cover, relative gap 1e-4); and two scalar covers
with sin and cos (region.certify_below on claims of benchmarks/claims.py). Quote the ratios, not the seconds: the
machine may be shared.
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import sympy

sys.path.insert(0, str(Path(__file__).parent))

from lyapcert.certify import elementary, interval  # noqa: E402
from lyapcert.certify.interval import Interval, _down, _up  # noqa: E402

_ABS, _REL = 4e-15, 16 * np.finfo(float).eps


def _libm_exp(self):
    with np.errstate(over="ignore"):
        lo = np.exp(self.lo) * (1 - _REL)
        hi = np.exp(self.hi) * (1 + _REL)
    return Interval(np.maximum(_down(lo), 0.0), _up(hi))


def _libm_log(self):
    with np.errstate(divide="ignore", invalid="ignore"):
        lo = np.where(self.lo > 0, np.log(np.maximum(self.lo, 1e-320)), -np.inf)
        hi = np.log(np.maximum(self.hi, 1e-320))
    slack = _REL * np.maximum(np.abs(lo), np.abs(hi)) + _ABS
    return Interval(_down(lo - slack), _up(hi + slack))


def _libm_periodic(self, fn, peak):
    lo, hi = np.broadcast_arrays(self.lo, self.hi)
    two_pi = 2 * np.pi
    slack = 1e-9 * (1 + np.abs(lo) + np.abs(hi))
    a, b = lo - slack, hi + slack
    fa, fb = fn(lo), fn(hi)
    out_lo = np.minimum(fa, fb) - _ABS
    out_hi = np.maximum(fa, fb) + _ABS
    has_max = peak + np.ceil((a - peak) / two_pi) * two_pi <= b
    has_min = peak + np.pi + np.ceil((a - peak - np.pi) / two_pi) * two_pi <= b
    wide = ((hi - lo) >= two_pi) | (np.abs(lo) > 1e6) | (np.abs(hi) > 1e6) | ~np.isfinite(lo) | ~np.isfinite(hi)
    out_hi = np.where(has_max | wide, 1.0, np.minimum(out_hi, 1.0))
    out_lo = np.where(has_min | wide, -1.0, np.maximum(out_lo, -1.0))
    return Interval(out_lo, out_hi)


def _libm_sin(self):
    return _libm_periodic(self, np.sin, np.pi / 2)


def _libm_cos(self):
    return _libm_periodic(self, np.cos, 0.0)


@contextlib.contextmanager
def libm_path():
    """The evaluator's sin, cos, exp and log as they were, for the duration."""
    methods = {"sin": _libm_sin, "cos": _libm_cos, "exp": _libm_exp, "log": _libm_log}
    saved_methods = {name: getattr(Interval, name) for name in methods}
    saved_table = dict(interval._FUNCTIONS)
    try:
        for name, method in methods.items():
            setattr(Interval, name, method)
            interval._FUNCTIONS[getattr(sympy, name)] = method
        yield
    finally:
        for name, method in saved_methods.items():
            setattr(Interval, name, method)
        interval._FUNCTIONS.clear()
        interval._FUNCTIONS.update(saved_table)




def workloads(joints: int, boxes: int):
    from arm_constants import arm_table
    from claims import all_claims

    from lyapcert.certify import region
    from lyapcert.certify.eigen_cover import enclose_largest_eigenvalue
    from lyapcert.models.robot_table import arm_from_model_table

    arm = arm_from_model_table(arm_table(n=joints), "<benchmark>")
    D, domain = arm.model.D, arm.domain
    symbols = list(domain.symbols)
    entries = interval.compile_interval([D[i, j] for i in range(D.rows) for j in range(D.cols)], symbols)
    rng = np.random.default_rng(7)
    lo0, hi0 = domain.float_bounds
    centres = rng.uniform(lo0, hi0, (boxes, len(symbols)))
    half = 0.5 ** rng.integers(3, 9, (boxes, 1)) * (hi0 - lo0)
    cells = [Interval(centres[:, k] - half[:, 0], centres[:, k] + half[:, 0]) for k in range(len(symbols))]

    def mass_matrix_over_boxes():
        out = entries(*cells)
        return "-", f"widest entry {max(float(np.max(e.hi - e.lo)) for e in out):.6g}"

    def cover(method):
        def run():
            e = enclose_largest_eigenvalue(-D, domain, relative_gap=1e-4, method=method)
            return e.status, f"λmin in [{-e.upper:.12g}, {-e.attained:.12g}], {e.stats.cells} cells"
        return run

    claims = {c.name: c for c in all_claims()}

    def scalar_cover(name):
        claim = claims[name]

        def run():
            r = region.certify_below(claim.expr, region.Box.of(claim.bounds), 0, outside_ball=float(claim.inner_radius))
            return r.status, f"{r.stats.cells} cells"
        return run

    def evaluations(size, functions):
        angles = rng.uniform(-np.pi, np.pi, (2, size))
        boxes_of = [Interval(a - 2.0 ** -6, a + 2.0 ** -6) for a in angles]

        def run():
            for _ in range(200):
                for box in boxes_of:
                    for f in functions:
                        getattr(box, f)()
            return "-", ""
        return run

    return {
        **{f"sin and cos of {n} intervals, x200": evaluations(n, ("sin", "cos")) for n in (1, 250, 5000)},
        **{f"exp of {n} intervals, x200": evaluations(n, ("exp",)) for n in (1, 250, 5000)},
        f"M(q) of {joints} joints over {boxes} boxes": mass_matrix_over_boxes,
        f"λmin(M) cover, {joints} joints, slopes": cover("slopes"),
        f"λmin(M) cover, {joints} joints, vertex": cover("vertex"),
        "two-link PD+g strict V, r=0.02": scalar_cover("two-link PD+g, strict V, annulus r=0.02"),
        "damped pendulum, quadratic V": scalar_cover("damped pendulum, quadratic V"),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--joints", type=int, default=3, help="joints of the DH chain (default 3)")
    parser.add_argument("--boxes", type=int, default=20000, help="cells of the M(q) evaluation (default 20000)")
    args = parser.parse_args()
    paths = {"libm": (libm_path, False), "arb cold": (contextlib.nullcontext, True),
             "arb warm": (contextlib.nullcontext, False)}
    print(f"{'workload':<40} {'libm':>9} {'arb cold':>9} {'arb warm':>9} {'cold/libm':>10} {'warm/libm':>10}  outcome")
    for name, work in workloads(args.joints, args.boxes).items():
        times = {p: [] for p in paths}
        outcomes = {}
        for run in range(args.runs + 1):
            for path, (context, forget) in paths.items():
                if forget:
                    elementary.forget_values()
                with context():
                    start = time.perf_counter()
                    outcomes[path] = work()
                    if run:
                        times[path].append(time.perf_counter() - start)
        median = {p: statistics.median(t) for p, t in times.items()}
        verdicts = {outcome[0] for outcome in outcomes.values()}
        print(f"{name:<40} {median['libm']:9.4f} {median['arb cold']:9.4f} {median['arb warm']:9.4f} "
              f"{median['arb cold'] / median['libm']:10.2f} {median['arb warm'] / median['libm']:10.2f}  "
              f"{'/'.join(sorted(verdicts)) if len(verdicts) == 1 else 'VERDICTS DIFFER'}; "
              f"libm: {outcomes['libm'][1]}; arb: {outcomes['arb cold'][1]}", flush=True)


if __name__ == "__main__":
    main()
