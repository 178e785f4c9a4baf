"""Gain synthesis for paper 000.

* ecf-observer, objective max-decay: (G1o, G2o) on an integer grid within a budget |G| ≤ B and H from {0, base H},
  keeping the largest certified decay α* of the refined observer certificate (O16) on the base's box (W, U).
  Candidates are first filtered exactly: M(w̄, u1) must be Hurwitz (Routh) at every vertex, and condition (2)
  must hold for all X with a free P (O14-free: pointwise Routh on w ≥ 0, then the recession LMI).
* ecf-separation, objective max-delta: (Gv, Gd, Gf) on a small grid with the base's observer gains, keeping the
  largest δ of (31) as the proof's own obligations compute it (O24–O29 with O26-U and O32).
The synthesis driver re-verifies the chosen document through every obligation before writing.
"""

from __future__ import annotations

from fractions import Fraction

from lyapcert.core.gainfile import parse_gain_document
from lyapcert.engine.synthesis import Synthesis, SynthesisFailed
from lyapcert.certify.observer_lmi import max_decay_certificate, observer_certificate, pointwise_hurwitz
from lyapcert.core.results import Verdict
from lyapcert.engine.runner import build_context, verify
from lyapcert.exact.hurwitz import hurwitz_verdict
from lyapcert.papers.ecf.example import S
from lyapcert.papers.ecf.observer import condition2_matrix
from lyapcert.papers.ecf.observer_checks import refined_vertices

__all__ = ["ECF_OBSERVER_SYNTHESIS", "ECF_SEPARATION_SYNTHESIS"]


def _number(v):
    v = Fraction(v)
    return int(v) if v.denominator == 1 else f"{v.numerator}/{v.denominator}"


def _gainset(proof, document):
    return proof, parse_gain_document(document, proof.schema, proof.id, "<candidate>")


def _with_gains(base, **gains):
    document = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    document["gains"] = {**document.get("gains", {}), **{k: _number(v) for k, v in gains.items()}}
    document.pop("expected", None)
    return document


def _finished(base, description, **gains):
    """The synthesized document: the base with the chosen gains, named and described."""
    document = _with_gains(base, **gains)
    document.setdefault("name", "synthesized")
    document["description"] = description
    return document


def _observer_alpha(proof, base, g1, g2, h, tolerances):
    """The certified decay α* of one observer candidate, or None when it fails a filter or has no certificate."""
    proof, gains = _gainset(proof, _with_gains(base, G1o=g1, G2o=g2, H=h))
    ctx = build_context(proof, gains, tolerances=tolerances)
    W, U = gains["region.W"], gains["region.u1_bound"]
    vertices = refined_vertices(ctx, W, -U, U)
    if not all(hurwitz_verdict(A)["stable"] is True for _, A in vertices):
        return None
    c2 = condition2_matrix(ctx.model, ctx.g)  # condition (2) for all X (O14-free) is checkable: require it
    if not pointwise_hurwitz(c2["A_w"], S.w)["holds"] or not observer_certificate(
            [("w = 0", c2["A0"])], [c2["A1"]], tolerances=tolerances).feasible:
        return None
    _, best = max_decay_certificate(vertices, iterations=8, tolerances=tolerances)
    return best.alpha if best.feasible else None


def search_observer(proof, base, objective, options, tolerances, progress, grid):

    budget = int(options["budget"])
    h_base = Fraction(str(base.get("gains", {}).get("H", "3/20")))
    candidates = [(g1, g2, h) for g1 in range(-budget, budget + 1) for g2 in range(-budget, budget + 1)
                  for h in sorted({Fraction(0), h_base})]
    progress(f"synthesis: {len(candidates)} observer candidates (|G1o|, |G2o| ≤ {budget}, H ∈ {{0, {h_base}}})")
    alphas = grid.map(_observer_alpha, [(base, *point, tolerances) for point in candidates])
    scored = [(alpha, point) for alpha, point in zip(alphas, candidates) if alpha is not None]
    if not scored:
        raise SynthesisFailed("no observer gains in the budget admit a certificate on the base's box; nothing was written")
    alpha, (g1, g2, h) = max(scored, key=lambda item: item[0])
    document = _finished(base, f"max-decay: G1o = {g1}, G2o = {g2}, H = {h}: certified decay α* ≥ {float(alpha):.4g}",
                         G1o=g1, G2o=g2, H=h)
    return document, {"header": f"Synthesized by 'lyapcert synthesize ecf-observer --objective {objective}' with "
                                f"budget {budget}: {len(scored)} of {len(candidates)} candidates certified; best α* ≥ "
                                f"{float(alpha):.4g} (refined certificate, O16).", "alpha": alpha}


