"""The joint-by-joint certificate of γ = sup ‖∂τg/∂q‖₂ (models.chain_gravity, certify.gravity_certificate,
checks.gravity_enclosure), and the pieces it stands on (certify.sparse_poly, certify.arb_constants)."""

import copy
import math
import sys
from fractions import Fraction
from pathlib import Path

import flint
import mpmath
import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.certify import gravity_certificate as gc_module
from lyapcert.certify.arb_constants import arb_of
from lyapcert.certify.gravity_certificate import certify_gravity_bound, recheck_gravity_bound
from lyapcert.certify.interval import compile_float
from lyapcert.certify.sparse_poly import Poly, key_angle, key_exponents
from lyapcert.checks.gravity_enclosure import enclose_gravity_constant
from lyapcert.models.chain_gravity import gravity_chain
from lyapcert.models.chain_recursion import revolute_chain
from lyapcert.models.robot_table import arm_from_model_table

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from arm_constants import arm_table  # noqa: E402

ARM3 = Path(__file__).resolve().parent.parent / "examples" / "arm3" / "arm3.urdf"


def _arm(n=None, urdf=None, lock=None, gravity=None):
    table = {"urdf": str(urdf)} if urdf else arm_table(n=n)
    if lock:
        table["lock"] = lock
    if gravity:
        table["gravity"] = gravity
    return arm_from_model_table(table, "<test>")


def _chain(arm):
    return gravity_chain(revolute_chain(arm.description), arm.gravity)


def _model_hessian(arm):
    n = arm.model.n
    evaluate = compile_float(list(arm.model.gravity_jacobian), list(arm.model.q))
    return lambda q: np.array([float(np.asarray(v)) for v in evaluate(*q)]).reshape(n, n)


@pytest.mark.parametrize("case", [dict(n=3), dict(n=5), dict(urdf=ARM3), dict(urdf=ARM3, lock={"elbow": "1/2"}),
                                  dict(urdf=ARM3, gravity=["3/2", "-1", "-9"])])
def test_the_gravity_recursion_is_the_model_gravity_jacobian(case):
    arm = _arm(**case)
    chain, H = _chain(arm), _model_hessian(arm)
    for q in np.random.default_rng(11).uniform(-4, 4, (20, arm.model.n)):
        exact = H(q)
        assert np.abs(chain.hessian(q)[0] - exact).max() <= 1e-12 * max(1.0, np.abs(exact).max())


def _local_states(chain, num, q, v):
    """The variables of every local form f_k along the configuration q and direction v (see the module)."""
    steps = chain._floats
    n = chain.n
    E = [s[0] + math.cos(q[k]) * s[1] + math.sin(q[k]) * s[2] for k, s in enumerate(steps)]
    g0 = np.array(sympy.Matrix(chain.gravity).evalf(20).tolist(), float)[:, 0]
    g, omega, vector, w = [], [], g0, np.zeros(3)
    for k in range(n):
        vector = E[k] @ vector
        w = E[k] @ w + steps[k][3][:, 0] * v[k]
        g.append(vector)
        omega.append(w)
    mass_after = np.cumsum([s[6] for s in steps][::-1])[::-1]
    h = [None] * n
    h[n - 1] = steps[n - 1][5][:, 0]
    for k in range(n - 2, -1, -1):
        h[k] = steps[k][5][:, 0] + E[k + 1].T @ h[k + 1] + mass_after[k + 1] * steps[k + 1][4][:, 0]
    states = []
    for k in range(n):
        x = np.zeros(11)
        x[0:3] = 0 if k == 0 else omega[k - 1]
        x[3] = v[k]
        x[4:7] = (g0 if k == 0 else g[k - 1]) / np.linalg.norm(g0)
        if k < n - 1:
            turned = E[k].T @ h[k]
            x[7:10] = turned / num.scale[k]
            y = (steps[k][0] + steps[k][1]) @ turned  # E_k(0) h̃ = h_k turned about a_k
            a = steps[k][3][:, 0]
            x[10] = np.linalg.norm(y - (a @ y) * a) / num.scale[k]
        states.append(x)
    return states


