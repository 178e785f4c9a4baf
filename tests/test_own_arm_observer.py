"""vobcde (paper 002's observer theorem) for an arm named in the gain file: the recorded verdicts of the example arm,
its constants against independent samples and `lyapcert arm`, and the refusals of bad input."""

import numpy as np
import pytest
import sympy

from lyapcert.checks.arm_constants import arm_constants
from lyapcert.core.gainfile import parse_gain_text
from lyapcert.core.results import Verdict
from lyapcert.engine.runner import verify
from lyapcert.models.robot_table import arm_from_model_table
from lyapcert.papers.vobcde.arm_constants import christoffel_entries
from lyapcert.registry import get_proof

from own_arm_files import ARM3, assert_refused_naming, lyapcert, variant

EXAMPLE = ARM3 / "vobcde.toml"
PROOF = get_proof("vobcde")


@pytest.mark.slow
def test_the_example_arm_meets_every_obligation_as_recorded():
    """One verification (about 100 s), read three ways: the recorded verdicts, the inertia bounds against `lyapcert
    arm`, the Coriolis constants against samples."""
    gains = parse_gain_text(EXAMPLE.read_text(), PROOF.schema, PROOF.id, str(EXAMPLE))
    done = verify(PROOF, gains)
    assert {k: r.verdict for k, r in done.results.items()} == gains.expected
    # the findings that do not depend on the gains' luck: the paper's proof steps fail on this arm too
    for oid in ("O17", "O18-p45", "O19-p45", "O20-p45"):
        assert done.results[oid].verdict is Verdict.REFUTED and done.results[oid].witness
    assert done.results["O20-p45"].details["level_upper"] > 0
    for oid in ("O2-printed", "O3-printed", "O4-christoffel", "O4-printed"):
        assert "does not apply" in done.results[oid].message
    _inertia_bounds_are_the_arm_commands(done)
    _coriolis_constants_bound_their_samples(done)


def _inertia_bounds_are_the_arm_commands(done):
    arm = arm_from_model_table({"urdf": "arm3.urdf", "tip": "forearm"}, str(EXAMPLE))
    brackets = {b.name: b for b in arm_constants(arm)}
    inertia = done.results["O1"].value
    assert float(inertia["Mm"].lo) == pytest.approx(brackets["Mm"].lower, rel=1e-12)
    assert float(inertia["MM"].hi) == pytest.approx(brackets["MM"].upper, rel=1e-12)
    assert inertia["inf_norm"].lo >= inertia["Mm"].lo and inertia["inf_norm"].hi <= inertia["MM"].hi


def _coriolis_constants_bound_their_samples(done):
    """sup|c_ijk| and C* = sup ‖Cn(q, x)‖₂ over ‖x‖ = 1 against 2000 seeded samples of the arm's domain."""
    value = done.results["O5"].value
    arm = arm_from_model_table({"urdf": "arm3.urdf", "tip": "forearm"}, str(EXAMPLE))
    model, n = arm.model, arm.model.n
    symbols = christoffel_entries(model)
    c = sympy.lambdify(list(model.q), [symbols.get((i, j, k), 0) for i in range(n) for j in range(n) for k in range(n)],
                       modules="numpy")
    coriolis = sympy.lambdify(list(model.q) + list(model.qdot), model.C.tolist(), modules="numpy")  # the model's own
    lo, hi = arm.domain.float_bounds
    rng = np.random.default_rng(7)
    sup_c, sup_norm = 0.0, 0.0
    for _ in range(2000):
        q = lo + rng.random(n) * (hi - lo)
        tensor = np.broadcast_to(np.array(c(*q), dtype=float), (n**3,)).reshape(n, n, n)  # [i, j, k]
        x = rng.normal(size=n)
        x /= np.linalg.norm(x)
        C = np.array(coriolis(*q, *x), dtype=float)  # Cn(q, x), from the model rather than from the symbols
        sup_c = max(sup_c, float(np.abs(tensor).max()))
        sup_norm = max(sup_norm, float(np.linalg.norm(C, 2)))
    assert sup_c <= float(value["sup_cijk"].hi) * (1 + 1e-12)
    assert sup_norm <= float(value["C_star"].hi) * (1 + 1e-12)
    assert float(value["C_star"].lo) <= float(value["C_star"].hi)
    assert float(value["n2_sup_cijk"].hi) == pytest.approx(n * n * float(value["sup_cijk"].hi), rel=1e-12)


@pytest.mark.parametrize("old, new, field", [
    ("Kp = [50, 50, 50]", "Kp = [50, 50]", "gains.Kp"),
    ("[simulation]", "[variants]\ncoriolis = \"printed\"\n\n[simulation]", "variants.coriolis"),
    ('qd = ["sin(2*pi*t/4)/2", "pi/4 + sin(2*pi*t/4)/4", "cos(2*pi*t/2)/4"]\n', "", "trajectory.qd"),
    ("t_final = 4", "t_final = 4\nc1 = [0.1, 0.1]", "simulation.c1"),
], ids=["gains of the wrong size", "the printed Coriolis matrix", "no trajectory", "friction of the wrong length"])
def test_bad_input_for_an_arm_of_your_own_is_refused_naming_the_field(tmp_path, old, new, field):
    path = variant(tmp_path, EXAMPLE, {old: new})
    assert_refused_naming(lyapcert("verify", "vobcde", "--gains", str(path)), field)
