"""Gain synthesis for paper 001.

* pfp-theorem, objective max-P-margin: keep the base's environment and body; raise k_DR, k_DP where (11)
  cannot hold (O13) and lower k_IP, k_IR where A_r is not Hurwitz (O19-gains), then choose Π = (β, γ, δ, ρ)
  maximising the common margin t of P − tI ⪰ 0 and (11) (γ on a log grid, one SDP per γ; exact re-check).
  V̇ ≺ 0 is out of reach for the P of (10) whatever the gains (O18), so the targets are the obligations a
  gain set can meet: (11), P ≻ 0, A_r Hurwitz and stability relative to M.
* pfp-candidate, objective max-candidate-margin: damping and integral gains on a small grid around the base,
  keeping the largest certified t of the candidate SDP (O23) on a coarse (γ_R, γ_P) grid.
The driver re-verifies every obligation of the proof before writing.
"""

from __future__ import annotations

from dataclasses import replace
from fractions import Fraction
import sympy

from lyapcert.core.gainfile import parse_gain_document
from lyapcert.engine.synthesis import Synthesis, SynthesisFailed
from lyapcert.certify.lmi import AffineMatrix, LmiProblem, solve_lmi
from lyapcert.papers.pfp.local_lmi import BETA, DELTA, RHO, condition11_blocks, gamma_grid
from lyapcert.papers.pfp.lyapunov import printed_params, sym_P
from lyapcert.papers.pfp.negativity import candidate_quick, exact_hurwitz
from lyapcert.papers.pfp.positivity import satisfiability

__all__ = ["PFP_THEOREM_SYNTHESIS", "PFP_CANDIDATE_SYNTHESIS"]

_GB = {"k_DR": 12, "k_DP": 40, "k_PR": 8, "k_PP": 100, "k_FR": 1, "k_FP": 1, "k_IR": "1/2", "k_IP": 1}


def _number(v):
    v = Fraction(v)
    return int(v) if v.denominator == 1 else f"{v.numerator}/{v.denominator}"


def _document(base, gains=None, constants=None):
    document = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    if gains:
        document["gains"] = {**document.get("gains", {}), **{k: _number(v) for k, v in gains.items()}}
    if constants:
        document["constants"] = {k: _number(v) for k, v in constants.items()}
    document.pop("expected", None)
    return document


def _loop(proof, document, tolerances):
    gains = parse_gain_document(document, proof.schema, proof.id, "<candidate>")
    return proof.build(gains, tolerances)["loop"], gains


def search_theorem(proof, base, objective, options, tolerances, progress, grid):

    loop, _ = _loop(proof, _document(base), tolerances)
    g, lam = loop.gains, loop.body.lambda_max
    options_tried, scored = [], []
    for scale in (Fraction(1), Fraction(1, 2), Fraction(1, 4), Fraction(1, 8)):
        k_IR, k_IP = g.k_IR * scale, g.k_IP * scale
        k_I = max(k_IR, k_IP)
        # (11) needs k_DR > 2λ_M·k_I/k_FP and k_DP > λ_M·k_I/k_FR; keep a factor 3/2 of room
        changes = {"k_IR": k_IR, "k_IP": k_IP, "k_DR": max(g.k_DR, 3 * lam * k_I / g.k_FP),
                   "k_DP": max(g.k_DP, Fraction(3, 2) * lam * k_I / g.k_FR)}
        lp = replace(loop, gains=g.replace(**changes))
        hv = exact_hurwitz(lp)
        options_tried.append({"K_I scale": str(scale), "max Re eig A_r": hv["max_real_part"]})
        if satisfiability(lam, lp.gains)["satisfiable"] and hv["stable"]:
            scored.append((hv["max_real_part"], scale, changes, lp))
    if not scored:
        raise SynthesisFailed("no K_I scaling gave (11) satisfiable and A_r Hurwitz; nothing was written")
    _, _, changes, loop = min(scored, key=lambda c: c[0])
    changes = {k: v for k, v in changes.items() if getattr(g, k) != v}
    progress(f"synthesis: gains {({k: str(v) for k, v in changes.items()}) or 'unchanged'}; searching Π")
    best = None
    for gamma in gamma_grid(int(options["gamma_points"])):
        P = sym_P(loop, printed_params(BETA, sympy.Rational(gamma.numerator, gamma.denominator), DELTA, RHO))
        blocks = (AffineMatrix.from_sympy("P", P, (BETA, DELTA, RHO)),) + tuple(
            AffineMatrix.from_sympy(label, M, (BETA, DELTA, RHO)) for label, M in condition11_blocks(loop))
        problem = LmiProblem(("beta", "delta", "rho"), blocks, None,
                             bounds={n: (Fraction(1, 10**6), None) for n in ("beta", "delta", "rho")})
        solution = solve_lmi(problem, tolerances)
        if solution.exact_ok and solution.margin > 0 and (best is None or solution.margin > best[1].margin):
            best = (gamma, solution)
    if best is None:
        raise SynthesisFailed("no Π with P ≻ 0 and (11) on the γ grid; nothing was written")
    gamma, solution = best
    constants = {"beta": solution.values["beta"], "gamma": gamma, "delta": solution.values["delta"],
                 "rho": solution.values["rho"]}
    document = _document(base, {k: v for k, v in changes.items()}, constants)
    document["name"] = "synthesized"
    document["description"] = (f"max-P-margin: common margin t = {float(solution.margin):.4g} of P − tI ⪰ 0 and (11) "
                               f"at γ = {float(gamma):.4g}")
    return document, {"header": f"Synthesized by 'lyapcert synthesize pfp-theorem' (objective {objective}): "
                                f"t = {float(solution.margin):.6g}, gains changed: "
                                f"{({k: str(v) for k, v in changes.items()}) or 'none'}",
                      "margin": solution.margin}


