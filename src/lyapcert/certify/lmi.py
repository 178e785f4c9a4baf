"""Linear matrix inequalities with exact rational certificates.

An LMI is stored as exact affine data, F(x) = F0 + Σ xᵢ Fᵢ with rational Fᵢ,
so the cvxpy problem and the exact re-check are built from the same source.
Solving: cvxpy + Clarabel; only the status ``optimal`` counts. The solution is
backed off from the boundary, rounded to rationals, and every inequality
F(x) ⪰ margin·I is re-checked exactly by LDLᵀ over the rationals. A result
that fails the exact re-check is at best ``holds-numerically``.
"""

from __future__ import annotations

import hashlib
import json
import time
import warnings
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import sympy

from lyapcert.core.errors import ModelError
from lyapcert.core.offline import has_solve_log, note_unrecorded, record_solve, recorded_certificates, recorded_solve
from lyapcert.exact.rational import (
    fraction_text, frobenius_inner, parse_fraction, positive_definite_certificate, to_fraction,
    verify_infeasibility_certificate,
)
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances

__all__ = ["AffineMatrix", "LmiProblem", "LmiSolution", "solve_lmi"]


@dataclass(frozen=True)
class AffineMatrix:
    """F(x) = constant + Σ coefficients[name]·x[name], symmetric rational matrices."""

    label: str
    constant: tuple  # tuple of tuples of Fraction
    coefficients: dict  # variable name -> tuple of tuples of Fraction

    @staticmethod
    def from_sympy(label: str, matrix, variables) -> "AffineMatrix":
        """Extract exact affine data from a sympy matrix affine in ``variables``.

        Raises ModelError when the matrix is not symmetric, not affine in the
        variables, or has non-rational coefficients (the premise of exactness).
        """
        matrix = sympy.Matrix(matrix)
        if matrix != matrix.T and sympy.simplify(matrix - matrix.T) != sympy.zeros(*matrix.shape):
            raise ModelError(f"LMI {label}: matrix is not symmetric")
        variables = tuple(variables)
        n, m = matrix.shape
        zero_row = (Fraction(0),) * m
        constant = [list(zero_row) for _ in range(n)]
        coefficients = {str(v): [list(zero_row) for _ in range(n)] for v in variables}
        for i in range(n):
            for j in range(m):
                entry = matrix[i, j]
                if entry == 0:
                    continue
                const, coefs = _affine_entry(label, entry, variables)
                constant[i][j] = const
                for name, value in coefs.items():
                    coefficients[name][i][j] = value
        freeze = lambda rows: tuple(tuple(row) for row in rows)  # noqa: E731
        return AffineMatrix(label, freeze(constant), {name: freeze(rows) for name, rows in coefficients.items()})

    @property
    def size(self) -> int:
        return len(self.constant)

    def exact(self, values: dict) -> list:
        n = self.size
        out = [[self.constant[i][j] for j in range(n)] for i in range(n)]
        for name, coef in self.coefficients.items():
            x = values[name]
            if x:
                for i in range(n):
                    for j in range(n):
                        out[i][j] += x * coef[i][j]
        return out

    def numeric(self, values: dict) -> np.ndarray:
        return np.array([[float(v) for v in row] for row in self.exact({k: Fraction(v) for k, v in values.items()})])

    def cvx(self, variables: dict):
        import cvxpy as cp

        expr = np.array([[float(v) for v in row] for row in self.constant])
        total = cp.Constant(expr)
        for name, coef in self.coefficients.items():
            total = total + variables[name] * np.array([[float(v) for v in row] for row in coef])
        return total


