"""The scalar conditions of the Theorem of paper 002, Sec. 3.2, evaluated in
exact interval arithmetic under a certified constant set: conditions 1–2
((53)–(56)), the region radii r̄ and r0 ((29), (65), (66)), and qm, qM (42).
"""

from __future__ import annotations

from fractions import Fraction

import sympy

from lyapcert.core.errors import InputError
from lyapcert.exact.eigen import lambda_max_bracket, lambda_min_bracket
from lyapcert.exact.rational_interval import RationalInterval

__all__ = ["REGION_READINGS", "conditions", "radius", "q_bounds", "sign_text"]

#: Readings of r̄ (spec §5): 'consistent' √(2Kvm κ)/Cm − 2Vm, 'literal' (√(2Kvm κ) − 2Vm)/Cm.
REGION_READINGS = ("consistent", "literal")


def sign_text(interval: RationalInterval) -> str:
    return {1: "> 0", -1: "≤ 0", None: "undecided"}[interval.sign()]


def conditions(constants: dict, scalars: dict) -> dict:
    """Margins Lm − RHS of conditions 1 and 2 (Mm⁻¹ multiplies the whole bracket)."""
    c, s = constants, scalars
    rhs1 = (Fraction(9, 2) * (c["Cm"] * c["Vm"]) ** 2 / s["Kvm"] + s["KvM"]) / c["Mm"]
    rhs2 = (s["KvM"] + s["phiM"] ** 2 / s["phimin"]) / c["Mm"]
    return {"condition 1": s["Lm"] - rhs1, "condition 2": s["Lm"] - rhs2,
            "rhs 1": rhs1, "rhs 2": rhs2}


def radius(constants: dict, scalars: dict, reading: str, root_gain: str = "Kvm") -> dict:
    """κ = MmLm − KvM and r̄ under a reading; ``root_gain`` is the gain inside the root
    ((65) prints Kvm, (29) and (66) print KvM)."""
    c, s = constants, scalars
    kappa = c["Mm"] * s["Lm"] - s["KvM"]
    out = {"kappa": kappa, "rbar": None, "nonempty": None}
    if kappa.sign() != 1:
        out["nonempty"] = False if kappa.sign() == -1 else None
        return out
    root = (2 * s[root_gain] * kappa).sqrt()
    if reading == "consistent":
        rbar = root / c["Cm"] - 2 * c["Vm"]
    elif reading == "literal":
        rbar = (root - 2 * c["Vm"]) / c["Cm"]
    else:
        raise InputError(f"region: expected one of {', '.join(REGION_READINGS)}, found {reading!r}")
    out["rbar"] = rbar
    out["nonempty"] = {1: True, -1: False, None: None}[rbar.sign()]
    return out


def r0(rbar: RationalInterval, qm: RationalInterval, qM: RationalInterval) -> RationalInterval:
    """(66): r0 = √(qm/qM)·r̄ for r̄ > 0."""
    return (qm / qM).sqrt() * rbar


def _block(Kp, mu):
    n = Kp.shape[0]
    return sympy.Matrix(sympy.BlockMatrix([[Kp, mu], [mu, mu]]))[:2 * n, :2 * n]


def q_bounds(gains, inertia: dict) -> dict:
    """Exact λmin/λmax of Q (38) (block-diagonal: Mn twice and [[Kp, μ], [μ, μ]]) against
    the paper's claims qm = min{Mm, Kpm, μm}, qM = max{MM, KpM, μM}."""
    block = _block(gains.Kp, gains.mu)
    bmin, bmax = lambda_min_bracket(block, label="[[Kp, μ], [μ, μ]]"), lambda_max_bracket(block, label="[[Kp, μ], [μ, μ]]")
    block_min, block_max = RationalInterval(bmin.lower, bmin.upper), RationalInterval(bmax.lower, bmax.upper)
    Mm, MM = inertia["Mm"], inertia["MM"]

    def eig(M, f):
        b = f(M)
        return RationalInterval(b.lower, b.upper)

    claimed_qm = Mm.min(eig(gains.Kp, lambda_min_bracket)).min(eig(gains.mu, lambda_min_bracket))
    claimed_qM = MM.max(eig(gains.Kp, lambda_max_bracket)).max(eig(gains.mu, lambda_max_bracket))
    return {"qm": Mm.min(block_min), "qM": MM.max(block_max), "block_min": block_min, "block_max": block_max,
            "claimed_qm": claimed_qm, "claimed_qM": claimed_qM, "block": block,
            "certificates": [bmin.certificates[0], bmax.certificates[0]]}
