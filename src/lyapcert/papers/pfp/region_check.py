"""O22: V > 0 and V̇ < 0 on box ∩ M for a quadratic certificate, with V̇ from the physical model.

States of M are sampled through the physical state: R̂ (angle ≤ a), p̂ (|·|∞ ≤ b), ν (|·|∞ ≤ c) and
s_r (|·|∞ ≤ d), with I_w = U_Ks_r − K_I⁻¹off(η̂), so the conserved integrator components are zero.
Interior and boundary samples are seeded. A sampled state with V̇ ≥ 0 (or V ≤ 0) in floating point is a
witness only once V̇ (or V) is re-evaluated there at 60 digits from the exact reconstruction ż = F(z)z of
the sympy model (``certified_region.rate_at``), never from the compiled formula, at a point of the box where
the controller's η̃ > 0 (there its `shortest` quaternion is the product one, and the reconstruction is the
physical loop: pfp-model O3). Unconfirmed, it leaves the check inconclusive. Rigorous cover of the
15-dimensional box is out of reach (2¹⁵ cells before any refinement), so a clean sample is at most
holds-numerically.
"""

from __future__ import annotations

import numpy as np
import sympy

from lyapcert.core.errors import ModelError
from lyapcert.papers.pfp.lyapunov import lyapunov_rate, lyapunov_value
from lyapcert.papers.pfp.setting import cached_exact
from lyapcert.models.quaternion import from_axis_angle, qmul
from lyapcert.core.results import Result, Verdict

__all__ = ["BOXES", "sample_box", "region_check"]

BOXES = {"box1": (0.6, 0.1, 1.0, 1.0), "box2": (1.2, 0.2, 3.0, 2.0)}


def sample_box(loop, box, n: int, rng, boundary: bool):
    """Physical states X of box ∩ M, and their points Y = (ν, ε̂, p̂, s_r) of M's chart."""
    a, b, c, d = box
    U = np.array(cached_exact(loop)["U"].tolist(), float)
    r = U.shape[1]
    axis = rng.normal(size=(n, 3))
    angle = a * rng.uniform(0, 1, n) ** (1 / 3)
    ph = rng.uniform(-b, b, (n, 3))
    nu = rng.uniform(-c, c, (n, 6))
    sr = rng.uniform(-d, d, (n, r))
    if boundary:
        group = rng.integers(0, 4, n)
        angle = np.where(group == 0, a, angle)
        for g, arr, bound in ((1, ph, b), (2, nu, c), (3, sr, d)):
            rows = np.flatnonzero(group == g)
            cols = rng.integers(0, arr.shape[1], rows.size)
            arr[rows, cols] = bound * rng.choice([-1.0, 1.0], rows.size)
    q_hat = from_axis_angle(axis, angle)
    q = qmul(q_hat, np.array([float(v) for v in loop.q_inf]))
    p = np.array([float(v) for v in loop.p_inf]) - ph
    I_w = sr @ U.T - loop.offset(q_hat[:, 0])
    parts = [q, p, nu, I_w]
    if loop.env.has_state:
        raise ModelError("O22 samples M of E1/E2; with E3 M is all of R²⁴")
    return np.concatenate(parts, -1), np.concatenate([nu, q_hat[:, 1:4], ph, sr], -1)


def _evaluate(loop, params, X):
    z, eta, R = loop.z_of(X)
    zdot, eta_dot = loop.physical_zdot(X)
    return lyapunov_value(loop, params, z, eta, R), lyapunov_rate(loop, params, z, eta, R, zdot, eta_dot), z


#: how many sampled states with V̇ ≥ 0 (or V ≤ 0) in floating point are re-evaluated at 60 digits, worst first
CANDIDATES = 10


def _in_box(values: dict, box) -> bool:
    """Is the re-evaluated (rationalised) point still in the box? Its coordinates moved by at most 1e-12."""
    a, b, c, d = box
    y = values["point"]
    eps = sympy.Matrix(y[6:9])
    return (sympy.N((eps.T * eps)[0, 0], 30) <= sympy.N(sympy.sin(sympy.Rational(a) / 2) ** 2, 30)
            and all(abs(v) <= b for v in y[9:12]) and all(abs(v) <= c for v in y[0:6])
            and all(abs(v) <= d for v in y[12:]))


