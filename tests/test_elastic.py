"""Elastic-joint proofs (paper 003, Secs. 4.3–4.4): model pieces, certified roots,
admissible λ, synthesis bounds and the verdicts of the shipped gain sets."""

import subprocess
import sys
from fractions import Fraction

import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.papers.passivity.elastic_joint import ElasticJoint, single_link
from lyapcert.papers.passivity.elastic_feedback import LinkFeedback, generic_single_link
from lyapcert.papers.passivity.elastic_synthesis import smallest_kp
from lyapcert.core.gainfile import load_gain_file
from lyapcert.exact.identities import check_zero
from lyapcert.exact.rational import positive_definite_certificate
from lyapcert.registry import gains_dir, get_proof
from lyapcert.core.results import Verdict
from lyapcert.engine.runner import verify

GAINS = gains_dir()


def _report(proof_id, name, only):
    proof = get_proof(proof_id)
    gains = load_gain_file(GAINS / f"{proof_id}.{name}.toml", proof.schema, proof.id)
    return verify(proof, gains, only=only)


def test_spurious_equilibria_of_the_refuted_motor_set_solve_4_2():
    report = _report("elastic-motor-feedback", "refuted", {"M11"})
    result = report.results["M11"]
    assert result.verdict is Verdict.REFUTED and result.refutes_conclusion
    ej = ElasticJoint(single_link(1, 10), sympy.Matrix([[sympy.Rational(1, 2)]]), sympy.Matrix([[100]]),
                      sympy.Matrix([sympy.pi]))
    eq = sympy.lambdify([ej.x[0][0], ej.x[2][0]], list(ej.equilibrium_equations(sympy.Matrix([[5]]))))
    equilibria = result.witness["equilibria"]
    assert len(equilibria) == 2
    for e in equilibria:
        assert max(abs(v) for v in eq(e["x1"][0], e["x3"][0])) < 1e-8
        assert abs(e["x3"][0]) > 0.1


def test_the_sufficient_condition_fails_but_the_root_is_unique():
    report = _report("elastic-motor-feedback", "sufficient-condition-fails", {"M3-global", "M3-at-target", "M9"})
    verdicts = {k: r.verdict for k, r in report.results.items()}
    assert verdicts["M3-global"] is Verdict.REFUTED and verdicts["M3-at-target"] is Verdict.PROVED
    assert verdicts["M4"] is Verdict.REFUTED and verdicts["M11"] is Verdict.PROVED and verdicts["M9"] is Verdict.PROVED


def test_p_m_admissible_interval_and_refutation():
    report = _report("elastic-link-feedback", "refuted", {"L8"})
    result = report.results["L8"]
    assert result.verdict is Verdict.REFUTED
    assert result.value["admissible_lambda"][1] == Fraction(100) / (Fraction(100) + Fraction(84, 5))
    x = [Fraction(v) for v in result.witness["direction"]]
    assert Fraction(result.witness["value"]) <= 0 and any(x)


def test_the_two_readings_of_eta_coincide_and_vdot_holds_for_a_generic_link():
    ej = generic_single_link()
    kp, kd, lam = (sympy.Matrix([[sympy.Symbol(s, positive=True)]]) for s in ("kp", "kd", "lam"))
    for eta in ("sec44", "derived"):
        lf = LinkFeedback(ej, kp, kd, lam[0, 0], eta)
        assert check_zero(lf.closed_loop.derivative(lf.lyapunov) - lf.claimed_rate).status == "proved"
    lf = LinkFeedback(ej, kp, kd, lam[0, 0])
    assert check_zero(lf.eta_of("sec44") - lf.eta_of("derived")).status == "proved"
    # a wrong observer gain breaks the identity: the check is not vacuous
    wrong = LinkFeedback(ej, kp, kd * 2, lam[0, 0])
    assert check_zero(wrong.closed_loop.derivative(lf.lyapunov) - lf.claimed_rate).status == "refuted"


@settings(max_examples=25, deadline=None)
@given(st.integers(min_value=20, max_value=400), st.integers(min_value=1, max_value=15))
def test_smallest_kp_is_a_sharp_certified_bound(K, mgl):
    K, mgl, level = Fraction(K), Fraction(mgl), Fraction(1, 100)
    kp = smallest_kp(K, mgl, level)

    def ok(k):
        return all(positive_definite_certificate([[K + mgl * c, -K], [-K, K + k]], level)[0] for c in (-1, 1))

    assert ok(kp)
    assert not ok(kp - Fraction(2, 100)) or kp <= Fraction(2, 100)


def test_link_refuted_set_exits_1_naming_the_obligation():
    out = subprocess.run([sys.executable, "-m", "lyapcert.cli", "verify", "elastic-link-feedback", "--gains",
                          str(GAINS / "elastic-link-feedback.refuted.toml"), "--only", "L8,L10", "--quiet"],
                         capture_output=True, text=True)
    assert out.returncode == 1
    assert "L8" in out.stdout and "(2.14)" in out.stdout and "direction" in out.stdout
