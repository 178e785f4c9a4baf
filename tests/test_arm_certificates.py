"""An own arm's set-point obligations on its constants go through the joint-by-joint certificates of
``lyapcert arm`` (checks.arm_certificates): the same brackets, a shifted gravity certificate for K + ∂τg/∂q ⪰ εI
and for the potential Hessian by its exact Schur reduction, and refutations only at configurations whose
quotients are re-evaluated at 50 digits here."""

import sys
from fractions import Fraction
from pathlib import Path

import mpmath
import numpy as np
import pytest
import sympy

from lyapcert.certify.gravity_certificate import certify_gravity_bound, recheck_gravity_bound
from lyapcert.checks.arm_certificates import (certified_gravity_norm, certified_gravity_shift_bound,
                                              certified_inertia_positive, certified_potential_hessian)
from lyapcert.checks.arm_constants import arm_constants, gamma_bracket
from lyapcert.core.obligation import Context
from lyapcert.core.results import Result, Verdict
from lyapcert.models.chain_gravity import gravity_chain
from lyapcert.models.chain_recursion import revolute_chain
from lyapcert.models.robot_table import arm_from_model_table
from lyapcert.papers.passivity.rigid import configuration_box

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from arm_constants import arm_table  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def arm2():
    return arm_from_model_table(arm_table(n=2), "<test>")


def _context(arm):
    return Context(proof=None, gains=None, objects={"arm": arm})


def _never(ctx):
    raise AssertionError("the certificate should have decided; the fallback ran")


def _least_eigenvalues(arm, shift, samples=20000):
    chain = gravity_chain(revolute_chain(arm.description), arm.gravity)
    q = np.random.default_rng(5).uniform(-np.pi, np.pi, (samples, arm.model.n))
    return np.linalg.eigvalsh(chain.hessian(q) + np.diag(shift))[:, 0]


def _quotient_50_digits(matrix, q_symbols, point, direction):
    """xᵀQ(q)x/xᵀx at 50 digits, from the model's own expressions (independent of the checks' enclosures)."""
    at = {s: sympy.Rational(Fraction(v)) for s, v in zip(q_symbols, point)}
    x = [sympy.Rational(Fraction(v)) for v in direction]
    value = sum(x[i] * x[j] * matrix[i, j].subs(at) for i in range(len(x)) for j in range(len(x)))
    return sympy.N(value / sum(c * c for c in x), 50)


def test_the_shifted_certificate_bounds_the_least_eigenvalue_of_k_plus_the_gravity_jacobian(arm2):
    chain = gravity_chain(revolute_chain(arm2.description), arm2.gravity)
    K = [sympy.Rational(3), sympy.Rational(7, 2)]
    bound = certify_gravity_bound(chain, -1, shift=K)
    assert bound.status == "proved"
    sampled = _least_eigenvalues(arm2, [3.0, 3.5]).min()
    assert -bound.bound <= sampled + 1e-12  # λmin(K + ∂τg/∂q) ≥ −bound at every sampled configuration
    assert sampled - (-bound.bound) <= 1e-4 * abs(sampled)  # and the bound is tight
    assert recheck_gravity_bound(chain, bound.certificate, K)
    # the certificate is of its own shift: another K, or none, is another problem
    assert not recheck_gravity_bound(chain, bound.certificate, [sympy.Rational(4), sympy.Rational(7, 2)])
    assert not recheck_gravity_bound(chain, bound.certificate)


def test_k_plus_the_gravity_jacobian_is_proved_with_margin_or_refuted_at_a_50_digit_witness(arm2):
    ctx = _context(arm2)
    A = arm2.model.gravity_jacobian
    least = _least_eigenvalues(arm2, [0.0, 0.0]).min()  # the least eigenvalue of ∂τg/∂q itself
    strong = sympy.diag(*[sympy.Integer(int(-least) + 2)] * 2)
    proved = certified_gravity_shift_bound(lambda c: c.arm, lambda c: strong, lambda c: Fraction(1, 100),
                                           "K + ∂τg/∂q ⪰ εI", _never)(ctx)
    assert proved.verdict is Verdict.PROVED and proved.method.startswith("CERT")
    assert proved.margin > 0 and float(proved.margin) <= -least + 2 + 1e-9

    weak = sympy.diag(*[sympy.Integer(max(int(-least) - 1, 0))] * 2)
    refuted = certified_gravity_shift_bound(lambda c: c.arm, lambda c: weak, lambda c: Fraction(1, 100),
                                            "K + ∂τg/∂q ⪰ εI", _never)(ctx)
    assert refuted.verdict is Verdict.REFUTED
    point = [refuted.witness["configuration"][str(q)] for q in arm2.model.q]
    again = _quotient_50_digits(weak + A, arm2.model.q, point, refuted.witness["direction"])
    assert again < sympy.Rational(1, 100)


