"""Gain files: TOML documents of model parameters, gains, free constants,
variants, simulation settings and expected verdicts, validated at the edge.

Numbers are read exactly: an integer as itself, a float as the decimal it is
written as (``0.1`` means 1/10), a string as an arithmetic expression in
rationals and ``pi`` (``"pi/2"``). Every value becomes an exact sympy number.
An error names the file, the field, what was expected and what was found.
"""

from __future__ import annotations

import hashlib
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import sympy

from lyapcert.core.errors import GainFileError
from lyapcert.core.expression_reader import ExpressionError, read_expression
from lyapcert.core.gain_text import read_gain_text
from lyapcert.core.limits import MAX_GAIN_FILE_BYTES, MAX_GAIN_LIST_LENGTH, MAX_GAIN_TABLE_ITEMS
from lyapcert.core.results import Verdict

__all__ = [
    "Scalar",
    "parse_gain_text",
    "Vector",
    "Matrix",
    "Choice",
    "Text",
    "Raw",
    "Schema",
    "GainSet",
    "load_gain_file",
    "read_gain_text",
    "parse_gain_document",
    "exact_number",
    "format_number",
    "square_of_size", "vector_of_size",
]

_VERDICTS = {v.value for v in Verdict}


def _describe(value) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def exact_number(value, where: str = "value", path: str = "<input>") -> sympy.Expr:
    """Read a TOML scalar as an exact real sympy number (see module docstring)."""
    if isinstance(value, bool):
        raise GainFileError(path, where, "a number", _describe(value))
    if isinstance(value, int):
        return sympy.Integer(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise GainFileError(path, where, "a finite number", _describe(value))
        return sympy.Rational(repr(value))
    if isinstance(value, str):
        try:
            return _parse_expression(value, where)
        except ExpressionError as exc:
            raise GainFileError(path, where, exc.expected, exc.found) from None
    raise GainFileError(path, where, "a number", _describe(value))


def _parse_expression(text: str, where: str = "value") -> sympy.Expr:
    value = read_expression(text, field=where)
    if not (value.is_real and value.is_finite):
        raise ExpressionError(where, "a finite real number", repr(text))
    return value


def format_number(value) -> Any:
    """Inverse of :func:`exact_number` for writing TOML: int, short decimal or string."""
    value = sympy.sympify(value)
    if value.is_Integer:
        return int(value)
    if value.is_Rational:
        as_float = float(value)
        if sympy.Rational(repr(as_float)) == value:
            return as_float
        return f"{value.p}/{value.q}"
    return str(value)


@dataclass(frozen=True)
class Scalar:
    doc: str
    sign: str = "any"  # "any", "positive", "nonnegative"
    default: Any = None
    required: bool = True

    def parse(self, raw, where, path):
        value = exact_number(raw, where, path)
        if self.sign == "positive" and not value > 0:
            raise GainFileError(path, where, "a positive number", _describe(raw))
        if self.sign == "nonnegative" and not value >= 0:
            raise GainFileError(path, where, "a nonnegative number", _describe(raw))
        return value


@dataclass(frozen=True)
class Vector:
    """A list of exact numbers; ``length`` None: any non-empty length (a proof whose arm is named in the gain file
    checks it against the arm when it builds: vector_of_size)."""

    doc: str
    length: int | None
    default: Any = None
    required: bool = True
    sign: str = "any"  # "any", "positive": every entry
    scalar_ok: bool = False  # a single number reads as the one-entry list (a proof of a 1-joint example)

    def parse(self, raw, where, path):
        if self.scalar_ok and not isinstance(raw, (list, dict)):
            raw = [raw]
        _check_length(raw, where, path)
        if not isinstance(raw, list) or not raw or (self.length is not None and len(raw) != self.length):
            found = f"a list of length {len(raw)}" if isinstance(raw, list) else _describe(raw)
            expected = f"a list of {self.length} numbers" if self.length is not None else "a non-empty list of numbers"
            raise GainFileError(path, where, expected, found)
        vector = sympy.Matrix([exact_number(v, f"{where}[{i}]", path) for i, v in enumerate(raw)])
        if self.sign == "positive":
            bad = next((i for i, v in enumerate(vector) if not v > 0), None)
            if bad is not None:
                raise GainFileError(path, f"{where}[{bad}]", "a positive number", _describe(raw[bad]))
        return vector


def _check_length(raw, where, path) -> None:
    """Refuse a list longer than MAX_GAIN_LIST_LENGTH before any of its entries is read."""
    if isinstance(raw, list) and len(raw) > MAX_GAIN_LIST_LENGTH:
        raise GainFileError(path, where, f"a list of at most {MAX_GAIN_LIST_LENGTH} entries (MAX_GAIN_LIST_LENGTH)",
                            f"a list of length {len(raw)}")


def _leading_minors(matrix: sympy.Matrix) -> list:
    return [matrix[:k, :k].det() for k in range(1, matrix.rows + 1)]


@dataclass(frozen=True)
class Matrix:
    """An n x n matrix; also accepts a list of n numbers meaning diag(...). ``size`` None: any n (a proof whose
    arm is named in the gain file checks n against the arm when it builds)."""

    doc: str
    size: int | None
    symmetric: bool = True
    positive_diagonal: bool = False
    default: Any = None
    required: bool = True
    positive_definite: bool = False  # exactly, by Sylvester's criterion on the exact entries
    diagonal: bool = False
    scalar_ok: bool = False  # a single number reads as the 1x1 matrix (a proof of a 1-joint example)

    def parse(self, raw, where, path):
        if self.scalar_ok and not isinstance(raw, (list, dict)):
            raw = [raw]
        _check_length(raw, where, path)
        for i, row in enumerate(raw if isinstance(raw, list) else []):
            _check_length(row, f"{where}[{i}]", path)
        n = self.size if self.size is not None else (len(raw) if isinstance(raw, list) and raw else 1)
        if isinstance(raw, list) and len(raw) == n and all(not isinstance(r, list) for r in raw):
            entries = [exact_number(v, f"{where}[{i}]", path) for i, v in enumerate(raw)]
            matrix = sympy.diag(*entries)
        else:
            if not isinstance(raw, list) or len(raw) != n or any(
                not isinstance(row, list) or len(row) != n for row in raw
            ):
                raise GainFileError(
                    path, where, f"a {n}x{n} matrix (list of {n} rows) or a list of {n} diagonal entries",
                    _shape_of(raw),
                )
            matrix = sympy.Matrix(
                [[exact_number(v, f"{where}[{i}][{j}]", path) for j, v in enumerate(row)] for i, row in enumerate(raw)]
            )
        if self.symmetric and matrix != matrix.T:
            bad = next((i, j) for i in range(n) for j in range(n) if matrix[i, j] != matrix[j, i])
            raise GainFileError(
                path, where, "a symmetric matrix",
                f"[{bad[0]}][{bad[1]}] = {matrix[bad]} but [{bad[1]}][{bad[0]}] = {matrix[bad[1], bad[0]]}",
            )
        if self.positive_diagonal and any(not matrix[i, i] > 0 for i in range(n)):
            raise GainFileError(path, where, "positive diagonal entries", str(list(matrix.diagonal())))
        if self.diagonal and not matrix.is_diagonal():
            raise GainFileError(path, where, "a diagonal matrix", str(matrix.tolist()))
        if self.positive_definite:
            minors = _leading_minors(matrix)
            if not all(m > 0 for m in minors):
                k = next(i for i, m in enumerate(minors) if not m > 0) + 1
                raise GainFileError(path, where, "a positive definite matrix",
                                    f"{matrix.tolist()} (leading {k}x{k} minor = {minors[k - 1]}, not > 0)")
        return matrix


def _shape_of(raw) -> str:
    if isinstance(raw, list):
        if all(isinstance(r, list) for r in raw):
            return f"{len(raw)} rows of lengths {[len(r) for r in raw]}"
        return f"a list of length {len(raw)}"
    return _describe(raw)


@dataclass(frozen=True)
class Choice:
    doc: str
    values: tuple[str, ...]
    default: Any = None
    required: bool = False

    def parse(self, raw, where, path):
        if raw not in self.values:
            raise GainFileError(path, where, "one of " + ", ".join(repr(v) for v in self.values), _describe(raw))
        return raw


@dataclass(frozen=True)
class Text:
    doc: str
    default: Any = ""
    required: bool = False

    def parse(self, raw, where, path):
        if not isinstance(raw, str):
            raise GainFileError(path, where, "a string", _describe(raw))
        return raw


@dataclass(frozen=True)
class Raw:
    """A TOML value kept as read (a table or a list), for a section that a model builder validates itself:
    its errors name the file and the field the same way."""

    doc: str
    kind: type = dict  # dict (a table) or list
    default: Any = None
    required: bool = False

    def parse(self, raw, where, path):
        if not isinstance(raw, self.kind):
            raise GainFileError(path, where, "a table" if self.kind is dict else "a list", _describe(raw))
        count, pending = 0, [raw]
        while pending:  # every value inside, counted without recursion (TOML nests arrays and tables)
            value = pending.pop()
            inner = list(value.values()) if isinstance(value, dict) else value if isinstance(value, list) else []
            count += len(inner)
            if count > MAX_GAIN_TABLE_ITEMS:
                raise GainFileError(path, where, f"at most {MAX_GAIN_TABLE_ITEMS} values in all (MAX_GAIN_TABLE_ITEMS)",
                                    "more")
            pending.extend(inner)
        return raw


@dataclass(frozen=True)
class Schema:
    """Sections of a gain file: section name -> {field name -> field spec}."""

    sections: dict
    obligation_ids: tuple[str, ...] = ()

    def describe(self) -> str:
        lines = []
        for section, fields in self.sections.items():
            lines.append(f"[{section}]")
            for name, spec in fields.items():
                if spec.default in (None, ""):
                    need = "required" if spec.required else "optional"
                else:
                    need = f"default {spec.default!r}"
                lines.append(f"  {name}: {spec.doc} ({need})")
        lines.append("[expected]  optional: <obligation id> = " + " | ".join(sorted(_VERDICTS)))
        return "\n".join(lines)


@dataclass
class GainSet:
    proof: str
    name: str
    description: str
    values: dict  # section -> field -> exact value
    expected: dict  # obligation id -> Verdict
    raw: dict  # the document as read
    path: str = "<memory>"
    source: str = ""  # the file's text, verbatim (empty for a document built in memory)
    sha256: str = ""  # of the file's bytes

    def __getitem__(self, key: str):
        section, _, name = key.partition(".")
        return self.values[section][name]

    def get(self, key: str, default=None):
        try:
            return self[key]
        except KeyError:
            return default


_TOP_LEVEL = {"proof", "name", "description", "expected"}


def parse_gain_document(document: dict, schema: Schema, proof_id: str, path: str = "<memory>") -> GainSet:
    if document.get("proof") != proof_id:
        raise GainFileError(path, "proof", f"'{proof_id}'", _describe(document.get("proof")))
    allowed = _TOP_LEVEL | set(schema.sections)
    for key in document:
        if key not in allowed:
            raise GainFileError(path, key, "one of the sections " + ", ".join(sorted(allowed)), "an unknown key")
    values: dict = {}
    for section, fields in schema.sections.items():
        raw_section = document.get(section, {})
        if not isinstance(raw_section, dict):
            raise GainFileError(path, section, "a table", _describe(raw_section))
        for key in raw_section:
            if key not in fields:
                raise GainFileError(
                    path, f"{section}.{key}", "one of " + ", ".join(sorted(fields)), "an unknown key"
                )
        parsed = {}
        for name, spec in fields.items():
            where = f"{section}.{name}"
            if name in raw_section:
                parsed[name] = spec.parse(raw_section[name], where, path)
            elif spec.default is not None:
                parsed[name] = spec.parse(spec.default, where, path)
            elif spec.required:
                raise GainFileError(path, where, spec.doc, "nothing (the field is missing)")
            else:
                parsed[name] = None
        values[section] = parsed
    expected_raw = document.get("expected", {})
    if not isinstance(expected_raw, dict):
        raise GainFileError(path, "expected", "a table of obligation id = verdict", _describe(expected_raw))
    expected = {}
    for key, verdict in expected_raw.items():
        if schema.obligation_ids and key not in schema.obligation_ids:
            raise GainFileError(path, f"expected.{key}", "an obligation id of " + proof_id, "an unknown id")
        if not isinstance(verdict, str) or verdict not in _VERDICTS:
            raise GainFileError(path, f"expected.{key}", "one of " + ", ".join(sorted(_VERDICTS)), _describe(verdict))
        expected[key] = Verdict(verdict)
    name = document.get("name", Path(path).stem.split(".", 1)[-1])
    description = document.get("description", "")
    for key, value in (("name", name), ("description", description)):
        if not isinstance(value, str):
            raise GainFileError(path, key, "a string", _describe(value))
    return GainSet(proof_id, name, description, values, expected, document, str(path))


def load_gain_file(path, schema: Schema, proof_id: str) -> GainSet:
    path = Path(path)
    return parse_gain_text(read_gain_text(path), schema, proof_id, path)


def parse_gain_text(text: str, schema: Schema, proof_id: str, path="<memory>") -> GainSet:
    """A gain file's text (UTF-8 TOML), as load_gain_file reads it; ``path`` names it in messages."""
    if len(text) > MAX_GAIN_FILE_BYTES or len(text.encode("utf-8", "surrogatepass")) > MAX_GAIN_FILE_BYTES:
        raise GainFileError(path, "(file)", f"a gain file of at most {MAX_GAIN_FILE_BYTES} bytes (MAX_GAIN_FILE_BYTES)",
                            "a larger one")
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise GainFileError(path, "(syntax)", "valid TOML", str(exc)) from None
    except RecursionError:
        raise GainFileError(path, "(syntax)", "valid TOML", "nesting too deep to read") from None
    gains = parse_gain_document(document, schema, proof_id, str(path))
    gains.source, gains.sha256 = text, hashlib.sha256(text.encode("utf-8")).hexdigest()
    return gains


#: a key TOML reads bare; any other is written quoted
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _toml_key(name) -> str:
    if not isinstance(name, str):
        raise TypeError(f"cannot write a key of type {type(name).__name__} to TOML")
    return name if _BARE_KEY.fullmatch(name) else _toml_string(name)


def _toml_string(text: str) -> str:
    """A TOML basic string: backslash, quote and every control character escaped (a raw newline or tab inside
    quotes is not valid TOML)."""
    out = []
    for c in text:
        if c in '"\\':
            out.append("\\" + c)
        elif ord(c) < 0x20 or ord(c) == 0x7F:
            out.append(f"\\u{ord(c):04X}")
        else:
            out.append(c)
    return '"' + "".join(out) + '"'


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return repr(value)
    if isinstance(value, float):
        if not math.isfinite(value):  # TOML has inf and nan, but no gain-file field takes them
            raise TypeError(f"cannot write the non-finite number {value!r} to a gain file")
        return repr(value)
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, dict):  # an inline table: [model] lock = { finger = 0 }, a DH row, a joint's limits
        entries = [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items() if v is not None]
        return "{ " + ", ".join(entries) + " }" if entries else "{}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, sympy.MatrixBase):
        rows = value.tolist()
        return _toml_value([[format_number(v) for v in row] for row in rows]) if value.cols > 1 else _toml_value(
            [format_number(v) for v in value])
    if isinstance(value, sympy.Basic):
        return _toml_value(format_number(value))
    raise TypeError(f"cannot write {type(value).__name__} to TOML")


