"""Re-derive a saved result's verdicts from the gain document it embeds, offline.

The model is rebuilt from the embedded gain file text, and every obligation's own check runs again in
offline mode (:mod:`lyapcert.core.offline`): exact and interval work is recomputed; an LMI is never solved, its
recorded solution is accepted only if every matrix, rebuilt exactly from the model at the recorded decision
values, equals the recorded one and its LDLᵀ factors re-check; a simulation cannot run. The disk cache is
bypassed, so nothing stored earlier is trusted.

An obligation whose recorded verdict is ``proved`` or ``refuted`` must come out the same, with the same
certificates and witness: a gain changed in the document, a certificate for another matrix, a witness that
does not re-evaluate or a deleted certificate all show up as a difference. What cannot be re-derived offline
is listed with the reason (a simulation, a floating-point solve that left no certificate, or a premise that
was not re-derived), never passed silently.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from fractions import Fraction

from lyapcert.core.cache import bypassed
from lyapcert.core.errors import GainFileError, LyapcertError
from lyapcert.core.expression_reader import ExpressionError, read_srepr
from lyapcert.core.gainfile import parse_gain_text
from lyapcert.core.obligation import Context, Proof
from lyapcert.core.offline import NeedsOnline, offline, unrecorded, unreplayed
from lyapcert.core.results import Result, Verdict, jsonable
from lyapcert.engine.runner import check_one
from lyapcert.core.tolerances import DEFAULT_TOLERANCES, Tolerances

__all__ = ["Rederivation", "rederive", "recorded_tolerances"]

#: the parts of an obligation's evidence that must re-derive equal (the message and solver statistics may differ:
#: a replayed LMI reports no solver)
COMPARED = ("verdict", "method", "certificates", "witness")
#: recorded verdicts that claim something; others (holds-numerically, inconclusive) rest on no exact evidence
CLAIMS = ("proved", "refuted")


@dataclass
class Rederivation:
    rederived: list = field(default_factory=list)  # obligation ids whose claim re-derived equal
    differs: list = field(default_factory=list)  # (id, what differs): a failure
    not_rederived: list = field(default_factory=list)  # (id, verdict, reason)
    seconds: float = 0.0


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


def _recorded_result(entry: dict) -> Result:
    known = {v.value for v in Verdict}
    return Result(Verdict(entry["verdict"]) if entry.get("verdict") in known else Verdict.INCONCLUSIVE, str(entry.get("method", "")), str(entry.get("message", "")),
                  margin=_exact(entry.get("margin")), value=_exact(entry.get("value")),
                  witness=_exact(entry.get("witness")), certificates=list(entry.get("certificates") or []),
                  details=_exact(entry.get("details") or {}), caused_by=tuple(entry.get("caused_by") or ()),
                  lmi_solves=list(entry.get("lmi_solves") or []))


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


def _differences(entry: dict, result: Result) -> list[str]:
    again = result.to_dict()
    out = []
    for key in COMPARED:
        same = (_same_certificates(entry.get(key), again[key]) if key == "certificates"
                else jsonable(entry.get(key)) == again[key])
        if not same:
            if key == "verdict":
                out.append(f"re-derived {again['verdict']} where the result says {entry.get('verdict')}")
            else:
                out.append(f"its {key} differs from the re-derived one")
    return out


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
        gains = parse_gain_text(text, proof.schema, proof.id, path=f"{gain_set.get('path', '<result>')} (embedded)")
    except GainFileError as exc:
        raise LyapcertError(f"the embedded gain document does not load: {exc}") from None
    if jsonable(gains.raw) != gain_set.get("document"):
        outcome.differs.append(("(result)", "the recorded gain document is not the one its embedded text reads as"))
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
                ctx.results[obligation.id] = _recorded_result(entry)
                continue
            weak = [d for d in obligation.depends_on if d in tainted]
            differences = _differences(entry, result)
            if foreign:
                outcome.differs.append((obligation.id, f"{foreign} recorded LMI solve(s) are of problems the embedded "
                                        "gain document does not pose" + (f"; {'; '.join(differences)}" if differences else "")))
                tainted[obligation.id] = "differs"
                ctx.results[obligation.id] = _recorded_result(entry)
                continue
            if not differences:
                if recorded in CLAIMS:
                    outcome.rederived.append(obligation.id)
                ctx.results[obligation.id] = result
                if weak:  # equal, but read a premise that was not re-derived here
                    tainted[obligation.id] = f"rests on {', '.join(weak)}"
                continue
            if weak:
                reason = f"rests on {', '.join(weak)}, not re-derived offline"
            elif missed:
                reason = (f"re-derived {result.verdict.value}: it posed {len(missed)} LMI(s) whose solves the result "
                          "does not record (a result saved before solves were logged keeps only final certificates)")
            elif recorded not in CLAIMS:
                reason = (f"re-derived {result.verdict.value}: a {recorded} verdict carries no exact evidence "
                          "(a floating-point solve or samples) to re-derive")
            else:
                outcome.differs.append((obligation.id, "; ".join(differences)))
                tainted[obligation.id] = "differs"
                ctx.results[obligation.id] = _recorded_result(entry)
                continue
            outcome.not_rederived.append((obligation.id, recorded, reason))
            tainted[obligation.id] = reason
            ctx.results[obligation.id] = _recorded_result(entry)
    outcome.seconds = time.perf_counter() - started
    return outcome

