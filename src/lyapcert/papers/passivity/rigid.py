"""Theorem 2 applied to set-point control of a rigid arm (paper 003, Sec. 4.1):
the model objects of one gain set, and certified a-priori radii.
"""

from __future__ import annotations

import math

import numpy as np
import sympy

from lyapcert.core.errors import InputError
from lyapcert.certify import region
from lyapcert.exact.eigen import lambda_min_bracket
from lyapcert.papers.passivity.output_injection import OutputInjection
from lyapcert.papers.passivity.setpoint import RigidSetpoint

__all__ = ["setpoint_objects", "configuration_box", "configuration_sup_norm", "gravity_bound_radius", "potential_search_radius"]


def setpoint_objects(model, parameters: dict, qd, Kp, lam, k) -> dict:
    instance = model.with_values(parameters) if parameters else model
    setpoint = RigidSetpoint(instance, sympy.Matrix(qd), sympy.Matrix(Kp))
    # in mass-matrix form: the proof's identities and the simulation never invert D(q)
    injection = OutputInjection.build(setpoint.mass_form_plant, setpoint.storage, setpoint.u_sf, lam, k,
                                      storage_momentum=setpoint.storage_momentum)
    n = instance.n

    def describe_equilibrium(x1):
        x1 = [float(v) for v in x1]
        q = [a + float(b) for a, b in zip(x1, setpoint.qd)]
        return {"x1": x1, "q": q, "state": x1 + [0.0] * n + x1,
                "meaning": "closed-loop equilibrium (x1*, x2 = 0, σ = x1*) with x1* ≠ 0"}

    return {"model": instance, "setpoint": setpoint, "injection": injection,
            "describe_equilibrium": describe_equilibrium, "parameters": parameters}


def configuration_box(q) -> region.Box:
    return region.Box.of({qi: (0, 2 * sympy.pi) for qi in q})


def configuration_sup_norm(vector, q, tolerances) -> float:
    """A rigorous upper bound on sup_q ‖vector(q)‖₂ over the configuration torus."""
    expr = sum(e**2 for e in vector)
    enclosure = region.enclose_max(expr, configuration_box(q), tolerances=tolerances)
    return math.sqrt(enclosure.upper) * (1 + 1e-12)


def gravity_bound_radius(ctx) -> float:
    """Every root of Kp x1 + τg(x1+qd) − τg(qd) has ‖x1‖ ≤ 2 sup‖τg‖ / λmin(Kp)."""
    lower = lambda_min_bracket(ctx.setpoint.Kp).lower
    if lower <= 0:
        raise InputError("Kp must be positive definite")
    return 2 * configuration_sup_norm(ctx.model.tau_g, ctx.model.q, ctx.tolerances) / float(lower) * (1 + 1e-9)


def potential_search_radius(ctx) -> float:
    """U(x) ≥ ½λ‖x‖² − osc(G) − ‖τg(qd)‖‖x‖ > 0 outside this radius (so U ≤ 0 only inside)."""
    lam = float(lambda_min_bracket(ctx.setpoint.Kp).lower)
    g_sup = math.sqrt(region.enclose_max(ctx.model.potential**2, configuration_box(ctx.model.q),
                                         tolerances=ctx.tolerances).upper)
    t = float(np.linalg.norm(np.array(ctx.setpoint.tau_g_target.evalf(30), dtype=float)))
    return (t + math.sqrt(t * t + 2 * lam * 2 * g_sup)) / lam * (1 + 1e-9)
