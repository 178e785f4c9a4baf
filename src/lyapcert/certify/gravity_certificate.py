"""sup_q λmax(s·∂τg/∂q(q)) ≤ γ for every configuration of a revolute chain, by a certificate that goes joint by joint.

With the gravity recursion of ``models.chain_gravity`` (g_k before joint k+1, ω_k the angular velocity, h_k the
first moment of the bodies from k outwards), vᵀ(∂τg/∂q)v = Σ_k t_k, each t_k in what lies on the two sides of
joint k. Storage functions S_k(g_k, ω_k, h_k) between the joints (S_{−1} = S_{n−1} = 0) make the local forms

    f_k = γ v_k² − s·t_k + S_{k−1}(g_{k−1}, ω_{k−1}, h_{k−1}) − S_k(g_k, ω_k, h_k)

telescope: Σ_k f_k = γ|v|² − s·vᵀ(∂τg/∂q)v. If every f_k ≥ 0 wherever its variables can be, then
λmax(s·∂τg/∂q) ≤ γ for every q, and with s = ±1, γ = sup ‖∂τg/∂q‖₂ is bounded.

**The local variables.** f_k is written in body k−1's coordinates: ĝ = g_{k−1}/|g| (on the unit sphere, or a
constant where joint axes keep gravity fixed), ω = ω_{k−1} (free; zero at k = 0), v = v_k, and h̃ = E_kᵀh_k, the
outer first moment seen from body k−1, scaled to ĥ = h̃/s_k with |h_k| ≤ s_k. Then t_k and S_{k−1} are polynomials
in them with no angle (rotations leave dot and cross products alone), and

    h_k − c_k = E_{k+1}ᵀh_{k+1},  |h_{k+1}| ≤ R_k  ⟹  (ρ − c⊥)² + (y∥ − c∥)² ≤ R_k²,

where y = E_k(0)h̃ is h_k turned about joint k's axis a_k, y∥ = a_k·y, ρ = |y⊥| (an extra variable with ρ ≥ 0
and ρ² = |y|² − y∥², which makes the turned ball a solid torus exactly), c = c_k, c∥ = a_k·c and c⊥ = |c − c∥a_k|.
S_k enters f_k as S_k(E_k(θ)·); the SDP asks S_k to be invariant under turns about a_k (the storage that is
exact when joint k turns a full circle has that symmetry), so that f_k does not depend on θ at all, but the
proof below does not rely on it: what S_k(E_k(θ)·) keeps of θ is part of the residual. The last form holds the
tip's first moment turned by θ and keeps θ, with a half-angle Gram basis.

**The proof.** The SDP (Clarabel) proposes the storage's coefficients, γ, free multipliers L for the equalities
(|ĝ|² = 1, ρ² = |y⊥|²), and positive semidefinite Gram matrices G_k over z = w ⊗ (1, ĝ, ĥ, ρ̂) [⊗ (cos θ/2,
sin θ/2)], w = (ω, v), and σ for ρ̂ ≥ 0 and the torus. Nothing it returns is trusted. With those numbers as the
exact dyadic rationals they are, each f_k is rebuilt in arb ball arithmetic (python-flint) from the chain's exact
constants, and the residual r_k = f_k − zᵀG_kz − σ-terms − L-terms is bounded on the domain of its variables
(|ĝ_i|, |ĥ_i|, ρ̂ ≤ 1, every angle function ≤ 1, |w_aw_b| ≤ |w|²/2 for a ≠ b): |r_k| ≤ ρ_k|w|². As |z|² ≥ |w|²,
f_k ≥ (λ_k − ρ_k)|w|² where G_k − λ_kI ⪰ 0; G_k − ρ_kI ⪰ 0 and every σ ⪰ 0 are decided by exact rational LDLᵀ.
``recheck_gravity_bound`` repeats those steps from the stored floats, without a solver.
"""

from __future__ import annotations

import hashlib
import json
import time
import warnings
from dataclasses import dataclass, field
from fractions import Fraction

import flint
import numpy as np
import sympy

from lyapcert.certify.arb_constants import PRECISION_BITS, arb_of
from lyapcert.certify.sparse_poly import Poly, key_angle, key_exponents
from lyapcert.core.offline import note_unrecorded, record_solve, recorded_certificates, recorded_solve
from lyapcert.exact.rational import ldl

__all__ = ["GravityBound", "certify_gravity_bound", "recheck_gravity_bound"]

