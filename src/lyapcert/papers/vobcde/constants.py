"""Model constants of paper 002 computed from the model, and the three constant
sets (O7) every scalar condition is evaluated under.

Constants are certified brackets (``RationalInterval``): exact vertex
reductions for the inertia bounds, interval branch and bound for the Coriolis
and trajectory constants. The paper's stated values are claims checked
against them, never inputs to trust.
"""

from __future__ import annotations

from fractions import Fraction

import sympy

from lyapcert.core.errors import ModelError
from lyapcert.certify import region
from lyapcert.exact.eigen import lambda_max_bracket, lambda_min_bracket
from lyapcert.exact.rational import positive_definite_certificate, to_fraction
from lyapcert.exact.rational_interval import RationalInterval
from lyapcert.core.results import Result, Verdict
from lyapcert.models.trajectory import sup_norm
from lyapcert.certify.vertex import reduce_to_vertices

__all__ = ["vertex_extremes", "trig_features", "CONSTANT_SETS", "inertia_bounds", "inertia_bound_verdict", "coriolis_constants", "trajectory_speed", "constant_sets",
           "gain_scalars", "bracket_of_enclosure"]

#: O7: 'paper' (stated Mm, Cm, Vm; MM computed), 'computed' (Cm = n²·sup|c_ijk|), 'computed-tight' (Cm = C*).
CONSTANT_SETS = ("paper", "computed", "computed-tight")


def bracket_of_enclosure(enclosure, relative: float = 1e-12) -> RationalInterval:
    """[attained value (rounded down), rigorous upper bound] of a sup enclosure."""
    lower = Fraction(enclosure.attained) - Fraction(abs(enclosure.attained) * relative + 1e-300)
    return RationalInterval(min(lower, Fraction(enclosure.upper)), Fraction(enclosure.upper))


def vertex_extremes(matrix, q, features):
    reduction = reduce_to_vertices(matrix, q, features)
    mins = [lambda_min_bracket(v.matrix, label=f"vertex {v.features}") for v in reduction.vertices]
    maxs = [lambda_max_bracket(v.matrix, label=f"vertex {v.features}") for v in reduction.vertices]
    worst = min(range(len(mins)), key=lambda i: mins[i].lower)
    best = max(range(len(maxs)), key=lambda i: maxs[i].upper)
    return {
        "lambda_min": RationalInterval(min(b.lower for b in mins), min(b.upper for b in mins)),
        "lambda_max": RationalInterval(max(b.lower for b in maxs), max(b.upper for b in maxs)),
        "argmin": reduction.vertices[worst], "argmax": reduction.vertices[best],
        "reduction": reduction.to_dict(),
        "certificates": [b.certificates[0] for b in mins] + [b.certificates[0] for b in maxs],
    }


def trig_features(model):
    """The trig features a two-link inertia matrix is affine in (cos q2); generic fallback: none."""
    atoms = sorted(model.D.atoms(sympy.cos, sympy.sin), key=sympy.default_sort_key)
    return tuple(atoms)


def _lambda_max_2x2(M):
    return (M[0, 0] + M[1, 1]) / 2 + sympy.sqrt(((M[0, 0] - M[1, 1]) / 2) ** 2 + M[0, 1] ** 2)


