"""elastic-motor-feedback and elastic-link-feedback (paper 003, Theorems 2 and 3 for elastic joints) for an arm of
your own: the 3-joint URDF example with a spring and a motor at every joint."""

import json
from pathlib import Path

import pytest

from own_arm_files import assert_refused_naming, lyapcert, variant

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "arm3" / "elastic-motor-feedback.toml"
LINK_EXAMPLE = ROOT / "examples" / "arm3" / "elastic-link-feedback.toml"


def _variant(tmp_path, replace: dict, example=EXAMPLE) -> Path:
    return variant(tmp_path, example, replace)


def _verdicts(tmp_path, path, only, proof="elastic-motor-feedback"):
    out = tmp_path / "result.json"
    done = lyapcert("verify", proof, "--gains", str(path), "--only", only, "--workers", "1",
                     "--quiet", "--json", str(out))
    assert done.returncode in (0, 1), done.stdout + done.stderr
    return {o["id"]: o for o in json.loads(out.read_text())["obligations"]}


@pytest.mark.slow
@pytest.mark.parametrize("example", [EXAMPLE, LINK_EXAMPLE], ids=["motor", "link"])
def test_the_example_arm_meets_every_obligation_as_recorded(example):
    done = lyapcert("check", "--gains", str(example))
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert "0 not as expected" in done.stdout


def test_the_covers_and_the_reduced_root_problem_prove_the_example(tmp_path):
    found = _verdicts(tmp_path, EXAMPLE, "M2-global,M3-global,M4,M11")
    assert {k: found[k]["verdict"] for k in ("M2-global", "M3-global", "M4", "M11")} == dict.fromkeys(
        ("M2-global", "M3-global", "M4", "M11"), "proved")
    # inf λmin(K + ∂τg/∂q) = 20 − sup λmax(−∂τg/∂q): the arm's γ is about 7.44, so about 12.56
    assert 12.5 < found["M2-global"]["margin"]["float"] < 12.6


def test_springs_softer_than_gravity_are_refuted_at_a_configuration(tmp_path):
    """K = 5 per joint is below the arm's gravity stiffness (γ ≈ 7.44): condition (i) fails somewhere, with the
    configuration, and H_SF ⪰ εI fails with a configuration and a direction."""
    path = _variant(tmp_path, {"stiffness = [20, 20, 20]": "stiffness = [5, 5, 5]"})
    found = _verdicts(tmp_path, path, "M2-global,M3-global,M4")
    assert found["M2-global"]["verdict"] == "refuted" and found["M2-global"]["witness"]["configuration"]
    assert found["M4"]["verdict"] == "refuted" and found["M4"]["witness"]["direction"]
    assert found["M3-global"]["verdict"] == "inconclusive"  # (ii) needs (K + ∂τg/∂q)⁻¹, and (i) failed


def test_a_small_kp_is_refuted_through_the_schur_complement(tmp_path):
    """Kp = 1/10: with K = 20 and K + ∂τg/∂q ≈ 12.6 at worst, Kp + K − K²/(K + ∂τg/∂q) < 0 there: (ii) is refuted at
    a configuration while (i) holds."""
    path = _variant(tmp_path, {"Kp = [20, 20, 20]": 'Kp = ["1/10", "1/10", "1/10"]'})
    found = _verdicts(tmp_path, path, "M2-global,M3-global,M4")
    assert found["M2-global"]["verdict"] == "proved"
    assert found["M3-global"]["verdict"] == "refuted" and found["M3-global"]["witness"]["configuration"]
    assert found["M4"]["verdict"] == "refuted"


@pytest.mark.parametrize("replace, field", [
    ({'qd = ["pi/4", "pi/6", 0]': 'qd = ["pi/4", 0]'}, "target.qd"),
    ({"Kp = [20, 20, 20]": "Kp = [20, 20]"}, "gains.Kp"),
    ({"stiffness = [20, 20, 20]": "stiffness = [20, 20]"}, "model.stiffness"),
    ({'motor_inertia = ["1/20", "1/20", "1/20"]': ""}, "model.motor_inertia"),
    ({'tip = "forearm"': 'tip = "forearm"\nmgl = 2'}, "model.mgl"),
    ({"stiffness = [20, 20, 20]": "stiffness = [20, -1, 20]"}, "model.stiffness[1]"),
])
def test_a_gain_file_that_does_not_fit_the_arm_is_refused_naming_the_field(tmp_path, replace, field):
    path = _variant(tmp_path, replace)
    done = lyapcert("verify", "elastic-motor-feedback", "--gains", str(path), "--workers", "1")
    assert_refused_naming(done, field)


def test_link_feedback_lambda_beyond_its_admissible_interval_is_refuted_with_a_direction(tmp_path):
    """L8 for your arm: P_m = blockdiag(K − λ(K + Kp), (1 − λ)D2) ⪰ εI needs λ < K/(K + Kp) = 5/7 per joint; λ = 4/5
    gives an exact direction with dᵀP_m d ≤ 0, and V^e < 0 at the state built from it (L10)."""
    path = _variant(tmp_path, {'lambda = "1/5"': 'lambda = "4/5"'}, LINK_EXAMPLE)
    found = _verdicts(tmp_path, path, "L8,L10", proof="elastic-link-feedback")
    assert found["L8"]["verdict"] == "refuted" and any(found["L8"]["witness"]["direction"])
    assert found["L8"]["value"]["admissible_lambda"][1]["exact"] == "5/7"
    assert found["L10"]["verdict"] == "refuted"


def test_link_feedback_for_the_arm_rests_its_rates_on_the_arm_structure(tmp_path):
    found = _verdicts(tmp_path, LINK_EXAMPLE, "L1,L3,L5", proof="elastic-link-feedback")
    assert [found[k]["verdict"] for k in ("L1", "L3", "L5")] == ["proved"] * 3
    assert "L1 proves your arm's model has that structure" in found["L3"]["message"]


@pytest.mark.parametrize("replace, field", [
    ({"Kd = [5, 5, 5]": "Kd = [5, 5]"}, "gains.Kd"),
    ({"Kp = [20, 20, 20]": "Kp = [[20, 1, 0], [1, 20, 0], [0, 0, 20]]"}, "gains.Kp"),
])
def test_a_link_feedback_gain_file_that_does_not_fit_is_refused_naming_the_field(tmp_path, replace, field):
    path = _variant(tmp_path, replace, LINK_EXAMPLE)
    done = lyapcert("verify", "elastic-link-feedback", "--gains", str(path), "--workers", "1")
    assert_refused_naming(done, field)
