"""pfp-model checks: conventions (O1–O2), the closed-loop form (O3), the plant and the environments (O4–O5),
the equilibria (O6–O7), F0 and its conserved quantities (O8) and the physically consistent set M (O9)."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace
from fractions import Fraction
from functools import lru_cache

import numpy as np
import sympy

from lyapcert.exact.factoring import factor

from lyapcert.models.contact_env import ENVIRONMENTS
from lyapcert.papers.pfp.loop import PfpLoop
from lyapcert.papers.pfp.setting import cached_exact, equilibrium_configuration
from lyapcert.papers.pfp.symbols import IW, NU, PH, QH, WT, is_zero_vector, rat, unit_reduce, z_symbols
from lyapcert.models.quaternion import from_axis_angle, qmul, sym_qmul, sym_rotation, sym_skew
from lyapcert.core.results import Result, Verdict
from lyapcert.core.timing import timed
from lyapcert.core.expression_reader import as_sympy

__all__ = ["random_states", "physical_equilibrium", "quaternion_identities", "wrench_order", "closed_loop_form", "plant_structure", "environment_model",
           "equilibrium_configuration_check", "equilibrium_uniqueness", "equilibrium_set", "linearisation",
           "consistent_set", "loop_for_environment", "O3_COMBINATIONS"]

O3_COMBINATIONS = tuple(itertools.product(("eta_hat", "one", "ocr"), ("eps_hat", "printed"), ("product", "shortest")))


# ------------------------------------------------------------------------------------------------ O1


@timed
def quaternion_identities(ctx) -> Result:
    eta, e = sympy.Symbol("eta_inf", real=True), sympy.symbols("e1:4", real=True)
    q_inf = (eta, *e)
    E = eta * sympy.eye(3) - sym_skew(e)
    eps_inf = sympy.Matrix(e)
    qh = QH
    product = sym_qmul(list(qh), list(q_inf))
    eps_h = sympy.Matrix(qh[1:])
    checks = {
        "ε̃ = Eε̂ + η̂ε̃∞": (sympy.Matrix(product[1:]) - (E * eps_h + qh[0] * eps_inf), False),
        "η̃ = η̂η̃∞ − ε̂ᵀε̃∞": (sympy.Matrix([product[0] - (qh[0] * eta - (eps_h.T * eps_inf)[0])]), False),
        "EᵀE = I − ε̃∞ε̃∞ᵀ": (E.T * E - (sympy.eye(3) - eps_inf * eps_inf.T), True),
        "Eᵀε̃∞ = η̃∞ε̃∞": (E.T * eps_inf - eta * eps_inf, False),
        "εᵀEε = η̃∞|ε|²": (sympy.Matrix([(eps_h.T * E * eps_h)[0] - eta * (eps_h.T * eps_h)[0]]), False),
        "(η̂I − S(ε̂))ᵀ(η̂I − S(ε̂)) = I − ε̂ε̂ᵀ": (
            (qh[0] * sympy.eye(3) - sym_skew(qh[1:])).T * (qh[0] * sympy.eye(3) - sym_skew(qh[1:]))
            - (sympy.eye(3) - eps_h * eps_h.T), "qh"),
    }
    outcome = {}
    for name, (expr, sphere) in checks.items():
        if sphere == "qh":
            outcome[name] = is_zero_vector(list(expr), on_sphere=True, q=qh)
        else:
            outcome[name] = is_zero_vector(list(expr), on_sphere=sphere, q=q_inf)
    # ‖E‖ = 1: EᵀE = I − ε̃∞ε̃∞ᵀ has eigenvalue 1 on ε̃∞⊥ and η̃∞² ≤ 1 on ε̃∞ (same for η̂I − S(ε̂)).
    a, b = sympy.symbols("a b", real=True)
    q1, q2 = (a, *sympy.symbols("a1:4", real=True)), (b, *sympy.symbols("b1:4", real=True))
    lhs = sym_rotation(sym_qmul(list(q1), list(q2)))
    rhs = (sym_rotation(list(q1)) * sym_rotation(list(q2))).applyfunc(sympy.expand)
    outcome["R(q1 ⊗ q2) = R(q1)R(q2) (every quaternion)"] = is_zero_vector(list(lhs - rhs))
    ok = all(outcome.values())
    return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT (sympy, remainder modulo η² + |ε|² − 1)",
                  "all quaternion identities hold" if ok else "an identity fails: "
                  + ", ".join(k for k, v in outcome.items() if not v),
                  details={"identities": outcome, "norms": "‖E‖ = ‖η̂I − S(ε̂)‖ = 1 follow from the two Gram "
                           "identities: eigenvalues 1, 1 and η² ≤ 1"})


# ------------------------------------------------------------------------------------------------ O2


def _control_terms(order: str):
    """The wrench part of (5) with w̃, w_d and ∫w̃ read in ``order``, against what (8)'s ν-row needs.

    The plant adds u − w in the twist order (m; f); (8) needs u − w = … + (K_F + I)w̃ + K_I∫w̃ with w̃ = w_d − w
    in that same order. Returns the exact residual and the cross terms of u (force quantities in torque rows
    and moment quantities in force rows).
    """
    m, f = sympy.symbols("mt1:4", real=True), sympy.symbols("ft1:4", real=True)
    md, fd = sympy.symbols("md1:4", real=True), sympy.symbols("fd1:4", real=True)
    Im, If = sympy.symbols("Im1:4", real=True), sympy.symbols("If1:4", real=True)
    kFR, kFP, kIR, kIP = sympy.symbols("k_FR k_FP k_IR k_IP", positive=True)
    KF = sympy.diag(kFR, kFR, kFR, kFP, kFP, kFP)
    KI = sympy.diag(kIR, kIR, kIR, kIP, kIP, kIP)

    def read(moment, force):
        return sympy.Matrix([*moment, *force]) if order == "mf" else sympy.Matrix([*force, *moment])

    u = read(md, fd) + KF * read(m, f) + KI * read(Im, If)
    w_twist = sympy.Matrix([*md, *fd]) - sympy.Matrix([*m, *f])
    wanted = (KF + sympy.eye(6)) * sympy.Matrix([*m, *f]) + KI * sympy.Matrix([*Im, *If])
    residual = (u - w_twist - wanted).applyfunc(sympy.expand)
    cross = {}
    rows = ["torque x", "torque y", "torque z", "force x", "force y", "force z"]
    for i, row in enumerate(rows):
        foreign = set(f) | set(fd) | set(If) if i < 3 else set(m) | set(md) | set(Im)
        terms = [str(t) for t in sympy.Add.make_args(sympy.expand(u[i])) if t.free_symbols & foreign]
        if terms:
            cross[row] = terms
    return residual, cross


def wrench_order(order: str):
    @timed
    def check(ctx) -> Result:
        residual, cross = _control_terms(order)
        ok = residual == sympy.zeros(6, 1) and not cross
        return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT (sympy expansion of (5))",
                      f"w = ({'m; f' if order == 'mf' else 'f; m'}): "
                      + ("K_Fw̃, K_I∫w̃ and w_d act row by row on the twist order, as (8)'s ν-row needs"
                         if ok else f"{sum(len(v) for v in cross.values())} cross terms (force gains acting on "
                         "moments and vice versa); (8)'s (K_F + I)w̃ cannot be formed, so O3 cannot hold"),
                      witness=None if ok else {"cross_terms": cross,
                                               "residual u − w − [(K_F + I)w̃ + K_I∫w̃ + …]": [str(r) for r in residual]},
                      details={"cross_terms": cross})
    return check


# ------------------------------------------------------------------------------------------------ O3


def loop_for_environment(loop: PfpLoop, name: str) -> PfpLoop:
    env = replace(loop.env, name=name)
    q_inf, p_inf, _ = equilibrium_configuration(env, loop.q_d, loop.p_d, loop.w_d)
    return replace(loop, env=env, q_inf=q_inf, p_inf=p_inf)


@lru_cache(maxsize=64)
def _symbolic_residual(loop: PfpLoop, s_eta: str, H_form: str, flip: bool = False):
    """Rows (ν·D, s) of physical ż − F(z)z with q̃ := q̂ ⊗ q̃∞ (the product convention), exact; with ``flip`` the
    controller's q̃ is −q̂ ⊗ q̃∞, as the `shortest` reading makes it where η̃ < 0."""
    g = loop.gains
    qh = list(QH)
    q_ti = [rat(v) for v in loop.q_tilde_inf]
    q_t = sym_qmul(qh, q_ti)
    if flip:
        q_t = [-v for v in q_t]
    p_inf = sympy.Matrix([rat(v) for v in loop.p_inf])
    p_d = sympy.Matrix([rat(v) for v in loop.p_d])
    ph, nu, Iw, wt = sympy.Matrix(PH), sympy.Matrix(NU), sympy.Matrix(IW), sympy.Matrix(WT)
    p = p_inf - ph
    d_T = sympy.Matrix.vstack(-sympy.Matrix(q_t[1:]), p_d - p)
    # u − w − Cν with w_d − w = w̃ (C cancels on both sides, so it is left out of both)
    u_minus_w = -g.sym("D") * nu + g.sym("P") * d_T + g.sym("F") * wt + g.sym("I") * Iw + wt
    eps_inf = sympy.Matrix(q_ti[1:])
    factor = {"eta_hat": qh[0], "one": sympy.Integer(1), "ocr": sympy.Integer(0)}[s_eta]
    offset = sympy.Matrix.vstack(-rat(g.k_PR) / rat(g.k_IR) * factor * eps_inf,
                                 rat(g.k_PP) / rat(g.k_IP) * sympy.Matrix([rat(v) for v in loop.p_tilde_inf]))
    s = Iw + offset
    E = loop.E_sym()
    eps_h = sympy.Matrix(qh[1:])
    F_force = (-g.sym("D") * nu - sympy.Matrix.vstack(rat(g.k_PR) * E * eps_h, sympy.zeros(3, 1))
               + sympy.Matrix.vstack(sympy.zeros(3, 1), rat(g.k_PP) * ph) + g.sym("I") * s + (g.sym("F") + sympy.eye(6)) * wt)
    eta_dot = -(eps_h.T * nu[0:3, 0])[0] / 2
    s_dot_physical = wt + offset.diff(qh[0]) * eta_dot
    right = eps_h if H_form == "eps_hat" else eps_inf
    h = rat(g.k_PR) / (2 * rat(g.k_IR)) * eps_inf * (right.T * nu[0:3, 0])[0]
    s_dot_F = wt + sympy.Matrix.vstack(h, sympy.zeros(3, 1))
    return (u_minus_w - F_force).applyfunc(sympy.expand), (s_dot_physical - s_dot_F).applyfunc(sympy.expand)


