"""What a simulation claim may conclude from its runs: a run refutes nothing by itself. A claim is refuted only by a
witness checked independently of the runs (the target's linearisation unstable exactly, an equilibrium other than
the target certified by the LaSalle step, a state where V̇ > 0 in a 50-digit enclosure); a run that has not
converged at its horizon, or that leaves the divergence bound in floating point, is inconclusive and says why."""

import copy
import itertools
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import sympy

from lyapcert.core.gainfile import load_gain_file
from lyapcert.core.results import Verdict
from lyapcert.core.tolerances import DEFAULT_TOLERANCES
from lyapcert.engine import confirmation
from lyapcert.engine.confirmation import RunSpec, SimulationPlan, simulation_claim, vdot_witness
from lyapcert.engine.runner import build_context, verify
from lyapcert.engine.simulate import Trajectory, choose_horizon
from lyapcert.exact.hurwitz import right_half_plane
from lyapcert.models.dynamics import ClosedLoop
from lyapcert.recheck import recheck_body
from lyapcert.registry import get_proof, shipped_gain_files
from result_edits import by_id, resealed, saved_result

RIGID = get_proof("rigid-position-feedback")
ROOT = Path(__file__).resolve().parent.parent
Z1_LIKE = Path(__file__).resolve().parent / "arms" / "z1-like-rigid.toml"
_keys = itertools.count()

x1, x2 = sympy.symbols("x1 x2", real=True)


def _claim(loop, V, x0, *, tolerances=DEFAULT_TOLERANCES, t_final=None):
    """The generic simulation claim on one run of ``loop`` from ``x0`` to the target 0."""
    spec = RunSpec("the run", loop, np.asarray(x0, dtype=float), np.zeros(len(x0)), V, t_final)
    plan = SimulationPlan([spec], ["x1"], lambda tr: tr.x[:, :1], "synthetic loop")
    ctx = SimpleNamespace(proof=SimpleNamespace(id=f"synthetic-{next(_keys)}"), gains=SimpleNamespace(sha256="-"),
                          tolerances=tolerances, results={})
    return simulation_claim(lambda _: plan, "GAS of the synthetic loop")(ctx)


def _rigid(path):
    return load_gain_file(path, RIGID.schema, RIGID.id)


def _shipped(name):
    return _rigid(next(p for p in shipped_gain_files(RIGID.id) if p.name == f"{RIGID.id}.{name}.toml"))


# ---- a run that merely has not converged ---------------------------------------------------------------------


def test_a_slow_run_is_inconclusive_with_its_slowest_mode_and_the_horizon_it_needs():
    """ẋ = −x/100: the linearisation asks for 1000 s, the cap gives 300 s, and the run is e⁻³ from the target."""
    loop = ClosedLoop("slow", (x1, x2), sympy.Matrix([-x1 / 100, -x2]))
    result = _claim(loop, x1**2 + x2**2, [1.0, 1.0])
    assert result.verdict is Verdict.INCONCLUSIVE
    run = result.details["runs"][0]
    assert run["horizon"] == DEFAULT_TOLERANCES.sim_max_horizon and run["horizon_choice"]["capped"]
    assert run["monotonicity"]["non_increasing"] and abs(run["final_error"] - np.exp(-3)) < 1e-4
    assert "has not converged at its horizon" in result.message and "Re s = -0.01" in result.message
    # 300 s + ln(e⁻³/1e-3)/0.01 ≈ 691 s at the slowest mode's rate, and never less than the linearisation's 1000 s
    assert run["needed_horizon"] == pytest.approx(1000.0)
    assert "needs a horizon of about 1000 s" in result.message and "capped at 300 s" in result.message
    assert result.witness is None and not result.refutes_conclusion


def test_the_gain_files_t_final_is_a_floor_and_the_cap_bounds_only_the_linearisations_horizon():
    slow = [-0.01, -2.0]
    assert choose_horizon(slow).horizon == 300.0 and choose_horizon(slow).wanted == 1000.0
    assert choose_horizon(slow, 20.0).horizon == 300.0  # a short t_final never cuts the runs short
    assert choose_horizon(slow, 500.0).horizon == 500.0 and choose_horizon(slow, 500.0).capped
    assert choose_horizon([-1.0]).horizon == DEFAULT_TOLERANCES.sim_min_horizon
    choice = choose_horizon([-0.1 + 3j, -0.1 - 3j, -5])
    assert choice.horizon == 100.0 and not choice.capped and choice.slowest_real_part == pytest.approx(-0.1)
    assert choice.needed(1e-2, 1e-3) == pytest.approx(100.0 + np.log(10) / 0.1)
    assert choose_horizon([0.0, -1.0]).needed(1.0, 1e-3) is None  # no mode decays: no horizon to read