#: the local variables: ω (0–2) and v (3), ĝ (4–6), ĥ (7–9), ρ̂ (10)
_W, _V, _G, _H, _RHO, _NV = (0, 1, 2), 3, (4, 5, 6), (7, 8, 9), 10, 11
#: storage monomials in (ĝ, ĥ) beside ωωᵀ: 1, ĝ_c, ĥ_c, ĝ_c ĥ_d, ĥ_c ĥ_d
_PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))
#: floors of every Gram matrix's least eigenvalue, tried in turn until the certificate checks: above the proof's
#: residuals (about 1e-10 on a 7-joint arm) and above what the solver's PSD cones give up to its tolerance (the
#: least eigenvalues of Gram matrices asked for ⪰ 1e-7·I came back as low as −3e-6 on arm3 and the Panda); the
#: floor 1e-5 raised the Panda's γ by 4e-7 relative
FLOORS = (1e-5, 1e-4)


@dataclass
class GravityBound:
    sign: int
    status: str  # "proved": λmax(sign·∂τg/∂q(q)) ≤ bound for every q; "inconclusive": the reason says why
    bound: float | None
    reason: str = ""
    margins: list = field(default_factory=list)  # per form: (λ_k, ρ_k) as floats; λ_k ≥ ρ_k proves it
    solver: dict = field(default_factory=dict)
    certificate: dict | None = None
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {"sign": self.sign, "status": self.status, "bound": self.bound, "reason": self.reason,
                "margins": self.margins, "solver": self.solver, "seconds": self.seconds,
                "certificate": self.certificate}


# ----------------------------------------------------------------------------------------------------------------
# numbers: the chain's constants as floats (for the SDP) or arb balls (for the proof)

class _Numbers:
    """The chain's constants in one number type; ``exact`` selects arb balls."""

    def __init__(self, gravity_chain, exact: bool):
        self.exact = exact
        self.gc = gravity_chain
        n = gravity_chain.n
        convert = arb_of if exact else (lambda x: float(sympy.N(x, 20)))
        self.zero = flint.arb(0) if exact else 0.0
        self.one = flint.arb(1) if exact else 1.0

        def vec(m):
            return [convert(x) for x in sympy.Matrix(m)]

        def mat(m):
            m = sympy.Matrix(m)
            return [[convert(m[i, j]) for j in range(3)] for i in range(3)]

        steps = gravity_chain.steps
        self.E = [(mat(s.E0), mat(s.Ec), mat(s.Es)) for s in steps]
        self.axis = [vec(s.axis) for s in steps]
        self.joint_frame = [mat((sympy.Matrix(s.E0) + sympy.Matrix(s.Ec)).T) for s in steps]  # E_k(0)ᵀ
        self.axis_before = [vec((sympy.Matrix(s.E0) + sympy.Matrix(s.Ec)).T * sympy.Matrix(s.axis)) for s in steps]
        self.moment = [vec(s.moment) for s in steps]
        self.centre = [vec(gravity_chain.centre(k)) for k in range(n - 1)] + [None]
        self.gravity = vec(gravity_chain.gravity)
        self.g_norm = convert(sympy.sqrt(sum(g ** 2 for g in gravity_chain.gravity)))
        # gravity before each joint: a constant where every earlier axis leaves it fixed (exactly), else None
        self.g_before = []
        g = sympy.Matrix(gravity_chain.gravity)
        for s in steps:
            self.g_before.append(None if g is None else vec(g))
            if g is not None and _is_zero(sympy.Matrix(s.Ec) * g) and _is_zero(sympy.Matrix(s.Es) * g):
                g = sympy.Matrix(s.E0) * g
            else:
                g = None
        # |h_k| ≤ scale_k (floats, rounded up), |h_{k+1}| ≤ radius_k for k < n−1, from the triangle inequality
        bounds = _h_bounds(gravity_chain)
        self.scale = [float(b) for b in bounds]
        self.radius = [self.scale[k + 1] for k in range(n - 1)] + [None]
        if exact:
            self.scale_n = [flint.arb(x) for x in self.scale]
            self.radius_n = [None if r is None else flint.arb(r) for r in self.radius]
        else:
            self.scale_n, self.radius_n = self.scale, self.radius


def _is_zero(matrix) -> bool:
    return all(sympy.simplify(x) == 0 for x in matrix)


def _h_bounds(gravity_chain) -> list:
    """Upper bounds of |h_k| (floats ≥ the true bound): |h_{n−1}| = |μ_{n−1}|, |h_k| ≤ |c_k| + |h_{k+1}|."""
    old = flint.ctx.prec
    flint.ctx.prec = PRECISION_BITS
    try:
        n = gravity_chain.n

        def norm(m):
            return sum((arb_of(x) * arb_of(x) for x in sympy.Matrix(m)), flint.arb(0)).sqrt()

        out = [None] * n
        out[n - 1] = norm(gravity_chain.steps[n - 1].moment)
        for k in range(n - 2, -1, -1):
            out[k] = norm(gravity_chain.centre(k)) + out[k + 1]
        return [_float_up(b) for b in out]
    finally:
        flint.ctx.prec = old