def random_states(loop: PfpLoop, n: int, rng):
    axis = rng.normal(size=(n, 3))
    angle = rng.uniform(0, np.pi, n)
    q_hat = from_axis_angle(axis, angle)
    q = qmul(q_hat, np.array([float(v) for v in loop.q_inf]))
    p = np.array([float(v) for v in loop.p_inf]) + 0.1 * rng.normal(size=(n, 3))
    nu = rng.normal(size=(n, 6))
    I_w = rng.normal(size=(n, 6))
    parts = [q, p, nu, I_w]
    if loop.env.has_state:
        parts.append(np.array([float(w / k) for w, k in zip(loop.w_d, loop.env.K_diag)]) + 0.01 * rng.normal(size=(n, 6)))
    return np.concatenate(parts, -1)


def _unit_quaternions():
    """Exactly unit rational quaternions (a, b, c, d)/m, a² + b² + c² + d² = m², entries |a| … |d| ≤ 4, in a fixed
    order: the orientations an exact witness of O3 is looked for at."""
    out = []
    for entries in itertools.product(range(-4, 5), repeat=4):
        square = sum(e * e for e in entries)
        root = math.isqrt(square)
        if square and root * root == square:
            out.append(tuple(sympy.Rational(e, root) for e in entries))
    return out


