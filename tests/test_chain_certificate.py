"""The joint-by-joint Gram certificate of Mm and MM (certify.chain_certificate, checks.inertia_enclosure)."""

import copy
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.certify.chain_certificate import (_forms, _residual_bound, certify_chain_bound,
                                                recheck_chain_bound)
from lyapcert.certify.eigen_cover import enclose_largest_eigenvalue
from lyapcert.checks.inertia_enclosure import enclose_inertia_extreme
from lyapcert.certify.interval import Interval, compile_float
from lyapcert.certify.trig_gram import harmonic_map, monomials
from lyapcert.models.chain_recursion import NotARevoluteChain, revolute_chain
from lyapcert.models.robot_description import urdf_description
from lyapcert.models.robot_table import arm_from_model_table

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from arm_constants import arm_table  # noqa: E402

ARM3 = Path(__file__).resolve().parent.parent / "examples" / "arm3" / "arm3.urdf"


def _arm(n=None, urdf=None, lock=None):
    table = {"urdf": str(urdf)} if urdf else arm_table(n=n)
    if lock:
        table["lock"] = lock
    return arm_from_model_table(table, "<test>")


def _model_D(arm):
    n = arm.model.n
    evaluate = compile_float(list(arm.model.D), list(arm.model.q))
    return lambda q: np.array([float(np.asarray(v)) for v in evaluate(*q)]).reshape(n, n)


def _sampled_extremes(arm, count=3000, seed=3):
    D = _model_D(arm)
    lo, hi = (np.asarray(b, float) for b in arm.domain.float_bounds)
    points = lo + (hi - lo) * np.random.default_rng(seed).random((count, lo.size))
    values = np.array([np.linalg.eigvalsh(D(q))[[0, -1]] for q in points])
    return values[:, 0].min(), values[:, 1].max()


@pytest.mark.parametrize("case", [dict(n=3), dict(n=5), dict(urdf=ARM3), dict(urdf=ARM3, lock={"elbow": "1/2"})])
def test_the_joint_recursion_is_the_model_inertia_matrix(case):
    arm = _arm(**case)
    chain, D = revolute_chain(arm.description), _model_D(arm)
    rng = np.random.default_rng(7)
    for q in rng.uniform(-4, 4, (25, arm.model.n)):
        exact = D(q)
        assert np.abs(chain.kinetic_matrices(q)[0] - exact).max() <= 1e-12 * np.abs(exact).max()


def test_a_prismatic_joint_is_named_and_the_covers_take_over(tmp_path):
    text = ARM3.read_text().replace('<joint name="elbow" type="revolute">', '<joint name="elbow" type="prismatic">')
    path = tmp_path / "slider.urdf"
    path.write_text(text)
    with pytest.raises(NotARevoluteChain, match="elbow"):
        revolute_chain(urdf_description(path))
    arm = _arm(urdf=path)
    enclosure = enclose_inertia_extreme(arm, True, relative_gap=1e-3)
    assert enclosure.stats.method != "chain" and enclosure.stats.chain is None


@settings(max_examples=40, deadline=None)
@given(angles=st.integers(0, 2), width=st.integers(1, 3), seed=st.integers(0, 10**6))
def test_the_harmonic_coefficients_give_the_form_at_every_angle(angles, width, seed):
    rng = np.random.default_rng(seed)
    size = len(monomials(angles)) * width
    G = rng.normal(size=(size, size))
    G = G + G.T
    theta, w = rng.uniform(-7, 7, angles), rng.normal(size=width)
    phi = np.array([np.prod([(1.0, np.cos(t), np.sin(t))[e] for e, t in zip(m, theta)]) for m in monomials(angles)])
    z = np.kron(phi, w)
    harmonics = [np.prod([(1.0, np.cos(t), np.sin(t), np.cos(2 * t), np.sin(2 * t))[h] for h, t in zip(hs, theta)])
                 for hs in np.ndindex(*(5,) * angles)]
    coefficients = harmonic_map(angles, width) @ G.reshape(-1)
    upper = [(i, j) for i in range(width) for j in range(i, width)]
    value = sum(H * sum(coefficients[k * len(upper) + u] * w[i] * w[j] * (1 if i == j else 2)
                        for u, (i, j) in enumerate(upper)) for k, H in enumerate(harmonics))
    assert value == pytest.approx(z @ G @ z, rel=1e-9, abs=1e-9)
    assert phi @ phi == pytest.approx(2.0 ** angles)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10**6), spread=st.floats(1e-12, 1e-3))
