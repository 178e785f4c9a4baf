"""Gain-file fields and model objects shared by the paper-001 proofs (pfp-model, pfp-theorem, pfp-candidate).

A setting is a body, an environment, the desired configuration and wrench, the gains of (5) and the
proof's constants Π = (β, γ, δ, ρ). R_d is a rotation about a coordinate axis by ``tilt``; it is
represented by an exactly unit rational quaternion (stereographic, t = tan(tilt/4) rounded), so that
every matrix of the proof is rational and LMI certificates re-check exactly. The report states the
angle actually represented.

The equilibrium T∞ is computed, not read (O6): for E1 and E2 in closed form on the branch n_b = e3
with the conserved integrator components at zero; for E3 every T with δ = K⁻¹w_d is an equilibrium,
and the representative T∞ = T_d is used.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from lyapcert.core.affinity import shared_memo

import sympy

from lyapcert.models.contact_env import ENVIRONMENTS, Environment, make_environment
from lyapcert.core.errors import InputError
from lyapcert.core.gainfile import Choice, Scalar, Schema, Vector
from lyapcert.papers.pfp.loop import GAIN_NAMES, PfpGains, PfpLoop, Readings
from lyapcert.papers.pfp.lyapunov import PParams, printed_params
from lyapcert.models.quaternion import rational_axis_rotation
from lyapcert.models.rigid_body import RigidBody
from lyapcert.papers.pfp.lyapunov import reduced_matrix, tangent_basis

__all__ = ["pfp_schema", "pfp_build", "PfpSetting", "equilibrium_configuration", "fractions"]

_GAIN_DOCS = {
    "k_DR": "rotational damping k_DR of K_D", "k_DP": "translational damping k_DP of K_D",
    "k_PR": "rotational stiffness k_PR of K_P", "k_PP": "translational stiffness k_PP of K_P",
    "k_FR": "moment gain k_FR of K_F", "k_FP": "force gain k_FP of K_F",
    "k_IR": "moment integral gain k_IR of K_I", "k_IP": "force integral gain k_IP of K_I",
}
_G_A = dict(zip(GAIN_NAMES, (2, 40, 8, 100, "1/2", "1/2", 2, 5)))


def fractions(values) -> tuple:
    return tuple(Fraction(int(sympy.Rational(v).p), int(sympy.Rational(v).q)) for v in values)


def pfp_schema(obligation_ids) -> Schema:
    sections = {
        "body": {"J_b": Vector("principal inertias diag(J_b) [kg m²]", 3, sign="positive", default=["1/20", "2/25", "11/100"]),
                 "m": Scalar("mass m [kg]", sign="positive", default=2)},
        "environment": {
            "name": Choice("contact model: 'E1' normal spring, 'E2' normal + tilt spring, 'E3' w = Kδ", ENVIRONMENTS,
                           default="E2"),
            "k_n": Scalar("normal stiffness k_n [N/m] (E1, E2)", sign="positive", default=500),
            "k_t": Scalar("tilt stiffness k_t [N m] (E2)", sign="positive", default=20),
            "K": Vector("diagonal of K (E3), (rotational; translational)", 6, default=[20, 20, 20, 500, 500, 500]),
        },
        "desired": {
            "tilt_axis": Choice("axis of R_d (rotation about a base axis)", ("x", "y", "z"), default="x"),
            "tilt": Scalar("angle of R_d [rad]", default="3/10"),
            "p_d": Vector("desired position p_d [m]", 3, default=["1/10", "-1/20", "1/20"]),
            "w_d": Vector("desired wrench w_d = (moment; force) [N m; N]", 6, default=[0, 0, 0, 0, 0, 10]),
        },
        "gains": {name: Scalar(_GAIN_DOCS[name], sign="positive", default=_G_A[name]) for name in GAIN_NAMES},
        "constants": {
            "beta": Scalar("β of (10)", sign="positive", default="1/4"),
            "gamma": Scalar("γ of (10) (gamma-neg: may be negative)", default="1/10"),
            "delta": Scalar("δ of (10)", sign="positive", default="1/10"),
            "rho": Scalar("ρ of (10)", sign="positive", default=10),
        },
        "variants": {
            "Lambda": Choice("Λ of (10): 'printed' blockdiag(ρI, βI) or 'swap' blockdiag(βI, ρI)", ("printed", "swap"),
                             default="printed"),
        },
        "region": {
            "box": Choice("O22 box: 'box1' (0.6 rad, 0.1 m, 1, 1) or 'box2' (1.2 rad, 0.2 m, 3, 2)", ("box1", "box2"),
                          default="box1"),
            "samples": Scalar("O22 interior and boundary samples (each)", sign="positive", default=20000),
        },
        "scan": {
            "points": Scalar("points per O19(b)/O26 gain scan (spec: 25; 0 skips the scans)", sign="nonnegative",
                             default=25),
            "tilt_points": Scalar("points of the O20 tilt scan on [0, 3.3] rad (0 skips it)", sign="nonnegative",
                                  default=23),
            "gamma_points": Scalar("γ values of the O16/O17 LMI grids (log-spaced on [1e-3, 10^1.5])", sign="positive",
                                   default=7),
        },
        "simulation": {
            "t_final": Scalar("main run horizon [s] (spec: 15)", sign="positive", default=15),
            "scope": Choice("'main': the main and small runs; 'full': also the O26 scan runs", ("main", "full"),
                            default="main"),
        },
    }
    sections["candidate"] = {
        "grid": Scalar("pfp-candidate: values per axis of the (γ_R, γ_P) grid of O23 (spec: 7)", sign="positive",
                       default=7),
    }
    return Schema(sections, obligation_ids=tuple(obligation_ids))


def equilibrium_configuration(env: Environment, q_d, p_d, w_d) -> tuple:
    """(q∞, p∞, note) on the branch the report analyses."""
    w_d = tuple(w_d)
    if env.name == "E3":
        return tuple(q_d), tuple(p_d), "E3: every T with δ = K⁻¹w_d is an equilibrium; representative T∞ = T_d"
    bad = [i for i in (0, 1, 2, 3, 4) if w_d[i] != 0]
    if bad:
        raise InputError(f"desired.w_d: {env.name} can only balance a normal force (entries 0–4 zero); "
                         f"found nonzero entries {bad}")
    p_inf = (p_d[0], p_d[1], env.z_e + w_d[5] / env.k_n)
    if env.name == "E1":
        return tuple(q_d), p_inf, "E1: R∞ = R_d, p∞ = (p_d,x, p_d,y, z_e + f_d/k_n)"
    eta, ez = q_d[0], q_d[3]
    norm2 = eta * eta + ez * ez
    root = sympy.sqrt(sympy.Rational(norm2.numerator, norm2.denominator))
    if not root.is_Rational:
        raise InputError("desired.tilt_axis: for E2 the equilibrium yaw must be rational; use a tilt about x or y, "
                         "or a z-tilt whose half-angle quaternion has a rational norm")
    r = Fraction(int(root.p), int(root.q))
    return ((eta / r, Fraction(0), Fraction(0), ez / r), p_inf,
            "E2: n_b = e3, yaw with ε̃∞,z = 0, p∞ = (p_d,x, p_d,y, z_e + f_d/k_n)")


@dataclass(frozen=True)
class PfpSetting:
    loop: PfpLoop
    tilt_error: float  # |represented angle − requested angle| of R_d
    equilibrium_note: str
    constants: dict  # β, γ, δ, ρ (Fractions)
    Lambda: str
    gainset: object = field(repr=False, default=None)

    @property
    def params(self) -> PParams:
        c = self.constants
        return printed_params(c["beta"], c["gamma"], c["delta"], c["rho"], self.Lambda)

    def describe(self) -> list:
        lp = self.loop
        return [lp.env.describe(), f"R_d: rotation {float(self.gainset['desired.tilt']):g} rad about "
                f"{self.gainset['desired.tilt_axis']} (rational quaternion, angle error {self.tilt_error:.1e} rad)",
                f"T∞: q∞ = {tuple(str(v) for v in lp.q_inf)}, p∞ = {tuple(str(v) for v in lp.p_inf)} "
                f"({self.equilibrium_note})", f"gains {dict(zip(GAIN_NAMES, map(str, lp.gains.as_tuple())))}",
                f"Π: {({k: str(v) for k, v in self.constants.items()})}, Λ {self.Lambda}"]


def setting_from(gains) -> PfpSetting:
    body_J = fractions(gains["body.J_b"])

    body = RigidBody(body_J, fractions([gains["body.m"]])[0])
    env = make_environment(gains["environment.name"], gains["environment.k_n"], gains["environment.k_t"],
                           fractions(gains["environment.K"]))
    axis = "xyz".index(gains["desired.tilt_axis"])
    q_d, err = rational_axis_rotation(axis, float(gains["desired.tilt"]))
    p_d, w_d = fractions(gains["desired.p_d"]), fractions(gains["desired.w_d"])
    q_inf, p_inf, note = equilibrium_configuration(env, q_d, p_d, w_d)
    g = PfpGains(*fractions([gains[f"gains.{n}"] for n in GAIN_NAMES]))
    loop = PfpLoop(body, env, q_d, p_d, w_d, g, q_inf, p_inf, Readings())
    constants = dict(zip(("beta", "gamma", "delta", "rho"),
                         fractions([gains[f"constants.{n}"] for n in ("beta", "gamma", "delta", "rho")])))
    return PfpSetting(loop, err, note, constants, gains["variants.Lambda"], gains)


def pfp_build(gains, tolerances):
    setting = setting_from(gains)
    return {"setting": setting, "loop": setting.loop}


@shared_memo(maxsize=64)
def cached_exact(loop: PfpLoop, H_form: str = "eps_hat"):
    """F0, B0, U_K, A_r and the F0B0 − B0A_r residual of a loop (derived once per loop)."""

    F0 = loop.F0(H_form)
    B0, U = tangent_basis(loop)
    A_r, residual = reduced_matrix(F0, B0)
    return {"F0": F0, "B0": B0, "U": U, "A_r": A_r, "residual": residual}
