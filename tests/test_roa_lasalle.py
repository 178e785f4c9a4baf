"""`lyapcert roa --proof`: the region of attraction of a set-point proof by LaSalle's principle, from the proof's
own results (engine.lasalle)."""

import json
import subprocess
import sys
from pathlib import Path

import mpmath
import pytest
import sympy
from hypothesis import given, settings, strategies as st

from lyapcert.api import load_gains
from lyapcert.engine.lasalle import lasalle_region
from lyapcert.engine.runner import build_context
from lyapcert.registry import get_proof

ROOT = Path(__file__).resolve().parent.parent
GAINS = ROOT / "proofs" / "gains"
HANGING = ROOT / "examples" / "rigid-hanging-weak-gain.toml"


def _lyapcert(*args):
    return subprocess.run([sys.executable, "-m", "lyapcert", *args], capture_output=True, text=True, cwd=ROOT)


def _region(path, runs=0):
    proof = get_proof(load_gains(path).proof)
    gains = load_gains(path)
    return proof, gains, lasalle_region(proof, gains, runs=runs)


def test_a_proved_set_point_proof_gives_the_whole_space():
    _, _, bracket = _region(GAINS / "rigid-position-feedback.synthesized.toml", runs=2)
    assert bracket.status == "global" and bracket.level_lower == float("inf") and bracket.witness is None
    assert bracket.premises == {"R11": "proved", "R13": "proved"}
    assert all(v == "proved" for v in bracket.chain.values()) and len(bracket.chain) == 3
    assert bracket.monte_carlo["all_inside_converged"] and bracket.monte_carlo["runs_inside"] == 2


def test_other_equilibria_bracket_the_level_and_the_witness_is_an_equilibrium_at_that_level():
    """Kp = 3 I at the hanging target: R13 certifies other equilibria; below the lowest one's level every sublevel
    set is in the region of attraction. The witness is re-evaluated at 50 digits: V there lies in the bracket and
    the loop's field vanishes there to the root box's width."""
    proof, gains, bracket = _region(HANGING)
    assert bracket.status == "bracketed" and bracket.premises["R13"] == "refuted"
    assert 0 < bracket.level_lower <= bracket.level_upper and bracket.relative_width < 1e-9
    ctx = build_context(proof, gains)
    loop, V = ctx.injection.closed_loop, ctx.injection.lyapunov
    point = {s: sympy.Float(bracket.witness[str(s)], 30) for s in loop.states}
    with mpmath.workdps(50):
        level = sympy.N(V.subs(point), 50)
        field = max(abs(sympy.N(e.subs(point), 50)) for e in loop.force)
    # the witness state is the root box's midpoint, printed to 17 digits: V moves by far less than the margin
    assert bracket.level_lower - 1e-9 <= level <= bracket.level_upper + 1e-9
    assert field < 1e-9
    # every other equilibrium lies at or above the bracket's lower end
    assert all(e["V - V(x*)"][0] >= bracket.level_lower for e in bracket.equilibria if not e["target"])


def test_an_equilibrium_below_the_target_leaves_no_level():
    _, _, bracket = _region(GAINS / "rigid-position-feedback.refuted.toml")
    assert bracket.status == "no level" and bracket.level_lower is None
    assert bracket.witness["V - V(x*)"][1] < 0


def test_a_storage_that_is_not_proper_certifies_nothing():
    """elastic-link-feedback.refuted: P_m is indefinite (L8), so V^e's sublevel sets are unbounded."""
    _, _, bracket = _region(GAINS / "elastic-link-feedback.refuted.toml")
    assert bracket.status == "inconclusive" and "P_m ≻ 0 (exact LDLᵀ): False" in bracket.reason


@pytest.mark.parametrize("name", ["elastic-motor-feedback.proved", "elastic-link-feedback.synthesized",
                                  "elastic-motor-feedback.sufficient-condition-fails"])
