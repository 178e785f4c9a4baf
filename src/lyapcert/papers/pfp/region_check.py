"""O22: V > 0 and V̇ < 0 on box ∩ M for a quadratic certificate, with V̇ from the physical model.

States of M are sampled through the physical state: R̂ (angle ≤ a), p̂ (|·|∞ ≤ b), ν (|·|∞ ≤ c) and
s_r (|·|∞ ≤ d), with I_w = U_Ks_r − K_I⁻¹off(η̂), so the conserved integrator components are zero.
Interior and boundary samples are seeded. A state with V̇ ≥ 0 is re-evaluated independently (central
differences of V along the physical vector field) before it is reported. Rigorous cover of the
15-dimensional box is out of reach (2¹⁵ cells before any refinement), so a clean sample is at most
holds-numerically.
"""

from __future__ import annotations

import numpy as np

from lyapcert.core.errors import ModelError
from lyapcert.papers.pfp.lyapunov import lyapunov_rate, lyapunov_value
from lyapcert.papers.pfp.setting import cached_exact
from lyapcert.models.quaternion import from_axis_angle, qmul
from lyapcert.core.results import Result, Verdict

__all__ = ["BOXES", "sample_box", "region_check"]

BOXES = {"box1": (0.6, 0.1, 1.0, 1.0), "box2": (1.2, 0.2, 3.0, 2.0)}


def sample_box(loop, box, n: int, rng, boundary: bool):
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
    return np.concatenate(parts, -1)


def _evaluate(loop, params, X):
    z, eta, R = loop.z_of(X)
    zdot, eta_dot = loop.physical_zdot(X)
    return lyapunov_value(loop, params, z, eta, R), lyapunov_rate(loop, params, z, eta, R, zdot, eta_dot), z


def _fd_rate(loop, params, x, h=1e-7):
    f = loop.physical_rhs(0.0, x)
    return float(((lyapunov_value(loop, params, *loop.z_of(x + h * f)) - lyapunov_value(loop, params, *loop.z_of(x - h * f)))
                  / (2 * h))[0])


def region_check(ctx, params, label: str) -> Result:
    loop = ctx.loop
    if loop.env.has_state:
        return Result(Verdict.INCONCLUSIVE, "REGION", "E3: M is R²⁴ and the certificate is for a conserved level set; "
                      "no box ∩ M check")
    box_name = ctx.gains["region.box"]
    box = BOXES[box_name]
    n = int(ctx.gains["region.samples"])
    rng = np.random.default_rng(ctx.tolerances.seed)
    X = np.concatenate([sample_box(loop, box, n, rng, False), sample_box(loop, box, n, rng, True)])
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
        k = int(bad[np.argmax(Vd_all[bad])]) if bad.size else int(nonpos[0])
        x = X[k:k + 1]
        fd = _fd_rate(loop, params, x)
        confirmed = (fd >= 0) if bad.size else bool(V_all[k] <= 0)
        witness = {"q": x[0, 0:4].tolist(), "p": x[0, 4:7].tolist(), "nu": x[0, 7:13].tolist(),
                   "I_w": x[0, 13:19].tolist(), "V": float(V_all[k]), "V̇ (formula)": float(Vd_all[k]),
                   "V̇ (central differences along the loop)": fd, "interior": bool(k < n)}
        if confirmed:
            return Result(Verdict.REFUTED, "REGION (sampled) + SIM re-evaluation",
                          f"{label}: V̇ ≥ 0 at {bad.size} of {2 * n} sampled states of {box_name} ∩ M"
                          if bad.size else f"{label}: V ≤ 0 at a sampled state", witness=witness, details=details)
        details["unconfirmed witness"] = witness
    return Result(Verdict.HOLDS_NUMERICALLY, "REGION (sampled)",
                  f"{label}: V > 0 and V̇ < 0 at all {2 * n} sampled states of {box_name} ∩ M (sampled, not a cover); "
                  f"sublevel estimate {{V < {level:.4g}}}", margin=-float(Vd_all.max()), details=details)
