"""Paper 001 (6-DOF parallel force/position control): the reconstruction against the physical loop, the
equilibrium structure, (11) ⇒ P ≻ 0, the exact obstruction of the printed P, Routh–Hurwitz of A_r and the
candidate certificate, both ways."""

from fractions import Fraction

import numpy as np
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.core.gainfile import load_gain_file, parse_gain_document
from lyapcert.core.obligation import Context
from lyapcert.papers.pfp.model_checks import closed_loop_form, equilibrium_set, equilibrium_uniqueness
from lyapcert.papers.pfp.negativity import gains_meet_counterparts
from lyapcert.papers.pfp.positivity import condition11, condition11_implies_P, condition11_satisfiable
from lyapcert.papers.pfp.reductions import SYM, obstruction_identity, tilt, translational
from lyapcert.models.quaternion import from_axis_angle, qmul, rational_axis_rotation, rotation, sym_qmul, sym_rotation
from lyapcert.exact.rational import verify_psd_certificate
from lyapcert.registry import gains_dir, get_proof
from lyapcert.core.results import Verdict

G_A = {"k_DR": 2, "k_DP": 40, "k_PR": 8, "k_PP": 100, "k_FR": "1/2", "k_FP": "1/2", "k_IR": 2, "k_IP": 5}
G_B = {"k_DR": 12, "k_DP": 40, "k_PR": 8, "k_PP": 100, "k_FR": 1, "k_FP": 1, "k_IR": "1/2", "k_IP": 1}


def _context(proof_id="pfp-theorem", **sections):
    proof = get_proof(proof_id)
    document = {"proof": proof_id, "name": "test", **sections}
    gains = parse_gain_document(document, proof.schema, proof.id)
    return Context(proof=proof, gains=gains, objects=proof.build(gains, None))


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2), st.floats(-3.1, 3.1))
def test_rational_axis_rotation_is_exactly_unit_and_close_to_the_angle(axis, angle):
    q, error = rational_axis_rotation(axis, angle)
    assert sum(v * v for v in q) == 1
    assert error < 4e-9  # |t − p/q| < 1/max_denominator, and the angle is 4·atan(t)
    R = rotation(np.array([float(v) for v in q]))
    expected = rotation(from_axis_angle(np.eye(3)[axis], angle))
    assert np.abs(R - expected).max() <= 2 * error + 1e-12


def test_rotation_of_a_product_is_the_product_of_rotations_numerically():
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(2, 4))
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    assert np.allclose(rotation(qmul(a, b)), rotation(a) @ rotation(b), atol=1e-14)
    exact = sym_rotation(sym_qmul([sympy.Rational(1, 2)] * 4, [sympy.Rational(1, 2)] * 4))
    assert exact * exact.T == sympy.eye(3)


def test_reconstruction_is_exact_under_the_product_reading_and_fails_exactly_where_the_controller_flips():
    ctx = _context(gains=G_A)
    product = closed_loop_form("eta_hat", "eps_hat", "product", samples=200)(ctx)
    assert product.verdict is Verdict.PROVED
    shortest = closed_loop_form("eta_hat", "eps_hat", "shortest", samples=200)(ctx)
    assert shortest.verdict is Verdict.REFUTED
    # the witness is an exact rational state where the controller flips q̃ (η̃ < 0) and a residual row is not 0
    assert sympy.Rational(shortest.witness["η̃ = (q̂ ⊗ q̃∞)₀"]) < 0
    assert shortest.witness["controller's q̃"].startswith("−")
    assert any(v != "0" for v in shortest.witness["residual ν-row·D"] + shortest.witness["residual s-row"])
    assert all(v["mismatch set = {η̃ < 0}"] for v in shortest.details["random states"].values())
    one = closed_loop_form("one", "eps_hat", "product", samples=50)(ctx)
    assert one.verdict is Verdict.REFUTED  # η̂ → 1 leaves k_PR(1 − η̂)ε̃∞ in the ν-row


def test_origin_is_not_isolated_and_the_witness_is_an_exact_equilibrium():
    ctx = _context(gains=G_A)
    result = equilibrium_set(ctx)
    assert result.verdict is Verdict.REFUTED and result.value == 6
    z = [sympy.Rational(v) for v in result.witness["z"]]
    F, _, _ = ctx.loop.sym_F(z, sympy.Integer(1))
    assert any(v != 0 for v in z) and F * sympy.Matrix(z) == sympy.zeros(24, 1)


