"""The exact rigid-body model of a serial arm: D(q) and the potential G(q) from a RobotDescription.

Kinematics are composed joint by joint from the description's exact origins and axes (a revolute joint turns
its frame by Rodrigues' formula, a prismatic one slides along its axis), so every entry of D(q) and G(q) is a
closed-form expression in q with exact constants. From link i with mass m_i, centre of mass p_i(q), rotation
R_i(q) and inertia tensor I_i about its centre of mass:

    D(q) = Σ_i m_i J_v,iᵀ J_v,i + J_ω,iᵀ R_i I_i R_iᵀ J_ω,i,      G(q) = −Σ_i m_i g·p_i(q),

with J_v,i = ∂p_i/∂q and J_ω,i the angular-velocity Jacobian (the world axis of each revolute joint between
the base and link i). Nothing is inverted and nothing is solved: C comes from the Christoffel symbols of D and
τg = ∂G/∂q, as for every Manipulator. The expressions are left as composed (no simplification), which keeps
building a 6-joint arm in seconds; they are evaluated numerically or enclosed by interval arithmetic.
"""

from __future__ import annotations

import sympy

from lyapcert.core.errors import InputError
from lyapcert.core.expression_reader import as_sympy
from lyapcert.models.mechanics import Manipulator
from lyapcert.models.robot_description import RobotDescription

__all__ = ["DEFAULT_GRAVITY", "MAX_POSE_NODES", "serial_manipulator"]

#: the largest exact link pose built, in expression nodes (a Panda's hand: about 40 000)
MAX_POSE_NODES = 2_000_000
#: gravity in the base frame when the model gives none [m/s²]: −9.81 along z
DEFAULT_GRAVITY = (sympy.Integer(0), sympy.Integer(0), sympy.Rational(-981, 100))


def _rotation_rpy(roll, pitch, yaw) -> sympy.Matrix:
    """URDF's fixed-axis roll-pitch-yaw: Rz(yaw) Ry(pitch) Rx(roll)."""
    return _axis_rotation((0, 0, 1), yaw) * _axis_rotation((0, 1, 0), pitch) * _axis_rotation((1, 0, 0), roll)


