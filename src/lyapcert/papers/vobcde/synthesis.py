"""Gain synthesis for the VOBCDE Theorem (paper 002, Sec. 3.2).

Objective: the largest region estimate r0 (66) under the ``computed``
constants, for a gain budget (every gain entry ≤ budget). With scalar
diagonal gains the optimum is explicit and is used directly:

* L = budget·I; r̄ = √(2Kvm κ)/Cm − 2Vm with κ = Mm·l − kv is largest at
  kv = Mm·l/2;
* φ = (Mm·l − kv)/4 keeps condition 2 with margin (φM²/φmin = φ);
* r0 = √(qm/qM)·r̄ with qm/qM ≤ Mm/MM, attained when both eigenvalues of
  [[kp, μ], [μ, μ]] lie in [Mm, MM]: a small grid finds such (kp, μ);
* ψ from a grid, keeping the 1-DOF linearised loop of the proof's reading (p45)
  Hurwitz at m = Mm and m = MM, and as many of the other readings as the grid allows.

Conditions 1–2 are checked with margin in exact interval arithmetic before
the set is re-verified through every obligation.
"""

from __future__ import annotations

import math
from fractions import Fraction

import sympy

from lyapcert.core.gainfile import parse_gain_document
from lyapcert.models.robot_table import MODEL_KEYS, arm_from_model_table
from lyapcert.exact.hurwitz import hurwitz_verdict
from lyapcert.papers.vobcde.tracking import ObserverGains, ObserverTracking, one_dof_model
from lyapcert.papers.vobcde.conditions import conditions, q_bounds, radius
from lyapcert.papers.vobcde.constants import gain_scalars
from lyapcert.engine.runner import build_context, run_obligations
from lyapcert.engine.synthesis import Synthesis, SynthesisFailed

__all__ = ["VOBCDE_SYNTHESIS", "search_vobcde"]

_PLACEHOLDER = {"Kp": [2, 2], "Kv": [1, 1], "L": [100, 100], "phi": [1, 1], "mu": [1, 1], "psi": [1, 1]}


def _round_down(value: Fraction, digits: int = 3) -> Fraction:
    if value <= 0:
        return value
    step = Fraction(10) ** (math.floor(math.log10(float(value))) - digits + 1)
    return math.floor(value / step) * step


def _joints(base) -> int:
    """The base's arm: its [model] table's joint count, or the paper's 2-link arm."""
    model_table = {k: v for k, v in (base.get("model") or {}).items() if k in MODEL_KEYS}
    return arm_from_model_table(model_table, "<synthesis base>").model.n if model_table else 2


def _constants(proof, base, tolerances, progress, n):
    document = dict(base, gains={k: [v[0]] * n for k, v in _PLACEHOLDER.items()})
    gains = parse_gain_document(document, proof.schema, proof.id, "<synthesis>")
    ctx = build_context(proof, gains, tolerances=tolerances, progress=progress)
    run_obligations(ctx, {"O7"})
    return ctx.result("O7").value, ctx.result("O1").value


def _hurwitz(g: ObserverGains, m_values, reading: str) -> bool:
    reduced = ObserverTracking(one_dof_model(), g, reading)
    zeta = list(reduced.error_vector)
    A = reduced.along_loop(reduced.error_rates()).jacobian(zeta)  # the reduction's mass is the constant m
    m = reduced.Mn[0, 0]
    return all(hurwitz_verdict(A.subs(m, sympy.Rational(v.numerator, v.denominator)))["stable"] is True
               for v in m_values)


