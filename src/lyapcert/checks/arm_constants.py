"""The model constants a stability proof for an arm needs, certified over its configuration domain:

* Mm = inf_q λmin(M(q)) and MM = sup_q λmax(M(q)), the inertia bounds of the tracking proofs;
* γ = sup_q ‖∂τg/∂q(q)‖₂, the gravity constant of the set-point proofs (λmin(Kp) > γ).

Each is a bracket [lower, upper] that contains the true value, the inner end from an eigenvalue bound at a point,
the outer end from a certificate: for Mm and MM the joint-by-joint Gram certificate of checks.inertia_enclosure
(covers where it does not apply or leaves a gap), for γ the joint-by-joint certificate of
checks.gravity_enclosure (covers of certify.eigen_cover for an arm with a prismatic joint), all rigorous. A cover
that runs out of its cell budget still returns a valid, wider bracket, marked so with the reason; so does work
asked to stop (core.interrupt.keep_what_holds: Ctrl-C, SIGTERM, a time limit).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from lyapcert.checks.gravity_enclosure import enclose_gravity_constant
from lyapcert.checks.inertia_enclosure import enclose_inertia_extreme
from lyapcert.core import interrupt
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances
from lyapcert.models.chain_recursion import NotARevoluteChain, revolute_chain

__all__ = ["ConstantBracket", "MEANINGS", "arm_constants", "constant_units", "gamma_bracket", "INERTIA_COVER"]

#: the cell bound of the inertia covers: an arm's M(q) is a trigonometric polynomial of its revolute coordinates,
#: and the vertex bound (certify.trig_eigen_cover) keeps its light directions apart from its heavy ones; "auto"
#: takes it where it pays (eigen_cover.VERTEX_MAX_COORDINATES)
INERTIA_COVER = "auto"


@dataclass(frozen=True)
class ConstantBracket:
    name: str
    meaning: str
    lower: float | None  # None: that end was not reached (asked to stop first); the other still holds
    upper: float | None
    #: "proved" (closed to the requested gap), "inconclusive" (the bracket holds, wider: ``reason`` says why) or
    #: "not computed" (asked to stop before it started)
    status: str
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
    reason: str = ""  # why a bracket is open: a cell budget, a time limit, an unlocked prismatic joint, …
    units: str = ""

    @property
    def relative_width(self) -> float | None:
        if self.lower is None or self.upper is None:
            return None
        scale = max(abs(self.lower), abs(self.upper))
        return (self.upper - self.lower) / scale if scale > 0 else 0.0

    def to_dict(self) -> dict:
        return {"name": self.name, "meaning": self.meaning, "lower": self.lower, "upper": self.upper,
                "relative_width": self.relative_width, "status": self.status, "reason": self.reason,
                "units": self.units, "at": self.at, "cells": self.cells, "seconds": self.seconds,
                "periods": self.periods, "method": self.method, "chain": self.chain}


MEANINGS = {"Mm": "inf_q λmin(M(q))", "MM": "sup_q λmax(M(q))", "gamma": "sup_q ‖∂τg/∂q(q)‖₂"}


def constant_units(arm) -> dict:
    """The unit of each constant (SI): M's entries are kg·m² between revolute joints, kg between prismatic ones and
    kg·m across; ∂τg/∂q's N·m/rad, N/m and N. With both kinds the eigenvalues mix them, so they hold in SI only."""
    kinds = {arm.description.joint(j).kind == "prismatic" for j in arm.description.dof}
    if kinds == {False}:
        inertia, gravity = "kg·m²", "N·m/rad"
    elif kinds == {True}:
        inertia, gravity = "kg", "N/m"
    else:
        inertia, gravity = "SI (mixed: kg·m², kg, kg·m)", "SI (mixed: N·m/rad, N/m, N)"
    return {"Mm": inertia, "MM": inertia, "gamma": gravity}


def _enclose(arm, highest, gap, tolerances, progress):
    started = time.perf_counter()
    enclosure = enclose_inertia_extreme(arm, highest, relative_gap=gap, tolerances=tolerances, progress=progress,
                                        method=INERTIA_COVER)
    return enclosure, time.perf_counter() - started


