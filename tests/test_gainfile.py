"""Gain files are validated at the edge: each error names file, field, expected and found."""

import subprocess
import sys
import textwrap

import pytest
import sympy

from lyapcert.core.errors import GainFileError
from lyapcert.core.gainfile import exact_number, load_gain_file
from lyapcert.registry import get_proof
from lyapcert.core.results import Verdict

PROOF = get_proof("rigid-position-feedback")
GOOD = """
proof = "rigid-position-feedback"
[target]
qd = ["pi/2", 0]
[gains]
Kp = [40, 40]
lambda = 1
k = 5
"""

INVALID = [
    ("wrong proof", GOOD.replace('proof = "rigid-position-feedback"', 'proof = "vobcde"'), "proof", "'rigid-position-feedback'"),
    ("unknown section", GOOD + "\n[extra]\na = 1\n", "extra", "an unknown key"),
    ("unknown field", GOOD.replace("k = 5", "k = 5\nkd = 3"), "gains.kd", "an unknown key"),
    ("missing field", GOOD.replace("k = 5", ""), "gains.k", "missing"),
    ("negative gain", GOOD.replace("lambda = 1", "lambda = -1"), "gains.lambda", "positive"),
    ("wrong shape", GOOD.replace("Kp = [40, 40]", "Kp = [[40, 0, 0], [0, 40, 0]]"), "gains.Kp", "2x2"),
    ("asymmetric", GOOD.replace("Kp = [40, 40]", "Kp = [[40, 1], [0, 40]]"), "gains.Kp", "symmetric"),
    ("not finite", GOOD.replace("lambda = 1", "lambda = nan"), "gains.lambda", "finite"),
    ("bad expression", GOOD.replace('"pi/2"', '"__import__(1)"'), "target.qd[0]", "expression"),
    ("bad verdict", GOOD + '\n[expected]\nR4 = "maybe"\n', "expected.R4", "one of"),
    ("bad obligation", GOOD + '\n[expected]\nR99 = "proved"\n', "expected.R99", "obligation id"),
    ("bad choice", GOOD + '\n[model]\nplant = "heavy"\n', "model.plant", "'nominal'"),
    ("syntax", GOOD.replace("k = 5", "k = = 5"), "(syntax)", "valid TOML"),
]


@pytest.mark.parametrize("name, text, field, expected", INVALID, ids=[row[0] for row in INVALID])
def test_invalid_gain_files_name_the_field(tmp_path, name, text, field, expected):
    path = tmp_path / "g.toml"
    path.write_text(textwrap.dedent(text))
    with pytest.raises(GainFileError) as info:
        load_gain_file(path, PROOF.schema, PROOF.id)
    message = str(info.value)
    assert str(path) in message and f"'{field}'" in message and expected in message


def test_numbers_are_read_exactly():
    assert exact_number(0.1) == sympy.Rational(1, 10)
    assert exact_number("pi/2") == sympy.pi / 2
    assert exact_number("1/3") == sympy.Rational(1, 3)
    assert exact_number(7) == 7


def test_a_valid_file_loads_with_defaults(tmp_path):
    path = tmp_path / "g.toml"
    path.write_text(GOOD)
    gains = load_gain_file(path, PROOF.schema, PROOF.id)
    assert gains["gains.Kp"] == sympy.diag(40, 40)
    assert gains["constants.epsilon"] == sympy.Rational(1, 100)
    assert gains["model.plant"] == "nominal"


def test_cli_input_error_exits_2_without_traceback_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(GOOD.replace("lambda = 1", "lambda = -1"))
    out = tmp_path / "out.json"
    result = subprocess.run([sys.executable, "-m", "lyapcert.cli", "verify", "rigid-position-feedback",
                             "--gains", str(bad), "--json", str(out)], capture_output=True, text=True)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr and "gains.lambda" in result.stderr
    assert not out.exists()


def test_synthesize_refuses_to_overwrite(tmp_path):
    target = tmp_path / "mine.toml"
    target.write_text("precious")
    result = subprocess.run([sys.executable, "-m", "lyapcert.cli", "synthesize", "rigid-position-feedback",
                             "--out", str(target)], capture_output=True, text=True)
    assert result.returncode == 2 and "--force" in result.stderr
    assert target.read_text() == "precious"


def _edited(tmp_path, proof_file, *replacements):
    """A copy of a shipped gain file with (old, new) text replacements, each of which must apply."""
    from lyapcert.registry import gains_dir

    source = (gains_dir() / proof_file).read_text(encoding="utf-8")
    for old, new in replacements:
        assert old in source
        source = source.replace(old, new)
    path = tmp_path / proof_file
    path.write_text(source, encoding="utf-8")
    return str(path)


@pytest.mark.parametrize("proof_file, old, new, field", [
    ("rigid-position-feedback.refuted.toml", "Kp = [10, 10]", "Kp = [-30, -30]", "gains.Kp"),
    ("rigid-position-feedback.refuted.toml", "Kp = [10, 10]", "Kp = [[10, 11], [11, 10]]", "gains.Kp"),
    ("vobcde-known-robot.paper.toml", "Kv = [10, 10]", "Kv = [-10, -10]", "gains.Kv"),
])
def test_a_field_that_says_positive_definite_is_held_to_it(tmp_path, proof_file, old, new, field):
    path = _edited(tmp_path, proof_file, (old, new))
    result = subprocess.run([sys.executable, "-m", "lyapcert.cli", "verify", proof_file.split(".")[0], "--gains", path],
                            capture_output=True, text=True)
    assert result.returncode == 2 and field in result.stderr and "positive definite" in result.stderr
    assert "Traceback" not in result.stderr


def test_a_premise_that_holds_only_without_its_margin_is_reported_not_an_abort(tmp_path):
    """λmin(Kp) between γ and γ + ε: R4 (no margin) proved, R5 (margin ε) refuted, R6 still a verdict."""
    from lyapcert.engine.runner import verify

    proof = get_proof("rigid-position-feedback")
    path = _edited(tmp_path, "rigid-position-feedback.refuted.toml", ("Kp = [10, 10]", "Kp = [28.06, 28.06]"))
    report = verify(proof, load_gain_file(path, proof.schema, proof.id), only={"R6"})
    verdicts = {k: report.results[k].verdict for k in ("R4", "R5", "R6")}
    assert verdicts == {"R4": Verdict.PROVED, "R5": Verdict.REFUTED, "R6": Verdict.PROVED}
    assert "refuted only at its margin" in report.results["R6"].message


def test_a_divergent_closed_loop_is_refuted_by_its_linearisation_not_left_to_a_run(tmp_path):
    from lyapcert.engine.runner import verify

    proof = get_proof("elastic-link-feedback")
    path = _edited(tmp_path, "elastic-link-feedback.refuted.toml", ('Kp = "84/5"', "Kp = 30"),
                   ('lambda = "9/10"', "lambda = 0.77"))
    result = verify(proof, load_gain_file(path, proof.schema, proof.id), only={"L14"}).results["L14"]
    assert result.verdict is Verdict.REFUTED and "unstable equilibrium" in result.message
    assert max(e[0] for e in result.witness["eigenvalues"]) == pytest.approx(223.77, abs=0.01)
