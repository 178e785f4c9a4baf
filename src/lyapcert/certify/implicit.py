"""Unknowns defined by a linear system M(x)·s = r(x), as q̈ is by M(q)q̈ = τ − C(q, q̇)q̇ − τg(q) − d: identities
and values along a loop, without a symbolic inverse of M.

An identity R(x, s) ≡ 0 along the loop, s the solution, is decided as follows:

1. **proved** when R ≡ 0 with s free: it then holds at the solution too;
2. where M holds no variable of x (a 1-DOF reduction's constant mass m), by eliminating s exactly: that divides by
   parameters and never inverts M(q);
3. otherwise **refuted** at a seeded dyadic point where a rigorous enclosure of R excludes 0. There, M and r are
   enclosed in 50-digit intervals, s by interval Gaussian elimination (mpmath's ``iv.lu_solve``), and R with s
   as intervals. Finding no such point, and no proof by step 1, gives **holds-numerically**, never proved.
   The probes run before step 1: a refutation is cheap, and canonicalising a long expression is not.
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from fractions import Fraction

import mpmath
import sympy

from lyapcert.certify.pointwise import outward_text, rigorous_enclosure
from lyapcert.core.errors import ModelError
from lyapcert.core.expression_reader import as_sympy
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances
from lyapcert.exact.identities import IdentityOutcome, check_zero

__all__ = ["ImplicitUnknowns", "check_zero_along", "enclose_along"]

#: the probes' coordinates are k/1024 for k in this range: exact in binary, so the enclosed point is the reported one
_PROBE_NUMERATORS = (300, 2700)


@dataclass(frozen=True)
class ImplicitUnknowns:
    unknowns: tuple  # sympy symbols s
    matrix: sympy.Matrix  # M(x), square
    rhs: sympy.Matrix  # r(x)
    variables: tuple  # the symbols of x that M may depend on (q): M free of them is a constant

    @property
    def constant(self) -> bool:
        return not (self.matrix.free_symbols & set(self.variables))

    def substituted(self, mapping: dict, variables: tuple) -> "ImplicitUnknowns":
        """The same unknowns with M and r rewritten by ``mapping`` (q = qd(t) − E, say), over new variables."""
        return ImplicitUnknowns(self.unknowns, self.matrix.xreplace(mapping), self.rhs.xreplace(mapping), variables)

    def eliminate(self, expr):
        """expr with s = M⁻¹r substituted: only for a constant M (ModelError otherwise)."""
        if not self.constant:
            raise ModelError("solving for the unknowns symbolically would need the inverse of a state-dependent M")
        solution = self.matrix.LUsolve(self.rhs).applyfunc(sympy.cancel)
        values = dict(zip(self.unknowns, solution))
        if isinstance(expr, sympy.MatrixBase):
            return expr.xreplace(values).applyfunc(sympy.cancel)
        return sympy.cancel(as_sympy(expr).xreplace(values))

    def involves(self, expr) -> bool:
        entries = list(expr) if isinstance(expr, sympy.MatrixBase) else [as_sympy(expr)]
        return any(e.has(*self.unknowns) for e in entries)

    def solve_at(self, point: dict, digits: int = 50) -> dict:
        """Interval enclosures of s at a point (symbol -> Fraction) covering every other symbol of M and r."""
        symbols = list(point)
        values = list(point.values())
        iv = mpmath.iv
        saved = iv.dps
        iv.dps = digits
        try:
            memo = {}  # the entries share most of their subexpressions

            def entry(e):
                lo, hi = rigorous_enclosure(e, symbols, values, digits, memo=memo)
                return iv.mpf([lo, hi])

            n = len(self.unknowns)
            M = iv.matrix([[entry(self.matrix[i, j]) for j in range(n)] for i in range(n)])
            r = iv.matrix([entry(self.rhs[i]) for i in range(n)])
            s = iv.lu_solve(M, r)
            return {u: s[i] for i, u in enumerate(self.unknowns)}
        finally:
            iv.dps = saved


def enclose_along(expr, implicit: ImplicitUnknowns, point: dict, digits: int = 50):
    """(lower, upper) of expr at a point (symbol -> Fraction) with the unknowns at their solution there."""
    solved = implicit.solve_at(point, digits)
    return rigorous_enclosure(expr, list(point), list(point.values()), digits, intervals=solved)


def check_zero_along(expr, implicit: ImplicitUnknowns, *, tolerances: Tolerances = DEFAULT_TOLERANCES) -> IdentityOutcome:
    """Decide R ≡ 0 along the loop, R holding the unknowns of ``implicit`` (see the module's text)."""
    if not implicit.involves(expr):
        return check_zero(expr, tolerances=tolerances)
    if implicit.constant:
        return check_zero(implicit.eliminate(expr), tolerances=tolerances)
    # the probes first: they are cheap, where canonicalising a long expression with the unknowns free is not
    probed = _probe_along(expr, implicit, tolerances)
    if probed.status == "refuted":
        return probed
    free = check_zero(expr, tolerances=tolerances)
    return free if free.status == "proved" else probed


def _probe_along(expr, implicit: ImplicitUnknowns, tolerances: Tolerances) -> IdentityOutcome:
    entries = list(expr) if isinstance(expr, sympy.MatrixBase) else [as_sympy(expr)]
    shape = expr.shape if isinstance(expr, sympy.MatrixBase) else None
    used = set().union(*(e.free_symbols for e in entries + list(implicit.matrix) + list(implicit.rhs)))
    symbols = sorted(used - set(implicit.unknowns), key=sympy.default_sort_key)
    rng = random.Random(tolerances.seed)
    threshold = mpmath.mpf(tolerances.identity_probe_threshold)
    for _ in range(tolerances.identity_probe_points):
        point = {s: Fraction(rng.randint(*_PROBE_NUMERATORS), 1024) for s in symbols}
        try:
            solved = implicit.solve_at(point, tolerances.identity_probe_digits)
        except (ZeroDivisionError, ValueError):  # M singular, or not decided singular-free, at this point
            continue
        for index, entry in enumerate(entries):
            if entry == 0:
                continue
            try:
                lower, upper = rigorous_enclosure(entry, list(point), list(point.values()),
                                                  tolerances.identity_probe_digits, intervals=solved)
            except (TypeError, ValueError) as exc:
                return IdentityOutcome("inconclusive", f"a probe did not evaluate to an interval: {exc}")
            if lower > threshold or upper < -threshold:
                witness = {"point": {str(k): str(v) for k, v in point.items()},
                           "residual": outward_text(lower, upper),
                           "unknowns_solved_at_the_point": {str(u): mpmath.nstr(v.mid, 20) for u, v in solved.items()}}
                return IdentityOutcome("refuted", "(refuted at a point of the loop, the unknowns solved there in "
                                       "interval arithmetic)", witness, divmod(index, shape[1]) if shape else None)
    return IdentityOutcome("holds-numerically", "not reduced to 0 with the unknowns free, and zero within its "
                           "enclosure at every probe of the loop")
