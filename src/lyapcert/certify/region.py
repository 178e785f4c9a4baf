"""Certified region checks: scalar bounds, constant enclosures and matrix
inequalities over boxes, by vectorised branch and bound, plus witness search.

Only a cover in which every cell is decided by a rigorous enclosure proves a
claim. Samples can only refute (after an independent high-precision
re-evaluation) or leave the claim undecided.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass, field
from fractions import Fraction
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import sympy
from scipy import optimize

from lyapcert.core import interrupt
from lyapcert.core.expression_reader import as_sympy
from lyapcert.certify.bernstein import (
    bernstein_form, cell_range, children_per_cell, corners_farthest_first, past_coefficient_budget, split_cells,
)
from lyapcert.certify.interval import Interval, compile_float, compile_interval, interval_constant
from lyapcert.certify.local import local_negativity
from lyapcert.certify.pointwise import confirms, high_precision_value, rational_point, rigorous_enclosure  # noqa: F401 (re-exported)
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances

__all__ = [
    "Box",
    "ClaimedRegion",
    "CoverStats",
    "BoundOutcome",
    "Enclosure",
    "MatrixOutcome",
    "certify_below",
    "search_max",
    "certify_below_parallel",
    "split_box",
    "bisect_cells",
    "enclose_max",
    "enclose_min",
    "certify_matrix_lower_bound",
    "high_precision_value",
    "rigorous_enclosure",
    "confirms",
    "rational_point",
]


@dataclass(frozen=True)
class Box:
    """An axis-aligned box over named sympy symbols with exact endpoints."""

    symbols: tuple
    lower: tuple  # exact sympy numbers
    upper: tuple

    @staticmethod
    def of(bounds: dict) -> "Box":
        symbols = tuple(bounds)
        lower = tuple(as_sympy(bounds[s][0]) for s in symbols)
        upper = tuple(as_sympy(bounds[s][1]) for s in symbols)
        for s, lo, hi in zip(symbols, lower, upper):
            if not lo <= hi:
                raise ValueError(f"box side {s}: lower {lo} > upper {hi}")
        return Box(symbols, lower, upper)

    @property
    def float_bounds(self):
        """Float bounds enclosing the exact box (outward rounded); fresh arrays each time."""
        lo, hi = _outward_bounds(self.lower, self.upper)
        return lo.copy(), hi.copy()

    def to_dict(self):
        return {str(s): [str(lo), str(hi)] for s, lo, hi in zip(self.symbols, self.lower, self.upper)}


@functools.lru_cache(maxsize=1024)
def _outward_bounds(lower: tuple, upper: tuple):
    """The outward float rounding of exact box bounds, kept per process: a search asks about the same box often."""
    return (np.array([interval_constant(v).lo for v in lower], dtype=float),
            np.array([interval_constant(v).hi for v in upper], dtype=float))


@dataclass
class CoverStats:
    cells: int = 0
    max_depth: int = 0
    seconds: float = 0.0
    undecided_cells: int = 0
    undecided_volume_fraction: float = 0.0
    worst_undecided_cell: dict | None = None
    samples: int = 0
    stopped_by: str = ""
    excluded_cells: int = 0  # cells decided by the local certificate or outside the claim
    local: dict | None = None  # the equilibrium neighbourhood certificate, when used
    method: str = "interval"  # "bernstein" (polynomial cover) or "interval" (natural and centred forms)
    bernstein: dict | None = None  # the polynomial cover that left the claim undecided, before the interval one
    periods: dict | None = None  # sides cut to one period of the function (certify.one_period), by coordinate
    chain: dict | None = None  # the joint-by-joint Gram certificate's evidence (checks.inertia_enclosure), when used

    def to_dict(self):
        return self.__dict__.copy()


def _sample(lo, hi, count, seed):
    rng = np.random.default_rng(seed)
    pts = lo + (hi - lo) * rng.random((count, lo.size))
    corners = np.array(np.meshgrid(*[[a, b] for a, b in zip(lo, hi)])).reshape(lo.size, -1).T
    centre = 0.5 * (lo + hi)
    if corners.shape[0] <= 1024:
        pts = np.vstack([pts, corners, centre])
    return pts


def _eval_points(fn, pts):
    values = np.asarray(fn(*pts.T), dtype=float)
    return np.broadcast_to(values, (pts.shape[0],)).copy()


def _local_max(fn, start, lo, hi):
    def negative(x):
        value = fn(*x)
        return -float(value) if np.isfinite(value) else 1e300

    result = optimize.minimize(negative, start, method="L-BFGS-B", bounds=list(zip(lo, hi)))
    return result.x, -result.fun


def search_max(expr, symbols, box, tolerances, seed_offset=0):
    """Largest value found by seeded sampling then local optimisation."""
    fn = compile_float(expr, symbols)
    lo, hi = box.float_bounds
    exact_lo = np.array([float(v) for v in box.lower])
    exact_hi = np.array([float(v) for v in box.upper])
    pts = np.clip(_sample(lo, hi, tolerances.witness_samples, tolerances.seed + seed_offset), exact_lo, exact_hi)
    with np.errstate(all="ignore"):
        values = _eval_points(fn, pts)
    values = np.where(np.isfinite(values), values, -np.inf)
    order = np.argsort(values)[::-1][:5]
    best_x, best_v = pts[order[0]], values[order[0]]
    for i in order:
        x, v = _local_max(fn, pts[i], exact_lo, exact_hi)
        if v > best_v:
            best_x, best_v = np.clip(x, exact_lo, exact_hi), v
    return best_x, best_v, pts.shape[0]


def _search_outside(expr, symbols, box, tolerances, inner_radius, ball, x, v):
    """Witness search restricted to the claimed region (outside the box B_r / the ball). Returns the best point
    and value (``x`` and −inf when no sample lies in the region) and how many points were drawn."""
    fn = compile_float(expr, symbols)
    lo, hi = box.float_bounds
    pts = _sample(lo, hi, tolerances.witness_samples, tolerances.seed + 1)
    drawn = pts.shape[0]
    keep = np.max(np.abs(pts), axis=1) > 0  # the claim never includes the excluded equilibrium itself
    if inner_radius > 0:
        keep &= np.max(np.abs(pts), axis=1) > inner_radius
    if ball:
        keep &= np.linalg.norm(pts, axis=1) >= float(ball)
    pts = pts[keep]
    if not pts.shape[0]:
        return x, -np.inf, drawn
    with np.errstate(all="ignore"):
        values = _eval_points(fn, pts)
    values = np.where(np.isfinite(values), values, -np.inf)
    i = int(np.argmax(values))
    return pts[i], values[i], drawn


@dataclass
class BoundOutcome:
    """Outcome of certifying f < threshold (or <=) over a box."""

    status: str  # "proved", "refuted", "inconclusive"
    certified_upper: float | None  # sup f <= this over the covered box (when proved)
    witness_point: list | None
    witness_value: object | None  # high-precision value at the witness
    stats: CoverStats = field(default_factory=CoverStats)


def bisect_cells(lo, hi, axis):
    """Each cell (row of lo, hi) cut in half across its ``axis`` entry: the left halves, then the right."""
    rows = np.arange(lo.shape[0])
    middle = 0.5 * (lo[rows, axis] + hi[rows, axis])
    lo_right, hi_left = lo.copy(), hi.copy()
    lo_right[rows, axis] = middle
    hi_left[rows, axis] = middle
    return np.vstack([lo, lo_right]), np.vstack([hi_left, hi])


def bisect_until_decided(decide, lo0, hi0, max_cells: int, choose_axis=None, progress=None,
                         split_every_axis_up_to: int = 0, should_stop=None):
    """Bisect the cell [lo0, hi0] until ``decide(lo, hi) -> (done_mask, refuted_index_or_None)`` settles every
    cell. ``decide`` may return a third item, the per-cell sensitivity of each axis it computed anyway: the open
    cells are then cut across their most sensitive axis (``sensitive_axis``) without ``choose_axis``. Up to
    ``split_every_axis_up_to`` variables every open cell is halved along every axis instead: fewer levels, each
    of them costing numpy's fixed overhead on small batches, for some cells one cut would have settled.
    Returns (status, cells, depth, payload): ("refuted", …, (lo, hi) of the refuting cell),
    ("inconclusive", …, (lo, hi) of the open cells) when the next level would pass ``max_cells``, or
    ("proved", …, None). The budget is of cells, never of seconds: the verdict must not depend on the
    machine's load. ``should_stop()`` (asked once a level) true ends it as the budget does, with the open cells:
    a request of the user's (core.interrupt.keep_what_holds), never a verdict's."""
    lo, hi = lo0[None, :].copy(), hi0[None, :].copy()
    cells = depth = 0
    every_axis = lo0.size <= split_every_axis_up_to
    while lo.shape[0]:
        cells += lo.shape[0]
        done, refuted, *sensitivity = decide(lo, hi)
        if refuted is not None:
            return "refuted", cells, depth, (lo[refuted], hi[refuted])
        lo, hi = lo[~done], hi[~done]
        if not lo.shape[0]:
            break
        if cells + (2 ** lo.shape[1] if every_axis else 2) * lo.shape[0] > max_cells or (
                should_stop is not None and should_stop()):
            return "inconclusive", cells, depth, (lo, hi)
        if every_axis:
            for axis in range(lo.shape[1]):
                lo, hi = bisect_cells(lo, hi, np.full(lo.shape[0], axis))
        else:
            if sensitivity:
                axes = sensitive_axis(sensitivity[0][~done], lo, hi)
            else:
                axes = choose_axis(lo, hi) if choose_axis else np.argmax(hi - lo, axis=1)
            lo, hi = bisect_cells(lo, hi, axes)
        depth += 1
        if progress:
            progress(f"cover depth {depth}, {lo.shape[0]} open cells")
    return "proved", cells, depth, None


class _Cover:
    """Vectorised bisection over cells; subclasses decide cells."""

    def __init__(self, box: Box, tolerances: Tolerances):
        self.box, self.tol = box, tolerances
        self.lo0, self.hi0 = box.float_bounds
        self.volume0 = float(np.prod(np.maximum(self.hi0 - self.lo0, 0)))
        self.stats = CoverStats()

    def run(self, decide, choose_axis=None, progress=None, split_every_axis_up_to: int = 0):
        """``decide(lo, hi) -> (done_mask, refuted_index_or_None[, sensitivity])``."""
        start = time.perf_counter()
        asked = []

        def should_stop():  # inside keep_what_holds only: a stopped cover keeps the bracket its open cells give
            reason = interrupt.stop_reason()
            if reason is not None:
                asked.append(reason)
            return reason is not None

        status, cells, depth, payload = bisect_until_decided(decide, self.lo0, self.hi0, self.tol.region_max_cells,
                                                             choose_axis, progress, split_every_axis_up_to,
                                                             should_stop)
        self.stats.cells += cells
        self.stats.max_depth = depth
        self.stats.stopped_by = asked[0] if asked and status == "inconclusive" else {
            "refuted": "witness", "inconclusive": "cell budget", "proved": "covered"}[status]
        if status == "inconclusive":
            self._record_undecided(*payload)
        self.stats.seconds = time.perf_counter() - start
        return status, payload

    def _record_undecided(self, lo, hi):
        volumes = np.prod(hi - lo, axis=1)
        self.stats.undecided_cells = int(lo.shape[0])
        self.stats.undecided_volume_fraction = float(volumes.sum() / self.volume0) if self.volume0 > 0 else 1.0
        worst = int(np.argmax(volumes))
        self.stats.worst_undecided_cell = {
            str(s): [float(a), float(b)] for s, a, b in zip(self.box.symbols, lo[worst], hi[worst])
        }


def _enclosure(expr, symbols):
    """Natural and centred (mean-value) interval forms, intersected per cell."""
    natural = compile_interval(expr, symbols)
    gradient = [sympy.diff(expr, s) for s in symbols]
    grad_fn = compile_interval(gradient, symbols)

    def evaluate(lo, hi):
        cells = [Interval(lo[:, i], hi[:, i]) for i in range(lo.shape[1])]
        value = natural(*cells)
        mid = 0.5 * (lo + hi)
        at_mid = natural(*[Interval(mid[:, i]) for i in range(lo.shape[1])])
        grads = grad_fn(*cells)
        centred = at_mid
        for i, g in enumerate(grads):
            centred = centred + g * Interval(lo[:, i] - mid[:, i], hi[:, i] - mid[:, i])
        both = value.intersect(centred)
        sensitivity = np.stack([np.maximum(np.abs(g.lo), np.abs(g.hi)) for g in grads], axis=1)
        return both, sensitivity

    return evaluate


def sensitive_axis(sensitivity, lo, hi):
    """Per cell, the axis whose bound on |∂f/∂x_i| times the side is largest (ties to the widest side)."""
    score = np.where(np.isfinite(sensitivity), sensitivity, 1e300) * (hi - lo)
    return np.argmax(score + 1e-300 * (hi - lo), axis=1)


@dataclass(frozen=True)
class ClaimedRegion:
    """Where a claim f < threshold is made within its box: away from 0 when it is an equilibrium claim, and
    outside the excluded ball ‖x‖₂ < R; cells within ``local_radius`` (‖x‖∞) are settled by the local
    certificate."""

    local_radius: float = 0.0
    outside_ball: float | None = None
    equilibrium: bool = False

    def settled(self, lo, hi, pad: float = 0.0):
        """Cells that need no cover: inside the local certificate's neighbourhood, or inside the excluded ball.
        ``pad`` bounds how far the float bounds may lie inside the true cell's."""
        far = np.maximum(np.abs(lo), np.abs(hi)) + pad
        skip = np.zeros(lo.shape[0], dtype=bool)
        if self.local_radius > 0:
            skip |= np.all(far <= self.local_radius, axis=1)
        if self.outside_ball:
            skip |= np.sqrt((far**2).sum(axis=1)) < float(self.outside_ball) * (1 - 1e-12)
        return skip

    def holds(self, point, box: Box) -> bool:
        """Whether a float point is one the claim is about (and not settled by the local certificate)."""
        exact = [sympy.Rational(v.numerator, v.denominator) for v in rational_point(point)]
        if not all(lo <= v <= hi for v, lo, hi in zip(exact, box.lower, box.upper)):
            return False
        far = float(np.max(np.abs(point)))
        if far <= self.local_radius or (self.equilibrium and far == 0):
            return False
        return not self.outside_ball or float(np.linalg.norm(point)) >= float(self.outside_ball)


