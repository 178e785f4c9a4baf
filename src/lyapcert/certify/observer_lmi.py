"""Quadratic observer certificates for ė = A(θ)e with A affine in θ over a box
(vertex reduction) or on a half-line (vertex plus recession direction).

Find P ≻ 0 with Sym(P A(θ_v)) ⪯ −αP − m·I at every vertex and Sym(P A1) ⪯ 0 for
every recession direction, optionally with a linear structural constraint on P.
A recession inequality whose matrix has a diagonal entry that is identically
zero in P forces that row to vanish (a PSD matrix with a zero diagonal entry has
a zero row); those linear equalities are imposed exactly before the solver sees
the problem, since no interior point exists otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

import sympy

from lyapcert.certify.lmi import AffineMatrix, LmiProblem, solve_lmi
from lyapcert.exact.rational import fraction_text, to_fraction
from lyapcert.core.tolerances import DEFAULT_TOLERANCES

__all__ = ["ObserverCertificate", "observer_certificate", "max_decay_certificate", "pointwise_hurwitz"]


def _sym(A):
    return A + A.T


@dataclass
class ObserverCertificate:
    feasible: bool
    status: str
    alpha: Fraction
    margin: Fraction
    P: list | None  # rational matrix
    equalities: list  # linear equalities imposed on P (strings)
    certificates: list = field(default_factory=list)  # exact PD certificates, or a Farkas certificate
    solver: dict = field(default_factory=dict)
    structurally_infeasible: str | None = None

    @property
    def epsilon(self) -> Fraction | None:
        """ε of Sym(PA) ⪯ −2εI: from −Sym(PA) ⪰ αP + mI and P ⪰ (1 + m)I, 2ε ≥ m + α(1 + m)."""
        if not self.feasible:
            return None
        return (self.margin + self.alpha * (1 + self.margin)) / 2

    def to_dict(self):
        return {"feasible": self.feasible, "status": self.status, "alpha": self.alpha, "margin": self.margin,
                "epsilon": self.epsilon, "P": [[fraction_text(v) for v in row] for row in self.P] if self.P else None,
                "equalities": self.equalities, "structurally_infeasible": self.structurally_infeasible,
                "solver": self.solver}


def _p_matrix(n):
    names = [f"p{i}{j}" for i in range(1, n + 1) for j in range(i, n + 1)]
    syms = {name: sympy.Symbol(name, real=True) for name in names}
    P = sympy.Matrix(n, n, lambda i, j: syms[f"p{min(i, j) + 1}{max(i, j) + 1}"])
    return P, list(syms.values())


def _recession_equalities(P, recession):
    """Linear equalities forced by Sym(P A1) ⪯ 0 (zero-diagonal rows), and the reduced blocks left to the LMI."""
    equalities = []
    blocks = []
    for A1 in recession:
        Msym = -_sym(P * A1)
        keep = []
        for i in range(Msym.rows):
            if sympy.expand(Msym[i, i]) == 0:
                equalities.extend(sympy.expand(Msym[i, j]) for j in range(Msym.cols) if sympy.expand(Msym[i, j]) != 0)
            else:
                keep.append(i)
        blocks.append((Msym, keep))
    return equalities, blocks


def observer_certificate(vertices, recession=(), *, structure=None, alpha=0, margin=Fraction(1, 10 ** 4),
                         tolerances=DEFAULT_TOLERANCES) -> ObserverCertificate:
    """``vertices``: list of (label, rational sympy matrix A_v); ``recession``: matrices A1 (half-line directions);
    ``structure(P)``: list of linear expressions in P's entries that must vanish."""
    n = vertices[0][1].rows
    P, unknowns = _p_matrix(n)
    equalities = list(structure(P)) if structure else []
    forced, _ = _recession_equalities(P, recession)
    equalities += forced
    substitution = {}
    if equalities:
        solution = sympy.solve(equalities, unknowns, dict=True)
        if not solution:
            return ObserverCertificate(False, "structurally infeasible", to_fraction(alpha), margin, None,
                                       [str(e) + " = 0" for e in equalities],
                                       structurally_infeasible="the linear equalities have no solution")
        substitution = solution[0]
    Ps = P.subs(substitution)
    free = [u for u in unknowns if u not in substitution]
    forced_text = [str(e) + " = 0" for e in equalities]
    if any(sympy.expand(Ps[i, i]) == 0 for i in range(n)):
        return ObserverCertificate(False, "structurally infeasible", to_fraction(alpha), margin, None, forced_text,
                                   structurally_infeasible=f"the equalities force a zero diagonal entry of P = {Ps.tolist()}"
                                                           ", so P ≻ 0 is impossible")
    alpha_q = to_fraction(alpha)
    alpha = sympy.Rational(alpha_q.numerator, alpha_q.denominator)
    inequalities = [AffineMatrix.from_sympy("P − I", Ps - sympy.eye(n), free)]
    for label, A in vertices:
        inequalities.append(AffineMatrix.from_sympy(f"vertex {label}", -_sym(Ps * A) - alpha * Ps, free))
    _, blocks = _recession_equalities(Ps, recession)
    for k, (Msym, keep) in enumerate(blocks):
        if keep:
            sub = Msym.extract(keep, keep).applyfunc(sympy.expand)
            inequalities.append(AffineMatrix.from_sympy(f"recession {k + 1} (non-zero rows {keep})", sub, free))
    problem = LmiProblem(tuple(free), tuple(inequalities), margin=margin)
    solution = solve_lmi(problem, tolerances)
    P_exact = None
    if solution.success:
        values = {sympy.Symbol(k, real=True): sympy.Rational(v.numerator, v.denominator)
                  for k, v in solution.values.items()}
        Pn = Ps.subs(values)
        P_exact = [[to_fraction(Pn[i, j]) for j in range(n)] for i in range(n)]
    return ObserverCertificate(solution.success, solution.status, to_fraction(alpha), margin, P_exact, forced_text,
                               solution.certificates, solution.solver)


