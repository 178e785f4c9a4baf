"""An arm's result (``lyapcert arm --json``) and its re-check offline (``lyapcert recheck arm.json``).

The result pins the arm: its ``[model]`` table with the URDF named relative to the result file, and the URDF's
SHA-256. It logs every solve its certificates made (core.offline.recording: the joint-by-joint certificates of Mm
and MM, and any other certificate that logs its solves the same way). The recheck finds the URDF beside the result,
wherever it is run from, rebuilds the arm, and re-derives the constants offline: a logged certificate is replayed
through its exact and interval checks for the identical problem, never solved again, and the covers are recomputed.
A recorded bracket must contain the re-derived one, and its evidence must be the re-derived evidence. A URDF edited
since is reported as such, not as a forgery; a raised end, a moved certificate entry or a changed domain fail,
naming the field.
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

from lyapcert.core.errors import InputError, LyapcertError, RecheckError

__all__ = ["ARM_FORMAT", "arm_body", "recheck_arm", "ArmRecheck"]

ARM_FORMAT = "lyapcert-arm/1"
#: evidence fields that say how long or by which solver, not what was proved: a replay reports none of them
RUN_FIELDS = frozenset({"seconds", "solver", "margins", "reason"})


def arm_digest_of(body: dict) -> str:
    payload = {k: v for k, v in body.items() if k != "digest"}
    return hashlib.sha256(json.dumps(payload, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def arm_body(*, arm, table: dict, source: str, json_path: Path, relative_gap: float, tolerances, constants: list,
             extra: list, solves: list, stopped: str | None, seconds: float) -> dict:
    """The JSON of an arm's result, with its digest. ``table`` is the [model] table as read from ``source``
    (a URDF path in it relative to source's directory, or absolute); ``extra``: brackets beyond Mm, MM and γ
    (γ over every joint's full circle for a template)."""
    from lyapcert.engine.runner import versions
    from lyapcert.models.robot_table import urdf_digest, urdf_path_rebased

    pinned = urdf_path_rebased({"model": table}, Path(source).resolve().parent, json_path.parent)["model"]
    description = arm.description
    body = {"format": ARM_FORMAT, "arm": description.name, "source": source, "model": pinned,
            "urdf_sha256": urdf_digest(table, source),
            "base": description.base, "tip": description.tip, "joints": list(description.dof),
            "domain": arm.domain_text(), "gravity": [str(g) for g in arm.gravity], "relative_gap": relative_gap,
            "tolerances": tolerances.to_dict(), "stopped": stopped,
            "constants": [c.to_dict() for c in constants], "extra": [c.to_dict() for c in extra],
            "solves": solves, "versions": versions(), "seconds": seconds}
    body["digest"] = arm_digest_of(body)
    return body


@dataclass
class ArmRecheck:
    digest_ok: bool
    failures: list = field(default_factory=list)  # (field, what is wrong)
    not_rechecked: list = field(default_factory=list)  # (constant, why)
    notes: list = field(default_factory=list)
    rederived: list = field(default_factory=list)  # constants whose bracket and evidence re-derived
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return self.digest_ok and not self.failures


def recheck_arm(body: dict, result_path: Path, *, rederive: bool = True, progress=None) -> ArmRecheck:
    """Digest, the URDF beside the result, the domain, and each bracket re-derived offline (no solver)."""
    from lyapcert.models.robot_table import arm_from_model_table, urdf_digest

    started = time.perf_counter()
    outcome = ArmRecheck(digest_ok=body.get("digest") == arm_digest_of(body))
    if not outcome.digest_ok:
        outcome.failures.append(("digest", "the digest does not match the content: the file was edited"))
    for key, kind in (("model", dict), ("constants", list), ("extra", list), ("solves", list), ("domain", list),
                      ("tolerances", dict), ("relative_gap", float)):
        if not isinstance(body.get(key), kind):
            raise RecheckError(f"not a lyapcert arm result: '{key}' is {type(body.get(key)).__name__}, expected "
                               f"{kind.__name__}")
    table, where = body["model"], str(result_path.resolve())
    recorded_urdf = body.get("urdf_sha256")
    if "urdf" in table:
        now = urdf_digest(table, where)
        if now is None:
            outcome.failures.append(("model.urdf", f"{table.get('urdf')!r} is not readable beside the result "
                                     f"({result_path.resolve().parent}): nothing to re-derive from"))
            return outcome
        if now != recorded_urdf:
            outcome.failures.append(("model.urdf", f"the URDF changed since the result (SHA-256 {recorded_urdf} "
                                     f"recorded, {now} now): its brackets are of the arm as it was, not re-derived"))
            return outcome
    if not rederive:
        outcome.not_rechecked = [(c.get("name"), "not re-derived (--quick)") for c in body["constants"]]
        return outcome
    if outcome.failures:
        outcome.notes.append("not re-derived: the result already fails the checks above")
        return outcome
    try:
        arm = arm_from_model_table(table, where)
    except InputError as exc:
        outcome.failures.append(("model", f"the recorded [model] table does not build an arm: {exc}"))
        return outcome
    if arm.domain_text() != body["domain"]:
        outcome.failures.append(("domain", f"{body['domain']} where the arm gives {arm.domain_text()}"))
    _rederive(body, arm, outcome, progress)
    outcome.seconds = time.perf_counter() - started
    return outcome


def _rederive(body: dict, arm, outcome: ArmRecheck, progress) -> None:
    import dataclasses

    from lyapcert.checks.arm_constants import arm_constants, gamma_bracket
    from lyapcert.core.offline import offline, unrecorded, unreplayed
    from lyapcert.papers.passivity.rigid import configuration_box
    from lyapcert.rederive import recorded_tolerances

    try:
        tolerances = recorded_tolerances(body["tolerances"])
    except LyapcertError as exc:
        outcome.failures.append(("tolerances", str(exc)))
        return
    recorded = {c.get("name"): c for c in body["constants"] if isinstance(c, dict)}
    # a constant stopped midway (or not started) cannot be re-derived to the point where it stopped: listed, never
    # passed; the ones before it ran to their end and are re-derived
    complete = [name for name in ("Mm", "MM", "gamma") if name in recorded and not _stopped(body, recorded[name])]
    unstarted = [name for name, entry in recorded.items() if entry.get("status") == "not computed"]
    if unstarted:
        outcome.notes.append(f"{', '.join(unstarted)}: not computed (the run was stopped first), nothing to re-check")
    for name, entry in recorded.items():
        if name not in complete and name not in unstarted:
            outcome.not_rechecked.append((name, f"{entry.get('status')}: {entry.get('reason') or 'stopped'}; the run "
                                         "was stopped midway, and a re-derivation cannot stop where it did"))
    gap = body["relative_gap"]
    with offline([], body["solves"]):
        again = {c.name: c.to_dict() for c in arm_constants(arm, relative_gap=gap, tolerances=tolerances,
                                                            progress=progress, names=tuple(complete))}
        for entry in body["extra"]:
            if isinstance(entry, dict) and entry.get("name") == "gamma_circle":
                circle = dataclasses.replace(arm, domain=configuration_box(arm.model.q))
                bracket = gamma_bracket(circle, relative_gap=gap, tolerances=tolerances, progress=progress)
                again["gamma_circle"] = {**bracket.to_dict(), "name": "gamma_circle"}
                recorded["gamma_circle"] = entry
                complete.append("gamma_circle")
        missed, foreign = unrecorded(), unreplayed()
    if foreign:
        outcome.failures.append(("solves", f"{foreign} recorded solve(s) are of problems this arm does not pose"))
    for name in complete:
        problems = _differences(recorded[name], again[name])
        if missed and problems:
            problems.append(f"its re-derivation posed {len(missed)} problem(s) the result has no certificate of that "
                            "checks (a logged certificate that does not check is not used)")
        for problem in problems:
            outcome.failures.append((f"constants.{name}", problem))
        if not problems:
            outcome.rederived.append(name)


def _stopped(body: dict, entry: dict) -> bool:
    return entry.get("status") == "not computed" or (body.get("stopped") is not None
                                                     and body["stopped"] in str(entry.get("reason") or ""))


def _differences(recorded: dict, again: dict) -> list[str]:
    """What of a recorded bracket the re-derivation does not bear out: an end tighter than the one re-derived, a
    status, method or period, or evidence that is not the re-derived evidence (the first differing entry named)."""
    out = []
    for end, tighter in (("lower", lambda r, a: a is None or (r is not None and r > a)),
                         ("upper", lambda r, a: a is None or (r is not None and r < a))):
        r, a = recorded.get(end), again.get(end)
        if r is not None and not isinstance(r, (int, float)):
            out.append(f"{end}: {r!r} is not a number")
        elif r is not None and tighter(r, a):
            out.append(f"{end}: {r!r} is recorded, the re-derivation proves only {a!r}")
    for key in ("status", "method", "periods", "units"):
        if recorded.get(key) != again.get(key):
            out.append(f"{key}: {recorded.get(key)!r} is recorded, the re-derivation gives {again.get(key)!r}")
    skip = {"lower", "upper", "relative_width", "status", "method", "periods", "units", "at", "cells", "seconds",
            "reason", "name", "meaning"}
    for key in sorted(set(recorded) | set(again)):
        if key in skip:
            continue
        where = _first_difference(_evidence(recorded.get(key)), _evidence(again.get(key)), key)
        if where is not None:
            out.append(f"{where}: the recorded evidence is not the re-derived one")
    return out


def _evidence(value):
    """Evidence without the fields that say how long or by which solver (RUN_FIELDS)."""
    if isinstance(value, dict):
        return {k: _evidence(v) for k, v in value.items() if k not in RUN_FIELDS}
    if isinstance(value, list):
        return [_evidence(v) for v in value]
    return value


def _first_difference(a, b, path: str) -> str | None:
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b), key=str):
            found = _first_difference(a.get(key), b.get(key), f"{path}.{key}")
            if found is not None:
                return found
        return None
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            found = _first_difference(x, y, f"{path}[{i}]")
            if found is not None:
                return found
        return None
    return None if a == b else path