def _confirmed_witness(expr, box: Box, threshold, strict: bool, candidates, tolerances, claimed: ClaimedRegion):
    """The first candidate point of the claimed region where f >= threshold (strict: >) is confirmed by the
    high-precision re-evaluation, as (point, value); None if there is none."""
    symbols = list(box.symbols)
    for point in candidates:
        if claimed.holds(point, box) and confirms(expr, symbols, point, threshold, at_least=True, strict=not strict):
            return [float(c) for c in point], high_precision_value(expr, symbols, point,
                                                                  tolerances.identity_probe_digits)
    return None


def _bernstein_refutation(expr, box, threshold, strict, tolerances, claimed, cell_lo, cell_hi, rows, whole,
                          at_corner):
    """A confirmed counterexample among the suspect cells' corners (those whose value is at or above the
    threshold) and, for a cell wholly at or above it, its corners farthest from 0 and its centre."""
    n = cell_lo.shape[1]
    bits = np.array(list(np.ndindex(*(2,) * n)))  # the order of BernsteinForm.corner_index
    for i in rows:
        if whole[i]:
            candidates = corners_farthest_first(cell_lo[i], cell_hi[i]) + [0.5 * (cell_lo[i] + cell_hi[i])]
        else:
            candidates = list((cell_lo[i] + bits * (cell_hi[i] - cell_lo[i]))[at_corner[i]])
        found = _confirmed_witness(expr, box, threshold, strict, candidates, tolerances, claimed)
        if found is not None:
            return found
    return None


