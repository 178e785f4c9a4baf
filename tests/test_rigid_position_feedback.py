"""The rigid-position-feedback proof: verdicts both ways, witnesses, and their meaning."""

import numpy as np
import pytest
import sympy

from lyapcert.core.gainfile import load_gain_file
from lyapcert.registry import get_proof, shipped_gain_files
from lyapcert.core.results import Verdict
from lyapcert.engine.runner import exit_status, verify

PROOF = get_proof("rigid-position-feedback")


def _verify(name):
    path = next(p for p in shipped_gain_files(PROOF.id) if p.name == f"{PROOF.id}.{name}.toml")
    gains = load_gain_file(path, PROOF.schema, PROOF.id)
    return verify(PROOF, gains)


@pytest.fixture(scope="module")
def refuted():
    return _verify("refuted")


@pytest.fixture(scope="module")
def sufficient_fails():
    return _verify("sufficient-condition-fails")


def test_every_spec_obligation_is_declared_in_order():
    assert [o.id for o in PROOF.obligations] == [f"R{i}" for i in range(1, 15)]


def test_gamma_is_computed_from_the_model(refuted):
    # γ = ‖[[a+b, b], [b, b]]‖₂ with a = (m1+m2) g l1, b = m2 g l2 (nominal arm): an independent float check
    a, b = 1.2 * 9.81 * 1.0, 0.7 * 9.81 * 1.5
    gamma = np.linalg.norm(np.array([[a + b, b], [b, b]]), 2)
    value = refuted.results["R3"].value
    assert float(value["lower"]) <= gamma * (1 + 1e-12) and gamma * (1 - 1e-12) <= float(value["upper"])
    assert float(value["upper"]) - float(value["lower"]) < 1e-9


def test_refuted_set_is_refuted_with_witnesses(refuted):
    r = refuted.results
    assert exit_status(refuted) == 1
    for obligation_id in ("R4", "R5", "R7", "R13", "R14"):
        assert r[obligation_id].verdict is Verdict.REFUTED, obligation_id
    # identities hold whatever the gains
    for obligation_id in ("R1", "R2", "R8", "R9", "R10", "R11"):
        assert r[obligation_id].verdict is Verdict.PROVED, obligation_id
    assert r["R4"].margin < 0
    # R5's witness is an exact direction at a configuration, re-checkable
    witness = r["R5"].witness
    model = PROOF.build(_gains("refuted"), None)["model"]
    q = [sympy.sympify(c) for c in witness["configuration"]]
    H = (sympy.diag(10, 10) + model.gravity_jacobian).subs(dict(zip(model.q, q)))
    x = sympy.Matrix([sympy.Rational(v).limit_denominator(10**12) for v in witness["direction"]])
    assert (x.T * (H - sympy.Rational(1, 100) * sympy.eye(2)) * x)[0, 0] < 0


def _gains(name):
    path = next(p for p in shipped_gain_files(PROOF.id) if p.name == f"{PROOF.id}.{name}.toml")
    return load_gain_file(path, PROOF.schema, PROOF.id)


def test_spurious_equilibrium_is_a_real_equilibrium_and_refutes_the_conclusion(refuted):
    r13 = refuted.results["R13"]
    assert r13.refutes_conclusion
    objects = PROOF.build(_gains("refuted"), None)
    loop = objects["injection"].closed_loop
    rhs = loop.numeric_rhs()
    for equilibrium in r13.witness["equilibria"]:
        state = np.array(equilibrium["state"])
        assert np.linalg.norm(state) > 0.5
        assert np.linalg.norm(rhs(0.0, state)) < 1e-9
    summary = refuted.summary()
    assert "R13" in summary["conclusion_refuted_by"] and "R4" in summary["hypotheses_not_met"]
    assert "R12" in summary["refuted_as_consequences"]