_SEPARATION_NEEDED = ("O20", "O24", "O25", "O27", "O28-repair", "O29", "O26-U", "O10", "O32")


def _separation_delta(proof, base, gv, gd, gf, tolerances):
    """δ of (31) for one controller candidate as the proof's obligations compute it, or None unless every
    obligation of the δ chain is proved."""
    proof, gains = _gainset(proof, _with_gains(base, Gv=gv, Gd=gd, Gf=gf))
    report = verify(proof, gains, tolerances=tolerances, only=set(_SEPARATION_NEEDED))
    if all(report.results[k].verdict is Verdict.PROVED for k in _SEPARATION_NEEDED):
        return Fraction(report.results["O29"].value["delta"])
    return None


def search_separation(proof, base, objective, options, tolerances, progress, grid):

    candidates = [(gv, gd, gf) for gv in (4, 7, 10) for gd in (6, 12) for gf in (Fraction(1, 2), Fraction(1))]
    progress(f"synthesis: {len(candidates)} controller candidates (Gv, Gd, Gf)")
    deltas = grid.map(_separation_delta, [(base, *point, tolerances) for point in candidates])
    scored = [(delta, point) for delta, point in zip(deltas, candidates) if delta is not None]
    if not scored:
        raise SynthesisFailed("no controller gains on the grid give a certified δ chain; nothing was written")
    delta, (gv, gd, gf) = max(scored, key=lambda item: item[0])
    document = _finished(base, f"max-delta: Gv = {gv}, Gd = {gd}, Gf = {gf}: certified δ = {float(delta):.4g}",
                         Gv=gv, Gd=gd, Gf=gf)
    return document, {"header": f"Synthesized by 'lyapcert synthesize ecf-separation --objective {objective}': "
                                f"{len(scored)} of {len(candidates)} candidates certified; best δ = {float(delta):.4g}.",
                      "delta": delta}


_OBSERVER_BASE = {"reference": {"kind": "const"}, "region": {"W": 3, "u1_bound": 20}}
_SEPARATION_BASE = {"gains": {"G1o": 1, "G2o": 4}, "reference": {"kind": "const"}, "simulation": {"scope": "paper-run"}}

ECF_OBSERVER_SYNTHESIS = Synthesis(
    objectives={"max-decay": "largest certified decay α* (Sym(PM) ⪯ −α*P at every vertex of w̄ ≤ W², |u1| ≤ U) over "
                             "integer (G1o, G2o) with |G| ≤ budget and H ∈ {0, base H}"},
    default_objective="max-decay", search=search_observer, default_base=_OBSERVER_BASE,
    options={"budget": ("largest |G1o|, |G2o| on the integer grid", 6)},
    targets=("O10", "O14-free", "O15", "O16", "O17"))

ECF_SEPARATION_SYNTHESIS = Synthesis(
    objectives={"max-delta": "largest certified δ of (31) over (Gv, Gd) ∈ {4, 7, 10} × {6, 12}, Gf ∈ {1/2, 1}, "
                             "with the base's observer gains and reference"},
    default_objective="max-delta", search=search_separation, default_base=_SEPARATION_BASE, options={},
    targets=("O10", "O20", "O24", "O25", "O26-U", "O27", "O28-repair", "O29", "O32", "O31-cascade", "O33"))

