"""From an arm's certified constants to gains: what each own-arm proof asks of them, and a gain file that meets it.

Every figure here is an outer end of a certified bracket (``checks.arm_constants``) rounded outwards to three
significant digits, then scaled by a stated margin; nothing comes from an estimate. The conditions are the proofs'
own (proofs/*.py, the papers' hypotheses), reduced to one number per matrix for gains and springs that are
multiples of the identity, with ∂τg/∂q ⪰ −γI by the definition of γ:

* rigid-position-feedback (R4, R5): λmin(Kp) > γ, and Kp + ∂τg/∂q ⪰ εI follows from λmin(Kp) ≥ γ + ε (Weyl).
* elastic-motor-feedback (M2–M4): K + ∂τg/∂q ≻ 0 needs λmin(K) > γ; H_SF = [[K + ∂τg/∂q, −K], [−K, K + Kp]] ⪰ εI
  holds for K = κI, Kp = pI once (κ − γ − ε)(κ + p − ε) ≥ κ² (the 2×2 matrix below it, ⊗ I, is ⪰ 0).
* elastic-link-feedback: the same, and V_OI's Hessian [[K + Kp + ∂τg/∂q, −K], [−K, K]] ⪰ εI (L5) once
  (κ + p − γ − ε)(κ − ε) ≥ κ²; P_m = blockdiag(K − λ(K + Kp), (1 − λ)D2) ⪰ εI (L8) for 0 < λ < (κ − ε)/(κ + p);
  Kd ⪰ εI (L3).
* vobcde-known-robot (O9, O10): any diagonal Kp, Kv ≻ 0; Kp = ω²·MM⁺, Kv = 2ω·MM⁺ makes each joint's linearisation
  at least critically damped for every inertia up to MM⁺ ≥ MM.
* vobcde (O1, O26, O27): the Mm you claim must lie below the certified one; its proof steps O15 and O17–O20 are
  refuted on every arm checked, whatever the gains.

The set-point proofs (rigid, elastic) are global: their γ is over every joint's full circle, whatever the arm's
limits, so their templates read γ over the full circles.
"""

from __future__ import annotations

import math
from fractions import Fraction

from lyapcert.core.errors import InputError

__all__ = ["MARGIN", "EPSILON", "OWN_ARM_PROOFS", "SETPOINT_PROOFS", "check_template", "suggestions", "template",
           "rounded_up"]

#: the stated margin of every template: a gain this much above the least the condition allows
MARGIN = Fraction(1, 2)
#: the proofs' named margin ε (their default)
EPSILON = Fraction(1, 100)
OWN_ARM_PROOFS = ("rigid-position-feedback", "elastic-motor-feedback", "elastic-link-feedback", "vobcde-known-robot",
                  "vobcde")
#: the proofs whose claims hold for every configuration: γ over every joint's full circle
SETPOINT_PROOFS = ("rigid-position-feedback", "elastic-motor-feedback", "elastic-link-feedback")


def rounded_up(value: float | Fraction, digits: int = 3) -> Fraction:
    """The least rational of ``digits`` significant decimal digits that is ≥ value (value > 0)."""
    value = Fraction(value)
    if value <= 0:
        raise ValueError(f"expected a positive value, found {value}")
    step = Fraction(10) ** (math.floor(math.log10(value)) - digits + 1)
    return math.ceil(value / step) * step


def _text(value: Fraction) -> str | int:
    return int(value) if value.denominator == 1 else f"{value.numerator}/{value.denominator}"


def _elastic(gamma: Fraction) -> tuple[Fraction, Fraction]:
    """(κ, p): springs K = κI at twice γ, and the least Kp = pI for M4, raised by the margin."""
    kappa = rounded_up(2 * gamma)
    least = kappa * kappa / (kappa - gamma - EPSILON) - kappa + EPSILON
    return kappa, rounded_up((1 + MARGIN) * least)