def test_E2_has_a_second_reachable_equilibrium_and_E1_does_not():
    assert equilibrium_uniqueness(_context(gains=G_A)).verdict is Verdict.REFUTED
    assert equilibrium_uniqueness(_context(gains=G_A, environment={"name": "E1"})).verdict is Verdict.PROVED


def test_condition11_implies_P_for_the_printed_Lambda_and_not_for_the_swapped_one():
    ctx = _context(gains=G_A)
    printed = condition11_implies_P("printed", samples=3000)(ctx)
    assert printed.verdict is Verdict.PROVED
    swap = condition11_implies_P("swap", samples=3000)(ctx)
    assert swap.verdict is Verdict.REFUTED
    assert Fraction(swap.witness["xᵀPx"]) <= 0 and swap.witness["(11) holds exactly"]


def test_condition11_is_unsatisfiable_for_G_A_and_the_Pi_found_for_G_B_satisfies_it_exactly():
    a = condition11_satisfiable(_context(gains=G_A))
    assert a.verdict is Verdict.REFUTED and a.margin < 0
    ctx = _context(gains=G_B)
    b = condition11_satisfiable(ctx)
    assert b.verdict is Verdict.PROVED
    pi = b.details["Π found"]
    assert all(v > 0 for v in condition11(ctx.loop.body.lambda_max, ctx.loop.gains, pi["beta"], pi["delta"],
                                          pi["rho"]).values())


@settings(max_examples=200, deadline=None)
@given(*[st.floats(1e-3, 1e3) for _ in range(9)], st.floats(0, 1e2))
def test_obstruction_minor_is_negative_for_every_positive_setting_with_gamma_nonnegative(m, k, kD, kP, kF, kI, rho,
                                                                                         delta, lam, gamma):
    for red in (translational(), tilt()):
        values = {SYM["m"]: m, SYM["k"]: k, SYM["k_D"]: kD, SYM["k_P"]: kP, SYM["k_F"]: kF, SYM["k_I"]: kI,
                  SYM["rho"]: rho, SYM["beta"]: rho, SYM["delta"]: delta, SYM["lam"]: lam, SYM["gamma"]: gamma,
                  SYM["eta"]: 0.5}
        minor = float(red.Q.extract([0, 2], [0, 2]).det().subs(values))
        scale = max(1.0, float(sum(abs(e.subs(values)) for e in red.Q.extract([0, 2], [0, 2]))) ** 2)
        assert minor < 1e-9 * scale


def test_obstruction_identity_holds_exactly():
    for red in (translational(), tilt()):
        assert obstruction_identity(red)["remainder has only positive terms"]


def test_routh_hurwitz_of_A_r_both_ways():
    assert gains_meet_counterparts(_context(gains=G_A)).verdict is Verdict.PROVED
    bad = gains_meet_counterparts(_context(gains={**G_A, "k_IP": 40}))
    assert bad.verdict is Verdict.REFUTED and bad.margin < 0


def test_candidate_certificate_rechecks_exactly_and_fails_when_A_r_is_unstable():
    from lyapcert.papers.pfp.candidate import candidate_sdp

    ctx = _context("pfp-candidate", gains=G_A, candidate={"grid": 3})
    result = candidate_sdp(ctx)
    assert result.verdict is Verdict.PROVED and result.margin > 0
    assert result.certificates and all(verify_psd_certificate(c) for c in result.certificates)
    bad = candidate_sdp(_context("pfp-candidate", gains={**G_A, "k_IP": 40}, candidate={"grid": 3}))
    assert bad.verdict is Verdict.REFUTED


def test_shipped_pfp_sets_cover_proved_and_refuted_for_the_gain_dependent_obligations():
    expected = {}
    for path in sorted(gains_dir().glob("pfp-*.toml")):
        proof = get_proof(path.name.split(".")[0])
        gains = load_gain_file(path, proof.schema, proof.id)
        for oid, verdict in gains.expected.items():
            expected.setdefault((proof.id, oid), set()).add(verdict)
    for key in [("pfp-theorem", "O13"), ("pfp-theorem", "O14"), ("pfp-theorem", "O19-gains"),
                ("pfp-candidate", "O23"), ("pfp-theorem", "O21-M")]:
        assert {Verdict.PROVED, Verdict.REFUTED} <= expected[key], key