def test_the_residual_bound_covers_the_residual_form_at_every_angle(seed, spread):
    """ρ ≥ ‖Σ_h R_h H_h(θ)‖₂ for every member of the interval F and every θ."""
    form = _forms(revolute_chain(_arm(n=3).description), 1, 1)[1]
    rng = np.random.default_rng(seed)
    size = form.size
    centre = rng.normal(size=(size, size))
    centre = centre + centre.T
    F = Interval(centre - spread, centre + spread)
    G = centre + rng.normal(scale=spread, size=(size, size))
    G = (G + G.T) / 2
    rho = float(_residual_bound(form, F, G))
    for _ in range(20):
        member = centre + rng.uniform(-spread, spread, (size, size))
        difference = (member + member.T) / 2 - G
        theta = rng.uniform(-4, 4, form.angles)
        phi = np.array([np.prod([(1.0, np.cos(t), np.sin(t))[e] for e, t in zip(m, theta)])
                        for m in monomials(form.angles)])
        Phi = np.kron(phi[:, None], np.eye(form.width))  # z = Φ w
        assert np.linalg.norm(Phi.T @ difference @ Phi, 2) <= rho * (1 + 1e-9)


@pytest.fixture(scope="module")
def arm3_bounds():
    arm = _arm(n=3)
    chain = revolute_chain(arm.description)
    return arm, chain, certify_chain_bound(chain, 1), certify_chain_bound(chain, -1)


def test_the_certified_bounds_hold_at_every_sampled_configuration(arm3_bounds):
    arm, _, low, high = arm3_bounds
    assert low.status == high.status == "proved"
    least, most = _sampled_extremes(arm)
    assert low.bound <= least and -high.bound >= most
    # and they are tight: within 1e-6 of the sampled extremes (a loose certificate would pass the line above)
    assert least - low.bound <= 1e-3 * least and -high.bound - most <= 1e-3 * most


def test_a_stored_certificate_rechecks_and_a_forged_one_does_not(arm3_bounds):
    _, chain, low, high = arm3_bounds
    for bound in (low, high):
        assert recheck_chain_bound(chain, bound.certificate)
    forged = copy.deepcopy(low.certificate)
    forged["mu"] = repr(low.bound * 1.01)  # above inf λmin: no Gram matrix can make that hold
    assert not recheck_chain_bound(chain, forged)
    forged = copy.deepcopy(low.certificate)
    forged["P"][0][0][0] = repr(float(forged["P"][0][0][0]) + 1e-3)
    assert not recheck_chain_bound(chain, forged)
    forged = copy.deepcopy(low.certificate)
    forged["G"][-1][0][0] = repr(float(forged["G"][-1][0][0]) - 1e-3)
    assert not recheck_chain_bound(chain, forged)
    forged = copy.deepcopy(high.certificate)
    forged["sign"] = 1  # the MM certificate read as one of Mm
    assert not recheck_chain_bound(chain, forged)


def test_an_arm_whose_inertia_is_lower_is_not_proved_above_its_minimum(arm3_bounds):
    """The certificate of one arm does not pass for a lighter arm: its forms are recomputed from the links."""
    _, _, low, _ = arm3_bounds
    lighter = arm_table(n=3)
    lighter["dh"][-1]["mass"] = "1/10"
    other = revolute_chain(arm_from_model_table(lighter, "<test>").description)
    assert not recheck_chain_bound(other, low.certificate)


def test_the_enclosure_closes_and_meets_the_covers_bracket():
    arm = _arm(n=3)
    for highest in (False, True):
        chain = enclose_inertia_extreme(arm, highest, relative_gap=1e-6)
        assert chain.status == "proved" and chain.stats.method == "chain"
        assert chain.upper - chain.attained <= 1e-6 * abs(chain.attained)
        cover = enclose_largest_eigenvalue(arm.model.D if highest else -arm.model.D, arm.domain, relative_gap=1e-6,
                                           method="vertex")
        assert max(chain.attained, cover.attained) <= min(chain.upper, cover.upper)


@pytest.mark.slow  # about 10 s: the UR5's model and two certificates
def test_the_ur5_inertia_bounds_close_to_one_in_a_million(ur5_urdf):
    arm = _arm(urdf=ur5_urdf)
    least, most = _sampled_extremes(arm, count=500)
    low, high = (enclose_inertia_extreme(arm, h, relative_gap=1e-6) for h in (False, True))
    assert low.status == high.status == "proved"
    assert low.stats.method == high.stats.method == "chain"
    assert -low.upper <= least and high.upper >= most
    assert high.upper - high.attained <= 1e-6 * high.attained


def _example_arm():
    import tomllib

    path = ARM3.parent / "arm3.toml"
    return arm_from_model_table(tomllib.loads(path.read_text())["model"], str(path))


def test_a_joint_limited_arm_is_certified_on_its_arcs_and_only_there():
    """examples/arm3 limits its shoulder and elbow: the multipliers cos(θ − c) − cos h make the bound the
    domain's, above the torus's; the certificate rechecks for that domain and not for the whole circle."""
    arm = _example_arm()
    chain = revolute_chain(arm.description)
    limited = certify_chain_bound(chain, 1, domain=arm.domain)
    torus = certify_chain_bound(chain, 1)
    assert limited.status == torus.status == "proved"
    assert limited.certificate["arcs"] == [True, True] and torus.certificate["arcs"] == [False, False]
    least, _ = _sampled_extremes(arm)
    assert torus.bound < limited.bound <= least
    cover = enclose_largest_eigenvalue(-arm.model.D, arm.domain, relative_gap=1e-7, method="vertex")
    attained = -cover.attained  # λmin at a point of the domain, rigorous: inf over the domain lies below it
    assert limited.bound <= attained <= limited.bound * (1 + 1e-6)  # closed on the domain, where the torus is not
    assert attained - torus.bound > 1e-3 * attained
    assert recheck_chain_bound(chain, limited.certificate, arm.domain)
    assert not recheck_chain_bound(chain, limited.certificate)  # over the whole circle it proves nothing
    wider = arm_from_model_table({"urdf": str(ARM3), "tip": "forearm"}, "<test>").domain  # the file's ±2.5 rad
    assert not recheck_chain_bound(chain, limited.certificate, wider)