def _evaluate(poly: Poly, x, theta, decisions):
    total = 0.0
    for key, coefficients in poly.terms.items():
        exponents = key_exponents(key, 11)
        kind, half = key_angle(key)
        monomial = np.prod([x[i] ** p for i, p in enumerate(exponents)])
        angle = math.cos(half * theta / 2) if kind == "c" else math.sin(half * theta / 2)
        total += sum(c * (1.0 if var is None else decisions[var]) for var, c in coefficients.items()) * monomial * angle
    return total


@pytest.fixture(scope="module")
def arm3_forms():
    arm = _arm(urdf=ARM3)
    chain = _chain(arm)
    out = {}
    for sign in (1, -1):
        num = gc_module._Numbers(chain, exact=False)
        layout = gc_module._layout(num)
        out[sign] = (num, layout, gc_module._forms(num, sign, layout))
    return arm, chain, out


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), sign=st.sampled_from([1, -1]))
def test_the_local_forms_telescope_to_the_claim_for_any_storage_and_multipliers(arm3_forms, seed, sign):
    """Σ_k f_k = γ|v|² − s·vᵀ(∂τg/∂q)v along every configuration and direction, whatever the storage and the free
    multipliers hold: the identity the certificate's conclusion rests on."""
    arm, chain, forms = arm3_forms
    num, layout, local = forms[sign]
    rng = np.random.default_rng(seed)
    decisions = rng.normal(size=layout.multiplier_end) * 3
    q, v = rng.uniform(-4, 4, chain.n), rng.normal(size=chain.n)
    total = sum(_evaluate(form.f, x, q[k], decisions) for k, (form, x) in
                enumerate(zip(local, _local_states(chain, num, q, v))))
    expected = decisions[0] * float(v @ v) - sign * float(v @ chain.hessian(q)[0] @ v)
    assert total == pytest.approx(expected, rel=1e-9, abs=1e-9 * max(1.0, abs(decisions).max()))


def test_every_true_local_state_lies_in_the_sets_the_forms_are_proved_on(arm3_forms):
    """The sphere, the torus, ρ̂ ≥ 0 and the scales |ĝ_i|, |ĥ_i|, ρ̂ ≤ 1 hold at every configuration: the proof
    bounds the forms only there."""
    arm, chain, forms = arm3_forms
    num, layout, local = forms[1]
    rng = np.random.default_rng(5)
    for _ in range(3000):
        q = rng.uniform(-np.pi, np.pi, chain.n)
        for k, x in enumerate(_local_states(chain, num, q, np.zeros(chain.n))):
            assert np.abs(x[4:]).max() <= 1 + 1e-12
            for condition, _ in local[k].constraints:
                assert _evaluate(condition, x, q[k], {}) >= -1e-12


@pytest.fixture(scope="module")
def arm3_bounds(arm3_forms):
    from lyapcert.core.offline import recording

    arm, chain, _ = arm3_forms
    with recording() as log:
        bounds = {sign: certify_gravity_bound(chain, sign) for sign in (1, -1)}
    return arm, chain, bounds, log


def test_the_certified_bounds_hold_at_every_sampled_configuration_and_are_tight(arm3_bounds):
    arm, chain, bounds, _ = arm3_bounds
    assert all(b.status == "proved" for b in bounds.values())
    points = np.random.default_rng(2).uniform(-np.pi, np.pi, (20000, chain.n))
    eigenvalues = np.linalg.eigvalsh(chain.hessian(points))
    top, bottom = eigenvalues[:, -1].max(), (-eigenvalues[:, 0]).max()
    assert top <= bounds[1].bound and bottom <= bounds[-1].bound
    # the certificate is close: within 2e-4 of the best of 20 000 samples (the searched extreme is closer still;
    # the Gram floor 1e-5 alone raises arm3's bound by about 1e-5 relative)
    assert bounds[1].bound <= top * (1 + 2e-4) and bounds[-1].bound <= bottom * (1 + 2e-4)


