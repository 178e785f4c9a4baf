"""Paper 000 (estimated contact force): the reduction, the observer LMIs, the
loop, the δ chain and the verdicts of the shipped gain sets, both ways."""

from fractions import Fraction

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.papers.ecf.example import S, EcfGains, example_reduction, printed_reduced
from lyapcert.papers.ecf.observer import loop_coefficients, solve_loop
from lyapcert.papers.ecf.compiled import FROZEN_FAR, FROZEN_NOT_UNIQUE
from lyapcert.papers.ecf.example import ObserverReading
from lyapcert.papers.ecf.simulation import (
    FIELD_AGREEMENT, REFERENCE_CODES, REFERENCES, EcfController, numpy_field, reading_field, simulate_dae, simulate_reduced,
)
from lyapcert.core.gainfile import load_gain_file
from lyapcert.certify.observer_lmi import observer_certificate, pointwise_hurwitz
from lyapcert.exact.rational import verify_infeasibility_certificate
from lyapcert.registry import gains_dir, get_proof
from lyapcert.core.results import Verdict
from lyapcert.engine.runner import verify

R = sympy.Rational
PAPER = EcfGains(-7, R(11, 2), R(1, 20), R(3, 20), 7, 12, 1)


def _report(proof_id, name, only=None):
    proof = get_proof(proof_id)
    gains = load_gain_file(gains_dir() / f"{proof_id}.{name}.toml", proof.schema, proof.id)
    return verify(proof, gains, only=only)


def test_only_the_swapped_constraint_with_configuration_inertia_reproduces_43_44():
    printed = printed_reduced()
    red = example_reduction("swap", "pos")
    sol = red.solved()
    assert sympy.simplify(sol["x2ddot"][0] - printed["x2ddot"][0]) == 0
    assert sympy.simplify(sol["lambda"][0] - printed["lambda"][0]) == 0
    assert red.reduced_inertia[0] == 100
    neg = example_reduction("swap-neg", "pos").solved()
    assert sympy.simplify(neg["lambda"][0] - printed["lambda"][0]) != 0  # λ's sign flips
    assert sympy.simplify(example_reduction("ocr", "pos").reduced_inertia[0] - 100) != 0


@pytest.mark.parametrize("reading", [ObserverReading(), ObserverReading(u2_cubic="printed")], ids=["matched", "printed"])
def test_the_compiled_field_is_the_numpy_evaluation_of_the_controller(reading):
    """At seeded states (with members at events among them), for every reference, with and without the lag:
    the same derivative (to the agreement a run asks before it starts) and the same members stopped."""
    field = reading_field(reading)
    rng = np.random.default_rng(20261217)
    stopped = {FROZEN_NOT_UNIQUE: 0, FROZEN_FAR: 0}
    for lag in (None, 0.01):
        controller = EcfController(PAPER, reading, lag)
        width = 5 if lag else 4
        for reference in REFERENCE_CODES:
            for _ in range(40):
                t, n = float(rng.uniform(0, 40)), 6
                centre = np.array([t, 1.0, t, 1.0, 3.0][:width])[:, None]
                y = (centre + rng.normal(size=(width, n)) * rng.choice([0.5, 5.0, 3e4], size=(1, n))).ravel()
                frozen, kind, when = np.zeros(n, bool), np.zeros(n, np.int64), np.zeros(n)
                p = controller.field_parameters(10.0, 1e-3, 1e4)
                out = field(t, y, n, p, REFERENCE_CODES.index(reference), lag is not None, frozen, kind, when)
                D, event = numpy_field(controller, t, y, n, REFERENCES[reference][0], 10.0, 1e-3, 1e4)
                assert np.array_equal(frozen, event)
                assert np.all(out.reshape(width, n)[:, frozen] == 0) and np.all(when[frozen] == t)
                live = ~event
                scale = np.maximum(1.0, np.abs(D[:, live]))
                assert np.all(np.abs(out.reshape(width, n)[:, live] - D[:, live]) <= FIELD_AGREEMENT * scale)
                for code in stopped:
                    stopped[code] += int(np.sum(kind == code))
    assert all(count > 0 for count in stopped.values())  # both kinds of event were exercised


def test_dae_and_reduced_runs_agree_and_stay_on_the_constraint():
    controller = EcfController(PAPER)
    settings_ = {"t_final": 2.0, "samples": 401}
    run = simulate_reduced(controller, [1, 1, 0.5, 0.5], settings=settings_)
    dae = simulate_dae(controller, example_reduction("swap", "pos"), [1, 1, 0.5, 0.5], settings=settings_)
    assert np.max(np.abs(dae.states["x2"] - run.states["x2"][:, 0])) < 1e-8
    assert np.max(np.abs(dae.signals["lam"] - run.signals["lam"][:, 0])) < 1e-6
    assert np.max(np.abs(dae.signals["constraint"])) < 1e-10