def inertia_bounds(get_model, get_claimed_Mm, get_other_models=lambda ctx: {}):
    """O1: Mm = inf λmin(Mn), MM = sup λmax(Mn), literal inf ‖Mn‖; the claimed Mm against them."""

    def check(ctx) -> Result:
        model = get_model(ctx)
        q = list(model.q)
        ext = vertex_extremes(model.D, q, trig_features(model))
        box = region.Box.of({qi: (0, 2 * sympy.pi) for qi in q})
        literal = region.enclose_min(_lambda_max_2x2(model.D), box, tolerances=ctx.tolerances)
        inf_norm = RationalInterval(Fraction(literal.upper), Fraction(literal.attained) * (1 + Fraction(1, 10**12)))
        claimed = to_fraction(get_claimed_Mm(ctx))
        Mm, MM = ext["lambda_min"], ext["lambda_max"]
        others = {}
        for name, other in get_other_models(ctx).items():
            o = vertex_extremes(other.D, list(other.q), trig_features(other))
            others[name] = {"Mm": o["lambda_min"].to_dict(), "MM": o["lambda_max"].to_dict()}
        value = {"Mm": Mm, "MM": MM, "inf_norm": inf_norm, "claimed_Mm": claimed}
        details = {"vertex_reduction": ext["reduction"], "literal_inf_norm": literal.to_dict(),
                   "literal_reading_holds": bool(claimed < inf_norm.lo) if claimed < inf_norm.lo or claimed > inf_norm.hi else None,
                   "other_plants": others}
        text = (f"inf λmin(Mn) ∈ {Mm}, sup λmax(Mn) ∈ {MM}, inf ‖Mn‖ ∈ {inf_norm}; "
                f"paper Mm = {float(claimed):g}")
        decided = inertia_bound_verdict(value, text, details, "ENCL (exact vertex reduction, λmin concave in cos q2)",
                                        ext["certificates"])
        if decided is not None:
            return decided
        vertex = ext["argmin"]
        holds, cert = positive_definite_certificate(vertex.matrix, claimed, label="Mn(q*) − Mm I")
        if not holds and Fraction(cert["value"]) < 0:
            return Result(Verdict.REFUTED, "ENCL + exact direction",
                          f"{text} > inf λmin(Mn): xᵀ(Mn(q*) − Mm I)x = {float(Fraction(cert['value'])):.4g} < 0 "
                          f"at q* = ({', '.join(map(str, vertex.configuration))}) — the proof's use of Mm in (47) "
                          f"and qm fails (the literal 0 < Mm < ‖Mn‖ {'holds' if claimed < inf_norm.lo else 'fails'})",
                          margin=Mm.hi - claimed, value=value,
                          witness={"configuration": [str(c) for c in vertex.configuration],
                                   "direction": cert["x"], "quadratic_form": cert["value"]},
                          certificates=[cert], details=details)
        return Result(Verdict.INCONCLUSIVE, "ENCL", f"{text}: bracket contains the claim", value=value, details=details)

    return check


def inertia_bound_verdict(value: dict, text: str, details: dict, proved_method: str, certificates=()):
    """The verdicts every O1 shares: Mn not uniformly positive definite, or the claimed Mm a valid lower bound of
    inf λmin(Mn); None when neither (the caller looks for a witness)."""
    Mm, claimed = value["Mm"], value["claimed_Mm"]
    if not Mm.lo > 0:
        return Result(Verdict.REFUTED if Mm.hi <= 0 else Verdict.INCONCLUSIVE, "ENCL",
                      f"Mn is not uniformly positive definite: {text}", value=value, details=details)
    if claimed <= Mm.lo:
        return Result(Verdict.PROVED, proved_method, f"{text} ≤ inf λmin: a valid lower bound", margin=Mm.lo - claimed,
                      value=value, certificates=list(certificates), details=details)
    return None


def christoffel_symbols(model):
    D, q, n = model.D, model.q, model.n
    half = sympy.Rational(1, 2)
    return {(i, j, k): sympy.simplify(half * (sympy.diff(D[k, j], q[i]) + sympy.diff(D[k, i], q[j]) - sympy.diff(D[i, j], q[k])))
            for i in range(n) for j in range(n) for k in range(n)}


def _sigma_max_2x2(A):
    frob = sum(a**2 for a in A)
    det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    return sympy.sqrt((frob + sympy.sqrt(frob**2 - 4 * det**2)) / 2)


