"""A serial arm as data: its joints and the inertial parameters of its links, read from a URDF file or a DH table.

Every number is exact. A URDF is read with urdf-parser-py (a maintained parser, not our own XML code); the
parser hands back floats, and each becomes the rational of its shortest round-trip decimal, which is the decimal
written in the file for every number of up to 15 significant digits. A DH table's entries go through the
project's safe expression reader, so ``"pi/2"`` is π/2 exactly.

The file itself is read by ``urdf_file`` (a regular file of bounded size, unique link and joint names, the
elements that carry no dynamics dropped). The description is checked here, one line naming what is wrong: an
unknown link or joint name, a floating or planar joint, a link with two parents (a closed chain), a moving
branch off the base→tip chain that is not locked, more than MAX_MOVING_JOINTS moving joints or MAX_MOVED_LINKS
moved links, a moving joint with a zero axis or with lower > upper, a <mimic> coupling to a joint that moves,
a moved link whose inertial is not physical or out of bounds (``physical_arm``), or a moving joint whose body
has no mass.

What the format allows is read as it says: a fixed joint's axis, limits and mimic mean nothing and are ignored
(a zero axis included); a moving joint whose limits are equal cannot move and is held at that value, as a lock
would hold it (a [model.limits] range for it moves it again); a joint that mimics a held joint is held where the
<mimic> puts it; m = 0 with a zero inertia tensor is a massless frame. Links fixed to the base enter neither D
nor τg and are not checked.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field, replace
from fractions import Fraction
from pathlib import Path

import sympy

from lyapcert.core.errors import InputError
from lyapcert.core.gainfile import exact_number
from lyapcert.models.physical_arm import MAX_LENGTH, check_angle, check_inertial, check_length, definite_inertia
from lyapcert.models.urdf_file import parse_urdf, read_urdf_bytes

__all__ = ["DOF_KINDS", "positive_definite_everywhere", "MAX_MOVED_LINKS", "MAX_MOVING_JOINTS", "Inertial", "JointSpec", "LinkSpec", "RobotDescription",
           "dh_description", "rigid_bodies", "urdf_description"]

#: the most moving joints an arm may have: the certificates and covers are built and measured for up to seven
MAX_MOVING_JOINTS = 7
#: the most links an arm may move (a seven-joint arm with a gripper moves about twenty)
MAX_MOVED_LINKS = 100
#: joint kinds that carry a degree of freedom
DOF_KINDS = ("revolute", "continuous", "prismatic")
_RIGID_KINDS = ("fixed",)
_REFUSED_KINDS = ("floating", "planar")


@dataclass(frozen=True)
class Inertial:
    """Mass, centre of mass and inertia tensor (about the centre of mass) in the link's frame, rotated by rpy."""

    mass: sympy.Expr
    com: tuple  # 3 exact numbers
    rpy: tuple  # 3 exact numbers: the frame the inertia tensor is written in
    inertia: sympy.ImmutableMatrix  # 3x3 symmetric, exact


@dataclass(frozen=True)
class JointSpec:
    """A joint: the pose of its frame in the parent link's frame (xyz, rpy) and its axis in that frame."""

    name: str
    kind: str  # revolute, continuous, prismatic or fixed
    parent: str
    child: str
    xyz: tuple
    rpy: tuple
    axis: tuple | None  # None for a fixed joint: its axis means nothing
    limits: tuple | None = None  # (lower, upper) exact, from the file; None: none given
    locked_at: sympy.Expr | None = None  # held fixed at this value (a `lock` entry, equal limits or a <mimic>)
    mimic: tuple | None = None  # (leader joint, multiplier, offset) of a <mimic>: value = multiplier·leader + offset

    @property
    def moves(self) -> bool:
        return self.kind in DOF_KINDS and self.locked_at is None


@dataclass(frozen=True)
class LinkSpec:
    name: str
    inertial: Inertial | None