def test_a_run_that_leaves_the_bound_in_floating_point_is_inconclusive():
    """ẋ1 = x1² blows up at t = 1; V = x2² falls; the linearisation diag(0, −1) is marginal, not unstable."""
    loop = ClosedLoop("blow-up", (x1, x2), sympy.Matrix([x1**2, -x2]))
    result = _claim(loop, x2**2, [1.0, 1.0])
    assert result.verdict is Verdict.INCONCLUSIVE, result.message
    assert "leaves ‖x‖∞ ≤ 1e+06" in result.message and "proves nothing by itself" in result.message
    assert "not shown unstable exactly" in result.message


def test_a_zero_coefficient_of_the_characteristic_polynomial_shows_no_unstable_eigenvalue():
    assert not right_half_plane({"charpoly": ["1", "1", "0"], "first_column": None})  # s(s + 1)
    assert right_half_plane({"charpoly": ["1", "-1", "2"], "first_column": None})
    assert right_half_plane({"charpoly": ["1", "1", "1", "5"], "first_column": ["1", "1", "-4", "5"]})
    assert not right_half_plane({"charpoly": ["1", "3", "2"], "first_column": ["1", "3", "2"]})


# ---- a state with V̇ > 0 -------------------------------------------------------------------------------------


def test_a_state_with_positive_vdot_at_50_digits_refutes_the_lyapunov_step_not_the_conclusion():
    """A stable spiral with V = x1² + 4x2², which is not a Lyapunov function of it: V rises along the run, and the
    50-digit enclosure of V̇ at a sampled state is positive. The target is asymptotically stable all the same."""
    loop = ClosedLoop("spiral", (x1, x2), sympy.Matrix([-x1 / 10 + 2 * x2, -2 * x1 - x2 / 10]))
    V = x1**2 + 4 * x2**2
    result = _claim(loop, V, [1.0, 0.0])
    assert result.verdict is Verdict.REFUTED and not result.refutes_conclusion
    assert "the Lyapunov step fails" in result.message and "does not refute" in result.message
    state = [sympy.Rational(v) for v in result.witness["state"]]  # the float sample, exactly
    vdot = loop.derivative(V).subs(dict(zip((x1, x2), state)))
    assert vdot > 0  # exact rational arithmetic agrees with the enclosure
    low, high = (sympy.Rational(s) for s in result.witness["Vdot_enclosure"].strip("[]").split(", "))
    assert low > 0 and low <= vdot <= high


def test_floating_point_vdot_above_zero_is_no_witness_when_50_digits_disagree():
    """A run whose float V̇ is made positive at every sample (as rounding or a bad evaluator could make it) where the
    loop's own V̇ is negative: the 50-digit enclosures disagree, so there is no witness."""
    loop = ClosedLoop("decay", (x1, x2), sympy.Matrix([-x1, -x2]))
    t = np.linspace(0.0, 1.0, 11)
    x = np.stack([np.exp(-t), 0.5 * np.exp(-t)], axis=1)
    trajectory = Trajectory("decay", (x1, x2), t, x, None, "", 0.0, 0.0, 0, 0.0)
    found = vdot_witness(loop, x1**2 + x2**2, trajectory, np.full(t.size, 1e-3))
    assert found["state"] is None and len(found["tried"]) == confirmation.VDOT_CANDIDATES
    assert all(entry["Vdot_enclosure"].startswith("[-") for entry in found["tried"])
    assert vdot_witness(loop, x1**2 + x2**2, trajectory, -np.ones(t.size)) is None


def test_v_rising_in_floating_point_without_a_witness_is_inconclusive(monkeypatch):
    rising = {"non_increasing": False, "max_increase": 1e-3, "allowance": 1e-7, "fraction_of_steps_increasing": 0.1,
              "first_increase_index": 3}
    monkeypatch.setattr(confirmation, "monotonicity", lambda values, tolerances: rising)
    loop = ClosedLoop("decay", (x1, x2), sympy.Matrix([-x1, -x2]))
    result = _claim(loop, x1**2 + x2**2, [1.0, 1.0])
    assert result.verdict is Verdict.INCONCLUSIVE and "integration error, not a witness" in result.message


# ---- witnesses that rest on no run ---------------------------------------------------------------------------


