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

from .rational import positive_definite_certificate
from .synthesis import Synthesis, SynthesisFailed

__all__ = ["MOTOR_SYNTHESIS", "LINK_SYNTHESIS", "smallest_kp"]

_DEFAULT_BASE = {"model": {}, "target": {"qd": "pi"}}


def _model_numbers(base):
    from .elastic_joint import ELASTIC_SINGLE_LINK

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


def search_motor(base, objective, options, tolerances, progress):
    from .elastic_joint import ElasticJoint, single_link
    from .elastic_output_feedback import motor_feedback

    m = _model_numbers(base)
    epsilon = Fraction(str(options["epsilon"]))
    factor = 1 + Fraction(str(options["kp_factor"]))
    kp = smallest_kp(m["K"], m["mgl"], epsilon) * factor
    kp = Fraction(math.ceil(kp * 10), 10)
    qd = sympy.sympify(base.get("target", {}).get("qd", "pi"))
    ej = ElasticJoint(single_link(m["D1"], m["mgl"]), sympy.Matrix([[m["D2"]]]), sympy.Matrix([[m["K"]]]), sympy.Matrix([qd]))
    best = None
    progress("synthesis: λ, k grid for the fastest linearised decay")
    for lam in (Fraction(1, 10), Fraction(1, 4), Fraction(1, 2), Fraction(1), Fraction(2)):
        for k in (Fraction(1), Fraction(5), Fraction(20), Fraction(50)):
            rate = _decay(motor_feedback(ej, sympy.Matrix([[kp]]), lam, k).closed_loop)
            if best is None or rate > best[0]:
                best = (rate, lam, k)
    rate, lam, k = best
    document = dict(base)
    document.setdefault("name", "synthesized")
    document["description"] = (f"max-decay: Kp = {float(kp):g} ({float(factor):g} × the smallest Kp with H_SF ⪰ εI), "
                               f"λ = {lam}, k = {k}: slowest linearised decay {rate:.4g} 1/s")
    document["gains"] = {"Kp": _number(kp), "lambda": _number(lam), "k": _number(k)}
    document["constants"] = {"epsilon": _number(epsilon)}
    return document, {"header": f"Synthesized by 'lyapcert synthesize {base['proof']} --objective {objective}'. "
                                f"Slowest linearised decay {rate:.4g} 1/s.", "decay": rate}


def search_link(base, objective, options, tolerances, progress):
    from .elastic_joint import ElasticJoint, single_link
    from .elastic_output_feedback import LinkFeedback

    m = _model_numbers(base)
    epsilon = Fraction(str(options["epsilon"]))
    factor = 1 + Fraction(str(options["kp_factor"]))
    kp = Fraction(math.ceil(smallest_kp(m["K"], m["mgl"], epsilon) * factor * 10), 10)
    lam_max = min(m["K"] / (m["K"] + kp), Fraction(1))
    qd = sympy.sympify(base.get("target", {}).get("qd", "pi"))
    ej = ElasticJoint(single_link(m["D1"], m["mgl"]), sympy.Matrix([[m["D2"]]]), sympy.Matrix([[m["K"]]]), sympy.Matrix([qd]))
    best = None
    progress("synthesis: λ, Kd grid for the fastest linearised decay")
    for share in (Fraction(1, 10), Fraction(1, 4), Fraction(1, 2), Fraction(3, 4)):
        lam = Fraction(math.floor(lam_max * share * 1000), 1000)
        if lam <= 0:
            continue
        for kd in (Fraction(1), Fraction(5), Fraction(20), Fraction(50)):
            loop = LinkFeedback(ej, sympy.Matrix([[kp]]), sympy.Matrix([[kd]]), lam).closed_loop
            rate = _decay(loop)
            if best is None or rate > best[0]:
                best = (rate, lam, kd)
    if best is None:
        raise SynthesisFailed("no admissible λ (L8) for these gains; nothing was written")
    rate, lam, kd = best
    document = dict(base)
    document.setdefault("name", "synthesized")
    document["description"] = (f"max-decay: Kp = {float(kp):g}, Kd = {kd}, λ = {lam} (admissible λ < {float(lam_max):.4g}): "
                               f"slowest linearised decay {rate:.4g} 1/s")
    document["gains"] = {"Kp": _number(kp), "Kd": _number(kd), "lambda": _number(lam)}
    document["constants"] = {"epsilon": _number(epsilon)}
    return document, {"header": f"Synthesized by 'lyapcert synthesize {base['proof']} --objective {objective}'. "
                                f"Slowest linearised decay {rate:.4g} 1/s.", "decay": rate}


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