def _affine_entry(label, entry, variables):
    """One entry's exact constant and coefficients: read from its polynomial over ℚ when it has one (a fast,
    exact expansion), else by the derivative rule, which also names the reason an entry is refused."""
    if not entry.free_symbols & set(variables):
        return _fraction(entry, label), {}
    terms = _linear_terms(entry, variables)
    if terms is not None:
        return terms
    poly = None
    try:
        # a Float would be coerced to ℚ here; the derivative rule refuses it, as it must
        if not entry.has(sympy.Float):
            poly = sympy.Poly(entry, *variables, domain="QQ")
    except (sympy.PolynomialError, sympy.polys.polyerrors.CoercionFailed, sympy.GeneratorsNeeded):
        pass
    if poly is not None and poly.total_degree() <= 1:
        const, coefs = Fraction(0), {}
        for monomial, coefficient in poly.as_dict(native=True).items():
            value = Fraction(int(coefficient.numerator), int(coefficient.denominator))
            if sum(monomial) == 0:
                const = value
            else:
                coefs[str(variables[monomial.index(1)])] = value
        return const, coefs
    zero = {v: 0 for v in variables}
    coefs = {}
    for v in variables:
        d = entry.diff(v)
        if d.free_symbols & set(variables):
            raise ModelError(f"LMI {label}: not affine in {v}")
        coefs[str(v)] = _fraction(d.subs(zero), label)
    return _fraction(entry.subs(zero), label), coefs


def _linear_terms(entry, variables):
    """(constant, coefficients) of an entry whose expansion is c0 + Σ cᵢxᵢ with rational cᵢ, else None."""
    names = {v: str(v) for v in variables}
    const, coefs = Fraction(0), {}
    for term, coefficient in sympy.expand(entry).as_coefficients_dict().items():
        if not coefficient.is_Rational:
            return None
        value = Fraction(int(coefficient.p), int(coefficient.q))
        if term == 1:
            const += value
        elif term in names:
            coefs[names[term]] = coefs.get(names[term], Fraction(0)) + value
        else:
            return None
    return const, coefs


def _fraction(value, label):
    try:
        return to_fraction(value)
    except ValueError as exc:
        raise ModelError(f"LMI {label}: coefficient is not rational ({exc})") from None


@dataclass
class LmiProblem:
    """Find x with every F_j(x) ⪰ margin·I.

    ``margin`` is either a fixed rational (then ``objective`` is minimised) or
    None, in which case the common margin t is a variable and is maximised.
    ``bounds`` are exact bounds on the scalar variables (lo, hi), None = free.
    ``objective`` maps variable name -> cost coefficient (minimised).
    """

    variables: tuple
    inequalities: tuple  # AffineMatrix
    margin: Fraction | None = None
    objective: dict = field(default_factory=dict)
    bounds: dict = field(default_factory=dict)
    fixed: dict = field(default_factory=dict)  # variable name -> exact value (not solved for)


@dataclass
class LmiSolution:
    status: str  # solver status string
    success: bool  # optimal status AND exact re-check passed
    exact_ok: bool
    values: dict  # variable name -> Fraction (the rounded, re-checked point)
    margin: Fraction | None  # margin certified exactly (or claimed, if exact_ok is False)
    float_margin: float | None  # the solver's margin before back-off
    certificates: list
    failures: list  # labels of inequalities failing the exact re-check, with witnesses
    solver: dict

    @property
    def verdict_strength(self) -> str:
        if self.success:
            return "proved"
        if self.status == "optimal":
            return "holds-numerically"
        return "inconclusive"


def _round_value(x: float, tolerances: Tolerances) -> Fraction:
    return Fraction(float(x)).limit_denominator(tolerances.rational_max_denominator)


