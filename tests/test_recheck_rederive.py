"""Forgeries that pass the digest, the structure and every certificate's own algebra, and that only a
re-derivation from the embedded gain document catches: recheck must reject each one."""

import hashlib
import tomllib
from fractions import Fraction

import pytest

from lyapcert.exact.rational import positive_definite_certificate
from lyapcert.recheck import recheck_body, rerun
from lyapcert.registry import get_proof
from lyapcert.core.results import jsonable
from result_edits import by_id as _by_id, resealed as _resealed, saved_result

PROOF = get_proof("rigid-position-feedback")


@pytest.fixture(scope="module")
def body():
    return saved_result(PROOF, "refuted")


def _failed_ids(outcome):
    return {obligation_id for obligation_id, _, _ in outcome.failures}


def test_the_untampered_result_re_derives_every_claim(body):
    outcome = recheck_body(body)
    assert outcome.ok, outcome.failures
    claimed = {o["id"] for o in body["obligations"] if o["verdict"] in ("proved", "refuted")}
    # R5's refutation rests on an LMI at the vertices: replayed from its certificate, never solved; R14's on the
    # exact Routh–Hurwitz witness of the target's linearisation, which needs no run
    assert {"R4", "R5", "R7", "R13", "R14"} <= set(outcome.rederived)
    assert outcome.not_rechecked == []
    assert set(outcome.rederived) == claimed


def _with_gains_changed(b):
    """Kp 10 -> 30 in the embedded text, its parsed document and its SHA-256: all consistent, as a forger would."""
    text = b["gain_set"]["text"].replace("Kp = [10, 10]", "Kp = [30, 30]")
    assert text != b["gain_set"]["text"]
    b["gain_set"].update(text=text, document=jsonable(tomllib.loads(text)),
                         sha256=hashlib.sha256(text.encode()).hexdigest())


def test_a_result_whose_gains_were_changed_is_rejected(body):
    outcome = recheck_body(_resealed(body, _with_gains_changed))
    assert not outcome.ok
    assert {"R4", "R5"} <= _failed_ids(outcome)


def test_an_embedded_document_that_does_not_match_its_hash_is_rejected(body):
    def edit(b):
        b["gain_set"]["text"] = b["gain_set"]["text"].replace("Kp = [10, 10]", "Kp = [30, 30]")

    outcome = recheck_body(_resealed(body, edit), rederive=False)
    assert ("(result)", "gain_set") in {(i, label) for i, label, _ in outcome.failures}


def test_a_valid_certificate_of_another_matrix_is_rejected(body):
    edited = []  # the obligation edited (kept outside the result: a field lyapcert does not write is a failure)

    def edit(b):
        entry = next(o for o in b["obligations"] if any(c["type"] == "ldl-positive-definite" for c in o["certificates"]))
        cert = next(c for c in entry["certificates"] if c["type"] == "ldl-positive-definite")
        moved = [[Fraction(v) + (i == j) for j, v in enumerate(row)] for i, row in enumerate(cert["matrix"])]  # + I
        holds, forged = positive_definite_certificate(moved, Fraction(cert["shift"]), cert["label"])
        assert holds  # the forged certificate is itself correct algebra
        cert.update({k: forged[k] for k in ("matrix", "L", "D")})
        edited.append(entry["id"])

    outcome = recheck_body(_resealed(body, edit))
    assert outcome.checked and edited[0] in _failed_ids(outcome)
    assert not any("does not verify" in reason for _, _, reason in outcome.failures)  # only the re-derivation saw it


@pytest.mark.parametrize("obligation_id", ["R4", "R7", "R13"])
def test_a_refutation_turned_into_a_proof_is_rejected(body, obligation_id):
    outcome = recheck_body(_resealed(body, lambda b: _by_id(b, obligation_id).update(
        verdict="proved", witness=None, certificates=[], caused_by=[])))
    assert obligation_id in _failed_ids(outcome)


def test_a_moved_witness_is_rejected(body):
    def edit(b):
        witness = _by_id(b, "R7")["witness"]
        witness["x"] = [v + 0.5 for v in witness["x"]]

    assert "R7" in _failed_ids(recheck_body(_resealed(body, edit)))


@pytest.fixture(scope="module")
def holds_body():
    return saved_result(PROOF, "sufficient-condition-fails")


def test_rerun_runs_the_simulation_and_agrees(holds_body):
    outcome = recheck_body(holds_body)
    assert [(i, reason) for i, _, reason in outcome.not_rechecked] == [("R14", "needs a closed-loop simulation")]
    rerun(holds_body, outcome)
    assert outcome.ok and ("R14", "holds-numerically", "holds-numerically") in outcome.rerun
    assert outcome.not_rechecked == []


def test_rerun_catches_a_simulation_verdict_that_was_changed(holds_body):
    tampered = _resealed(holds_body, lambda b: _by_id(b, "R14").update(verdict="inconclusive", margin=None))
    outcome = recheck_body(tampered)
    assert outcome.ok  # offline, a simulation verdict that rests on runs is only listed ...
    assert "R14" in {i for i, _, _ in outcome.not_rechecked}
    rerun(tampered, outcome)
    assert "R14" in _failed_ids(outcome)  # ... and the re-run tells


# ---- searches: a bisection over the decay rate solves many LMIs; the result logs every solve for the replay

ECF = get_proof("ecf-observer")


@pytest.fixture(scope="module")
def ecf_body():
    return saved_result(ECF, "synthesized")


def test_a_bisection_replays_every_solve_it_made(ecf_body):
    o16 = _by_id(ecf_body, "O16")
    statuses = {e["status"] for e in o16["lmi_solves"]}
    assert o16["verdict"] == "proved" and {"optimal", "infeasible"} <= statuses
    outcome = recheck_body(ecf_body)
    assert outcome.ok, outcome.failures
    assert "O16" in outcome.rederived


def test_a_forged_point_in_the_solve_log_is_rejected(ecf_body):
    def edit(b):
        entry = next(e for e in _by_id(b, "O16")["lmi_solves"] if e["status"] == "optimal")
        entry["values"] = {k: "0" for k in entry["values"]}  # P = 0: the replay's exact re-check refuses it

    assert "O16" in _failed_ids(recheck_body(_resealed(ecf_body, edit)))


def test_a_refutation_by_farkas_certificate_replays_and_a_forged_dual_is_rejected():
    body = saved_result(ECF, "paper")
    o16 = _by_id(body, "O16")
    assert o16["verdict"] == "refuted" and any(c["type"] == "lmi-infeasibility" for c in o16["certificates"])
    assert "O16" in recheck_body(body).rederived

    def edit(b):
        entry = next(e for e in _by_id(b, "O16")["lmi_solves"] if e.get("farkas_Z"))
        entry["farkas_Z"][0] = [["0"] * len(row) for row in entry["farkas_Z"][0]]

    assert "O16" in _failed_ids(recheck_body(_resealed(body, edit)))
