"""Re-derive a saved result's verdicts from the gain document it embeds, offline.

The model is rebuilt from the embedded gain file text, and every obligation's own check runs again in
offline mode (:mod:`lyapcert.core.offline`): exact and interval work is recomputed; an LMI is never solved, its
recorded solution is accepted only if every matrix, rebuilt exactly from the model at the recorded decision
values, equals the recorded one and its LDLᵀ factors re-check; a simulation cannot run. The disk cache is
bypassed, so nothing stored earlier is trusted.

Every obligation that re-derives must come out the same in every field the result records for it, whatever its
verdict: verdict (a weaker one is as false as a stronger one), method, message, margin and its units, value,
witness, certificates, details, the refuted premises it follows from, whether it refutes the conclusion, and the
status of its solver (:data:`FIELDS`; numbers within :mod:`lyapcert.agreement`'s tolerances). A gain changed in the
document, a certificate for another matrix, a witness that does not re-evaluate, a deleted certificate or a
margin of the other sign all show up as a difference, named by field. What cannot be re-derived offline is listed
with the reason (a simulation, a search whose solves the result does not record, or a premise that was not
re-derived), never passed silently.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from fractions import Fraction

from lyapcert.agreement import disagreements, text_agrees, text_begins_with
from lyapcert.core.cache import bypassed
from lyapcert.core.errors import GainFileError, LyapcertError
from lyapcert.core.expression_reader import ExpressionError, read_srepr
from lyapcert.core.gainfile import parse_gain_text
from lyapcert.core.obligation import Context, Proof
from lyapcert.core.offline import NOT_RUN_OFFLINE, NeedsOnline, offline, unrecorded, unreplayed
from lyapcert.core.results import Result, Verdict, jsonable
from lyapcert.engine.runner import check_one
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances

__all__ = ["FIELDS", "Rederivation", "rederive", "recorded_result", "recorded_tolerances"]

#: the fields of an obligation's result that must re-derive the same: all that ``Result.to_dict`` writes but its
#: timing and its solve log (which the replay consumes: a solve it does not ask for is a failure of its own)
FIELDS = ("verdict", "method", "message", "margin", "margin_units", "value", "witness", "solver", "certificates",
          "details", "refutes_conclusion", "caused_by")
#: recorded verdicts that claim something; the others re-derived equal are compared all the same, but not counted
CLAIMS = ("proved", "refuted")


@dataclass
class Rederivation:
    rederived: list = field(default_factory=list)  # obligation ids whose claim re-derived equal
    differs: list = field(default_factory=list)  # (id, field, what differs): a failure
    not_rederived: list = field(default_factory=list)  # (id, verdict, reason)
    seconds: float = 0.0
    notes: list = field(default_factory=list)  # what of a re-derived result was not re-derived (confirming runs)


def recorded_tolerances(recorded) -> Tolerances:
    """The tolerances a result was computed with, every field present with the default's type."""
    if not isinstance(recorded, dict):
        raise LyapcertError("the result's 'tolerances' is not a table")
    names = {f.name for f in dataclasses.fields(Tolerances)}
    if set(recorded) != names:
        extra, missing = sorted(set(recorded) - names), sorted(names - set(recorded))
        raise LyapcertError(f"the result's tolerances differ from this version's fields (unknown: {extra}, "
                            f"missing: {missing})")
    values = {}
    for name in names:
        default, value = getattr(DEFAULT_TOLERANCES, name), recorded[name]
        if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if type(value) is not type(default):
            raise LyapcertError(f"the result's tolerances.{name} is {value!r}, expected a {type(default).__name__}")
        values[name] = value
    return Tolerances(**values)