def _bernstein_cover(form, expr, box: Box, threshold, strict: bool, tolerances: Tolerances, progress,
                     claimed: ClaimedRegion) -> BoundOutcome:
    """Branch and bound on the Bernstein coefficients of a polynomial claim f < threshold. Proves when every cell
    has all its coefficients below the threshold (or lies outside the claim); refutes only at a point whose value
    the high-precision re-evaluation confirms; otherwise inconclusive, when the next level would pass the cell
    budget."""
    start = time.perf_counter()
    symbols = list(box.symbols)
    threshold_iv = interval_constant(threshold)
    stats = CoverStats(method="bernstein")
    coefficients = form.coefficients[:, None]  # (lo/hi, cell, d1 + 1, …, dn + 1)
    cell_lo, cell_hi = form.root_lo[None].copy(), form.root_hi[None].copy()
    corners = form.corner_index
    n, best_upper, depth = len(symbols), -np.inf, 0
    scale = np.finfo(float).eps * float(np.max(np.abs(np.concatenate([form.root_lo, form.root_hi]))))

    def finish(status, upper=None, witness=None, stopped_by=None):
        stats.max_depth, stats.seconds = depth, time.perf_counter() - start
        stats.stopped_by = stopped_by or {"refuted": "witness", "inconclusive": "cell budget",
                                          "proved": "covered"}[status]
        point, value = witness if witness else (None, None)
        return BoundOutcome(status, upper, point, value, stats)

    while coefficients.shape[1]:
        count = coefficients.shape[1]
        stats.cells += count
        lower, upper = cell_range(coefficients)
        ok = upper < threshold_iv.lo if strict else upper <= threshold_iv.lo
        best_upper = max(best_upper, float(np.max(upper, where=ok, initial=-np.inf)))
        below = ok.copy()
        # the float bounds are rounded midpoints of the exact halvings the coefficients describe: each level
        # moves a bound by at most half an ulp of the root box's largest bound
        skip = claimed.settled(cell_lo, cell_hi, pad=(depth + 1) * n * scale)
        ok |= skip
        # a corner coefficient is the polynomial's value at that corner; a whole cell at or above the threshold
        # has every point of it a counterexample
        corner_lo = coefficients[0].reshape(count, -1)[:, corners]
        at_corner = ((corner_lo >= threshold_iv.hi) if strict else (corner_lo > threshold_iv.hi)) & ~skip[:, None]
        whole = (lower >= threshold_iv.hi if strict else lower > threshold_iv.hi) & ~skip
        suspects = whole | at_corner.any(axis=1)
        if suspects.any():
            found = _bernstein_refutation(expr, box, threshold, strict, tolerances, claimed, cell_lo, cell_hi,
                                          np.flatnonzero(suspects)[:8], whole, at_corner)
            if found is not None:
                return finish("refuted", witness=found)
        stats.excluded_cells += int((skip & ~below).sum())
        if ok.all():
            break
        keep = ~ok
        coefficients, cell_lo, cell_hi = coefficients[:, keep], cell_lo[keep], cell_hi[keep]
        following = stats.cells + children_per_cell(n) * coefficients.shape[1]
        if following > tolerances.region_max_cells or past_coefficient_budget(following, coefficients):
            stats.undecided_cells = int(coefficients.shape[1])
            return finish("inconclusive", stopped_by="cell budget" if following > tolerances.region_max_cells
                          else "coefficient budget")
        coefficients, cell_lo, cell_hi = split_cells(coefficients, cell_lo, cell_hi, form.degrees)
        depth += 1
        if progress:
            progress(f"Bernstein cover depth {depth}, {coefficients.shape[1]} open cells")
    return finish("proved", upper=best_upper)