def _confirmed(loop, params, Y, candidates, box, rate: bool):
    """The first candidate (an index into Y) whose 60-digit re-evaluation shows V̇ ≥ 0 (``rate``) or V ≤ 0 with
    η̃ > 0, inside the box; (index, values) or (None, what was tried)."""
    from lyapcert.papers.pfp.certified_region import rate_at
    from lyapcert.papers.pfp.manifold_form import manifold_form

    try:
        form = manifold_form(loop, params)
    except ModelError as exc:
        return None, [f"no exact reconstruction to re-evaluate with: {exc}"]
    tried = []
    for k in candidates[:CANDIDATES]:
        values = rate_at(form, Y[k])
        tried.append({"V̇ (60 digits)": float(values["Vdot"]), "V (60 digits)": float(values["V"]),
                      "η̃": float(values["eta_tilde"])})
        holds = values["Vdot"] >= 0 if rate else values["V"] <= 0
        if holds and values["eta_tilde"] > 0 and _in_box(values, box):
            return int(k), values
    return None, tried


def region_check(ctx, params, label: str) -> Result:
    loop = ctx.loop
    if loop.env.has_state:
        return Result(Verdict.INCONCLUSIVE, "REGION", "E3: M is R²⁴ and the certificate is for a conserved level set; "
                      "no box ∩ M check")
    box_name = ctx.gains["region.box"]
    box = BOXES[box_name]
    n = int(ctx.gains["region.samples"])
    rng = np.random.default_rng(ctx.tolerances.seed)
    (X_i, Y_i), (X_b, Y_b) = sample_box(loop, box, n, rng, False), sample_box(loop, box, n, rng, True)
    X, Y = np.concatenate([X_i, X_b]), np.concatenate([Y_i, Y_b])
    V_all, Vd_all, _ = _evaluate(loop, params, X)
    V_b = V_all[n:]
    bad = np.flatnonzero(Vd_all >= 0)
    nonpos = np.flatnonzero(V_all <= 0)
    l_boundary = float(V_b.min())
    l_rate = float(V_all[bad].min()) if bad.size else np.inf
    level = min(l_boundary, l_rate)
    details = {"certificate": label, "box": dict(zip(("angle(R̂) ≤", "|p̂|∞ ≤", "|ν|∞ ≤", "|s_r|∞ ≤"), box)),
               "name": box_name, "interior samples": n, "boundary samples": n,
               "samples with V̇ ≥ 0": int(bad.size), "samples with V ≤ 0": int(nonpos.size),
               "max V̇ (sampled)": float(Vd_all.max()), "min V (sampled)": float(V_all.min()),
               "sublevel estimate l (sampled)": {"min V on the boundary": l_boundary, "min V on {V̇ ≥ 0}": l_rate,
                                                 "l": level},
               "rigorous cover": "not attempted: the box is 15-dimensional (2¹⁵ cells before refinement)"}
    if bad.size or nonpos.size:
        rate = bool(bad.size)
        candidates = bad[np.argsort(Vd_all[bad])[::-1]] if rate else nonpos[np.argsort(V_all[nonpos])]
        k, found = _confirmed(loop, params, Y, candidates, box, rate)
        if k is None:
            details["unconfirmed (60-digit re-evaluations)"] = found
            return Result(Verdict.INCONCLUSIVE, "REGION (sampled) + 60-digit re-evaluation",
                          f"{label}: {'V̇ ≥ 0' if rate else 'V ≤ 0'} at {(bad if rate else nonpos).size} of {2 * n} "
                          f"sampled states of {box_name} ∩ M in floating point, but no 60-digit re-evaluation of the "
                          f"{min(len(candidates), CANDIDATES)} worst confirms it (inside the box, with η̃ > 0): no "
                          "witness", details=details)
        witness = {"y (ν, ε̂, p̂, s_r), exact": [str(v) for v in found["point"]], "V (60 digits)": str(found["V"]),
                   "V̇ (60 digits)": str(found["Vdot"]), "η̃ (60 digits)": str(found["eta_tilde"]),
                   "interior": bool(k < n), "V̇ (floating point)": float(Vd_all[k]), "V (floating point)": float(V_all[k])}
        shown = (f"V̇ = {float(found['Vdot']):.6g} ≥ 0" if rate else f"V = {float(found['V']):.6g} ≤ 0")
        return Result(Verdict.REFUTED, "REGION (sampled) + 60-digit re-evaluation",
                      f"{label}: {'V̇ ≥ 0' if rate else 'V ≤ 0'} at {(bad if rate else nonpos).size} of {2 * n} sampled "
                      f"states of {box_name} ∩ M; at one, {shown} re-evaluated at 60 digits from the exact "
                      f"reconstruction ż = F(z)z (η̃ = {float(found['eta_tilde']):.4g} > 0 there)",
                      witness=witness, details=details)
    return Result(Verdict.HOLDS_NUMERICALLY, "REGION (sampled)",
                  f"{label}: V > 0 and V̇ < 0 at all {2 * n} sampled states of {box_name} ∩ M (sampled, not a cover); "
                  f"sublevel estimate {{V < {level:.4g}}}", margin=-float(Vd_all.max()), details=details)
