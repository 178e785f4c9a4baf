"""inf_q λmin(s·D(q)) ≥ μ for every configuration of a revolute chain, by a certificate that goes joint by joint.

With the recursion of ``models.chain_recursion`` (a RevoluteChain: its steps' X0, Xc, Xs, S and inertia; V_k = X_k(q_k)V_{k−1} + S_k q̇_k, q̇ᵀDq̇ = Σ V_kᵀĪ_kV_k), cut
the joints into groups of at most ``angles`` angles each (the first joint brings none: V_0 = 0). For symmetric
6×6 matrices P between the groups (P = 0 after the last), group r's form

    f_r = Σ_{k∈r} V_kᵀ(s·Ī_k)V_k + V_outᵀ P_out V_out − V_inᵀ P_in V_in − μ Σ_{k∈r} q̇_k²

is a form in w = (V_in, q̇_k for k ∈ r) whose coefficients are trigonometric of degree one in the group's angles.
Summed over the groups the P terms telescope, so Σ_r f_r = q̇ᵀ(s·D(q))q̇ − μ|q̇|²: if every f_r ≥ 0 for every
angle, then λmin(s·D(q)) ≥ μ for every q in ℝⁿ (so in any domain). s = +1 bounds Mm from below, s = −1 bounds
MM from above.

Each f_r ≥ 0 is proved by a Gram matrix G_r over φ(θ) ⊗ w (certify.trig_gram). The numbers come from an SDP
(Clarabel): first the largest μ, then μ lowered by a small step so that every G_r can be made definite with
margin. The proof does not trust the solver. With P, μ and G_r as the floats they are (exact dyadic rationals):

* the form's own Gram matrix F_r is enclosed in interval arithmetic from the chain's exact constants;
* the residual F_r − G_r has harmonic coefficients R_h, and sup_θ‖Σ_h R_h H_h(θ)‖₂ ≤ ρ_r := Σ_h ‖R_h‖_∞ (every
  harmonic H_h is bounded by 1);
* G_r − γ_r I ⪰ 0 is decided by an exact rational LDLᵀ;
* f_r = zᵀG_rz + wᵀR(θ)w ≥ (γ_r 2^g − ρ_r)|w|² ≥ 0, as |z|² = 2^g|w|².

Every group must pass. The certificate (P, μ, G_r) is kept, so ``recheck`` repeats those steps without a solver.

A one-angle group whose joint turns less than a full circle, over |θ − c| ≤ h, needs f_r ≥ 0 only there: a
second Gram matrix H_r ⪰ 0 (w×w, exact LDLᵀ) enters as f_r = zᵀG_rz + g(θ)·wᵀH_rw + residual, with
g(θ) = cos(θ − c) − cos h ≥ 0 on the arc, and the residual is bounded as above with g's coefficients enclosed.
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

from lyapcert.certify.interval import Interval, interval_constant
from lyapcert.certify.interval_matrix import constant_matrix, matmul, transpose
from lyapcert.certify.trig_gram import harmonic_map, monomials
from lyapcert.core.expression_reader import as_sympy
from lyapcert.core.offline import note_unrecorded, record_solve, recorded_certificates, recorded_solve
from lyapcert.exact.rational import ldl

__all__ = ["ChainBound", "GROUP_ANGLES", "certify_chain_bound", "recheck_chain_bound"]

#: angles per group: with one, P carries everything between joints and each Gram matrix has 3·7 = 21 rows, and
#: only one-angle groups take arcs. Two (72 rows) cost 28-124 s on the 5- to 7-joint chains and closed none of the
#: gaps that one left; halving the domain does (checks.inertia_enclosure)
GROUP_ANGLES = 1


@dataclass
class ChainBound:
    sign: int
    status: str  # "proved": λmin(sign·D(q)) ≥ bound for every q; "inconclusive": no certificate, reason says why
    bound: float | None
    reason: str = ""
    groups: list = field(default_factory=list)  # joint indices of each group
    margins: list = field(default_factory=list)  # per group: (γ_r 2^g, ρ_r) as floats, γ 2^g ≥ ρ proves it
    solver: dict = field(default_factory=dict)
    certificate: dict | None = None  # P, μ and G_r as float reprs, for recheck_chain_bound
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {"sign": self.sign, "status": self.status, "bound": self.bound, "reason": self.reason,
                "groups": self.groups, "margins": self.margins, "solver": self.solver, "seconds": self.seconds,
                "certificate": self.certificate}


@dataclass(frozen=True)
class _GroupForm:
    joints: tuple  # chain indices
    angles: int
    has_input: bool
    width: int
    base: Interval  # N×N: Σ_k L̂_kᵀ(s·Ī_k)L̂_k
    out: Interval  # 6×N: L̂ of the group's last body
    #: a one-angle group whose joint turns less than a full circle: (cos c, sin c, cos h) enclosed, for the arc
    #: |θ − c| ≤ h of its domain, on which g(θ) = cos(θ − c) − cos h ≥ 0
    arc: Interval | None = None

    @property
    def size(self) -> int:
        return len(monomials(self.angles)) * self.width


def _groups(n: int, angles: int) -> list[tuple]:
    out, start = [], 0
    while start < n:
        stop = min(n, start + angles + (1 if start == 0 else 0))
        out.append(tuple(range(start, stop)))
        start = stop
    return out


def _group_form(chain, joints: tuple, sign: int, arc: Interval | None) -> _GroupForm:
    has_input = joints[0] > 0
    angle_of = {k: a for a, k in enumerate(j for j in joints if j > 0)}
    angles = len(angle_of)
    basis = monomials(angles)
    index = {e: m for m, e in enumerate(basis)}
    width = (6 if has_input else 0) + len(joints)
    count = len(basis)
    lo, hi = np.zeros((count, 6, width)), np.zeros((count, 6, width))
    if has_input:
        lo[0, :, :6] = hi[0, :, :6] = np.eye(6)
    L = Interval(lo, hi)  # L[m]: the coefficient of φ_m in the map w -> V
    base = Interval(np.zeros((count * width,) * 2))
    for position, k in enumerate(joints):
        step = chain.steps[k]
        X0, Xc, Xs = (constant_matrix(M.tolist()) for M in (step.X0, step.Xc, step.Xs))
        new_lo, new_hi = np.zeros_like(L.lo), np.zeros_like(L.hi)
        for m, e in enumerate(basis):
            if k in angle_of and e[angle_of[k]] != 0:
                source = index[e[:angle_of[k]] + (0,) + e[angle_of[k] + 1:]]
                factor = Xc if e[angle_of[k]] == 1 else Xs
            else:
                source, factor = m, X0
            term = matmul(factor, Interval(L.lo[source], L.hi[source]))
            new_lo[m], new_hi[m] = term.lo, term.hi
        S = constant_matrix(step.S.tolist())
        column = (6 if has_input else 0) + position
        new_lo[0][:, column] += S.lo[:, 0]
        new_hi[0][:, column] += S.hi[:, 0]
        new_lo[0][:, column], new_hi[0][:, column] = np.nextafter(new_lo[0][:, column], -np.inf), \
            np.nextafter(new_hi[0][:, column], np.inf)  # the added S rounds once
        L = Interval(new_lo, new_hi)
        flat = _flat(L)
        inertia = constant_matrix(step.inertia.tolist()) * float(sign)
        base = base + matmul(transpose(flat), matmul(inertia, flat))
    return _GroupForm(joints, angles, has_input, width, base, _flat(L), arc)


def _flat(L: Interval) -> Interval:
    """(count, 6, w) -> 6 × (count·w), column m·w + i."""
    def reshape(a):
        return np.transpose(a, (1, 0, 2)).reshape(6, -1)
    return Interval(reshape(L.lo), reshape(L.hi))


def _selector(form: _GroupForm) -> np.ndarray:
    """E: w -> z picking the constant monomial, so that −Eᵀ diag(P_in, μI) E is the form's −V_inᵀP_inV_in − μ|q̇|²."""
    E = np.zeros((form.width, form.size))
    E[np.arange(form.width), np.arange(form.width)] = 1.0
    return E