def _axis_rotation(axis, angle) -> sympy.Matrix:
    """Rodrigues' rotation about a unit axis: cos θ I + sin θ [k]× + (1 − cos θ) k kᵀ (the identity for θ = 0)."""
    if angle == 0:
        return sympy.eye(3)
    k = sympy.Matrix(axis)
    cross = sympy.Matrix([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    c, s = sympy.cos(angle), sympy.sin(angle)
    return c * sympy.eye(3) + s * cross + (1 - c) * (k * k.T)


def _unit(axis, where) -> tuple:
    norm2 = sum(a**2 for a in axis)
    if norm2 == 0:
        raise InputError(f"{where}: the joint axis is zero")
    if norm2 == 1:
        return tuple(axis)
    norm = sympy.sqrt(norm2)
    return tuple(a / norm for a in axis)


def serial_manipulator(description: RobotDescription, gravity=DEFAULT_GRAVITY, *, name: str | None = None) -> Manipulator:
    """The Manipulator of ``description``: coordinates q1…qn for its moving joints, base to tip."""
    n = len(description.dof)
    q = sympy.symbols(f"q1:{n + 1}", real=True)
    qdot = sympy.symbols(f"qdot1:{n + 1}", real=True)
    coordinate = dict(zip(description.dof, q))
    gravity = sympy.Matrix([as_sympy(g, "gravity") for g in gravity])  # text, if any, through the safe reader
    # the pose of every link in the base frame, and the world axis and origin of every moving joint
    rotation = {description.base: sympy.eye(3)}
    position = {description.base: sympy.zeros(3, 1)}
    axis_of, origin_of = {}, {}
    for joint in description.joints:
        R0 = rotation[joint.parent] * _rotation_rpy(*joint.rpy)
        p0 = position[joint.parent] + rotation[joint.parent] * sympy.Matrix(joint.xyz)
        if joint.kind == "fixed":  # a fixed joint's axis means nothing (the file may give none, or zero)
            rotation[joint.child], position[joint.child] = R0, p0
            continue
        k = _unit(joint.axis, f"{description.source}: joint '{joint.name}'")
        value = coordinate.get(joint.name, joint.locked_at if joint.locked_at is not None else 0)
        if joint.kind in ("revolute", "continuous"):
            rotation[joint.child], position[joint.child] = R0 * _axis_rotation(k, value), p0
        else:
            rotation[joint.child], position[joint.child] = R0, p0 + R0 * sympy.Matrix(k) * value
        if joint.name in coordinate:
            axis_of[joint.name], origin_of[joint.name] = (joint.kind, R0 * sympy.Matrix(k)), p0
    ancestors = _moving_ancestors(description)
    _check_pose_sizes(description, rotation, position, ancestors)
    D = sympy.zeros(n, n)
    potential = sympy.Integer(0)
    for link_name, link in description.links.items():
        if link.inertial is None or link_name not in rotation or not ancestors[link_name]:
            continue  # a massless frame, or a link fixed to the base: no term of D, a constant of G
        inertial = link.inertial
        R = rotation[link_name] * _rotation_rpy(*inertial.rpy)
        p = position[link_name] + rotation[link_name] * sympy.Matrix(inertial.com)
        Jv = p.jacobian(q)
        Jw = sympy.zeros(3, n)
        for joint_name in ancestors[link_name]:
            kind, world_axis = axis_of[joint_name]
            if kind != "prismatic":
                Jw[:, description.dof.index(joint_name)] = world_axis
        body = R.T * Jw  # the angular-velocity Jacobian in the principal frame of the inertia tensor
        D += inertial.mass * (Jv.T * Jv) + body.T * sympy.Matrix(inertial.inertia) * body
        potential += -inertial.mass * (gravity.T * p)[0, 0]
    # D does not depend on the first coordinate: moving the first joint moves the whole arm rigidly, which leaves
    # its kinetic energy unchanged. Written at q1 = 0, D says so structurally (interval covers then need not
    # rediscover sin²q1 + cos²q1 = 1 cell by cell)
    D = _replaced(D, {q[0]: sympy.Integer(0)})
    D = sympy.Matrix(n, n, lambda i, j: D[min(i, j), max(i, j)])  # one expression per pair: symmetric by construction
    return Manipulator(name or description.name, tuple(q), tuple(qdot), D, potential, simplify_coriolis=False)


def _check_pose_sizes(description, rotation, position, ancestors) -> None:
    """Refuse, before D is assembled, an arm whose exact link poses are expressions of more than MAX_POSE_NODES
    nodes (counted as the trees that differentiating D walks). Each rotation an origin composes multiplies them
    (an angle that is not a multiple of π/2 stays a symbolic cos and sin): a seven-joint arm's reach 10⁴–10⁵, a
    chain of a few dozen rotated frames would never finish."""
    sizes = {}

    def size(expr):
        hit = sizes.get(id(expr))
        if hit is None:
            hit = sizes[id(expr)] = (expr, 1 + sum(size(a) for a in expr.args))
        return hit[1]

    for name, link in description.links.items():
        if link.inertial is None or name not in rotation or not ancestors[name]:
            continue
        nodes = sum(size(e) for e in list(rotation[name]) + list(position[name]))
        if nodes > MAX_POSE_NODES:
            raise InputError(f"{description.source}: link '{name}': its exact pose is an expression of {nodes} nodes, "
                             f"past the {MAX_POSE_NODES} lyapcert builds (every nonzero roll, pitch or yaw of the "
                             f"origins between base '{description.base}' and it multiplies the size)")


def _replaced(matrix: sympy.Matrix, rule: dict) -> sympy.Matrix:
    """``matrix.xreplace(rule)``, the same expressions, with each shared subexpression replaced once: the entries of
    D share their subtrees (a link's pose is its parent's, composed), which xreplace walks once per occurrence,
    and that is most of the time a seven-joint arm's D takes to build."""
    done = {}

    def walk(expr):
        hit = done.get(id(expr))
        if hit is not None:
            return hit[1]
        if expr in rule:
            out = rule[expr]
        elif expr.args:
            args = tuple(walk(a) if isinstance(a, sympy.Basic) else a for a in expr.args)
            out = expr.func(*args) if any(new is not old for new, old in zip(args, expr.args)) else expr
        else:
            out = expr
        done[id(expr)] = (expr, out)  # holds expr, so that its id is not reused while the walk runs
        return out

    return matrix.applyfunc(walk)


def _moving_ancestors(description: RobotDescription) -> dict:
    """link -> the moving joints between the base and it."""
    above = {description.base: ()}
    for joint in description.joints:
        above[joint.child] = above[joint.parent] + ((joint.name,) if joint.name in description.dof else ())
    return above
