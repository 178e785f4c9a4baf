"""Exact symbolic identities: decide expr ≡ 0 (or a matrix ≡ 0).

Decision procedure, cheapest first:
0. FLINT's exact polynomials (``exact.trig_polynomial``) decide the
   canonical form of step 1 first; an identity they reduce to zero is
   ``proved`` at once. Otherwise, probe at two seeded rational points
   (cheap): a residual above threshold refutes at once, before sympy's
   expensive canonicalisation;
1. bring to one fraction and expand the numerator, trig functions expanded
   into sin/cos of the symbols; substitute sᵢ = sin(qᵢ), cᵢ = cos(qᵢ) and
   reduce modulo sᵢ² + cᵢ² − 1. The remainder is canonical (affine in each
   sᵢ), so it is zero iff the identity holds: ``proved``. sympy's expansion
   runs only for a numerator FLINT cannot represent or does not reduce to
   zero, and gives the residual that is reported.
2. otherwise, probe at seeded random rational points with 50-digit
   arithmetic: a residual above threshold is an exact counterexample
   (``refuted``, with the point); all probes zero means ``holds-numerically``.
   Undefined functions (an arm known by its structure only) are probed through their jets: each function
   value and derivative a variable of its own. A probe that still gives no number decides nothing
   (``inconclusive``), never a zero.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

import sympy

from lyapcert.core.cache import ProcessMemo, cached
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances
from lyapcert.core.expression_reader import as_sympy
from lyapcert.exact.trig_polynomial import numerator_vanishes, trig_numerator

__all__ = ["IdentityOutcome", "canonical_srepr", "check_zero", "canonical_trig_form"]


@dataclass
class IdentityOutcome:
    status: str  # "proved", "refuted", "holds-numerically", "inconclusive" (a probe could not be evaluated)
    residual: str  # the canonical residual (or '0')
    witness: dict | None = None  # symbol -> rational value, and the residual value there
    entry: tuple | None = None  # matrix entry of the witness


def canonical_trig_form(expr):
    """Numerator of expr as a polynomial reduced modulo sin² + cos² = 1."""
    return _canonical_numerator(trig_numerator(as_sympy(expr)))


def _canonical_numerator(numerator):
    numerator = sympy.expand(numerator)
    atoms = sorted(numerator.atoms(sympy.sin, sympy.cos), key=sympy.default_sort_key)
    arguments = sorted({a.args[0] for a in atoms}, key=sympy.default_sort_key)
    if any(not arg.is_Symbol for arg in arguments):
        return numerator  # cannot canonicalise; caller falls back to simplify/probing
    replacements, relations = {}, []
    for i, arg in enumerate(arguments):
        s, c = sympy.Dummy(f"s{i}"), sympy.Dummy(f"c{i}")
        replacements[sympy.sin(arg)] = s
        replacements[sympy.cos(arg)] = c
        relations.append((s, c))
    poly = sympy.expand(numerator.xreplace(replacements))
    for s, c in relations:
        poly = sympy.expand(sympy.rem(poly, s**2 + c**2 - 1, s)) if poly.has(s) else poly
    back = {v: k for k, v in replacements.items()}
    return sympy.expand(poly.xreplace(back))


class _Unevaluable(Exception):
    """A probe did not evaluate to a number: it is no evidence either way."""


def _applied_value(atom):
    """(function, derivative order per argument, arguments) of G(a), ∂G(q)/∂q (q a symbol argument) or
    Subs(∂G(ξ)/∂ξ, ξ, a): the value of one derivative of G at one point, however sympy happened to write it.
    None for anything else."""
    if isinstance(atom, sympy.core.function.AppliedUndef):
        return atom.func, (0,) * len(atom.args), atom.args
    if isinstance(atom, sympy.Derivative) and isinstance(atom.expr, sympy.core.function.AppliedUndef):
        args = atom.expr.args
        if not all(v in args and args.count(v) == 1 for v, _ in atom.variable_count):
            return None
        orders = dict(atom.variable_count)
        return atom.expr.func, tuple(int(orders.get(a, 0)) for a in args), args
    if isinstance(atom, sympy.Subs):
        inner = _applied_value(atom.expr)
        if inner is None:
            return None
        func, orders, args = inner
        at = dict(zip(atom.variables, atom.point))
        return func, orders, tuple(a.xreplace(at) for a in args)
    return None


def _jet(expr):
    """Each undefined function applied to the variables, and each of its derivatives, replaced by a symbol of
    its own. At one point these values are free (a polynomial function realises any of them), so an identity in
    undefined functions holds iff it holds with them as independent variables. The same derivative at the same
    point gets one symbol whether sympy wrote it as a Derivative or as a Subs of one (the arguments compared
    expanded), so equal values are never probed as independent ones."""
    subs_atoms = {a for a in expr.atoms(sympy.Subs) if _applied_value(a) is not None}
    applied = subs_atoms | {a for a in expr.atoms(sympy.Derivative) | expr.atoms(sympy.core.function.AppliedUndef)
                            if not any(a.has(b) or b.has(a) for b in subs_atoms)}
    if not applied:
        return expr
    symbols, replacement = {}, {}
    for atom in sorted(applied, key=sympy.default_sort_key):
        value = _applied_value(atom)
        key = str(atom) if value is None else (value[0], value[1], tuple(sympy.expand(a) for a in value[2]))
        replacement[atom] = symbols.setdefault(key, sympy.Symbol(f"jet[{atom}]", real=True))
    # the outermost atoms first: a Subs holds a Derivative that is not the same value
    return expr.xreplace(replacement)


def _probe(expr, tolerances: Tolerances, seed: int, points: int | None = None):
    expr = _jet(expr)
    symbols = sorted(expr.free_symbols, key=sympy.default_sort_key)
    rng = random.Random(seed)
    for _ in range(tolerances.identity_probe_points if points is None else points):
        point = {s: sympy.Rational(rng.randint(300, 2700), 1000) for s in symbols}
        value = expr.evalf(tolerances.identity_probe_digits, subs=point)
        if not value.is_number:
            raise _Unevaluable(str(value)[:200])
        if abs(value) > tolerances.identity_probe_threshold:
            return point, value
    return None, None


def canonical_srepr(expr) -> str:
    """``srepr`` with every Dummy renumbered by its name and first appearance.

    sympy numbers a Dummy (the bound variable of a Subs, say) at random in each process, so the plain srepr of an
    identity differs from run to run and a cache keyed by it never meets the same key twice. Dummies are bound
    variables: renaming them, each to its own new index, changes nothing the expression states."""
    entries = list(expr) if isinstance(expr, sympy.MatrixBase) else [expr]
    dummies = []
    for entry in entries:
        for node in sympy.preorder_traversal(as_sympy(entry)):
            if isinstance(node, sympy.Dummy) and node not in dummies:
                dummies.append(node)
    if not dummies:
        return sympy.srepr(expr)
    dummies.sort(key=lambda d: d.name)  # stable: dummies of one name keep their order of appearance
    renamed = {d: sympy.Dummy(d.name, dummy_index=i, **d.assumptions0) for i, d in enumerate(dummies)}
    return sympy.srepr(expr.xreplace(renamed))


def check_zero(expr, *, tolerances: Tolerances = DEFAULT_TOLERANCES) -> IdentityOutcome:
    """Decide whether a sympy expression or matrix is identically zero.

    The decision is a pure function of the expression's structure and the probe settings, so it is kept in
    the on-disk cache (lyapcert.core.cache) under the expression's ``srepr``: gain-independent identities are
    decided once per model and code version."""
    settings = (tolerances.seed, tolerances.identity_probe_points, tolerances.identity_probe_digits,
                tolerances.identity_probe_threshold)
    # in this process first, under the expression itself: sympy's equality is structural, so an equal
    # expression is the same identity, and hashing it costs far less than printing the srepr below
    structural = (settings, sympy.ImmutableMatrix(expr) if isinstance(expr, sympy.MatrixBase) else as_sympy(expr))
    known = _DECIDED.get(structural)
    if known is not None:
        return known
    key = (repr(settings) + "\0" + canonical_srepr(expr)).encode()
    outcome = cached("identity", key, lambda: _decide_zero(expr, tolerances))
    _DECIDED.put(structural, outcome)
    return outcome


#: identities decided in this process: (settings, expression) -> outcome
_DECIDED = ProcessMemo(1024)


def _decide_zero(expr, tolerances: Tolerances) -> IdentityOutcome:
    try:
        return _decide_entries(expr, tolerances)
    except _Unevaluable as exc:
        return IdentityOutcome("inconclusive", f"not reduced to 0, and a probe did not evaluate to a number: {exc}")


def _decide_entries(expr, tolerances: Tolerances) -> IdentityOutcome:
    entries = list(expr) if isinstance(expr, sympy.MatrixBase) else [expr]
    shape = expr.shape if isinstance(expr, sympy.MatrixBase) else None
    undecided = []
    for index, entry in enumerate(entries):
        entry = as_sympy(entry)
        if entry == 0:
            continue
        where = divmod(index, shape[1]) if shape else None
        numerator = trig_numerator(entry)
        if numerator_vanishes(numerator):  # the same decision as a zero canonical form, in FLINT's arithmetic
            continue  # (and before the probes: at 50 digits they cannot refute an identity that holds)
        try:
            point, value = _probe(entry, tolerances, tolerances.seed + index, points=2)
        except _Unevaluable:  # the cheap early probe only looks for a refutation: on to the canonical form
            point, value = None, None
        if point is not None:
            return IdentityOutcome(
                "refuted", "(not canonicalised: refuted by a probe)",
                {"point": {str(k): str(v) for k, v in point.items()}, "residual": str(value)}, where,
            )
        canonical = _canonical_numerator(numerator)
        if canonical == 0:
            continue
        if sympy.simplify(canonical) == 0:
            continue
        point, value = _probe(entry, tolerances, tolerances.seed + index)
        if point is not None:
            return IdentityOutcome(
                "refuted", str(canonical),
                {"point": {str(k): str(v) for k, v in point.items()}, "residual": str(value)}, where,
            )
        undecided.append((where, str(canonical)))
    if undecided:
        return IdentityOutcome("holds-numerically", "; ".join(r for _, r in undecided))
    return IdentityOutcome("proved", "0")
