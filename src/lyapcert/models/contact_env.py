"""Generalized-spring contact environments (surface z = z_e, normal e3).

w is the wrench the end effector exerts on the environment, ordered (moment; force) like the twist, so
that dU/dt = wᵀν for the spring potential U and ẇ = K(T)ν. Three environments:

* ``E1``: a normal translational spring, K = blockdiag(O, k_n e3e3ᵀ) (rank 1);
* ``E2``: a normal spring and a tilt spring U_t = k_t(1 − n_b·e3), n_b = Re3 (rank 3 at n_b = e3);
* ``E3``: a first-order generalized spring w = Kδ with its own displacement state δ̇ = ν (K constant).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from fractions import Fraction

import numpy as np
import sympy

from lyapcert.models.quaternion import cross3

__all__ = ["Environment", "make_environment", "ENVIRONMENTS"]

ENVIRONMENTS = ("E1", "E2", "E3")
_E3 = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Environment:
    name: str
    k_n: Fraction = Fraction(500)
    k_t: Fraction = Fraction(20)
    K_diag: tuple = ()  # E3 only
    z_e: Fraction = Fraction(0)

    @property
    def has_state(self) -> bool:
        return self.name == "E3"

    # ------------------------------------------------------------ numpy (vectorised)

    @cached_property
    def _floats(self) -> tuple:
        return float(self.k_n), float(self.k_t), float(self.z_e), np.array([float(k) for k in self.K_diag])

    def wrench(self, R, p, delta=None):
        R, p = np.asarray(R, float), np.asarray(p, float)
        if self.name == "E3":
            return np.asarray(delta, float) * self._floats[3]
        k_n, k_t, z_e, _ = self._floats
        force = np.zeros(p.shape)
        force[..., 2] = k_n * (p[..., 2] - z_e)
        moment = np.zeros(p.shape)
        if self.name == "E2":
            moment = k_t * cross3(_E3, R[..., :, 2])
        return np.concatenate([moment, force], -1)

    def stiffness(self, R):
        """K(T) with ẇ = K(T)ν."""
        R = np.asarray(R, float)
        K = np.zeros(R.shape[:-2] + (6, 6))
        if self.name == "E3":
            K[..., range(6), range(6)] = [float(k) for k in self.K_diag]
            return K
        K[..., 5, 5] = float(self.k_n)
        if self.name == "E2":
            n = R[..., :, 2]
            K[..., :3, :3] = float(self.k_t) * (n[..., 2, None, None] * np.eye(3) - n[..., :, None] * _E3[None, :])
        return K

    # ------------------------------------------------------------ sympy

    def sym_wrench(self, R, p, delta=None):
        if self.name == "E3":
            return sympy.Matrix([sympy.Rational(k) * d for k, d in zip(self.K_diag, delta)])
        e3 = sympy.Matrix([0, 0, 1])
        force = sympy.Rational(self.k_n) * (p[2] - sympy.Rational(self.z_e)) * e3
        moment = sympy.Rational(self.k_t) * e3.cross(R[:, 2]) if self.name == "E2" else sympy.zeros(3, 1)
        return sympy.Matrix.vstack(moment, force)

    def sym_stiffness(self, R):
        if self.name == "E3":
            return sympy.diag(*[sympy.Rational(k) for k in self.K_diag])
        K = sympy.zeros(6, 6)
        K[5, 5] = sympy.Rational(self.k_n)
        if self.name == "E2":
            n = R[:, 2]
            K[:3, :3] = sympy.Rational(self.k_t) * (n[2] * sympy.eye(3) - n * sympy.Matrix([[0, 0, 1]]))
        return K

    def sym_potential(self, R, p, delta=None):
        if self.name == "E3":
            return sum(sympy.Rational(k) * d ** 2 for k, d in zip(self.K_diag, delta)) / 2
        U = sympy.Rational(self.k_n) * (p[2] - sympy.Rational(self.z_e)) ** 2 / 2
        if self.name == "E2":
            U += sympy.Rational(self.k_t) * (1 - R[2, 2])
        return U

    def describe(self) -> str:
        if self.name == "E1":
            return f"E1: normal spring k_n = {self.k_n}"
        if self.name == "E2":
            return f"E2: normal spring k_n = {self.k_n}, tilt spring k_t = {self.k_t}"
        return f"E3: w = Kδ, K = diag{tuple(str(k) for k in self.K_diag)}"


def make_environment(name: str, k_n, k_t, K_diag) -> Environment:
    return Environment(name, Fraction(k_n), Fraction(k_t), tuple(Fraction(k) for k in K_diag))