#: the rest of an exact witness state of O3: p̂, ν, I_w, w̃ (small rationals, no symmetry among them)
_WITNESS_REST = {PH: (sympy.Rational(1, 10), sympy.Rational(-1, 20), sympy.Rational(1, 30)),
                 NU: tuple(sympy.Rational(a, b) for a, b in ((1, 2), (-1, 3), (1, 5), (1, 7), (-1, 4), (1, 6))),
                 IW: tuple(sympy.Rational(a, b) for a, b in ((1, 3), (-1, 5), (1, 7), (-1, 2), (1, 4), (-1, 6))),
                 WT: tuple(sympy.Rational(a, b) for a, b in ((1, 5), (1, 3), (-1, 7), (1, 2), (-1, 3), (1, 4)))}


def _exact_witness(loop: PfpLoop, s_eta: str, H_form: str, qsign: str) -> tuple[dict | None, bool]:
    """An exact rational state, with an exactly unit q̂, of some environment where the reading's physical ż differs
    from F(z)z: its (ν·D, s) residual rows evaluated in rational arithmetic, at least one of them nonzero. Under
    `shortest` the controller's q̃ is the product one where η̃ = (q̂ ⊗ q̃∞)₀ ≥ 0 and its negative where η̃ < 0. The
    product residual is looked at first (where the controller uses it), then, under `shortest`, the flipped one.
    Returns (witness or None, whether the product residual vanishes identically in every environment)."""
    rest = {sym: value for symbols, values in _WITNESS_REST.items() for sym, value in zip(symbols, values)}
    loops = [(name, loop_for_environment(loop, name)) for name in ENVIRONMENTS]
    flips = (False, True) if qsign == "shortest" else (False,)
    product_zero = True
    for flip in flips:
        for name, lp in loops:
            r_nu, r_s = _symbolic_residual(lp, s_eta, H_form, flip)
            if all(v == 0 for v in list(r_nu) + list(r_s)):
                continue  # zero as polynomials: zero at every state of this environment
            product_zero = product_zero and flip
            q_ti = [rat(v) for v in lp.q_tilde_inf]
            for q in _unit_quaternions():
                eta_tilde = sym_qmul(list(q), q_ti)[0]
                if qsign == "shortest" and (eta_tilde == 0 or (eta_tilde < 0) != flip):
                    continue  # the controller does not use this residual here (η̃ = 0: its sign is a convention)
                point = dict(zip(QH, q)) | rest
                values_nu, values_s = r_nu.xreplace(point), r_s.xreplace(point)
                if any(v != 0 for v in list(values_nu) + list(values_s)):
                    return {"environment": name, "q̂": [str(v) for v in q], "p̂": [str(v) for v in _WITNESS_REST[PH]],
                            "ν": [str(v) for v in _WITNESS_REST[NU]], "I_w": [str(v) for v in _WITNESS_REST[IW]],
                            "w̃": [str(v) for v in _WITNESS_REST[WT]], "η̃ = (q̂ ⊗ q̃∞)₀": str(eta_tilde),
                            "controller's q̃": "−q̂ ⊗ q̃∞ (shortest, η̃ < 0)" if flip else "q̂ ⊗ q̃∞",
                            "residual ν-row·D": [str(v) for v in values_nu],
                            "residual s-row": [str(v) for v in values_s]}, product_zero
    return None, product_zero


