"""What the numbers of a physical arm may be: the rules and bounds the URDF and DH readers enforce, exactly.

A link's inertial (mass m, inertia tensor I about the centre of mass) is physical when m ≥ 0 and the tensor is
that of some mass distribution: I ⪰ 0 and its principal moments satisfy the triangle inequality (each at most
the sum of the other two). Both are Σ = (tr I / 2)·1 − I ⪰ 0, Σ being the distribution's second moment
∫ r rᵀ dm about its centre; a point mass (I = 0), a rod and a lamina are the degenerate cases it allows (sensor
frames carry point masses). m = 0 needs I = 0, and such a link is a massless frame. The checks are on the exact
rationals the files hold: principal minors, no eigenvalue computed.

Magnitudes no real arm reaches are refused (named constants below), so that no later floating-point step meets
an overflow: a mass of 1e300 kg once made the conic solver panic.

``robot_description.positive_definite_everywhere`` is the premise a proof needs of a model built from a description: D(q) ≻ 0 at
every configuration q, shown from the links alone (see its docstring).
"""

from __future__ import annotations

from itertools import combinations

import sympy

from lyapcert.core.errors import InputError

__all__ = ["MAX_ANGLE", "MAX_GRAVITY", "MAX_INERTIA", "MAX_LENGTH", "MAX_MASS", "MIN_MASS", "check_angle",
           "check_gravity", "check_inertial", "check_length", "definite_inertia"]

#: the heaviest link read [kg] (industrial arms' heaviest links weigh about a tonne)
MAX_MASS = sympy.Integer(10)**4
#: the lightest link with a mass [kg] (a microgram; lighter is written 0, a massless frame)
MIN_MASS = sympy.Rational(1, 10**9)
#: the largest entry of an inertia tensor [kg·m²]
MAX_INERTIA = sympy.Integer(10)**6
#: the largest length read [m]: joint origins, centres of mass, DH lengths, prismatic limits and locks
MAX_LENGTH = sympy.Integer(100)
#: the largest angle read [rad] (about 16 turns): roll, pitch and yaw, DH angles, revolute limits and locks
MAX_ANGLE = sympy.Integer(100)
#: the largest gravity component [m/s²] (about 100 g)
MAX_GRAVITY = sympy.Integer(1000)


def _bounded(value, bound, unit, where) -> sympy.Expr:
    if isinstance(value, int):  # the exact zeros and offsets the DH reader writes itself
        value = sympy.Integer(value)
    if not (value.is_real and value.is_finite):
        raise InputError(f"{where}: expected a finite real number, found {value}")
    if abs(value) > bound:
        raise InputError(f"{where}: {_shown(value)} {unit} is beyond the ±{bound} {unit} lyapcert reads "
                         "(no real arm comes near it)")
    return value


def check_length(value, where: str) -> sympy.Expr:
    return _bounded(value, MAX_LENGTH, "m", where)


def check_angle(value, where: str) -> sympy.Expr:
    return _bounded(value, MAX_ANGLE, "rad", where)


def check_gravity(value, where: str) -> sympy.Expr:
    return _bounded(value, MAX_GRAVITY, "m/s²", where)


def _shown(value) -> str:
    text = str(value)
    return text if len(text) <= 12 else f"{float(value):.6g}"


def check_inertial(mass, inertia: sympy.ImmutableMatrix, where: str) -> bool:
    """Refuse (one line, ``where`` naming the link) an inertial that is not physical or not in bounds; True when
    it has a mass, False for m = 0 with I = 0 (a massless frame)."""
    if not (mass.is_real and mass.is_finite):
        raise InputError(f"{where} mass: expected a finite real number, found {mass}")
    if mass < 0:
        raise InputError(f"{where} mass: {_shown(mass)} kg is negative; a mass is positive (or 0 for a massless "
                         "frame)")
    if mass > MAX_MASS:
        raise InputError(f"{where} mass: {_shown(mass)} kg is beyond the {MAX_MASS} kg lyapcert reads")
    for i, j in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)):
        entry = inertia[i, j]
        if not (entry.is_real and entry.is_finite):
            raise InputError(f"{where} inertia: expected finite real numbers, found {entry}")
        if abs(entry) > MAX_INERTIA:
            raise InputError(f"{where} inertia: i{'xyz'[i]}{'xyz'[j]} = {_shown(entry)} kg·m² is beyond the "
                             f"±{MAX_INERTIA} kg·m² lyapcert reads")
    if mass == 0:
        if any(entry != 0 for entry in inertia):
            raise InputError(f"{where}: mass 0 with a nonzero inertia tensor is not physical (a massless frame has "
                             "inertia 0)")
        return False
    if mass < MIN_MASS:
        raise InputError(f"{where} mass: {_shown(mass)} kg is below the {MIN_MASS} kg lyapcert reads (write 0 for a "
                         "massless frame)")
    if not _semidefinite(inertia):
        raise InputError(f"{where} inertia: the tensor is not positive semidefinite (a principal minor is negative); "
                         "no mass distribution has it")
    trace = inertia.trace()
    if not _semidefinite(sympy.ImmutableMatrix(3, 3, lambda i, j: (trace / 2 if i == j else 0) - inertia[i, j])):
        raise InputError(f"{where} inertia: the principal moments break the triangle inequality (one exceeds the sum "
                         "of the other two); no mass distribution has them")
    return True


def _semidefinite(matrix) -> bool:
    """Every principal minor ≥ 0, exactly: A ⪰ 0 for a symmetric A."""
    return all(matrix.extract(list(rows), list(rows)).det() >= 0
               for size in (1, 2, 3) for rows in combinations(range(3), size))


def definite_inertia(matrix) -> bool:
    """Leading principal minors > 0 (Sylvester), exactly."""
    return all(matrix[:k, :k].det() > 0 for k in (1, 2, 3))