def coriolis_constants(get_model, get_claimed_Cm):
    """O5: sup|c_ijk|, n²·sup|c_ijk| (the paper's (8) reading) and C* = sup_{q,‖x‖=1} ‖Cn(q,x)‖₂."""

    def check(ctx) -> Result:
        model = get_model(ctx)
        q, n = list(model.q), model.n
        if n != 2:
            raise ModelError("the tight Coriolis constant is implemented for n = 2 (unit circle of x)")
        box = region.Box.of({qi: (0, 2 * sympy.pi) for qi in q})
        symbols = christoffel_symbols(model)
        nonzero = {k: v for k, v in symbols.items() if v != 0}
        sups = {k: region.enclose_max(sympy.Abs(v), box, tolerances=ctx.tolerances) for k, v in nonzero.items()}
        sup_c = max((bracket_of_enclosure(e) for e in sups.values()), key=lambda b: b.hi)
        n2 = sup_c * (n * n)
        theta = sympy.Symbol("theta", real=True)
        x = (sympy.cos(theta), sympy.sin(theta))
        C = model.C.xreplace(dict(zip(model.qdot, x)))
        tight_box = region.Box.of({**{qi: (0, 2 * sympy.pi) for qi in q}, theta: (0, 2 * sympy.pi)})
        tight = region.enclose_max(_sigma_max_2x2(C), tight_box, tolerances=ctx.tolerances)
        C_star = bracket_of_enclosure(tight)
        claimed = to_fraction(get_claimed_Cm(ctx))
        value = {"sup_cijk": sup_c, "n2_sup_cijk": n2, "C_star": C_star, "claimed_Cm": claimed}
        details = {"cijk_sup": {f"c{i + 1}{j + 1}{k + 1}": e.to_dict() for (i, j, k), e in sups.items()},
                   "C_star_enclosure": tight.to_dict(),
                   "paper_reading_n2_sup": "claimed Cm equals n²·sup|c_ijk|" if n2.lo <= claimed <= n2.hi else
                   f"claimed Cm ≠ n²·sup|c_ijk| ∈ {n2}"}
        certified = tight.status == "proved" and all(e.status == "proved" for e in sups.values())
        text = f"sup|c_ijk| ∈ {sup_c}, n²·sup|c_ijk| ∈ {n2}, C* ∈ {C_star}; paper Cm = {float(claimed):g}"
        if claimed >= C_star.hi and certified:
            return Result(Verdict.PROVED, "ENCL (interval branch and bound over q and the unit circle)",
                          f"{text}: ‖Cn(q,x)‖ ≤ Cm‖x‖ holds", margin=claimed - C_star.hi, value=value, details=details)
        if claimed < C_star.lo:
            arg = tight.argmax
            return Result(Verdict.REFUTED, "ENCL (value at the witness, 50 digits)",
                          f"{text}: Property 3 fails at q = {arg[:2]}, x = (cos θ, sin θ), θ = {arg[2]:.6g}",
                          margin=claimed - C_star.lo, value=value,
                          witness={"q": arg[:2], "theta": arg[2], "norm": tight.attained}, details=details)
        return Result(Verdict.INCONCLUSIVE, "ENCL", f"{text}: undecided", value=value, details=details)

    return check


def trajectory_speed(get_trajectory, get_claimed_Vm):
    """O6: sup_{t∈[0,5]} ‖q̇d(t)‖₂ ≤ Vm, with the per-joint maxima."""

    def check(ctx) -> Result:
        trajectory = get_trajectory(ctx)
        bound = sup_norm(trajectory, 1, tolerances=ctx.tolerances)
        norm = bound["norm"]
        speed = RationalInterval(Fraction(norm["attained"]) * (1 - Fraction(1, 10**12)), Fraction(norm["upper"]))
        claimed = to_fraction(get_claimed_Vm(ctx))
        value = {"sup_qdot_d": speed, "claimed_Vm": claimed,
                 "per_joint": [c["upper"] for c in bound["components"]]}
        per_joint = ", ".join(f"|q̇d{i + 1}| ≤ {c['upper']:.6g}" for i, c in enumerate(bound["components"]))
        text = f"sup ‖q̇d‖ ∈ {speed} over t ∈ [{trajectory.start}, {trajectory.end}] ({per_joint}); Vm = {float(claimed):g}"
        if claimed >= speed.hi and bound["certified"]:
            return Result(Verdict.PROVED, "ENCL (interval arithmetic over t)", text, margin=claimed - speed.hi,
                          value=value, details=bound)
        if claimed < speed.lo:
            t_star = norm["argmax"][0]
            return Result(Verdict.REFUTED, "ENCL (value at the witness time, 50 digits)",
                          f"{text}: ‖q̇d(t)‖ = {norm['attained']:.6g} > Vm at t = {t_star:.6g} s",
                          margin=claimed - speed.lo, value=value,
                          witness={"t": t_star, "norm": norm["attained"]}, details=bound)
        return Result(Verdict.INCONCLUSIVE, "ENCL", text, value=value, details=bound)

    return check