def _farkas_certificate(problem: LmiProblem, constraints, names, tolerances):
    """Turn the solver's dual ray into an exact Farkas certificate, or None.

    The dual blocks are rounded to rationals, projected exactly onto
    Σ_j ⟨A_ij, Z_j⟩ = 0, and the certificate is kept only if it re-checks.
    """
    shift = to_fraction(problem.margin)
    blocks = []
    for F, constraint in zip(problem.inequalities, constraints):
        if constraint.dual_value is None:
            return None
        Z = np.asarray(constraint.dual_value, dtype=float)
        Z = 0.5 * (Z + Z.T)
        n = F.size
        Zq = [[Fraction(float(Z[i, j])).limit_denominator(tolerances.rational_max_denominator) for j in range(n)]
              for i in range(n)]
        constant = [[F.constant[i][j] - (shift if i == j else 0) for j in range(n)] for i in range(n)]
        blocks.append({"Z": Zq, "constant": constant, "coefficients": {k: [list(r) for r in F.coefficients.get(k, ())]
                                                                       for k in names}, "label": F.label})
    # exact projection: Z_j <- Z_j + Σ_k μ_k A_kj with Gram(A) μ = -b
    m = len(names)
    if m:
        gram = sympy.Matrix(m, m, lambda a, b: sum(sympy.Rational(frobenius_inner(bl["coefficients"][names[a]],
                                                                                    bl["coefficients"][names[b]]))
                                                   for bl in blocks if bl["coefficients"][names[a]]
                                                   and bl["coefficients"][names[b]]))
        rhs = sympy.Matrix([-sum(sympy.Rational(frobenius_inner(bl["coefficients"][k], bl["Z"]))
                                 for bl in blocks if bl["coefficients"][k]) for k in names])
        if gram.det() == 0:
            return None
        mu = gram.LUsolve(rhs)
        for bl in blocks:
            for a, k in enumerate(names):
                coef = bl["coefficients"][k]
                if coef:
                    step = Fraction(int(mu[a].p), int(mu[a].q))
                    bl["Z"] = [[z + step * c for z, c in zip(zr, cr)] for zr, cr in zip(bl["Z"], coef)]
    text = lambda M: [[fraction_text(v) for v in row] for row in M]  # noqa: E731
    cert = {
        "type": "lmi-infeasibility",
        "label": "Farkas certificate of LMI infeasibility",
        "claim": "Z_j ⪰ 0, Σ_j <A_ij, Z_j> = 0 for every variable i, Σ_j <A0_j - margin·I, Z_j> < 0",
        "variables": list(names),
        "blocks": [{"label": bl["label"], "Z": text(bl["Z"]), "constant": text(bl["constant"]),
                    "coefficients": {k: text(v) if v else text([[0] * len(bl["Z"])] * len(bl["Z"]))
                                     for k, v in bl["coefficients"].items()}} for bl in blocks],
    }
    return cert if verify_infeasibility_certificate(cert) else None


def _replayed(problem: LmiProblem, recorded: list) -> LmiSolution:
    """Offline: the recorded solution whose matrices, rebuilt exactly from this problem's data, equal the
    recorded ones and re-check; or a recorded Farkas certificate for exactly this problem's data; else a
    status that is not success ("not recorded")."""
    names = [str(v) for v in problem.variables if str(v) not in problem.fixed]
    labels = {F.label for F in problem.inequalities}
    stats = {"solver": "none: replay of the recorded certificate (offline re-derivation)"}
    candidates = []
    for cert in recorded:
        if (isinstance(cert, dict) and cert.get("type") == "ldl-positive-definite" and cert.get("label") in labels
                and isinstance(cert.get("variables"), dict) and cert["variables"] not in candidates):
            candidates.append(cert["variables"])
    for variables in candidates:
        try:
            values = {k: parse_fraction(v) for k, v in variables.items()}
        except (ValueError, TypeError, ZeroDivisionError):
            continue
        if set(values) != set(names) | set(problem.fixed):
            continue
        if any(values[k] != to_fraction(v) for k, v in problem.fixed.items()):
            continue
        if any((lo is not None and values[k] < to_fraction(lo)) or (hi is not None and values[k] > to_fraction(hi))
               for k, (lo, hi) in problem.bounds.items() if k in values):
            continue
        shifts = {c.get("shift") for c in recorded if isinstance(c, dict) and c.get("variables") == variables
                  and c.get("label") in labels}
        for shift in shifts:
            try:
                margin = parse_fraction(shift)
            except (ValueError, TypeError, ZeroDivisionError):
                continue
            if problem.margin is not None and margin != to_fraction(problem.margin):
                continue
            certificates = []
            for F in problem.inequalities:
                holds, cert = positive_definite_certificate(F.exact(values), margin, label=F.label)
                cert["variables"] = {k: fraction_text(v) for k, v in values.items()}
                if not holds or cert not in recorded:
                    break
                certificates.append(cert)
            else:
                return LmiSolution("optimal", True, True, values, margin,
                                   None if problem.margin is not None else float(margin), certificates, [],
                                   {**stats, "status": "optimal"})
    if problem.margin is not None and not problem.bounds:
        shift = to_fraction(problem.margin)
        for cert in recorded:
            if isinstance(cert, dict) and cert.get("type") == "lmi-infeasibility" and _farkas_matches(problem, names, shift, cert):
                return LmiSolution("infeasible", False, False, {}, None, None, [cert], [], {**stats, "status": "infeasible"})
    note_unrecorded(", ".join(sorted(labels)))
    return LmiSolution("not recorded (offline replay)", False, False, {}, None, None, [], [],
                       {**stats, "status": "not recorded"})


