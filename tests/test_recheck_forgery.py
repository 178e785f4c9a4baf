"""Forgeries of what a saved result says beyond its certificates: a weakened verdict, a proved simulation claim, a
margin, a number in a message, the top-level verdict and summary, ``expected``, the tolerances, ``selection`` and the
other fields lyapcert writes. Each is resealed (the digest recomputed) and, where said, made consistent the way a
careful forger would (every consequence, the summary and the top-level verdict recomputed from the forged
verdicts), so that only the comparison named in the test can catch it; recheck must fail naming the field."""

import json
import subprocess
import sys

import pytest

from lyapcert.core.gainfile import load_gain_file
from lyapcert.core.obligation import consequence_of
from lyapcert.core.results import Result, Verdict
from lyapcert.core.tolerances import DEFAULT_TOLERANCES
from lyapcert.engine.runner import ProofReport, verify
from lyapcert.recheck import recheck_body
from lyapcert.registry import gains_dir, get_proof
from result_edits import by_id, resealed, saved_result

PROOF = get_proof("rigid-position-feedback")


@pytest.fixture(scope="module")
def body():
    saved = saved_result(PROOF, "refuted")
    assert recheck_body(saved).ok  # the genuine result passes every comparison below
    return saved


@pytest.fixture(scope="module")
def r4_body():
    """A result of ``verify --only R4``: R4 and R3, which it depends on; selection ["R4"]."""
    gains = load_gain_file(gains_dir() / "rigid-position-feedback.refuted.toml", PROOF.schema, PROOF.id)
    saved = json.loads(json.dumps(verify(PROOF, gains, only={"R4"}).to_dict()))
    assert saved["selection"] == ["R4"] and [o["id"] for o in saved["obligations"]] == ["R3", "R4"]
    assert recheck_body(saved).ok
    return saved


def _read_back(entry: dict) -> Result:
    return Result(Verdict(entry["verdict"]), entry["method"], refutes_conclusion=entry["refutes_conclusion"],
                  caused_by=tuple(entry["caused_by"]))


def _made_consistent(b: dict) -> None:
    """What a careful forger recomputes after editing verdicts: each consequence, the summary, the verdict."""
    results = {}
    for entry in b["obligations"]:
        results[entry["id"]] = _read_back(entry)
        entry["consequence"] = consequence_of(PROOF.obligation(entry["id"]).kind, results[entry["id"]])
    whole = ProofReport(PROOF, None, results, DEFAULT_TOLERANCES, 0.0, versions={})
    b["verdict"], b["summary"] = whole.verdict.value, whole.summary()


def _carefully_forged(body: dict, edit) -> dict:
    def both(b):
        edit(b)
        _made_consistent(b)

    return resealed(body, both)


def _failed(outcome) -> set:
    return {(obligation_id, field) for obligation_id, field, _ in outcome.failures}


# ---- 1. a weakened verdict is a forgery too ------------------------------------------------------------------------


@pytest.mark.parametrize("obligation_id, weaker", [("R4", "holds-numerically"), ("R4", "inconclusive"),
                                                   ("R13", "inconclusive"), ("R1", "holds-numerically"),
                                                   ("R1", "inconclusive")])
def test_a_weakened_verdict_is_rejected_by_the_re_derivation(body, obligation_id, weaker):
    forged = _carefully_forged(body, lambda b: by_id(b, obligation_id).update(verdict=weaker))
    outcome = recheck_body(forged)
    assert not outcome.ok and (obligation_id, "verdict") in _failed(outcome)
    assert obligation_id not in {i for i, _, _ in outcome.not_rechecked}  # a failure, not merely listed


def test_a_weakened_verdict_left_inconsistent_is_rejected_without_the_re_derivation(body):
    outcome = recheck_body(resealed(body, lambda b: by_id(b, "R4").update(verdict="holds-numerically")),
                           rederive=False)
    assert {("R4", "consequence"), ("(result)", "summary.hypotheses_not_met")} <= _failed(outcome)


# ---- 2. the rule "a simulation never proves" reads the declared kind -----------------------------------------------


