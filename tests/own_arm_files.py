"""The example arm's gain files as the own-arm tests edit them, and the CLI run on them."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ARM3 = ROOT / "examples" / "arm3"


def lyapcert(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "lyapcert", *args], capture_output=True, text=True, cwd=cwd)


def variant(tmp_path, example: Path, replace: dict) -> Path:
    """A copy of ``example`` (without its [expected] table) with each text of ``replace`` replaced, beside a copy of
    the arm's URDF."""
    text = example.read_text().split("[expected]")[0]
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    (tmp_path / "arm3.urdf").write_text((ARM3 / "arm3.urdf").read_text())
    path = tmp_path / "mine.toml"
    path.write_text(text)
    return path


def assert_refused_naming(done, field: str) -> None:
    """Exit 2 with one line on stderr that names ``field``, and no traceback."""
    assert done.returncode == 2, done.stdout + done.stderr
    assert field in done.stderr and "Traceback" not in done.stderr and len(done.stderr.strip().splitlines()) == 1