def _farkas_matches(problem: LmiProblem, names: list, shift: Fraction, cert: dict) -> bool:
    """Does a recorded Farkas certificate speak of exactly this problem's data, and re-check?"""
    text = lambda M: [[fraction_text(v) for v in row] for row in M]  # noqa: E731
    blocks = cert.get("blocks")
    if cert.get("variables") != list(names) or not isinstance(blocks, list) or len(blocks) != len(problem.inequalities):
        return False
    for F, block in zip(problem.inequalities, blocks):
        n = F.size
        constant = [[F.constant[i][j] - (shift if i == j else 0) for j in range(n)] for i in range(n)]
        zero = [[Fraction(0)] * n for _ in range(n)]
        coefficients = {k: text(F.coefficients[k]) if F.coefficients.get(k) else text(zero) for k in names}
        if not isinstance(block, dict) or block.get("label") != F.label or block.get("constant") != text(constant) \
                or block.get("coefficients") != coefficients:
            return False
    try:
        return verify_infeasibility_certificate(cert)
    except (ValueError, KeyError, TypeError, ZeroDivisionError):
        return False


def fingerprint(problem: LmiProblem) -> str:
    """SHA-256 of a problem's exact data: a recorded solve is replayed only for the identical problem."""
    text = lambda v: fraction_text(to_fraction(v)) if v is not None else None  # noqa: E731
    data = {
        "variables": [str(v) for v in problem.variables],
        "inequalities": [{"label": F.label, "constant": [[fraction_text(v) for v in row] for row in F.constant],
                          "coefficients": {k: [[fraction_text(v) for v in row] for row in c]
                                           for k, c in sorted(F.coefficients.items())}} for F in problem.inequalities],
        "margin": text(problem.margin),
        "objective": {str(k): text(v) for k, v in sorted(problem.objective.items())},
        "bounds": {str(k): [text(lo), text(hi)] for k, (lo, hi) in sorted(problem.bounds.items())},
        "fixed": {str(k): text(v) for k, v in sorted(problem.fixed.items())},
    }
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def _logged(problem: LmiProblem, solution: LmiSolution, key: str) -> dict:
    """What a live solve leaves for an offline replay: its status and its rounded point, not its matrices."""
    farkas = next((c for c in solution.certificates if c.get("type") == "lmi-infeasibility"), None)
    return {"problem": key, "status": solution.status,
            "values": {k: fraction_text(v) for k, v in solution.values.items()},
            "margin": fraction_text(solution.margin) if solution.margin is not None else None,
            "float_margin": solution.float_margin,
            # the dual blocks only: the rest of a Farkas certificate is the problem's own data, rebuilt on replay
            "farkas_Z": [b["Z"] for b in farkas["blocks"]] if farkas else None}