@dataclass(frozen=True)
class RobotDescription:
    """The links that move with the arm and the joints between them, from the base link outwards.

    ``joints`` are every joint of the base link's subtree, each after its parent's; ``dof`` names the joints
    that move, base to tip, in the order of the coordinates q1, q2, …"""

    name: str
    base: str
    tip: str
    links: dict  # name -> LinkSpec
    joints: tuple  # JointSpec, parents first
    dof: tuple  # names of the moving joints along base -> tip
    source: str
    notes: tuple = field(default_factory=tuple)

    def joint(self, name: str) -> JointSpec:
        return next(j for j in self.joints if j.name == name)

    def joint_domain(self, name: str) -> tuple:
        """A coordinate's domain: the file's limits for a revolute or prismatic joint, the full circle for a
        continuous one (for a revolute joint without limits as well)."""
        joint = self.joint(name)
        if joint.kind == "continuous" or (joint.kind == "revolute" and joint.limits is None):
            return (sympy.Integer(0), 2 * sympy.pi)
        if joint.limits is None:
            raise InputError(f"{self.source}: prismatic joint '{name}' has no limits; give them in [model.limits]")
        return joint.limits


def _exact(value, where: str) -> sympy.Expr:
    """An exact real number from a parsed file: a float by its shortest decimal, text by the safe reader."""
    if isinstance(value, Fraction):
        return sympy.Rational(value.numerator, value.denominator)
    if isinstance(value, sympy.Basic) and value.is_number:
        return value
    source, _, field_name = where.partition(": ")
    return exact_number(value, field_name or where, source if field_name else "<input>")


def _triple(values, where: str, default=(0, 0, 0)) -> tuple:
    values = default if values is None else values
    if len(values) != 3:
        raise InputError(f"{where}: expected 3 numbers, found {len(values)}")
    return tuple(_exact(v, f"{where}[{i}]") for i, v in enumerate(values))