def suggestions(brackets: dict, *, gamma_domain: str, prismatic: tuple = ()) -> list[str]:
    """One line per own-arm proof: what it needs of the gains, in the certified figures (``brackets``: name ->
    ConstantBracket, γ over the full circles as "gamma_circle" when known; ``prismatic``: the arm's moving
    prismatic joints, which the set-point proofs refuse)."""
    gamma = brackets.get("gamma_circle") or brackets.get("gamma")
    MM = brackets.get("MM")
    Mm = brackets.get("Mm")
    g_up = None if gamma is None or gamma.upper is None else rounded_up(gamma.upper)
    where = "over every joint's full circle" if "gamma_circle" in brackets else gamma_domain
    lines = []
    if prismatic:
        lines.append(f"rigid-position-feedback, elastic-motor-feedback, elastic-link-feedback: refuse the prismatic "
                     f"joint(s) {', '.join(prismatic)} (their bounds read every joint over the full circle): lock "
                     f"them (--lock {prismatic[0]}=VALUE, or lock = {{ {prismatic[0]} = VALUE }} in [model])")
    elif g_up is None:
        lines.append("rigid-position-feedback, elastic-motor-feedback, elastic-link-feedback: need γ's upper end, "
                     "which this run did not reach")
    else:
        kappa, p = _elastic(g_up)
        lines += [
            f"rigid-position-feedback: λmin(Kp) > γ (R4) with γ ≤ {float(g_up):g} N·m/rad {where}; Kp ⪰ (γ + ε)I "
            f"gives Kp + ∂τg/∂q ⪰ εI (R5); any λ > 0, k > 0; e.g. Kp = {float(rounded_up((1 + MARGIN) * g_up + EPSILON)):g}·I",
            f"elastic-motor-feedback: λmin(K) > γ (M2), and for K = κI, Kp = pI: (κ − γ − ε)(κ + p − ε) ≥ κ² (M4, "
            f"so M3); e.g. κ = {float(kappa):g} needs p ≥ {float(kappa * kappa / (kappa - g_up - EPSILON) - kappa + EPSILON):.4g}",
            f"elastic-link-feedback: as elastic-motor-feedback, and (κ + p − γ − ε)(κ − ε) ≥ κ² (L5), "
            f"0 < λ < (κ − ε)/(κ + p) (L8), Kd ⪰ εI (L3); e.g. κ = {float(kappa):g}, p = {float(p):g}: "
            f"λ < {float((kappa - EPSILON) / (kappa + p)):.4g}",
        ]
    if MM is None or MM.upper is None:
        lines.append("vobcde-known-robot: needs MM's upper end, which this run did not reach")
    else:
        lines.append(f"vobcde-known-robot: any diagonal Kp, Kv ≻ 0 (O9); Kp = ω²·MM⁺, Kv = 2ω·MM⁺ with MM⁺ = "
                     f"{float(rounded_up(MM.upper)):g} kg·m² ≥ MM damps every joint at least critically (ω = 2: "
                     f"Kp = Kv = {float(4 * rounded_up(MM.upper)):g})")
    if Mm is None or Mm.lower is None or Mm.lower <= 0:
        lines.append("vobcde: the Mm you claim must lie below inf λmin(M), which this run did not bound from below by "
                     "a positive number" + (f" ({Mm.reason})" if Mm is not None and Mm.reason else ""))
    else:
        lines.append(f"vobcde: the Mm you claim must be ≤ {Mm.lower:.6g} kg·m² (O1); its proof steps O15 and O17–O20 "
                     "are refuted on every arm checked, whatever the gains (README, paper 002)")
    return lines


def check_template(proof_id: str) -> None:
    """Refuse a --template no gain file of which could verify as written, in one line."""
    if proof_id not in OWN_ARM_PROOFS:
        raise InputError(f"--template: expected one of the own-arm proofs {', '.join(OWN_ARM_PROOFS)}, found "
                         f"{proof_id!r}")
    if proof_id == "vobcde":
        raise InputError("--template vobcde: its proof steps O15 and O17–O20 are refuted on every arm checked, "
                         "whatever the gains, so no gain file of it verifies without a refutation; `lyapcert arm` "
                         "prints the constants it reads")