def _replay_logged(problem: LmiProblem, entry: dict) -> LmiSolution:
    """A recorded solve of this very problem, re-checked exactly as a live solve is: only the solver's answer
    (its status and rounded point) is taken from the record; every certificate is recomputed here."""
    names = [str(v) for v in problem.variables if str(v) not in problem.fixed]
    stats = {"solver": "none: replay of the recorded solve (offline re-derivation)", "status": entry.get("status")}
    status = str(entry.get("status"))
    if status != "optimal":
        certificates = []
        if entry.get("farkas_Z") is not None and problem.margin is not None and not problem.bounds:
            farkas = _farkas_with(problem, names, to_fraction(problem.margin), entry["farkas_Z"])
            certificates = [farkas] if farkas is not None else []
        return LmiSolution(status, False, False, {}, None, None, certificates, [], stats)
    try:
        values = {k: parse_fraction(v) for k, v in (entry.get("values") or {}).items()}
        margin = parse_fraction(entry["margin"]) if problem.margin is None else to_fraction(problem.margin)
        float_margin = entry.get("float_margin")
        float_margin = None if float_margin is None else float(float_margin)
    except (ValueError, TypeError, KeyError, ZeroDivisionError):
        return LmiSolution("malformed record (offline replay)", False, False, {}, None, None, [], [], stats)
    if set(values) != set(names) | set(problem.fixed) or any(values[k] != to_fraction(v) for k, v in problem.fixed.items()):
        return LmiSolution("malformed record (offline replay)", False, False, {}, None, None, [], [], stats)
    certificates, failures = _exact_check(problem, values, margin)
    exact_ok = not failures
    return LmiSolution(status, exact_ok, exact_ok, values, margin, float_margin, certificates, failures, stats)


def _exact_check(problem: LmiProblem, values: dict, margin: Fraction) -> tuple[list, list]:
    """Every F_j(values) ⪰ margin·I decided exactly by LDLᵀ: (certificates of those that hold, witnesses of those
    that do not). A live solve and an offline replay of one both end here."""
    certificates, failures = [], []
    for F in problem.inequalities:
        holds, cert = positive_definite_certificate(F.exact(values), margin, label=F.label)
        cert["variables"] = {k: fraction_text(v) for k, v in values.items()}
        (certificates if holds else failures).append(cert)
    return certificates, failures


def _farkas_with(problem: LmiProblem, names: list, shift: Fraction, Zs) -> dict | None:
    """The Farkas certificate of this problem with recorded dual blocks, if it re-checks (else None)."""
    text = lambda M: [[fraction_text(v) for v in row] for row in M]  # noqa: E731
    if not isinstance(Zs, list) or len(Zs) != len(problem.inequalities):
        return None
    blocks = []
    for F, Z in zip(problem.inequalities, Zs):
        n = F.size
        zero = [[Fraction(0)] * n for _ in range(n)]
        constant = [[F.constant[i][j] - (shift if i == j else 0) for j in range(n)] for i in range(n)]
        blocks.append({"label": F.label, "Z": Z, "constant": text(constant),
                       "coefficients": {k: text(F.coefficients[k]) if F.coefficients.get(k) else text(zero)
                                        for k in names}})
    cert = {
        "type": "lmi-infeasibility",
        "label": "Farkas certificate of LMI infeasibility",
        "claim": "Z_j ⪰ 0, Σ_j <A_ij, Z_j> = 0 for every variable i, Σ_j <A0_j - margin·I, Z_j> < 0",
        "variables": list(names),
        "blocks": blocks,
    }
    try:
        return cert if verify_infeasibility_certificate(cert) else None
    except (ValueError, KeyError, TypeError, ZeroDivisionError):
        return None


