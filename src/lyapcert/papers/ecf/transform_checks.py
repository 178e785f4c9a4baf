"""Checks of the McClamroch–Wang reduction of paper 000's example (O1–O5):
every (constraint, inertia) reading is derived and compared exactly with (43)–(46)."""

from __future__ import annotations

import sympy

from lyapcert.exact.factoring import factor

from lyapcert.models.constrained import ConstrainedManipulator
from lyapcert.papers.ecf.example import CONSTRAINTS, INERTIAS, example_reduction, printed_reduced
from lyapcert.exact.identities import canonical_srepr, check_zero
from lyapcert.core.results import Result, Verdict
from lyapcert.papers.ecf.simulation import reference_range

__all__ = ["PAIRS", "reductions_match", "output_match", "constraint_jacobian", "euler_lagrange", "inertia_regions"]

PAIRS = tuple((c, i) for c in CONSTRAINTS for i in INERTIAS)


def _zero(expr, tolerances):
    return check_zero(sympy.Matrix(expr), tolerances=tolerances).status == "proved"


def reductions_match(ctx) -> Result:
    """O1: derived ẍ2 and λ against (43)–(44), for each pair; proved when at least one pair reproduces them."""
    printed = printed_reduced()
    parts, accepted, differences = {}, [], {}
    for c, i in PAIRS:
        red = example_reduction(c, i)
        sol = red.solved()
        if sol["x2ddot"] is None:
            parts[f"{c}/{i}"] = {"reproduces": False, "reason": "(4)–(5) not uniquely solvable for (ẍ2, λ)"}
            continue
        rx = (sol["x2ddot"] - printed["x2ddot"]).applyfunc(sympy.cancel)
        rl = (sol["lambda"] - printed["lambda"]).applyfunc(sympy.cancel)
        ok = _zero(rx, ctx.tolerances) and _zero(rl, ctx.tolerances)
        parts[f"{c}/{i}"] = {"reproduces": ok, "Q": str(red.Q.T.tolist()), "T": str(red.T.tolist()),
                             "Mbar": str(red.Mbar.tolist()), "Fbar": str(red.Fbar.T.tolist()),
                             "TtJt": str(red.TtJt.T.tolist()), "residual (44) ẍ2": str(rx[0]),
                             "residual (43) λ": str(rl[0])}
        if ok:
            accepted.append([c, i])
            differences[f"{c}/{i}"] = sympy.Matrix([sol["x2ddot"] - printed["x2ddot"], sol["lambda"] - printed["lambda"]])
    if accepted:
        return Result(Verdict.PROVED, "EXACT (sympy)", f"(43)–(44) reproduced exactly by {accepted} of the 6 readings",
                      value={"accepted": accepted}, details={"pairs": parts},
                      certificates=[{"type": "symbolic-identity", "label": f"{c}/{i}: derived (4)–(5) = (43)–(44)",
                                     "claim": "expression == 0", "expression": canonical_srepr(differences[f"{c}/{i}"])}
                                    for c, i in accepted])
    return Result(Verdict.REFUTED, "EXACT (sympy)", "no (constraint, inertia) reading reproduces (43)–(44)",
                  value={"accepted": []}, witness={"residuals": {k: v.get("residual (44) ẍ2") for k, v in parts.items()}},
                  details={"pairs": parts})


def accepted_pairs(ctx):
    return [tuple(p) for p in ctx.result("O1").value["accepted"]]


def output_match(ctx) -> Result:
    """O2: (42) in x against (46) for each pair."""
    printed = printed_reduced()["y"]
    parts = {}
    for c, i in PAIRS:
        residual = (example_reduction(c, i).output() - printed).applyfunc(sympy.expand)
        parts[f"{c}/{i}"] = {"matches": residual == sympy.zeros(*residual.shape), "residual": str(residual.T.tolist())}
    both = [p for p in accepted_pairs(ctx) if parts[f"{p[0]}/{p[1]}"]["matches"]]
    verdict = Verdict.PROVED if both else Verdict.REFUTED
    return Result(verdict, "EXACT (sympy)", f"(42) in x equals (46) for {[list(p) for p in both] or 'no'} reading(s) "
                  "accepted by O1", value={"accepted": [list(p) for p in both]}, details={"pairs": parts},
                  witness=None if both else {"residuals": {k: v["residual"] for k, v in parts.items()}})