#: a claim of up to this many variables is covered by halving every open cell along every axis at each level
_CLAIM_SPLIT_EVERY_AXIS_UP_TO = 4


def certify_below(expr, box: Box, threshold, *, strict: bool = True, tolerances: Tolerances = DEFAULT_TOLERANCES,
                  progress=None, outside_ball: float | None = None, equilibrium: bool = False) -> BoundOutcome:
    """Decide f(x) < threshold (strict) or f(x) <= threshold for all x in the box.

    ``outside_ball=R`` restricts the claim to ‖x‖₂ >= R (cells inside the ball
    are outside the claim). ``equilibrium=True`` (threshold 0, f(0) = 0) proves
    the claim on a neighbourhood of 0 by a local Taylor certificate
    (lyapcert.certify.local) and covers the rest by branch and bound; the radius is
    reported in ``stats.local``.
    """
    symbols = list(box.symbols)
    threshold_iv = interval_constant(threshold)
    local_radius = 0.0
    local = None
    if equilibrium:
        if threshold != 0:
            raise ValueError("equilibrium=True certifies f < 0 away from 0: threshold must be 0")
        lo_b, hi_b = box.float_bounds
        local = local_negativity(expr, symbols, float(np.min(np.minimum(-lo_b, hi_b))))
        local_radius = local.radius if local.status == "proved" else 0.0
        if local.witness is not None:
            stats = CoverStats(local=local.to_dict(), stopped_by="local witness")
            return BoundOutcome("refuted", None, local.witness, local.witness_value, stats)
    claimed = ClaimedRegion(local_radius, outside_ball, equilibrium)
    form = bernstein_form(as_sympy(expr), tuple(symbols), *box.float_bounds)
    tried = None
    if form is not None:
        # a polynomial: its Bernstein cover decides most claims without the witness search's samples
        outcome = _bernstein_cover(form, expr, box, threshold, strict, tolerances, progress, claimed)
        if local is not None:
            outcome.stats.local = local.to_dict()
        if outcome.status != "inconclusive":
            return outcome
        tried = outcome.stats.to_dict()
    if equilibrium or outside_ball:
        # the witness must lie in the claimed region: a search away from the excluded set, whose samples replace
        # the whole-box search's point; that search (its L-BFGS climbs) is needed only when no sample is left
        x, v, nsamples = _search_outside(expr, symbols, box, tolerances, local_radius, outside_ball, None, None)
        if x is None:
            x, v, nsamples = search_max(expr, symbols, box, tolerances)
            x, v, _ = _search_outside(expr, symbols, box, tolerances, local_radius, outside_ball, x, v)
    else:
        x, v, nsamples = search_max(expr, symbols, box, tolerances)
    stats = CoverStats(samples=nsamples, bernstein=tried)
    if v >= float(threshold_iv.lo):
        exact = high_precision_value(expr, symbols, x, tolerances.identity_probe_digits)
        if confirms(expr, symbols, x, threshold, at_least=True, strict=not strict):
            return BoundOutcome("refuted", None, [float(c) for c in x], exact, stats)
    enclose = _enclosure(expr, symbols)
    cover = _Cover(box, tolerances)
    cover.stats.samples = nsamples
    best_upper = [-np.inf]

    excluded_cells = [0]

    def decide(lo, hi):
        value, sensitivity = enclose(lo, hi)
        ok = value.hi < threshold_iv.lo if strict else value.hi <= threshold_iv.lo
        if ok.any():
            best_upper[0] = max(best_upper[0], float(value.hi[ok].max()))
        skip = claimed.settled(lo, hi)
        excluded_cells[0] += int((skip & ~ok).sum())
        ok = ok | skip
        bad = (value.lo >= threshold_iv.hi if strict else value.lo > threshold_iv.hi) & ~skip
        return ok, (int(np.argmax(bad)) if bad.any() else None), sensitivity

    status, info = cover.run(decide, None, progress, split_every_axis_up_to=_CLAIM_SPLIT_EVERY_AXIS_UP_TO)
    cover.stats.excluded_cells = excluded_cells[0]
    cover.stats.bernstein = tried
    if local is not None:
        cover.stats.local = local.to_dict()
    if status == "refuted":
        # f >= threshold on the whole cell, which is not wholly outside the claim: its centre, or else its corners
        # farthest from 0, is a point of the claimed region to confirm (a cell may straddle the excluded ball)
        lo_c, hi_c = info
        candidates = [0.5 * (lo_c + hi_c)] + corners_farthest_first(lo_c, hi_c)
        found = _confirmed_witness(expr, box, threshold, strict, candidates, tolerances, claimed)
        if found is not None:
            return BoundOutcome("refuted", None, found[0], found[1], cover.stats)
        return BoundOutcome("inconclusive", None, None, None, cover.stats)
    return BoundOutcome(status, best_upper[0] if status == "proved" else None, None, None, cover.stats)


