"""Gain synthesis for paper 002, Sec. 3.1 (known robot, measured velocity): objective critical-damping.

The proof needs only Kp, Kv ≻ 0, so the objective is about the loop the gains make. With MM = sup_q λmax(Mn(q))
certified over the configuration torus (the proof's own nominal model), Kp = ω²·MM⁺·I and Kv = 2ω·MM⁺·I, MM⁺
being the bracket's upper end rounded up to three significant digits. Every joint's linearisation
m ë + kv ė + kp e = 0 with an inertia m ≤ MM is then at least critically damped (kv² = 4ω²MM⁺² ≥ 4 kp m), and
its slowest root is no slower than −ω/2. The driver re-verifies the set through every obligation, the
simulation O10-sim included, before writing it.
"""

from __future__ import annotations

import math
from fractions import Fraction

import sympy

from lyapcert.certify.eigen_cover import enclose_largest_eigenvalue
from lyapcert.checks.inertia_enclosure import enclose_inertia_extreme
from lyapcert.certify.region import Box
from lyapcert.core.errors import InputError
from lyapcert.core.gainfile import exact_number, parse_gain_document
from lyapcert.engine.synthesis import Synthesis, SynthesisFailed
from lyapcert.models.robot_table import MODEL_KEYS, arm_from_model_table

__all__ = ["KNOWN_ROBOT_SYNTHESIS"]


def _rounded_up(value: float, digits: int = 3) -> Fraction:
    """The smallest number of ``digits`` significant digits that is ≥ value (value > 0)."""
    scale = Fraction(10) ** (math.floor(math.log10(value)) - digits + 1)
    return math.ceil(Fraction(value) / scale) * scale


def _number(value: Fraction):
    return int(value) if value.denominator == 1 else f"{value.numerator}/{value.denominator}"


def search_known_robot(proof, base, objective, options, tolerances, progress, grid):
    omega = exact_number(options["omega"], "--option omega", "<options>")
    if not (omega.is_number and omega > 0):
        raise InputError(f"--option omega: expected a positive bandwidth in rad/s, found {options['omega']}")
    omega = Fraction(str(sympy.Rational(omega)))
    model_table = {k: v for k, v in (base.get("model") or {}).items() if k in MODEL_KEYS}
    arm = arm_from_model_table(model_table, "<synthesis base>") if model_table else None
    n = arm.model.n if arm is not None else 2
    placeholder = {**base, "gains": {"Kp": [1] * n, "Kv": [1] * n}}
    gains = parse_gain_document(placeholder, proof.schema, proof.id, "<synthesis base>")
    model = proof.build(gains, tolerances)["tracking"].model  # the proof's own nominal model, or your arm
    if arm is None:
        progress("synthesis: certifying MM = sup λmax(Mn(q)) over the configuration torus")
        box = Box.of({q: (0, 2 * sympy.pi) for q in model.q})
    else:  # your arm's configuration domain: its joint limits, or the [model.limits] table
        progress("synthesis: certifying MM = sup λmax(Mn(q)) over the arm's configuration domain")
        box = arm.domain
    if arm is None:
        enclosure = enclose_largest_eigenvalue(model.D, box, relative_gap=1e-6, tolerances=tolerances,
                                               progress=progress)
    else:
        enclosure = enclose_inertia_extreme(arm, True, relative_gap=1e-6, tolerances=tolerances, progress=progress)
    if enclosure.status != "proved":
        raise SynthesisFailed(f"MM did not close to 1e-6 (bracket [{enclosure.attained}, {enclosure.upper}]); "
                              "nothing was written")
    mm = _rounded_up(enclosure.upper)
    kp, kv = omega * omega * mm, 2 * omega * mm
    document = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    document.pop("expected", None)
    document["name"] = "synthesized"
    document["description"] = (f"critical-damping at ω = {omega} rad/s: Kp = ω²·MM⁺, Kv = 2ω·MM⁺ with "
                               f"MM⁺ = {float(mm):g} ≥ sup λmax(Mn) ∈ [{enclosure.attained:.10g}, {enclosure.upper:.10g}]")
    document["gains"] = {"Kp": [_number(kp)] * n, "Kv": [_number(kv)] * n}
    header = (f"Synthesized by 'lyapcert synthesize vobcde-known-robot --objective {objective} --option omega={omega}'.\n"
              f"MM = sup λmax(Mn(q)) certified in [{enclosure.attained:.10g}, {enclosure.upper:.10g}]; every joint's "
              "linearisation is at least critically damped for any inertia up to MM.")
    return document, {"header": header, "MM": [enclosure.attained, enclosure.upper], "MM_rounded": mm}


KNOWN_ROBOT_SYNTHESIS = Synthesis(
    objectives={"critical-damping": "Kp = ω²·MM⁺·I and Kv = 2ω·MM⁺·I with MM⁺ ≥ sup_q λmax(Mn(q)) certified: "
                                    "each joint's linearisation is at least critically damped, slowest root ≤ −ω/2"},
    default_objective="critical-damping",
    search=search_known_robot,
    default_base={},
    options={"omega": ("bandwidth ω [rad/s] of the per-joint linearisation", "2")},
)