def test_a_stored_certificate_rechecks_and_a_forged_one_does_not(arm3_bounds):
    arm, chain, bounds, _ = arm3_bounds
    certificate = bounds[1].certificate
    assert recheck_gravity_bound(chain, certificate)
    lowered = copy.deepcopy(certificate)
    smaller = repr(float(certificate["gamma"]) * (1 - 1e-3))
    lowered["gamma"], lowered["decisions"][0] = smaller, smaller
    assert not recheck_gravity_bound(chain, lowered)
    moved = copy.deepcopy(certificate)
    moved["grams"][1][0][0][0] = repr(float(moved["grams"][1][0][0][0]) + 1e-3)
    assert not recheck_gravity_bound(chain, moved)
    storage = copy.deepcopy(certificate)
    storage["decisions"][3] = repr(float(storage["decisions"][3]) + 1e-3)
    assert not recheck_gravity_bound(chain, storage)
    other_side = copy.deepcopy(certificate)
    other_side["sign"] = -1
    assert not recheck_gravity_bound(chain, other_side)
    mismatched = copy.deepcopy(certificate)
    mismatched["gamma"] = repr(float(certificate["gamma"]) * 2)  # γ stated apart from the one the forms hold
    assert not recheck_gravity_bound(chain, mismatched)


def test_a_heavier_arm_is_not_proved_by_the_lighter_arms_certificate(arm3_bounds, tmp_path):
    arm, chain, bounds, _ = arm3_bounds
    path = tmp_path / "heavier.urdf"
    path.write_text(ARM3.read_text().replace('<mass value="1.5"/>', '<mass value="3.0"/>'))
    heavy_chain = _chain(_arm(urdf=path))
    assert np.linalg.eigvalsh(heavy_chain.hessian(np.zeros(chain.n)))[-1] != pytest.approx(
        np.linalg.eigvalsh(chain.hessian(np.zeros(chain.n)))[-1])
    assert not recheck_gravity_bound(heavy_chain, bounds[1].certificate)


def test_offline_a_logged_certificate_is_replayed_through_the_checks_and_never_solved(arm3_bounds, monkeypatch):
    import cvxpy

    from lyapcert.core.offline import offline

    arm, chain, bounds, log = arm3_bounds
    assert [entry["certificate"] for entry in log] == [bounds[1].certificate, bounds[-1].certificate]

    def no_solver(*args, **kwargs):
        raise AssertionError("an SDP was solved offline")

    monkeypatch.setattr(cvxpy.Problem, "solve", no_solver)
    with offline([], copy.deepcopy(log)):
        again = certify_gravity_bound(chain, 1)
    assert again.status == "proved" and again.bound == bounds[1].bound
    forged = copy.deepcopy(log[0])
    forged["certificate"]["gamma"] = forged["certificate"]["decisions"][0] = repr(bounds[1].bound * 0.99)
    with offline([], [forged]):
        assert certify_gravity_bound(chain, 1).status == "inconclusive"
    with offline([], [copy.deepcopy(log[0])]):  # logged for the other sign's problem
        assert certify_gravity_bound(chain, -1).status == "inconclusive"


def test_the_enclosure_brackets_the_searched_extreme_of_the_model(arm3_bounds, monkeypatch):
    from lyapcert.checks import gravity_enclosure

    monkeypatch.setattr(gravity_enclosure, "COVER_COORDINATES", 0)  # the certificate, not arm3's covers
    arm, chain, bounds, _ = arm3_bounds
    enclosure = enclose_gravity_constant(arm, relative_gap=1e-3)
    assert enclosure.method == "chain" and enclosure.status == "proved"
    H = _model_hessian(arm)
    at = np.array(enclosure.argmax)
    assert np.all(np.asarray(arm.domain.float_bounds[0]) <= at) and np.all(at <= np.asarray(arm.domain.float_bounds[1]))
    value = np.abs(np.linalg.eigvalsh(H(at))).max()
    assert enclosure.lower <= value <= enclosure.upper
    assert enclosure.upper == max(b.bound for b in bounds.values())