def test_positivity_for_all_orientations_needs_gamma_nonzero():
    from lyapcert.papers.pfp.positivity import condition11_implies_P, positivity_all_orientations

    ctx = _context(gains=G_B, constants={"beta": 2, "gamma": 0, "delta": "1/2", "rho": "21/2"})
    ctx.results["O12-printed"] = condition11_implies_P("printed", samples=200)(ctx)
    assert positivity_all_orientations(ctx).verdict is Verdict.REFUTED  # the w̃ block of P is zero


def test_grid_problems_from_the_one_derivation_equal_those_built_at_each_point():
    """The LMI data evaluated from the loop's one parametric derivation are, Fraction for Fraction, what
    AffineMatrix.from_sympy reads from the matrices built symbolically at the grid point."""
    from lyapcert.certify.lmi import AffineMatrix
    from lyapcert.papers.pfp import local_lmi as L
    from lyapcert.papers.pfp.lyapunov import PParams, printed_params, sym_P

    loop = _context(gains=G_B).loop

    def direct(P, variables, space, positivity, extra=()):
        blocks = tuple(AffineMatrix.from_sympy(label, M, variables)
                       for label, M in L._matrices(loop, P, space, positivity, extra))
        return L.LmiProblem(tuple(str(v) for v in variables), blocks, None,
                            bounds={str(v): (L.LOWER, None) for v in variables})

    for gamma in (Fraction(1, 1000), Fraction(-7, 3), Fraction(25, 2)):
        for Lambda, space, positivity, with11 in (("printed", "R24", "R24", True), ("swap", "M", "M", False)):
            P = sym_P(loop, printed_params(L.BETA, sympy.Rational(gamma.numerator, gamma.denominator), L.DELTA, L.RHO,
                                           Lambda))
            extra = L.condition11_blocks(loop) if with11 else ()
            assert L.printed_problem(loop, gamma, Lambda=Lambda, space=space, positivity=positivity,
                                     with11=with11) == direct(P, (L.BETA, L.DELTA, L.RHO), space, positivity, extra)
    b, r, dR, dP, lR, lP = L.CANDIDATE_VARIABLES
    for gR, gP in L.candidate_grid(2):
        P = sym_P(loop, PParams(b, r, dR, dP, lR, lP, sympy.Rational(gR.numerator, gR.denominator),
                                sympy.Rational(gP.numerator, gP.denominator)))
        assert L.candidate_problem(loop, gR, gP) == direct(P, L.CANDIDATE_VARIABLES, "M", "M")


def test_numeric_P_is_exactly_symmetric_and_its_upper_triangle_is_the_printed_P():
    from lyapcert.papers.pfp.lyapunov import numeric_P, sym_P

    ctx = _context(gains=G_B)
    loop, params = ctx.loop, ctx.setting.params
    rng = np.random.default_rng(7)
    raw = rng.standard_normal((5, 6, 6))
    D = raw @ np.swapaxes(raw, -1, -2) + 6 * np.eye(6)
    D[..., 1, 0] += 1e-9  # symmetric only up to rounding, as D(R) is: the upper triangle defines P
    P = numeric_P(loop, params, D)
    assert np.array_equal(P, np.swapaxes(P, -1, -2))
    assert np.array_equal(np.triu(P[..., 0:6, 0:6]), np.triu(2 * D))
    exact = np.array(sym_P(loop, params, sympy.Matrix(D[0])).tolist(), dtype=float)
    assert np.allclose(np.triu(P[0]), np.triu(exact), rtol=1e-12, atol=1e-12)


def test_grid_problem_data_must_be_rational_polynomials():
    import pytest

    from lyapcert.core.errors import ModelError
    from lyapcert.papers.pfp import local_lmi as L

    for bad in (sympy.Float("0.1") * L.BETA, sympy.sqrt(2) * L.BETA, L.BETA * L.DELTA, sympy.sin(L.GAMMA)):
        with pytest.raises(ModelError, match="LMI bad"):
            L._ParametricProblem.derive([("bad", sympy.Matrix([[bad]]))], (L.BETA, L.DELTA, L.RHO), (L.GAMMA,))
    with pytest.raises(ModelError, match="not symmetric"):
        L._ParametricProblem.derive([("bad", sympy.Matrix([[1, L.BETA], [0, 1]]))], (L.BETA,), (L.GAMMA,))
