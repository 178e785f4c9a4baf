"""Re-check a saved result without any solver.

Checks (1) the result's SHA-256 digest (an edit that does not recompute it is detected; anyone can
recompute it, so it proves nothing about who wrote the result), (2) every field the result states against
where it comes from: the obligations, their order, kind, label, statement, math, required strength and
dependencies against the proof's declaration, ``selection`` against the obligations present, each verdict
against its declared kind and the evidence it needs, each ``expected`` against the embedded gain file, each
``consequence``, the top-level ``verdict`` and ``summary`` against the verdicts listed, the tolerances against
the ones lyapcert runs with, and no field that lyapcert does not write; (3) every exact rational certificate
(LDLᵀ factors multiply back to the matrix with positive pivots; witness directions give xᵀQx <= 0), (4) every
symbolic identity certificate reduces to zero again, (5) whether the gain file the result names still has the
bytes it was run on, and (6) every field of every obligation re-derived offline (:mod:`lyapcert.rederive`).
What it cannot re-derive offline (a simulation) it lists, obligation by obligation, as not re-checkable
offline: never silently passed.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
import hashlib

from lyapcert.core.cache import bypassed
from lyapcert.core.errors import GainFileError, LyapcertError, RecheckError
from lyapcert.core.expression_reader import read_srepr
from lyapcert.core.gainfile import parse_gain_document, parse_gain_text
from lyapcert.core.obligation import Kind, consequence_of
from lyapcert.core.results import Result, Verdict, jsonable
from lyapcert.core.tolerances import DEFAULT_TOLERANCES
from lyapcert.engine.runner import RESULT_FORMAT, ProofReport, digest_of, selected_ids, verify
from lyapcert.exact.identities import check_zero
from lyapcert.exact.rational import verify_infeasibility_certificate, verify_psd_certificate
from lyapcert.rederive import recorded_result, recorded_tolerances
from lyapcert.rederive import rederive as rederive_offline
from lyapcert.registry import get_proof, proof_ids

__all__ = ["RecheckOutcome", "read_result", "recheck_file", "recheck_body", "rerun"]


@dataclass
class RecheckOutcome:
    digest_ok: bool
    checked: int = 0
    failures: list = field(default_factory=list)  # (obligation id, label, reason)
    not_rechecked: list = field(default_factory=list)  # (obligation id, verdict, why): not re-checkable offline
    notes: list = field(default_factory=list)
    rederived: list = field(default_factory=list)  # ids of proved/refuted verdicts re-derived equal offline
    rederive_seconds: float | None = None  # None: no re-derivation was asked for
    rerun: list | None = None  # (id, recorded verdict, re-run verdict) with --rerun

    @property
    def ok(self) -> bool:
        return self.digest_ok and not self.failures


def recheck_body(body: dict, *, symbolic: bool = True, rederive: bool = True, progress=None) -> RecheckOutcome:
    """Digest, structure, certificates, gain file; and with ``rederive`` every proved or refuted verdict
    re-derived offline from the embedded gain document (see :mod:`lyapcert.rederive`)."""
    if body.get("format") != RESULT_FORMAT:
        raise RecheckError(f"not a lyapcert result (format {body.get('format')!r}, expected {RESULT_FORMAT!r})")
    outcome = RecheckOutcome(digest_ok=body.get("digest") == digest_of(body))
    if not outcome.digest_ok:
        outcome.failures.append(("(result)", "digest", "the digest does not match the content: the file was edited"))
    obligations = body.get("obligations")
    if not isinstance(obligations, list) or not all(isinstance(o, dict) for o in obligations):
        raise RecheckError("not a lyapcert result: 'obligations' is not a list of objects")
    for where, problem in _shape_problems(body):
        raise RecheckError(f"not a lyapcert result: {where} {problem}")
    proof = _check_structure(body, obligations, outcome)
    if proof is not None:
        _check_verdicts_as_a_whole(body, proof, obligations, outcome)
        _check_gain_document(body, proof, obligations, outcome)
    _check_fields(body, obligations, outcome)
    _check_gain_file(body, outcome)
    for obligation in obligations:
        for cert in obligation.get("certificates") or []:
            outcome.checked += 1
            if not _certificate_verifies(cert, symbolic):
                outcome.failures.append((obligation.get("id"), str(cert.get("label", "") if isinstance(cert, dict) else ""),
                                         f"{cert.get('type') if isinstance(cert, dict) else cert!r} certificate does not verify"))
    if rederive and outcome.failures:
        outcome.notes.append("not re-derived: the result already fails the checks above")
        rederive = False
    if not rederive or proof is None:
        for obligation in obligations:
            if obligation.get("verdict") in ("proved", "refuted", "holds-numerically") and not obligation.get("certificates"):
                outcome.not_rechecked.append((obligation.get("id"), obligation.get("verdict"),
                                              f"{obligation.get('method')}: no certificate in the result"))
        return outcome
    try:
        again = rederive_offline(body, proof, progress=progress)
    except LyapcertError as exc:
        outcome.failures.append(("(result)", "re-derivation", str(exc)))
        return outcome
    outcome.rederived = again.rederived
    outcome.rederive_seconds = again.seconds
    outcome.failures += again.differs
    outcome.notes += again.notes
    for obligation_id, verdict, reason in again.not_rederived:
        outcome.not_rechecked.append((obligation_id, verdict, reason))
    return outcome


#: the JSON type of each field a result's check reads (None: the field may be null)
_TOP_SHAPES = {"proof": (str,), "gain_set": (dict,), "tolerances": (dict,), "selection": (list, type(None))}
_GAIN_SET_SHAPES = {"text": (str,), "sha256": (str,), "path": (str,), "document": (dict,)}
_OBLIGATION_SHAPES = {"id": (str,), "verdict": (str,), "method": (str,), "certificates": (list,),
                      "witness": (dict, type(None)), "lmi_solves": (list,), "depends_on": (list,), "caused_by": (list,)}


def _shape_problems(body: dict):
    """(where, what is wrong) for every field of the wrong JSON type: such a file is refused, not read."""
    def wrong(table: dict, shapes: dict, where: str):
        for key, types in shapes.items():
            if key in table and not isinstance(table[key], types):
                yield f"{where}{key}", f"is {type(table[key]).__name__}, expected {' or '.join(t.__name__ for t in types)}"

    yield from wrong(body, _TOP_SHAPES, "")
    if isinstance(body.get("gain_set"), dict):
        yield from wrong(body["gain_set"], _GAIN_SET_SHAPES, "gain_set.")
    for k, entry in enumerate(body["obligations"]):
        yield from wrong(entry, _OBLIGATION_SHAPES, f"obligations[{k}].")


def _certificate_verifies(cert, symbolic: bool) -> bool:
    if not isinstance(cert, dict):
        return False
    kind = cert.get("type")
    try:
        if kind in ("ldl-positive-definite", "nonpositive-direction"):
            return verify_psd_certificate(cert)
        if kind == "lmi-infeasibility":
            return verify_infeasibility_certificate(cert)
        if kind == "symbolic-identity":
            return (not symbolic) or check_zero(read_srepr(cert["expression"], field=f"{cert.get('label', '')}: "
                                                           "expression")).status == "proved"
    except (ValueError, KeyError, TypeError, ZeroDivisionError):
        return False
    return False


def _check_structure(body: dict, obligations: list, outcome: RecheckOutcome):
    """The proof the result names (None if unknown), after checking the result against its declaration."""

    proof_id = body.get("proof")
    if proof_id not in proof_ids():
        outcome.failures.append(("(result)", "proof", f"unknown proof {proof_id!r}"))
        return None
    proof = get_proof(proof_id)
    for key, value in (("title", proof.title), ("paper", proof.paper)):
        if body.get(key) != value:
            outcome.failures.append(("(result)", key, f"{body.get(key)!r} where {proof_id} declares {value!r}"))
    declared = {o.id: o for o in proof.obligations}
    order = list(declared)
    ids = [o.get("id") for o in obligations]
    invented = [i for i in ids if i not in declared]
    duplicated = sorted({i for i in ids if ids.count(i) > 1})
    for i in invented:
        outcome.failures.append((i, "structure", f"not an obligation of {proof_id}"))
    for i in duplicated:
        outcome.failures.append((i, "structure", "listed more than once"))
    present = [i for i in ids if i in declared]
    if present != [i for i in order if i in present]:
        outcome.failures.append(("(result)", "structure", "the obligations are not in the proof's order"))
    _check_selection(body.get("selection"), proof, present, outcome)
    verdicts = {o.get("id"): o.get("verdict") for o in obligations}
    values = {o.get("id"): o.get("value") for o in obligations}
    known = {v.value for v in Verdict}
    for entry in obligations:
        i = entry.get("id")
        if i not in declared:
            continue
        spec = declared[i]
        if entry.get("verdict") not in known:
            outcome.failures.append((i, "verdict", f"not a verdict: {entry.get('verdict')!r}"))
        for key, value in (("kind", spec.kind.value), ("label", spec.label), ("statement", spec.statement),
                           ("math", spec.math), ("required", spec.required.value), ("depends_on", list(spec.depends_on))):
            if entry.get(key) != value:
                outcome.failures.append((i, key, f"{entry.get(key)!r} where {proof_id} declares {value!r}"))
        for reason in _evidence_missing(entry, spec.kind):
            outcome.failures.append((i, "evidence", reason))
        consequence = consequence_of(spec.kind, recorded_result(entry))
        if entry.get("consequence") != consequence:
            outcome.failures.append((i, "consequence", f"{entry.get('consequence')!r} where its verdict, kind and "
                                     f"refuted premises give {consequence!r}"))
        if spec.kind is Kind.CONCLUSION and entry.get("verdict") == "proved":
            # a refuted model constant refutes the paper's printed number; its certified value, which the
            # conclusion reads, stands
            weak = [d for d in spec.depends_on if verdicts.get(d, "proved") != "proved"
                    and not (d in declared and declared[d].kind is Kind.MODEL_CONSTANT and values.get(d) is not None)]
            if weak:
                outcome.failures.append((i, "dependencies", f"a proved conclusion resting on {', '.join(weak)} "
                                         f"({', '.join(str(verdicts.get(d)) for d in weak)})"))
    return proof


def _check_selection(selection, proof, present: list, outcome: RecheckOutcome) -> None:
    """``selection`` is null (every obligation) or the sorted, distinct ids asked for, which lyapcert checks with
    their dependencies: the obligations present must be exactly those."""
    declared = [o.id for o in proof.obligations]
    if selection is None:
        wanted = declared
    else:
        unknown = [i for i in selection if not isinstance(i, str) or i not in declared]
        if unknown or not selection:
            outcome.failures.append(("(result)", "selection", f"{selection!r}: expected null or a non-empty list of "
                                     f"obligation ids of {proof.id}" + (f" ({', '.join(map(repr, unknown))} is not one)"
                                                                        if unknown else "")))
            return
        if selection != sorted(set(selection)):
            outcome.failures.append(("(result)", "selection", f"{selection!r}: lyapcert writes the ids asked for "
                                     "sorted and once each"))
        wanted = selected_ids(proof, set(selection))
    missing = [i for i in wanted if i not in present]
    extra = [i for i in present if i not in wanted]
    if missing:
        outcome.failures.append(("(result)", "structure" if selection is None else "selection",
                                 f"obligations missing: {', '.join(missing)}"
                                 + (f" (the selection {', '.join(selection)} needs them)" if selection else "")))
    if extra:
        outcome.failures.append(("(result)", "selection", f"{', '.join(extra)} listed, but neither selected nor "
                                 f"a dependency of {', '.join(selection)}"))


def _check_verdicts_as_a_whole(body: dict, proof, obligations: list, outcome: RecheckOutcome) -> None:
    """The top-level verdict and summary are what the listed verdicts give, as a live run computes them."""
    declared = {o.id for o in proof.obligations}
    results = {e.get("id"): recorded_result(e) for e in obligations if e.get("id") in declared}
    whole = ProofReport(proof, None, results, DEFAULT_TOLERANCES, 0.0, versions={})
    if body.get("verdict") != whole.verdict.value:
        outcome.failures.append(("(result)", "verdict", f"{body.get('verdict')!r} where the obligations' verdicts "
                                 f"give {whole.verdict.value!r}"))
    summary, recorded = whole.summary(), body.get("summary")
    if not isinstance(recorded, dict) or set(recorded) != set(summary):
        outcome.failures.append(("(result)", "summary", f"not a table of {', '.join(summary)}"))
        return
    for key, ids in summary.items():
        if recorded[key] != ids:
            outcome.failures.append(("(result)", f"summary.{key}", f"{recorded[key]!r} where the obligations' "
                                     f"verdicts give {ids!r}"))


def _check_gain_document(body: dict, proof, obligations: list, outcome: RecheckOutcome) -> None:
    """The gain set's name and parsed document, and each obligation's ``expected``, are the embedded gain file's."""
    gain_set = body.get("gain_set") or {}
    text, document = gain_set.get("text"), gain_set.get("document")
    path = gain_set.get("path", "<result>")
    try:
        if isinstance(text, str) and text:
            gains = parse_gain_text(text, proof.schema, proof.id, path=path)
        elif isinstance(document, dict):  # a document built in memory has no text
            gains = parse_gain_document(document, proof.schema, proof.id, path=path)
        else:
            outcome.failures.append(("(result)", "gain_set", "neither an embedded text nor a document to read the "
                                     "gain set from"))
            return
    except GainFileError as exc:
        outcome.failures.append(("(result)", "gain_set", f"the embedded gain document does not load: {exc}"))
        return
    if jsonable(gains.raw) != document:
        outcome.failures.append(("(result)", "gain_set.document", "not the document its embedded text reads as"))
    if gain_set.get("name") != gains.name:
        outcome.failures.append(("(result)", "gain_set.name", f"{gain_set.get('name')!r} where the gain file names "
                                 f"{gains.name!r}"))
    for entry in obligations:
        expected = gains.expected.get(entry.get("id"))
        expected = expected.value if expected is not None else None
        if entry.get("expected") != expected:
            outcome.failures.append((entry.get("id"), "expected", f"{entry.get('expected')!r} where the gain file's "
                                     f"[expected] says {expected!r}"))