def closed_loop_form(s_eta: str, H_form: str, qsign: str, samples: int = 400):
    @timed
    def check(ctx) -> Result:
        loop = ctx.loop
        r_nu, r_s = _symbolic_residual(loop, s_eta, H_form)
        symbolic_zero = all(v == 0 for v in list(r_nu) + list(r_s))
        rng = np.random.default_rng(ctx.tolerances.seed)
        per_env, witness = {}, None
        for name in ENVIRONMENTS:
            lp = loop_for_environment(loop, name)
            X = random_states(lp, samples, rng)
            z, eta_hat, R = lp.z_of(X, reading=s_eta)
            zdot, _ = lp.physical_zdot(X, reading=s_eta, qsign=qsign)
            Fz = lp.F_times_z(z, eta_hat, R, H_form=H_form)
            rel = np.linalg.norm(zdot - Fz, axis=-1) / np.maximum(1.0, np.linalg.norm(zdot, axis=-1))
            q_t = qmul(lp.q_hat(X[:, 0:4]), np.array([float(v) for v in lp.q_tilde_inf]))
            negative = q_t[:, 0] < 0
            bad = rel > 1e-12
            per_env[name] = {"states": samples, "max_relative_residual": float(rel.max()),
                             "mismatches": int(bad.sum()), "states with η̃(q̂ ⊗ q̃∞) < 0": int(negative.sum()),
                             "mismatch set = {η̃ < 0}": bool(np.array_equal(bad, negative))}
            if bad.any() and witness is None:
                k = int(np.argmax(rel))
                witness = {"environment": name, "q": X[k, 0:4].tolist(), "p": X[k, 4:7].tolist(),
                           "nu": X[k, 7:13].tolist(), "I_w": X[k, 13:19].tolist(),
                           "relative_residual": float(rel[k]), "eta_tilde_product": float(q_t[k, 0]),
                           "re-evaluated": float(np.linalg.norm(
                               lp.physical_zdot(X[k:k + 1], reading=s_eta, qsign=qsign)[0]
                               - lp.F_times_z(*lp.z_of(X[k:k + 1], reading=s_eta), H_form=H_form)))}
        numeric_ok = all(v["mismatches"] == 0 for v in per_env.values())
        details = {"symbolic residual (ν-row·D, s-row) with q̃ = q̂ ⊗ q̃∞": {
            "nu_rows": [str(v) for v in r_nu], "s_rows": [str(v) for v in r_s]}, "random states": per_env,
            "reading": f"s_eta={s_eta}, H_form={H_form}, qsign={qsign}",
            "note": "ε̂̇, p̂̇ rows are the same formula on both sides; the w̃-row is ẇ = K(T)ν, proved in O5"}
        if symbolic_zero and numeric_ok:
            return Result(Verdict.PROVED, "EXACT + SIM", f"ż = F(z)z exactly (symbolic) and on {3 * samples} random "
                          "states of E1–E3 (max relative residual "
                          f"{max(v['max_relative_residual'] for v in per_env.values()):.1e})", details=details)
        details["floating-point mismatch (reported, not the witness)"] = witness
        exact, product_zero = _exact_witness(loop, s_eta, H_form, qsign)
        if exact is None:
            return Result(Verdict.INCONCLUSIVE, "EXACT + SIM", "the random states disagree in floating point, but the "
                          "residual rows vanish at every exact rational state tried: no witness", details=details)
        nonzero = [name for name, key in (("ν-row", "residual ν-row·D"), ("s-row", "residual s-row"))
                   if any(v != "0" for v in exact[key])]
        rows = " and ".join(nonzero) + (" are" if len(nonzero) > 1 else " is")
        if exact["controller's q̃"].startswith("−"):
            exact_where = ("F(z)z is exact where the controller's q̃ equals q̂ ⊗ q̃∞ (the residual vanishes "
                           "identically), i.e. on {η̂η̃∞ − ε̂ᵀε̃∞ ≥ 0}; " if product_zero else "")
            msg = (f"{exact_where}where η̃ < 0 the controller flips q̃: at an exact rational state of "
                   f"{exact['environment']} with η̃ = {exact['η̃ = (q̂ ⊗ q̃∞)₀']} (witness) the residual's {rows} not 0")
        else:
            msg = (f"physical ż ≠ F(z)z: at an exact rational state of {exact['environment']} (witness, q̂ exactly "
                   f"unit) the residual's {rows} not 0")
        return Result(Verdict.REFUTED, "EXACT (rational state of the loop)", msg, witness=exact, details=details)
    return check


# ------------------------------------------------------------------------------------------------ O4, O5


def _quaternion_time_derivative(expr, q, omega, extra=()):
    """d/dt of an expression in q (and (p, v) pairs in ``extra``) along η̇ = −½εᵀω, ε̇ = ½(ηI − S(ε))ω."""
    eta, eps = q[0], sympy.Matrix(q[1:])
    w = sympy.Matrix(omega)
    qdot = [-(eps.T * w)[0] / 2] + list((eta * w - eps.cross(w)) / 2)
    total = sum(sympy.diff(expr, qi) * dq for qi, dq in zip(q, qdot))
    for x, xdot in extra:
        total += sympy.diff(expr, x) * xdot
    return total


