"""Certified arm constants (Mm, MM, γ) and the `lyapcert arm` command: every bracket contains every sampled
value, closes to the requested gap, and bad model tables are refused in one line."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.certify.eigen_cover import enclose_largest_eigenvalue
from lyapcert.certify.region import Box
from lyapcert.checks.arm_constants import arm_constants
from lyapcert.core.errors import InputError
from lyapcert.models.robot_table import arm_from_model_table

ROOT = Path(__file__).resolve().parent.parent
ARM3 = ROOT / "examples" / "arm3"


def _sampled_extremes(arm, count=4000, seed=5):
    """λmin, λmax of M and ‖∂τg/∂q‖₂ at random configurations of the domain (a check, never a proof)."""
    M = sympy.lambdify(list(arm.model.q), arm.model.D, "numpy")
    G = sympy.lambdify(list(arm.model.q), arm.model.gravity_jacobian, "numpy")
    lo, hi = arm.domain.float_bounds
    points = np.random.default_rng(seed).uniform(lo, hi, (count, len(lo)))
    eig = np.array([np.linalg.eigvalsh(np.array(M(*p), float)) for p in points])
    norms = np.array([np.linalg.norm(np.array(G(*p), float), 2) for p in points])
    return eig[:, 0].min(), eig[:, -1].max(), norms.max()


def test_the_example_arms_constants_contain_every_sample_and_close_to_the_gap():
    arm = arm_from_model_table({"urdf": str(ARM3 / "arm3.urdf")}, "<test>")
    constants = {c.name: c for c in arm_constants(arm, relative_gap=1e-6)}
    assert all(c.status == "proved" and c.relative_width <= 1.01e-6 for c in constants.values())
    lowest, highest, steepest = _sampled_extremes(arm)
    assert constants["Mm"].lower <= lowest and highest <= constants["MM"].upper and steepest <= constants["gamma"].upper
    assert 0 < constants["Mm"].lower < constants["Mm"].upper < constants["MM"].lower  # M is positive definite


def test_a_known_supremum_is_bracketed_to_the_gap():
    theta = sympy.Symbol("theta", real=True)
    Q = sympy.Matrix([[2 + sympy.sin(theta), sympy.cos(theta)], [sympy.cos(theta), 2 - sympy.sin(theta)]])  # λ = 2 ± 1
    enclosure = enclose_largest_eigenvalue(Q, Box.of({theta: (0, 2 * sympy.pi)}), relative_gap=1e-9)
    assert enclosure.attained <= 3 <= enclosure.upper and enclosure.upper - enclosure.attained <= 3e-9


@settings(max_examples=12, deadline=None)
@given(masses=st.lists(st.fractions(min_value=1, max_value=5, max_denominator=10), min_size=2, max_size=2),
       lengths=st.lists(st.fractions(min_value="1/10", max_value=1, max_denominator=20), min_size=2, max_size=2),
       alpha=st.sampled_from(["0", "pi/2", "pi/3"]))
def test_brackets_of_random_two_joint_arms_contain_their_samples(masses, lengths, alpha):
    rows = [{"a": str(length), "alpha": alpha if i == 0 else "0", "d": "1/10", "mass": str(mass),
             "com": [f"-{length / 2}", 0, 0], "inertia": [f"{mass / 100}", 0, 0, f"{mass / 50}", 0, f"{mass / 50}"]}
            for i, (mass, length) in enumerate(zip(masses, lengths))]
    arm = arm_from_model_table({"dh": rows}, "<random>")
    constants = {c.name: c for c in arm_constants(arm, relative_gap=1e-4)}
    lowest, highest, steepest = _sampled_extremes(arm, count=600, seed=len(rows))
    assert constants["Mm"].lower <= lowest + 1e-12 and highest <= constants["MM"].upper + 1e-12
    assert steepest <= constants["gamma"].upper + 1e-12
    assert all(c.lower <= c.upper for c in constants.values())


def test_a_model_file_resolves_its_urdf_beside_it_and_applies_its_limits():
    import tomllib

    path = ARM3 / "arm3.toml"
    arm = arm_from_model_table(tomllib.loads(path.read_text())["model"], str(path))
    assert arm.description.dof == ("yaw", "shoulder", "elbow")
    assert (arm.domain.lower[1], arm.domain.upper[1]) == (-sympy.pi / 2, sympy.pi / 2)
    assert (arm.domain.lower[2], arm.domain.upper[2]) == (sympy.Rational(-14, 5), sympy.Rational(14, 5))


@pytest.mark.parametrize("table, expected", [
    ({"urdf": "arm3.urdf", "colour": "red"}, "model.colour: unknown field"),
    ({}, "exactly one of 'urdf'"),
    ({"urdf": "arm3.urdf", "limits": {"wrist": [0, 1]}}, "model.limits.wrist: not a moving joint"),
    ({"urdf": "arm3.urdf", "limits": {"elbow": [1, 0]}}, "expected lower < upper"),
    ({"urdf": "arm3.urdf", "gravity": [0, 0]}, "model.gravity: expected 3 numbers"),
    ({"urdf": "arm3.urdf", "lock": {"elbow": "__import__('os')"}}, "model.lock.elbow"),
    ({"urdf": "missing.urdf"}, "no such URDF file"),
    ({"dh": [], "tip": "x"}, "a DH table has none"),
])
def test_bad_model_tables_are_refused_naming_the_field(table, expected):
    with pytest.raises(InputError, match=expected) as caught:
        arm_from_model_table(table, str(ARM3 / "mine.toml"))
    assert "\n" not in str(caught.value)


def _lyapcert(*args):
    return subprocess.run([sys.executable, "-m", "lyapcert", *args], capture_output=True, text=True, cwd=ROOT)


def test_the_arm_command_prints_and_writes_the_brackets(tmp_path):
    out = tmp_path / "arm3.json"
    result = _lyapcert("arm", str(ARM3 / "arm3.toml"), "--gap", "1e-5", "--json", str(out))
    assert result.returncode == 0, result.stderr
    assert "Mm" in result.stdout and "shoulder" in result.stdout and "proved" in result.stdout
    body = json.loads(out.read_text())
    assert body["joints"] == ["yaw", "shoulder", "elbow"]
    assert {c["name"] for c in body["constants"]} == {"Mm", "MM", "gamma"}
    assert all(c["lower"] <= c["upper"] and c["relative_width"] <= 1.01e-5 for c in body["constants"])


@pytest.mark.parametrize("args, expected", [
    (["arm", "arm.txt"], "MODEL: expected a .urdf file or a .toml file"),
    (["arm", str(ARM3 / "arm3.urdf"), "--lock", "elbow"], "--lock: expected NAME=VALUE"),
    (["arm", str(ARM3 / "arm3.toml"), "--tip", "forearm"], "go with a .urdf MODEL"),
    (["arm", str(ARM3 / "arm3.urdf"), "--gap", "2"], "--gap: expected a relative gap"),
    (["arm", str(ARM3 / "arm3.urdf"), "--max-cells", "0"], "--max-cells: expected a positive number of cells"),
])
def test_bad_arm_arguments_exit_2_with_one_line_and_write_nothing(tmp_path, args, expected):
    out = tmp_path / "out.json"
    result = _lyapcert(*args, "--json", str(out))
    assert result.returncode == 2 and expected in result.stderr and "Traceback" not in result.stderr
    assert not out.exists()


def test_joints_that_turn_twice_are_covered_over_one_turn_to_the_same_brackets(tmp_path):
    """Widened to [−2π, 2π], arm3's shoulder and elbow repeat M's spectrum: the covers take one period of each,
    say so, and bracket the constants of the arm limited to [−π, π]."""
    bodies = {}
    for name, bound in (("twice", "2*pi"), ("once", "pi")):
        table = tmp_path / f"{name}.toml"
        table.write_text(f'[model]\nurdf = "{(ARM3 / "arm3.urdf").as_posix()}"\ntip = "forearm"\n[model.limits]\n'
                         f'shoulder = ["-{bound}", "{bound}"]\nelbow = ["-{bound}", "{bound}"]\n')
        out = tmp_path / f"{name}.json"
        result = _lyapcert("arm", str(table), "--gap", "1e-6", "--json", str(out))
        assert result.returncode == 0, result.stderr
        bodies[name] = {c["name"]: c for c in json.loads(out.read_text())["constants"]}
        if name == "twice":
            assert "covered over one period of q2 (2*pi), q3 (2*pi)" in result.stdout
    for constant in ("Mm", "MM", "gamma"):
        twice, once = bodies["twice"][constant], bodies["once"][constant]
        if constant == "gamma":
            assert twice["periods"] == {"q2": "2*pi", "q3": "2*pi"}
        else:  # the joint-by-joint certificate holds on the whole torus: no period to cut
            assert twice["method"] == once["method"] == "chain" and not twice["periods"]
        assert not once["periods"]
        assert max(twice["lower"], once["lower"]) <= min(twice["upper"], once["upper"])


def test_a_small_cell_budget_exits_3_with_brackets_that_still_hold(tmp_path):
    bodies, outputs = {}, {}
    for name, extra in (("small", ["--max-cells", "50"]), ("default", [])):
        out = tmp_path / f"{name}.json"
        result = _lyapcert("arm", str(ARM3 / "arm3.toml"), "--gap", "1e-6", "--json", str(out), *extra)
        assert result.returncode == (3 if name == "small" else 0), result.stderr
        bodies[name] = {c["name"]: c for c in json.loads(out.read_text())["constants"]}
        outputs[name] = result.stdout
    assert "open: the cell budget of 50 cells per cover (--max-cells)" in outputs["small"]
    for constant in ("Mm", "MM", "gamma"):
        small, full = bodies["small"][constant], bodies["default"][constant]
        # Mm and MM come from the joint-by-joint certificate, which no cell budget limits; γ from a cover
        assert small["status"] == ("proved" if constant != "gamma" else "inconclusive") and full["status"] == "proved"
        # both hold the constant, so they meet
        assert max(small["lower"], full["lower"]) <= min(small["upper"], full["upper"])
