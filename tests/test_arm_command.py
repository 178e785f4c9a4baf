"""`lyapcert arm` as a control engineer meets it: progress while it works, brackets kept when it is stopped, units,
the joint that leaves a bracket open, suggested gains and gain-file templates; and the gain files around it
(synthesize writes back every field, lock included)."""

import subprocess
import sys
import tomllib
from pathlib import Path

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