#: the fields lyapcert writes (engine.runner.ProofReport.to_dict): a result with others says something unchecked
_TOP_FIELDS = {"format", "proof", "title", "paper", "gain_set", "selection", "verdict", "summary", "obligations",
               "tolerances", "versions", "seconds", "digest"}
_GAIN_SET_FIELDS = {"name", "path", "document", "sha256", "text"}
_OBLIGATION_FIELDS = ({"id", "label", "statement", "math", "kind", "method", "depends_on", "required", "consequence",
                       "expected"} | set(Result(Verdict.INCONCLUSIVE, "").to_dict()))


def _check_fields(body: dict, obligations: list, outcome: RecheckOutcome) -> None:
    """Exactly the fields lyapcert writes, and the tolerances it runs with (no command or API sets others)."""
    tables = [("(result)", "", body, _TOP_FIELDS)]
    if isinstance(body.get("gain_set"), dict):
        tables.append(("(result)", "gain_set.", body["gain_set"], _GAIN_SET_FIELDS))
    tables += [(entry.get("id"), "", entry, _OBLIGATION_FIELDS) for entry in obligations]
    for where, prefix, table, fields in tables:
        for key in sorted(set(table) - fields, key=str):
            outcome.failures.append((where, f"{prefix}{key}", "not a field lyapcert writes"))
        for key in sorted(fields - set(table)):
            outcome.failures.append((where, f"{prefix}{key}", "missing"))
    recorded, default = body.get("tolerances"), DEFAULT_TOLERANCES.to_dict()
    if isinstance(recorded, dict):
        for key in sorted(set(recorded) | set(default), key=str):
            if recorded.get(key, "(missing)") != default.get(key, "(not a tolerance)"):
                outcome.failures.append(("(result)", f"tolerances.{key}", f"{recorded.get(key, '(missing)')!r} where "
                                         f"lyapcert runs with {default.get(key, '(not a tolerance)')!r}"))