def test_a_prismatic_arm_takes_the_covers(tmp_path):
    path = tmp_path / "prismatic.urdf"
    path.write_text(ARM3.read_text().replace('<joint name="elbow" type="revolute">', '<joint name="elbow" type="prismatic">'))
    arm = _arm(urdf=path)
    enclosure = enclose_gravity_constant(arm, relative_gap=1e-2)
    assert enclosure.method != "chain" and enclosure.lower <= enclosure.upper


# ---------------------------------------------------------------------------------------------- the pieces

_angles = st.sampled_from([("c", 0), ("c", 1), ("s", 1), ("c", 2), ("s", 2), ("c", 3), ("s", 4)])


@st.composite
def _polys(draw):
    poly = Poly(3)
    for _ in range(draw(st.integers(1, 4))):
        exponents = draw(st.lists(st.integers(0, 2), min_size=3, max_size=3))
        kind, half = draw(_angles)
        term = Poly.angle(3, kind, half, draw(st.floats(-3, 3)))
        for i, e in enumerate(exponents):
            for _ in range(e):
                term = term * Poly.variable(3, i)
        poly.add(term)
    return poly


def _value(poly, x, theta):
    total = 0.0
    for key, coefficients in poly.terms.items():
        exponents = key_exponents(key, 3)
        kind, half = key_angle(key)
        angle = math.cos(half * theta / 2) if kind == "c" else math.sin(half * theta / 2)
        total += coefficients[None] * np.prod([x[i] ** p for i, p in enumerate(exponents)]) * angle
    return total


@settings(max_examples=200, deadline=None)
@given(a=_polys(), b=_polys(), x=st.lists(st.floats(-2, 2), min_size=3, max_size=3), theta=st.floats(-7, 7))
def test_a_product_of_sparse_polynomials_evaluates_to_the_product_of_their_values(a, b, x, theta):
    assert _value(a * b, x, theta) == pytest.approx(_value(a, x, theta) * _value(b, x, theta), rel=1e-9, abs=1e-9)
    assert _value(a + b, x, theta) == pytest.approx(_value(a, x, theta) + _value(b, x, theta), rel=1e-12, abs=1e-12)


_rationals = st.fractions(min_value=-5, max_value=5, max_denominator=1000)


@settings(max_examples=200, deadline=None)
@given(p=_rationals, r=_rationals, s=st.fractions(min_value=0, max_value=9, max_denominator=50))
def test_an_arb_enclosure_holds_the_exact_constant(p, r, s):
    P, R, S = (sympy.Rational(x.numerator, x.denominator) for x in (p, r, s))
    expression = sympy.cos(P) * sympy.sin(R) + sympy.sqrt(S) * sympy.pi - (P - R) ** 3 + sympy.cos(P + R) ** 2
    ball = arb_of(expression)
    mpmath.mp.dps = 60
    exact = mpmath.mpf(sympy.N(expression, 60))
    lower, upper = Fraction(float(ball.lower())), Fraction(float(ball.upper()))
    assert ball.rad() < 1e-30 * max(1, abs(float(exact)))
    assert float(ball.lower()) - 1e-15 <= float(exact) <= float(ball.upper()) + 1e-15
    assert flint.arb(str(mpmath.nstr(exact, 50))).overlaps(ball)


def test_an_arb_enclosure_of_a_square_holding_zero_is_not_nan():
    assert arb_of((sympy.Rational(1, 3) - sympy.Rational(1, 3)) ** 2).is_finite()
    assert arb_of((sympy.cos(1) - sympy.cos(1)) ** 2).is_finite()