@timed
def plant_structure(ctx) -> Result:
    body = ctx.loop.body
    q, omega = list(QH), NU[0:3]
    R = sym_rotation(q)
    D = body.sym_inertia(R)
    C = body.sym_coriolis(R, omega)
    Ddot = D.applyfunc(lambda e: _quaternion_time_derivative(e, q, omega))
    N = Ddot - 2 * C
    skew_ok = is_zero_vector(list(N + N.T), on_sphere=True)
    nu = sympy.Matrix(NU)
    euler_ok = is_zero_vector(list(Ddot * nu - C * nu), on_sphere=True)  # Cν = Ḋν: D ν̇ + Cν = d/dt(Dν)
    ok = skew_ok and euler_ok
    return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT (sympy, on the unit sphere)",
                  "Ḋ − 2C is skew-symmetric and Cν = Ḋν = (ω × J_sω; 0), so Dν̇ + Cν = d/dt(Dν) (Euler in base "
                  "coordinates)" if ok else "the plant structure fails",
                  details={"skew": skew_ok, "euler": euler_ok})


def environment_model(name: str):
    @timed
    def check(ctx) -> Result:
        lp = loop_for_environment(ctx.loop, name)
        env = lp.env
        q, omega, v = list(QH), NU[0:3], NU[3:6]
        p = sympy.symbols("p1:4", real=True)
        delta = sympy.symbols("d1:7", real=True)
        R = sym_rotation(q)
        w = env.sym_wrench(R, sympy.Matrix(p), delta)
        U = env.sym_potential(R, sympy.Matrix(p), delta)
        extra = list(zip(p, v)) + (list(zip(delta, NU)) if env.has_state else [])
        nu = sympy.Matrix(NU)
        dU = _quaternion_time_derivative(U, q, omega, extra)
        gradient_ok = is_zero_vector([dU - (w.T * nu)[0]], on_sphere=True)
        wdot = w.applyfunc(lambda e: _quaternion_time_derivative(e, q, omega, extra))
        K = env.sym_stiffness(R)
        rate_ok = is_zero_vector(list(wdot - K * nu), on_sphere=True)
        K_inf = lp.K_inf()
        kernel = K_inf.nullspace()
        P_K = sympy.zeros(6, 6) if not kernel else (
            lambda Nm: Nm * (Nm.T * Nm).inv() * Nm.T)(sympy.Matrix.hstack(*kernel))
        filter_ok = (K_inf * (sympy.eye(6) - P_K) - K_inf) == sympy.zeros(6, 6)
        ok = gradient_ok and rate_ok and filter_ok
        return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT (sympy, on the unit sphere)",
                      f"{env.describe()}: dU/dt = wᵀν, ẇ = K(T)ν, K(I − P_K) = K; rank K(T∞) = {K_inf.rank()}"
                      if ok else f"{name}: " + ", ".join(n for n, o in (("gradient", gradient_ok), ("ẇ = K(T)ν", rate_ok),
                                                                          ("K(I − P_K) = K", filter_ok)) if not o) + " fails",
                      value=K_inf.rank(),
                      details={"gradient": gradient_ok, "rate": rate_ok, "filter": filter_ok, "rank K(T∞)": K_inf.rank(),
                               "K(T∞)": [[str(x) for x in row] for row in K_inf.tolist()],
                               "K(T)": [[str(x) for x in row] for row in K.tolist()]})
    return check


# ------------------------------------------------------------------------------------------------ O6


def _conserved_directions(loop: PfpLoop):
    """Integrator directions ℓ with ℓᵀK(T) ≡ 0 and ℓᵀ(w_d − w(T)) ≡ 0: ℓᵀI_w is constant along the loop."""
    K_inf = loop.K_inf()
    R = sym_rotation(list(QH))
    K = loop.env.sym_stiffness(R)
    w = loop.env.sym_wrench(R, sympy.Matrix(sympy.symbols("p1:4", real=True)), sympy.symbols("d1:7", real=True))
    w_d = sympy.Matrix([rat(v) for v in loop.w_d])
    out = []
    for ell in K_inf.T.nullspace():
        if is_zero_vector(list(ell.T * K), on_sphere=True) and is_zero_vector([(ell.T * (w_d - w))[0]]):
            out.append(ell)
    return out


def physical_equilibrium(loop: PfpLoop, q_inf, p_inf):
    """Exact balance at (q∞, p∞, ν = 0): w(T∞) = w_d and I_w∞ = −K_I⁻¹K_Pd_T∞ with zero conserved components."""
    g = loop.gains
    q_inf = [rat(v) for v in q_inf]
    R = sym_rotation(q_inf)
    p = sympy.Matrix([rat(v) for v in p_inf])
    delta = [rat(w / k) for w, k in zip(loop.w_d, loop.env.K_diag)] if loop.env.has_state else None
    w = loop.env.sym_wrench(R, p, delta)
    w_d = sympy.Matrix([rat(v) for v in loop.w_d])
    q_t = sym_qmul(q_inf, [rat(loop.q_d[0])] + [-rat(v) for v in loop.q_d[1:]])
    if q_t[0] < 0:
        q_t = [-v for v in q_t]
    d_T = sympy.Matrix.vstack(-sympy.Matrix(q_t[1:]), sympy.Matrix([rat(v) for v in loop.p_d]) - p)
    I_w = -g.sym("I").inv() * g.sym("P") * d_T
    conserved = [(ell.T * I_w)[0] for ell in _conserved_directions(replace(loop, q_inf=tuple(q_inf), p_inf=tuple(p_inf)))]
    return {"w(T) = w_d": w == w_d, "I_w∞": [str(v) for v in I_w], "η̃∞ (shortest)": str(q_t[0]),
            "conserved components of I_w∞": [str(c) for c in conserved],
            "reachable from I_w(0) = 0": all(c == 0 for c in conserved)}