def test_an_exactly_unstable_target_refutes_with_its_routh_hurwitz_witness():
    result = verify(RIGID, _shipped("refuted"), only={"R14"}).results["R14"]
    assert result.verdict is Verdict.REFUTED and result.refutes_conclusion
    assert result.method == "EXACT (Routh–Hurwitz of the linearisation at the target)"
    assert any(sympy.Rational(c) < 0 for c in result.witness["charpoly"])  # a negative coefficient: Re λ > 0
    assert "further equilibria certified by R13" in result.message and "confirmation only" in result.message


def test_an_equilibrium_certified_by_the_lasalle_step_refutes_global_stability():
    """The hanging target with Kp = 3 I is locally stable (its linearisation is Hurwitz), but R13 certifies other
    equilibria: each is the witness, and the run started there only confirms it."""
    report = verify(RIGID, _rigid(ROOT / "examples" / "rigid-hanging-weak-gain.toml"), only={"R14"})
    result = report.results["R14"]
    assert result.verdict is Verdict.REFUTED and result.refutes_conclusion
    assert result.method == "REGION (R13: certified closed-loop equilibria)"
    assert result.details["target_linearisation_max_real_part"] < 0
    boxes = [e["root_box"] for e in result.witness["equilibria"]]
    assert boxes == report.results["R13"].witness["root_boxes"] and len(boxes) >= 1
    for equilibrium in result.witness["equilibria"]:
        assert equilibrium["certified_by"] == "R13"
        lower, upper = equilibrium["root_box"]["lower"], equilibrium["root_box"]["upper"]
        assert all(lo <= s <= hi for lo, s, hi in zip(lower, equilibrium["state"], upper))
        assert not all(lo <= 0 <= hi for lo, hi in zip(lower, upper))  # the box excludes the target
    assert "the target is not globally asymptotically stable" in result.message


def test_an_exact_refutation_of_a_simulation_claim_re_derives_offline_and_is_never_relabelled_proved():
    body = saved_result(RIGID, "refuted")
    outcome = recheck_body(body)
    assert outcome.ok and "R14" in outcome.rederived and outcome.not_rechecked == []
    forged = resealed(body, lambda b: by_id(b, "R14").update(verdict="proved", witness=None, refutes_conclusion=False))
    failures = {(i, label, reason) for i, label, reason in recheck_body(copy.deepcopy(forged), rederive=False).failures}
    assert ("R14", "evidence", "a simulation never proves: at most holds-numerically") in failures


# ---- the Z1-like arm: a lightly damped loop, V falling monotonically --------------------------------------------


@pytest.fixture(scope="module")
def z1_like():
    return build_context(RIGID, _rigid(Z1_LIKE))


def _r14(ctx, tolerances):
    ctx = replace(ctx, tolerances=tolerances, results={})
    return next(o for o in RIGID.obligations if o.id == "R14").check(ctx)


@pytest.mark.slow
def test_the_z1_like_arm_not_converged_at_a_capped_horizon_is_inconclusive_not_refuted(z1_like):
    """The horizon capped at 20 s (the gain file's t_final, a floor, is 20 s too): the run is not yet within 1e-3
    of the target while V falls monotonically. That refutes nothing; the message gives the slowest mode and the
    horizon the run would need."""
    result = _r14(z1_like, replace(DEFAULT_TOLERANCES, sim_max_horizon=20.0))
    assert result.verdict is Verdict.INCONCLUSIVE, result.message
    run = result.details["runs"][0]
    assert run["horizon"] == 20.0 and run["horizon_choice"]["capped"] and not run["converged"]
    assert run["monotonicity"]["non_increasing"] and run["V_final"] < run["V0"]
    slowest = run["horizon_choice"]["slowest_real_part"]
    assert -0.08 < slowest < -0.05
    assert run["needed_horizon"] >= run["horizon_choice"]["from_linearisation"] > 150
    assert f"Re s = {slowest:.4g}" in result.message
    assert f"needs a horizon of about {run['needed_horizon']:.4g} s" in result.message


@pytest.mark.slow
def test_the_z1_like_arm_gets_the_horizon_of_its_slowest_mode_and_holds_numerically(z1_like):
    result = _r14(z1_like, DEFAULT_TOLERANCES)
    assert result.verdict is Verdict.HOLDS_NUMERICALLY, result.message
    assert all(r["horizon"] > 150 and r["converged"] for r in result.details["runs"])  # t_final = 20 is a floor