def solve_lmi(problem: LmiProblem, tolerances: Tolerances = DEFAULT_TOLERANCES) -> LmiSolution:
    """Solve with Clarabel, round, re-check exactly. Offline (recheck), replay the recorded solve instead."""
    recorded = recorded_certificates()
    if recorded is not None:
        if not has_solve_log():  # a result saved before solves were logged
            return _replayed(problem, recorded)
        entry = recorded_solve(fingerprint(problem))
        if entry is None:
            note_unrecorded(", ".join(sorted({F.label for F in problem.inequalities})))
            return LmiSolution("not recorded (offline replay)", False, False, {}, None, None, [], [],
                               {"solver": "none (offline re-derivation)", "status": "not recorded"})
        record_solve(entry)  # kept by a logged_cache around the caller, like a live solve
        return _replay_logged(problem, entry)
    solution = _solve(problem, tolerances)
    record_solve(_logged(problem, solution, fingerprint(problem)))
    return solution


def _solve(problem: LmiProblem, tolerances: Tolerances) -> LmiSolution:
    import cvxpy as cp

    names = [str(v) for v in problem.variables if str(v) not in problem.fixed]
    x = {name: cp.Variable(name=name) for name in names}
    for name, value in problem.fixed.items():
        x[name] = cp.Constant(float(value))
    t = cp.Variable(name="margin") if problem.margin is None else None
    scale = max(
        1.0,
        max(np.abs(np.array([[float(v) for v in row] for row in F.constant])).max() for F in problem.inequalities),
    )
    constraints = []
    for F in problem.inequalities:
        n = F.size
        expr = F.cvx(x)
        expr = 0.5 * (expr + expr.T)
        shift = t if t is not None else float(problem.margin) * (1 + tolerances.lmi_backoff) + tolerances.lmi_min_relative_margin * scale
        constraints.append(expr - shift * np.eye(n) >> 0)
    for name, (lo, hi) in problem.bounds.items():
        if name in problem.fixed:
            continue
        if lo is not None:
            constraints.append(x[name] >= float(lo))
        if hi is not None:
            constraints.append(x[name] <= float(hi))
    if t is not None:
        constraints.append(t <= 1e6 * scale)  # keeps the margin problem bounded
        objective = cp.Maximize(t - sum(float(c) * x[k] for k, c in problem.objective.items()) if problem.objective else t)
    else:
        objective = cp.Minimize(sum(float(c) * x[k] for k, c in problem.objective.items()) if problem.objective else 0)
    cvx_problem = cp.Problem(objective, constraints)
    started = time.perf_counter()
    try:
        with warnings.catch_warnings():
            # "solution may be inaccurate" is reported through the status (optimal_inaccurate), never success
            warnings.simplefilter("ignore", UserWarning)
            cvx_problem.solve(solver=cp.CLARABEL)
        status = cvx_problem.status
    except cp.error.SolverError as exc:
        status = f"solver error: {exc}"
    stats = {
        "solver": "CLARABEL",
        "cvxpy": cp.__version__,
        "status": status,
        "seconds": round(time.perf_counter() - started, 6),
    }
    try:
        stats["iterations"] = cvx_problem.solver_stats.num_iters
    except Exception:  # solver_stats may be absent after a solver error
        pass
    if status != cp.OPTIMAL:
        certificates = []
        if status == cp.INFEASIBLE and t is None and not problem.bounds:
            cert = _farkas_certificate(problem, constraints, names, tolerances)
            if cert is not None:
                certificates.append(cert)
        return LmiSolution(status, False, False, {}, None, None, certificates, [], stats)
    values = {name: _round_value(x[name].value, tolerances) for name in names}
    values.update({k: to_fraction(v) for k, v in problem.fixed.items()})
    if t is not None:
        float_margin = float(t.value)
        claimed = float_margin * (1 - tolerances.lmi_backoff) if float_margin > 0 else float_margin * (1 + tolerances.lmi_backoff)
        margin = _round_value(claimed, tolerances)
    else:
        float_margin = None
        margin = to_fraction(problem.margin)
    certificates, failures = _exact_check(problem, values, margin)
    exact_ok = not failures
    stats["margin_scale"] = scale
    return LmiSolution(status, exact_ok, exact_ok, values, margin, float_margin, certificates, failures, stats)