def _float_up(x: flint.arb) -> float:
    """A float ≥ every point of the ball x (and > 0)."""
    value = _upper_fraction(x)
    f = float(value)
    while Fraction(f) < value:
        f = float(np.nextafter(f, np.inf))
    return max(f, 1e-300)


def _upper_fraction(x: flint.arb) -> Fraction:
    """An exact rational ≥ every point of the ball x."""
    upper = x.upper()
    mantissa, exponent = upper.mid().man_exp()
    value = Fraction(int(mantissa)) * (Fraction(2) ** int(exponent))
    radius = upper.rad()
    if radius != 0:
        m, e = radius.mid().man_exp()
        value += Fraction(int(m)) * Fraction(2) ** int(e) * 2
    return value


# ----------------------------------------------------------------------------------------------------------------
# the polynomial pieces

def _const(num, value):
    return Poly.constant(_NV, value)


def _vector_const(num, values):
    return [Poly.constant(_NV, v) for v in values]


def _matvec(M, x: list) -> list:
    out = []
    for i in range(3):
        total = Poly(_NV)
        for j in range(3):
            total.add(x[j], M[i][j])
        out.append(total)
    return out


def _turned(num, k: int, x: list) -> list:
    """E_k(θ)x: E0 x + cos θ·Ec x + sin θ·Es x."""
    E0, Ec, Es = num.E[k]
    a, b, c = _matvec(E0, x), _matvec(Ec, x), _matvec(Es, x)
    cos, sin = Poly.angle(_NV, "c", 2), Poly.angle(_NV, "s", 2)
    return [a[i] + b[i] * cos + c[i] * sin for i in range(3)]


def _cross(x: list, y: list) -> list:
    return [x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]]


def _dot(x: list, y: list) -> Poly:
    total = Poly(_NV)
    for a, b in zip(x, y):
        total.add(a * b)
    return total


def _storage_terms(with_g: bool) -> list:
    terms = [()]
    if with_g:
        terms += [("g", c) for c in range(3)]
    terms += [("h", c) for c in range(3)]
    if with_g:
        terms += [("gh", c, d) for c in range(3) for d in range(3)]
    terms += [("hh", c, d) for c in range(3) for d in range(c, 3)]
    return terms


def _storage_value(terms, first: int, g: list | None, omega: list, h: list) -> Poly:
    """S(ĝ, ω, ĥ) = Σ_term Σ_(a≤b) p·(2 if a≠b)·ω_aω_b·monomial(ĝ, ĥ), with decision variables first, first+1, …"""
    pair_products = [omega[a] * omega[b] for a, b in _PAIRS]
    total = Poly(_NV)
    index = first
    for term in terms:
        if term == ():
            monomial = None
        elif term[0] == "g":
            monomial = g[term[1]]
        elif term[0] == "h":
            monomial = h[term[1]]
        elif term[0] == "gh":
            monomial = g[term[1]] * h[term[2]]
        else:
            monomial = h[term[1]] * h[term[2]]
        for (a, b), product in zip(_PAIRS, pair_products):
            piece = product if monomial is None else product * monomial
            total.add(piece.tagged(index, 1.0 if a == b else 2.0))
            index += 1
    return total


@dataclass
class _Layout:
    """Where each decision variable lives: γ first, then each storage's coefficients, then each form's free
    multipliers."""

    n: int
    storage_first: list
    storage_terms: list
    multiplier_first: list = field(default_factory=list)
    total: int = 0


def _layout(num) -> _Layout:
    n = num.gc.n
    first, terms, index = [], [], 1
    for k in range(n - 1):
        with_g = num.g_before[k + 1] is None
        t = _storage_terms(with_g)
        first.append(index)
        terms.append(t)
        index += len(t) * len(_PAIRS)
    return _Layout(n, first, terms, total=index)




@dataclass
class _Form:
    k: int
    f: Poly  # f_k − Σ L·(equality): affine in the decision variables (γ, storages, free multipliers)
    basis: list  # the main Gram basis z (Polys)
    constraints: list  # (Poly ≥ 0 wherever f_k's variables can be, the basis of its σ)
    angle: bool  # whether θ stays in the form (the last one)


def _unit_gravity(num, k: int) -> list:
    """ĝ = g_{k−1}/|g|: the sphere's variables, or the constant it is."""
    constant = num.g_before[k]
    if constant is None:
        return [Poly.variable(_NV, i) for i in _G]
    return [Poly.constant(_NV, x / num.g_norm) for x in constant]