def test_failing_only_the_sufficient_condition_is_reported_apart(sufficient_fails):
    r = sufficient_fails.results
    assert r["R4"].verdict is Verdict.REFUTED
    assert r["R5"].verdict is Verdict.PROVED and r["R5"].margin > 0
    assert r["R13"].verdict is Verdict.PROVED and r["R7"].verdict is Verdict.PROVED
    assert r["R14"].verdict is Verdict.HOLDS_NUMERICALLY
    assert sufficient_fails.summary()["conclusion_refuted_by"] == []


def test_shipped_expectations_match(refuted, sufficient_fails):
    assert refuted.expectation_mismatches() == []
    assert sufficient_fails.expectation_mismatches() == []


@pytest.mark.slow
@pytest.mark.parametrize("name", ["generic-true-plant", "synthesized"])
def test_proved_sets_are_proved(name):
    report = _verify(name)
    assert exit_status(report) == 0
    for obligation in PROOF.obligations:
        expected = Verdict.HOLDS_NUMERICALLY if obligation.id == "R14" else Verdict.PROVED
        assert report.results[obligation.id].verdict is expected, obligation.id
    assert report.expectation_mismatches() == []


def test_a_wrong_expectation_is_reported_as_a_mismatch(refuted):
    saved = dict(refuted.gains.expected)
    try:
        refuted.gains.expected["R4"] = Verdict.PROVED
        assert ("R4", "proved", "refuted") in refuted.expectation_mismatches()
    finally:
        refuted.gains.expected.clear()
        refuted.gains.expected.update(saved)


def test_the_exact_condition_objectives_find_smaller_gains_than_the_sufficient_one(tmp_path):
    """min-gain-exact and min-trace-exact impose R5 alone: their Kp is smaller (λmax, trace) than what R4 forces,
    R4 is recorded as not met, and every other obligation still holds."""
    from lyapcert.engine.synthesis import synthesize
    from lyapcert.registry import get_proof

    proof = get_proof("rigid-position-feedback")
    found = {}
    for objective in ("min-gain", "min-gain-exact", "min-trace", "min-trace-exact"):
        report, document, _ = synthesize(proof, None, objective, {}, tmp_path / f"{objective}.toml")
        Kp = np.array([[float(sympy.Rational(str(v))) for v in row] for row in document["gains"]["Kp"]])
        found[objective] = (np.linalg.eigvalsh(Kp), report)
    assert found["min-gain-exact"][0][-1] < found["min-gain"][0][-1] - 1
    assert found["min-trace-exact"][0].sum() < found["min-trace"][0].sum() - 1
    for objective in ("min-gain-exact", "min-trace-exact"):
        report = found[objective][1]
        assert report.results["R4"].verdict.value == "refuted"
        assert all(report.meets_requirement(i) for i in report.results if i != "R4")
        assert found[objective][0][0] < float(report.results["R3"].value["lower"])  # λmin(Kp) < γ: R4 cannot hold


def test_the_runs_carry_vdot_and_torque_and_the_figure_marks_the_spurious_equilibria(tmp_path):
    """V̇ along each run is the loop's own derivative of V: it matches the slope of the sampled V. The torque is
    the applied τ = u + τg(qd); the figure of the refuted set draws both certified spurious equilibria."""
    import importlib

    from lyapcert.engine.confirmation import run_plan
    from lyapcert.engine.runner import build_context, run_obligations

    proof = get_proof("rigid-position-feedback")
    path = next(p for p in shipped_gain_files(proof.id) if p.stem.endswith(".refuted"))
    ctx = build_context(proof, load_gain_file(path, proof.schema, proof.id))
    run_obligations(ctx, {"R13"})
    plan = importlib.import_module("lyapcert.proofs.rigid_position_feedback")._plan(ctx)
    assert len(plan.equilibria) == 2
    outcome = run_plan(plan, ctx.tolerances)
    for _, trajectory in outcome["trajectories"]:
        vdot, torque = trajectory.extras["Vdot"], trajectory.extras["torque"]
        assert torque.shape == (trajectory.t.size, 2) and np.all(np.isfinite(torque))
        slope = np.gradient(trajectory.V, trajectory.t)
        assert np.max(np.abs(slope[5:-5] - vdot[5:-5])) < 0.05 * np.max(np.abs(vdot)) + 1e-9
        assert np.max(vdot) <= 1e-9  # V̇ = −k‖y − σ‖² ≤ 0 (R11) along every run
    report = proof.simulation.report(ctx)  # runs R7 too: its witness is marked on the slice of V
    figure = report["plot"](tmp_path / "runs.png", "refuted")[0]
    assert figure.stat().st_size > 50_000
    plan = importlib.import_module("lyapcert.proofs.rigid_position_feedback")._plan(ctx)
    marks = dict(plan.slice.marks)
    witness = marks["R7 witness: V^σ < 0"]
    value = plan.slice.value.subs(dict(zip(plan.slice.coordinates, witness)))
    assert float(value) < 0 and len(marks) == 4  # target, witness, two equilibria


