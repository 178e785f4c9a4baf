"""Equilibrium neighbourhoods and claims stated directly (lyapcert bound)."""

import subprocess
import sys

import numpy as np
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.claims import check_bound, check_matrix
from lyapcert.certify.local import local_negativity
from lyapcert.certify.region import Box, certify_below
from lyapcert.core.results import Verdict

x, y = sympy.symbols("x y", real=True)


def _pendulum_vdot():
    th, w = sympy.symbols("theta omega", real=True)
    V = w**2 / 2 + (1 - sympy.cos(th)) + th * w / 4 + th**2 / 8
    return sympy.diff(V, th) * w + sympy.diff(V, w) * (-sympy.sin(th) - w), th, w


def test_strict_lyapunov_function_of_the_pendulum_is_proved_with_a_reported_radius():
    vdot, th, w = _pendulum_vdot()
    outcome = certify_below(vdot, Box.of({th: (-1, 1), w: (-1, 1)}), 0, equilibrium=True)
    assert outcome.status == "proved"
    assert 0 < outcome.stats.local["radius"] <= 1


@settings(max_examples=30, deadline=None)
@given(st.floats(0.2, 3), st.floats(0.2, 3), st.floats(-1, 1), st.floats(-2, 2))
def test_local_certificate_region_contains_only_negative_samples(a, b, c, d):
    f = -a * x**2 - b * y**2 + c * x * y * 0 + d * x**3 + x * y**2
    certificate = local_negativity(f, [x, y], 1.0)
    if certificate.status != "proved":
        return
    r = certificate.radius
    pts = np.random.default_rng(1).uniform(-r, r, size=(4000, 2))
    pts = pts[np.max(np.abs(pts), axis=1) > 1e-9]
    values = -a * pts[:, 0] ** 2 - b * pts[:, 1] ** 2 + d * pts[:, 0] ** 3 + pts[:, 0] * pts[:, 1] ** 2
    assert np.all(values < 0)


def test_a_broken_equilibrium_is_never_proved():
    f = -(x**2) - y**2 + sympy.Rational(1, 10**6) * x  # f > 0 for small positive x
    result = check_bound(f, {"x": ("-1", "1"), "y": ("-1", "1")}, below=0)
    assert result.verdict is Verdict.REFUTED
    assert float(result.witness["value"]) > 0


def test_outside_ball_restricts_the_claim():
    f = x**2 + y**2
    result = check_bound(f, {"x": ("-1", "1"), "y": ("-1", "1")}, above="1/100", outside_ball="1/5")
    assert result.verdict is Verdict.PROVED
    assert check_bound(f, {"x": ("-1", "1"), "y": ("-1", "1")}, above="1/100").verdict is Verdict.REFUTED


def test_matrix_claims_both_ways():
    q = {"q": ("0", "2*pi")}
    assert check_matrix("[[2, sin(q)], [sin(q), 2]]", q, kind="psd", margin="9/10").verdict is Verdict.PROVED
    # tight at q = pi/2 (λmin = 1 there): a cover can never prove it, and no rational witness exists
    assert check_matrix("[[2, sin(q)], [sin(q), 2]]", q, kind="psd", margin=1).verdict is Verdict.INCONCLUSIVE
    assert check_matrix("[[2, sin(q)], [sin(q), 2]]", q, kind="psd", margin="11/10").verdict is Verdict.REFUTED
    assert check_matrix("[[-2, sin(q)], [sin(q), -2]]", q, kind="nsd", margin="1/2").verdict is Verdict.PROVED


def test_bound_command_exit_statuses():
    def run(*args):
        return subprocess.run([sys.executable, "-m", "lyapcert.cli", "bound", *args], capture_output=True, text=True)

    proved = run("x**2 + y**2 - 3", "--var", "x=-1:1", "--var", "y=-1:1", "--below", "0")
    assert proved.returncode == 0 and "cover (bernstein)" in proved.stdout  # a polynomial: the Bernstein cover
    refuted = run("sin(x)", "--var", "x=0:2", "--below", "0.99")
    assert refuted.returncode == 1 and "witness" in refuted.stdout and "cover (interval)" in refuted.stdout
    bad = run("x + z", "--var", "x=0:1", "--below", "3")
    assert bad.returncode == 2 and "unknown symbol" in bad.stderr and "Traceback" not in bad.stderr
    assert run("x", "--var", "x=1:0", "--below", "3").returncode == 2


def test_cvc5_cross_check_agrees_on_a_true_claim():
    import pytest

    from lyapcert.certify.smt import cvc5_available

    if not cvc5_available():
        pytest.skip("cvc5 is an optional extra (pip install lyapcert[smt])")
    result = check_bound("x**2 + y**2 - 3", {"x": ("-1", "1"), "y": ("-1", "1")}, below=0, smt=True)
    cross = result.details["cross_check"]
    assert result.verdict is Verdict.PROVED and cross["answer"] == "unsat" and cross["agrees"] is True