def _forms(num, sign: int, layout: _Layout, shift=None) -> list:
    """Every local form f_k, built from the chain's constants in ``num``'s number type; with ``shift`` (one
    number per joint, in that type) f_k also holds Δ_k v², so that the forms bound λmax(s·∂τg/∂q − Δ)."""
    n = num.gc.n
    forms, multiplier = [], layout.total
    layout.multiplier_first = []
    for k in range(n):
        last = k == n - 1
        g_unit = _unit_gravity(num, k)
        g = [x.scaled(num.g_norm) for x in g_unit]
        v = Poly.variable(_NV, _V)
        omega = [Poly.variable(_NV, i) for i in _W] if k > 0 else [Poly(_NV) for _ in range(3)]
        ahat = [Poly.constant(_NV, x) for x in num.axis_before[k]]
        if last:  # the tip's first moment, seen from body n−2: E_kᵀ μ, which keeps θ
            E0, Ec, Es = num.E[k]
            transposed = tuple([[M[j][i] for j in range(3)] for i in range(3)] for M in (E0, Ec, Es))
            h_tilde = _turned_with(transposed, [Poly.constant(_NV, x) for x in num.moment[k]])
        else:
            h_tilde = [Poly.variable(_NV, i, num.scale_n[k]) for i in _H]
        # t_k = −v (g × (2ω + vâ))·(â × h̃), all in body k−1; f_k = γv² − s·t_k + S_{k−1} − S_k
        t = _dot(_cross(g, [omega[i].scaled(2.0) + ahat[i] * v for i in range(3)]), _cross(ahat, h_tilde)) * v
        f = Poly.decision(_NV, 0) * (v * v)
        f.add(t, float(sign))
        if shift is not None and shift[k] != 0:
            f.add(Poly.constant(_NV, shift[k]) * (v * v))
        if k > 0:
            centre = num.centre[k - 1]
            h_in = [(h_tilde[i] + Poly.constant(_NV, centre[i])).scaled(1 / num.scale_n[k - 1]) for i in range(3)]
            f.add(_storage_value(layout.storage_terms[k - 1], layout.storage_first[k - 1],
                                 g_unit if ("g", 0) in layout.storage_terms[k - 1] else None, omega, h_in))
        if not last:
            g_out = _turned(num, k, g_unit) if ("g", 0) in layout.storage_terms[k] else None
            omega_out = _turned(num, k, [omega[i] + ahat[i] * v for i in range(3)])
            h_out = _turned(num, k, [Poly.variable(_NV, i) for i in _H])
            f.add(_storage_value(layout.storage_terms[k], layout.storage_first[k], g_out, omega_out, h_out), -1.0)
        w = [*_W, _V] if k > 0 else [_V]
        angles = [("c", 1), ("s", 1)] if last else [("c", 0)]
        one = Poly.constant(_NV, num.one)
        m = [one] + ([Poly.variable(_NV, i) for i in _G] if num.g_before[k] is None else []) + \
            ([] if last else [Poly.variable(_NV, i) for i in (*_H, _RHO)])
        basis = [Poly.variable(_NV, a) * x * Poly.angle(_NV, kind, f2) for a in w for x in m for kind, f2 in angles]
        small = [Poly.variable(_NV, a) * Poly.angle(_NV, kind, f2) for a in w for kind, f2 in angles]
        quadratic = [Poly.variable(_NV, a) * Poly.variable(_NV, b) for i, a in enumerate(w) for b in w[i:]]
        free = [q * Poly.angle(_NV, kind, f2) for q in quadratic
                for kind, f2 in ((("c", 0), ("c", 2), ("s", 2)) if last else (("c", 0),))]
        equalities = []
        if num.g_before[k] is None:
            sphere = Poly.constant(_NV, -num.one)
            for i in _G:
                sphere.add(Poly.variable(_NV, i) * Poly.variable(_NV, i))
            equalities.append(sphere)
        constraints = []
        if not last:
            equalities.append(_lift(num, k))
            constraints = [(c, small) for c in _torus(num, k)]
        layout.multiplier_first.append(multiplier)
        for equality in equalities:
            for monomial in free:
                f.add((monomial * equality).tagged(multiplier), -1.0)
                multiplier += 1
        forms.append(_Form(k, f, basis, constraints, last))
    layout.multiplier_end = multiplier
    return forms


def _turned_with(E, x: list) -> list:
    """E(θ)x for E = (E0, Ec, Es): E0 x + cos θ·Ec x + sin θ·Es x."""
    E0, Ec, Es = E
    a, b, c = _matvec(E0, x), _matvec(Ec, x), _matvec(Es, x)
    cos, sin = Poly.angle(_NV, "c", 2), Poly.angle(_NV, "s", 2)
    return [a[i] + b[i] * cos + c[i] * sin for i in range(3)]