def _exact(value):
    """Invert jsonable for the exact numbers (a recorded premise is read the way the live one was)."""
    if isinstance(value, dict):
        if set(value) == {"float", "exact"} and isinstance(value["exact"], str):
            try:
                return Fraction(value["exact"])
            except (ValueError, ZeroDivisionError):
                return value
        return {k: _exact(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_exact(v) for v in value]
    return value


def recorded_result(entry: dict) -> Result:
    """A saved obligation entry read back as the Result it records (an unknown verdict reads as inconclusive)."""
    known = {v.value for v in Verdict}
    return Result(Verdict(entry["verdict"]) if entry.get("verdict") in known else Verdict.INCONCLUSIVE,
                  str(entry.get("method", "")), str(entry.get("message", "")),
                  margin=_exact(entry.get("margin")), margin_units=str(entry.get("margin_units") or ""),
                  value=_exact(entry.get("value")), witness=_exact(entry.get("witness")),
                  solver=entry.get("solver"), certificates=list(entry.get("certificates") or []),
                  details=_exact(entry.get("details") or {}), refutes_conclusion=entry.get("refutes_conclusion") is True,
                  caused_by=tuple(entry.get("caused_by") or ()), lmi_solves=list(entry.get("lmi_solves") or []))


def _same_certificates(recorded, again: list) -> bool:
    """Equal certificates; an identity's expression compares as a sympy tree, since its printed order of terms
    depends on the process's hash seed."""
    if not isinstance(recorded, list) or len(recorded) != len(again):
        return False
    for a, b in zip(recorded, again):
        if a == b:
            continue
        if not (isinstance(a, dict) and a.get("type") == b.get("type") == "symbolic-identity"
                and {k: v for k, v in a.items() if k != "expression"} == {k: v for k, v in b.items() if k != "expression"}):
            return False
        try:
            if read_srepr(a.get("expression"), field="certificate expression") != read_srepr(b["expression"]):
                return False
        except (ExpressionError, TypeError):
            return False
    return True


def _differences(entry: dict, result: Result) -> list[tuple[str, str]]:
    """(field, what differs) for every field of ``entry`` its re-derivation ``result`` does not give again."""
    again = result.to_dict()
    # a refutation that rests on no run is re-derived without the runs that confirm it live: the recorded message
    # and details may go on with what those runs added
    confirmed_by_runs = isinstance(again["details"], dict) and again["details"].get("simulation") == NOT_RUN_OFFLINE
    out = []
    for key in FIELDS:
        recorded, derived = entry.get(key), again[key]
        if key == "verdict":
            if recorded != derived:
                out.append((key, f"re-derived {derived} where the result says {recorded}"))
        elif key == "certificates":
            if not _same_certificates(recorded, derived):
                out.append((key, "the certificates differ from the re-derived ones"))
        elif key in ("method", "margin_units", "witness", "refutes_conclusion", "caused_by"):
            if jsonable(recorded) != derived:
                out.append((key, f"{_brief(recorded)} where the re-derivation gives {_brief(derived)}"))
        elif key == "message":
            agrees = text_begins_with if confirmed_by_runs else text_agrees
            if not agrees(recorded, derived):
                out.append((key, f"{_brief(recorded)} where the re-derivation gives {_brief(derived)}"))
        elif key == "solver":  # its status only: a replayed LMI names no solver, iterations or time
            if (recorded is None) != (derived is None) or _status(recorded) != _status(derived):
                out.append((key, f"status {_brief(_status(recorded))} where the re-derivation gives "
                                 f"{_brief(_status(derived))}"))
        else:
            if key == "details" and confirmed_by_runs and isinstance(recorded, dict):
                derived = {k: v for k, v in derived.items() if k != "simulation"}
                recorded = {k: v for k, v in recorded.items() if k in derived}
            for path in disagreements(recorded, derived, key):
                out.append((path, f"{_brief(_at(entry, path))} where the re-derivation gives {_brief(_at(again, path))}"))
    return out


def _status(solver):
    return solver.get("status") if isinstance(solver, dict) else solver


def _at(table, path: str):
    """The value at ``details.cover[2].cells`` in a JSON tree (None where there is none)."""
    for part in path.replace("[", ".[").split("."):
        try:
            table = table[int(part[1:-1])] if part.startswith("[") else table[part]
        except (KeyError, IndexError, TypeError, ValueError):
            return None
    return table


def _brief(value, width: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= width else text[: width - 1] + "…"


def rederive(body: dict, proof: Proof, *, progress=None) -> Rederivation:
    """Rebuild the model from ``body``'s embedded gain document and re-run its obligations offline."""
    say = progress or (lambda message: None)
    started = time.perf_counter()
    outcome = Rederivation()
    gain_set = body.get("gain_set") or {}
    text = gain_set.get("text")
    if not isinstance(text, str) or not text:
        raise LyapcertError("the result embeds no gain document ('gain_set.text'): nothing to re-derive from")
    tolerances = recorded_tolerances(body.get("tolerances"))
    try:
        # read under the path it was run with, as the live run read it (a document without a name takes the path's)
        gains = parse_gain_text(text, proof.schema, proof.id, path=gain_set.get("path", "<result>"))
    except GainFileError as exc:
        raise LyapcertError(f"the embedded gain document does not load: {exc}") from None
    entries = {o.get("id"): o for o in body.get("obligations") or [] if isinstance(o, dict)}
    with bypassed():
        say(f"{proof.id}: rebuilding the model from the embedded gain document")
        ctx = Context(proof, gains, proof.build(gains, tolerances), tolerances, {}, say)
        tainted: dict[str, str] = {}  # obligation id -> why its result here is not a re-derived one
        for obligation in proof.obligations:
            entry = entries.get(obligation.id)
            if entry is None:
                continue
            say(f"re-deriving {obligation.id} {obligation.label}")
            recorded = entry.get("verdict")
            try:
                with offline(entry.get("certificates") or [], entry.get("lmi_solves")):
                    result = check_one(ctx, obligation)
                    missed, foreign = unrecorded(), unreplayed()
            except NeedsOnline as exc:
                reason = f"needs {exc.what}"
                outcome.not_rederived.append((obligation.id, recorded, reason))
                tainted[obligation.id] = reason
                ctx.results[obligation.id] = recorded_result(entry)
                continue
            weak = [d for d in obligation.depends_on if d in tainted]
            differences = _differences(entry, result)
            if foreign:
                differences.insert(0, ("lmi_solves", f"{foreign} recorded LMI solve(s) are of problems the embedded "
                                                     "gain document does not pose"))
            if not differences:
                if recorded in CLAIMS:
                    outcome.rederived.append(obligation.id)
                ctx.results[obligation.id] = result
                if result.details.get("simulation") == NOT_RUN_OFFLINE:
                    outcome.notes.append(f"{obligation.id}: re-derived without the runs that confirm it; what they "
                                         "add to its message and details is not re-checkable offline")
                if weak:  # equal, but read a premise that was not re-derived here
                    tainted[obligation.id] = f"rests on {', '.join(weak)}"
                continue
            if weak and not foreign:
                reason = f"rests on {', '.join(weak)}, not re-derived offline"
            elif missed and not foreign:
                reason = (f"re-derived {result.verdict.value}: it posed {len(missed)} LMI(s) whose solves the result "
                          "does not record (a result saved before solves were logged keeps only final certificates)")
            else:  # a weaker verdict than the evidence gives is as false as a stronger one
                outcome.differs += [(obligation.id, key, what) for key, what in differences]
                tainted[obligation.id] = "differs"
                ctx.results[obligation.id] = recorded_result(entry)
                continue
            outcome.not_rederived.append((obligation.id, recorded, reason))
            tainted[obligation.id] = reason
            ctx.results[obligation.id] = recorded_result(entry)
    outcome.seconds = time.perf_counter() - started
    return outcome

