"""`lyapcert arm` as a control engineer meets it: progress while it works, brackets kept when it is stopped, units,
the joint that leaves a bracket open, suggested gains and gain-file templates; and the gain files around it
(synthesize writes back every field, lock included)."""

import hashlib
import json
import shutil
import signal
import subprocess
import sys
import tomllib
from fractions import Fraction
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
    # Mm's and MM's inertia certificates, replayed below (arm3's γ, in two coordinates, closes by covers)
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


def test_a_stop_request_keeps_the_brackets_that_hold_marks_the_open_one_and_starts_nothing_more(monkeypatch):
    """Asked to stop while MM is being bracketed: Mm stays proved, MM keeps the inner end it has (a configuration's
    λmax, which no true MM is below), marked open with the reason, and γ is not computed."""
    from lyapcert.checks.arm_constants import arm_constants
    from lyapcert.core import interrupt
    from lyapcert.models.robot_table import arm_from_model_table

    arm = arm_from_model_table({"urdf": str(ARM3 / "arm3.urdf")}, "<test>")
    full = {c.name: c for c in arm_constants(arm, relative_gap=1e-6)}

    def progress(message):
        if message.startswith("MM = "):  # as a Ctrl-C landing there would
            monkeypatch.setattr(interrupt, "_STOP", "interrupted (Ctrl-C)")

    with interrupt.keep_what_holds():
        stopped = {c.name: c for c in arm_constants(arm, relative_gap=1e-6, progress=progress)}
    assert stopped["Mm"].status == "proved" and stopped["Mm"].lower == full["Mm"].lower
    mm = stopped["MM"]
    assert mm.status == "inconclusive" and mm.reason == "interrupted (Ctrl-C)" and mm.upper is None
    assert mm.lower <= full["MM"].upper  # the inner end holds
    assert stopped["gamma"].status == "not computed" and stopped["gamma"].lower is None
    assert stopped["gamma"].reason == "interrupted (Ctrl-C)"
    assert interrupt.stop_reason() is None  # outside keep_what_holds nothing asks to stop


def test_a_cover_asked_to_stop_returns_a_bracket_that_holds():
    """A cover stopped after a few levels bounds sup λmax by its open cells, as at the end of its budget: the
    bracket contains the full cover's, and says why it stopped."""
    from lyapcert.certify.eigen_cover import enclose_largest_eigenvalue
    from lyapcert.core import interrupt
    from lyapcert.models.robot_table import arm_from_model_table

    arm = arm_from_model_table({"urdf": str(ARM3 / "arm3.urdf")}, "<test>")
    A = arm.model.gravity_jacobian
    full = enclose_largest_eigenvalue(A, arm.domain, relative_gap=1e-6)
    levels = []

    def progress(message):
        levels.append(message)
        if len(levels) == 4:
            interrupt._STOP = "the time limit of 1 s"

    with interrupt.keep_what_holds():
        stopped = enclose_largest_eigenvalue(A, arm.domain, relative_gap=1e-6, progress=progress)
    assert stopped.status == "inconclusive" and stopped.stats.stopped_by == "the time limit of 1 s"
    assert len(levels) == 4 and stopped.stats.undecided_cells > 0
    assert stopped.attained <= full.attained <= full.upper <= stopped.upper < float("inf")


def test_a_second_signal_stops_at_once():
    import signal

    from lyapcert.core import interrupt

    with interrupt.keep_what_holds():
        interrupt._ask_to_stop(signal.SIGTERM, None)
        assert interrupt.stop_reason() == "stopped by SIGTERM"
        with pytest.raises(KeyboardInterrupt):
            interrupt._ask_to_stop(signal.SIGINT, None)
    interrupt._REQUESTED = False
    assert interrupt.stop_signal() == signal.SIGTERM


def test_a_time_limit_writes_what_holds_and_exits_3(tmp_path):
    """--time-limit shorter than building the model: nothing started, each constant 'not computed' with the
    reason, written all the same."""
    out = tmp_path / "arm.json"
    done = _lyapcert("arm", str(ARM3 / "arm3.toml"), "--time-limit", "0.01", "--json", str(out))
    assert done.returncode == 3, done.stderr[-2000:]
    assert "ended early, the time limit of 0.01 s: the brackets shown hold" in done.stdout
    body = json.loads(out.read_text())
    assert body["stopped"] == "the time limit of 0.01 s"
    assert [(c["name"], c["status"], c["lower"], c["reason"]) for c in body["constants"]] == [
        (name, "not computed", None, "the time limit of 0.01 s") for name in ("Mm", "MM", "gamma")]


@pytest.mark.parametrize("signum, status, words", [(signal.SIGTERM, 143, "stopped by SIGTERM"),
                                                  (signal.SIGINT, 130, "interrupted (Ctrl-C)")])
