"""Paper 001's parallel force/position loop: the physical 6-DOF model and the reconstruction ż = F(z)z.

The physical loop is the rigid body (3) in a contact environment under the control law (5),
u = −K_Dν + K_Pd_T + w_d + K_Fw̃ + K_I∫w̃ (g ≡ 0, cancelled exactly), state X = (q, p, ν, I_w[, δ]).
The proof's coordinates z = (ν, ε̂, p̂, s, w̃) ∈ R²⁴ are a map of X given the equilibrium T∞; F(z)z is
the paper's (8) as reassembled in the spec (§3.5), under the named readings. Both are built from the
same body, environment and gains, so pfp-model O3 compares two computations of one loop.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import sympy

from lyapcert.models.contact_env import Environment
from lyapcert.models.quaternion import qconj, qmul, quaternion_rate, rotation, shortest, sym_qmul, sym_rotation, sym_skew
from lyapcert.models.rigid_body import RigidBody

__all__ = ["PfpGains", "Readings", "PfpLoop", "GAIN_NAMES", "READING_VALUES"]

GAIN_NAMES = ("k_DR", "k_DP", "k_PR", "k_PP", "k_FR", "k_FP", "k_IR", "k_IP")
READING_VALUES = {"w_order": ("mf", "fm"), "s_eta": ("eta_hat", "one", "ocr"), "H_form": ("eps_hat", "printed"),
                  "qsign": ("shortest", "product")}


@dataclass(frozen=True)
class PfpGains:
    k_DR: Fraction
    k_DP: Fraction
    k_PR: Fraction
    k_PP: Fraction
    k_FR: Fraction
    k_FP: Fraction
    k_IR: Fraction
    k_IP: Fraction

    def pair(self, letter: str) -> tuple:
        return getattr(self, f"k_{letter}R"), getattr(self, f"k_{letter}P")

    def diag(self, letter: str) -> np.ndarray:
        r, p = self.pair(letter)
        return np.array([float(r)] * 3 + [float(p)] * 3)

    def sym(self, letter: str) -> sympy.Matrix:
        r, p = self.pair(letter)
        return sympy.diag(*([sympy.Rational(r)] * 3 + [sympy.Rational(p)] * 3))

    def replace(self, **changes) -> "PfpGains":
        values = {n: getattr(self, n) for n in GAIN_NAMES} | {k: Fraction(v) for k, v in changes.items()}
        return PfpGains(**values)

    def as_tuple(self) -> tuple:
        return tuple(getattr(self, n) for n in GAIN_NAMES)


@dataclass(frozen=True)
class Readings:
    s_eta: str = "eta_hat"
    H_form: str = "eps_hat"
    qsign: str = "shortest"

    def describe(self) -> str:
        return f"s_eta={self.s_eta}, H_form={self.H_form}, qsign={self.qsign}, w_order=mf"


@dataclass(frozen=True)
class PfpLoop:
    """The loop for one body, environment, desired values, gains and equilibrium T∞ = (q∞, p∞)."""

    body: RigidBody
    env: Environment
    q_d: tuple  # rational unit quaternion of R_d
    p_d: tuple
    w_d: tuple  # (moment; force)
    gains: PfpGains
    q_inf: tuple
    p_inf: tuple
    readings: Readings = Readings()

    # --------------------------------------------------------------- constants of the proof

    @property
    def q_tilde_inf(self) -> tuple:
        """q̃∞ = q∞ ⊗ q_d*, the representative with η̃∞ ≥ 0 (H1 is stated for it)."""
        conj = (self.q_d[0], -self.q_d[1], -self.q_d[2], -self.q_d[3])
        q = sym_qmul([sympy.Rational(v) for v in self.q_inf], [sympy.Rational(v) for v in conj])
        q = [Fraction(int(v.p), int(v.q)) for v in q]
        return tuple(q) if q[0] >= 0 else tuple(-v for v in q)

    @property
    def p_tilde_inf(self) -> tuple:
        return tuple(a - b for a, b in zip(self.p_d, self.p_inf))

    def E_sym(self) -> sympy.Matrix:
        eta, *eps = [sympy.Rational(v) for v in self.q_tilde_inf]
        return eta * sympy.eye(3) - sym_skew(eps)

    def offset(self, eta_hat, *, reading: str | None = None):
        """K_I⁻¹(−k_PR·(η̂ε̃∞ | ε̃∞ | ω̃∞ = 0); k_PP p̃∞): the constant moved into s by (6)."""
        reading = reading or self.readings.s_eta
        g = self.gains
        eps_inf = np.array([float(v) for v in self.q_tilde_inf[1:]])
        eta_hat = np.asarray(eta_hat, float)
        factor = {"eta_hat": eta_hat, "one": np.ones_like(eta_hat), "ocr": np.zeros_like(eta_hat)}[reading]
        rot = -float(g.k_PR) / float(g.k_IR) * factor[..., None] * eps_inf
        trans = np.broadcast_to(float(g.k_PP) / float(g.k_IP) * np.array([float(v) for v in self.p_tilde_inf]),
                                rot.shape)
        return np.concatenate([rot, trans], -1)

    # --------------------------------------------------------------- physical loop (numpy, vectorised)

    @property
    def physical_dimension(self) -> int:
        return 25 if self.env.has_state else 19

    def split(self, X):
        return split_state(X, self.env.has_state)

    def pack(self, q, p, nu, I_w, delta=None):
        parts = [q, p, nu, I_w] + ([delta] if self.env.has_state else [])
        return np.concatenate([np.asarray(v, float) for v in parts], -1)

    def arrays(self) -> dict:
        """The loop's numbers as float arrays; a batch of loops stacks them (see pfp_simulation)."""
        g = self.gains
        f = lambda values: np.array([float(v) for v in values])  # noqa: E731
        return {"KD": g.diag("D"), "KP": g.diag("P"), "KF": g.diag("F"), "KI": g.diag("I"), "q_d": f(self.q_d),
                "p_d": f(self.p_d), "w_d": f(self.w_d)}

    def control(self, q, p, nu, I_w, w, qsign=None):
        return control_law(self.arrays(), q, p, nu, I_w, w, qsign or self.readings.qsign)

    def physical_rhs(self, t, X, qsign=None, arrays=None):
        return physical_rhs(self.body, self.env, arrays or self.arrays(), X, qsign or self.readings.qsign)

    def q_hat(self, q):
        return qmul(q, qconj(np.array([float(v) for v in self.q_inf])))

    def z_of(self, X, reading: str | None = None):
        """(z, η̂, R) of physical states."""
        q, p, nu, I_w, delta = self.split(X)
        R = rotation(q)
        qh = self.q_hat(q)
        s = I_w + self.offset(qh[..., 0], reading=reading)
        w_tilde = np.array([float(v) for v in self.w_d]) - self.env.wrench(R, p, delta)
        z = np.concatenate([nu, qh[..., 1:], np.array([float(v) for v in self.p_inf]) - p, s, w_tilde], -1)
        return z, qh[..., 0], R

    def physical_zdot(self, X, reading: str | None = None, qsign=None):
        """ż along the physical loop, in z coordinates (w̃̇ = −K(T)ν, the identity pfp-model O5 proves)."""
        reading = reading or self.readings.s_eta
        q, p, nu, I_w, delta = self.split(X)
        R = rotation(q)
        Xdot = self.physical_rhs(0.0, X, qsign)
        qh_dot = quaternion_rate(self.q_hat(q), nu[..., :3])
        s_dot = Xdot[..., 13:19].copy()
        if reading == "eta_hat":
            s_dot += self.offset(np.ones(q.shape[:-1]), reading="eta_hat") * np.concatenate(
                [qh_dot[..., :1]] * 3 + [np.zeros(q.shape[:-1] + (3,))], -1)
        w_dot = -np.einsum("...ij,...j->...i", self.env.stiffness(R), nu)
        return np.concatenate([Xdot[..., 7:13], qh_dot[..., 1:], -nu[..., 3:], s_dot, w_dot], -1), qh_dot[..., 0]

    # --------------------------------------------------------------- reconstruction F(z)z (numpy)

    def F_times_z(self, z, eta_hat, R, H_form=None):
        H_form = H_form or self.readings.H_form
        g = self.gains
        nu, eps_h, p_h, s, w_t = z[..., 0:6], z[..., 6:9], z[..., 9:12], z[..., 12:18], z[..., 18:24]
        E = np.array(self.E_sym().tolist(), float)
        force = (-self.body.coriolis_term(R, nu[..., :3]) - g.diag("D") * nu + g.diag("I") * s
                 + (g.diag("F") + 1) * w_t)
        force[..., :3] -= float(g.k_PR) * np.einsum("ij,...j->...i", E, eps_h)
        force[..., 3:] += float(g.k_PP) * p_h
        nu_dot = self.body.accelerate(R, np.zeros_like(nu[..., :3]), force)
        eps_dot = 0.5 * (eta_hat[..., None] * nu[..., :3] - np.cross(eps_h, nu[..., :3]))
        eps_inf = np.array([float(v) for v in self.q_tilde_inf[1:]])
        right = eps_h if H_form == "eps_hat" else np.broadcast_to(eps_inf, eps_h.shape)
        h = float(g.k_PR) / (2 * float(g.k_IR)) * np.sum(right * nu[..., :3], -1)[..., None] * eps_inf
        s_dot = w_t + np.concatenate([h, np.zeros_like(h)], -1)
        w_dot = -np.einsum("...ij,...j->...i", self.env.stiffness(R), nu)
        return np.concatenate([nu_dot, eps_dot, -nu[..., 3:], s_dot, w_dot], -1)

    # --------------------------------------------------------------- reconstruction F(z) (sympy)

    def sym_F(self, zs, eta_hat, H_form=None):
        """F(z) of (8) as a sympy matrix, with D, C and K taken at R = R(q̂)R∞."""
        H_form = H_form or self.readings.H_form
        g = self.gains
        nu, eps_h = zs[0:6], zs[6:9]
        q_inf = [sympy.Rational(v) for v in self.q_inf]
        R = sym_rotation(sym_qmul([eta_hat, *eps_h], q_inf))
        D = self.body.sym_inertia(R)
        C = self.body.sym_coriolis(R, nu[0:3])
        Dinv = sympy.diag(R * sympy.diag(*[1 / sympy.Rational(j) for j in self.body.J_b]) * R.T,
                          sympy.eye(3) / sympy.Rational(self.body.m))
        K = self.env.sym_stiffness(R)
        E = self.E_sym()
        eps_inf = sympy.Matrix([sympy.Rational(v) for v in self.q_tilde_inf[1:]])
        F = sympy.zeros(24, 24)
        F[0:6, 0:6] = -Dinv * (C + g.sym("D"))
        F[0:6, 6:9] = -Dinv * sympy.Matrix.vstack(sympy.Rational(g.k_PR) * E, sympy.zeros(3, 3))
        F[0:6, 9:12] = Dinv * sympy.Matrix.vstack(sympy.zeros(3, 3), sympy.Rational(g.k_PP) * sympy.eye(3))
        F[0:6, 12:18] = Dinv * g.sym("I")
        F[0:6, 18:24] = Dinv * (g.sym("F") + sympy.eye(6))
        F[6:9, 0:3] = (eta_hat * sympy.eye(3) - sym_skew(eps_h)) / 2
        F[9:12, 3:6] = -sympy.eye(3)
        right = sympy.Matrix(eps_h) if H_form == "eps_hat" else eps_inf
        F[12:15, 0:3] = sympy.Rational(g.k_PR) / (2 * sympy.Rational(g.k_IR)) * eps_inf * right.T
        F[12:18, 18:24] = sympy.eye(6)
        F[18:24, 0:6] = -K
        return F, D, Dinv

    def F0(self, H_form=None) -> sympy.Matrix:
        """F at z = 0, η̂ = 1 (D = D(R∞), K = K(T∞), C = 0): the linearisation of ż = F(z)z at 0."""
        zs = [sympy.Integer(0)] * 24
        F, _, _ = self.sym_F(zs, sympy.Integer(1), H_form)
        return F

    def D_inf(self) -> sympy.Matrix:
        return self.body.sym_inertia(sym_rotation([sympy.Rational(v) for v in self.q_inf]))

    def K_inf(self) -> sympy.Matrix:
        return self.env.sym_stiffness(sym_rotation([sympy.Rational(v) for v in self.q_inf]))