def search_vobcde(proof, base, objective, options, tolerances, progress, grid):
    budget = Fraction(str(options["budget"]))
    margin = Fraction(str(options["margin"]))
    if budget <= 0:
        raise SynthesisFailed(f"--option budget: expected a positive number, found {options['budget']}")
    progress("synthesis: certified constants (O1, O5, O6, O7)")
    n = _joints(base)
    sets, inertia = _constants(proof, base, tolerances, progress, n)
    computed = sets["computed"]
    Mm, MM = computed["Mm"].lo, computed["MM"].hi
    l = budget
    kv = _round_down(Mm * l / 2)
    phi = _round_down((Mm * l - kv) / 4)
    best = None
    for mu in (Fraction(1, 4), Fraction(1, 2), Fraction(1), Fraction(2)):
        for ratio in (Fraction(3, 2), Fraction(2), Fraction(3), Fraction(4)):
            kp = mu * ratio
            g = ObserverGains(*(sympy.diag(*[v] * n) for v in (kp, 1, 1, 1, mu, 1)))
            qb = q_bounds(g, inertia)
            score = qb["qm"].lo / qb["qM"].hi
            if best is None or score > best[0]:
                best = (score, kp, mu)
    _, kp, mu = best
    chosen = None
    # ψ is free in the conditions: keep the proof's reading (p45) Hurwitz in the 1-DOF reduction, and
    # among those prefer the ψ that keeps the most other readings Hurwitz too.
    for psi in (Fraction(1, 100), Fraction(1, 10), kp * mu, mu, Fraction(10) * mu, Fraction(100) * mu):
        values = [sympy.Rational(v.numerator, v.denominator) for v in (kp, kv, l, phi, mu, psi)]
        scalar = ObserverGains(*(sympy.Matrix([[v]]) for v in values))
        if not _hurwitz(scalar, (Mm, MM), "p45"):
            continue
        stable = sum(_hurwitz(scalar, (Mm, MM), r) for r in ("p26", "p26-Minv", "p45-paren"))
        if chosen is None or stable > chosen[0]:
            chosen = (stable, psi, ObserverGains(*(sympy.diag(*[v] * n) for v in values)))
    if chosen is None:
        raise SynthesisFailed("no ψ on the grid keeps the 1-DOF linearised loop (p45) Hurwitz; nothing was written")
    _, psi, g = chosen
    margins = conditions(computed, gain_scalars(g))
    for name in ("condition 1", "condition 2"):
        need = margin * margins[f"rhs {name[-1]}"].hi
        if margins[name].lo <= need:
            raise SynthesisFailed(
                f"{name} has no {float(margin):.0%} margin with budget {budget} under the computed constants "
                f"(Lm − RHS ∈ {margins[name]}); raise --option budget=...; nothing was written")
    region = radius(computed, gain_scalars(g), "consistent")
    if region["nonempty"] is not True:
        raise SynthesisFailed("the region (66) is empty for these gains; nothing was written")

    def vec(v):
        return [_number(v)] * n

    document = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    document.pop("expected", None)
    document.setdefault("name", "synthesized")
    document["description"] = (f"max-r0 under the computed constants, budget {budget}: conditions 1–2 with "
                               f"≥ {float(margin):.0%} margin, Q ⪰ εI, B non-empty")
    document["gains"] = {"Kp": vec(kp), "Kv": vec(kv), "L": vec(l), "phi": vec(phi), "mu": vec(mu), "psi": vec(psi)}
    header = (f"Synthesized by 'lyapcert synthesize vobcde --objective {objective}' (budget {budget}, margin {margin}).\n"
              "Conditions 1-2, Q >= eps I and a non-empty region (66) hold under the computed constants.\n"
              "The theorem is NOT claimed: the expected verdicts below record which proof steps are invalid\n"
              "(O17, O18-*, O19-*, O20-*), so these conditions do not imply the conclusion through the paper's proof.")
    return document, {"header": header, "r_bar": region["rbar"].to_dict(), "margins": {k: v.to_dict() for k, v in margins.items()}}


def _number(value: Fraction):
    return int(value) if value.denominator == 1 else f"{value.numerator}/{value.denominator}"


VOBCDE_SYNTHESIS = Synthesis(
    objectives={"max-r0": "maximise r0 = √(qm/qM)·r̄ (66) under the computed constants, every gain ≤ budget, "
                          "subject to conditions 1–2 with margin, Q ⪰ εI and r̄ > 0"},
    default_objective="max-r0",
    search=search_vobcde,
    default_base={"constants": {"Mm": 1, "Cm": "21/5", "Vm": 10}},
    options={"budget": ("largest gain entry allowed (L = budget·I)", "10000"),
             "margin": ("relative margin of conditions 1–2 under the computed constants", "1/20")},
    targets=("O14", "O26-computed", "O26-computed-tight", "O27-computed", "O27-computed-tight", "O33-p45"),
)