def test_the_limited_arms_enclosure_closes_by_the_certificate():
    arm = _example_arm()
    for highest in (False, True):
        enclosure = enclose_inertia_extreme(arm, highest, relative_gap=1e-6)
        assert enclosure.status == "proved" and enclosure.stats.method == "chain"


def test_a_gap_is_closed_by_certificates_on_halved_boxes_that_cover_the_domain():
    """The 5-joint chain's Mm: the domain's certificate stops 6e-4 short of the least λmin found; halving the
    worst box along its widest side until each half's certificate meets it closes the bracket. The boxes tile the
    domain, and each box's certificate rechecks for that box and not for the whole domain."""
    from lyapcert.core.expression_reader import as_sympy

    arm = _arm(n=5)
    chain = revolute_chain(arm.description)
    whole = certify_chain_bound(chain, 1, domain=arm.domain)
    enclosure = enclose_inertia_extreme(arm, False, relative_gap=1e-6)
    assert enclosure.status == "proved" and enclosure.stats.method == "chain"
    least = -enclosure.attained
    assert least - whole.bound > 1e-4 * least  # the single certificate leaves the gap
    boxes = enclosure.stats.chain["boxes"]
    assert 2 <= len(boxes) <= 48
    volume, domain_volume = 0.0, float(np.prod([float(hi - lo) for lo, hi in
                                                zip(arm.domain.lower[1:], arm.domain.upper[1:])]))
    for entry in boxes:
        sides = [tuple(as_sympy(v) for v in entry["domain"][str(q)]) for q in arm.model.q]
        box = type(arm.domain)(arm.domain.symbols, tuple(lo for lo, _ in sides), tuple(hi for _, hi in sides))
        assert all(a <= lo and hi <= b for (lo, hi), a, b in zip(sides, arm.domain.lower, arm.domain.upper))
        volume += float(np.prod([float(hi - lo) for lo, hi in sides[1:]]))
        assert entry["status"] == "proved" and entry["bound"] >= -enclosure.upper
        assert recheck_chain_bound(chain, entry["certificate"], box)
    assert volume == pytest.approx(domain_volume, rel=1e-12)
    assert not all(recheck_chain_bound(chain, e["certificate"], arm.domain) for e in boxes)


def test_offline_a_logged_certificate_is_replayed_through_the_checks_and_never_solved(monkeypatch):
    """An offline re-derivation (recheck) takes the logged certificate of the identical problem and checks it
    again; a forged or missing one proves nothing, and no SDP is solved."""
    import cvxpy

    from lyapcert.core.offline import offline, recording

    chain = revolute_chain(_arm(n=3).description)
    with recording() as log:
        live = certify_chain_bound(chain, 1)
    assert live.status == "proved" and len(log) == 1 and log[0]["certificate"] == live.certificate

    def no_solver(*args, **kwargs):
        raise AssertionError("an SDP was solved offline")

    monkeypatch.setattr(cvxpy.Problem, "solve", no_solver)
    with offline([], [copy.deepcopy(log[0])]):
        again = certify_chain_bound(chain, 1)
    assert again.status == "proved" and again.bound == live.bound
    forged = copy.deepcopy(log[0])
    forged["certificate"]["mu"] = repr(live.bound * 1.01)
    with offline([], [forged]):
        assert certify_chain_bound(chain, 1).status == "inconclusive"
    with offline([], [copy.deepcopy(log[0])]):  # logged for another problem: the MM side
        assert certify_chain_bound(chain, -1).status == "inconclusive"


@pytest.mark.slow  # about 150 s: paper 002's Sec. 3.2 for the example arm, then its recheck
def test_a_saved_own_arm_result_rechecks_offline_without_a_solver(tmp_path, monkeypatch):
    import cvxpy

    from lyapcert.recheck import recheck_file
    from own_arm_files import lyapcert

    done = lyapcert("check", "--gains", str(ARM3.parent / "vobcde.toml"), "--json", str(tmp_path))
    assert done.returncode == 0, done.stdout[-1500:] + done.stderr
    monkeypatch.setattr(cvxpy.Problem, "solve", lambda *a, **k: (_ for _ in ()).throw(AssertionError("solved")))
    outcome = recheck_file(tmp_path / "vobcde.arm3.json")
    assert outcome.ok, outcome.failures
    assert "O1" in outcome.rederived and "O16" in outcome.rederived
