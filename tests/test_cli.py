"""The lyapcert command line as a user runs it."""

import json
import os
import subprocess
import sys

import pytest

from lyapcert.registry import gains_dir


def run(*args, env=None):
    return subprocess.run([sys.executable, "-m", "lyapcert.cli", *args], capture_output=True, text=True,
                          env=None if env is None else {**os.environ, **env})


GAINS = gains_dir()


def test_list_and_show_name_the_proof():
    out = run("list")
    assert out.returncode == 0 and "rigid-position-feedback" in out.stdout
    show = run("show", "rigid-position-feedback")
    assert show.returncode == 0 and "R13" in show.stdout and "gains.Kp" not in show.stderr


def test_help_for_every_command():
    for command in ("list", "show", "verify", "simulate", "synthesize", "check", "recheck"):
        assert run(command, "--help").returncode == 0


@pytest.fixture(scope="module")
def refuted_json(tmp_path_factory):
    out = tmp_path_factory.mktemp("r") / "refuted.json"
    result = run("verify", "rigid-position-feedback", "--gains", str(GAINS / "rigid-position-feedback.refuted.toml"),
                 "--json", str(out))
    return result, out


def test_verify_refuted_exits_1_naming_obligation_and_witness(refuted_json):
    result, out = refuted_json
    assert result.returncode == 1
    assert "R4" in result.stdout and "violated" in result.stdout and "configuration" in result.stdout
    body = json.loads(out.read_text())
    assert body["proof"] == "rigid-position-feedback" and body["verdict"] == "refuted"
    entry = {o["id"]: o for o in body["obligations"]}
    for key in ("id", "label", "verdict", "margin", "witness"):
        assert key in entry["R4"]
    assert entry["R5"]["witness"] is not None and entry["R1"]["witness"] is None


def test_recheck_passes_and_fails_after_one_number_is_changed(refuted_json, tmp_path):
    _, out = refuted_json
    assert run("recheck", str(out)).returncode == 0
    body = json.loads(out.read_text())
    cert = next(c for o in body["obligations"] for c in o["certificates"] if c["type"] == "ldl-positive-definite")
    cert["D"][0] = cert["D"][0] + "1"  # change one number of the certificate
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(body))
    result = run("recheck", str(edited))
    assert result.returncode == 1 and "FAILED" in result.stdout


def test_recheck_rerun_runs_what_offline_cannot(refuted_json, tmp_path):
    _, out = refuted_json
    # R14's refutation rests on the exact Routh–Hurwitz witness: re-derived offline, nothing left to re-run
    result = run("recheck", str(out), "--rerun")
    assert result.returncode == 0, result.stdout
    assert "re-run:" not in result.stdout and "0 verdict(s) not re-checkable offline" in result.stdout
    quick = run("recheck", str(out), "--quick")
    assert quick.returncode == 0 and "not re-derived (--quick)" in quick.stdout
    holds = tmp_path / "holds.json"  # a simulation that holds numerically needs the runs again
    run("verify", "rigid-position-feedback", "--gains",
        str(GAINS / "rigid-position-feedback.sufficient-condition-fails.toml"), "--json", str(holds))
    result = run("recheck", str(holds), "--rerun")
    assert result.returncode == 0, result.stdout
    assert "re-run: R14 holds-numerically" in result.stdout and "0 verdict(s) not re-checkable offline" in result.stdout


def test_simulate_writes_a_plot(tmp_path):
    plot = tmp_path / "run.png"
    result = run("simulate", "rigid-position-feedback", "--gains",
                 str(GAINS / "rigid-position-feedback.refuted.toml"), "--plot", str(plot))
    assert result.returncode == 1  # a spurious equilibrium holds the loop
    assert plot.exists() and plot.stat().st_size > 10_000
    assert "spurious equilibrium" in result.stdout


def test_unknown_proof_is_an_input_error():
    result = run("verify", "no-such-proof", "--gains", "x.toml")
    assert result.returncode == 2 and "known proofs" in result.stderr


@pytest.mark.slow
def test_synthesize_produces_a_set_that_verify_proves(tmp_path):
    out = tmp_path / "syn.toml"
    result = run("synthesize", "rigid-position-feedback", "--objective", "min-trace", "--option", "margin=2",
                 "--out", str(out))
    assert result.returncode == 0, result.stderr
    verified = run("verify", "rigid-position-feedback", "--gains", str(out))
    assert verified.returncode == 0


@pytest.mark.slow
def test_check_passes_on_every_shipped_gain_set(tmp_path):
    junit = tmp_path / "junit.xml"
    # a cache of its own: every set is computed here, none taken from an earlier test's outcome
    result = run("check", "--junit", str(junit), "--json", str(tmp_path / "json"),
                 env={"LYAPCERT_CACHE_DIR": str(tmp_path / "cache")})
    assert result.returncode == 0, result.stdout[-2000:]
    assert "0 not as expected" in result.stdout and "from the cache" not in result.stderr
    assert junit.read_text().count("<testcase") >= 4 * 14
    # one set's JSON read closer: paper 002's published gains (the check ran them once; no second run)
    body = json.loads((tmp_path / "json" / "vobcde.paper.json").read_text())
    assert "O20-p45" in body["summary"]["proof_steps_invalid"]
    o32 = next(o for o in body["obligations"] if o["id"] == "O32")
    assert o32["details"]["integrators_agree"] is True
    # results of four papers re-derive offline from the gain documents they embed (LMI replays, identities)
    for name in ("ecf-transform.paper", "ecf-observer.synthesized", "elastic-motor-feedback.proved", "pfp-model.e2-ga",
                 "vobcde-known-robot.printed-coriolis"):
        again = run("recheck", str(tmp_path / "json" / f"{name}.json"))
        assert again.returncode == 0 and " 0 failure(s)" in again.stdout, (name, again.stdout[-1500:])
        assert "re-derived offline" in again.stdout


def test_every_command_help_gives_an_example():
    from lyapcert.cli import build_parser

    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    assert set(commands) >= {"list", "show", "verify", "simulate", "synthesize", "check", "bound", "recheck"}
    for name, sub in commands.items():
        assert "Example" in sub.format_help(), name


def test_the_v_axis_says_negative_only_when_v_goes_negative():
    from types import SimpleNamespace

    import numpy as np

    from lyapcert.engine.run_plots import v_axis

    def runs(*lows):
        return [(f"r{i}", SimpleNamespace(V=np.array([1.0, 0.5, low]))) for i, low in enumerate(lows)]

    assert v_axis(runs(1e-9, 0.2), "V(t)") == (True, "V(t)")
    assert v_axis(runs(0.0, 0.2), "V(t)") == (False, "V(t)")  # a healthy V that reaches 0: no remark
    log, label = v_axis(runs(0.1, -0.25), "V(t)")
    assert not log and label == "V(t) (goes negative: least value -0.25)"
    assert v_axis([("r", SimpleNamespace(V=None))], "V(t)") == (True, "V(t)")
