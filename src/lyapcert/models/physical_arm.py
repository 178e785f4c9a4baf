"""What the numbers of a physical arm may be: the rules and bounds the URDF and DH readers enforce, exactly.

A link's inertial (mass m, inertia tensor I about the centre of mass) is physical when m ≥ 0 and the tensor is
that of some mass distribution: I ⪰ 0 and its principal moments satisfy the triangle inequality (each at most
the sum of the other two). Both are Σ = (tr I / 2)·1 − I ⪰ 0, Σ being the distribution's second moment
∫ r rᵀ dm about its centre; a point mass (I = 0), a rod and a lamina are the degenerate cases it allows (sensor
frames carry point masses). m = 0 needs I = 0, and such a link is a massless frame. The checks are on the exact
rationals the files hold: principal minors, no eigenvalue computed.

Magnitudes no real arm reaches are refused (named constants below), so that no later floating-point step meets
an overflow: a mass of 1e300 kg once made the conic solver panic.

``positive_definite_everywhere`` is the premise a proof needs of a model built from a description: D(q) ≻ 0 at
every configuration q, shown from the links alone (see its docstring).
"""

from __future__ import annotations

from itertools import combinations

import sympy

from lyapcert.core.errors import InputError

__all__ = ["MAX_ANGLE", "MAX_GRAVITY", "MAX_INERTIA", "MAX_LENGTH", "MAX_MASS", "MIN_MASS", "check_angle",
           "check_gravity", "check_inertial", "check_length", "positive_definite_everywhere"]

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


def _definite(matrix) -> bool:
    """Leading principal minors > 0 (Sylvester), exactly."""
    return all(matrix[:k, :k].det() > 0 for k in (1, 2, 3))


def positive_definite_everywhere(description) -> tuple[bool, str]:
    """Whether D(q) ≻ 0 at every configuration follows from the links alone, and why.

    With V_k the twist of the body moved by the k-th moving joint (its child link and every link rigidly attached
    to it) and Ī_k its spatial inertia, q̇ᵀD(q)q̇ = Σ_k V_kᵀĪ_kV_k, V_1 = S_1 q̇_1, V_k = X_k(q)V_{k−1} + S_kq̇_k, each
    S_k ≠ 0 (a unit axis). When every Ī_k ≻ 0, q̇ᵀDq̇ = 0 forces V_1 = 0, so q̇_1 = 0, then V_2 = S_2q̇_2 = 0, and so
    on: D(q) ≻ 0 for every q. Ī_k ≻ 0 holds when the body holds a link with m > 0 and I ≻ 0 (the other links add
    positive semidefinite terms); this is checked exactly. A body of point masses or rods alone may still have
    Ī_k ≻ 0, which this test does not decide: it then says so and proves nothing."""
    from lyapcert.models.robot_description import rigid_bodies

    undecided = []
    for joint, links in rigid_bodies(description).items():
        if not any(description.links[link].inertial is not None and description.links[link].inertial.mass > 0
                   and _definite(description.links[link].inertial.inertia) for link in links):
            undecided.append(joint)
    if undecided:
        return False, ("no link with m > 0 and a positive definite inertia tensor on the body moved by joint(s) "
                       + ", ".join(f"'{j}'" for j in undecided) + ": D(q) ≻ 0 is not shown from the links alone")
    return True, (f"every body the {len(description.dof)} moving joints carry holds a link with m > 0 and I ≻ 0 "
                  "(exact): its spatial inertia is positive definite, so q̇ᵀD(q)q̇ = 0 forces q̇ = 0 joint by joint, "
                  "at every q")
