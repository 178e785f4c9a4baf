"""A serial arm as data: its joints and the inertial parameters of its links, read from a URDF file or a DH table.

Every number is exact. A URDF is read with urdf-parser-py (a maintained parser, not our own XML code); the
parser hands back floats, and each becomes the rational of its shortest round-trip decimal, which is the decimal
written in the file for every number of up to 15 significant digits. A DH table's entries go through the
project's safe expression reader, so ``"pi/2"`` is π/2 exactly.

The description is checked here, one line naming what is wrong: an unknown link or joint name, a floating or
planar joint, a link with two parents (a closed chain), a moving branch off the base→tip chain that is not
locked, or a moving link without an inertial.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import sympy

from lyapcert.core.errors import InputError
from lyapcert.core.gainfile import exact_number

__all__ = ["DOF_KINDS", "Inertial", "JointSpec", "LinkSpec", "RobotDescription", "dh_description", "urdf_description"]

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
    axis: tuple
    limits: tuple | None = None  # (lower, upper) exact, from the file; None: none given
    locked_at: sympy.Expr | None = None  # held fixed at this value (a `lock` entry)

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
                     source: str | None = None) -> RobotDescription:
    """The serial arm of a URDF file from ``base`` (default: the root link) to ``tip`` (default: the end of the
    one chain of moving joints), with the joints of ``lock`` (name -> value) held fixed."""
    from urdf_parser_py import xml_reflection
    from urdf_parser_py.urdf import URDF

    path = Path(path)
    where = source or str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{where}: no such URDF file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{where}: cannot read the URDF file ({exc})") from None
    complaints = []
    previous = xml_reflection.core.on_error
    xml_reflection.core.on_error = complaints.append  # the parser's warnings (unknown tags) are not errors here
    try:
        robot = URDF.from_xml_string(text.encode("utf-8"))
    except Exception as exc:  # the parser raises plain exceptions of several kinds for malformed files
        raise InputError(f"{where}: not a valid URDF ({str(exc).splitlines()[0] if str(exc) else type(exc).__name__})") from None
    finally:
        xml_reflection.core.on_error = previous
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
        limits = None
        if joint.type in ("revolute", "prismatic") and joint.limit is not None and joint.limit.lower is not None \
                and joint.limit.upper is not None and joint.limit.lower < joint.limit.upper:
            limits = (_exact(joint.limit.lower, f"{at} limit lower"), _exact(joint.limit.upper, f"{at} limit upper"))
        origin = joint.origin
        joints.append(JointSpec(joint.name, joint.type, joint.parent, joint.child,
                                _triple(origin.xyz if origin else None, f"{at} origin xyz"),
                                _triple(origin.rpy if origin else None, f"{at} origin rpy"),
                                _triple(joint.axis, f"{at} axis", default=(1, 0, 0)), limits))
    return _serial(robot.name or path.stem, links, joints, base, tip, lock or {}, where)


def _serial(name, links, joints, base, tip, lock, where) -> RobotDescription:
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
    joints = [j if j.name not in lock else _locked(j, lock[j.name], where) for j in joints]
    by_parent = {}
    for joint in joints:
        by_parent.setdefault(joint.parent, []).append(joint)
    subtree, frontier = [], [base]
    while frontier:  # breadth first from the base: every joint after its parent's
        link = frontier.pop(0)
        for joint in by_parent.get(link, []):
            subtree.append(joint)
            frontier.append(joint.child)
    if tip is None:
        tip = _only_chain_end(base, by_parent, where)
    chain, link = [], tip
    while link != base:
        joint = children.get(link)
        if joint is None:
            raise InputError(f"{where}: tip link '{tip}' is not below base link '{base}'")
        chain.append(joint)
        link = joint.parent
    chain.reverse()
    on_chain = {j.name for j in chain}
    for joint in subtree:
        if joint.moves and joint.name not in on_chain:
            raise InputError(f"{where}: joint '{joint.name}' ({joint.kind}) moves a branch off the {base}→{tip} chain; "
                             f"lock it (lock = {{ {joint.name} = 0 }}) or choose another tip")
    dof = tuple(j.name for j in chain if j.moves)
    if not dof:
        raise InputError(f"{where}: no moving joint between base '{base}' and tip '{tip}'")
    for joint in chain:
        if joint.moves and not any(links[link].inertial is not None
                                   for link in _rigidly_attached(joint.child, by_parent)):
            raise InputError(f"{where}: link '{joint.child}' (moved by joint '{joint.name}') has no <inertial>, "
                             "nor has any link fixed to it")
    notes = tuple(f"link '{j.child}' has no inertial: a massless frame" for j in subtree
                  if links[j.child].inertial is None)
    return RobotDescription(name, base, tip, links, tuple(subtree), dof, where, notes)


def _locked(joint: JointSpec, value, where) -> JointSpec:
    if joint.kind not in DOF_KINDS:
        raise InputError(f"{where}: lock: joint '{joint.name}' is {joint.kind}, not a moving joint")
    return JointSpec(joint.name, joint.kind, joint.parent, joint.child, joint.xyz, joint.rpy, joint.axis, joint.limits,
                     _exact(value, f"lock.{joint.name}"))


def _rigidly_attached(link, by_parent) -> list:
    """``link`` and the links fixed to it (through fixed or locked joints): one rigid body."""
    body, frontier = [link], [link]
    while frontier:
        for joint in by_parent.get(frontier.pop(), []):
            if not joint.moves:
                body.append(joint.child)
                frontier.append(joint.child)
    return body


def _only_chain_end(base, by_parent, where) -> str:
    link = base
    while True:
        below = [j for j in by_parent.get(link, []) if _moves_below(j, by_parent)]
        if len(below) > 1:
            raise InputError(f"{where}: the arm branches at link '{link}' (joints "
                             f"{', '.join(repr(j.name) for j in below)}); give the tip link")
        if not below:
            return link
        link = below[0].child


def _moves_below(joint, by_parent) -> bool:
    return joint.moves or any(_moves_below(j, by_parent) for j in by_parent.get(joint.child, []))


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
        a, alpha, d = (_exact(row[k], f"{at}.{k}") for k in ("a", "alpha", "d"))
        theta = _exact(row.get("theta", 0), f"{at}.theta")
        mass = _exact(row["mass"], f"{at}.mass")
        if not (mass.is_number and mass > 0):
            raise InputError(f"{at}.mass: expected a positive number, found {row['mass']!r}")
        inertia = _dh_inertia(row["inertia"], f"{at}.inertia")
        # the joint turns about z of the previous DH frame; the link frame then follows Rz(θ) Tz(d) Tx(a) Rx(α):
        # a joint frame (turning, before the offset), and the link's DH frame as a fixed child of it
        turn, link = f"joint{index + 1}", f"link{index + 1}"
        parent = "base" if index == 0 else f"link{index}"
        joints.append(JointSpec(turn, "continuous", parent, f"{turn}_frame", (0, 0, 0), (0, 0, 0), (0, 0, 1)))
        joints.append(JointSpec(f"{turn}_dh", "fixed", f"{turn}_frame", f"{link}_z", (0, 0, d), (0, 0, theta), (1, 0, 0)))
        joints.append(JointSpec(f"{link}_dh", "fixed", f"{link}_z", link, (a, 0, 0), (alpha, 0, 0), (1, 0, 0)))
        links[f"{turn}_frame"] = LinkSpec(f"{turn}_frame", None)
        links[f"{link}_z"] = LinkSpec(f"{link}_z", None)
        links[link] = LinkSpec(link, Inertial(mass, _triple(row["com"], f"{at}.com"), (0, 0, 0), inertia))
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