def _open_reason(status: str, stopped_by: str, tolerances: Tolerances, not_a_chain: str | None = None) -> str:
    """Why a bracket is wider than the gap, in the user's terms: a stop request is said as it is, a cover's budget
    with its figure, and an unlocked prismatic joint (which the joint-by-joint certificate does not take, so
    ``not_a_chain`` says why) by name."""
    if status == "proved":
        return ""
    text = (stopped_by or "").replace("cell budget", f"the cell budget of {tolerances.region_max_cells} cells "
                                                    "per cover (--max-cells)")
    if not_a_chain:
        return f"{not_a_chain}: the joint-by-joint certificate does not apply, and the covers ended on {text}"
    return text


def _not_a_chain(arm) -> str | None:
    """Why the joint-by-joint certificate does not take this arm (an unlocked prismatic joint, by name), or None."""
    try:
        revolute_chain(arm.description)
    except NotARevoluteChain as exc:
        return str(exc)
    return None


def _finite(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


def arm_constants(arm, *, relative_gap: float = 1e-6, tolerances: Tolerances = DEFAULT_TOLERANCES,
                  progress=None, names: tuple = ("Mm", "MM", "gamma")) -> list[ConstantBracket]:
    """Mm, MM and γ of ``arm`` (a robot_table.Arm) over its domain, each closed to ``relative_gap`` where the
    cell budget allows. Inside core.interrupt.keep_what_holds a stop request ends the work with the brackets that
    hold: the constant in progress keeps what it has, marked with the reason, and those not started are
    "not computed". ``names``: which of them, in this order."""
    say = progress or (lambda message: None)
    coordinates = [str(q) for q in arm.model.q]
    units = constant_units(arm)
    out = []

    def at(point):
        return dict(zip(coordinates, point))

    def not_started(name) -> bool:
        reason = interrupt.stop_reason()
        if reason is not None:
            out.append(ConstantBracket(name, MEANINGS[name], None, None, "not computed", {}, 0, 0.0, reason=reason,
                                       units=units[name]))
        return reason is not None

    def inertia(name, highest):
        say(f"{name} = {'sup λmax' if highest else 'inf λmin'}(M(q))")
        found, seconds = _enclose(arm, highest, relative_gap, tolerances, say)
        lower, upper = (found.attained, found.upper) if highest else (-found.upper, -found.attained)
        reason = _open_reason(found.status, found.stats.stopped_by, tolerances,
                              _not_a_chain(arm) if found.status != "proved" and found.stats.method != "chain" else None)
        out.append(ConstantBracket(name, MEANINGS[name], _finite(lower), _finite(upper), found.status,
                                   at(found.argmax), found.stats.cells, seconds, found.stats.periods,
                                   found.stats.method, found.stats.chain, reason, units[name]))

    for name in names:
        if not_started(name):
            continue
        if name == "gamma":
            out.append(gamma_bracket(arm, relative_gap=relative_gap, tolerances=tolerances, progress=say))
        else:
            inertia(name, name == "MM")
        done = out[-1]
        say(f"{name} ∈ {'(−∞' if done.lower is None else f'[{done.lower:.10g}'}, "
            f"{'+∞)' if done.upper is None else f'{done.upper:.10g}]'} {done.units}: {done.status} ({done.seconds:.1f} s)")
    return out


def gamma_bracket(arm, *, relative_gap: float = 1e-6, tolerances: Tolerances = DEFAULT_TOLERANCES,
                  progress=None) -> ConstantBracket:
    """γ = sup_q ‖∂τg/∂q(q)‖₂ over ``arm.domain`` (the one place γ is computed for an arm: ``lyapcert arm`` and
    its templates, over the domain or over every joint's full circle)."""
    say = progress or (lambda message: None)
    say("γ = sup ‖∂τg/∂q‖₂")
    # the Hessian of the potential: symmetric, so ‖·‖₂ = max |λ|
    norm = enclose_gravity_constant(arm, relative_gap=relative_gap, tolerances=tolerances, progress=say)
    # a cover's budget is said in the user's terms (with its figure and flag); the certificate's reasons as they are
    reason = _open_reason(norm.status, norm.reason, tolerances)
    return ConstantBracket("gamma", MEANINGS["gamma"], norm.lower, _finite(norm.upper), norm.status,
                           dict(zip([str(q) for q in arm.model.q], norm.argmax)), norm.cells, norm.seconds,
                           norm.periods, norm.method, norm.evidence if norm.method == "chain" else None,
                           reason=reason, units=constant_units(arm)["gamma"])