def search_candidate(proof, base, objective, options, tolerances, progress, grid):

    loop, _ = _loop(proof, _document(base), tolerances)
    g = loop.gains
    scored = []
    grid = [(d, i) for d in (1, 2, 4) for i in (Fraction(1, 2), 1)]
    progress(f"synthesis: {len(grid)} candidates (K_D × {{1, 2, 4}}, K_I × {{1/2, 1}})")
    for d, i in grid:
        gains = {"k_DR": g.k_DR * d, "k_DP": g.k_DP * d, "k_IR": g.k_IR * i, "k_IP": g.k_IP * i}
        lp = replace(loop, gains=g.replace(**gains))
        if not exact_hurwitz(lp)["stable"]:
            continue
        t = candidate_quick(lp, tolerances)
        if t is not None:
            scored.append((t, gains))
    if not scored:
        raise SynthesisFailed("no candidate certificate on the gain grid; nothing was written")
    t, gains = max(scored, key=lambda s: s[0])
    document = _document(base, gains)
    document["name"] = "synthesized"
    document["description"] = f"max-candidate-margin: certified t = {t:.4g} on the coarse (γ_R, γ_P) grid"
    return document, {"header": f"Synthesized by 'lyapcert synthesize pfp-candidate' (objective {objective}): "
                                f"coarse-grid t = {t:.6g}, gains {({k: str(v) for k, v in gains.items()})}"}


_BASE = {"name": "synthesized", "description": "", "environment": {"name": "E2"}, "gains": _GB,
         "scan": {"points": 0, "tilt_points": 0}}

PFP_THEOREM_SYNTHESIS = Synthesis(
    objectives={"max-P-margin": "largest common margin t of P − tI ⪰ 0 and (11) over Π (γ on a log grid), after "
                                "raising K_D until (11) is satisfiable and lowering K_I until A_r is Hurwitz"},
    default_objective="max-P-margin", search=search_theorem, default_base=_BASE,
    options={"gamma_points": ("values of γ on the log grid [1e-3, 10^1.5]", 8)},
    targets=("O6", "O9", "O11", "O12-printed", "O13", "O14", "O14-M", "O19-gains", "O21-M", "O25"))

PFP_CANDIDATE_SYNTHESIS = Synthesis(
    objectives={"max-candidate-margin": "largest certified t of the candidate SDP over K_D × {1, 2, 4} and "
                                        "K_I × {1/2, 1} around the base gains"},
    default_objective="max-candidate-margin", search=search_candidate, default_base=_BASE, options={},
    targets=("O9", "O19-gains", "O23", "O24", "O25"))