def _parallel(num, k: int) -> Poly:
    """â·ĥ = a_k·y/s_k: the turned first moment's component along joint k's axis, scaled."""
    total = Poly(_NV)
    for i, x in zip(_H, num.axis_before[k]):
        total.add(Poly.variable(_NV, i), x)
    return total


def _lift(num, k: int) -> Poly:
    """ρ̂² − (|ĥ|² − (â·ĥ)²) = 0: ρ̂ is the scaled distance of y from joint k's axis."""
    total = Poly.variable(_NV, _RHO) * Poly.variable(_NV, _RHO)
    for i in _H:
        total.add(Poly.variable(_NV, i) * Poly.variable(_NV, i), -1.0)
    parallel = _parallel(num, k)
    total.add(parallel * parallel)
    return total


def _torus(num, k: int) -> list:
    """ρ̂ ≥ 0 and [R² − (sρ̂ − c⊥)² − (s·â·ĥ − c∥)²]/s² ≥ 0 (the turned ball), as polynomials ≥ 0."""
    s, R = num.scale_n[k], num.radius_n[k]
    c, a = num.centre[k], num.axis[k]
    along = sum((a[i] * c[i] for i in range(3)), num.zero)
    across_squared = sum(((c[i] - along * a[i]) * (c[i] - along * a[i]) for i in range(3)), num.zero)
    if not num.exact:
        across = float(np.sqrt(max(across_squared, 0.0)))
    elif across_squared > 0:
        across = across_squared.sqrt()
    else:  # the centre on the axis to rounding: |c⊥| is somewhere in [0, √(upper end)]
        across = across_squared.upper().sqrt() * flint.arb(0.5, 0.5)
    rho = Poly.variable(_NV, _RHO)
    first = rho + Poly.constant(_NV, -across / s)
    second = _parallel(num, k) + Poly.constant(_NV, -along / s)
    torus = Poly.constant(_NV, (R / s) * (R / s))
    torus.add(first * first, -1.0)
    torus.add(second * second, -1.0)
    return [rho, torus]


# ----------------------------------------------------------------------------------------------------------------
# the SDP


def _gram_rows(basis: list, factor: Poly | None) -> dict:
    """key -> [(i, j, coefficient)] of zᵀGz (·factor) over the upper triangle (doubled off the diagonal)."""
    rows: dict = {}
    for i in range(len(basis)):
        for j in range(i, len(basis)):
            product = basis[i] * basis[j]
            if factor is not None:
                product = product * factor
            for key, coefficients in product.terms.items():
                rows.setdefault(key, []).append((i, j, coefficients[None] * (1.0 if i == j else 2.0)))
    return rows


def _invariant_subspace(num, layout: _Layout) -> list:
    """For each storage S_k, a basis N_k (columns) of its coefficients for which S_k is invariant under turns about
    a_k: the symmetry of the storage that is exact when joint k turns a full circle, and what makes f_k free of θ."""
    out = []
    for k in range(layout.n - 1):
        terms, first = layout.storage_terms[k], layout.storage_first[k]
        count = len(terms) * len(_PAIRS)
        a = np.array(num.axis[k], float)
        outer, cross = np.outer(a, a), np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
        turn = (outer.tolist(), (np.eye(3) - outer).tolist(), cross.tolist())
        g = _turned_with(turn, [Poly.variable(_NV, i) for i in _G]) if ("g", 0) in terms else None
        value = _storage_value(terms, first, g, _turned_with(turn, [Poly.variable(_NV, i) for i in _W]),
                               _turned_with(turn, [Poly.variable(_NV, i) for i in _H]))
        keys = [key for key in value.terms if key_angle(key)[1] != 0]
        T = np.zeros((len(keys), count))
        for r, key in enumerate(keys):
            for var, coefficient in value.terms[key].items():
                if var is not None:
                    T[r, var - first] += coefficient
        if not keys:
            out.append(np.eye(count))
            continue
        # the null space of T from the small Gram matrix TᵀT (count × count), not from T's full SVD
        eigenvalues, vectors = np.linalg.eigh(T.T @ T)
        out.append(vectors[:, eigenvalues <= 1e-20 * max(1.0, float(eigenvalues[-1]))])
    return out


@dataclass
class _Program:
    """The SDP's data, built once per (chain, sign) and solved for phase 1 and each γ of phase 2."""

    columns: dict  # raw decision variable -> {SDP variable: weight}
    size: int  # SDP decision variables
    forms: list  # per form: (A, b, [(gram size, B)]) with A x + b = Σ B vec(G)


