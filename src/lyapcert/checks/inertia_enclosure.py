"""sup_q λmax(±D(q)) over an arm's domain (so Mm and MM): a joint-by-joint certificate first, covers after.

The outer end comes from ``certify.chain_certificate``: λmin(s·D(q)) ≥ μ for every q of the domain, proved by
Gram matrices checked in exact and interval arithmetic, in seconds for six joints, where a cover of M's flat λmin
needs millions of cells. The inner end is a rigorous Rayleigh quotient of the model's own D, evaluated in interval
arithmetic at the best point a seeded multi-start search in the domain finds. When the two do not meet within the
gap, the domain is halved where the certificate is worst and each half certified on its own arcs, up to
REFINE_BOXES certificates. Where that still leaves a gap, or for an arm with a prismatic joint, where the
certificate does not apply, the covers of ``certify.eigen_cover`` run as before and the brackets are intersected:
both hold, so their intersection does. Beyond ``VERTEX_MAX_COORDINATES`` coordinates the covers do not close, and
the certificate's bracket is returned as it is, inconclusive.
"""

from __future__ import annotations

import time
from fractions import Fraction

import mpmath
import numpy as np
import scipy.optimize

from lyapcert.certify.chain_certificate import certify_chain_bound
from lyapcert.certify.eigen_cover import VERTEX_MAX_COORDINATES, enclose_largest_eigenvalue
from lyapcert.certify.pointwise import rigorous_enclosure
from lyapcert.certify.region import Box, CoverStats, Enclosure
from lyapcert.core import interrupt
from lyapcert.core.errors import InternalInconsistency
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances
from lyapcert.models.chain_recursion import NotARevoluteChain, revolute_chain

__all__ = ["enclose_inertia_extreme", "REFINE_BOXES", "SEARCH_SAMPLES", "SEARCH_STARTS"]

#: certificates on halved boxes where the domain's own leaves a gap (checks.inertia_enclosure._refined)
REFINE_BOXES = 48

#: the inner end's search: seeded samples of the domain, then local ascents from the best few of them
SEARCH_SAMPLES = 4096
SEARCH_STARTS = 48


def enclose_inertia_extreme(arm, highest: bool, *, relative_gap: float | None = None,
                            tolerances: Tolerances = DEFAULT_TOLERANCES, progress=None,
                            method: str = "auto") -> Enclosure:
    """The Enclosure of sup over ``arm.domain`` of λmax(Q), Q = D (``highest``) or −D: MM = its value for D,
    Mm = −(its value for −D), as ``enclose_largest_eigenvalue`` of the same matrix would give."""
    say = progress or (lambda message: None)
    gap = tolerances.enclosure_relative_gap if relative_gap is None else relative_gap
    model = arm.model
    Q = model.D if highest else -model.D
    started = time.perf_counter()
    try:
        chain = revolute_chain(arm.description)
    except NotARevoluteChain as exc:
        say(f"  the joint-by-joint certificate does not apply ({exc}): covers")
        return enclose_largest_eigenvalue(Q, arm.domain, relative_gap=gap, tolerances=tolerances, progress=progress,
                                          method=method)
    sign = -1 if highest else 1  # λmin(s·D) ≥ μ  ⟺  λmax(−s·D) ≤ −μ
    _, point, vector = _search(chain, arm.domain, -sign)
    attained = _rayleigh_lower_bound(chain, model, highest, point, vector)
    if interrupt.stop_reason() is not None:  # asked to stop (core.interrupt.keep_what_holds): the inner end holds
        stats = CoverStats(method="chain", samples=SEARCH_SAMPLES, stopped_by=interrupt.stop_reason())
        stats.seconds = time.perf_counter() - started
        return Enclosure(attained, np.inf, [float(v) for v in point], "inconclusive", stats)
    say("  joint-by-joint Gram certificate (SDP, then exact and interval checks)")
    bound = certify_chain_bound(chain, sign, domain=arm.domain)
    boxes = [(bound, arm.domain)]
    if bound.status != "proved" or not _closed(-bound.bound, attained, gap):
        boxes = _refined(chain, sign, boxes, attained, gap, say)
    upper = max(-b.bound if b.status == "proved" else np.inf for b, _ in boxes)
    evidence = bound.to_dict() if len(boxes) == 1 else {
        "boxes": [{"domain": box.to_dict(), **b.to_dict()} for b, box in boxes]}
    stats = CoverStats(method="chain", samples=SEARCH_SAMPLES, chain=evidence, stopped_by="covered")
    stats.seconds = time.perf_counter() - started
    if _closed(upper, attained, gap):
        return Enclosure(attained, max(upper, attained), [float(v) for v in point], "proved", stats)
    asked = interrupt.stop_reason()
    stats.stopped_by = asked or (
        f"the certificate's gap after {len(boxes)} boxes (at most {REFINE_BOXES})" if len(boxes) > 1
        else f"the certificate's gap ({bound.reason})" if bound.status != "proved" else "the certificate's gap")
    if asked is not None:
        return Enclosure(attained, max(upper, attained), [float(v) for v in point], "inconclusive", stats)
    if len([x for x in model.q if model.D.has(x)]) > VERTEX_MAX_COORDINATES:
        # measured: covers of M's eigenvalues in four or more coordinates do not close (README, "inertia
        # bounds"); the certificate's bracket stands
        say(f"  the certificate leaves [{attained:.10g}, {upper:.10g}]")
        return Enclosure(attained, max(upper, attained), [float(v) for v in point], "inconclusive", stats)
    say(f"  the certificate leaves [{attained:.10g}, {upper:.10g}]: covers")
    cover = enclose_largest_eigenvalue(Q, arm.domain, relative_gap=gap, tolerances=tolerances, progress=progress,
                                       method=method)
    cover.stats.chain = evidence
    if cover.status != "proved":
        cover.stats.stopped_by = f"{stats.stopped_by}; the covers after it: {cover.stats.stopped_by}"
    if cover.attained >= attained:
        attained, point = cover.attained, cover.argmax
    upper = min(upper, cover.upper)
    status = "proved" if _closed(upper, attained, gap) else "inconclusive"
    return Enclosure(attained, max(upper, attained), [float(v) for v in point], status, cover.stats)


