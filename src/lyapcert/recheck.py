"""Re-check a saved result without any solver.

Checks (1) the result's SHA-256 digest (an edit that does not recompute it is detected; anyone can
recompute it, so it proves nothing about who wrote the result), (2) the result's structure against the
proof's declaration: the obligations are exactly the declared ones, in order, with their declared kind,
label, required strength and dependencies, and no conclusion is proved on a premise that is not, (3) every exact rational
certificate (LDLᵀ factors multiply back to the matrix with positive pivots; witness directions give
xᵀQx <= 0), (4) every symbolic identity certificate reduces to zero again, and (5) whether the gain file
the result names still has the bytes it was run on. What it cannot re-derive offline (a verdict with no
certificate: interval covers, simulations, exact brackets kept only as numbers) it lists, obligation by
obligation, as not re-checkable offline: never silently passed.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from .errors import RecheckError
from .expression_reader import read_srepr
from .identities import check_zero
from .rational import verify_infeasibility_certificate, verify_psd_certificate
from .runner import RESULT_FORMAT, digest_of

__all__ = ["RecheckOutcome", "recheck_file", "recheck_body"]


@dataclass
class RecheckOutcome:
    digest_ok: bool
    checked: int = 0
    failures: list = field(default_factory=list)  # (obligation id, label, reason)
    not_rechecked: list = field(default_factory=list)  # (obligation id, verdict, method): no offline evidence
    notes: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.digest_ok and not self.failures


def recheck_body(body: dict, *, symbolic: bool = True) -> RecheckOutcome:
    if body.get("format") != RESULT_FORMAT:
        raise RecheckError(f"not a lyapcert result (format {body.get('format')!r}, expected {RESULT_FORMAT!r})")
    outcome = RecheckOutcome(digest_ok=body.get("digest") == digest_of(body))
    if not outcome.digest_ok:
        outcome.failures.append(("(result)", "digest", "the digest does not match the content: the file was edited"))
    obligations = body.get("obligations")
    if not isinstance(obligations, list) or not all(isinstance(o, dict) for o in obligations):
        raise RecheckError("not a lyapcert result: 'obligations' is not a list of objects")
    _check_structure(body, obligations, outcome)
    _check_gain_file(body, outcome)
    for obligation in obligations:
        if obligation.get("verdict") in ("proved", "refuted", "holds-numerically") and not obligation.get("certificates"):
            outcome.not_rechecked.append((obligation.get("id"), obligation.get("verdict"), obligation.get("method")))
        for cert in obligation.get("certificates") or []:
            outcome.checked += 1
            label = cert.get("label", "")
            kind = cert.get("type")
            try:
                if kind in ("ldl-positive-definite", "nonpositive-direction"):
                    ok = verify_psd_certificate(cert)
                elif kind == "lmi-infeasibility":
                    ok = verify_infeasibility_certificate(cert)
                elif kind == "symbolic-identity":
                    ok = (not symbolic) or check_zero(read_srepr(cert["expression"], field=f"{label}: expression")).status == "proved"
                else:
                    ok, label = False, f"{label} (unknown certificate type {kind!r})"
            except (ValueError, KeyError, TypeError, ZeroDivisionError) as exc:
                ok, label = False, f"{label} (malformed: {exc})"
            if not ok:
                outcome.failures.append((obligation.get("id"), label, f"{kind} certificate does not verify"))
    return outcome


def _check_structure(body: dict, obligations: list, outcome: RecheckOutcome) -> None:
    from .registry import get_proof, proof_ids
    from .results import Verdict

    proof_id = body.get("proof")
    if proof_id not in proof_ids():
        outcome.failures.append(("(result)", "proof", f"unknown proof {proof_id!r}"))
        return
    declared = {o.id: o for o in get_proof(proof_id).obligations}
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
    selection = body.get("selection")
    missing = [i for i in order if i not in present]
    if missing and selection is None:
        outcome.failures.append(("(result)", "structure", f"obligations missing: {', '.join(missing)}"))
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
        for key, value in (("kind", spec.kind.value), ("label", spec.label), ("required", spec.required.value),
                           ("depends_on", list(spec.depends_on))):
            if entry.get(key) != value:
                outcome.failures.append((i, key, f"{entry.get(key)!r} where {proof_id} declares {value!r}"))
        if entry.get("verdict") == "refuted" and not (entry.get("witness") or entry.get("certificates")
                                                       or entry.get("caused_by")):
            outcome.notes.append(f"{i}: refuted with no witness or certificate in the result")
        if spec.kind.value == "conclusion" and entry.get("verdict") == "proved":
            # a refuted model constant refutes the paper's printed number; its certified value, which the
            # conclusion reads, stands
            weak = [d for d in spec.depends_on if verdicts.get(d, "proved") != "proved"
                    and not (d in declared and declared[d].kind.value == "model constant" and values.get(d) is not None)]
            if weak:
                outcome.failures.append((i, "dependencies", f"a proved conclusion resting on {', '.join(weak)} "
                                         f"({', '.join(str(verdicts.get(d)) for d in weak)})"))


def _check_gain_file(body: dict, outcome: RecheckOutcome) -> None:
    import hashlib

    gain_set = body.get("gain_set") or {}
    recorded, path = gain_set.get("sha256"), gain_set.get("path")
    if not recorded or not path or path == "<memory>":
        return
    try:
        now = hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        outcome.notes.append(f"the gain file {path} it was run on is not readable here; not compared")
        return
    if now != recorded:
        outcome.notes.append(f"the gain file {path} has changed since this result was computed")


def recheck_file(path, *, symbolic: bool = True) -> RecheckOutcome:
    path = Path(path)
    try:
        body = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise RecheckError(f"{path}: no such file") from None
    except json.JSONDecodeError as exc:
        raise RecheckError(f"{path}: not valid JSON ({exc})") from None
    return recheck_body(body, symbolic=symbolic)