def test_a_refuted_simulation_claim_relabelled_proved_is_rejected_by_its_declared_kind(body):
    """R14 is refuted by an exact witness, so its method reads "EXACT (Routh ...)", not SIM; relabelled proved it is
    rejected because the proof declares it a simulation claim, also when the file's own kind field says otherwise."""
    assert by_id(body, "R14")["method"].startswith("EXACT (Routh")
    never = "a simulation never proves: at most holds-numerically"
    for kind in ("simulation claim", "hypothesis"):
        forged = _carefully_forged(body, lambda b: by_id(b, "R14").update(verdict="proved", witness=None,
                                                                          refutes_conclusion=False, kind=kind))
        assert ("R14", "evidence", never) in recheck_body(forged, rederive=False).failures, kind


# ---- 3. margins, messages, values, details: compared where re-derived ---------------------------------------------


def test_a_refuted_margin_given_the_other_sign_is_rejected(body):
    outcome = recheck_body(resealed(body, lambda b: by_id(b, "R4").update(margin=5)))
    assert not outcome.ok and ("R4", "margin") in _failed(outcome)


def test_a_margin_is_compared_within_the_stated_relative_tolerance(body):
    from lyapcert.agreement import STORED_RELATIVE_TOLERANCE

    def scaled(factor):
        def edit(b):
            margin = by_id(b, "R5")["margin"]
            by_id(b, "R5")["margin"] = margin * factor
        return resealed(body, edit)

    assert ("R5", "margin") not in _failed(recheck_body(scaled(1 + STORED_RELATIVE_TOLERANCE / 10)))
    assert ("R5", "margin") in _failed(recheck_body(scaled(1 + STORED_RELATIVE_TOLERANCE * 10)))


def test_a_number_in_a_message_is_rejected(body):
    def edit(b):
        entry = by_id(b, "R4")
        assert "18.0501" in entry["message"]
        entry["message"] = entry["message"].replace("18.0501", "1.0501")

    outcome = recheck_body(resealed(body, edit))
    assert not outcome.ok and ("R4", "message") in _failed(outcome)


def test_a_recorded_value_is_rejected(body):
    def edit(b):
        by_id(b, "R4")["value"]["constant"]["upper"] = {"float": 9.0, "exact": "9/1"}

    outcome = recheck_body(resealed(body, edit))
    assert ("R4", "value.constant.upper.exact") in _failed(outcome)


def test_a_number_in_the_details_is_rejected(body):
    outcome = recheck_body(resealed(body, lambda b: by_id(b, "R13")["details"]["cover"].update(cells=7)))
    assert ("R13", "details.cover.cells") in _failed(outcome)


def test_a_refutation_of_the_conclusion_that_no_longer_says_so_is_rejected(body):
    forged = _carefully_forged(body, lambda b: by_id(b, "R13").update(refutes_conclusion=False))
    assert ("R13", "refutes_conclusion") in _failed(recheck_body(forged))


def test_a_solver_status_is_rejected(body):
    forged = resealed(body, lambda b: by_id(b, "R5")["solver"].update(status="optimal_inaccurate"))
    assert ("R5", "solver") in _failed(recheck_body(forged))


def test_a_refutation_re_derived_without_its_runs_is_compared_on_what_it_re_derives(body):
    entry = by_id(body, "R14")
    exact, _, confirmation = entry["message"].partition("; in simulation (confirmation only): ")
    assert confirmation and "1.679" in exact
    genuine = recheck_body(body)
    assert any(note.startswith("R14: re-derived without the runs") for note in genuine.notes)
    moved = resealed(body, lambda b: by_id(b, "R14").update(message=entry["message"].replace("1.679", "0.679")))
    assert ("R14", "message") in _failed(recheck_body(moved))
    # what the runs added is not re-derivable offline: not compared, and said so
    runs_edited = resealed(body, lambda b: by_id(b, "R14").update(message=f"{exact}; in simulation (confirmation "
                                                                          "only): the runs say anything"))
    outcome = recheck_body(runs_edited)
    assert outcome.ok and any(note.startswith("R14: re-derived without the runs") for note in outcome.notes)


# ---- 3. the fields that are checked whether or not a verdict re-derives ---------------------------------------------


@pytest.mark.parametrize("verdict", ["proved", "holds-numerically", "inconclusive"])
def test_the_top_level_verdict_is_the_one_the_obligations_give(body, verdict):
    outcome = recheck_body(resealed(body, lambda b: b.update(verdict=verdict)), rederive=False)
    assert ("(result)", "verdict") in _failed(outcome)


