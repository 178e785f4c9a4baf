"""The model constants a stability proof for an arm needs, certified over its configuration domain:

* Mm = inf_q λmin(M(q)) and MM = sup_q λmax(M(q)), the inertia bounds of the tracking proofs;
* γ = sup_q ‖∂τg/∂q(q)‖₂, the gravity constant of the set-point proofs (λmin(Kp) > γ).

Each is a bracket [lower, upper] that contains the true value, the inner end from an eigenvalue bound at a point,
the outer end from a certificate: for Mm and MM the joint-by-joint Gram certificate of checks.inertia_enclosure
(covers where it does not apply or leaves a gap), for γ the joint-by-joint certificate of
checks.gravity_enclosure (covers of certify.eigen_cover for an arm with a prismatic joint), all rigorous. A cover
that runs out of its cell budget still returns a valid, wider bracket, marked so.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from lyapcert.checks.gravity_enclosure import enclose_gravity_constant
from lyapcert.checks.inertia_enclosure import enclose_inertia_extreme
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances

__all__ = ["ConstantBracket", "arm_constants", "INERTIA_COVER"]

#: the cell bound of the inertia covers: an arm's M(q) is a trigonometric polynomial of its revolute coordinates,
#: and the vertex bound (certify.trig_eigen_cover) keeps its light directions apart from its heavy ones; "auto"
#: takes it where it pays (eigen_cover.VERTEX_MAX_COORDINATES)
INERTIA_COVER = "auto"


@dataclass(frozen=True)
class ConstantBracket:
    name: str
    meaning: str
    lower: float
    upper: float
    status: str  # "proved" (closed to the requested gap) or "inconclusive" (cell budget; the bracket still holds)
    at: dict  # coordinate -> value where the inner end is attained
    cells: int
    seconds: float
    #: sides the covers took over one period only (coordinate -> period, certify.one_period): a joint that turns
    #: more than once repeats M's spectrum
    periods: dict | None = None
    #: how the outer end was proved: "chain" (certify.chain_certificate, whose evidence ``chain`` is), or the cover's
    #: cell bound ("vertex", "interval")
    method: str = "cover"
    chain: dict | None = None

    @property
    def relative_width(self) -> float:
        scale = max(abs(self.lower), abs(self.upper))
        return (self.upper - self.lower) / scale if scale > 0 else 0.0

    def to_dict(self) -> dict:
        return {"name": self.name, "meaning": self.meaning, "lower": self.lower, "upper": self.upper,
                "relative_width": self.relative_width, "status": self.status, "at": self.at, "cells": self.cells,
                "seconds": self.seconds, "periods": self.periods, "method": self.method, "chain": self.chain}


def _enclose(arm, highest, gap, tolerances, progress):
    started = time.perf_counter()
    enclosure = enclose_inertia_extreme(arm, highest, relative_gap=gap, tolerances=tolerances, progress=progress,
                                        method=INERTIA_COVER)
    return enclosure, time.perf_counter() - started


def arm_constants(arm, *, relative_gap: float = 1e-6, tolerances: Tolerances = DEFAULT_TOLERANCES,
                  progress=None) -> list[ConstantBracket]:
    """Mm, MM and γ of ``arm`` (a robot_table.Arm) over its domain, each closed to ``relative_gap`` where the
    cell budget allows."""
    say = progress or (lambda message: None)
    names = [str(q) for q in arm.model.q]
    out = []

    def at(point):
        return dict(zip(names, point))

    say("Mm = inf λmin(M(q))")
    low, seconds = _enclose(arm, False, relative_gap, tolerances, say)
    out.append(ConstantBracket("Mm", "inf_q λmin(M(q))", -low.upper, -low.attained, low.status, at(low.argmax),
                               low.stats.cells, seconds, low.stats.periods, low.stats.method, low.stats.chain))
    say("MM = sup λmax(M(q))")
    high, seconds = _enclose(arm, True, relative_gap, tolerances, say)
    out.append(ConstantBracket("MM", "sup_q λmax(M(q))", high.attained, high.upper, high.status, at(high.argmax),
                               high.stats.cells, seconds, high.stats.periods, high.stats.method, high.stats.chain))
    say("γ = sup ‖∂τg/∂q‖₂")
    # the Hessian of the potential: symmetric, so ‖·‖₂ = max |λ|
    norm = enclose_gravity_constant(arm, relative_gap=relative_gap, tolerances=tolerances, progress=say)
    out.append(ConstantBracket("gamma", "sup_q ‖∂τg/∂q(q)‖₂", norm.lower, norm.upper, norm.status, at(norm.argmax),
                               norm.cells, norm.seconds, norm.periods, norm.method,
                               norm.evidence if norm.method == "chain" else None))
    return out