def _paper_loop(kp=(40, 20)):
    from lyapcert.models.mechanics import PLANAR_TWO_LINK_PLANTS, planar_two_link
    from lyapcert.papers.passivity.rigid import setpoint_objects

    objects = setpoint_objects(planar_two_link(), PLANAR_TWO_LINK_PLANTS["nominal"],
                               [sympy.pi / 2, 0], sympy.diag(*kp), sympy.Rational(1, 2), 3)
    return objects["injection"], objects["setpoint"]


def test_the_mass_matrix_loop_agrees_with_a_numeric_solve_of_the_plant_at_random_states():
    """V̇^σ = wᵀF (the momentum form, no D⁻¹) equals ∇V^σ · M⁻¹F computed by a numeric solve, and the numeric
    Jacobian equals central differences of the numeric right-hand side, at seeded random states."""
    injection, _ = _paper_loop()
    loop = injection.closed_loop
    states = list(loop.states)
    vdot = sympy.lambdify(states, loop.derivative(injection.lyapunov), modules="numpy")
    grad = sympy.lambdify(states, [sympy.diff(injection.lyapunov, s) for s in states], modules="numpy")
    f, J = loop.numeric_rhs(), loop.numeric_jacobian()
    rng = np.random.default_rng(20261222)
    for x in rng.uniform(-2, 2, size=(20, len(states))):
        assert vdot(*x) == pytest.approx(float(np.dot(grad(*x), f(0.0, x))), rel=1e-10, abs=1e-10)
        h = 1e-6
        differences = np.column_stack([(f(0.0, x + h * e) - f(0.0, x - h * e)) / (2 * h) for e in np.eye(len(x))])
        assert np.allclose(J(0.0, x), differences, rtol=1e-6, atol=1e-6)
    exact = np.array(loop.jacobian_at(dict(zip(states, [0] * len(states)))).evalf(30).tolist(), dtype=float)
    assert np.allclose(exact, J(0.0, np.zeros(len(states))), rtol=1e-12, atol=1e-12)


def test_a_momentum_form_that_does_not_hold_is_refused():
    from lyapcert.core.errors import ModelError

    injection, setpoint = _paper_loop()
    loop = injection.closed_loop
    wrong = sympy.Matrix([[sympy.diff(injection.lyapunov, s) for s in loop.states]])  # ∇V itself: ignores D
    with pytest.raises(ModelError, match="momentum form"):
        loop.derivative(injection.lyapunov, wrong)
    with pytest.raises(ModelError, match="no momentum form"):
        loop.derivative(setpoint.storage)  # none declared for V_SF on the closed loop
    with pytest.raises(ModelError, match="inertial rows"):
        plant = setpoint.mass_form_plant
        type(plant)(plant.states, plant.inputs, plant.mass, plant.drift, plant.input_matrix, setpoint.x2,
                    plant.unit_rows).output_rate(setpoint.u)  # an output of velocities: ẏ would need D⁻¹