def constraint_jacobian(ctx) -> Result:
    """O3: TᵀJᵀ = E1ᵀ whenever φ(Q(x)) ≡ x1 (generic Ω), and E1TᵀJᵀ nonsingular for each pair."""
    qa, qb, qad, qbd = sympy.symbols("qa qb qa_dot qb_dot", real=True)
    Omega = sympy.Function("Omega")
    generic = ConstrainedManipulator("generic φ = qa − Ω(qb)", (qa, qb), (qad, qbd), sympy.eye(2),
                                     sympy.zeros(2, 1), sympy.Matrix([qa - Omega(qb)]), sympy.symbols("ua ub"),
                                     (sympy.Symbol("lam"),))
    red = generic.reduce((1,))
    parts = {"generic Ω: TᵀJᵀ − E1ᵀ": str((red.TtJt_full - red.E1.T).applyfunc(sympy.simplify).T.tolist()),
             "generic Ω: φ(Q(x)) − x1": str(sympy.simplify(generic.phi[0].subs(dict(zip(generic.q, red.Q))) - red.x1[0]))}
    ok = sympy.simplify(red.TtJt_full - red.E1.T) == sympy.zeros(2, 1)
    for c, i in PAIRS:
        r = example_reduction(c, i)
        phi_Q = sympy.expand(r.robot.phi[0].subs(dict(zip(r.robot.q, r.Q))) - r.x1[0])
        ej = (r.E1 * r.TtJt_full).applyfunc(sympy.simplify)
        nonsingular = all(e.is_number and e != 0 for e in ej)
        parts[f"{c}/{i}"] = {"φ(Q(x)) − x1": str(phi_Q), "TᵀJᵀ": str(r.TtJt_full.T.tolist()),
                             "E1TᵀJᵀ": str(ej.tolist()), "nonsingular for every x2 (so at x2 and x̂2)": nonsingular}
        ok = ok and phi_Q == 0 and nonsingular
    return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT (sympy)",
                  "TᵀJᵀ = E1ᵀ for every Ω (chain rule, checked symbolically) and E1TᵀJᵀ = 1 for every reading"
                  if ok else "TᵀJᵀ ≠ E1ᵀ or E1TᵀJᵀ singular for some reading", details={"parts": parts})


def euler_lagrange(ctx) -> Result:
    """O4 (information): are (40)'s velocity terms the Euler–Lagrange terms of ½q̇ᵀMq̇ for the accepted inertia?"""
    parts, accepted_ok = {}, []
    accepted_inertia = {i for _, i in accepted_pairs(ctx)}
    for c, i in PAIRS:
        if c != "swap":  # the constraint does not enter (40); one robot per inertia reading suffices
            continue
        robot = example_reduction(c, i).robot
        residual, _ = robot.euler_lagrange_residual(50 * robot.q[1] ** 2, [0, robot.qdot[1] ** 3])
        ok = residual == sympy.zeros(*residual.shape)
        parts[f"inertia={i}"] = {"residual": str(residual.T.tolist()), "Euler–Lagrange": ok}
        if i in accepted_inertia:
            accepted_ok.append(ok)
    verdict = Verdict.PROVED if accepted_ok and all(accepted_ok) else Verdict.REFUTED
    return Result(verdict, "EXACT (sympy)", "for the accepted inertia reading(s) " + ", ".join(sorted(accepted_inertia))
                  + (": (40) is Euler–Lagrange with potential 50q2² and friction q̇2³" if verdict is Verdict.PROVED
                     else ": (40) is not Euler–Lagrange"), details={"readings": parts})


def inertia_regions(ctx) -> tuple[Result, Result]:
    """O5: where M(q) ≻ 0, E2M̄E2ᵀ ≻ 0 and [[M, −Jᵀ],[J, 0]] is regular, against the q2 range the reference visits."""

    lo, hi = (sympy.nsimplify(v) for v in reference_range(ctx.reference, ctx.gains["region.horizon"])["x2d"])
    m_parts, r_parts, m_ok, r_ok, witness = {}, {}, True, True, None
    for c, i in accepted_pairs(ctx):
        red = example_reduction(c, i)
        robot = red.robot
        q2 = robot.q[1]
        M22 = robot.M[1, 1]
        pd_set = sympy.solve_univariate_inequality(M22 > 0, q2, relational=False) if M22.free_symbols <= {q2} else None
        visited = sympy.Interval(lo, hi)  # q2 = x2 on the manifold for the accepted readings' Q
        x2_is_q2 = red.Q[1] == red.x2[0]
        inside = pd_set is not None and x2_is_q2 and visited.is_subset(pd_set)
        m_parts[f"{c}/{i}"] = {"M ≻ 0 for q2 in": str(pd_set), "q2 range visited by x2d on [0, horizon]": str(visited),
                               "inside": bool(inside)}
        if not inside:
            m_ok = False
            if pd_set is not None and x2_is_q2:
                bad = visited - pd_set
                witness = {"pair": [c, i], "q2": str(bad.inf if bad.inf.is_finite else bad.sup),
                           "M22 at q2": str(M22.subs(q2, bad.inf if bad.inf.is_finite else bad.sup)),
                           "t (x2d(t) = q2)": str(bad.inf)}
        reduced = sympy.simplify(red.reduced_inertia[0])
        det = factor(robot.dae_matrix().det())
        regular = det.is_number and det != 0
        positive = reduced.is_number and reduced > 0
        r_parts[f"{c}/{i}"] = {"E2M̄E2ᵀ": str(reduced), "det [[M, −Jᵀ],[J, 0]]": str(det),
                               "E2M̄E2ᵀ ≻ 0 everywhere": bool(positive), "DAE regular everywhere": bool(regular)}
        r_ok = r_ok and positive and regular
    m = Result(Verdict.PROVED if m_ok else Verdict.REFUTED, "EXACT (sympy)",
               "M(q) ≻ 0 on the visited q2 range" if m_ok else
               "M(q) is not positive definite on part of the q2 range the reference visits", witness=witness,
               details={"pairs": m_parts})
    r = Result(Verdict.PROVED if r_ok else Verdict.REFUTED, "EXACT (sympy)",
               "E2M̄E2ᵀ ≻ 0 and the DAE matrix regular for every q" if r_ok else "singular somewhere",
               details={"pairs": r_parts})
    return m, r