def constant_sets(ctx, inertia_id="O1", coriolis_id="O5", speed_id="O6") -> dict:
    """O7: name -> {Mm, MM, Cm, Vm} as certified brackets."""
    inertia, coriolis, speed = (ctx.result(i).value for i in (inertia_id, coriolis_id, speed_id))
    # A computed constant is the sound end of its certified bracket: a valid bound, as the proof uses it
    # (Mm a lower bound on λmin(Mn); MM, Cm, Vm upper bounds). Exact rationals from here on.
    claimed_vm = RationalInterval.of(speed["claimed_Vm"])
    vm = RationalInterval.of(max(claimed_vm.hi, speed["sup_qdot_d"].hi))
    MM = RationalInterval.of(inertia["MM"].hi)
    paper = {"Mm": RationalInterval.of(inertia["claimed_Mm"]), "MM": MM,
             "Cm": RationalInterval.of(coriolis["claimed_Cm"]), "Vm": claimed_vm}
    computed = {"Mm": RationalInterval.of(inertia["Mm"].lo), "MM": MM,
                "Cm": RationalInterval.of(coriolis["n2_sup_cijk"].hi), "Vm": vm}
    tight = dict(computed, Cm=RationalInterval.of(coriolis["C_star"].hi))
    return {"paper": paper, "computed": computed, "computed-tight": tight}


def constant_sets_check(inertia_id="O1", coriolis_id="O5", speed_id="O6"):
    def check(ctx) -> Result:
        # every entry is the sound end of a rigorous bracket (an enclosure's upper end stays rigorous
        # even when its gap did not close), so the sets are valid bounds whatever O1, O5, O6 concluded
        sets = constant_sets(ctx, inertia_id, coriolis_id, speed_id)
        table = {name: {k: v.to_dict() for k, v in s.items()} for name, s in sets.items()}
        text = "; ".join(f"{name}: " + ", ".join(f"{k} {v}" for k, v in s.items()) for name, s in sets.items())
        return Result(Verdict.PROVED, "ENCL (brackets from O1, O5, O6)", text, value=sets, details={"sets": table})

    return check


def gain_scalars(gains) -> dict:
    """Extreme eigenvalues of the gain matrices as exact brackets (exact for diagonal gains)."""

    def lo(M):
        b = lambda_min_bracket(M)
        return RationalInterval(b.lower, b.upper)

    def hi(M):
        b = lambda_max_bracket(M)
        return RationalInterval(b.lower, b.upper)

    def exact_or(M, f, fallback):
        if M.is_diagonal():
            return RationalInterval.of(f(M.diagonal()))
        return fallback(M)

    g = gains
    return {
        "Lm": exact_or(g.L, min, lo), "Kvm": exact_or(g.Kv, min, lo), "KvM": exact_or(g.Kv, max, hi),
        "Kpm": exact_or(g.Kp, min, lo), "KpM": exact_or(g.Kp, max, hi), "phimin": exact_or(g.phi, min, lo),
        "phiM": exact_or(g.phi, max, hi), "mum": exact_or(g.mu, min, lo), "muM": exact_or(g.mu, max, hi),
        "psim": exact_or(g.psi, min, lo),
    }
