"""A serial arm's kinetic energy as a recursion over its joints, for certificates that go joint by joint.

With V_k = (ω_k, v_k) the angular velocity and the velocity of the origin of body k (the child link of moving
joint k, with every link rigidly carried by it), both in body k's frame,

    V_1 = S_1 q̇_1,      V_k = X_k(q_k) V_{k−1} + S_k q̇_k,      q̇ᵀD(q)q̇ = Σ_k V_kᵀ Ī_k V_k,

where Ī_k is the spatial inertia of body k about its origin and X_k(q_k) = X0 + cos q_k·Xc + sin q_k·Xs carries
a twist across joint k. That is the same kinetic energy ``serial_arm`` writes as Σ m J_vᵀJ_v + J_ωᵀ R I Rᵀ J_ω,
from the same RobotDescription, so D(q) is never needed here, nor its inverse. Only revolute joints keep X_k
trigonometric of degree one; a moving prismatic joint is refused with its name.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import sympy

from lyapcert.models.robot_description import RobotDescription
from lyapcert.models.serial_arm import _axis_rotation, _rotation_rpy, _unit

__all__ = ["ChainStep", "RevoluteChain", "NotARevoluteChain", "revolute_chain"]


class NotARevoluteChain(ValueError):
    """The joint recursion does not apply (a moving prismatic joint, or moving joints off one chain)."""


@dataclass(frozen=True)
class ChainStep:
    joint: str
    X0: sympy.ImmutableMatrix  # 6×6: X(q) = X0 + cos q·Xc + sin q·Xs
    Xc: sympy.ImmutableMatrix
    Xs: sympy.ImmutableMatrix
    S: sympy.ImmutableMatrix  # 6×1: the joint's twist per unit rate, in the body frame
    inertia: sympy.ImmutableMatrix  # 6×6 spatial inertia of the body about its origin (ω first, then v)


@dataclass(frozen=True)
class RevoluteChain:
    steps: tuple  # ChainStep, base to tip

    @property
    def n(self) -> int:
        return len(self.steps)

    @cached_property
    def _floats(self) -> list:
        return [tuple(_float(m) for m in (s.X0, s.Xc, s.Xs, s.S, s.inertia)) for s in self.steps]

    def kinetic_matrices(self, q) -> np.ndarray:
        """Σ_k L_kᵀ Ī_k L_k in floating point (L_k maps q̇ to V_k) at each row of q (batch × n): D(q) again, from
        the same links, for searches and cross-checks."""
        q = np.atleast_2d(np.asarray(q, float))
        batch, n = q.shape[0], self.n
        L = np.zeros((batch, 6, n))
        total = np.zeros((batch, n, n))
        for k, (X0, Xc, Xs, S, inertia) in enumerate(self._floats):
            X = X0 + np.cos(q[:, k])[:, None, None] * Xc + np.sin(q[:, k])[:, None, None] * Xs
            L = X @ L
            L[:, :, k] += S[:, 0]
            total += np.swapaxes(L, 1, 2) @ inertia @ L
        return total


def _float(matrix) -> np.ndarray:
    return np.array(matrix.evalf(20).tolist(), dtype=float)


def _cross(p) -> sympy.Matrix:
    return sympy.Matrix([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])


def _twist_transfer(rotation: sympy.Matrix, origin: sympy.Matrix, axis: sympy.Matrix):
    """X0, Xc, Xs and S of a revolute joint whose frame sits at (rotation, origin) in the parent body.

    The child frame is the joint frame turned by q about ``axis``: E(q) = Rot(axis, q)ᵀ rotationᵀ takes parent
    coordinates to child ones, ω_child = E ω + axis q̇ and v_child = E (v + ω × origin). Rot(a, q)ᵀ =
    a aᵀ + cos q (I − a aᵀ) − sin q [a]×, which splits E into its three parts."""
    outer = axis * axis.T
    parts = (outer * rotation.T, (sympy.eye(3) - outer) * rotation.T, -_cross(axis) * rotation.T)
    shift = _cross(origin)

    def transfer(E):
        X = sympy.zeros(6, 6)
        X[:3, :3], X[3:, 3:], X[3:, :3] = E, E, -E * shift
        return sympy.ImmutableMatrix(X)

    S = sympy.zeros(6, 1)
    S[:3, 0] = axis
    return tuple(transfer(E) for E in parts) + (sympy.ImmutableMatrix(S),)


def revolute_chain(description: RobotDescription) -> RevoluteChain:
    """The joint recursion of ``description``; NotARevoluteChain names the joint when it does not apply."""
    # body index (0: the base) and the pose of each link in its body's frame
    pose = {description.base: (0, sympy.eye(3), sympy.zeros(3, 1))}
    transfers = []
    for joint in description.joints:
        body, R, p = pose[joint.parent]
        R_joint, p_joint = R * _rotation_rpy(*joint.rpy), p + R * sympy.Matrix(joint.xyz)
        axis = sympy.Matrix(_unit(joint.axis, f"{description.source}: joint '{joint.name}'")) \
            if joint.kind in ("revolute", "continuous", "prismatic") else None
        if joint.moves:
            if joint.kind == "prismatic":
                raise NotARevoluteChain(f"joint '{joint.name}' is prismatic")
            if body != len(transfers):
                raise NotARevoluteChain(f"joint '{joint.name}' does not follow the previous moving joint")
            transfers.append((joint.name, _twist_transfer(R_joint, p_joint, axis)))
            pose[joint.child] = (len(transfers), sympy.eye(3), sympy.zeros(3, 1))
        elif joint.locked_at is not None and joint.kind == "prismatic":
            pose[joint.child] = (body, R_joint, p_joint + R_joint * axis * joint.locked_at)
        elif joint.locked_at is not None:
            pose[joint.child] = (body, R_joint * _axis_rotation(tuple(axis), joint.locked_at), p_joint)
        else:
            pose[joint.child] = (body, R_joint, p_joint)
    inertia = [sympy.zeros(6, 6) for _ in transfers]
    for name, link in description.links.items():
        if link.inertial is None or name not in pose or pose[name][0] == 0:
            continue  # a massless frame, or a link that does not move
        body, R, p = pose[name]
        inertial = link.inertial
        R_principal = R * _rotation_rpy(*inertial.rpy)
        centre = p + R * sympy.Matrix(inertial.com)
        to_centre = sympy.eye(6)  # (ω, v_origin) -> (ω, v_centre): v_centre = v − [c]× ω
        to_centre[3:, :3] = -_cross(centre)
        about_centre = sympy.diag(R_principal * sympy.Matrix(inertial.inertia) * R_principal.T,
                                  inertial.mass * sympy.eye(3))
        inertia[body - 1] += to_centre.T * about_centre * to_centre
    return RevoluteChain(tuple(ChainStep(name, X0, Xc, Xs, S, sympy.ImmutableMatrix(I))
                               for (name, (X0, Xc, Xs, S)), I in zip(transfers, inertia)))