def _program(num, layout: _Layout, forms: list) -> _Program:
    import scipy.sparse as sparse

    invariant = _invariant_subspace(num, layout)
    columns, index = {0: {0: 1.0}}, 1
    for k, N in enumerate(invariant):
        first = layout.storage_first[k]
        for j in range(N.shape[0]):
            columns[first + j] = {index + m: N[j, m] for m in range(N.shape[1]) if abs(N[j, m]) > 1e-14}
        index += N.shape[1]
    for var in range(layout.total, layout.multiplier_end):
        columns[var] = {index: 1.0}
        index += 1
    data_forms = []
    for form in forms:
        rows: dict = {}
        grams = [(len(form.basis), _gram_rows(form.basis, None))]
        grams += [(len(small), _gram_rows(small, condition)) for condition, small in form.constraints]
        keys = set(form.f.terms)
        for _, gram in grams:
            keys |= set(gram)
        keys = sorted(keys)
        position = {key: r for r, key in enumerate(keys)}
        data, ri, ci, b = [], [], [], np.zeros(len(keys))
        for key, coefficients in form.f.terms.items():
            r = position[key]
            for var, c in coefficients.items():
                if var is None:
                    b[r] += c
                else:
                    for target, weight in columns[var].items():
                        data.append(c * weight); ri.append(r); ci.append(target)
        A = sparse.csr_matrix((data, (ri, ci)), shape=(len(keys), index))
        blocks = []
        for size, gram in grams:
            data, ri, ci = [], [], []
            for key, entries in gram.items():
                for i, j, c in entries:
                    data.append(c); ri.append(position[key]); ci.append(i * size + j)
            blocks.append((size, sparse.csr_matrix((data, (ri, ci)), shape=(len(keys), size * size))))
        rows = _independent_rows(sparse.hstack([A] + [B for _, B in blocks]).tocsr(), b, dependent=form.angle)
        data_forms.append((A[rows], b[rows], [(size, B[rows]) for size, B in blocks]))
    return _Program(columns, index, data_forms)


def _independent_rows(M, b: np.ndarray, dependent: bool) -> np.ndarray:
    """The rows of [M b] that the SDP needs: without the ones that are zero to rounding (the terms of θ an
    invariant storage cancels, whose float remainders are ~1e-17) and, where rows can depend on one another (the
    last form, whose half-angle Gram basis has cos² + sin² = 1 among its products), the ones the others imply.
    Only the proposal is built from fewer rows: the proof checks every term of every form."""
    import scipy.linalg

    magnitude = np.maximum(np.asarray(abs(M).max(axis=1).todense()).ravel(), np.abs(b))
    alive = np.flatnonzero(magnitude > 1e-12 * max(float(magnitude.max(initial=0.0)), 1e-300))
    if alive.size == 0 or not dependent:
        return alive
    augmented = np.hstack([M[alive].toarray(), b[alive, None]])
    _, R, pivots = scipy.linalg.qr(augmented.T, mode="economic", pivoting=True)
    diagonal = np.abs(np.diag(R))
    rank = int(np.sum(diagonal > 1e-10 * max(float(diagonal[0]), 1e-300)))
    return np.sort(alive[pivots[:rank]])


def _solve(program: _Program, layout: _Layout, tolerance: float, floor: float):
    """The least γ for which every Gram matrix is ⪰ floor·I: a floor above the proof's residuals makes the
    certificate strictly feasible, so that its exact check can pass."""
    import cvxpy as cp

    x = cp.Variable(program.size)
    constraints, grams = [], []
    for A, b, blocks in program.forms:
        expression = A @ x + b
        mine = []
        for size, B in blocks:
            G = cp.Variable((size, size), symmetric=True)
            mine.append(G)
            constraints.append(G - floor * np.eye(size) >> 0)
            expression = expression - B @ cp.reshape(G, (size * size,), order="C")
        constraints.append(expression == 0)
        grams.append(mine)
    problem = cp.Problem(cp.Minimize(x[0]), constraints)
    with warnings.catch_warnings():  # an inaccurate solve is reported by its status, below
        warnings.simplefilter("ignore", UserWarning)
        try:
            problem.solve(solver=cp.CLARABEL, tol_gap_abs=tolerance, tol_gap_rel=tolerance, tol_feas=tolerance)
        except cp.error.SolverError as exc:
            return {"status": f"solver error: {str(exc).splitlines()[0]}"}, None
    stats = problem.solver_stats
    info = {"status": problem.status, "iterations": getattr(stats, "num_iters", None),
            "solve_seconds": getattr(stats, "solve_time", None)}
    if problem.status != "optimal":  # anything else is no answer: no certificate is tried
        return info, None
    values = np.asarray(x.value, float)
    decisions = np.zeros(layout.multiplier_end)
    for var, targets in program.columns.items():
        decisions[var] = sum(values[t] * w for t, w in targets.items())
    return info, {"decisions": decisions, "grams": [[_symmetrised(G.value) for G in mine] for mine in grams]}