def _inertia_matrix(ixx, ixy, ixz, iyy, iyz, izz) -> sympy.ImmutableMatrix:
    return sympy.ImmutableMatrix([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def urdf_description(path, *, base: str | None = None, tip: str | None = None, lock: dict | None = None,
                     source: str | None = None, ranged=()) -> RobotDescription:
    """The serial arm of a URDF file from ``base`` (default: the root link) to ``tip`` (default: the end of the
    one chain of moving joints), with the joints of ``lock`` (name -> value) held fixed. ``ranged`` names the
    joints whose domain the caller gives (a [model.limits] table): equal limits in the file do not hold them."""
    path = Path(path)
    where = source or str(path)
    robot = parse_urdf(read_urdf_bytes(path, where), where)
    links = {}
    for link in robot.links:
        inertial = None
        if link.inertial is not None and link.inertial.mass is not None:
            i = link.inertial.inertia
            origin = link.inertial.origin
            at = f"{where}: link '{link.name}' inertial"
            if i is None:
                raise InputError(f"{at}: no <inertia>")
            inertial = Inertial(_exact(link.inertial.mass, f"{at} mass"),
                                _triple(origin.xyz if origin else None, f"{at} origin xyz"),
                                _triple(origin.rpy if origin else None, f"{at} origin rpy"),
                                _inertia_matrix(*(_exact(getattr(i, k), f"{at} {k}")
                                                  for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))))
        links[link.name] = LinkSpec(link.name, inertial)
    joints = []
    for joint in robot.joints:
        at = f"{where}: joint '{joint.name}'"
        if joint.type in _REFUSED_KINDS:
            raise InputError(f"{at}: a {joint.type} joint is not supported (a serial arm on a fixed base only)")
        if joint.type not in DOF_KINDS + _RIGID_KINDS:
            raise InputError(f"{at}: unknown joint type '{joint.type}'")
        origin = joint.origin
        xyz = _triple(origin.xyz if origin else None, f"{at} origin xyz")
        rpy = _triple(origin.rpy if origin else None, f"{at} origin rpy")
        if joint.type == "fixed":  # its axis, limits and mimic mean nothing, and the format lets them be anything
            joints.append(JointSpec(joint.name, joint.type, joint.parent, joint.child, xyz, rpy, None))
            continue
        limits = None  # a continuous joint's limits mean nothing; a revolute joint without <limit> turns freely
        if joint.type in ("revolute", "prismatic") and joint.limit is not None:
            limits = (_exact(joint.limit.lower, f"{at} limit lower"), _exact(joint.limit.upper, f"{at} limit upper"))
        mimic = None
        if joint.mimic is not None:
            mimic = (joint.mimic.joint,
                     _exact(1 if joint.mimic.multiplier is None else joint.mimic.multiplier, f"{at} mimic multiplier"),
                     _exact(0 if joint.mimic.offset is None else joint.mimic.offset, f"{at} mimic offset"))
        joints.append(JointSpec(joint.name, joint.type, joint.parent, joint.child, xyz, rpy,
                                _triple(joint.axis, f"{at} axis", default=(1, 0, 0)), limits, mimic=mimic))
    return _serial(robot.name or path.stem, links, joints, base, tip, lock or {}, where, set(ranged))


def _serial(name, links, joints, base, tip, lock, where, ranged=frozenset()) -> RobotDescription:
    children = {}
    for joint in joints:
        if joint.parent not in links or joint.child not in links:
            missing = joint.parent if joint.parent not in links else joint.child
            raise InputError(f"{where}: joint '{joint.name}' names link '{missing}', which the file does not define")
        if joint.child in children:
            raise InputError(f"{where}: link '{joint.child}' has two parent joints ('{children[joint.child].name}' "
                             f"and '{joint.name}'): a closed chain is not supported")
        children[joint.child] = joint
    roots = [link for link in links if link not in children]
    if len(roots) != 1:
        raise InputError(f"{where}: expected one root link, found {len(roots)} ({', '.join(roots[:4])})")
    base = base or roots[0]
    for role, link in (("base", base), ("tip", tip)):
        if link is not None and link not in links:
            raise InputError(f"{where}: {role} link '{link}' is not a link of the file")
    names = {j.name for j in joints}
    unknown = [j for j in lock if j not in names]
    if unknown:
        raise InputError(f"{where}: lock: unknown joint '{unknown[0]}'")
    notes = []
    joints = [j if j.name not in lock else _locked(j, lock[j.name], where) for j in joints]
    # a joint the caller gives a range for moves within it: the file's limits for it are not read
    joints = [_held_by_limits(j, where, notes) if j.name not in ranged else replace(j, limits=None) for j in joints]
    by_parent = {}
    for joint in joints:
        by_parent.setdefault(joint.parent, []).append(joint)
    subtree, frontier = [], deque([base])
    while frontier:  # breadth first from the base: every joint after its parent's
        link = frontier.popleft()
        for joint in by_parent.get(link, []):
            subtree.append(joint)
            frontier.append(joint.child)
    subtree = _mimics_resolved(subtree, {j.name: j for j in joints}, where, notes)
    by_parent = {}
    for joint in subtree:
        by_parent.setdefault(joint.parent, []).append(joint)
    for joint in subtree:
        _check_joint(joint, where)
    if tip is None:
        tip = _only_chain_end(base, subtree, by_parent, where)
    chain, link = [], tip
    while link != base:
        joint = children.get(link)
        if joint is None:
            raise InputError(f"{where}: tip link '{tip}' is not below base link '{base}'")
        chain.append(joint)
        link = joint.parent
    chain.reverse()
    on_chain = {j.name for j in chain}
    subtree_by_name = {j.name: j for j in subtree}
    chain = [subtree_by_name[j.name] for j in chain]
    for joint in subtree:
        if joint.moves and joint.name not in on_chain:
            raise InputError(f"{where}: joint '{joint.name}' ({joint.kind}) moves a branch off the {base}→{tip} chain; "
                             f"lock it (lock = {{ {joint.name} = 0 }}) or choose another tip")
    dof = tuple(j.name for j in chain if j.moves)
    if not dof:
        held = [j.name for j in (chain or subtree) if j.kind in DOF_KINDS and j.name not in lock]
        why = f" (held by their limits or a <mimic>: {', '.join(held)})" if held else ""
        raise InputError(f"{where}: no moving joint between base '{base}' and tip '{tip}'{why}")
    if len(dof) > MAX_MOVING_JOINTS:
        raise InputError(f"{where}: {len(dof)} joints move between base '{base}' and tip '{tip}'; lyapcert models at "
                         f"most {MAX_MOVING_JOINTS}: lock the others (lock = {{ {dof[-1]} = 0 }}) or choose another tip")
    links = _physical_links(links, subtree, base, where)
    for joint in chain:
        if joint.moves and not any(links[link].inertial is not None
                                   for link in _rigidly_attached(joint.child, by_parent)):
            raise InputError(f"{where}: link '{joint.child}' (moved by joint '{joint.name}') has no <inertial> with a "
                             "mass, nor has any link fixed to it")
    notes += [f"link '{j.child}' has no inertial: a massless frame" for j in subtree
              if links[j.child].inertial is None]
    return RobotDescription(name, base, tip, links, tuple(subtree), dof, where, tuple(notes))


def _held_by_limits(joint: JointSpec, where, notes) -> JointSpec:
    """A joint whose limits are equal cannot move: it is held at that value (as a lock would hold it)."""
    if not joint.moves or joint.limits is None or joint.limits[0] != joint.limits[1]:
        return joint
    value = joint.limits[0]
    notes.append(f"joint '{joint.name}': its <limit> has lower = upper = {value}, so it is held there (give its "
                 "range in [model.limits] to move it)")
    return replace(joint, locked_at=value)


def _mimics_resolved(subtree, by_name, where, notes) -> list:
    """Each moving-kind joint of the subtree with a <mimic> (value = multiplier·leader + offset) is held at the
    value its leader's hold gives it, or, if held already, must agree with it; a coupling to a leader that moves is
    refused: the model has one coordinate per moving joint."""
    held = {}

    def held_at(name, trail):
        joint = by_name[name]
        if joint.kind not in DOF_KINDS:
            return sympy.Integer(0)  # a fixed joint stays at its origin
        if joint.mimic is None or joint.name in held:
            return joint.locked_at if joint.name not in held else held[joint.name]
        leader, multiplier, offset = joint.mimic
        at = f"{where}: joint '{joint.name}' <mimic joint='{leader}'>"
        if leader not in by_name:
            raise InputError(f"{at}: names no joint of the file")
        if leader in trail:
            raise InputError(f"{at}: the mimic joints form a cycle ({' → '.join(trail + (leader,))})")
        value = held_at(leader, trail + (leader,))
        if value is None:
            raise InputError(f"{at}: '{joint.name}' follows '{leader}', which moves; one coordinate per moving joint "
                             f"is modelled: lock '{leader}' (then '{joint.name}' follows it) or lock both")
        follows = multiplier * value + offset
        if joint.locked_at is not None and joint.locked_at != follows:
            raise InputError(f"{at}: held at {joint.locked_at}, but the <mimic> makes it {multiplier}·{value} + "
                             f"{offset} = {follows}")
        held[joint.name] = follows
        return follows

    out = []
    for joint in subtree:
        if joint.kind in DOF_KINDS and joint.mimic is not None:
            value = held_at(joint.name, (joint.name,))
            if joint.locked_at is None:
                notes.append(f"joint '{joint.name}' follows '{joint.mimic[0]}' (<mimic>): held at {value}")
                joint = replace(joint, locked_at=value)
        out.append(joint)
    return out


def _check_joint(joint: JointSpec, where) -> None:
    """A joint of the arm: its numbers in bounds, a moving-kind joint's axis nonzero, a moving joint's limits in
    order (a held joint's limits, like a fixed joint's, mean nothing)."""
    at = f"{where}: joint '{joint.name}'"
    for i, value in enumerate(joint.xyz):
        check_length(value, f"{at} origin xyz[{i}]")
    for i, value in enumerate(joint.rpy):
        check_angle(value, f"{at} origin rpy[{i}]")
    if joint.kind == "fixed":
        return
    axis = tuple(sympy.Integer(a) if isinstance(a, int) else a for a in joint.axis)  # the DH reader writes ints
    if all(a == 0 for a in axis):
        raise InputError(f"{at} <axis xyz='0 0 0'>: a {joint.kind} joint turns or slides about its axis, which must "
                         "be nonzero")
    if not all(a.is_real and a.is_finite for a in axis) or max(abs(a) for a in axis) > MAX_LENGTH:
        raise InputError(f"{at} axis: expected a direction of finite components up to {MAX_LENGTH}")
    bounded = check_length if joint.kind == "prismatic" else check_angle
    if joint.locked_at is not None:
        bounded(joint.locked_at, f"{at} held value")
        return
    if joint.limits is not None:
        lower, upper = (bounded(v, f"{at} limit {side}") for v, side in zip(joint.limits, ("lower", "upper")))
        if not lower < upper:
            raise InputError(f"{at} <limit lower='{lower}' upper='{upper}'>: a moving joint needs lower < upper "
                             "(lock it, or give its range in [model.limits])")


def _physical_links(links, subtree, base, where) -> dict:
    """The links the arm moves (below a moving joint) with their inertials checked (physical_arm.check_inertial);
    m = 0 with I = 0 becomes a massless frame. Links fixed to the base enter neither D nor τg and are not read."""
    moved, above = [], {base: False}
    for joint in subtree:
        above[joint.child] = above[joint.parent] or joint.moves
        if above[joint.child]:
            moved.append(joint.child)
    if len(moved) > MAX_MOVED_LINKS:
        raise InputError(f"{where}: the arm moves {len(moved)} links; lyapcert models at most {MAX_MOVED_LINKS} "
                         "(a chain of frames after the tip is the usual cause: remove them, or choose another tip)")
    links = dict(links)
    for name in moved:
        inertial = links[name].inertial
        if inertial is None:
            continue
        at = f"{where}: link '{name}' inertial"
        for i, value in enumerate(inertial.com):
            check_length(value, f"{at} origin xyz[{i}]")
        for i, value in enumerate(inertial.rpy):
            check_angle(value, f"{at} origin rpy[{i}]")
        if not check_inertial(inertial.mass, inertial.inertia, at):
            links[name] = LinkSpec(name, None)
    return links


def _locked(joint: JointSpec, value, where) -> JointSpec:
    if joint.kind not in DOF_KINDS:
        raise InputError(f"{where}: lock: joint '{joint.name}' is {joint.kind}, not a moving joint")
    return replace(joint, locked_at=_exact(value, f"lock.{joint.name}"))


def _rigidly_attached(link, by_parent) -> list:
    """``link`` and the links fixed to it (through fixed or locked joints): one rigid body."""
    body, frontier = [link], [link]
    while frontier:
        for joint in by_parent.get(frontier.pop(), []):
            if not joint.moves:
                body.append(joint.child)
                frontier.append(joint.child)
    return body


def rigid_bodies(description: RobotDescription) -> dict:
    """moving joint -> the links of the body it moves: its child link and every link rigidly attached to it."""
    by_parent = {}
    for joint in description.joints:
        by_parent.setdefault(joint.parent, []).append(joint)
    return {name: _rigidly_attached(description.joint(name).child, by_parent) for name in description.dof}


def _only_chain_end(base, subtree, by_parent, where) -> str:
    moves_below = {}  # link -> whether a moving joint lies below it, children first
    for joint in reversed(subtree):
        moves_below[joint.parent] = moves_below.get(joint.parent, False) or joint.moves \
            or moves_below.get(joint.child, False)
    link = base
    while True:
        below = [j for j in by_parent.get(link, []) if j.moves or moves_below.get(j.child, False)]
        if len(below) > 1:
            raise InputError(f"{where}: the arm branches at link '{link}' (joints "
                             f"{', '.join(repr(j.name) for j in below)}); give the tip link")
        if not below:
            return link
        link = below[0].child


#: the columns of a DH table row (standard convention: T = Rz(θ + q) Tz(d) Tx(a) Rx(α))
DH_COLUMNS = ("a", "alpha", "d", "theta", "mass", "com", "inertia")


def dh_description(rows, *, name: str = "DH arm", source: str = "<input>") -> RobotDescription:
    """A revolute arm from a standard DH table: one row per joint with a, alpha, d, theta (offset) and the link's
    mass, centre of mass ``com`` [x, y, z] and inertia tensor about it ``inertia`` ([ixx, ixy, ixz, iyy, iyz, izz]
    or a 3x3 list), both in the DH frame of the link. ``source`` names the file in messages."""
    if not isinstance(rows, (list, tuple)) or not rows:
        raise InputError(f"{source}: model.dh: expected a list of joint rows (tables with {', '.join(DH_COLUMNS)})")
    links = {"base": LinkSpec("base", None)}
    joints = []
    for index, row in enumerate(rows):
        at = f"{source}: model.dh[{index}]"
        if not isinstance(row, dict):
            raise InputError(f"{at}: expected a table with {', '.join(DH_COLUMNS)}")
        unknown = set(row) - set(DH_COLUMNS)
        if unknown:
            raise InputError(f"{at}: unknown field '{sorted(unknown)[0]}'; expected {', '.join(DH_COLUMNS)}")
        missing = [c for c in DH_COLUMNS if c not in row and c != "theta"]
        if missing:
            raise InputError(f"{at}: missing field '{missing[0]}'")
        a, d = (check_length(_exact(row[k], f"{at}.{k}"), f"{at}.{k}") for k in ("a", "d"))
        alpha = check_angle(_exact(row["alpha"], f"{at}.alpha"), f"{at}.alpha")
        theta = check_angle(_exact(row.get("theta", 0), f"{at}.theta"), f"{at}.theta")
        mass = _exact(row["mass"], f"{at}.mass")
        if not (mass.is_number and mass > 0):
            raise InputError(f"{at}.mass: expected a positive number, found {row['mass']!r}")
        inertia = _dh_inertia(row["inertia"], f"{at}.inertia")
        check_inertial(mass, inertia, at)  # before _serial's check of the same, to name the row
        # the joint turns about z of the previous DH frame; the link frame then follows Rz(θ) Tz(d) Tx(a) Rx(α):
        # a joint frame (turning, before the offset), and the link's DH frame as a fixed child of it
        turn, link = f"joint{index + 1}", f"link{index + 1}"
        parent = "base" if index == 0 else f"link{index}"
        joints.append(JointSpec(turn, "continuous", parent, f"{turn}_frame", (0, 0, 0), (0, 0, 0), (0, 0, 1)))
        joints.append(JointSpec(f"{turn}_dh", "fixed", f"{turn}_frame", f"{link}_z", (0, 0, d), (0, 0, theta), (1, 0, 0)))
        joints.append(JointSpec(f"{link}_dh", "fixed", f"{link}_z", link, (a, 0, 0), (alpha, 0, 0), (1, 0, 0)))
        links[f"{turn}_frame"] = LinkSpec(f"{turn}_frame", None)
        links[f"{link}_z"] = LinkSpec(f"{link}_z", None)
        com = tuple(check_length(c, f"{at}.com[{i}]") for i, c in enumerate(_triple(row["com"], f"{at}.com")))
        links[link] = LinkSpec(link, Inertial(mass, com, (0, 0, 0), inertia))
    # each joint moves a massless joint frame; the link's mass sits on its DH frame, fixed below that frame
    return _serial(name, links, joints, "base", f"link{len(rows)}", {}, source)


def _dh_inertia(value, where) -> sympy.ImmutableMatrix:
    if isinstance(value, (list, tuple)) and len(value) == 6 and not any(isinstance(v, (list, tuple)) for v in value):
        return _inertia_matrix(*(_exact(v, f"{where}[{i}]") for i, v in enumerate(value)))
    if isinstance(value, (list, tuple)) and len(value) == 3 and all(isinstance(r, (list, tuple)) and len(r) == 3
                                                                     for r in value):
        matrix = sympy.ImmutableMatrix([[_exact(v, f"{where}[{i}][{j}]") for j, v in enumerate(r)]
                                        for i, r in enumerate(value)])
        if matrix != matrix.T:
            raise InputError(f"{where}: the inertia tensor must be symmetric")
        return matrix
    raise InputError(f"{where}: expected [ixx, ixy, ixz, iyy, iyz, izz] or a 3x3 list")


def positive_definite_everywhere(description) -> tuple[bool, str]:
    """Whether D(q) ≻ 0 at every configuration follows from the links alone, and why.

    With V_k the twist of the body moved by the k-th moving joint (its child link and every link rigidly attached
    to it) and Ī_k its spatial inertia, q̇ᵀD(q)q̇ = Σ_k V_kᵀĪ_kV_k, V_1 = S_1 q̇_1, V_k = X_k(q)V_{k−1} + S_kq̇_k, each
    S_k ≠ 0 (a unit axis). When every Ī_k ≻ 0, q̇ᵀDq̇ = 0 forces V_1 = 0, so q̇_1 = 0, then V_2 = S_2q̇_2 = 0, and so
    on: D(q) ≻ 0 for every q. Ī_k ≻ 0 holds when the body holds a link with m > 0 and I ≻ 0 (the other links add
    positive semidefinite terms); this is checked exactly. A body of point masses or rods alone may still have
    Ī_k ≻ 0, which this test does not decide: it then says so and proves nothing."""
    undecided = []
    for joint, links in rigid_bodies(description).items():
        if not any(description.links[link].inertial is not None and description.links[link].inertial.mass > 0
                   and definite_inertia(description.links[link].inertial.inertia) for link in links):
            undecided.append(joint)
    if undecided:
        return False, ("no link with m > 0 and a positive definite inertia tensor on the body moved by joint(s) "
                       + ", ".join(f"'{j}'" for j in undecided) + ": D(q) ≻ 0 is not shown from the links alone")
    return True, (f"every body the {len(description.dof)} moving joints carry holds a link with m > 0 and I ≻ 0 "
                  "(exact): its spatial inertia is positive definite, so q̇ᵀD(q)q̇ = 0 forces q̇ = 0 joint by joint, "
                  "at every q")