@settings(max_examples=60, deadline=None)
@given(st.floats(-50, 50), st.floats(0.5, 5), st.floats(-0.49, 0.49))
def test_loop_root_is_unique_and_solves_the_equation_when_kappa_below_one(r, a, kappa):
    beta = kappa * a
    roots = solve_loop(a, beta, r)
    assert len(roots) == 1
    u = roots[0]
    assert abs(a * u - beta * abs(u) - r) <= 1e-9 * max(1.0, abs(r))


def test_loop_parameter_is_eight_gf_h_xhat_s_over_one_plus_gf():
    loop = loop_coefficients(PAPER)
    assert sympy.simplify(loop.kappa - 8 * PAPER.Gf * PAPER.H * S.xh * S.s / (1 + PAPER.Gf)) == 0


def test_paper_observer_matrix_is_not_hurwitz_at_rest_and_lmi_is_certified_infeasible():
    A = sympy.Matrix([[-11, -12], [15, 14]])  # condition (2)'s A at ẋ2 = 0 for the paper's gains (O14 derives it)
    w = sympy.Symbol("w", nonnegative=True)
    assert pointwise_hurwitz(A + sympy.Matrix([[-R(3, 100), 0], [0, 0]]) * w, w)["holds"] is False
    cert = observer_certificate([("w = 0", A)])
    assert not cert.feasible
    farkas = [c for c in cert.certificates if c["type"] == "lmi-infeasibility"]
    assert farkas and verify_infeasibility_certificate(farkas[0])


@pytest.mark.parametrize("name,expected", [
    ("paper", {"O14-structured": Verdict.REFUTED, "O14-free": Verdict.REFUTED, "O15": Verdict.REFUTED,
               "O12": Verdict.REFUTED}),
    ("suggested-1-4", {"O14-free": Verdict.PROVED, "O15": Verdict.PROVED, "O16": Verdict.PROVED,
                       "O17": Verdict.PROVED, "O12": Verdict.REFUTED}),
])
def test_observer_sets_are_told_apart(name, expected):
    report = _report("ecf-observer", name, set(expected))
    for oid, verdict in expected.items():
        assert report.results[oid].verdict is verdict, oid
    witness = report.results.get("O15").witness
    if name == "paper":
        assert witness["charpoly"] == ["1", "-3", "26"]  # eigenvalues 1.5 ± 4.87i: unstable


def test_transform_sets_refute_and_prove_positive_inertia_along_the_reference():
    assert _report("ecf-transform", "paper", {"O5-M"}).results["O5-M"].verdict is Verdict.REFUTED
    assert _report("ecf-transform", "bounded-reference", {"O5-M"}).results["O5-M"].verdict is Verdict.PROVED


def test_separation_chain_certifies_a_positive_delta_for_setting_b():
    report = _report("ecf-separation", "suggested-b", {"O29", "O31-cascade", "O31"})
    delta = report.results["O29"].value["delta"]
    assert report.results["O29"].verdict is Verdict.PROVED and Fraction(delta) > 0
    assert report.results["O31-cascade"].verdict is Verdict.PROVED
    assert report.results["O31"].verdict is Verdict.REFUTED  # V̇1 > 0 near e1 = 0: only an annulus


def test_condition_1_violated_set_is_refuted():
    report = _report("ecf-separation", "condition-1-violated", {"O20"})
    assert report.results["O20"].verdict is Verdict.REFUTED
    assert "Gd > 0" in report.results["O20"].witness["violated"]


def test_observer_synthesis_writes_a_reverified_set(tmp_path):
    from lyapcert.engine.synthesis import synthesize

    out = tmp_path / "ecf-observer.synth.toml"
    report, document, evidence = synthesize(get_proof("ecf-observer"), None, None, {"budget": 2}, out)
    assert out.exists() and evidence["alpha"] > 0
    for oid in ("O14-free", "O15", "O16", "O17"):
        assert report.results[oid].verdict is Verdict.PROVED, oid
    assert document["expected"]["O12"] == "refuted"  # Assumption 1(2) fails for every gain


def test_simulate_writes_the_paper_figures(tmp_path):
    import subprocess
    import sys

    completed = subprocess.run([sys.executable, "-c", "import sys; from lyapcert.cli import main; sys.exit(main())", "simulate", "ecf-separation", "--gains",
                                str(gains_dir() / "ecf-separation.suggested-b.toml"), "--plot", str(tmp_path)],
                               capture_output=True, text=True, timeout=600)
    assert completed.returncode == 0, completed.stderr
    names = {p.name for p in tmp_path.iterdir()}
    assert {"fig1_displacement.png", "fig2_velocity.png", "fig3_contact_force.png",
            "observer_error_and_V.png"} <= names
    assert "DAE swap/pos" in completed.stdout