@dataclass
class Enclosure:
    """Certified enclosure of sup f over a box: attained <= sup f <= upper."""

    attained: float  # high-precision value of f at ``argmax`` (a lower bound on sup f)
    upper: float  # rigorous upper bound on sup f
    argmax: list
    status: str  # "proved" (gap closed to tolerance) or "inconclusive" (budget)
    stats: CoverStats

    def to_dict(self):
        return {"attained": self.attained, "upper": self.upper, "argmax": self.argmax, "status": self.status,
                "stats": self.stats.to_dict()}


def enclose_max(expr, box: Box, *, tolerances: Tolerances = DEFAULT_TOLERANCES, progress=None) -> Enclosure:
    symbols = list(box.symbols)
    x, v, nsamples = search_max(expr, symbols, box, tolerances)
    enclose = _enclosure(expr, symbols)
    fn = compile_float(expr, symbols)
    cover = _Cover(box, tolerances)
    cover.stats.samples = nsamples
    best = {"value": float(v), "x": np.asarray(x, float), "discarded_upper": -np.inf}

    def decide(lo, hi):
        value, sensitivity = enclose(lo, hi)
        mid = 0.5 * (lo + hi)
        with np.errstate(all="ignore"):
            at_mid = _eval_points(fn, mid)
        at_mid = np.where(np.isfinite(at_mid), at_mid, -np.inf)
        i = int(np.argmax(at_mid))
        if at_mid[i] > best["value"]:
            best["value"], best["x"] = float(at_mid[i]), mid[i]
        gap = tolerances.enclosure_relative_gap * max(1.0, abs(best["value"]))
        done = value.hi <= best["value"] + gap
        if done.any():
            best["discarded_upper"] = max(best["discarded_upper"], float(value.hi[done].max()))
        return done, None, sensitivity

    status, info = cover.run(decide, None, progress)
    upper = best["discarded_upper"]
    if status == "inconclusive":
        value, _ = enclose(*info)
        upper = max(upper, float(value.hi.max()))
    attained = float(high_precision_value(expr, symbols, best["x"], tolerances.identity_probe_digits))
    return Enclosure(attained, max(upper, attained), [float(c) for c in best["x"]],
                     "proved" if status == "proved" else "inconclusive", cover.stats)


