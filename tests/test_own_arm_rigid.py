"""rigid-position-feedback (paper 003, Theorem 2) for an arm of your own: the 3-joint URDF example."""

from pathlib import Path

import pytest

from own_arm_files import assert_refused_naming, lyapcert, variant

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "arm3" / "rigid-position-feedback.toml"


def _variant(tmp_path, replace: dict, example=EXAMPLE) -> Path:
    return variant(tmp_path, example, replace)


@pytest.mark.slow
def test_the_example_arm_meets_every_obligation_as_recorded():
    done = lyapcert("check", "--gains", str(EXAMPLE))
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert "0 not as expected" in done.stdout


def test_a_small_kp_is_refuted_at_a_configuration_of_the_arm(tmp_path):
    """Kp = I is below the arm's certified γ ≈ 7.44: R4 refuted, and R5 refuted at a configuration where the
    Rayleigh quotient of Kp + ∂τg/∂q, at 50 digits, is below ε."""
    path = _variant(tmp_path, {"Kp = [20, 20, 20]": "Kp = [1, 1, 1]"})
    done = lyapcert("verify", "rigid-position-feedback", "--gains", str(path), "--only", "R4,R5", "--workers", "1")
    assert done.returncode == 1, done.stdout + done.stderr
    rows = {line.split()[0]: line for line in done.stdout.splitlines() if line.startswith("R")}
    assert "refuted" in rows["R4"] and "refuted" in rows["R5"]
    assert "xᵀQx/xᵀx" in done.stdout  # R5's witness: the configuration and the quotient


@pytest.mark.parametrize("replace, field", [
    ({'qd = ["pi/4", "pi/6", 0]': 'qd = ["pi/4", 0]'}, "target.qd"),
    ({"Kp = [20, 20, 20]": "Kp = [20, 20]"}, "gains.Kp"),
    ({'tip = "forearm"': 'tip = "forearm"\nm1 = 2'}, "model.m1"),
])
def test_a_gain_file_that_does_not_fit_the_arm_is_refused_naming_the_field(tmp_path, replace, field):
    path = _variant(tmp_path, replace)
    done = lyapcert("verify", "rigid-position-feedback", "--gains", str(path), "--workers", "1")
    assert_refused_naming(done, field)