def _search(chain, box, direction: int):
    """The best point of λmax(direction·D) in the box: seeded samples, then bounded quasi-Newton ascents."""
    lo, hi = (np.asarray(b, float) for b in box.float_bounds)
    # a few ulps inwards of the outward-rounded bounds: the inner end must be a configuration of the domain
    for _ in range(4):
        lo, hi = np.nextafter(lo, np.inf), np.nextafter(hi, -np.inf)
    rng = np.random.default_rng(0)
    samples = lo + (hi - lo) * rng.random((SEARCH_SAMPLES, lo.size))

    def top(points):
        values, vectors = np.linalg.eigh(direction * chain.kinetic_matrices(points))
        return values[:, -1], vectors[:, :, -1]

    values, _ = top(samples)
    best_point, best_value = samples[int(np.argmax(values))], float(values.max())
    for start in samples[np.argsort(-values)[:SEARCH_STARTS]]:
        if interrupt.stop_reason() is not None:  # asked to stop: any point of the domain gives a valid inner end
            break
        found = scipy.optimize.minimize(lambda x: -top(x)[0][0], start, method="L-BFGS-B",
                                        bounds=list(zip(lo, hi)), options={"ftol": 1e-15, "gtol": 1e-12})
        value = -float(found.fun)
        if value > best_value:
            best_point, best_value = np.clip(found.x, lo, hi), value
    value, vector = top(best_point)
    return float(value[0]), best_point, vector[0]


def _refined(chain, sign: int, boxes: list, attained: float, gap: float, say) -> list:
    """Split the domain where the certificate leaves a gap: the worst box is halved along its widest side (of the
    coordinates D depends on, so not q1) and each half gets its own certificate, with arcs on every side shorter
    than a circle. Each holds on its box, so their worst one bounds the domain. At most REFINE_BOXES
    certificates; the boxes, certificates and all, are the evidence."""
    def gap_of(entry):
        bound, _ = entry
        return np.inf if bound.status != "proved" else -bound.bound - attained

    for made in range(0, REFINE_BOXES, 2):
        if interrupt.stop_reason() is not None:  # asked to stop: the boxes certified so far still tile the domain
            break
        worst = max(boxes, key=gap_of)
        if _closed(attained + gap_of(worst), attained, gap):
            break
        _, box = worst
        widths = [float(hi - lo) for lo, hi in zip(box.lower[1:], box.upper[1:])]
        side = 1 + int(np.argmax(widths))
        middle = (box.lower[side] + box.upper[side]) / 2
        halves = [Box(box.symbols, box.lower, box.upper[:side] + (middle,) + box.upper[side + 1:]),
                  Box(box.symbols, box.lower[:side] + (middle,) + box.lower[side + 1:], box.upper)]
        boxes.remove(worst)
        boxes += [(certify_chain_bound(chain, sign, domain=half), half) for half in halves]
        say(f"  the certificate leaves a gap: {made + 2} boxes certified, the worst "
            f"{max(gap_of(b) for b in boxes) / abs(attained):.1e} relative")
    return boxes


def _closed(upper: float, attained: float, gap: float) -> bool:
    return upper - attained <= gap * abs(attained)


def _rayleigh_lower_bound(chain, model, highest: bool, point, vector) -> float:
    """A rigorous lower bound of λmax(±D(point)) for the model's own D: ±vᵀDv / vᵀv in 30-digit interval
    arithmetic at the exact (float) point, with v rounded to floats. The recursion's D is compared with it there
    first: the certificate is about the one, the inner end about the other."""
    n, q = model.n, list(model.q)
    memo = {}
    iv = mpmath.iv
    entries = {}
    for i in range(n):
        for j in range(i, n):
            lower, upper = rigorous_enclosure(model.D[i, j], q, point, digits=30, memo=memo)
            entries[i, j] = entries[j, i] = (lower, upper)
    recursion = chain.kinetic_matrices(point)[0]
    middle = np.array([[float((entries[i, j][0] + entries[i, j][1]) / 2) for j in range(n)] for i in range(n)])
    if np.abs(middle - recursion).max() > 1e-9 * max(1.0, float(np.abs(recursion).max())):
        raise InternalInconsistency("the joint recursion's inertia matrix differs from the model's D")
    saved = iv.dps
    iv.dps = 30
    try:
        v = [iv.mpf(Fraction(float(c)).numerator) / Fraction(float(c)).denominator for c in vector]
        form = iv.mpf(0)
        for (i, j), (lower, upper) in entries.items():
            form += v[i] * v[j] * iv.mpf([lower, upper])
        quotient = (form if highest else -form) / sum((c * c for c in v), iv.mpf(0))
        return float(np.nextafter(float(quotient.a), -np.inf))
    finally:
        iv.dps = saved