def test_the_summary_is_the_one_the_obligations_give(body):
    outcome = recheck_body(resealed(body, lambda b: b["summary"]["hypotheses_not_met"].remove("R4")), rederive=False)
    assert ("(result)", "summary.hypotheses_not_met") in _failed(outcome)


@pytest.mark.parametrize("obligation_id, forged", [("R4", "proved"), ("R4", None), ("R14", "holds-numerically")])
def test_expected_is_the_embedded_gain_files(body, obligation_id, forged):
    outcome = recheck_body(resealed(body, lambda b: by_id(b, obligation_id).update(expected=forged)), rederive=False)
    assert (obligation_id, "expected") in _failed(outcome)


@pytest.mark.parametrize("name, value", [("sim_rtol", 1e-3), ("sim_max_horizon", 30.0), ("region_max_cells", 10)])
def test_the_tolerances_are_the_ones_lyapcert_runs_with(body, name, value):
    outcome = recheck_body(resealed(body, lambda b: b["tolerances"].update({name: value})))
    assert not outcome.ok and ("(result)", f"tolerances.{name}") in _failed(outcome)


@pytest.mark.parametrize("where, edit", [
    ("title", lambda b: b.update(title="another theorem")),
    ("statement", lambda b: by_id(b, "R4").update(statement="a weaker condition")),
    ("math", lambda b: by_id(b, "R4").update(math="λmin(Kp) > 0")),
    ("consequence", lambda b: by_id(b, "R4").update(consequence="a step of the proof is invalid")),
    ("gain_set.name", lambda b: b["gain_set"].update(name="paper")),
    ("verified_by_hand", lambda b: by_id(b, "R4").update(verified_by_hand=True)),
    ("reviewed", lambda b: b.update(reviewed="yes")),
])
def test_every_other_field_is_the_declared_or_written_one(body, where, edit):
    outcome = recheck_body(resealed(body, edit), rederive=False)
    assert where in {field for _, field in _failed(outcome)}


# ---- 3. selection ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("selection", [["R99"], ["R4"], ["R7", "R4"], [], [4], [["R4"]]], ids=repr)
def test_a_forged_selection_of_the_whole_result_is_rejected(body, selection):
    outcome = recheck_body(resealed(body, lambda b: b.update(selection=selection)))
    assert ("(result)", "selection") in _failed(outcome)


@pytest.mark.parametrize("edit", [
    lambda b: b["obligations"].remove(by_id(b, "R3")),  # R4 read R3's γ: a dependency deleted
    lambda b: b.update(selection=["R5"]),  # R5 was not checked
    lambda b: b.update(selection=["R3"]),  # R4 is neither selected nor needed
])
def test_a_forged_selection_of_a_partial_result_is_rejected(r4_body, edit):
    outcome = recheck_body(resealed(r4_body, edit))
    assert not outcome.ok and ("(result)", "selection") in _failed(outcome)


def test_a_forged_selection_is_one_line_on_the_command_line_not_a_traceback(r4_body, tmp_path):
    forged = tmp_path / "forged.json"
    forged.write_text(json.dumps(resealed(r4_body, lambda b: b["obligations"].remove(by_id(b, "R3")))))
    run = subprocess.run([sys.executable, "-m", "lyapcert.cli", "recheck", str(forged)], capture_output=True, text=True)
    assert run.returncode == 1 and "Traceback" not in run.stderr and "KeyError" not in run.stderr
    assert [line for line in run.stdout.splitlines() if line.startswith("FAILED")] == [
        "FAILED (result) selection: obligations missing: R3 (the selection R4 needs them)"]


def test_the_command_line_exits_1_naming_a_forged_margin(body, tmp_path):
    forged = tmp_path / "forged.json"
    forged.write_text(json.dumps(resealed(body, lambda b: by_id(b, "R4").update(margin=5))))
    run = subprocess.run([sys.executable, "-m", "lyapcert.cli", "recheck", str(forged)], capture_output=True, text=True)
    assert run.returncode == 1 and "Traceback" not in run.stderr
    assert any(line.startswith("FAILED R4 margin: 5 where the re-derivation gives") for line in run.stdout.splitlines())

