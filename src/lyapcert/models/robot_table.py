"""The ``[model]`` table that names a user's arm, in a gain file or a model file of its own.

    [model]
    urdf = "arm.urdf"            # relative to the file that holds the table
    base = "world"               # optional: the root link
    tip = "forearm"              # optional: the end of the one chain of moving joints
    lock = { finger = 0 }        # optional: joints held fixed, by name
    gravity = [0, 0, "-981/100"] # optional: in the base frame [m/s²]

    [model.limits]               # optional: a coordinate's domain, overriding the file's limits
    shoulder = ["-pi/2", "pi/2"]

or, instead of ``urdf``, ``dh = [ {a = …, alpha = …, d = …, theta = …, mass = …, com = […], inertia = […]}, … ]``.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path

from lyapcert.certify.region import Box
from lyapcert.core.errors import InputError
from lyapcert.core.gainfile import Raw, Text, exact_number
from lyapcert.models.mechanics import Manipulator
from lyapcert.models.physical_arm import check_angle, check_gravity, check_length
from lyapcert.models.robot_description import RobotDescription, dh_description, urdf_description
from lyapcert.models.serial_arm import DEFAULT_GRAVITY, serial_manipulator
from lyapcert.models.urdf_file import read_urdf_bytes

__all__ = ["Arm", "MODEL_KEYS", "arm_digest", "arm_from_model_table", "own_arm_fields", "own_arm_table", "urdf_digest",
           "urdf_path_rebased"]

MODEL_KEYS = ("urdf", "dh", "base", "tip", "lock", "gravity", "limits")


def own_arm_fields(paper_arm: str, limits_doc: str = "a joint's domain { joint = [lo, hi] }, overriding the "
                                                       "file's limits") -> dict:
    """The gain-file fields of a ``[model]`` table that names an arm of your own (MODEL_KEYS), for a proof whose
    default plant is ``paper_arm``."""
    return {
        "urdf": Text(f"your own arm: a URDF file, relative to the gain file (default: {paper_arm})"),
        "dh": Raw("your own arm as a DH table: a list of {a, alpha, d, theta, mass, com, inertia} rows", list),
        "base": Text("with urdf: the base link (default the URDF's root)"),
        "tip": Text("with urdf: the tip link (default the end of the one chain of moving joints)"),
        "lock": Raw("with urdf: joints held fixed, { joint = value }"),
        "gravity": Raw("gravity [gx, gy, gz] in the base frame [m/s²] (default [0, 0, -9.81])", list),
        "limits": Raw(limits_doc),
    }


@dataclass(frozen=True)
class Arm:
    description: RobotDescription
    model: Manipulator
    domain: Box  # the configuration domain, coordinate by coordinate
    gravity: tuple

    def domain_text(self) -> list[str]:
        def shown(value):  # the exact value when it reads well (2*pi, -5/2), else its decimal
            text = str(value)
            return text if len(text) <= 10 else f"{float(value):.12g}"

        return [f"{q} ({joint}, {self.description.joint(joint).kind}): [{shown(lo)}, {shown(hi)}]"
                for q, joint, lo, hi in zip(self.model.q, self.description.dof, self.domain.lower, self.domain.upper)]


#: arms already built in this process, by their table, its file and the URDF's bytes (the model's symbolic D is
#: the expensive part, and a synthesis or a check of several sets of one arm asks for it again)
_BUILT: OrderedDict = OrderedDict()
_BUILT_KEEP = 16


def arm_from_model_table(table: dict, path: str = "<input>") -> Arm:
    """The arm a ``[model]`` table names (see the module docstring); ``path`` is the file that holds it. An arm
    built before in this process from the same table, file and URDF bytes is returned again."""
    key = _arm_key(table, path)
    if key is not None and key in _BUILT:
        _BUILT.move_to_end(key)
        return _BUILT[key]
    arm = _built_arm(table, path)
    if key is not None:
        _BUILT[key] = arm
        while len(_BUILT) > _BUILT_KEEP:
            _BUILT.popitem(last=False)
    return arm


def _arm_key(table, path: str):
    """The memo key of a table, or None when it cannot have one (not a table, or a URDF that cannot be read: the
    build then says why)."""
    if not isinstance(table, dict):
        return None
    urdf_bytes = b""
    if isinstance(table.get("urdf"), str) and table["urdf"]:
        try:  # bounded as the build reads it: never a device or an unbounded file
            urdf_bytes = read_urdf_bytes(_urdf_file(table["urdf"], _directory_of(path)))
        except InputError:
            return None
    text = json.dumps(table, sort_keys=True, default=repr)
    return text, path, hashlib.sha256(urdf_bytes).hexdigest()


def urdf_digest(table, path: str) -> str | None:
    """SHA-256 of the bytes of the URDF file a ``[model]`` table names (relative to ``path``, the file holding it);
    None for a DH table or a file that cannot be read."""
    if not isinstance(table, dict) or not isinstance(table.get("urdf"), str) or not table["urdf"]:
        return None
    try:  # bounded as the build reads it: /dev/zero is refused there, in one line, not read here
        return hashlib.sha256(read_urdf_bytes(_urdf_file(table["urdf"], _directory_of(path)))).hexdigest()
    except (InputError, OSError):
        return None


def arm_digest(table, path: str) -> str | None:
    """What names one arm wherever its files lie: SHA-256 of its ``[model]`` table with the URDF path replaced by
    the file's content digest. None when the table is not one or its URDF cannot be read."""
    if not isinstance(table, dict):
        return None
    named = dict(table)
    if "urdf" in named:
        named["urdf"] = urdf_digest(table, path)
        if named["urdf"] is None:
            return None
    return hashlib.sha256(json.dumps(named, sort_keys=True, default=repr).encode()).hexdigest()


