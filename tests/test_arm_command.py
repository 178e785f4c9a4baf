"""`lyapcert arm` as a control engineer meets it: progress while it works, brackets kept when it is stopped, units,
the joint that leaves a bracket open, suggested gains and gain-file templates; and the gain files around it
(synthesize writes back every field, lock included)."""

import hashlib
import json
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ARM3 = ROOT / "examples" / "arm3"


def _lyapcert(*args, cwd=ROOT, **kwargs):
    return subprocess.run([sys.executable, "-m", "lyapcert", *args], capture_output=True, text=True, cwd=cwd,
                          **kwargs)


def test_synthesize_writes_back_a_base_whose_model_locks_a_joint(tmp_path):
    """The documented lock = { … } table went to a traceback ("cannot write dict to TOML"); it is written back
    inline, and the written file reads as the arm of the base: two moving joints."""
    (tmp_path / "arm3.urdf").write_bytes((ARM3 / "arm3.urdf").read_bytes())
    base = (ARM3 / "vobcde-known-robot.toml").read_text()
    base = base.replace('tip = "forearm"', 'lock = { elbow = "1/2" }')
    base = base.replace('"pi/4 + sin(2*pi*t/4)/4", "cos(2*pi*t/2)/4"]', '"pi/4 + sin(2*pi*t/4)/4"]')
    base = base.replace("[100, 100, 100]", "[100, 100]").replace("[20, 20, 20]", "[20, 20]")
    (tmp_path / "base.toml").write_text(base)
    out = tmp_path / "out" / "mine.toml"
    out.parent.mkdir()
    result = _lyapcert("synthesize", "vobcde-known-robot", "--base", str(tmp_path / "base.toml"), "--out", str(out))
    assert result.returncode == 0 and "Traceback" not in result.stderr, result.stderr[-2000:]
    written = tomllib.loads(out.read_text())
    assert written["model"] == {"urdf": "../arm3.urdf", "lock": {"elbow": "1/2"}}
    assert len(written["gains"]["Kp"]) == 2


class _PendingPool:
    """The default pool of two workers before it has started; never started here (the split is priced out)."""

    def __new__(cls):
        from lyapcert.engine.execution import Executor

        return Executor("2 pending", auto=True, start=lambda: (_ for _ in ()).throw(AssertionError("started")),
                        pending_size=2)


def test_an_own_arms_estimate_is_its_own_measurement_or_says_there_is_none(tmp_path, monkeypatch):
    """verify's "… s here" read the paper's 2-link arm's figures for an arm of your own (2 s for a run of 54 s): the
    estimate now comes from this arm's own runs on this machine, and before there are any it says so."""
    from lyapcert.core.gainfile import load_gain_file
    from lyapcert.core.hints import hints_path, read_hints, shipped_hints
    from lyapcert.engine import obligation_units as units
    from lyapcert.registry import get_proof

    proof = get_proof("vobcde-known-robot")
    for name in ("arm3.urdf", "vobcde-known-robot.toml"):
        (tmp_path / name).write_bytes((ARM3 / name).read_bytes())
    gains = load_gain_file(tmp_path / "vobcde-known-robot.toml", proof.schema, proof.id)
    key = units.timing_key(gains)
    # the arm names its hints wherever its files lie, and another arm has other hints
    assert key.startswith(units.ARM_KEY)
    assert units.timing_key(load_gain_file(ARM3 / "vobcde-known-robot.toml", proof.schema, proof.id)) == key
    (tmp_path / "arm3.urdf").write_text((ARM3 / "arm3.urdf").read_text().replace('value="0.8"', 'value="0.9"'))
    assert units.timing_key(load_gain_file(tmp_path / "vobcde-known-robot.toml", proof.schema, proof.id)) != key
    (tmp_path / "arm3.urdf").write_bytes((ARM3 / "arm3.urdf").read_bytes())
    ids = [o.id for o in proof.obligations]
    shipped = shipped_hints(units.OBLIGATION_HINTS)
    assert f"{proof.id}/O10-sim" in shipped  # the paper's arm's figure, which the estimate used to read
    assert units.estimated_seconds(proof, ids, key) == {i: units.PRIOR_SECONDS["long" if i == "O10-sim" else "short"]
                                                        for i in ids}
    assert units.unmeasured(proof, ids, key) == ids
    monkeypatch.setattr(units, "split_overhead", lambda pool: 1e6)  # stay in this process: no cluster in a test
    first = units.verify_on(_PendingPool(), proof, gains, load_proof=get_proof)
    assert "no estimate for this arm yet: 4 of its 4 obligations never ran on this machine" in first.execution
    recorded = read_hints(hints_path(units.OBLIGATION_HINTS))
    # the run's own times are the arm's hints, and the paper's arm's figures are left alone
    assert {k for k in recorded if k.startswith(proof.id)} == {f"{proof.id}/{key}/{i}" for i in ids}
    assert units.unmeasured(proof, ids, key) == []
    again = units.estimated_seconds(proof, ids, key)
    assert again == {i: round(first.results[i].seconds, 2) for i in ids}
    second = units.verify_on(_PendingPool(), proof, gains, load_proof=get_proof)
    assert f"estimated {sum(again.values()):.0f} s here" in second.execution
    assert [r.verdict for r in second.results.values()] == [r.verdict for r in first.results.values()]