def enclose_min(expr, box: Box, *, tolerances: Tolerances = DEFAULT_TOLERANCES, progress=None) -> Enclosure:
    """Certified enclosure of inf f: returned as (attained, lower) in fields (attained, upper) negated back."""
    e = enclose_max(-as_sympy(expr), box, tolerances=tolerances, progress=progress)
    return Enclosure(-e.attained, -e.upper, e.argmax, e.status, e.stats)


@dataclass
class MatrixOutcome:
    status: str
    certified_lower: float | None  # inf over the box of λmin(Q) >= this (when proved)
    witness_point: list | None
    witness_vector: list | None
    witness_value: object | None  # high-precision xᵀQx / xᵀx at the witness
    stats: CoverStats


def cell_matrices(entry_fn, n: int, lo, hi):
    """A matrix function's entries (``entry_fn``, compiled by compile_interval, n² of them) on a batch of cells:
    the cells' centres, the centre matrices' midpoints (symmetrised) and radii, and each cell's entrywise radius
    about its centre's midpoint (the natural interval extension over the cell)."""
    mid = 0.5 * (lo + hi)
    centre = entry_fn(*[Interval(mid[:, i]) for i in range(lo.shape[1])])
    over = entry_fn(*[Interval(lo[:, i], hi[:, i]) for i in range(lo.shape[1])])
    c_mid = np.stack([0.5 * (e.lo + e.hi) for e in centre], axis=1).reshape(-1, n, n)
    c_rad = np.stack([0.5 * (e.hi - e.lo) for e in centre], axis=1).reshape(-1, n, n)
    radius = np.stack([np.maximum(np.abs(o.hi - 0.5 * (c.lo + c.hi)), np.abs(o.lo - 0.5 * (c.lo + c.hi)))
                       for o, c in zip(over, centre)], axis=1).reshape(-1, n, n)
    return mid, 0.5 * (c_mid + np.swapaxes(c_mid, 1, 2)), c_rad, radius