def _directory_of(path: str) -> Path | None:
    return None if path == "<input>" else Path(path).parent


def _urdf_file(text: str, directory: Path | None) -> Path:
    """A ``[model] urdf`` path: relative to the directory of the file that names it (as it stands, for a table
    that comes from no file)."""
    urdf = Path(text)
    return urdf if urdf.is_absolute() or directory is None else directory / urdf


def _built_arm(table: dict, path: str) -> Arm:
    if not isinstance(table, dict):
        raise InputError(f"{path}: model: expected a table")
    unknown = sorted(set(table) - set(MODEL_KEYS))
    if unknown:
        raise InputError(f"{path}: model.{unknown[0]}: unknown field; expected one of {', '.join(MODEL_KEYS)}")
    if ("urdf" in table) == ("dh" in table):
        raise InputError(f"{path}: model: expected exactly one of 'urdf' (a file) or 'dh' (a table of rows)")
    for key in ("base", "tip"):
        if key in table and not isinstance(table[key], str):
            raise InputError(f"{path}: model.{key}: expected a link name (text)")
    if "urdf" in table:
        if not isinstance(table["urdf"], str) or not table["urdf"]:
            raise InputError(f"{path}: model.urdf: expected the path of a URDF file")
        lock = table.get("lock", {})
        if not isinstance(lock, dict):
            raise InputError(f"{path}: model.lock: expected a table of joint = value")
        limits = table.get("limits", {})
        description = urdf_description(_urdf_file(table["urdf"], _directory_of(path)), base=table.get("base"), tip=table.get("tip"),
                                       lock={k: exact_number(v, f"model.lock.{k}", path) for k, v in lock.items()},
                                       ranged=tuple(limits) if isinstance(limits, dict) else ())
    else:
        if any(k in table for k in ("base", "tip", "lock")):
            raise InputError(f"{path}: model: base, tip and lock name links and joints of a URDF; a DH table has none")
        description = dh_description(table["dh"], source=path)
    gravity = DEFAULT_GRAVITY
    if "gravity" in table:
        given = table["gravity"]
        if not isinstance(given, (list, tuple)) or len(given) != 3:
            raise InputError(f"{path}: model.gravity: expected 3 numbers [gx, gy, gz] in m/s²")
        gravity = tuple(check_gravity(exact_number(g, f"model.gravity[{i}]", path), f"{path}: model.gravity[{i}]")
                        for i, g in enumerate(given))
    limits = table.get("limits", {})
    if not isinstance(limits, dict):
        raise InputError(f"{path}: model.limits: expected a table of joint = [lower, upper]")
    for name in limits:
        if name not in description.dof:
            raise InputError(f"{path}: model.limits.{name}: not a moving joint of the arm "
                             f"(expected one of {', '.join(description.dof)})")
    domain = {}  # joint -> (lower, upper), every one read before the model is built
    for joint in description.dof:
        if joint in limits:
            pair = limits[joint]
            if not isinstance(pair, (list, tuple)) or len(pair) != 2:
                raise InputError(f"{path}: model.limits.{joint}: expected [lower, upper]")
            bounded = check_length if description.joint(joint).kind == "prismatic" else check_angle
            lo, hi = (bounded(exact_number(v, f"model.limits.{joint}[{i}]", path), f"{path}: model.limits.{joint}[{i}]")
                      for i, v in enumerate(pair))
            if not lo < hi:
                raise InputError(f"{path}: model.limits.{joint}: expected lower < upper, found [{lo}, {hi}]")
            domain[joint] = (lo, hi)
        else:
            try:
                domain[joint] = description.joint_domain(joint)
            except InputError as exc:
                raise InputError(f"{path}: model.limits: {exc}") from None
    model = serial_manipulator(description, gravity)
    bounds = {q: domain[joint] for q, joint in zip(model.q, description.dof)}
    return Arm(description, model, Box.of(bounds), gravity)


def own_arm_table(gains) -> dict | None:
    """The ``[model]`` table of a gain set whose schema has the MODEL_KEYS fields, as arm_from_model_table reads
    it; None when it names no arm (the proof's own plant)."""
    table = {key: gains[f"model.{key}"] for key in MODEL_KEYS if gains.get(f"model.{key}") not in (None, "")}
    return table or None


def urdf_path_rebased(document: dict, read_from: Path | None = None, written_to: Path | None = None) -> dict:
    """A copy of a gain document whose ``[model] urdf`` names the same file from elsewhere: made absolute against
    ``read_from`` (the directory of the file the document was read from), then, with ``written_to``, relative to
    the directory the document is written to. A document naming no URDF is returned as it is."""
    model = document.get("model")
    if not isinstance(model, dict) or not isinstance(model.get("urdf"), str) or not model["urdf"]:
        return document
    urdf = _urdf_file(model["urdf"], read_from or Path.cwd()).resolve()
    if written_to is not None:
        urdf = Path(os.path.relpath(urdf, written_to.resolve()))
    return {**document, "model": {**model, "urdf": urdf.as_posix()}}