def split_state(X, has_delta: bool):
    """(q normalised, p, ν, I_w, δ) of physical states X = (q, p, ν, I_w[, δ])."""
    X = np.asarray(X, float)
    q = X[..., 0:4] / np.linalg.norm(X[..., 0:4], axis=-1, keepdims=True)
    return q, X[..., 4:7], X[..., 7:13], X[..., 13:19], (X[..., 19:25] if has_delta else None)


def control_law(a: dict, q, p, nu, I_w, w, qsign: str):
    """(5) with g ≡ 0: u = −K_Dν + K_Pd_T + w_d + K_Fw̃ + K_I∫w̃, d_T = (−ε̃; p̃) from q̃ = q ⊗ q_d* (η̃ ≥ 0 under
    ``shortest``). Arrays in ``a`` are (6,) for one loop or (N, 6) for a batch."""
    q_t = qmul(q, qconj(a["q_d"]))
    if qsign == "shortest":
        q_t = shortest(q_t)
    d_T = np.concatenate([-q_t[..., 1:], a["p_d"] - p], -1)
    return -a["KD"] * nu + a["KP"] * d_T + a["w_d"] + a["KF"] * (a["w_d"] - w) + a["KI"] * I_w


def physical_rhs(body: RigidBody, env: Environment, a: dict, X, qsign: str):
    q, p, nu, I_w, delta = split_state(X, env.has_state)
    R = rotation(q)
    w = env.wrench(R, p, delta)
    u = control_law(a, q, p, nu, I_w, w, qsign)
    parts = [quaternion_rate(q, nu[..., :3]), nu[..., 3:], body.accelerate(R, nu[..., :3], u - w), a["w_d"] - w]
    if env.has_state:
        parts.append(nu)
    return np.concatenate(parts, -1)