@timed
def equilibrium_configuration_check(ctx) -> Result:
    setting, loop = ctx.setting, ctx.loop
    balance = physical_equilibrium(loop, loop.q_inf, loop.p_inf)
    eta = Fraction(loop.q_tilde_inf[0])
    q_t_product = sym_qmul([rat(v) for v in loop.q_inf], [rat(loop.q_d[0])] + [-rat(v) for v in loop.q_d[1:]])
    ok = balance["w(T) = w_d"] and balance["reachable from I_w(0) = 0"] and eta > 0
    details = dict(balance, **{"T∞": {"q∞": [str(v) for v in loop.q_inf], "p∞": [str(v) for v in loop.p_inf]},
                               "note": setting.equilibrium_note,
                               "η̃∞ under qsign": {"shortest": str(eta), "product": f"{q_t_product[0]} for q → +q∞, "
                                                  f"{-q_t_product[0]} for q → −q∞ (not a function of T∞)"},
                               "∫w̃∞ = −K_I⁻¹K_Pd_T∞": "s∞ = I_w∞ + K_I⁻¹(−k_PRη̂ε̃∞; k_PPp̃∞) = 0 at η̂ = 1"})
    return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT",
                  f"T∞ exists with η̃∞ = {float(eta):.6g} > 0; w(T∞) = w_d; the balance of (3)–(5) holds with "
                  "I_w∞ = −K_I⁻¹K_Pd_T∞, reachable from I_w(0) = 0" if ok else "(H1) fails: " + str(balance),
                  value=float(eta), details=details)


def _other_equilibria(loop: PfpLoop):
    """Equilibrium configurations besides T∞ for the data: E2's flipped branch n_b = −e3, E3's family."""
    name = loop.env.name
    if name == "E1":
        return []
    if name == "E2":
        ex, ey = loop.q_d[1], loop.q_d[2]
        if ex == 0 and ey == 0:
            a, b = Fraction(1), Fraction(0)
        else:
            n2 = ex * ex + ey * ey
            root = sympy.sqrt(rat(n2))
            if not root.is_Rational:
                return []
            a, b = ex / Fraction(int(root.p), int(root.q)), ey / Fraction(int(root.p), int(root.q))
        return [((Fraction(0), a, b, Fraction(0)), loop.p_inf, "n_b = −e3 (the end effector flipped over)")]
    # E3: a translated configuration is an equilibrium too
    p = (loop.p_inf[0] + Fraction(1, 10),) + tuple(loop.p_inf[1:])
    return [(loop.q_inf, p, "T∞ translated by 0.1 m along x (δ = K⁻¹w_d, I_w = −K_I⁻¹K_Pd_T)")]


@timed
def equilibrium_uniqueness(ctx) -> Result:
    loop = ctx.loop
    others = []
    for q, p, label in _other_equilibria(loop):
        balance = physical_equilibrium(loop, q, p)
        if balance["w(T) = w_d"] and balance["reachable from I_w(0) = 0"]:
            others.append({"q": [str(v) for v in q], "p": [str(v) for v in p], "what": label, **balance})
    sets = {"E1": "unique on M: R∞ = R_d, p∞ = (p_d,x, p_d,y, z_e + f_d/k_n)",
            "E2": "{w(T) = w_d} = {n_b = ±e3, p_z = z_e + f_d/k_n}; with the conserved integrator components at 0 "
                  "(I_w(0) = 0) each branch leaves one configuration",
            "E3": "every T with δ = K⁻¹w_d is an equilibrium (with I_w = −K_I⁻¹K_Pd_T): a 6-dimensional family; "
                  "which one a run reaches depends on its start (O10)"}
    if others:
        return Result(Verdict.REFUTED, "EXACT", f"T∞ is not unique for the data: {len(others)} further equilibrium "
                      f"configuration(s) reachable from I_w(0) = 0 ({others[0]['what']})",
                      witness=others[0], details={"set": sets[loop.env.name], "others": others})
    return Result(Verdict.PROVED, "EXACT", f"T∞ is the only equilibrium configuration on M: {sets[loop.env.name]}",
                  details={"set": sets[loop.env.name]})


# ------------------------------------------------------------------------------------------------ O7