def dump_gain_document(document: dict, header: str = "") -> str:
    """Write a gain document (top-level scalars, then one table per section, a table inside a section inline), so
    that tomllib reads back the document written: every field a gain file may hold, ``[model] lock`` and
    ``limits`` included."""
    lines = [f"# {line}" for line in header.splitlines()] if header else []
    for key, value in document.items():
        if not isinstance(value, dict) and value is not None:
            lines.append(f"{_toml_key(key)} = {_toml_value(value)}")
    for key, value in document.items():
        if isinstance(value, dict):
            lines.append("")
            lines.append(f"[{_toml_key(key)}]")
            for name, entry in value.items():
                if entry is not None:
                    lines.append(f"{_toml_key(name)} = {_toml_value(entry)}")
    return "\n".join(lines) + "\n"


def vector_of_size(gains: GainSet, key: str, n: int, default_zero: bool = False) -> sympy.Matrix:
    """The n-vector field ``key`` (a Vector field of any length), refused naming the field when its length is not
    the model's n; ``default_zero``: an absent field is the zero vector."""
    vector = gains[key]
    if vector is None and default_zero:
        return sympy.zeros(n, 1)
    if vector is None or vector.rows != n:
        raise GainFileError(gains.path, key, f"a list of {n} numbers (the model has {n} joints)",
                            "no value" if vector is None else f"a list of length {vector.rows}")
    return vector


def square_of_size(gains: GainSet, key: str, n: int) -> sympy.Matrix:
    """The n x n matrix field ``key`` (a Matrix field of any size), refused naming the field when its size is not
    the model's n."""
    matrix = gains[key]
    if matrix.rows != n:
        raise GainFileError(gains.path, key, f"a {n}x{n} matrix or {n} diagonal entries (the model has {n} joints)",
                            f"{matrix.rows}x{matrix.rows}")
    return matrix
