"""A URDF file's bytes and its parsed robot, with bounded work and nothing read that carries no dynamics.

The file must be a regular file of at most MAX_URDF_BYTES, checked before anything is read (a device such as
/dev/zero, a pipe or a directory is refused, and at most MAX_URDF_BYTES + 1 bytes are ever read). It is parsed
once by Python's expat-based ElementTree, the parser urdf-parser-py itself uses: it resolves no external entity
and refuses entity expansion that amplifies (billion laughs). On that tree:

* a file of more than MAX_URDF_LINKS links or MAX_URDF_JOINTS joints is refused before any kinematics;
* a link or joint name defined twice is refused (urdf-parser-py would keep the last definition silently);
* what carries no dynamics is dropped before urdf-parser-py reads the rest: a link's <visual> and <collision>,
  and every top-level element but <link> and <joint> (<material>, <transmission>, <gazebo>, …). Vendors write
  these in forms urdf-parser-py refuses and other readers accept (a <texture/> without a file, a transmission
  of the old form); what lyapcert reads, links' inertials and joints, is read by urdf-parser-py as before.

Every refusal is an InputError of one line naming the file, the element and the rule.
"""

from __future__ import annotations

import os
import stat
import xml.etree.ElementTree as ET
from pathlib import Path

from lyapcert.core.errors import InputError

__all__ = ["MAX_URDF_BYTES", "MAX_URDF_JOINTS", "MAX_URDF_LINKS", "parse_urdf", "read_urdf_bytes"]

#: the largest URDF file read [bytes]: the largest robot description of example-robot-data (a dual-arm mobile
#: manipulator, 130 links) takes 0.2 MB
MAX_URDF_BYTES = 16 * 2**20
#: the most links and joints a URDF file may hold (a full humanoid holds about 100 of each)
MAX_URDF_LINKS = 1000
MAX_URDF_JOINTS = 1000
#: the elements of a <link> that carry dynamics; the others (visual, collision) are dropped
_LINK_KEEPS = ("inertial",)
#: the top-level elements read; the others (material, transmission, gazebo, …) are dropped
_ROBOT_KEEPS = ("link", "joint")


def read_urdf_bytes(path, where: str | None = None) -> bytes:
    """The bytes of the URDF file ``path``: a regular file of at most MAX_URDF_BYTES (``where`` names it in
    messages)."""
    path = Path(path)
    where = where or str(path)
    try:
        status = os.stat(path)
    except FileNotFoundError:
        raise InputError(f"{where}: no such URDF file") from None
    except OSError as exc:
        raise InputError(f"{where}: cannot read the URDF file ({exc.strerror or exc})") from None
    if not stat.S_ISREG(status.st_mode):
        raise InputError(f"{where}: not a regular file (a directory, device or pipe); expected a URDF file")
    if status.st_size > MAX_URDF_BYTES:
        raise InputError(f"{where}: the URDF file holds {status.st_size} bytes; at most {MAX_URDF_BYTES} are read")
    try:
        with open(path, "rb") as handle:
            data = handle.read(MAX_URDF_BYTES + 1)  # the file may have grown since stat
    except OSError as exc:
        raise InputError(f"{where}: cannot read the URDF file ({exc.strerror or exc})") from None
    if len(data) > MAX_URDF_BYTES:
        raise InputError(f"{where}: the URDF file holds more than {MAX_URDF_BYTES} bytes; at most that many are read")
    return data


def parse_urdf(data: bytes, where: str):
    """The urdf-parser-py robot of the URDF text ``data``, with the checks of the module docstring."""
    from urdf_parser_py import xml_reflection
    from urdf_parser_py.urdf import URDF

    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise InputError(f"{where}: not a valid URDF (XML: {exc})") from None
    if root.tag != "robot":
        raise InputError(f"{where}: not a valid URDF: the root element is <{root.tag}>, expected <robot>")
    _check_counts_and_names(root, where)
    for element in list(root):
        if element.tag not in _ROBOT_KEEPS:
            root.remove(element)
        elif element.tag == "link":
            for part in list(element):
                if part.tag not in _LINK_KEEPS:
                    element.remove(part)
    complaints = []
    previous = xml_reflection.core.on_error
    xml_reflection.core.on_error = complaints.append  # the parser's warnings (unknown tags) are not errors here
    try:
        return URDF.from_xml_string(ET.tostring(root))
    except Exception as exc:  # the parser raises plain exceptions of several kinds for malformed files
        text = " ".join(line.strip() for line in str(exc).splitlines() if line.strip()) or type(exc).__name__
        raise InputError(f"{where}: not a valid URDF ({text})") from None
    finally:
        xml_reflection.core.on_error = previous


def _check_counts_and_names(root, where: str) -> None:
    for tag, cap in (("link", MAX_URDF_LINKS), ("joint", MAX_URDF_JOINTS)):
        elements = root.findall(tag)
        if len(elements) > cap:
            raise InputError(f"{where}: the file holds {len(elements)} <{tag}> elements; at most {cap} are read")
        seen = set()
        for element in elements:
            name = element.get("name")
            if name is None:
                raise InputError(f"{where}: a <{tag}> has no name attribute")
            if name in seen:
                raise InputError(f"{where}: <{tag} name='{name}'> is defined twice; each {tag} name must be unique")
            seen.add(name)