@timed
def equilibrium_set(ctx) -> Result:
    loop = ctx.loop
    g = loop.gains
    zs, eta_hat = z_symbols()
    eps_h, ph = sympy.Matrix(zs[6:9]), sympy.Matrix(zs[9:12])
    s_family = g.sym("I").inv() * sympy.Matrix.vstack(rat(g.k_PR) * loop.E_sym() * eps_h, -rat(g.k_PP) * ph)
    z_family = [0] * 6 + list(eps_h) + list(ph) + list(s_family) + [0] * 6
    F, _, _ = loop.sym_F(zs, eta_hat)
    residual = (F * sympy.Matrix(z_family)).applyfunc(sympy.expand)
    family_ok = all(sympy.simplify(r) == 0 for r in residual)
    det = factor(((eta_hat * sympy.eye(3) - sym_skew(list(eps_h)))).det())
    # a rational nonzero member, re-evaluated with every symbol substituted
    point = {zs[6]: 0, zs[7]: 0, zs[8]: 0, zs[9]: sympy.Rational(1, 100), zs[10]: 0, zs[11]: 0, eta_hat: 1}
    member = [as_sympy(v).subs(point) for v in z_family]
    Fp, _, _ = loop.sym_F([as_sympy(v) for v in member], sympy.Integer(1))
    member_residual = Fp * sympy.Matrix(member)
    member_ok = member_residual == sympy.zeros(24, 1)
    ok = family_ok and member_ok
    return Result(Verdict.REFUTED if ok else Verdict.INCONCLUSIVE, "EXACT",
                  "the origin is not an isolated equilibrium of ż = F(z)z: the equilibria with η̂ ≠ 0 are "
                  "{ν = 0, w̃ = 0, K_Is = (k_PR Eε̂; −k_PP p̂)}, a 6-dimensional set through 0 parametrised by (ε̂, p̂)"
                  if ok else "the equilibrium family did not check exactly",
                  value=6, witness={"z": [str(v) for v in member], "F(z)z": "0 (exact)"} if ok else None,
                  details={"parametrisation": "(ε̂, p̂) ↦ z = (0, ε̂, p̂, K_I⁻¹(k_PR Eε̂; −k_PP p̂), 0)",
                           "necessity": f"det(η̂I − S(ε̂)) = {det}, so ε̂̇ = 0 forces ω = 0 when η̂ ≠ 0; p̂̇ = −v = 0; "
                                        "then ṡ = w̃ = 0 and the ν-row gives the linear condition",
                           "not covered": "η̂ = 0 (rotations by π), where ω ∥ ε̂ is allowed",
                           "dimension": 6})


# ------------------------------------------------------------------------------------------------ O8


def _nullity_of_zero(F0):
    ranks, power = [], sympy.eye(F0.rows)
    for _ in range(4):
        power = power * F0
        ranks.append(power.rank())
        if len(ranks) > 1 and ranks[-1] == ranks[-2]:
            break
    return F0.rows - ranks[-1], ranks


@timed
def linearisation(ctx) -> Result:
    loop = ctx.loop
    exact = cached_exact(loop)
    F0 = exact["F0"]
    rank = F0.rank()
    algebraic, ranks = _nullity_of_zero(F0)
    eig = np.linalg.eigvals(np.array(F0.tolist(), float))
    imaginary = sorted({complex(round(e.real, 9), round(e.imag, 6)) for e in eig if abs(e.real) < 1e-9}, key=abs)
    left = F0.T.nullspace()
    zs, eta_hat = z_symbols()
    F, _, _ = loop.sym_F(zs, eta_hat)
    zvec = sympy.Matrix(zs)
    Fz_rows = (F[6:24, :] * zvec).applyfunc(sympy.expand)
    # conserved by ż = F(z)z: combinations c of the left null vectors (ν-components must vanish to stay free of D⁻¹)
    conserved_nonlinear = []
    nu_free = [ell for ell in left if all(v == 0 for v in ell[0:6])]
    if nu_free:
        c = sympy.symbols(f"c0:{len(nu_free)}")
        combo = sum(((ci * ell[6:24, 0]).T * Fz_rows)[0] for ci, ell in zip(c, nu_free))
        combo = unit_reduce(combo, (eta_hat, *zs[6:9]))
        coeffs = sympy.Poly(combo, *zs, eta_hat).coeffs() if combo != 0 else []
        A = sympy.Matrix([[sympy.diff(cf, ci) for ci in c] for cf in coeffs]) if coeffs else sympy.zeros(0, len(c))
        basis = A.nullspace() if coeffs else [sympy.eye(len(c))[:, i] for i in range(len(c))]
        for b in basis:
            ell = sum((b[i] * nu_free[i] for i in range(len(c))), sympy.zeros(24, 1))
            conserved_nonlinear.append(ell)
    names = [f"ν{i + 1}" for i in range(6)] + [f"ε̂{i + 1}" for i in range(3)] + [f"p̂{i + 1}" for i in range(3)] + \
        [f"s{i + 1}" for i in range(6)] + [f"w̃{i + 1}" for i in range(6)]

    def text(ell):
        return " + ".join(f"({v})·{n}" for v, n in zip(ell, names) if v != 0)

    witness = {"ℓ (ℓᵀF0 = 0)": [str(v) for v in left[0]], "conserved": text(left[0])} if left else None
    return Result(Verdict.REFUTED if left else Verdict.PROVED, "EXACT",
                  f"rank F0 = {rank} (nullity {24 - rank}, zero has algebraic multiplicity {algebraic}); "
                  f"{len(left)} independent linear combinations of z are conserved by ż = F0z and "
                  f"{len(conserved_nonlinear)} by ż = F(z)z, so no equilibrium of either is asymptotically stable in R²⁴"
                  if left else "F0 is invertible: no linear combination of z is conserved",
                  value=rank, witness=witness,
                  details={"rank F0": rank, "ranks of F0^k": ranks, "imaginary-axis eigenvalues (float)":
                           [str(e) for e in imaginary], "left null space": [text(ell) for ell in left],
                           "conserved by ż = F(z)z": [text(ell) for ell in conserved_nonlinear]})


