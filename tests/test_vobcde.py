"""Paper 002 (VOBCDE): the model pieces, the certified constants, the scalar
conditions and the verdicts of the shipped gain sets."""

import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.core.gainfile import load_gain_file
from lyapcert.exact.hurwitz import hurwitz_verdict
from lyapcert.exact.identities import check_zero
from lyapcert.models.mechanics import PLANAR_TWO_LINK_PLANTS, planar_two_link
from lyapcert.papers.vobcde.tracking import PDOT_READINGS, ObserverGains, ObserverTracking, one_dof_model
from lyapcert.papers.vobcde.conditions import conditions, radius
from lyapcert.exact.rational_interval import RationalInterval
from lyapcert.registry import gains_dir, get_proof
from lyapcert.core.results import Verdict
from lyapcert.engine.runner import build_context, run_obligations, verify

GAINS = gains_dir()
VOBCDE = get_proof("vobcde")


def _one_dof(reading):
    return ObserverTracking(one_dof_model(), ObserverGains.diagonal_symbols(1), reading)


@pytest.mark.parametrize("reading", PDOT_READINGS)
def test_hdot_of_the_real_loop_has_a_positive_ed_squared_term(reading):
    """The quadratic form of Ḣ in the 1-DOF reduction has +μφ/m on Ed²: Ḣ > 0 at ζ = (0, 0, 0, Ed)."""
    o = _one_dof(reading)
    Hdot = sympy.expand(o.along_loop(o.Hdot_along_loop()))
    coefficient = sympy.simplify(Hdot.coeff(o.eps[0], 2).subs({s: 0 for s in list(o.e) + list(o.ed) + list(o.w)}))
    m, mu, phi = o.Mn[0, 0], o.gains.mu[0, 0], o.gains.phi[0, 0]
    assert sympy.simplify(coefficient - mu * phi / m) == 0
    assert check_zero(Hdot - o.eq46()).status == "refuted"


def test_every_reading_of_pdot_is_the_printed_law():
    """ṗ per reading, with u = Mn⁻¹KpE solved for (the 1-DOF mass m is a constant), against spec §5's table."""
    o = _one_dof("p45")
    g, E, m = o.gains, o.qd - o.q, o.Mn[0, 0]
    printed = {"p26": g.phi * (o.ad + g.Kp * E), "p26-Minv": g.phi * (o.ad + g.Kp * E / m),
               "p45": g.phi * o.ad + g.mu.inv() * g.psi * E, "p45-paren": g.phi * (o.ad + g.mu.inv() * g.psi * E)}
    for reading in PDOT_READINGS:
        loop = _one_dof(reading)
        law = loop.implicit.eliminate(loop.in_error_coordinates(loop.pdot))
        assert check_zero(law - loop.in_error_coordinates(printed[reading])).status == "proved", reading


def test_error_equations_35_36_hold_for_symbolic_one_dof_gains():
    o = _one_dof("p26")
    assert check_zero(o.inertia_rate(o.w) - o.eq35_rhs()).status == "proved"
    assert check_zero(o.inertia_rate(o.ed) - o.eq36_rhs()).status == "proved"


@settings(max_examples=60, deadline=None)
@given(st.lists(st.fractions(min_value=-50, max_value=50, max_denominator=1000), min_size=4, max_size=4),
       st.lists(st.floats(min_value=0, max_value=1), min_size=2, max_size=2))
def test_rational_intervals_enclose_the_values_of_their_formula(ends, t):
    a = RationalInterval(min(ends[0], ends[1]), max(ends[0], ends[1]))
    b = RationalInterval(min(abs(ends[2]), abs(ends[3])) + 1, max(abs(ends[2]), abs(ends[3])) + 1)
    x = float(a.lo) + t[0] * float(a.hi - a.lo)
    y = float(b.lo) + t[1] * float(b.hi - b.lo)
    for interval, value in ((a * b, x * y), (a / b, x / y), (a - b, x - y), (a ** 2, x * x), (b.sqrt(), np.sqrt(y))):
        slack = 1e-12 * max(1.0, abs(value))
        assert float(interval.lo) - slack <= value <= float(interval.hi) + slack


@settings(max_examples=40, deadline=None)
@given(st.fractions(min_value=0, max_value=10**6, max_denominator=10**6))
def test_square_root_brackets_are_rigorous_in_exact_arithmetic(x):
    root = RationalInterval.of(x).sqrt(digits=12)
    assert root.lo * root.lo <= x <= root.hi * root.hi
    assert root.hi - root.lo <= Fraction(2, 10**12)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(min_value=-9, max_value=9), min_size=9, max_size=9))
def test_routh_hurwitz_agrees_with_eigenvalues_away_from_the_axis(entries):
    A = sympy.Matrix(3, 3, entries) - 4 * sympy.eye(3)
    verdict = hurwitz_verdict(A)
    real = np.linalg.eigvals(np.array(A, dtype=float)).real.max()
    if abs(real) > 1e-6:
        assert verdict["stable"] is bool(real < 0)


