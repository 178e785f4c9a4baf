"""The text of a gain file or another TOML input, read with a bound on its size (no sympy: the pytest plugin reads
every TOML file its collection visits with this)."""

from __future__ import annotations

from pathlib import Path

from lyapcert.core.errors import GainFileError
from lyapcert.core.limits import MAX_GAIN_FILE_BYTES

__all__ = ["read_gain_text"]


def read_gain_text(path) -> str:
    """The text of a gain file (or another TOML input), read to at most MAX_GAIN_FILE_BYTES: a larger file, or
    /dev/zero, is refused without being read whole. Errors name the file."""
    path = Path(path)
    try:
        with path.open("rb") as handle:
            data = handle.read(MAX_GAIN_FILE_BYTES + 1)
    except FileNotFoundError:
        raise GainFileError(path, "(file)", "an existing TOML file", "no such file") from None
    except OSError as exc:
        raise GainFileError(path, "(file)", "a readable TOML file", exc.strerror or str(exc)) from None
    if len(data) > MAX_GAIN_FILE_BYTES:
        raise GainFileError(path, "(file)", f"a file of at most {MAX_GAIN_FILE_BYTES} bytes (MAX_GAIN_FILE_BYTES)",
                            "a larger one")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise GainFileError(path, "(file)", "a UTF-8 text file", f"byte 0x{data[exc.start]:02x} at offset {exc.start}, "
                            "not UTF-8") from None