def certify_matrix_lower_bound(matrix, box: Box, level, *, tolerances: Tolerances = DEFAULT_TOLERANCES,
                               progress=None) -> MatrixOutcome:
    """Decide λmin(Q(θ)) >= level for every θ in the box (Q symmetric).

    Per cell: eigenvalues of Q at the centre, minus the floating-point error
    of the eigenvalue computation, minus ‖Q(θ) − Q(c)‖₂ ≤ ‖R‖_F where R is
    the entrywise interval radius about Q(c) (Weyl's inequality).
    """
    matrix = sympy.Matrix(matrix)
    n = matrix.rows
    symbols = list(box.symbols)
    entries = [matrix[i, j] for i in range(n) for j in range(n)]
    entry_fn = compile_interval(entries, symbols)
    level_iv = interval_constant(level)
    eps = np.finfo(float).eps
    cover = _Cover(box, tolerances)
    found = {}

    def evaluate(lo, hi):
        mid, c_mid, c_rad, radius = cell_matrices(entry_fn, n, lo, hi)
        eigvals, eigvecs = np.linalg.eigh(c_mid)
        scale = np.linalg.norm(c_mid, axis=(1, 2))
        eig_error = 8 * n * eps * scale + np.linalg.norm(c_rad, axis=(1, 2))
        perturbation = np.linalg.norm(radius, axis=(1, 2)) * (1 + 4 * n * eps)
        lower = eigvals[:, 0] - eig_error - perturbation
        centre_upper = eigvals[:, 0] + eig_error
        return lower, centre_upper, eigvecs[:, :, 0], mid

    best = [np.inf]

    def decide(lo, hi):
        lower, centre_upper, vecs, mid = evaluate(lo, hi)
        ok = lower >= level_iv.hi
        if ok.any():
            best[0] = min(best[0], float(lower[ok].min()))
        bad = centre_upper < level_iv.lo
        if bad.any():
            i = int(np.argmax(bad))
            found["point"], found["vector"] = mid[i], vecs[i]
            return ok, i
        return ok, None

    status, info = cover.run(decide, None, progress)
    if status == "refuted":
        point, vector = found["point"], found["vector"]
        x = [Fraction(float(v)).limit_denominator(10**12) for v in vector]
        xs = sympy.Matrix([sympy.Rational(v.numerator, v.denominator) for v in x])
        rayleigh = (xs.T * matrix * xs)[0, 0] / (xs.T * xs)[0, 0]
        exact = high_precision_value(rayleigh, symbols, point, tolerances.identity_probe_digits)
        if confirms(rayleigh, symbols, point, level, at_least=False, strict=True):
            return MatrixOutcome("refuted", None, [float(c) for c in point], [float(v) for v in x], exact, cover.stats)
        return MatrixOutcome("inconclusive", None, None, None, None, cover.stats)
    return MatrixOutcome(status, best[0] if status == "proved" else None, None, None, None, cover.stats)


