"""γ = sup_q ‖∂τg/∂q(q)‖₂ over an arm's domain: covers where ∂τg/∂q depends on few coordinates, a joint-by-joint
certificate where it depends on more or the covers leave the bracket open.

The outer end comes from ``certify.gravity_certificate``: λmax(±∂τg/∂q(q)) ≤ γ± for every configuration, proved by
Gram matrices checked in exact and arb ball arithmetic, where covers of a gravity Jacobian in five or six
coordinates never close. The inner end is a rigorous Rayleigh quotient of the model's own ∂τg/∂q, in interval
arithmetic at the best point a seeded multi-start search in the domain finds (the recursion's Hessian is compared
with the model's there first). The certificate holds for every configuration, so where the joint limits keep the
arm from its unrestricted extreme the bracket stays open by that much, and says so. Where ∂τg/∂q depends on at
most COVER_COORDINATES coordinates the covers of ``certify.eigen_cover`` run first, and where both run the
brackets are intersected; an arm with a prismatic joint, which the certificate does not take, has the covers only.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from fractions import Fraction

import mpmath
import numpy as np
import scipy.optimize

from lyapcert.certify.eigen_cover import enclose_spectral_norm
from lyapcert.certify.gravity_certificate import certify_gravity_bound
from lyapcert.certify.pointwise import rigorous_enclosure
from lyapcert.core import interrupt
from lyapcert.core.errors import InternalInconsistency
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances
from lyapcert.models.chain_gravity import gravity_chain
from lyapcert.models.chain_recursion import NotARevoluteChain, revolute_chain

__all__ = ["GravityEnclosure", "enclose_gravity_constant", "SEARCH_SAMPLES", "SEARCH_STARTS"]

#: the inner end's search: seeded samples of the domain, then local ascents from the best few of them
SEARCH_SAMPLES = 4096
SEARCH_STARTS = 32
#: where ∂τg/∂q depends on at most this many coordinates the covers of certify.eigen_cover run first (they close
#: in seconds for arm3 and the UR5, where the certificate's Gram floor alone leaves about 1e-5; in five or more
#: coordinates they do not close in minutes), and the certificate only where they leave the bracket open
COVER_COORDINATES = 3


@dataclass
class GravityEnclosure:
    lower: float  # a rigorous lower bound of γ: ‖∂τg/∂q‖₂ at ``argmax``
    upper: float  # a rigorous upper bound of γ
    argmax: list
    status: str  # "proved" (closed to the gap) or "inconclusive" (``reason`` says why)
    method: str  # "chain" (the joint-by-joint certificate) or the cover's
    reason: str = ""
    cells: int = 0
    periods: dict | None = None
    evidence: dict = field(default_factory=dict)
    seconds: float = 0.0


def enclose_gravity_constant(arm, *, relative_gap: float | None = None, tolerances: Tolerances = DEFAULT_TOLERANCES,
                             progress=None) -> GravityEnclosure:
    """The bracket of γ over ``arm.domain`` (see the module docstring)."""
    say = progress or (lambda message: None)
    gap = tolerances.enclosure_relative_gap if relative_gap is None else relative_gap
    started = time.perf_counter()
    try:
        chain = gravity_chain(revolute_chain(arm.description), arm.gravity)
    except NotARevoluteChain as exc:
        say(f"  the joint-by-joint certificate does not apply ({exc}): covers")
        return _covered(arm, gap, tolerances, progress, started)
    covered = None
    coordinates = len(_coordinates(arm))
    if coordinates <= COVER_COORDINATES:
        say(f"  ∂τg/∂q depends on {coordinates} coordinate(s): covers first")
        covered = _covered(arm, gap, tolerances, progress, started)
        if covered.status == "proved" or interrupt.stop_reason() is not None:
            return covered
    point, vector = _search(chain, arm.domain)
    lower = _norm_lower_bound(chain, arm.model, point, vector)
    bounds = []
    for sign in (1, -1):
        stopped = interrupt.stop_reason()
        if stopped is not None:  # asked to stop (core.interrupt.keep_what_holds): the inner end holds
            return GravityEnclosure(lower, np.inf, [float(v) for v in point], "inconclusive", "chain", stopped,
                                    evidence={"certificates": [b.to_dict() for b in bounds]},
                                    seconds=time.perf_counter() - started)
        say(f"  λmax({'+' if sign > 0 else '−'}∂τg/∂q): joint-by-joint Gram certificate (SDP, then exact and arb checks)")
        bounds.append(certify_gravity_bound(chain, sign))
    evidence = {"certificates": [b.to_dict() for b in bounds]}
    certified = _certified_bracket(chain, arm, bounds, point, lower, gap, evidence, started)
    if covered is None:
        return certified
    # both brackets hold, so their intersection does
    low, high = max(covered.lower, certified.lower), min(covered.upper, certified.upper)
    at = covered.argmax if covered.lower >= certified.lower else certified.argmax
    closed = high - low <= gap * abs(low)
    reason = "" if closed else (covered.reason or certified.reason)
    return GravityEnclosure(low, high, at, "proved" if closed else "inconclusive",
                            covered.method if covered.upper <= certified.upper else "chain", reason, covered.cells,
                            covered.periods, {**evidence, **covered.evidence}, time.perf_counter() - started)


def _coordinates(arm) -> set:
    """The coordinates ∂τg/∂q depends on."""
    return set().union(*(e.free_symbols for e in arm.model.gravity_jacobian)) & set(arm.model.q)


def _certified_bracket(chain, arm, bounds, point, lower, gap, evidence, started) -> GravityEnclosure:
    """The bracket the two certificates and the inner end give."""
    if any(b.status != "proved" for b in bounds):
        reason = "; ".join(f"λmax({'+' if b.sign > 0 else '−'}∂τg/∂q): {b.reason}" for b in bounds
                           if b.status != "proved")
        return GravityEnclosure(lower, np.inf, [float(v) for v in point], "inconclusive", "chain", reason,
                                evidence=evidence, seconds=time.perf_counter() - started)
    upper = max(max(b.bound for b in bounds), lower)
    status, reason = "proved", ""
    if upper - lower > gap * abs(lower):
        status = "inconclusive"
        torus_point, _ = _search(chain, None)
        unrestricted = float(np.abs(np.linalg.eigvalsh(chain.hessian(torus_point)[0])).max())
        if unrestricted > lower * (1 + gap):
            reason = (f"the certificate holds for every configuration, and without joint limits the arm reaches "
                      f"‖∂τg/∂q‖₂ ≈ {unrestricted:.10g} (at q ≈ ({', '.join(f'{v:.4g}' for v in torus_point)})), "
                      f"outside its domain: the domain's limits are not in the certificate")
        else:
            reason = "the certificate and the best configuration found differ by more than the gap"
    return GravityEnclosure(lower, upper, [float(v) for v in point], status, "chain", reason, evidence=evidence,
                            seconds=time.perf_counter() - started)


def _covered(arm, gap, tolerances, progress, started) -> GravityEnclosure:
    norm = enclose_spectral_norm(arm.model.gravity_jacobian, arm.domain, relative_gap=gap, tolerances=tolerances,
                                 progress=progress)
    first = norm.covers[0].stats
    stopped = [c.stats.stopped_by for c in norm.covers if c.status != "proved"]
    if len(norm.covers) < 2:  # asked to stop before the cover of λmax(−A)
        stopped.append(interrupt.stop_reason() or "a stop request")
    reason = "" if norm.status == "proved" else (stopped[0] if stopped else "")
    return GravityEnclosure(norm.lower, norm.upper, [float(v) for v in norm.argmax], norm.status, first.method, reason,
                            sum(c.stats.cells for c in norm.covers), first.periods,
                            {"covers": [c.to_dict() for c in norm.covers]}, time.perf_counter() - started)


def _search(chain, box):
    """The best point of ‖∂τg/∂q‖₂ in the box (every configuration for None), and the eigenvector there: seeded
    samples, then bounded quasi-Newton ascents."""
    n = chain.n
    if box is None:
        lo, hi = np.full(n, -np.pi), np.full(n, np.pi)
        bounds = None
    else:
        lo, hi = (np.asarray(b, float) for b in box.float_bounds)
        # a few ulps inwards of the outward-rounded bounds: the inner end must be a configuration of the domain
        for _ in range(4):
            lo, hi = np.nextafter(lo, np.inf), np.nextafter(hi, -np.inf)
        bounds = list(zip(lo, hi))
    rng = np.random.default_rng(0)
    samples = lo + (hi - lo) * rng.random((SEARCH_SAMPLES, n))

    def norm(points):
        return np.abs(np.linalg.eigvalsh(chain.hessian(points))).max(axis=1)

    values = norm(samples)
    best_point, best_value = samples[int(np.argmax(values))], -np.inf
    for start in samples[np.argsort(-values)[:SEARCH_STARTS]]:
        found = scipy.optimize.minimize(lambda x: -norm(x)[0], start, method="L-BFGS-B", bounds=bounds,
                                        options={"ftol": 1e-15, "gtol": 1e-12})
        value = -float(found.fun)
        if value > best_value:
            best_point = found.x if bounds is None else np.clip(found.x, lo, hi)
            best_value = value
    eigenvalues, vectors = np.linalg.eigh(chain.hessian(best_point)[0])
    top = int(np.argmax(np.abs(eigenvalues)))
    return best_point, vectors[:, top]


def _norm_lower_bound(chain, model, point, vector) -> float:
    """A rigorous lower bound of ‖∂τg/∂q(point)‖₂ for the model's own ∂τg/∂q: |vᵀHv|/vᵀv in 30-digit interval
    arithmetic at the exact (float) point, with v rounded to floats. The recursion's Hessian is compared with it
    there first: the certificate is about the one, the inner end about the other."""
    H, q = model.gravity_jacobian, list(model.q)
    n = model.n
    memo, entries = {}, {}
    for i in range(n):
        for j in range(i, n):
            entries[i, j] = entries[j, i] = rigorous_enclosure(H[i, j], q, point, digits=30, memo=memo)
    recursion = chain.hessian(point)[0]
    middle = np.array([[float((entries[i, j][0] + entries[i, j][1]) / 2) for j in range(n)] for i in range(n)])
    if np.abs(middle - recursion).max() > 1e-9 * max(1.0, float(np.abs(recursion).max())):
        raise InternalInconsistency("the joint recursion's gravity Hessian differs from the model's ∂τg/∂q")
    iv = mpmath.iv
    saved = iv.dps
    iv.dps = 30
    try:
        v = [iv.mpf(Fraction(float(c)).numerator) / Fraction(float(c)).denominator for c in vector]
        form = iv.mpf(0)
        for (i, j), (lower, upper) in entries.items():
            form += v[i] * v[j] * iv.mpf([lower, upper])
        quotient = form / sum((c * c for c in v), iv.mpf(0))
        magnitude = max(float(quotient.a), -float(quotient.b), 0.0)  # |quotient| ≥ the end farther from 0
        return float(np.nextafter(magnitude, -np.inf)) if magnitude > 0 else 0.0
    finally:
        iv.dps = saved