def template(proof_id: str, model_table: dict, n: int, domain, brackets: dict) -> tuple[dict, str]:
    """A gain document for ``proof_id`` on the arm ``model_table`` names (n moving joints, ``domain`` its Box), with
    gains from the certified ``brackets`` and the stated margin, and the header that says where each came from."""
    check_template(proof_id)
    qd = [_target(domain, i) for i in range(n)]
    header = [f"A gain-file template of {proof_id} for this arm, written by 'lyapcert arm --template {proof_id}'.",
              "Its gains come from the certified constants (outer ends rounded up to 3 digits)"
              + (f", {float(MARGIN):g} above the least each condition allows." if proof_id in SETPOINT_PROOFS else ".")]
    if proof_id == "vobcde-known-robot":
        MM = _upper(brackets, "MM")
        gain = _text(4 * MM)
        header.append(f"Kp = ω²·MM⁺, Kv = 2ω·MM⁺ with ω = 2 rad/s and MM⁺ = {_text(MM)} ≥ sup λmax(M) (certified): "
                      "each joint's linearisation at least critically damped.")
        document = {"proof": proof_id, "name": "template",
                    "description": f"template: critically damped joints for any inertia up to MM⁺ = {_text(MM)} kg m²",
                    "model": model_table,
                    "trajectory": {"qd": [f"{qd[i]} + sin(2*pi*t/4)/4" if qd[i] != "0" else "sin(2*pi*t/4)/4"
                                          for i in range(n)], "period": 4},
                    "gains": {"Kp": [gain] * n, "Kv": [gain] * n}}
        return document, "\n".join(header)
    gamma = _upper(brackets, "gamma_circle", "γ over every joint's full circle")
    header.append(f"γ = sup ‖∂τg/∂q‖₂ over every joint's full circle (the theorem is global) ≤ {_text(gamma)} N m/rad.")
    document = {"proof": proof_id, "name": "template", "model": dict(model_table), "target": {"qd": qd}}
    if proof_id == "rigid-position-feedback":
        kp = rounded_up((1 + MARGIN) * gamma + EPSILON)
        header.append(f"Kp = {_text(kp)}·I ≥ (1 + {_text(MARGIN)})·γ + ε: λmin(Kp) > γ (R4), Kp + ∂τg/∂q ⪰ εI (R5).")
        document["description"] = f"template: Kp = {_text(kp)} I above γ ≤ {_text(gamma)} N m/rad"
        document["gains"] = {"Kp": [_text(kp)] * n, "lambda": "1/2", "k": 3}
        return document, "\n".join(header)
    kappa, p = _elastic(gamma)
    MM = _upper(brackets, "MM")
    header.append(f"stiffness K = {_text(kappa)}·I (2γ, rounded up) and motor_inertia stand for YOUR joints' springs "
                  "and motors: replace them, and the conditions below say which Kp they need.")
    header.append(f"Kp = {_text(p)}·I: (κ − γ − ε)(κ + p − ε) ≥ κ² with κ = {_text(kappa)} (M4), raised by the margin.")
    document["model"]["stiffness"] = [_text(kappa)] * n
    if proof_id == "elastic-motor-feedback":
        document["model"]["motor_inertia"] = [_text(rounded_up(MM / 8))] * n
        document["description"] = f"template: K = {_text(kappa)} I, Kp = {_text(p)} I above γ ≤ {_text(gamma)} N m/rad"
        document["gains"] = {"Kp": [_text(p)] * n, "lambda": "1/100", "k": 30}
        return document, "\n".join(header)
    link_p = max(p, rounded_up((1 + MARGIN) * (kappa * kappa / (kappa - EPSILON) - kappa + gamma + EPSILON)))
    lam = rounded_up((kappa - EPSILON) / (kappa + link_p) / 2, 1)
    while lam >= (kappa - EPSILON) / (kappa + link_p):  # the rounding must keep λ inside its interval
        lam /= 2
    header.append(f"Kp = {_text(link_p)}·I also meets (κ + p − γ − ε)(κ − ε) ≥ κ² (L5); λ = {_text(lam)}, about half "
                  f"its bound (κ − ε)/(κ + p) (L8); Kd = Kp/4 ⪰ εI (L3).")
    document["model"]["motor_inertia"] = [_text(rounded_up(MM / 2))] * n
    document["description"] = f"template: K = {_text(kappa)} I, Kp = {_text(link_p)} I above γ ≤ {_text(gamma)} N m/rad"
    document["gains"] = {"Kp": [_text(link_p)] * n, "Kd": [_text(link_p / 4)] * n, "lambda": _text(lam)}
    return document, "\n".join(header)


def _target(domain, i: int) -> str:
    """A set-point target inside the joint's domain: 1/2 rad where it lies there, else the domain's middle."""
    lo, hi = domain.lower[i], domain.upper[i]
    if lo < Fraction(1, 2) < hi:
        return "1/2"
    middle = (lo + hi) / 2
    return str(middle)


def _upper(brackets: dict, name: str, what: str | None = None) -> Fraction:
    bracket = brackets.get(name)
    if bracket is None or bracket.upper is None:
        raise InputError(f"--template: needs the upper end of {what or name}, which this run did not reach "
                         f"({bracket.reason if bracket is not None else 'not computed'})")
    return rounded_up(bracket.upper)
