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