def _certificate_types(entry: dict) -> set:
    return {c.get("type") for c in entry.get("certificates") or [] if isinstance(c, dict)}


def _evidence_missing(entry: dict, kind: Kind) -> list[str]:
    """The verdict ↔ evidence rules: what a verdict needs, by the declared kind and the method that reached it."""
    verdict, method = entry.get("verdict"), str(entry.get("method") or "")
    types, out = _certificate_types(entry), []
    if verdict == "refuted" and not (entry.get("witness") or types or entry.get("caused_by")):
        out.append("refuted with no witness, certificate or refuted premise")
    # by the declared kind: a simulation claim refuted by an exact witness names that witness's method
    # ("EXACT (Routh–Hurwitz ...)"), and must still never be relabelled proved
    if (kind is Kind.SIMULATION_CLAIM or method.startswith("SIM")) and verdict == "proved":
        out.append("a simulation never proves: at most holds-numerically")
    if method.startswith("LMI") and verdict == "proved" and "ldl-positive-definite" not in types:
        out.append("an LMI verdict proved without an exact LDLᵀ certificate")
    if method.startswith("LMI") and verdict == "refuted" and not types & {"lmi-infeasibility", "nonpositive-direction"}:
        out.append("an LMI verdict refuted without a Farkas certificate or an exact violating direction")
    return out


