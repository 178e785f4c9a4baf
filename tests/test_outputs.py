"""Unusable output paths are refused before any work, with exit 2 and one line; nothing is written."""

import subprocess
import sys

import pytest

from lyapcert.registry import gains_dir

GAINS = str(gains_dir() / "rigid-position-feedback.refuted.toml")


def lyapcert(*args):
    return subprocess.run([sys.executable, "-m", "lyapcert.cli", *args], capture_output=True, text=True)


@pytest.mark.parametrize("make_args", [
    lambda d: ("verify", "rigid-position-feedback", "--gains", GAINS, "--json", str(d / "plain" / "x.json")),
    lambda d: ("verify", "rigid-position-feedback", "--gains", GAINS, "--json", "/proc/lyapcert-x.json"),
    lambda d: ("verify", "rigid-position-feedback", "--gains", GAINS, "--json", "/dev/full"),
    lambda d: ("verify", "rigid-position-feedback", "--gains", GAINS, "--json", str(d)),
    lambda d: ("synthesize", "rigid-position-feedback", "--out", str(d / "plain" / "x.toml")),
    lambda d: ("simulate", "rigid-position-feedback", "--gains", GAINS, "--json", str(d / "plain" / "r.json")),
    lambda d: ("check", "--proof", "ecf-transform", "--junit", str(d)),
    lambda d: ("check", "--proof", "ecf-transform", "--json", str(d / "plain")),
    lambda d: ("bound", "x", "--var", "x=0:1", "--below", "2", "--json", str(d / "plain" / "b.json")),
])
def test_an_unusable_output_path_is_an_input_error_before_any_work(tmp_path, make_args):
    (tmp_path / "plain").write_text("a plain file, not a directory\n")
    result = lyapcert(*make_args(tmp_path))
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert "start" not in result.stderr  # refused before the first gain set began
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plain"]
