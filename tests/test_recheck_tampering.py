"""Tampered results, with the digest recomputed as a forger would: every edit is rejected by recheck or
reported in its output (not re-checkable offline, or a note), never passed silently.

These run recheck's quick checks (digest, structure, certificates), which must catch every edit here without
the re-derivation; test_recheck_rederive.py holds the forgeries only a re-derivation catches."""

import copy
import json

import pytest

from lyapcert.core.gainfile import load_gain_file
from lyapcert.recheck import recheck_body
from lyapcert.registry import gains_dir, get_proof
from lyapcert.engine.runner import verify
from result_edits import by_id as _by_id, resealed as _resealed

PROOF = get_proof("rigid-position-feedback")
GAIN_FILE = gains_dir() / "rigid-position-feedback.refuted.toml"


@pytest.fixture(scope="module")
def body():
    report = verify(PROOF, load_gain_file(GAIN_FILE, PROOF.schema, PROOF.id))
    return json.loads(json.dumps(report.to_dict()))


def _first_certificate(b, kind):
    return next(c for o in b["obligations"] for c in o.get("certificates") or [] if c["type"] == kind)


def _edits(body):
    ids = [o["id"] for o in body["obligations"]]
    edits = []
    for i in ids:  # 14 deletions
        edits.append((f"delete {i}", lambda b, i=i: b["obligations"].remove(_by_id(b, i))))
    for i in ids:  # 14 kind changes
        edits.append((f"kind of {i}", lambda b, i=i: _by_id(b, i).update(
            kind="hypothesis" if _by_id(b, i)["kind"] != "hypothesis" else "conclusion")))
    edits += [
        ("duplicate R4", lambda b: b["obligations"].insert(4, copy.deepcopy(_by_id(b, "R4")))),
        ("duplicate R14", lambda b: b["obligations"].append(copy.deepcopy(_by_id(b, "R14")))),
        ("swap R1 and R2", lambda b: b["obligations"].__setitem__(slice(0, 2), b["obligations"][1::-1])),
        ("reverse all", lambda b: b["obligations"].reverse()),
        ("invent R99", lambda b: b["obligations"].append({**copy.deepcopy(_by_id(b, "R1")), "id": "R99"})),
        ("rename R3", lambda b: _by_id(b, "R3").update(id="R3b")),
        ("drop a dependency of R6", lambda b: _by_id(b, "R6").update(depends_on=["R4"])),
        ("add a dependency to R1", lambda b: _by_id(b, "R1").update(depends_on=["R14"])),
        ("relabel R5", lambda b: _by_id(b, "R5").update(label="anything")),
        ("lower R14's required strength", lambda b: _by_id(b, "R14").update(required="inconclusive")),
        ("a verdict that is not one", lambda b: _by_id(b, "R4").update(verdict="certainly")),
        ("another proof", lambda b: b.update(proof="no-such-proof")),
        ("the conclusion proved on refuted premises", lambda b: _by_id(b, "R14").update(verdict="proved", kind="conclusion")),
        ("an LDL pivot", lambda b: _first_certificate(b, "ldl-positive-definite")["D"].__setitem__(0, "-1")),
        ("an LDL matrix entry", lambda b: _first_certificate(b, "ldl-positive-definite")["matrix"][0].__setitem__(0, "12345")),
        ("an LDL factor", lambda b: _first_certificate(b, "ldl-positive-definite")["L"][1].__setitem__(0, "7/3")),
        ("a witness direction", lambda b: _first_certificate(b, "nonpositive-direction")["x"].__setitem__(0, "0")),
        ("an identity expression", lambda b: _first_certificate(b, "symbolic-identity").update(expression="Integer(1)")),
        ("an identity made code", lambda b: _first_certificate(b, "symbolic-identity").update(
            expression="__import__('os').system('true')")),
        ("an unknown certificate type", lambda b: _first_certificate(b, "symbolic-identity").update(type="trust-me")),
        ("R4 refuted -> proved, certificates emptied", lambda b: _by_id(b, "R4").update(verdict="proved", certificates=[])),
        ("R13 refuted -> proved", lambda b: _by_id(b, "R13").update(verdict="proved", witness=None)),
        ("the gain file's hash", lambda b: b["gain_set"].update(sha256="0" * 64)),
    ]
    return edits


def _caught(outcome, tampered, original) -> bool:
    if outcome.failures or outcome.notes:
        return True
    before = {o["id"]: (o["verdict"], bool(o.get("certificates"))) for o in original["obligations"]}
    listed = {i for i, _, _ in outcome.not_rechecked}
    changed = {o["id"] for o in tampered["obligations"] if before.get(o["id"]) != (o["verdict"], bool(o.get("certificates")))}
    return bool(changed) and changed <= listed  # a verdict edited into one with no evidence: listed as not re-checkable


def test_the_untampered_result_passes(body):
    outcome = recheck_body(body, rederive=False)
    assert outcome.ok and outcome.digest_ok and outcome.checked > 0


def test_at_least_forty_resealed_edits_are_each_rejected_or_reported(body):
    edits = _edits(body)
    assert len(edits) >= 40
    missed = []
    for name, edit in edits:
        tampered = _resealed(body, edit)
        try:
            outcome = recheck_body(tampered, rederive=False)
        except Exception as exc:  # noqa: BLE001 - a refusal to read the result counts as a rejection
            assert type(exc).__name__ == "RecheckError", (name, exc)
            continue
        if not _caught(outcome, tampered, body):
            missed.append(name)
    assert missed == []


def test_an_edit_without_resealing_is_caught_by_the_digest(body):
    tampered = copy.deepcopy(body)
    _by_id(tampered, "R4")["verdict"] = "proved"
    outcome = recheck_body(tampered, rederive=False)
    assert not outcome.digest_ok and not outcome.ok