def _check_gain_file(body: dict, outcome: RecheckOutcome) -> None:
    gain_set = body.get("gain_set") or {}
    recorded, path = gain_set.get("sha256"), gain_set.get("path")
    text = gain_set.get("text")
    if isinstance(text, str) and text and hashlib.sha256(text.encode("utf-8")).hexdigest() != recorded:
        outcome.failures.append(("(result)", "gain_set", "the embedded gain document does not have the SHA-256 the "
                                 "result records for the file it read"))
    if not recorded or not path or path == "<memory>":
        return
    try:
        now = hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        outcome.notes.append(f"the gain file {path} it was run on is not readable here; not compared")
        return
    if now != recorded:
        outcome.notes.append(f"the gain file {path} has changed since this result was computed")


def rerun(body: dict, outcome: RecheckOutcome, *, progress=None) -> None:
    """Re-run, with the solver and the simulations, what the offline re-derivation could not (and what it
    reads), from the embedded gain document; a verdict that comes out differently is a failure."""

    wanted = sorted({obligation_id for obligation_id, _, _ in outcome.not_rechecked})
    if not wanted:
        return
    proof = get_proof(body["proof"])
    gains = parse_gain_text(body["gain_set"]["text"], proof.schema, proof.id, path=body["gain_set"].get("path", "<result>"))
    with bypassed():
        report = verify(proof, gains, tolerances=recorded_tolerances(body.get("tolerances")), progress=progress,
                        only=set(wanted))
    recorded = {o.get("id"): o.get("verdict") for o in body["obligations"]}
    outcome.rerun = []
    for obligation_id, result in report.results.items():
        if obligation_id not in recorded:
            continue
        outcome.rerun.append((obligation_id, recorded[obligation_id], result.verdict.value))
        if result.verdict.value != recorded[obligation_id]:
            outcome.failures.append((obligation_id, "re-run", f"re-ran {result.verdict.value} where the result "
                                     f"says {recorded[obligation_id]}"))
    outcome.not_rechecked = [entry for entry in outcome.not_rechecked
                             if entry[0] not in {i for i, _, _ in outcome.rerun}]


def read_result(path) -> dict:
    """A saved result's JSON, or a RecheckError naming the file."""
    path = Path(path)
    try:
        body = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise RecheckError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise RecheckError(f"{path}: not readable as UTF-8 text ({exc})") from None
    except json.JSONDecodeError as exc:
        raise RecheckError(f"{path}: not valid JSON ({exc})") from None
    except RecursionError:
        raise RecheckError(f"{path}: JSON nested too deeply to read") from None
    if not isinstance(body, dict):
        raise RecheckError(f"{path}: not a lyapcert result (a JSON object was expected)")
    return body


def recheck_file(path, *, symbolic: bool = True, rederive: bool = True, progress=None) -> RecheckOutcome:
    return recheck_body(read_result(path), symbolic=symbolic, rederive=rederive, progress=progress)
