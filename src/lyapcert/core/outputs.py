"""Output files: checked before the work starts, written atomically (a temporary file, then rename).

A reader, or a run stopped by Ctrl-C, sees either the previous file or the whole new one, never a part.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from lyapcert.core.errors import InputError

__all__ = ["check_output_file", "check_output_directory", "write_atomic"]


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