def _subtracted(form: _GroupForm, P_in, mu):
    """diag(P_in, μ I) over w: the terms −V_inᵀP_inV_in − μ Σ q̇_k² of the form (numbers or cvxpy expressions)."""
    import cvxpy as cp

    joints = len(form.joints)
    mu_block = mu * np.eye(joints)
    if P_in is None:
        return mu_block
    return cp.bmat([[P_in, np.zeros((6, joints))], [np.zeros((joints, 6)), mu_block]])


def _solve(forms: list, tolerance: float, mu_fixed: float | None):
    """Phase 1 (mu_fixed None): the largest μ. Phase 2: μ fixed, the largest common margin G_r ⪰ tI (t ≤ 1)."""
    import cvxpy as cp

    boundaries = [cp.Variable((6, 6), symmetric=True) for _ in forms[:-1]]
    mu = cp.Variable() if mu_fixed is None else mu_fixed
    margin = cp.Variable() if mu_fixed is not None else 0.0
    constraints, grams, multipliers = [], [], []
    for r, form in enumerate(forms):
        F = form.base.mid
        if r + 1 < len(forms):
            F = F + form.out.mid.T @ boundaries[r] @ form.out.mid
        E = _selector(form)
        F = F - E.T @ _subtracted(form, boundaries[r - 1] if form.has_input else None, mu) @ E
        G = cp.Variable((form.size, form.size), symmetric=True)
        grams.append(G)
        A = harmonic_map(form.angles, form.width)
        matched = A @ cp.reshape(G - F, (form.size ** 2,), order="C")
        H = None
        if form.arc is not None:  # f = zᵀGz + g(θ)·wᵀHw with H ⪰ 0 is nonnegative on the arc
            H = cp.Variable((form.width, form.width), symmetric=True)
            matched = matched + _arc_map(form, form.arc.mid) @ cp.reshape(H, (form.width ** 2,), order="C")
            constraints.append(H - margin * np.eye(form.width) >> 0)
        multipliers.append(H)
        constraints += [matched == 0, G - margin * np.eye(form.size) >> 0]
    if mu_fixed is None:
        problem = cp.Problem(cp.Maximize(mu), constraints)
    else:
        problem = cp.Problem(cp.Maximize(margin), constraints + [margin <= 1.0])
    with warnings.catch_warnings():  # an inaccurate solve is reported by its status, below
        warnings.simplefilter("ignore", UserWarning)
        problem.solve(solver=cp.CLARABEL, tol_gap_abs=tolerance, tol_gap_rel=tolerance, tol_feas=tolerance)
    stats = problem.solver_stats
    info = {"status": problem.status, "iterations": getattr(stats, "num_iters", None),
            "solve_seconds": getattr(stats, "solve_time", None)}
    if problem.status != "optimal":  # anything else is no answer: the certificate below would not be tried
        return info, None
    return info, {"P": [P.value for P in boundaries], "G": [G.value for G in grams],
                  "H": [None if H is None else H.value for H in multipliers],
                  "mu": float(mu.value) if mu_fixed is None else float(mu_fixed),
                  "margin": float(margin.value) if mu_fixed is not None else 0.0}


