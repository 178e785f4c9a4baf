"""Gain synthesis for Theorem 2 set-point control of a rigid arm (paper 003, Sec. 4.1).

Kp from an LMI: λmin(Kp) ≥ γ̄ + margin (R4, with γ̄ the certified upper bound
of γ) and Kp + ∂τg/∂q(q_v) ⪰ εI at every vertex (R5), minimising λmax(Kp) or
trace(Kp); the -exact objectives impose R5 alone, the exact condition. λ and k (free in the theorem) are chosen on a log grid to maximise
the decay rate of the linearisation at the target.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import sympy

from lyapcert.exact.eigen import spectral_norm_bracket
from lyapcert.core.errors import InputError
from lyapcert.core.gainfile import exact_number, format_number
from lyapcert.certify.lmi import AffineMatrix, LmiProblem, solve_lmi
from lyapcert.models.mechanics import PLANAR_TWO_LINK_PLANTS, planar_two_link
from lyapcert.papers.passivity.rigid import setpoint_objects
from lyapcert.exact.rational import positive_definite_certificate
from lyapcert.engine.synthesis import Synthesis, SynthesisFailed
from lyapcert.certify.vertex import reduce_to_vertices

__all__ = ["RIGID_SYNTHESIS", "search_rigid"]


def _nice(value: Fraction, digits: int, up: bool | None, scale: Fraction | None = None) -> Fraction:
    """value on a decimal grid of ``digits`` significant digits of ``scale`` (default: of value):
    rounded up (``up`` True), down (False) or to the nearest grid point (None)."""
    scale = abs(scale if scale is not None else value)
    if scale == 0:
        return value
    step = Fraction(10) ** (math.floor(math.log10(float(scale))) - digits + 1)
    scaled = value / step
    rounded = math.ceil(scaled) if up else (math.floor(scaled) if up is False else round(scaled))
    return rounded * step


def search_rigid(proof, base: dict, objective: str, options: dict, tolerances, progress, grid):
    model = planar_two_link()
    plant = base.get("model", {}).get("plant", "nominal")
    if plant not in PLANAR_TWO_LINK_PLANTS:
        raise InputError(f"model.plant: expected one of {', '.join(PLANAR_TWO_LINK_PLANTS)}, found {plant!r}")
    parameters = dict(PLANAR_TWO_LINK_PLANTS[plant])
    parameters.update({k: v for k, v in base.get("model", {}).items() if k != "plant"})
    instance = model.with_values({k: exact_number(v, f"model.{k}") for k, v in parameters.items()})
    margin = exact_number(options["margin"], "--option margin")
    epsilon = exact_number(options["epsilon"], "--option epsilon")
    if margin <= 0 or epsilon <= 0:
        raise InputError("--option margin and epsilon must be positive")
    features = (sympy.sin(model.q[0]), sympy.sin(model.q[0] + model.q[1]))
    reduction = reduce_to_vertices(instance.gravity_jacobian, model.q, features)
    gamma_upper = max(spectral_norm_bracket(v.matrix).upper for v in reduction.vertices)
    progress(f"certified γ ≤ {float(gamma_upper):.6g}; solving the gain LMI")
    k11, k12, k22, s = sympy.symbols("k11 k12 k22 s")
    Kp = sympy.Matrix([[k11, k12], [k12, k22]])
    if options["structure"] == "diagonal":
        Kp = sympy.diag(k11, k22)
    elif options["structure"] != "full":
        raise InputError(f"--option structure: expected 'full' or 'diagonal', found {options['structure']!r}")
    variables = (k11, k12, k22, s) if options["structure"] == "full" else (k11, k22, s)
    eye = sympy.eye(2)
    gamma_r = sympy.Rational(gamma_upper.numerator, gamma_upper.denominator)
    r4 = AffineMatrix.from_sympy("R4 with margin", Kp - (gamma_r + margin) * eye, variables)
    r5 = [AffineMatrix.from_sympy(f"R5 vertex {v.features}", Kp + v.matrix - epsilon * eye, variables)
          for v in reduction.vertices]
    top = AffineMatrix.from_sympy("λmax bound", s * eye - Kp, variables)
    # the -exact objectives drop the paper's sufficient condition R4 and keep only R5, the property it is meant to
    # ensure: smaller gains, and the set then records R4 as not met
    exact = objective.endswith("-exact")
    constraints = tuple(r5) if exact else (r4, *r5)
    cost = {"s": 1} if objective.startswith("min-gain") else {"k11": 1, "k22": 1}
    problem = LmiProblem(variables, (*constraints, top), margin=Fraction(0), objective=cost)
    solution = solve_lmi(problem, tolerances)
    if not solution.success:
        conflict = ""
        if solution.certificates and solution.certificates[0]["type"] == "lmi-infeasibility":
            labels = [b["label"] for b in solution.certificates[0]["blocks"]
                      if any(v != "0/1" for row in b["Z"] for v in row)]
            conflict = f"; an exact Farkas certificate proves infeasibility, conflicting constraints: {', '.join(labels)}"
        raise SynthesisFailed(f"gain LMI: solver status {solution.status}, exact re-check "
                              f"{'passed' if solution.exact_ok else 'failed'}{conflict}")
    values = dict(solution.values)
    names = [str(v) for v in variables if str(v) != "s"]
    for digits in range(2, 10):
        scale = max(abs(values[n]) for n in names)
        rounded = {n: _nice(values[n], digits, up=None if n == "k12" else True, scale=scale) for n in names}
        rounded["s"] = values["s"]
        if all(positive_definite_certificate(F.exact(rounded), 0)[0] for F in constraints):
            values = rounded
            break
    Kp_value = Kp.subs({sympy.Symbol(n): sympy.Rational(values[n].numerator, values[n].denominator) for n in names})
    progress("choosing λ and k for the fastest linearised decay")
    lam_s, k_s = sympy.symbols("lam_s k_s", positive=True)
    qd = [exact_number(v, "target.qd") for v in base["target"]["qd"]]
    objects = setpoint_objects(model, {k: exact_number(v, k) for k, v in parameters.items()}, qd, Kp_value, lam_s, k_s)
    loop = objects["injection"].closed_loop
    jac = loop.jacobian_at({s_: 0 for s_ in loop.states})
    jac_fn = sympy.lambdify((lam_s, k_s), jac, modules="numpy")
    best = None
    for lam in np.logspace(-2, 1, 13):
        for k in np.logspace(-1, 2, 13):
            rate = -float(np.max(np.real(np.linalg.eigvals(np.array(jac_fn(lam, k), dtype=float)))))
            if best is None or rate > best[0]:
                best = (rate, lam, k)
    rate, lam, k = best
    lam_r = _nice(Fraction(lam).limit_denominator(10**6), 2, up=False)
    k_r = _nice(Fraction(k).limit_denominator(10**6), 2, up=False)
    document = {key: value for key, value in base.items() if key != "expected"}
    document["name"] = base.get("name", f"synthesized-{objective}")
    document["description"] = (f"synthesized by lyapcert: objective {objective}, "
                                + ("R4 not imposed" if exact else f"R4 margin {margin}")
                                + f", R5 margin ε = {epsilon}, linearised decay rate {rate:.4g} 1/s")
    document["gains"] = {
        "Kp": [[format_number(Kp_value[i, j]) for j in range(2)] for i in range(2)],
        "lambda": format_number(sympy.Rational(lam_r.numerator, lam_r.denominator)),
        "k": format_number(sympy.Rational(k_r.numerator, k_r.denominator)),
    }
    document.setdefault("constants", {})["epsilon"] = format_number(epsilon)
    evidence = {"gamma_upper": float(gamma_upper), "lmi": solution.solver, "decay_rate": rate,
                "header": document["description"]}
    return document, evidence


RIGID_SYNTHESIS = Synthesis(
    objectives={
        "min-gain": "minimise λmax(Kp) subject to λmin(Kp) ≥ γ̄ + margin (R4) and Kp + ∂τg/∂q ⪰ εI (R5)",
        "min-trace": "minimise trace(Kp) subject to the same constraints",
        "min-gain-exact": "minimise λmax(Kp) subject to R5 alone (Kp + ∂τg/∂q ⪰ εI at every vertex of the exact "
                          "reduction): the property R4 is meant to ensure, without R4, so R4 is recorded as not met",
        "min-trace-exact": "minimise trace(Kp) subject to R5 alone",
    },
    default_objective="min-gain",
    search=search_rigid,
    default_base={"model": {"plant": "nominal"}, "target": {"qd": ["pi/2", 0]}, "simulation": {"q0": [0, 0]}},
    options={
        "margin": ("margin of λmin(Kp) over the certified γ (R4)", "1"),
        "epsilon": ("named margin ε of R5", "1/100"),
        "structure": ("'full' symmetric Kp or 'diagonal'", "full"),
    },
    #: the obligations a synthesized set must meet, per objective: all of them, except R4 for the -exact ones
    targets={"min-gain-exact": tuple(f"R{i}" for i in range(1, 15) if i != 4),
             "min-trace-exact": tuple(f"R{i}" for i in range(1, 15) if i != 4)},
)
