"""vobcde-known-robot for an arm named in the gain file: its verdicts, the structural identity behind O9, and the
refusals of bad [model], [trajectory] and [gains] tables."""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import sympy

from lyapcert.core.errors import InputError
from lyapcert.core.gainfile import parse_gain_text
from lyapcert.core.results import Verdict
from lyapcert.engine.runner import verify
from lyapcert.exact.identities import check_zero
from lyapcert.models.mechanics import generic_manipulator, with_coriolis
from lyapcert.papers.vobcde.tracking import KnownRobotTracking
from lyapcert.registry import get_proof

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "arm3" / "vobcde-known-robot.toml"
PROOF = get_proof("vobcde-known-robot")


def _v_dot(tracking):
    return tracking.lyapunov_rate() + (tracking.Edot.T * tracking.Kv * tracking.Edot)[0, 0]


def _gains(n):
    return sympy.diag(*sympy.symbols(f"kp1:{n + 1}", positive=True)), sympy.diag(*sympy.symbols(f"kv1:{n + 1}", positive=True))


@pytest.mark.parametrize("n", [2, 3, 4])
def test_the_rate_identity_holds_for_any_arm_with_christoffel_coriolis(n):
    assert check_zero(_v_dot(KnownRobotTracking(generic_manipulator(n), *_gains(n)))).status == "proved"


def test_the_rate_identity_is_refuted_for_a_coriolis_matrix_that_is_not_christoffel():
    arm = generic_manipulator(2)
    doubled = with_coriolis(arm, arm.C * 2, "2 C")
    assert check_zero(_v_dot(KnownRobotTracking(doubled, *_gains(2)))).status == "refuted"


def test_the_example_arm_meets_every_obligation_as_recorded():
    gains = parse_gain_text(EXAMPLE.read_text(), PROOF.schema, PROOF.id, str(EXAMPLE))
    report = verify(PROOF, gains)
    assert {k: r.verdict for k, r in report.results.items()} == gains.expected
    assert report.results["O9"].verdict is Verdict.PROVED
    assert report.results["O10-sim"].details["runs"]["ic rest"]["envelope"]["E"]["passes"]


