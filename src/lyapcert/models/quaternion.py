"""Unit quaternions (Euler parameters) q = (η, ε) with the Hamilton product.

Two faces of the same formulas: numpy functions vectorised over leading axes
(simulation, sampling) and sympy functions (exact identities). Both follow
R(η, ε) = (η² − εᵀε)I + 2εεᵀ + 2ηS(ε), and Ṙ = S(ω)R with ω in base
coordinates, so η̇ = −½εᵀω and ε̇ = ½(ηI − S(ε))ω.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import sympy

__all__ = [
    "cross3", "skew", "qmul", "qconj", "rotation", "quaternion_rate", "shortest", "from_axis_angle", "from_rotation",
    "rotation_angle", "rational_axis_rotation", "sym_skew", "sym_qmul", "sym_rotation",
]


def cross3(a, b):
    """a × b over the last axis (np.cross is several times slower on small stacks)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], -1)


def skew(w):
    """S(w) with S(w)x = w × x, vectorised over leading axes."""
    w = np.asarray(w, float)
    zero = np.zeros(w.shape[:-1])
    return np.stack([np.stack([zero, -w[..., 2], w[..., 1]], -1),
                     np.stack([w[..., 2], zero, -w[..., 0]], -1),
                     np.stack([-w[..., 1], w[..., 0], zero], -1)], -2)


def qmul(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    ea, eb = a[..., 1:], b[..., 1:]
    eta = a[..., 0] * b[..., 0] - np.sum(ea * eb, -1)
    eps = a[..., :1] * eb + b[..., :1] * ea + cross3(ea, eb)
    return np.concatenate([eta[..., None], eps], -1)


def qconj(q):
    q = np.asarray(q, float)
    return np.concatenate([q[..., :1], -q[..., 1:]], -1)


def rotation(q):
    q = np.asarray(q, float)
    eta, eps = q[..., 0], q[..., 1:]
    eye = np.broadcast_to(np.eye(3), q.shape[:-1] + (3, 3))
    return ((eta ** 2 - np.sum(eps * eps, -1))[..., None, None] * eye + 2 * eps[..., :, None] * eps[..., None, :]
            + 2 * eta[..., None, None] * skew(eps))


def quaternion_rate(q, omega):
    """q̇ for the spatial angular velocity ω (Ṙ = S(ω)R)."""
    q, omega = np.asarray(q, float), np.asarray(omega, float)
    eta, eps = q[..., 0], q[..., 1:]
    eta_dot = -0.5 * np.sum(eps * omega, -1)
    eps_dot = 0.5 * (eta[..., None] * omega - cross3(eps, omega))
    return np.concatenate([eta_dot[..., None], eps_dot], -1)


def shortest(q):
    """The representative with η ≥ 0 (the controller's `shortest` reading)."""
    q = np.asarray(q, float)
    return np.where(q[..., :1] < 0, -q, q)


def from_axis_angle(axis, angle):
    axis = np.asarray(axis, float)
    axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    angle = np.asarray(angle, float)
    return np.concatenate([np.cos(angle / 2)[..., None], np.sin(angle / 2)[..., None] * axis], -1)


def from_rotation(R):
    """Euler parameters of a rotation matrix with η ≥ 0 (Shepperd's method, one matrix)."""
    R = np.asarray(R, float)
    trace = np.trace(R)
    candidates = [trace, R[0, 0], R[1, 1], R[2, 2]]
    k = int(np.argmax(candidates))
    if k == 0:
        eta = 0.5 * np.sqrt(1 + trace)
        q = np.array([eta, (R[2, 1] - R[1, 2]) / (4 * eta), (R[0, 2] - R[2, 0]) / (4 * eta),
                      (R[1, 0] - R[0, 1]) / (4 * eta)])
    else:
        i, j, m = [(0, 1, 2), (1, 2, 0), (2, 0, 1)][k - 1]
        e = 0.5 * np.sqrt(1 + R[i, i] - R[j, j] - R[m, m])
        q = np.zeros(4)
        q[1 + i] = e
        q[0] = (R[m, j] - R[j, m]) / (4 * e)
        q[1 + j] = (R[j, i] + R[i, j]) / (4 * e)
        q[1 + m] = (R[m, i] + R[i, m]) / (4 * e)
    return shortest(q)


def rotation_angle(q):
    """Angle of the rotation a unit quaternion represents, in [0, π]."""
    q = np.asarray(q, float)
    return 2 * np.arctan2(np.linalg.norm(q[..., 1:], axis=-1), np.abs(q[..., 0]))


def rational_axis_rotation(axis_index: int, angle: float, max_denominator: int = 10**9) -> tuple:
    """An exactly unit rational quaternion for a rotation about a coordinate axis by (nearly) ``angle``.

    With t = tan(angle/4) rounded to a rational, ((1 − t²)/(1 + t²), 2t/(1 + t²)·e_i) is exactly
    unit and rotates by 4·atan(t); the difference to ``angle`` is returned with it.
    """
    t = Fraction(np.tan(angle / 4)).limit_denominator(max_denominator)
    eta = (1 - t * t) / (1 + t * t)
    eps = [Fraction(0)] * 3
    eps[axis_index] = 2 * t / (1 + t * t)
    return (eta, *eps), abs(4 * np.arctan(float(t)) - angle)


# ---------------------------------------------------------------- sympy versions


def sym_skew(w):
    return sympy.Matrix([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def sym_qmul(a, b):
    ea, eb = sympy.Matrix(a[1:]), sympy.Matrix(b[1:])
    eta = a[0] * b[0] - (ea.T * eb)[0]
    eps = a[0] * eb + b[0] * ea + ea.cross(eb)
    return [sympy.expand(eta)] + [sympy.expand(e) for e in eps]


def sym_rotation(q, expand: bool = True):
    """R(η, ε); ``expand=False`` keeps the products unexpanded (for compiled evaluation, where cse shares them)."""
    eta, eps = q[0], sympy.Matrix(q[1:])
    R = (eta ** 2 - (eps.T * eps)[0]) * sympy.eye(3) + 2 * eps * eps.T + 2 * eta * sym_skew(eps)
    return R.applyfunc(sympy.expand) if expand else R