def test_conditions_on_the_boundary_are_never_proved():
    """Condition 2 exactly at equality is refuted (strict >); a tiny increase of L proves it."""
    constants = {k: RationalInterval.of(v) for k, v in {"Mm": 1, "MM": 7, "Cm": Fraction(21, 5), "Vm": 10}.items()}

    def scalars(l):
        s = {k: RationalInterval.of(v) for k, v in
             {"Kvm": 10, "KvM": 10, "phiM": 10, "phimin": 10, "Kpm": 9000, "KpM": 9000, "mum": 10, "muM": 10,
              "psim": 100}.items()}
        s["Lm"] = RationalInterval.of(l)
        return s

    at_boundary = conditions(constants, scalars(20))["condition 2"]
    assert at_boundary.lo == at_boundary.hi == 0 and at_boundary.sign() == -1
    assert conditions(constants, scalars(Fraction(20) + Fraction(1, 10**9)))["condition 2"].sign() == 1
    # the paper's Sec. 4 numbers by hand: 2500 − ((9/2)(4.2·10)²/10 + 10)/1 = 1696.2
    assert conditions(constants, scalars(2500))["condition 1"].lo == Fraction(16962, 10)
    assert radius(constants, scalars(2500), "consistent")["nonempty"] is True


@pytest.fixture(scope="module")
def constants_context():
    gains = load_gain_file(GAINS / "vobcde.paper.toml", VOBCDE.schema, VOBCDE.id)
    ctx = build_context(VOBCDE, gains)
    run_obligations(ctx, {"O7", "O15"})
    return ctx


def test_inertia_bounds_enclose_a_dense_sample_and_refute_the_papers_mm(constants_context):
    ctx = constants_context
    model = planar_two_link().with_values(PLANAR_TWO_LINK_PLANTS["nominal"])
    D = sympy.lambdify(model.q[1], model.D)
    eig = np.array([np.linalg.eigvalsh(np.array(D(q2), dtype=float)) for q2 in np.linspace(0, 2 * np.pi, 2001)])
    value = ctx.result("O1").value
    assert float(value["Mm"].lo) <= eig[:, 0].min() <= float(value["Mm"].hi) + 1e-9
    assert float(value["MM"].lo) - 1e-9 <= eig[:, 1].max() <= float(value["MM"].hi)
    result = ctx.result("O1")
    assert result.verdict is Verdict.REFUTED  # Mm = 1 is not a lower bound on λmin(Mn)
    x = [Fraction(v) for v in result.witness["direction"]]
    M = np.array(D(0.0), dtype=float)
    xf = np.array([float(v) for v in x])
    assert xf @ M @ xf < 1.0 * xf @ xf  # xᵀMn(q*)x < Mm‖x‖²


def test_coriolis_and_speed_constants_bound_their_samples(constants_context):
    ctx = constants_context
    c_star = ctx.result("O5").value["C_star"]
    model = planar_two_link().with_values(PLANAR_TWO_LINK_PLANTS["nominal"])
    C = sympy.lambdify([model.q[1], *model.qdot], model.C)
    worst = max(np.linalg.norm(np.array(C(q2, np.cos(a), np.sin(a)), dtype=float), 2)
                for q2 in np.linspace(0, 2 * np.pi, 121) for a in np.linspace(0, 2 * np.pi, 121))
    assert float(c_star.lo) - 1e-3 <= worst <= float(c_star.hi)  # a 121² grid comes within 1e-3 of the sup
    speed = ctx.result("O6").value["sup_qdot_d"]
    qd = ctx.trajectory.numeric(1)(np.linspace(0, 5, 20001))
    assert np.linalg.norm(qd, axis=1).max() <= float(speed.hi)
    assert ctx.result("O6").verdict is Verdict.REFUTED  # sup ‖q̇d‖ > Vm = 10


def test_claimed_q_bounds_and_the_joint_system_43(constants_context):
    ctx = constants_context
    assert ctx.result("O15").verdict is Verdict.REFUTED  # max{MM, KpM, μM} = 9000 < λmax(Q)
    run_obligations(ctx, {"O17"})
    result = ctx.result("O17")
    assert result.verdict is Verdict.REFUTED and result.details["F_equals_phi_Edot"] is True


def _witness_hdot(ctx, reading):
    run_obligations(ctx, {f"O20-{reading}"})
    return ctx.result(f"O20-{reading}")


@pytest.mark.parametrize("reading", ["p45", "p26"])
def test_hdot_is_positive_at_a_state_inside_b(constants_context, reading):
    result = _witness_hdot(constants_context, reading)
    assert result.verdict is Verdict.REFUTED
    w = result.witness
    rbar, _ = __import__("lyapcert.papers.vobcde.theorem_checks", fromlist=["x"]).region_radius(constants_context, "paper")
    assert w["norm_y"] < float(rbar.lo)
    assert float(w["Hdot_lower_bound"]) > 0


