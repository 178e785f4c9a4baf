"""Paper 000's observer error as a region over its parameters (O16-region, O16-region-runs).

The error dynamics ė = M(w̄, u1, |u1|)e are linear in e (O13), so V = eᵀPe either decays on all of e-space or on
none of it: the region is not a sublevel set of V but a set of parameters. The family is the gain file's own box
scaled by s ≥ 0,

    B(s) = {w̄ ∈ [0, (sW)²], |u1| ≤ sU},    s = 0 the nominal point, s = 1 the box O16 certifies,

and the level is s* = sup{s : a P ≻ 0 of the Theorem-1 structure has Sym(PM) ≺ 0 on B(s)}, the largest box on
which a quadratic observer certificate exists. B(s) grows with s, so s* is a threshold and bisection finds it.

* The lower end s_lo is proved: at B(s_lo) an exact, re-checked P (O16's vertex LMIs, which are exact for a
  matrix affine in (w̄, u1) on each sign piece of u1).
* The upper end s_hi is proved too: at B(s_hi) an exact Farkas certificate shows that the vertex LMIs are
  infeasible. Those LMIs ask for P ⪰ I and −Sym(PM) ⪰ mI; both are homogeneous in P up to that normalisation
  (a strict certificate P, scaled up, meets them), so their infeasibility means that no P at all exists.

A trial the solver leaves undecided (neither certificate re-checks) stops the bisection; the bracket reached still
holds.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import scipy.linalg
import sympy

from lyapcert.certify.observer_lmi import observer_certificate
from lyapcert.core.results import Result, Verdict
from lyapcert.papers.ecf.example import S
from lyapcert.papers.ecf.observer import error_dynamics
from lyapcert.papers.ecf.observer_checks import _q, _structure, refined_vertices

__all__ = ["parameter_region", "parameter_region_runs", "search_scale", "ScaleBracket", "RELATIVE_WIDTH", "SCALE_CAP"]

#: the bracket's target relative width
RELATIVE_WIDTH = Fraction(1, 10 ** 6)
#: the scale beyond which the search stops looking for an upper end
SCALE_CAP = Fraction(2 ** 20)
#: bisection steps at most (far more than the width needs from any first bracket)
MAX_STEPS = 80


def _trial(ctx, scale: Fraction):
    """('certified' | 'infeasible' | 'undecided', the ObserverCertificate) for the box B(scale)."""
    W, U = Fraction(ctx.gains["region.W"]), Fraction(ctx.gains["region.u1_bound"])
    w, u = _q(scale * W), _q(scale * U)
    cert = observer_certificate(refined_vertices(ctx, w, -u, u), structure=_structure(ctx), tolerances=ctx.tolerances)
    if cert.feasible:
        return "certified", cert
    farkas = any(isinstance(c, dict) and c.get("type") == "lmi-infeasibility" for c in cert.certificates)
    return ("infeasible" if farkas else "undecided"), cert


def _between(lo: Fraction, hi: Fraction) -> Fraction:
    """A short rational strictly between lo and hi, near their midpoint."""
    mid = (lo + hi) / 2
    for denominator in (10 ** 3, 10 ** 6, 10 ** 9, 10 ** 12):
        candidate = mid.limit_denominator(denominator)
        if lo < candidate < hi and abs(candidate - mid) <= (hi - lo) / 8:
            return candidate
    return mid


@dataclass(frozen=True)
class ScaleBracket:
    """What ``search_scale`` found: lo, the largest scale found certified (None: not even s = 0), and hi, the
    smallest found infeasible (None: none up to the cap), each with its trial's evidence; every trial as
    (s, status); and why the search ended: "width", "undecided at s = …", "no upper end up to the cap s = …",
    "not certified at s = 0" or "step budget"."""

    lo: Fraction | None
    lo_evidence: object
    hi: Fraction | None
    hi_evidence: object
    steps: list
    stop: str


def search_scale(trial, *, relative_width: Fraction = RELATIVE_WIDTH, cap: Fraction = SCALE_CAP):
    """Bracket the threshold s* of a monotone decision ``trial(s) -> (status, evidence)``: a ScaleBracket."""
    steps = []

    def run(s):
        status, evidence = trial(s)
        steps.append((s, status))
        return status, evidence

    lo = hi = lo_ev = hi_ev = None
    status, ev = run(Fraction(1))
    if status == "certified":
        lo, lo_ev = Fraction(1), ev
    elif status == "infeasible":
        hi, hi_ev = Fraction(1), ev
        status, ev = run(Fraction(0))  # B(0) is the smallest box: infeasible there, infeasible everywhere
        if status == "infeasible":
            return ScaleBracket(None, None, Fraction(0), ev, steps, "not certified at s = 0")
        if status == "certified":
            lo, lo_ev = Fraction(0), ev
    # a certified end below s = 1, halving (an undecided trial is passed over: the bracket only needs decided ends)
    s = Fraction(1, 2)
    while lo is None and s >= Fraction(1, 2 ** 20):
        status, ev = run(s)
        if status == "certified":
            lo, lo_ev = s, ev
        elif status == "infeasible":
            hi, hi_ev = s, ev
        s = s / 2
    if lo is None:
        status, ev = run(Fraction(0))
        if status == "infeasible":
            return ScaleBracket(None, None, Fraction(0), ev, steps, "not certified at s = 0")
        if status != "certified":
            return ScaleBracket(None, None, hi, hi_ev, steps, "undecided at s = 0")
        lo, lo_ev = Fraction(0), ev
    # an infeasible end above, doubling
    s = 2 * max(lo, Fraction(1))
    while hi is None:
        if s > cap:
            return ScaleBracket(lo, lo_ev, None, None, steps, f"no upper end up to the cap s = {cap}")
        status, ev = run(s)
        if status == "infeasible":
            hi, hi_ev = s, ev
        elif status == "certified":
            lo, lo_ev = s, ev
        s = 2 * s
    while (hi - lo) > relative_width * hi and len(steps) < MAX_STEPS:
        # near s* the solver may decide neither way; the quarter points, farther from it, often still decide
        for point in (_between(lo, hi), _between(lo, (lo + hi) / 2), _between((lo + hi) / 2, hi)):
            status, ev = run(point)
            if status == "certified":
                lo, lo_ev = point, ev
                break
            if status == "infeasible":
                hi, hi_ev = point, ev
                break
        else:
            return ScaleBracket(lo, lo_ev, hi, hi_ev, steps,
                                f"undecided at s = {_between(lo, hi)} and at both quarter points")
    return ScaleBracket(lo, lo_ev, hi, hi_ev, steps, "width" if (hi - lo) <= relative_width * hi else "step budget")


def _float_down(x: Fraction) -> float:
    f = float(x)
    return f if Fraction(f) <= x else float(np.nextafter(f, -np.inf))


def _float_up(x: Fraction) -> float:
    f = float(x)
    return f if Fraction(f) >= x else float(np.nextafter(f, np.inf))


def parameter_region(ctx) -> Result:
    """O16-region: the bracket [s_lo, s_hi] of the largest scaled box B(s) with an observer certificate."""
    W, U = Fraction(ctx.gains["region.W"]), Fraction(ctx.gains["region.u1_bound"])
    found = search_scale(lambda s: _trial(ctx, s))
    lo, lo_cert, hi, hi_cert, stop = found.lo, found.lo_evidence, found.hi, found.hi_evidence, found.stop
    meaning = f"B(s): w̄ ≤ (s·{W})² (|ẋ2|, |v̂| ≤ s·{W}) and |u1| ≤ s·{U}"
    details = {"level_of": "s, the scale of the box " + meaning, "stop": stop,
               "trials": [{"s": str(s), "status": status} for s, status in found.steps]}
    if hi is not None:
        details["level_upper"] = _float_up(hi)
        details["witness"] = {"s": _float_up(hi), "W": _float_up(hi * W), "u1_bound": _float_up(hi * U),
                              "farkas": True}
    certificates = list(hi_cert.certificates) if hi is not None else []
    if lo is None:
        verdict = Verdict.REFUTED if stop == "not certified at s = 0" else Verdict.INCONCLUSIVE
        why = ("no P ≻ 0 of the structure has Sym(PM(0, 0)) ≺ 0 at the nominal point s = 0 (exact Farkas "
               "certificate): no box has a certificate" if verdict is Verdict.REFUTED else f"no box certified ({stop})")
        return Result(verdict, "LMI (vertex reduction, exact Farkas)", why, certificates=certificates,
                      details=details, witness=details.get("witness"))
    details["level_lower"] = _float_down(lo)
    details["P at s_lo"] = lo_cert.to_dict()["P"]
    details["box at s_lo"] = {"W": _float_down(lo * W), "u1_bound": _float_down(lo * U)}
    if hi is not None:
        details["relative_width"] = float((hi - lo) / hi)
    upper = (f"; at s = {float(hi):.10g} no certificate exists (exact Farkas certificate)" if hi is not None
             else f"; {stop}")
    return Result(Verdict.PROVED, "LMI (vertex reduction, exact re-check and exact Farkas)",
                  f"a quadratic observer certificate exists on B(s) for s ≤ {float(lo):.10g}, i.e. |ẋ2|, |v̂| ≤ "
                  f"{float(lo * W):.6g} and |u1| ≤ {float(lo * U):.6g}" + upper,
                  value={"s_lo": lo, "s_hi": hi}, certificates=list(lo_cert.certificates) + certificates,
                  details=details)  # the upper end's witness is the region's, in the details: nothing is refuted


#: runs per side, segments per run, horizon [s] and the decrease of V a converged run shows
RUNS, SEGMENTS, HORIZON, DECREASE = 12, 200, 10.0, 1e-3


def parameter_region_runs(ctx) -> Result:
    """O16-region-runs: the error dynamics under random piecewise-constant parameters, inside B(0.9·s_lo) (each
    run must converge) and inside B(3·s_hi) beyond the certified box (reported)."""
    region = ctx.result("O16-region")
    if region.verdict is not Verdict.PROVED:
        return Result(Verdict.INCONCLUSIVE, "SIM", "no certified box to run inside (O16-region)")
    lo = _exact(region.value["s_lo"])
    hi = None if region.value["s_hi"] is None else _exact(region.value["s_hi"])
    P = np.array([[float(Fraction(v)) for v in row] for row in region.details["P at s_lo"]])
    runs = _runs(ctx, P, inside=0.9 * float(lo), outside=3.0 * float(hi if hi is not None else 2 * lo))
    text = (f"{runs['converged_inside']}/{runs['runs_inside']} runs with parameters in B(0.9·s_lo) converge; "
            f"{runs['converged_outside']}/{runs['runs_outside']} in B({runs['outside_scale']:.4g}) do")
    if not runs["all_inside_converged"]:  # a floating-point run short of the decrease at its horizon is no witness
        return Result(Verdict.INCONCLUSIVE, "SIM", "a run with parameters inside the certified box has not reached "
                      f"V(T) ≤ {DECREASE}·V(0) by its horizon ({HORIZON:g} s) in floating point ({text}); a finite "
                      "horizon refutes no limit, and the box itself is certified (O16-region)",
                      details={"runs": runs, "first such run": runs["inside_failures"][0]})
    return Result(Verdict.HOLDS_NUMERICALLY, "SIM", text, details={"runs": runs})


def _exact(value) -> Fraction:
    """A recorded exact number: a Fraction, its text, or the {"float", "exact"} form a JSON result holds."""
    return Fraction(value["exact"]) if isinstance(value, dict) else Fraction(value)


def _runs(ctx, P, *, inside: float, outside: float, seed: int = 0) -> dict:
    """ė = M(w̄(t), u1(t), |u1(t)|)e, the parameters held constant on each of SEGMENTS equal pieces of [0, HORIZON],
    solved exactly on each piece (matrix exponential of the model's own M)."""
    M = error_dynamics(ctx.g, ctx.reading)["M"]
    M_of = sympy.lambdify((S.w, S.u1, S.abs_u), M, "numpy")
    W, U = float(ctx.gains["region.W"]), float(ctx.gains["region.u1_bound"])
    rng = np.random.default_rng(seed)
    dt = HORIZON / SEGMENTS

    def run(scale):
        angle = rng.uniform(0, 2 * np.pi)
        e = np.array([np.cos(angle), np.sin(angle)])
        V0 = float(e @ P @ e)
        for _ in range(SEGMENTS):
            w = rng.uniform(0, (scale * W) ** 2)
            u = rng.uniform(-scale * U, scale * U)
            e = scipy.linalg.expm(np.asarray(M_of(w, u, abs(u)), dtype=float) * dt) @ e
        V = float(e @ P @ e)
        return {"scale": scale, "e0": [float(np.cos(angle)), float(np.sin(angle))], "V_ratio": V / V0,
                "converged": bool(np.isfinite(V) and V <= DECREASE * V0)}

    inside_runs = [run(inside) for _ in range(RUNS)]
    outside_runs = [run(outside) for _ in range(RUNS)]
    return {"runs_inside": RUNS, "converged_inside": sum(r["converged"] for r in inside_runs),
            "runs_outside": RUNS, "converged_outside": sum(r["converged"] for r in outside_runs),
            "all_inside_converged": all(r["converged"] for r in inside_runs),
            "inside_failures": [r for r in inside_runs if not r["converged"]], "inside_scale": inside,
            "outside_scale": outside, "seed": seed, "horizon": HORIZON, "segments": SEGMENTS,
            "criterion": f"V(T) ≤ {DECREASE}·V(0), V = eᵀPe with the s_lo certificate"}
