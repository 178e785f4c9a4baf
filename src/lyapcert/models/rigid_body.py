"""A rigid body in task space: D(R)ν̇ + C(R, ν)ν = u − w with the twist ν = (ω; v) in base coordinates.

D(R) = blockdiag(RJ_bRᵀ, mI3) and C(R, ν) = blockdiag(S(ω)RJ_bRᵀ, O), so Cν = (ω × (RJ_bRᵀ)ω; 0) is
Euler's equation in base coordinates and Ḋ − 2C is skew-symmetric (checked exactly by pfp-model O4).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from fractions import Fraction

import numpy as np
import sympy

from lyapcert.models.quaternion import cross3, skew, sym_skew

__all__ = ["RigidBody"]


@dataclass(frozen=True)
class RigidBody:
    J_b: tuple  # principal inertias (Fractions), body frame
    m: Fraction

    @cached_property
    def J_floats(self) -> np.ndarray:
        return np.array([float(j) for j in self.J_b])

    @cached_property
    def J_matrix(self) -> np.ndarray:
        return np.diag(self.J_floats)

    @cached_property
    def m_float(self) -> float:
        return float(self.m)

    @property
    def lambda_max(self) -> Fraction:
        """λ_M: the eigenvalues of D(R) are those of J_b and m, whatever R is."""
        return max(max(self.J_b), self.m)

    def spatial_inertia(self, R):
        R = np.asarray(R, float)
        return R @ self.J_matrix @ np.swapaxes(R, -1, -2)

    def inertia(self, R):
        Js = self.spatial_inertia(R)
        D = np.zeros(Js.shape[:-2] + (6, 6))
        D[..., :3, :3] = Js
        D[..., 3:, 3:] = float(self.m) * np.eye(3)
        return D

    def inertia_rate(self, R, omega):
        """Ḋ = blockdiag(S(ω)J_s − J_sS(ω), O)."""
        Js, S = self.spatial_inertia(R), skew(omega)
        Ddot = np.zeros(Js.shape[:-2] + (6, 6))
        Ddot[..., :3, :3] = S @ Js - Js @ S
        return Ddot

    def coriolis_term(self, R, omega):
        """C(R, ν)ν = (ω × J_sω; 0)."""
        Js = self.spatial_inertia(R)
        omega = np.asarray(omega, float)
        rot = cross3(omega, np.einsum("...ij,...j->...i", Js, omega))
        return np.concatenate([rot, np.zeros_like(rot)], -1)

    def accelerate(self, R, omega, force):
        """ν̇ = D⁻¹(force − Cν): the rotational block is solved in the body frame (J_b is diagonal)."""
        R = np.asarray(R, float)
        force = np.asarray(force, float) - self.coriolis_term(R, omega)
        torque_body = np.einsum("...ji,...j->...i", R, force[..., :3])
        alpha = np.einsum("...ij,...j->...i", R, torque_body / self.J_floats)
        return np.concatenate([alpha, force[..., 3:] / self.m_float], -1)

    # ----------------------------------------------------------- sympy

    def sym_inertia(self, R):
        Js = R * sympy.diag(*[sympy.Rational(j) for j in self.J_b]) * R.T
        return sympy.diag(Js, sympy.Rational(self.m) * sympy.eye(3))

    def sym_coriolis(self, R, omega):
        Js = R * sympy.diag(*[sympy.Rational(j) for j in self.J_b]) * R.T
        return sympy.diag(sym_skew(omega) * Js, sympy.zeros(3, 3))
