"""pytest plugin: gain files collected as tests, one test item per obligation.

Registered through the ``pytest11`` entry point, so it is active wherever lyapcert is installed. A TOML file
with a top-level ``proof = "..."`` key is a gain file; it becomes a collector ``PROOF.SET`` holding one item
per obligation, so a node id reads ``path/to/set.toml::PROOF.SET::ID``. An item passes when its obligation's
verdict is the one the file's ``[expected]`` table records (or, with none recorded, reaches the obligation's
required strength), and fails with the message, the margin and the witness.

Obligations are checked in declaration order, each gain set once per test process: an item first checks
every obligation declared before it that is not checked yet. So an item's verdict is the one ``lyapcert
verify`` gives, whatever ``-k`` selects and however pytest-xdist shares the items out.

The ini option ``lyapcert_gains`` (paths, relative to the rootdir) restricts collection to gain files
under those paths; without it, every gain file that pytest's collection visits is collected. A file that cannot
be read as TOML is one failing item naming the file and why: every such file under the configured paths, and,
without them, every such file whose text declares ``proof = ...`` before its first table (another broken TOML
file is not a gain file and is left to other plugins).
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest

from lyapcert.core.errors import GainFileError, LyapcertError
from lyapcert.core.gain_text import read_gain_text
from lyapcert.core.limits import MAX_GAIN_FILE_BYTES
from lyapcert.core.text import visible

__all__ = ["GainFile", "GainSet", "ObligationItem"]


def pytest_addoption(parser):
    parser.addini("lyapcert_gains", type="paths", default=[],
                  help="lyapcert: collect gain files (TOML with a proof = key) only under these paths")


def _configured(config, path: Path) -> bool | None:
    """True: under a configured path; False: outside them; None: nothing configured."""
    roots = config.getini("lyapcert_gains")
    if not roots:
        return None
    return any(path == Path(root) or Path(root) in path.parents for root in roots)


#: a top-level ``proof = ...`` line (bare or quoted key); a table header ends the top level
_PROOF_KEY = re.compile(r"""\s*(proof|"proof"|'proof')\s*=""")
_TABLE_HEADER = re.compile(r"\s*\[")


def _declares_proof(path: Path) -> bool:
    """Does the text of this (unreadable) TOML file declare a proof = key before its first table?"""
    try:
        with path.open("rb") as handle:
            text = handle.read(MAX_GAIN_FILE_BYTES).decode("utf-8", errors="replace")
    except OSError:
        return False
    for line in text.splitlines():
        if _TABLE_HEADER.match(line):
            return False
        if _PROOF_KEY.match(line):
            return True
    return False


def _declared_proof(path: Path, required: bool):
    try:
        document = tomllib.loads(read_gain_text(path))
    except (GainFileError, tomllib.TOMLDecodeError):
        if required or _declares_proof(path):
            raise
        return None
    return document.get("proof") if isinstance(document, dict) else None


def pytest_collect_file(parent, file_path: Path):
    if file_path.suffix != ".toml":
        return None
    configured = _configured(parent.config, file_path)
    if configured is False:
        return None
    try:
        proof_id = _declared_proof(file_path, required=bool(configured))
    except (GainFileError, tomllib.TOMLDecodeError) as exc:
        return BrokenGainFile.from_parent(parent, path=file_path, reason=f"{file_path}: not a readable TOML file ({exc})")
    if proof_id is None:
        return None
    return GainFile.from_parent(parent, path=file_path, proof_id=proof_id)


class BrokenGainFile(pytest.File):
    """A gain file that cannot be read as TOML: one failing item naming it and why."""

    def __init__(self, *, reason: str, **kwargs):
        super().__init__(**kwargs)
        self.reason = reason

    def collect(self):
        yield UnreadableGainFile.from_parent(self, name="unreadable", reason=visible(self.reason))


class UnreadableGainFile(pytest.Item):
    """The one item of a gain file that cannot be read: it fails with the reason, in one line."""

    def __init__(self, *, reason: str, **kwargs):
        super().__init__(**kwargs)
        self.reason = reason

    def runtest(self):
        raise ObligationFailed(self.reason)

    def repr_failure(self, excinfo):
        return str(excinfo.value) if isinstance(excinfo.value, ObligationFailed) else super().repr_failure(excinfo)

    def reportinfo(self):
        return self.path, None, ""


class GainFile(pytest.File):
    """A gain file: holds the one collector ``PROOF.SET`` of its obligations."""

    def __init__(self, *, proof_id, **kwargs):
        super().__init__(**kwargs)
        self.proof_id = proof_id

    def collect(self):
        from lyapcert.core.gainfile import load_gain_file
        from lyapcert.registry import get_proof

        try:
            if not isinstance(self.proof_id, str):
                raise LyapcertError(f"{self.path}: proof: expected a proof id (a string), found {self.proof_id!r}")
            proof = get_proof(self.proof_id)
            gains = load_gain_file(self.path, proof.schema, proof.id)
        except LyapcertError as exc:
            raise self.CollectError(visible(exc, keep_layout=True)) from None
        # the name is shown on the terminal and in reports: its control characters written visibly
        yield GainSet.from_parent(self, name=visible(f"{proof.id}.{gains.name}"), proof=proof, gains=gains)


class GainSet(pytest.Collector):
    """One gain set: an item per obligation, and the run they share in this process."""

    def __init__(self, *, proof, gains, **kwargs):
        super().__init__(**kwargs)
        self.proof, self.gains, self._context = proof, gains, None

    def collect(self):
        for obligation in self.proof.obligations:
            yield ObligationItem.from_parent(self, name=obligation.id, obligation=obligation)

    def result_of(self, obligation):
        """Check, in declaration order, every obligation up to this one not checked yet; return its result."""
        from lyapcert.engine.runner import build_context, run_obligations

        if self._context is None:
            self._context = build_context(self.proof, self.gains)
        ids = [o.id for o in self.proof.obligations]
        run_obligations(self._context, set(ids[: ids.index(obligation.id) + 1]))  # the prefix: serial order
        return self._context.results[obligation.id]


class ObligationFailed(Exception):
    """An obligation whose verdict is not the one its gain file expects."""


class ObligationItem(pytest.Item):
    def __init__(self, *, obligation, **kwargs):
        super().__init__(**kwargs)
        self.obligation = obligation
        self.user_properties.append(("method", obligation.method))
        self.user_properties.append(("label", obligation.label))

    def runtest(self):
        result = self.parent.result_of(self.obligation)
        expected = self.parent.gains.expected.get(self.obligation.id)
        self.user_properties.append(("verdict", result.verdict.value))
        self.user_properties.append(("margin", "" if result.margin is None else str(result.margin)))
        wanted = expected.value if expected is not None else f"at least {self.obligation.required.value}"
        ok = result.verdict is expected if expected is not None else result.verdict.at_least(self.obligation.required)
        if not ok:
            raise ObligationFailed(
                f"{self.obligation.id} {self.obligation.label}: expected {wanted}, got {result.verdict.value}\n"
                f"  statement: {self.obligation.statement}\n  message: {result.message}\n"
                f"  margin: {result.margin}\n  witness: {result.witness}")

    def repr_failure(self, excinfo):
        if isinstance(excinfo.value, ObligationFailed):
            return str(excinfo.value)
        return super().repr_failure(excinfo)

    def reportinfo(self):
        # no domain: pytest would print the dots of PROOF.SET as "::"; the node id says it all
        return self.path, None, ""