@pytest.fixture(scope="module")
def arm3_result(tmp_path_factory):
    """`lyapcert arm arm3.toml --json out/arm.json` in a directory of its own (the URDF beside the model file)."""
    where = tmp_path_factory.mktemp("arm3-result")
    for name in ("arm3.urdf", "arm3.toml"):
        (where / name).write_bytes((ARM3 / name).read_bytes())
    done = _lyapcert("arm", "arm3.toml", "--gap", "1e-6", "--json", "out/arm.json", cwd=where)
    assert done.returncode == 0, done.stderr[-2000:]
    return where


def _no_solver(monkeypatch):
    import cvxpy

    monkeypatch.setattr(cvxpy.Problem, "solve", lambda *a, **k: (_ for _ in ()).throw(AssertionError("solved")))


def _copied(source: Path, to: Path) -> Path:
    shutil.copytree(source, to)
    return to / "out" / "arm.json"


def test_an_arm_result_rechecks_offline_from_another_directory_with_no_solver(arm3_result, tmp_path, monkeypatch):
    from lyapcert.arm_result import recheck_arm

    result = _copied(arm3_result, tmp_path / "moved")
    body = json.loads(result.read_text())
    assert body["model"]["urdf"] == "../arm3.urdf"  # relative to the result, pinned by its bytes
    assert body["urdf_sha256"] == hashlib.sha256((ARM3 / "arm3.urdf").read_bytes()).hexdigest()
    assert [s["kind"] for s in body["solves"]] == ["joint-by-joint Gram certificate"] * 2
    _no_solver(monkeypatch)
    monkeypatch.chdir(tmp_path)  # somewhere else than the result
    outcome = recheck_arm(body, result.relative_to(tmp_path))
    assert outcome.ok and outcome.rederived == ["Mm", "MM", "gamma"], outcome.failures
    assert not outcome.not_rechecked
    again = _lyapcert("recheck", str(result), cwd=ROOT)
    assert again.returncode == 0 and "3 bracket(s) re-derived offline with no solver" in again.stdout, again.stdout


def _forge_mm_lower(body, where):
    body["constants"][0]["lower"] *= 1.001


def _forge_certificate(body, where):
    certificate = body["constants"][0]["chain"]["certificate"]
    certificate["G"][0][0][0] = repr(float(certificate["G"][0][0][0]) * 1.5)


def _forge_logged_certificate(body, where):
    certificate = body["solves"][1]["certificate"]  # MM's, as the replay reads it
    certificate["P"][0][0][1] = repr(float(certificate["P"][0][0][1]) + 1e-3)


def _forge_domain(body, where):
    body["domain"][1] = body["domain"][1].replace("[-pi/2, pi/2]", "[-pi/4, pi/4]")


def _forge_limits(body, where):
    body["model"]["limits"]["shoulder"] = ["-pi/4", "pi/4"]


def _edit_urdf(body, where):
    urdf = where / "arm3.urdf"
    urdf.write_text(urdf.read_text().replace('<mass value="0.8"/>', '<mass value="0.9"/>'))


@pytest.mark.parametrize("forge, field, words", [
    (_forge_mm_lower, "constants.Mm", "lower: "),
    (_forge_certificate, "constants.Mm", "chain.certificate.G[0][0][0]: the recorded evidence is not the re-derived"),
    (_forge_logged_certificate, "constants.MM", "no certificate of that checks"),
    (_forge_domain, "domain", "where the arm gives"),
    (_forge_limits, "domain", "where the arm gives"),
    (_edit_urdf, "model.urdf", "the URDF changed since the result"),
], ids=["a raised Mm lower end", "a moved certificate entry", "a moved entry of the certificate replayed",
        "a changed domain", "changed limits", "an edited URDF"])
def test_a_forged_arm_result_fails_recheck_naming_the_field(arm3_result, tmp_path, monkeypatch, forge, field, words):
    from lyapcert.arm_result import arm_digest_of, recheck_arm

    result = _copied(arm3_result, tmp_path / "forged")
    body = json.loads(result.read_text())
    forge(body, result.parent.parent)
    body["digest"] = arm_digest_of(body)  # a forger recomputes the digest: it detects accidents only
    _no_solver(monkeypatch)
    outcome = recheck_arm(body, result)
    assert not outcome.ok
    assert any(where == field and words in reason for where, reason in outcome.failures), outcome.failures
    if forge is _edit_urdf:  # not a forgery: said as it is, and nothing re-derived
        assert len(outcome.failures) == 1 and not outcome.rederived
