"""Output files: checked before the work starts, written atomically (a temporary file, then rename).

A reader, or a run stopped by Ctrl-C, sees either the previous file or the whole new one, never a part.
"""

from __future__ import annotations

import hashlib
import os
import re
import tempfile
from pathlib import Path

from lyapcert.core.errors import InputError

__all__ = ["check_output_file", "check_output_directory", "write_atomic", "safe_file_stems"]

#: the characters a file name made from a name read from outside keeps; every other one becomes "_"
_UNSAFE = re.compile(r"[^A-Za-z0-9._-]")
_MAX_STEM = 120


def _writable_directory(directory: Path, option: str, what: str) -> None:
    probe = directory
    while not probe.exists():  # the nearest existing ancestor must be a writable directory
        probe = probe.parent
    if not probe.is_dir():
        raise InputError(f"{option}: {what}: {probe} is not a directory")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise InputError(f"{option}: {what}: {probe} is not writable")
    try:  # permissions can say yes where the file system says no (/proc, a read-only mount, a full disk)
        fd, name = tempfile.mkstemp(dir=probe, prefix=".lyapcert-probe-")
        try:
            os.write(fd, b"probe")
        finally:
            os.close(fd)
            os.unlink(name)
    except OSError as exc:
        raise InputError(f"{option}: {what}: cannot write in {probe} ({exc.strerror or exc})") from None


def check_output_file(path: str | None, option: str) -> Path | None:
    """Refuse, before any work, a file path that cannot be written."""
    if path is None:
        return None
    target = Path(path)
    if target.is_dir():
        raise InputError(f"{option}: {path} is a directory; expected a file name")
    if target.exists() and not target.is_file():  # a device or a pipe would be replaced, not written
        raise InputError(f"{option}: {path} exists and is not a regular file")
    if target.exists() and not os.access(target, os.W_OK):
        raise InputError(f"{option}: {path} exists and is not writable")
    _writable_directory(target.parent if str(target.parent) else Path("."), option, path)
    return target


def check_output_directory(path: str | None, option: str) -> Path | None:
    if path is None:
        return None
    target = Path(path)
    if target.exists() and not target.is_dir():
        raise InputError(f"{option}: {path} exists and is not a directory")
    _writable_directory(target, option, path)
    return target


def write_atomic(path: Path | str, text: str) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return path


def safe_file_stems(names: list[str]) -> list[str]:
    """A file name stem for each name (a gain set's PROOF.SET, say), none of which can choose a path outside the
    folder it is written in, and no two alike, also on a file system that ignores case.

    Letters, digits, "." (not leading), "_" and "-" are kept, every other character becomes "_", and the length
    is at most 120; a name so changed gets the first 8 hex digits of its SHA-256, so that two names that differ
    only in replaced characters stay apart. A stem still taken by an earlier name gets "-2", "-3", ..."""
    stems, taken = [], set()
    for name in names:
        stem = _UNSAFE.sub("_", name)
        stem = "_" + stem[1:] if stem.startswith(".") else stem
        if stem != name or len(stem) > _MAX_STEM or not stem:
            stem = f"{stem[:_MAX_STEM]}-{hashlib.sha256(name.encode('utf-8', 'surrogatepass')).hexdigest()[:8]}"
        unique, k = stem, 1
        while unique.casefold() in taken:
            k += 1
            unique = f"{stem}-{k}"
        taken.add(unique.casefold())
        stems.append(unique)
    return stems