def _symmetrised(matrix) -> np.ndarray:
    matrix = np.asarray(matrix, float)
    return (matrix + matrix.T) / 2


def _tight_then_loose(program, layout, floor: float, solver: dict, label: str):
    """Clarabel at its usual 1e-8, then at 1e-7 when that does not end optimal (at 1e-10 these SDPs end
    'inaccurate' more often than not: measured on arm3 and the Panda); every status kept."""
    for tolerance in (1e-8, 1e-7):
        info, values = _solve(program, layout, tolerance, floor)
        solver[f"{label} (tolerance {tolerance:g})"] = info
        if values is not None:
            return info, values
    return info, None


# ----------------------------------------------------------------------------------------------------------------
# the proof


def _verify(gravity_chain, sign: int, decisions, grams, shift=None) -> tuple[bool, list]:
    """Every local form nonnegative wherever its variables can be, for the stated floats; (λ_k, ρ_k) per form."""
    old = flint.ctx.prec
    flint.ctx.prec = PRECISION_BITS
    try:
        num = _Numbers(gravity_chain, exact=True)
        layout = _layout(num)
        forms = _forms(num, sign, layout, None if shift is None else [arb_of(x) for x in shift])
        if len(decisions) != layout.multiplier_end or len(grams) != len(forms):
            return False, []
        values = {i: flint.arb(float(x)) for i, x in enumerate(decisions)}
        margins = []
        for form, mine in zip(forms, grams):
            blocks = [form.basis] + [small for _, small in form.constraints]
            factors = [None] + [condition for condition, _ in form.constraints]
            if len(mine) != len(blocks) or any(np.shape(G) != (len(z), len(z)) for G, z in zip(mine, blocks)):
                return False, margins
            residual = form.f.substitute(values, flint.arb(0))
            for G, z, factor in zip(mine, blocks, factors):
                G = np.asarray(G, float)
                if not np.array_equal(G, G.T):
                    return False, margins
                for key, entries in _gram_rows(z, factor).items():
                    total = residual.get(key, flint.arb(0))
                    for i, j, c in entries:
                        total = total - flint.arb(float(G[i, j])) * c
                    residual[key] = total
            rho = Fraction(0)
            for key, value in residual.items():
                exponents = key_exponents(key, _NV)
                if sum(exponents[i] for i in (*_W, _V)) != 2:
                    return False, margins  # not a quadratic form in w: the construction is broken
                weight = 1 if max(exponents[i] for i in (*_W, _V)) == 2 else Fraction(1, 2)
                rho += _upper_fraction(abs(value)) * weight
            G = np.asarray(mine[0], float)
            shifted = [[Fraction(float(G[i, j])) - (rho if i == j else 0) for j in range(len(G))] for i in range(len(G))]
            holds = ldl(shifted).positive_definite
            margins.append((float(np.linalg.eigvalsh(G)[0]), float(rho)))
            if not holds:
                return False, margins
            for S in mine[1:]:
                if not ldl([[Fraction(float(x)) for x in row] for row in np.asarray(S, float)]).positive_definite:
                    return False, margins
        return True, margins
    finally:
        flint.ctx.prec = old


def certify_gravity_bound(gravity_chain, sign: int = 1, *, floors: tuple = FLOORS, shift=None) -> GravityBound:
    """λmax(sign·∂τg/∂q(q) − Δ) ≤ bound for every configuration, proved, or inconclusive with the reason; Δ is
    diag(``shift``), exact numbers (sympy or Fraction) one per joint, 0 when not given. With sign −1 and Δ = K,
    λmin(K + ∂τg/∂q(q)) ≥ −bound for every q.

    The SDP's least γ with every Gram matrix ⪰ floor·I is tried for each floor in turn until its certificate
    checks. Every call is logged
    for an offline re-derivation (core.offline), which replays the logged certificate of the identical problem
    through the same checks and never solves."""
    shift = _exact_shift(gravity_chain, shift)
    key = _fingerprint(gravity_chain, sign, floors, shift)
    if recorded_certificates() is not None:
        return _replayed(gravity_chain, sign, key, shift)
    bound = _certified(gravity_chain, sign, floors, shift)
    record_solve({"problem": key, "kind": "joint-by-joint gravity certificate", "status": bound.status,
                  "certificate": bound.certificate})
    return bound


def _exact_shift(gravity_chain, shift):
    """The shift as sympy rationals, one per joint, or None where it is absent or zero."""
    if shift is None:
        return None
    values = [_rational(x) for x in shift]
    if len(values) != gravity_chain.n or any(v is None or not v.is_Rational for v in values):
        raise ValueError("the shift is one rational number per joint")
    return None if all(v == 0 for v in values) else values