def split_box(box: Box, pieces: int) -> list[Box]:
    """Deterministic exact bisection of the widest sides into at least ``pieces`` sub-boxes."""
    boxes = [box]
    while len(boxes) < pieces:
        next_boxes = []
        for b in boxes:
            widths = [hi - lo for lo, hi in zip(b.lower, b.upper)]
            axis = max(range(len(widths)), key=lambda i: float(widths[i]))
            middle = (b.lower[axis] + b.upper[axis]) / 2
            left_upper = tuple(middle if i == axis else v for i, v in enumerate(b.upper))
            right_lower = tuple(middle if i == axis else v for i, v in enumerate(b.lower))
            next_boxes += [Box(b.symbols, b.lower, left_upper), Box(b.symbols, right_lower, b.upper)]
        boxes = next_boxes
    return boxes


def _certify_piece(args):
    expr, piece, threshold, strict, tolerances, outside_ball = args
    return certify_below(expr, piece, threshold, strict=strict, tolerances=tolerances, outside_ball=outside_ball)


def certify_below_parallel(expr, box: Box, threshold, *, workers: int = 2, pieces: int = 8, strict: bool = True,
                           tolerances: Tolerances = DEFAULT_TOLERANCES, outside_ball: float | None = None) -> BoundOutcome:
    """certify_below over ``pieces`` exact sub-boxes on ``workers`` processes.

    Each sub-box is decided independently and the outcomes are merged in
    sub-box order, so the result does not depend on ``workers`` (1 runs the
    same pieces serially). The per-piece budget is the global one divided by
    the number of pieces.
    """
    parts = split_box(box, pieces)
    piece_tolerances = tolerances.with_(region_max_cells=max(1, tolerances.region_max_cells // len(parts)))
    jobs = [(expr, p, threshold, strict, piece_tolerances, outside_ball) for p in parts]
    if workers <= 1:
        outcomes = [_certify_piece(job) for job in jobs]
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            outcomes = list(pool.map(_certify_piece, jobs))
    stats = CoverStats(
        cells=sum(o.stats.cells for o in outcomes), max_depth=max(o.stats.max_depth for o in outcomes),
        seconds=sum(o.stats.seconds for o in outcomes), samples=sum(o.stats.samples for o in outcomes),
        undecided_cells=sum(o.stats.undecided_cells for o in outcomes),
        undecided_volume_fraction=sum(o.stats.undecided_volume_fraction for o in outcomes) / len(outcomes),
        excluded_cells=sum(o.stats.excluded_cells for o in outcomes),
        stopped_by=f"{len(parts)} pieces on {workers} worker(s)",
    )
    refuted = next((o for o in outcomes if o.status == "refuted"), None)
    if refuted is not None:
        return BoundOutcome("refuted", None, refuted.witness_point, refuted.witness_value, stats)
    if all(o.status == "proved" for o in outcomes):
        return BoundOutcome("proved", max(o.certified_upper for o in outcomes), None, None, stats)
    worst = next(o for o in outcomes if o.status != "proved")
    stats.worst_undecided_cell = worst.stats.worst_undecided_cell
    return BoundOutcome("inconclusive", None, None, None, stats)