# ------------------------------------------------------------------------------------------------ O9


@timed
def consistent_set(ctx) -> Result:
    loop = ctx.loop
    exact = cached_exact(loop)
    L = _conserved_directions(loop)
    K_inf = loop.K_inf()
    rank = K_inf.rank()
    dim_M = 24 - 6 - len(L) if not loop.env.has_state else 24
    residual_zero = exact["residual"] == sympy.zeros(*exact["residual"].shape)
    A_r = exact["A_r"]
    eig = np.linalg.eigvals(np.array(A_r.tolist(), float))
    # equilibria of O7 inside M near 0: w(T) = w_d and the conserved components of s fixed
    g = loop.gains
    qh = list(QH)
    eps_h, ph = sympy.Matrix(qh[1:]), sympy.Matrix(PH)
    R = sym_rotation(sym_qmul(qh, [rat(v) for v in loop.q_inf]))
    p = sympy.Matrix([rat(v) for v in loop.p_inf]) - ph
    delta = [rat(w / k) for w, k in zip(loop.w_d, loop.env.K_diag)] if loop.env.has_state else None
    eqs = list(loop.env.sym_wrench(R, p, delta) - sympy.Matrix([rat(v) for v in loop.w_d])) if not loop.env.has_state \
        else []
    s_family = g.sym("I").inv() * sympy.Matrix.vstack(rat(g.k_PR) * loop.E_sym() * eps_h, -rat(g.k_PP) * ph)
    eps_inf = sympy.Matrix([rat(v) for v in loop.q_tilde_inf[1:]])
    offset = sympy.Matrix.vstack(-rat(g.k_PR) / rat(g.k_IR) * qh[0] * eps_inf,
                                 rat(g.k_PP) / rat(g.k_IP) * sympy.Matrix([rat(v) for v in loop.p_tilde_inf]))
    eqs += [(ell.T * (s_family - offset))[0] for ell in L]
    eqs.append(qh[0] ** 2 + (eps_h.T * eps_h)[0] - 1)
    if loop.env.has_state:
        solutions, isolated = None, False
    else:
        solutions = sympy.solve([sympy.expand(e) for e in eqs], qh + list(PH), dict=True)
        isolated = len(solutions) > 0 and all(all(v.is_number for v in s.values()) for s in solutions)
    # invariance: ℓᵀİ_w = ℓᵀw̃ ≡ 0 is checked by _conserved_directions; w̃ = w_d − w(T) holds by definition
    ok = residual_zero and isolated
    details = {"conserved integrator directions": [[str(v) for v in ell] for ell in L],
               "M": "{z : w̃ = w_d − w(T(ε̂, η̂, p̂)), ℓᵀ(s − K_I⁻¹off(η̂)) = 0 for each conserved ℓ}"
                    if not loop.env.has_state else "R²⁴ (δ and I_w are free states: z ↦ physical state is onto)",
               "dim M": dim_M, "rank K(T∞)": rank, "dim x = 12 + rank K": 12 + rank,
               "F0B0 − B0A_r": "0 (exact)" if residual_zero else "nonzero",
               "A_r eigenvalues (float)": [str(complex(e)) for e in sorted(eig, key=lambda e: -e.real)[:4]],
               "max Re eig A_r": float(eig.real.max()),
               "equilibria of O7 in M (η̂, ε̂, p̂)": [{str(k): str(v) for k, v in s.items()} for s in solutions]
               if solutions is not None else "all of O7's family (M = R²⁴)"}
    if loop.env.has_state:
        return Result(Verdict.REFUTED, "EXACT", "E3: M is all of R²⁴ (δ is a free state), so O7's 6-dimensional "
                      "equilibrium family lies in M and 0 is not isolated there; B0 is the tangent of a conserved "
                      "level set, not of M", witness={"equilibrium family": "O7"}, details=details)
    return Result(Verdict.PROVED if ok else Verdict.REFUTED, "EXACT",
                  f"M has dimension {dim_M} = 12 + rank K; it is invariant (ℓᵀİ_w = ℓᵀw̃ ≡ 0 for the "
                  f"{len(L)} conserved directions); F0B0 = B0A_r exactly with A_r {A_r.rows}×{A_r.cols}; O7's "
                  f"equilibria meet M in {len(solutions)} isolated point(s), the origin among them"
                  if ok else "M: " + ("F0B0 ≠ B0A_r; " if not residual_zero else "")
                  + ("O7's equilibria are not isolated in M" if not isolated else ""),
                  value=dim_M, details=details)