def _rational(x):
    """An exact number as a sympy number (a float as the binary fraction it is); None for anything else."""
    if isinstance(x, sympy.Basic):
        return x
    if isinstance(x, (int, Fraction)):
        return sympy.Rational(Fraction(x).numerator, Fraction(x).denominator)
    if isinstance(x, float):
        return sympy.Rational(*Fraction(x).as_integer_ratio())
    return None


def _certified(gravity_chain, sign: int, floors: tuple, shift=None) -> GravityBound:
    started = time.perf_counter()
    num = _Numbers(gravity_chain, exact=False)
    layout = _layout(num)
    forms = _forms(num, sign, layout, None if shift is None else [float(x) for x in shift])
    program = _program(num, layout, forms)
    solver, margins, reasons = {}, [], []
    for floor in floors:
        info, values = _tight_then_loose(program, layout, floor, solver, f"least γ with Gram matrices ⪰ {floor:g}·I")
        if values is None:
            reasons.append(f"floor {floor:g}: the SDP ended {info['status']}")
            continue
        gamma = float(values["decisions"][0])
        holds, margins = _verify(gravity_chain, sign, values["decisions"], values["grams"], shift)
        if holds:
            certificate = {"sign": sign, "gamma": repr(gamma), "floor": repr(floor),
                           "shift": None if shift is None else [str(x) for x in shift],
                           "decisions": [repr(float(x)) for x in values["decisions"]],
                           "grams": [[_text(G) for G in mine] for mine in values["grams"]]}
            return GravityBound(sign, "proved", gamma, f"the SDP's least γ with every Gram matrix ⪰ {floor:g}·I",
                                margins, solver, certificate, time.perf_counter() - started)
        reasons.append(f"floor {floor:g}: the certificate does not check")
    return GravityBound(sign, "inconclusive", None, "; ".join(reasons) or "no floor tried", margins, solver, None,
                        time.perf_counter() - started)


def _text(matrix) -> list:
    return [[repr(float(x)) for x in row] for row in matrix]


def _matrix(rows) -> np.ndarray:
    return np.array([[float(x) for x in row] for row in rows], dtype=float)


def recheck_gravity_bound(gravity_chain, certificate: dict, shift=None) -> bool:
    """Repeat the proof of a stored certificate without a solver: True when every local form is nonnegative.
    ``shift`` is the problem's (the stored one is not trusted: it must be the same)."""
    shift = _exact_shift(gravity_chain, shift)
    stored = certificate.get("shift")
    if (None if shift is None else [str(x) for x in shift]) != stored:
        return False
    sign = int(certificate["sign"])
    decisions = [float(x) for x in certificate["decisions"]]
    if float(certificate["gamma"]) != decisions[0]:
        return False
    grams = [[_matrix(G) for G in mine] for mine in certificate["grams"]]
    return _verify(gravity_chain, sign, decisions, grams, shift)[0]


def _fingerprint(gravity_chain, sign: int, floors: tuple, shift=None) -> str:
    """SHA-256 of the problem's exact data: the chain's constants, gravity, the sign, the floors and the shift."""
    data = {"sign": sign, "floors": [repr(x) for x in floors], "gravity": str(gravity_chain.gravity.tolist()),
            **({} if shift is None else {"shift": [str(x) for x in shift]}),
            "chain": [[str(sympy.Matrix(m).tolist()) for m in (s.E0, s.Ec, s.Es, s.axis, s.origin, s.moment)]
                      + [str(s.mass)] for s in gravity_chain.steps]}
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def _replayed(gravity_chain, sign: int, key: str, shift=None) -> GravityBound:
    entry = recorded_solve(key)
    if entry is None:
        note_unrecorded("joint-by-joint gravity certificate")
        return GravityBound(sign, "inconclusive", None, "not recorded (offline replay)")
    record_solve(entry)
    certificate = entry.get("certificate")
    if not isinstance(certificate, dict):
        return GravityBound(sign, "inconclusive", None, f"recorded as {entry.get('status')} (offline replay)")
    try:
        holds = int(certificate["sign"]) == sign and recheck_gravity_bound(gravity_chain, certificate, shift)
        bound = float(certificate["gamma"])
    except (KeyError, TypeError, ValueError):
        holds = False
    if not holds:
        return GravityBound(sign, "inconclusive", None, "the recorded certificate does not check (offline replay)")
    return GravityBound(sign, "proved", bound, "the recorded certificate, checked again (offline replay)",
                        certificate=certificate,
                        solver={"solver": "none: replay of the recorded certificate (offline re-derivation)"})