def test_a_matrix_that_is_not_diagonal_goes_to_the_cover(arm2):
    ctx = _context(arm2)
    sentinel = Result(Verdict.INCONCLUSIVE, "COVER", "the cover ran")
    coupled = sympy.Matrix([[20, 1], [1, 20]])
    result = certified_gravity_shift_bound(lambda c: c.arm, lambda c: coupled, lambda c: 0, "K + ∂τg/∂q ⪰ 0",
                                           lambda c: sentinel)(ctx)
    assert result is sentinel


def test_the_potential_hessian_is_decided_by_its_exact_schur_reduction(arm2):
    ctx = _context(arm2)
    A, n = arm2.model.gravity_jacobian, arm2.model.n
    epsilon = Fraction(1, 100)

    def hessian(K, Kp):
        return sympy.Matrix(sympy.BlockMatrix([[K + A, -K], [-K, K + Kp]]))

    least = _least_eigenvalues(arm2, [0.0, 0.0]).min()
    K, Kp = sympy.diag(*[sympy.Integer(int(-least) + 10)] * n), sympy.diag(*[sympy.Integer(30)] * n)
    proved = certified_potential_hessian(lambda c: c.arm, lambda c: K, lambda c: Kp, lambda c: epsilon,
                                         "H_SF ⪰ εI", _never)(ctx)
    assert proved.verdict is Verdict.PROVED and "Schur" in proved.message
    H = hessian(K, Kp)
    for point in np.random.default_rng(2).uniform(-np.pi, np.pi, (25, n)):
        at = dict(zip(arm2.model.q, point))
        assert np.linalg.eigvalsh(np.array(H.subs(at).evalf(), float))[0] >= float(epsilon) - 1e-12

    soft = sympy.diag(*[sympy.Integer(1)] * n)  # a joint stiffness below what gravity takes away
    refuted = certified_potential_hessian(lambda c: c.arm, lambda c: soft, lambda c: Kp, lambda c: epsilon,
                                          "H_SF ⪰ εI", _never)(ctx)
    assert refuted.verdict is Verdict.REFUTED
    point = [refuted.witness["configuration"][str(q)] for q in arm2.model.q]
    at = dict(zip(arm2.model.q, [sympy.Rational(Fraction(v)) for v in point]))
    # the witness holds for H itself: its least eigenvalue at that configuration is below ε
    assert min(sympy.N(e, 30) for e in hessian(soft, Kp).subs(at).eigenvals()) < float(epsilon)


def test_an_own_arms_constants_are_the_brackets_of_lyapcert_arm_over_the_full_circle(arm2):
    ctx = _context(arm2)
    circle = arm_from_model_table(arm_table(n=2), "<test>")
    circle = type(circle)(**{**circle.__dict__, "domain": configuration_box(circle.model.q)})
    gamma = certified_gravity_norm(lambda c: c.arm, _never)(ctx)
    expected = gamma_bracket(circle)
    assert gamma.verdict is Verdict.PROVED
    assert float(gamma.value["upper"]) == expected.upper and float(gamma.value["lower"]) == expected.lower
    inertia = certified_inertia_positive(lambda c: c.arm, "D ⪰ dI")(ctx)
    (mm,) = arm_constants(circle, names=("Mm",))
    assert inertia.verdict is Verdict.PROVED and float(inertia.value["lower"]) == mm.lower > 0
    # one certificate per constant and context: asked again, the same object answers
    assert certified_inertia_positive(lambda c: c.arm, "D ⪰ dI")(ctx).value == inertia.value


@pytest.mark.slow
def test_the_z1_like_arms_inertia_premise_is_proved_by_the_chain_certificate():
    from lyapcert.core.gainfile import load_gain_file
    from lyapcert.engine.runner import verify
    from lyapcert.registry import get_proof

    proof = get_proof("rigid-position-feedback")
    gains = load_gain_file(ROOT / "tests" / "arms" / "z1-like-rigid.toml", proof.schema, proof.id)
    results = verify(proof, gains, only={"R5", "R7"}).results
    assert results["R5"].verdict is Verdict.PROVED and results["R5"].method.startswith("CERT")
    assert results["R7"].verdict is Verdict.PROVED and float(results["R7"].value["lower"]) > 0