def test_a_signal_writes_the_brackets_found_so_far_with_progress_lines_in_the_log(tmp_path, signum, status, words):
    """As CI stops a job (SIGTERM) or a user presses Ctrl-C: stderr, not a terminal, has a line per step; the
    signal, sent once Mm is done, leaves Mm proved and γ not computed, written to --json."""
    out = tmp_path / "arm.json"
    process = subprocess.Popen([sys.executable, "-m", "lyapcert", "arm", str(ARM3 / "arm3.toml"), "--gap", "1e-6",
                                "--json", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               cwd=ROOT)
    seen = []
    try:
        for line in process.stderr:
            seen.append(line)
            if line.split("] ", 1)[-1].startswith("MM = "):
                process.send_signal(signum)
                break
        stdout, stderr = process.communicate(timeout=300)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    log = "".join(seen) + stderr
    assert process.returncode == status, log[-2000:]
    assert "Mm = inf λmin(M(q))" in log and "Mm ∈ " in log and "Traceback" not in log
    assert f"ended early, {words}: the brackets shown hold" in stdout
    constants = {c["name"]: c for c in json.loads(out.read_text())["constants"]}
    assert constants["Mm"]["status"] == "proved"
    assert constants["gamma"]["status"] == "not computed" and constants["gamma"]["reason"] == words
    assert constants["MM"]["status"] == "proved" or constants["MM"]["reason"] == words


FINGER = '''  <joint name="finger" type="prismatic">
    <parent link="forearm"/>
    <child link="finger_link"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <link name="finger_link">
    <inertial>
      <mass value="0.1"/>
      <origin xyz="0 0 0.02"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
</robot>'''


def test_an_unlocked_gripper_finger_is_named_as_what_leaves_the_inertia_brackets_open(tmp_path):
    """arm3 with a prismatic finger at its tip: the joint-by-joint certificate does not take it, the covers end on
    their budget, and the output says so by the joint's name, in mixed SI units, and how to lock it; a set-point
    template is refused naming the joint."""
    urdf = tmp_path / "finger.urdf"
    urdf.write_text((ARM3 / "arm3.urdf").read_text().replace("</robot>", FINGER))
    out = tmp_path / "arm.json"
    done = _lyapcert("arm", str(urdf), "--max-cells", "2000", "--gap", "1e-6", "--json", str(out))
    assert done.returncode == 3, done.stderr[-2000:]
    constants = {c["name"]: c for c in json.loads(out.read_text())["constants"]}
    for name in ("Mm", "MM"):
        assert constants[name]["status"] == "inconclusive"
        assert constants[name]["reason"] == ("joint 'finger' is prismatic: the joint-by-joint certificate does not "
                                             "apply, and the covers ended on the cell budget of 2000 cells per cover "
                                             "(--max-cells)")
        assert constants[name]["units"] == "SI (mixed: kg·m², kg, kg·m)"
    assert constants["gamma"]["units"] == "SI (mixed: N·m/rad, N/m, N)"
    assert "open: joint 'finger' is prismatic" in done.stdout
    assert "refuse the prismatic joint(s) finger" in done.stdout and "--lock finger=VALUE" in done.stdout
    refused = _lyapcert("arm", str(urdf), "--template", "rigid-position-feedback", "--out", str(tmp_path / "t.toml"))
    assert refused.returncode == 2 and "refuses the prismatic joint 'finger'" in refused.stderr
    assert not (tmp_path / "t.toml").exists()


def _template_verifies(tmp_path, model: Path, proof_id: str, *extra):
    """`lyapcert arm MODEL --template PROOF --out FILE`, then that file verified as written: no obligation refuted."""
    from lyapcert.core.gainfile import load_gain_file
    from lyapcert.core.results import Verdict
    from lyapcert.engine.runner import verify
    from lyapcert.registry import get_proof

    out = tmp_path / "templates" / f"{proof_id}.toml"
    done = _lyapcert("arm", str(model), *extra, "--template", proof_id, "--out", str(out))
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert f"template of {proof_id} written to {out}" in done.stdout
    proof = get_proof(proof_id)
    report = verify(proof, load_gain_file(out, proof.schema, proof.id))
    refuted = {i: r.message for i, r in report.results.items() if r.verdict is Verdict.REFUTED}
    assert not refuted, refuted
    return tomllib.loads(out.read_text()), report


@pytest.mark.slow  # about 40 s: the verify of arm3's rigid proof
def test_the_rigid_template_of_arm3_verifies_as_written(tmp_path):
    document, report = _template_verifies(tmp_path, ARM3 / "arm3.toml", "rigid-position-feedback")
    gamma = report.results["R3"].value["upper"]
    kp = Fraction(document["gains"]["Kp"][0])
    assert kp >= Fraction(3, 2) * gamma and report.results["R4"].verdict.value == "proved"
    assert (tmp_path / "templates" / document["model"]["urdf"]).resolve() == (ARM3 / "arm3.urdf").resolve()
    assert document["model"]["limits"] == {"shoulder": ["-pi/2", "pi/2"]}


def test_the_known_robot_template_of_arm3_verifies_as_written(tmp_path):
    document, report = _template_verifies(tmp_path, ARM3 / "arm3.urdf", "vobcde-known-robot")
    assert report.results["O9"].verdict.value == "proved" and report.results["O10-sim"].verdict.value == \
        "holds-numerically"
    assert len(document["trajectory"]["qd"]) == 3 and document["gains"]["Kp"] == document["gains"]["Kv"]


@pytest.mark.slow  # 70-260 s each: the elastic proofs' simulations on arm3
@pytest.mark.parametrize("proof_id", ["elastic-motor-feedback", "elastic-link-feedback"])
def test_the_elastic_templates_of_arm3_verify_as_written(tmp_path, proof_id):
    document, report = _template_verifies(tmp_path, ARM3 / "arm3.toml", proof_id)
    assert report.results["M4"].verdict.value == "proved"
    assert len(document["model"]["stiffness"]) == 3


def test_vobcde_has_no_template_and_says_why(tmp_path):
    done = _lyapcert("arm", str(ARM3 / "arm3.urdf"), "--template", "vobcde", "--out", str(tmp_path / "t.toml"))
    assert done.returncode == 2 and "O15 and O17–O20 are refuted on every arm checked" in done.stderr
    assert not (tmp_path / "t.toml").exists()


@pytest.mark.slow  # minutes: the UR5's constants, then the proof's whole verify on six joints
def test_the_ur5_known_robot_template_verifies_as_written(tmp_path, ur5_urdf):
    document, report = _template_verifies(tmp_path, ur5_urdf, "vobcde-known-robot")
    assert len(document["gains"]["Kp"]) == 6