def _tight_then_loose(forms: list, mu_fixed, solver: dict, label: str):
    """Clarabel at 1e-10, then at its usual 1e-8 when the tight solve does not end optimal; every status kept."""
    for tolerance in (1e-10, 1e-8):
        info, values = _solve(forms, tolerance, mu_fixed)
        solver[f"{label} (tolerance {tolerance:g})"] = info
        if values is not None:
            return info, values
    return info, None


def _symmetrised(matrix) -> np.ndarray:
    """The floats the certificate states: (M + Mᵀ)/2, so that what is checked is exactly symmetric."""
    matrix = np.asarray(matrix, float)
    return (matrix + matrix.T) / 2


def _residual_bound(form: _GroupForm, F: Interval, G: np.ndarray, H: np.ndarray | None = None) -> Fraction:
    """ρ ≥ sup_θ ‖Σ_h R_h H_h(θ)‖₂ for R = the harmonic coefficients of F − G − g·H (max row sums of |R_h|)."""
    difference = F - Interval(G)
    A = harmonic_map(form.angles, form.width)
    vector = Interval(difference.lo.reshape(-1, 1), difference.hi.reshape(-1, 1))
    R = matmul(Interval(A), vector)
    if H is not None:
        B = Interval(_arc_map(form, form.arc.lo), _arc_map(form, form.arc.hi))
        B = Interval(np.minimum(B.lo, B.hi), np.maximum(B.lo, B.hi))  # −cos h reverses its ends
        R = R - matmul(B, Interval(np.asarray(H, float).reshape(-1, 1)))
    magnitude = np.maximum(np.abs(R.lo), np.abs(R.hi))[:, 0]
    if not np.all(np.isfinite(magnitude)):
        return Fraction(10**30)
    w = form.width
    upper = [(i, j) for i in range(w) for j in range(i, w)]
    total = Fraction(0)
    for h in range(len(magnitude) // len(upper)):
        rows = [Fraction(0)] * w
        for u, (i, j) in enumerate(upper):
            value = Fraction(float(magnitude[h * len(upper) + u]))
            rows[i] += value
            if i != j:
                rows[j] += value
        total += max(rows)
    return total


def _form_matrix(form: _GroupForm, P_out, P_in, mu: float) -> Interval:
    """F_r enclosed, with the stated floats P and μ as exact numbers."""
    F = form.base
    if P_out is not None:
        F = F + matmul(transpose(form.out), matmul(Interval(P_out), form.out))
    lo, hi = F.lo.copy(), F.hi.copy()
    block = np.zeros((form.width, form.width))
    if P_in is not None:
        block[:6, :6] = P_in
    offset = 6 if P_in is not None else 0
    block[np.arange(offset, form.width), np.arange(offset, form.width)] = mu
    w = form.width
    lo[:w, :w] = np.nextafter(lo[:w, :w] - block, -np.inf)
    hi[:w, :w] = np.nextafter(hi[:w, :w] - block, np.inf)
    return Interval(lo, hi)


def _verify(forms: list, P: list, mu: float, G: list, H: list) -> tuple[bool, list]:
    """Every group's form nonnegative for every angle of its domain, with (γ_r 2^g, ρ_r) per group."""
    margins = []
    for r, form in enumerate(forms):
        if (H[r] is None) != (form.arc is None):
            return False, margins
        if H[r] is not None and not ldl([[Fraction(float(x)) for x in row] for row in H[r]]).positive_definite:
            return False, margins
        F = _form_matrix(form, P[r] if r + 1 < len(forms) else None, P[r - 1] if form.has_input else None, mu)
        rho = _residual_bound(form, F, G[r], H[r])
        scale = 2 ** form.angles
        needed = rho / scale  # G_r − γI ⪰ 0 with γ·2^g ≥ ρ proves f_r ≥ 0
        shifted = [[Fraction(float(G[r][i, j])) - (needed if i == j else 0) for j in range(form.size)]
                   for i in range(form.size)]
        holds = ldl(shifted).positive_definite
        margins.append((float(np.linalg.eigvalsh(G[r])[0]) * scale, float(rho)))
        if not holds:
            return False, margins
    return True, margins


def _forms(chain, sign: int, angles: int, domain=None) -> list:
    """The groups' forms; with a domain (a Box over q1…qn), a one-angle group of a joint that turns less than a
    full circle carries the arc of its side."""
    forms = []
    for joints in _groups(chain.n, angles):
        moving = [j for j in joints if j > 0]
        arc = _arc(domain, moving[0]) if domain is not None and len(moving) == 1 else None
        forms.append(_group_form(chain, joints, sign, arc))
    return forms


def _arc(domain, joint: int) -> Interval | None:
    # a Box holds exact sympy numbers already; anything else goes through the safe reader, never sympify
    lower = as_sympy(domain.lower[joint], f"domain: lower bound of q{joint + 1}")
    upper = as_sympy(domain.upper[joint], f"domain: upper bound of q{joint + 1}")
    if not bool(upper - lower < 2 * sympy.pi):
        return None
    centre, half = (lower + upper) / 2, (upper - lower) / 2
    values = [interval_constant(v) for v in (sympy.cos(centre), sympy.sin(centre), sympy.cos(half))]
    return Interval(np.array([v.lo for v in values]), np.array([v.hi for v in values]))


def _arc_map(form: _GroupForm, arc_values) -> np.ndarray:
    """B with B·vec(H) = the harmonic coefficients of g(θ)·wᵀHw (upper triangles, as harmonic_map's rows)."""
    w = form.width
    upper = [(i, j) for i in range(w) for j in range(i, w)]
    B = np.zeros((5 * len(upper), w * w))
    cos_c, sin_c, cos_h = arc_values
    for k, coefficient in ((0, -cos_h), (1, cos_c), (2, sin_c)):  # g = cos c·cos θ + sin c·sin θ − cos h
        for u, (i, j) in enumerate(upper):
            B[k * len(upper) + u, i * w + j] = coefficient
    return B


def certify_chain_bound(chain, sign: int = 1, *, angles: int = GROUP_ANGLES, domain=None,
                        steps: tuple = (1e-9, 1e-8, 1e-7, 1e-6, 1e-5)) -> ChainBound:
    """λmin(sign·D(q)) ≥ bound for every q (in ``domain``, a Box over q1…qn, where one is given), proved, or
    inconclusive with the reason.

    The SDP's largest μ is lowered by each relative step in turn until the certificate checks. Every call is
    logged for an offline re-derivation (core.offline), which replays the logged certificate of the identical
    problem through the same exact and interval checks and never solves."""
    key = _fingerprint(chain, sign, angles, domain, steps)
    if recorded_certificates() is not None:
        return _replayed(chain, sign, domain, key)
    bound = _certified(chain, sign, angles, domain, steps)
    record_solve({"problem": key, "kind": "joint-by-joint Gram certificate", "status": bound.status,
                  "certificate": bound.certificate})
    return bound


def _fingerprint(chain, sign: int, angles: int, domain, steps: tuple) -> str:
    """SHA-256 of the problem's exact data: the chain's matrices, the sign, the grouping and the domain."""
    data = {"sign": sign, "angles": angles, "steps": [repr(x) for x in steps],
            "domain": None if domain is None else [[str(lo), str(hi)] for lo, hi in zip(domain.lower, domain.upper)],
            "chain": [[str(m.tolist()) for m in (c.X0, c.Xc, c.Xs, c.S, c.inertia)] for c in chain.steps]}
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def _replayed(chain, sign: int, domain, key: str) -> ChainBound:
    entry = recorded_solve(key)
    if entry is None:
        note_unrecorded("joint-by-joint Gram certificate")
        return ChainBound(sign, "inconclusive", None, "not recorded (offline replay)")
    record_solve(entry)
    certificate = entry.get("certificate")
    if not isinstance(certificate, dict):
        return ChainBound(sign, "inconclusive", None, f"recorded as {entry.get('status')} (offline replay)")
    try:
        holds = int(certificate["sign"]) == sign and recheck_chain_bound(chain, certificate, domain)
        bound = float(certificate["mu"])
    except (KeyError, TypeError, ValueError):
        holds = False
    if not holds:
        return ChainBound(sign, "inconclusive", None, "the recorded certificate does not check (offline replay)")
    return ChainBound(sign, "proved", bound, "the recorded certificate, checked again (offline replay)",
                      list(certificate.get("groups") or []), certificate=certificate,
                      solver={"solver": "none: replay of the recorded certificate (offline re-derivation)"})


def _certified(chain, sign: int, angles: int, domain, steps: tuple) -> ChainBound:
    started = time.perf_counter()
    forms = _forms(chain, sign, angles, domain)
    groups = [list(f.joints) for f in forms]
    solver = {}
    info, best = _tight_then_loose(forms, None, solver, "largest μ")
    if best is None:
        return ChainBound(sign, "inconclusive", None, f"the SDP for the largest μ ended {info['status']}",
                          groups, solver=solver, seconds=time.perf_counter() - started)
    top = best["mu"]
    scale = max(abs(top), 1e-12)
    margins = []
    for step in steps:
        mu = top - step * scale
        info, values = _tight_then_loose(forms, mu, solver, f"margin at step {step:g}")
        if values is None or values["margin"] <= 0:
            continue
        P = [_symmetrised(p) for p in values["P"]]
        G = [_symmetrised(g) for g in values["G"]]
        H = [None if h is None else _symmetrised(h) for h in values["H"]]
        holds, margins = _verify(forms, P, mu, G, H)
        if holds:
            certificate = {"sign": sign, "angles": angles, "groups": groups, "mu": repr(float(mu)),
                           "arcs": [f.arc is not None for f in forms],
                           "P": [_text(p) for p in P], "G": [_text(g) for g in G],
                           "H": [None if h is None else _text(h) for h in H]}
            return ChainBound(sign, "proved", mu, f"SDP optimum {top!r} lowered by {step:g} relative", groups,
                              margins, solver, certificate, time.perf_counter() - started)
    return ChainBound(sign, "inconclusive", None, "no lowered μ gave a Gram certificate that checks", groups,
                      margins, solver, None, time.perf_counter() - started)


def _text(matrix) -> list:
    return [[repr(float(x)) for x in row] for row in matrix]


def _matrix(rows) -> np.ndarray:
    return np.array([[float(x) for x in row] for row in rows], dtype=float)


def recheck_chain_bound(chain, certificate: dict, domain=None) -> bool:
    """Repeat the proof of a stored certificate without a solver, for ``domain`` (the arcs come from it, never
    from the certificate): True when every group's form is nonnegative there."""
    sign, angles = int(certificate["sign"]), int(certificate["angles"])
    forms = _forms(chain, sign, angles, domain)
    if [list(f.joints) for f in forms] != certificate["groups"]:
        return False
    P = [_matrix(p) for p in certificate["P"]]
    G = [_matrix(g) for g in certificate["G"]]
    H = [None if h is None else _matrix(h) for h in certificate.get("H") or [None] * len(forms)]
    if len(P) != len(forms) - 1 or len(G) != len(forms) or len(H) != len(forms):
        return False
    if any(g.shape != (f.size, f.size) for g, f in zip(G, forms)) or any(
            h is not None and h.shape != (f.width, f.width) for h, f in zip(H, forms)):
        return False
    if any(not np.array_equal(m, m.T) for m in P + G + [h for h in H if h is not None]):
        return False
    return _verify(forms, P, float(certificate["mu"]), G, H)[0]