def max_decay_certificate(vertices, recession=(), *, structure=None, iterations=14, alpha_max=None,
                          tolerances=DEFAULT_TOLERANCES):
    """Largest α (bisection) with a re-checked certificate; returns (certificate at α = 0, best certificate)."""
    base = observer_certificate(vertices, recession, structure=structure, tolerances=tolerances)
    if not base.feasible:
        return base, base
    scale = max(float(abs(e)) for _, A in vertices for e in A)
    lo, hi, best = Fraction(0), to_fraction(alpha_max if alpha_max is not None else 2 * scale + 1), base
    for _ in range(iterations):
        mid = Fraction((lo + hi) / 2).limit_denominator(10 ** 6)
        trial = observer_certificate(vertices, recession, structure=structure, alpha=mid, tolerances=tolerances)
        if trial.feasible:
            lo, best = mid, trial
        else:
            hi = mid
    return base, best


def pointwise_hurwitz(A_of_w, w, lower=0, upper=None) -> dict:
    """For a 2×2 A(w): is A Hurwitz (trace < 0, det > 0) for every w in [lower, upper] (upper None = ∞)?

    Exact: trace and det are polynomials in w; the check looks at their real roots and interval ends.
    Returns {'holds', 'witness_w', 'trace', 'det'}.
    """
    tr = sympy.expand(A_of_w.trace())
    det = sympy.expand(A_of_w.det())
    candidates = {sympy.nsimplify(lower)}
    if upper is not None:
        candidates.add(sympy.nsimplify(upper))
    for poly in (tr, det):
        if poly.free_symbols:
            for root in sympy.Poly(poly, w).real_roots():
                candidates.add(root)
    inside = sorted((c for c in candidates if c >= lower and (upper is None or c <= upper)), key=lambda c: float(c))
    probes = list(inside)
    for left, right in zip(inside[:-1], inside[1:]):
        probes.append((left + right) / 2)
    probes.append(inside[-1] + 1 if upper is None else inside[-1])
    for p in sorted(probes, key=lambda c: float(c)):
        t_val, d_val = tr.subs(w, p), det.subs(w, p)
        if not (t_val < 0 and d_val > 0):
            return {"holds": False, "witness_w": p, "trace": t_val, "det": d_val, "trace_poly": tr, "det_poly": det}
    if upper is None:
        # beyond the last root both signs are fixed; the leading terms decide the limit, already probed
        pass
    return {"holds": True, "witness_w": None, "trace_poly": tr, "det_poly": det}