def test_known_robot_identities_are_proved():
    proof = get_proof("vobcde-known-robot")
    gains = load_gain_file(GAINS / "vobcde-known-robot.paper.toml", proof.schema, proof.id)
    report = verify(proof, gains, only={"O8", "O9", "O10"})
    assert {i: r.verdict for i, r in report.results.items()} == {
        "O8": Verdict.PROVED, "O9": Verdict.PROVED, "O10": Verdict.PROVED}


def test_simulate_rejects_a_png_path_for_a_figure_group_proof(tmp_path):
    out = subprocess.run([sys.executable, "-m", "lyapcert.cli", "simulate", "vobcde", "--gains",
                          str(GAINS / "vobcde.paper.toml"), "--plot", str(tmp_path / "x.png")],
                         capture_output=True, text=True)
    assert out.returncode == 2 and "--plot" in out.stderr and "Traceback" not in out.stderr


def test_a_bad_variant_names_the_field(tmp_path):
    bad = tmp_path / "vobcde.bad.toml"
    bad.write_text((GAINS / "vobcde.paper.toml").read_text().replace('ic = "matched"', 'ic = "resting"'))
    out = subprocess.run([sys.executable, "-m", "lyapcert.cli", "verify", "vobcde", "--gains", str(bad)],
                         capture_output=True, text=True)
    assert out.returncode == 2 and "variants.ic" in out.stderr and "Traceback" not in out.stderr


def test_stacked_runs_agree_with_single_runs():
    from lyapcert.papers.vobcde.simulation import RunCase

    gains = load_gain_file(GAINS / "vobcde.paper.toml", VOBCDE.schema, VOBCDE.id)
    ctx = build_context(VOBCDE, gains)
    simulator = ctx.simulator.ensure()
    cases = [RunCase("n", PLANAR_TWO_LINK_PLANTS["nominal"], "p45"), RunCase("t", PLANAR_TWO_LINK_PLANTS["true"], "p26-Minv")]
    together = simulator.run(cases, 0.1)
    alone = simulator.run(cases[1:], 0.1)
    assert np.allclose(together[1].signals["q"], alone[0].signals["q"], rtol=0, atol=1e-8)


def test_known_robot_synthesis_gives_critically_damped_gains_that_reverify(tmp_path):
    """critical-damping at ω: every joint's linearisation m ë + kv ė + kp e = 0 with m up to the certified MM is
    at least critically damped and its slowest root is at most −ω/2; the set passes every obligation."""
    from fractions import Fraction

    from lyapcert.engine.runner import exit_status
    from lyapcert.engine.synthesis import synthesize
    from lyapcert.registry import get_proof

    out = tmp_path / "known.toml"
    # ω = 3: a loop fast enough to reach the integrator's error floor (about 1e-10) within O10-sim's 15 s, where
    # the window maxima wander below tolerances.sim_window_floor and are no longer asked to decrease
    report, document, evidence = synthesize(get_proof("vobcde-known-robot"), None, None, {"omega": "3"}, out)
    assert exit_status(report) == 0 and out.exists()
    kp, kv = (Fraction(str(document["gains"][k][0])) for k in ("Kp", "Kv"))
    low, high = evidence["MM"]
    assert evidence["MM_rounded"] >= Fraction(high) >= Fraction(low) > 6  # the nominal arm's sup λmax(Mn) ≈ 6.3255
    for m in (Fraction(1, 10), Fraction(1), Fraction(low), Fraction(high)):
        assert kv * kv - 4 * m * kp >= 0
        slowest = (-kv + (kv * kv - 4 * m * kp) ** 0.5) / (2 * m)
        assert slowest <= -1.5 + 1e-12


def test_roa_reports_no_level_for_h_with_a_rigorous_witness(tmp_path):
    """Paper 002's H certifies no region: `roa --proof vobcde` says so (exit 3), with H's level at the O20 witness
    as the upper end; the witness's Ḣ > 0 and H ≤ that level are re-read from its own enclosures."""
    out = tmp_path / "roa.json"
    done = subprocess.run([sys.executable, "-m", "lyapcert", "roa", "--proof", "vobcde", "--gains",
                           str(GAINS / "vobcde.paper.toml"), "--json", str(out)], capture_output=True, text=True)
    assert done.returncode == 3, done.stderr
    assert "proved:    no level" in done.stdout
    assert "also:      1-DOF joint 1: Ḣ = ζᵀS(m)ζ > 0 along an exact rational direction" in done.stdout
    import json
    body = json.loads(out.read_text())
    assert body["obligation"] == "O20-p45" and body["verdict"] == "refuted" and body["level_lower"] is None
    witness = body["witness"]
    assert float(witness["Hdot_lower_bound"]) > 0
    assert 0 < witness["H_upper_bound"] == body["level_upper"] < 1e-4
