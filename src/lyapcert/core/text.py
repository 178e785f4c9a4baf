"""Text from outside (a gain set's name, a URDF's joint names, a file name) shown without acting on its reader.

A terminal obeys control characters (an escape sequence can move the cursor, recolour or hide text), XML 1.0
forbids most of them outright, and bidirectional and zero-width format characters make text read otherwise
than it is. ``visible`` writes each such character as a Python escape (``\\x1b``, ``\\u202e``), so the text
stays readable and unambiguous; everything else, Unicode letters and symbols included, is kept.
"""

from __future__ import annotations

import io
import unicodedata

__all__ = ["visible", "VisibleStream"]

#: kept by ``visible(..., keep_layout=True)``: the line breaks and tabs of a multi-line text
_LAYOUT = frozenset("\n\t")
#: noncharacters XML 1.0 forbids that are not in an escaped category
_NONCHARACTERS = frozenset("\ufffe\uffff")


def _escaped(c: str) -> str:
    code = ord(c)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"


def _hidden(c: str) -> bool:
    # Cc: C0, DEL and C1 controls; Cf: format characters (bidirectional overrides, zero-width joiners);
    # Cs: lone surrogates (from JSON); Zl, Zp: the line and paragraph separators
    return c in _NONCHARACTERS or unicodedata.category(c) in ("Cc", "Cf", "Cs", "Zl", "Zp")


def visible(text, *, keep_layout: bool = False) -> str:
    """``text`` (made a string) with every control, format and separator character written as an escape;
    ``keep_layout`` keeps newlines and tabs (the body of a report), else they are escaped too (a name).
    A backslash is kept as it is: the escapes are for reading, not for reading back."""
    text = text if isinstance(text, str) else str(text)
    if text.isprintable() and not any(c in _NONCHARACTERS for c in text):  # the common case, at C speed
        return text
    return "".join(_escaped(c) if _hidden(c) and not (keep_layout and c in _LAYOUT) else c for c in text)


class VisibleStream(io.TextIOBase):
    """A text stream that writes to ``stream`` what it is given with every control character but newline and tab
    escaped: the command's standard output, so that no text it prints can drive the terminal."""

    def __init__(self, stream):
        super().__init__()
        self._stream = stream

    def write(self, text: str) -> int:
        self._stream.write(visible(text, keep_layout=True))
        return len(text)

    def flush(self) -> None:
        self._stream.flush()

    def fileno(self) -> int:
        return self._stream.fileno()

    def isatty(self) -> bool:
        return self._stream.isatty()

    def writable(self) -> bool:
        return True

    @property
    def encoding(self):
        return getattr(self._stream, "encoding", "utf-8")

    @property
    def wrapped(self):
        return self._stream