def _edited(tmp_path, old, new):
    shutil.copy(EXAMPLE.parent / "arm3.urdf", tmp_path / "arm3.urdf")
    text = EXAMPLE.read_text()
    assert old in text
    path = tmp_path / "mine.toml"
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize("old, new, field", [
    ("Kp = [100, 100, 100]", "Kp = [100, 100]", "gains.Kp"),
    ("period = 4", "", "trajectory.period"),
    ('qd = ["sin(2*pi*t/4)/2", ', 'qd = [', "trajectory.qd"),
    ('"cos(2*pi*t/2)/4"]', '"__import__(1)"]', "trajectory.qd[2]"),
    ('tip = "forearm"', 'tip = "hand"', "hand"),
    ('tip = "forearm"', 'tip = "forearm"\nwheels = 4', "model.wheels"),
    ("[simulation]", '[variants]\ncoriolis = "printed"\n\n[simulation]', "variants.coriolis"),
])
def test_a_bad_own_arm_gain_file_is_refused_in_one_line(tmp_path, old, new, field):
    path = _edited(tmp_path, old, new)
    run = subprocess.run([sys.executable, "-m", "lyapcert", "verify", "vobcde-known-robot", "--gains", str(path),
                          "--json", str(tmp_path / "out.json")], capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 2, run.stdout + run.stderr
    assert field in run.stderr and len(run.stderr.strip().splitlines()) == 1 and "Traceback" not in run.stderr
    assert not (tmp_path / "out.json").exists()


def test_the_model_table_is_read_relative_to_the_gain_file(tmp_path):
    path = _edited(tmp_path, 'urdf = "arm3.urdf"', 'urdf = "missing.urdf"')
    gains = parse_gain_text(path.read_text(), PROOF.schema, PROOF.id, str(path))
    with pytest.raises(InputError, match="missing.urdf"):
        PROOF.build(gains, None)


@pytest.mark.slow  # about 100 s: the 6-joint model's compiled dynamics and two Radau runs
def test_a_six_joint_ur5_meets_the_known_robot_obligations(tmp_path, ur5_urdf):
    shutil.copy(ur5_urdf, tmp_path / "ur5_robot.urdf")
    path = tmp_path / "ur5.toml"
    path.write_text(UR5_GAINS)
    report = verify(PROOF, parse_gain_text(UR5_GAINS, PROOF.schema, PROOF.id, str(path)))
    assert {k: r.verdict.value for k, r in report.results.items()} == {
        "O8": "proved", "O9": "proved", "O10": "proved", "O10-sim": "holds-numerically"}


UR5_GAINS = """proof = "vobcde-known-robot"
name = "ur5"
[model]
urdf = "ur5_robot.urdf"
[trajectory]
qd = ["sin(2*pi*t/4)/2", "-pi/2 + sin(2*pi*t/4)/4", "pi/2 + cos(2*pi*t/2)/4", "sin(2*pi*t/4)/4",
      "cos(2*pi*t/4)/4", "sin(2*pi*t/2)/4"]
period = 4
[gains]
Kp = [400, 400, 400, 100, 100, 100]
Kv = [40, 40, 40, 20, 20, 20]
[simulation]
t_final = 8
"""


def test_an_identity_with_substituted_derivatives_is_still_decided_by_its_canonical_form():
    q, xi = sympy.symbols("q xi", real=True)
    slope = sympy.Subs(sympy.Derivative(sympy.Function("f")(xi), xi), xi, q)
    expr = slope * sympy.sin(q) ** 2 + slope * sympy.cos(q) ** 2 - slope
    assert check_zero(expr).status == "proved"
    assert check_zero(expr + slope * q).status in ("refuted", "inconclusive")  # never holds-numerically


def test_synthesis_for_your_own_arm_writes_a_file_that_finds_the_urdf_and_rechecks(tmp_path):
    out = tmp_path / "elsewhere" / "synthesized.toml"
    out.parent.mkdir()
    run = subprocess.run([sys.executable, "-m", "lyapcert", "synthesize", "vobcde-known-robot", "--base", str(EXAMPLE),
                          "--out", str(out)], capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stdout + run.stderr
    written = out.read_text()
    assert 'Kp = ["381/250", "381/250", "381/250"]' in written  # ω² · MM⁺ with MM⁺ = 0.381 ≥ sup λmax(D)
    urdf = next(line for line in written.splitlines() if line.startswith("urdf = "))
    assert (out.parent / urdf.split('"')[1]).resolve() == (EXAMPLE.parent / "arm3.urdf").resolve()
    check = subprocess.run([sys.executable, "-m", "lyapcert", "check", "--gains", str(out)], capture_output=True,
                           text=True, cwd=tmp_path)
    assert check.returncode == 0, check.stdout[-1500:] + check.stderr


def test_an_arm_is_built_once_per_table_and_urdf_bytes(tmp_path):
    """The same table and URDF give the same arm again; an edited URDF gives a new one, from the new bytes."""
    from lyapcert.models.robot_table import arm_from_model_table

    shutil.copy(EXAMPLE.parent / "arm3.urdf", tmp_path / "arm3.urdf")
    holder = str(tmp_path / "gains.toml")
    first = arm_from_model_table({"urdf": "arm3.urdf"}, holder)
    assert arm_from_model_table({"urdf": "arm3.urdf"}, holder) is first
    urdf = tmp_path / "arm3.urdf"
    text = urdf.read_text()
    heavier = re.sub(r'mass value="([0-9.]+)"', lambda m: f'mass value="{2 * float(m.group(1))}"', text)
    assert heavier != text
    urdf.write_text(heavier)
    second = arm_from_model_table({"urdf": "arm3.urdf"}, holder)
    assert second is not first and second.model.D != first.model.D