def test_the_elastic_proofs_give_their_global_regions(name):
    _, _, bracket = _region(GAINS / f"{name}.toml")
    assert bracket.status == "global" and all(v == "proved" for v in bracket.chain.values())


@settings(max_examples=4, deadline=None)
@given(kp=st.sampled_from(["2", "5/2", "3", "7/2"]))
def test_the_bracket_holds_the_level_of_every_other_equilibrium(kp, tmp_path_factory):
    text = HANGING.read_text().replace("Kp = [3, 3]", f'Kp = ["{kp}", "{kp}"]')
    path = tmp_path_factory.mktemp("g") / "g.toml"
    path.write_text(text)
    proof, gains, bracket = _region(path)
    assert bracket.status == "bracketed"
    ctx = build_context(proof, gains)
    V = ctx.injection.lyapunov
    for e in bracket.equilibria:
        if not e["target"]:
            value = float(V.subs({s: sympy.Float(e["state"][str(s)], 30) for s in ctx.injection.closed_loop.states}))
            assert e["V - V(x*)"][0] - 1e-9 <= value <= e["V - V(x*)"][1] + 1e-9
            assert bracket.level_lower <= e["V - V(x*)"][0]


def test_the_cli_writes_the_bracket_and_refuses_bad_input(tmp_path):
    out = tmp_path / "r.json"
    done = _lyapcert("roa", "--proof", "rigid-position-feedback", "--gains", str(HANGING), "--runs", "0", "--json",
                     str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    body = json.loads(out.read_text())
    assert body["mode"] == "lasalle" and body["status"] == "bracketed" and body["level_lower"] > 0
    assert "bracket:" in done.stdout and "witness:" in done.stdout
    for args, needle in [(["--proof", "rigid-position-feedback"], "--proof and --gains"),
                         (["--proof", "rigid-position-feedback", "--gains", str(HANGING), "--f", "[x]"], "--f"),
                         (["--proof", "ecf-transform", "--gains", str(GAINS / "ecf-transform.paper.toml")],
                          "declares no region"),
                         (["--V", "x**2", "--var", "x"], "--f")]:
        bad = _lyapcert("roa", *args)
        assert bad.returncode == 2 and needle in bad.stderr and "Traceback" not in bad.stderr, bad.stderr


def test_the_stacked_runs_end_where_each_run_alone_ends():
    """The census integrates every start in one stacked DOP853 run; each final state agrees with the run of that
    start alone (LSODA, the loop's own simulation) to well within the convergence threshold of 1e-3."""
    import numpy as np

    from lyapcert.engine.simulate import final_states, simulate

    proof = get_proof("rigid-position-feedback")
    gains = load_gains(HANGING)
    ctx = build_context(proof, gains)
    loop = proof.region.loop(ctx)
    starts = np.random.default_rng(3).uniform(-1, 1, (4, len(loop.states)))
    stacked = final_states(loop, starts, 40.0, tolerances=ctx.tolerances)
    for x0, together in zip(starts, stacked):
        alone = simulate(loop, x0, 40.0, tolerances=ctx.tolerances).final_state()
        assert np.max(np.abs(together - alone)) < 1e-6


@pytest.mark.slow
def test_a_slow_run_gets_ten_times_the_horizon_and_is_no_disagreement():
    """On the arm3 example, four of twenty starts in the sampling box are still on their way at the horizon of the
    linearisation (before, `roa --proof` exited 1 saying that the simulation disagrees with the certificate). Each
    gets ten times the horizon, and all converge."""
    _, _, bracket = _region(ROOT / "examples" / "arm3" / "rigid-position-feedback.toml", runs=20)
    runs = bracket.monte_carlo
    assert bracket.status == "global"
    assert runs["runs_extended"] >= 1 and runs["extended_horizon"] == pytest.approx(10 * runs["horizon"])
    assert runs["all_inside_converged"] and runs["converged_inside"] == runs["runs_inside"] == 20
