"""A serial arm's gravity as a recursion over its joints, for certificates of γ = sup_q ‖∂τg/∂q(q)‖₂ that go joint
by joint.

With body k the child of moving joint k (links carried rigidly with it), E_k(θ) = E0 + cos θ·Ec + sin θ·Es the
rotation that takes body k−1's coordinates to body k's (body −1 is the base), a_k the joint's axis in body k, d_k
the origin of body k in body k−1 and μ_k = m_k c_k its first moment about its origin:

    g_k = E_k g_{k−1}   (gravity in body k, g_{−1} = the base's gravity),
    h_k = μ_k + E_{k+1}ᵀ h_{k+1} + M_{k+1} d_{k+1},   h_{n−1} = μ_{n−1}
          (the first moment of bodies k…n−1 about body k's origin, in body k; M_k their mass),
    τg_k = −(g_k × a_k)·h_k,

and, with A_ik the axis of joint i ≤ k in body k, ∂τg_k/∂q_i = −(g_k × A_ik)·(a_k × h_k). Along a direction v the
Hessian of the potential is then

    vᵀ(∂τg/∂q)v = Σ_k t_k,   t_k = −v_k (g_k × (2ω_k − v_k a_k))·(a_k × h_k),

with ω_k = E_k ω_{k−1} + a_k v_k the angular velocity of body k for q̇ = v. Each term couples what lies before
joint k (g_k, ω_k) with what lies after it (h_k) through joint k's angle alone: that is what
``certify.gravity_certificate`` needs. The steps come from the same RevoluteChain as the inertia certificate
(``models.chain_recursion``), so from the same RobotDescription as ``serial_arm``'s potential; a test holds
``hessian`` to the model's own ∂τg/∂q.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import sympy

from lyapcert.core.expression_reader import as_sympy
from lyapcert.models.chain_recursion import RevoluteChain

__all__ = ["GravityStep", "GravityChain", "gravity_chain"]


@dataclass(frozen=True)
class GravityStep:
    E0: sympy.ImmutableMatrix  # 3×3: E(θ) = E0 + cos θ·Ec + sin θ·Es takes body k−1's coordinates to body k's
    Ec: sympy.ImmutableMatrix
    Es: sympy.ImmutableMatrix
    axis: sympy.ImmutableMatrix  # 3×1, in body k
    origin: sympy.ImmutableMatrix  # 3×1: body k's origin in body k−1
    mass: sympy.Expr
    moment: sympy.ImmutableMatrix  # 3×1: m_k c_k, about body k's origin, in body k


@dataclass(frozen=True)
class GravityChain:
    steps: tuple  # GravityStep, base to tip
    gravity: sympy.ImmutableMatrix  # 3×1, in the base frame [m/s²]

    @property
    def n(self) -> int:
        return len(self.steps)

    def outer_mass(self, k: int) -> sympy.Expr:
        """M_k: the mass of bodies k…n−1."""
        return sum((s.mass for s in self.steps[k:]), sympy.Integer(0))

    def centre(self, k: int) -> sympy.Matrix:
        """h_k − E_{k+1}ᵀh_{k+1} = μ_k + M_{k+1} d_{k+1} (k < n−1): what h_k holds whatever the outer joints do."""
        return sympy.Matrix(self.steps[k].moment) + self.outer_mass(k + 1) * sympy.Matrix(self.steps[k + 1].origin)

    @cached_property
    def _floats(self) -> list:
        return [tuple(np.array(sympy.Matrix(m).evalf(20).tolist(), dtype=float)
                      for m in (s.E0, s.Ec, s.Es, s.axis, s.origin, s.moment)) + (float(s.mass),) for s in self.steps]

    def hessian(self, q) -> np.ndarray:
        """∂τg/∂q at each row of q (batch × n), in floating point: for searches and cross-checks."""
        q = np.atleast_2d(np.asarray(q, float))
        batch, n = q.shape
        steps = self._floats
        E = [s[0] + np.cos(q[:, k])[:, None, None] * s[1] + np.sin(q[:, k])[:, None, None] * s[2]
             for k, s in enumerate(steps)]
        g, vector = [], np.broadcast_to(np.array(sympy.Matrix(self.gravity).evalf(20).tolist(), float)[:, 0],
                                        (batch, 3))
        for k in range(n):
            vector = np.einsum("bij,bj->bi", E[k], vector)
            g.append(vector)
        mass_after = np.cumsum([s[6] for s in steps][::-1])[::-1]
        h = [None] * n
        h[n - 1] = np.broadcast_to(steps[n - 1][5][:, 0], (batch, 3))
        for k in range(n - 2, -1, -1):
            h[k] = (steps[k][5][:, 0] + np.einsum("bji,bj->bi", E[k + 1], h[k + 1])
                    + mass_after[k + 1] * steps[k + 1][4][:, 0])
        H = np.zeros((batch, n, n))
        for k in range(n):
            a = steps[k][3][:, 0]
            lever = np.cross(a, h[k])
            axis = np.broadcast_to(a, (batch, 3))
            H[:, k, k] = -np.einsum("bi,bi->b", np.cross(g[k], axis), lever)
            inner = [None] * k
            for i in range(k - 1, -1, -1):  # axis i carried into body k
                A = np.broadcast_to(steps[i][3][:, 0], (batch, 3))
                for j in range(i + 1, k + 1):
                    A = np.einsum("bij,bj->bi", E[j], A)
                inner[i] = A
                H[:, i, k] = H[:, k, i] = -np.einsum("bi,bi->b", np.cross(g[k], A), lever)
        return H


def _vee(M: sympy.Matrix) -> sympy.ImmutableMatrix:
    """w with [w]× = M (M antisymmetric)."""
    return sympy.ImmutableMatrix([M[2, 1], M[0, 2], M[1, 0]])


def gravity_chain(chain: RevoluteChain, gravity) -> GravityChain:
    """The gravity recursion of ``chain`` under ``gravity`` (3 exact numbers, base frame)."""
    steps = []
    for step in chain.steps:
        X0, Xc, Xs = (sympy.Matrix(m) for m in (step.X0, step.Xc, step.Xs))
        E0, Ec, Es = X0[:3, :3], Xc[:3, :3], Xs[:3, :3]
        at_zero = E0 + Ec
        # X(θ)[3:, :3] = −E(θ)[d]×: read at θ = 0, where E(0) is the joint frame's fixed rotation
        origin = _vee(-(at_zero.T * (X0 + Xc)[3:, :3]))
        inertia = sympy.Matrix(step.inertia)
        mass = inertia[3, 3]
        moment = _vee(-inertia[3:, :3])  # the block is −m[c]×
        steps.append(GravityStep(sympy.ImmutableMatrix(E0), sympy.ImmutableMatrix(Ec), sympy.ImmutableMatrix(Es),
                                 sympy.ImmutableMatrix(step.S[:3, 0]), origin, mass, moment))
    return GravityChain(tuple(steps), sympy.ImmutableMatrix([as_sympy(g, "gravity") for g in gravity]))
