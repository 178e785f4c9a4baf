"""Smoothed Coulomb + viscous joint friction (paper 002, (67)–(70)) as sympy expressions.

d_f = c1 sign(q̇) + c2 q̇ and d_r = d_f + (T_r − d_f)·exp(−(q̇/μ_f)²). At rest the
friction equals T_r, which the paper ties to the applied torque; its formula is
truncated in the source, hence the readings below.
"""

from __future__ import annotations

import sympy

from lyapcert.core.errors import InputError

__all__ = ["STICTION_READINGS", "joint_friction"]

#: T_r readings: 'sat' T_r = τ clipped to ±c1 (an assumption), 'zero' T_r = 0.
STICTION_READINGS = ("sat", "zero")


def joint_friction(qdot, tau, c1, c2, mu_f, reading: str = "sat") -> sympy.Matrix:
    if reading not in STICTION_READINGS:
        raise InputError(f"Tr: expected one of {', '.join(STICTION_READINGS)}, found {reading!r}")
    out = []
    for v, u, a, b in zip(qdot, tau, c1, c2):
        d_f = a * sympy.sign(v) + b * v
        t_r = sympy.Max(-a, sympy.Min(a, u)) if reading == "sat" else sympy.Integer(0)
        out.append(d_f + (t_r - d_f) * sympy.exp(-(v / mu_f) ** 2))
    return sympy.Matrix(out)
