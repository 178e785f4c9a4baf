"""Gain synthesis for the elastic-joint proofs (paper 003, Secs. 4.3–4.4), single link.

* Kp: the smallest value on a decimal grid with H_SF(q) ⪰ (ε + margin)·I at both vertices
  cos q = ±1 (exact LDLᵀ), times a safety factor; for the link proof also
  Kd and λ inside its admissible interval (0, min(K/(K + Kp), 1)) (L8).
* λ and k (motor) or λ and Kd (link): a log grid, keeping the fastest decay of the
  linearisation at the target.
The document is re-verified through every obligation before it is written.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import sympy

from lyapcert.core.gainfile import exact_number
from lyapcert.exact.rational import positive_definite_certificate
from lyapcert.engine.synthesis import Synthesis, SynthesisFailed
from lyapcert.papers.passivity.elastic_feedback import LinkFeedback, motor_feedback
from lyapcert.papers.passivity.elastic_joint import ELASTIC_SINGLE_LINK, ElasticJoint, single_link

__all__ = ["MOTOR_SYNTHESIS", "LINK_SYNTHESIS", "smallest_kp"]

_DEFAULT_BASE = {"model": {}, "target": {"qd": "pi"}}


def _model_numbers(base):

    model = dict(base.get("model", {}))
    values = {k: Fraction(str(model.get(k, ELASTIC_SINGLE_LINK[k]))) for k in ("D1", "D2", "K", "mgl")}
    return values


def smallest_kp(K: Fraction, mgl: Fraction, level: Fraction) -> Fraction:
    """Smallest Kp on a 1/100 grid with [[K + mgl·c, −K], [−K, K + Kp]] ⪰ level·I for c = ±1."""
    def ok(kp):
        return all(positive_definite_certificate([[K + mgl * c, -K], [-K, K + kp]], level)[0] for c in (-1, 1))

    if not all(K + mgl * c > level for c in (-1, 1)):
        raise SynthesisFailed("K − mgl ≤ ε: no Kp makes H_SF ⪰ εI (condition (i) fails for every gain); nothing was written")
    lo, hi = Fraction(0), Fraction(1)
    while not ok(hi):
        hi *= 2
    while hi - lo > Fraction(1, 100):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return Fraction(math.ceil(hi * 100), 100)


def _decay(loop) -> float:
    eig = np.linalg.eigvals(loop.linearisation([0] * len(loop.states)))
    return float(-max(e.real for e in eig))


def _number(v: Fraction):
    return int(v) if v.denominator == 1 else f"{v.numerator}/{v.denominator}"


def _prepare(base, options):
    """The single-link instance of the base document and the Kp meeting M4 with the chosen factor."""

    m = _model_numbers(base)
    epsilon = Fraction(str(options["epsilon"]))
    factor = 1 + Fraction(str(options["kp_factor"]))
    kp = Fraction(math.ceil(smallest_kp(m["K"], m["mgl"], epsilon) * factor * 10), 10)
    qd = exact_number(base.get("target", {}).get("qd", "pi"), "target.qd")
    ej = ElasticJoint(single_link(m["D1"], m["mgl"]), sympy.Matrix([[m["D2"]]]), sympy.Matrix([[m["K"]]]),
                      sympy.Matrix([qd]))
    return ej, kp, epsilon, factor, m


def _fastest(grid, loop_of, progress, what):
    progress(f"synthesis: {what} grid for the fastest linearised decay")
    scored = [(_decay(loop_of(*point)), point) for point in grid]
    if not scored:
        raise SynthesisFailed(f"the {what} grid is empty (no admissible values); nothing was written")
    return max(scored, key=lambda item: item[0])


def _document(base, objective, gains, epsilon, description, rate):
    document = dict(base)
    document.setdefault("name", "synthesized")
    document["description"] = f"max-decay: {description}: slowest linearised decay {rate:.4g} 1/s"
    document["gains"] = {k: _number(v) for k, v in gains.items()}
    document["constants"] = {"epsilon": _number(epsilon)}
    return document, {"header": f"Synthesized by 'lyapcert synthesize {base['proof']} --objective {objective}'. "
                                f"Slowest linearised decay {rate:.4g} 1/s.", "decay": rate}


def search_motor(proof, base, objective, options, tolerances, progress, grid):

    ej, kp, epsilon, factor, _ = _prepare(base, options)
    grid = [(lam, k) for lam in (Fraction(1, 10), Fraction(1, 4), Fraction(1, 2), Fraction(1), Fraction(2))
            for k in (Fraction(1), Fraction(5), Fraction(20), Fraction(50))]
    rate, (lam, k) = _fastest(grid, lambda lam, k: motor_feedback(ej, sympy.Matrix([[kp]]), lam, k).closed_loop,
                              progress, "λ, k")
    return _document(base, objective, {"Kp": kp, "lambda": lam, "k": k}, epsilon,
                     f"Kp = {float(kp):g} ({float(factor):g} × the smallest Kp with H_SF ⪰ εI), λ = {lam}, k = {k}", rate)


def search_link(proof, base, objective, options, tolerances, progress, grid):

    ej, kp, epsilon, _, m = _prepare(base, options)
    lam_max = min(m["K"] / (m["K"] + kp), Fraction(1))
    lams = [Fraction(math.floor(lam_max * share * 1000), 1000) for share in (Fraction(1, 10), Fraction(1, 4),
                                                                            Fraction(1, 2), Fraction(3, 4))]
    grid = [(lam, kd) for lam in lams if lam > 0 for kd in (Fraction(1), Fraction(5), Fraction(20), Fraction(50))]
    rate, (lam, kd) = _fastest(grid, lambda lam, kd: LinkFeedback(ej, sympy.Matrix([[kp]]), sympy.Matrix([[kd]]),
                                                                  lam).closed_loop, progress, "λ, Kd")
    return _document(base, objective, {"Kp": kp, "Kd": kd, "lambda": lam}, epsilon,
                     f"Kp = {float(kp):g}, Kd = {kd}, λ = {lam} (admissible λ < {float(lam_max):.4g})", rate)


_OPTIONS = {"epsilon": ("named margin ε of M4 (H_SF ⪰ εI)", "1/100"),
            "kp_factor": ("Kp = (1 + kp_factor) × the smallest Kp meeting M4", "1/2")}

MOTOR_SYNTHESIS = Synthesis(
    objectives={"max-decay": "fastest decay of the linearisation at the target over a (λ, k) grid, with Kp a stated "
                             "factor above the smallest Kp for which H_SF ⪰ εI for every q (M4)"},
    default_objective="max-decay", search=search_motor, default_base=_DEFAULT_BASE, options=_OPTIONS)

LINK_SYNTHESIS = Synthesis(
    objectives={"max-decay": "fastest decay of the linearisation at the target over a (λ, Kd) grid, λ inside its "
                             "admissible interval (L8), Kp as for the motor proof (M4)"},
    default_objective="max-decay", search=search_link, default_base=_DEFAULT_BASE, options=_OPTIONS)
