"""Paper 001's certified region on M: the quadratic form of V̇_c, its enclosures, and the certified level."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.certify import interval_matrix as im
from lyapcert.certify.interval import Interval
from lyapcert.core.tolerances import DEFAULT_TOLERANCES
from lyapcert.papers.pfp.candidate import best_candidate, candidate_params
from lyapcert.papers.pfp.certified_region import certify_sublevel, confirm_rate, physical_value_rate
from lyapcert.papers.pfp.manifold_form import ManifoldForm, manifold_form
from test_pfp import G_A, G_B, _context

SHAPE = list(ManifoldForm.SHAPE_COORDINATES)


@functools.lru_cache(maxsize=4)
def _form(gains_name: str, loop_gains: str | None = None) -> ManifoldForm:
    gains = {"GA": G_A, "GB": G_B}[gains_name]
    loop = _context("pfp-candidate", gains=gains, candidate={"grid": 3}).loop
    point, solution, _ = best_candidate(loop, 3, DEFAULT_TOLERANCES)
    params = candidate_params(point, solution)
    if loop_gains is not None:  # the certificate of one gain set on another loop
        loop = _context("pfp-candidate", gains={**gains, **dict([loop_gains.split("=")])}, candidate={"grid": 3}).loop
    return manifold_form(loop, params)


def _point_form(form, Y):
    """(yᵀG(y)y, ½yᵀΠ(y)y + c(η̂ − 1)²) at points, from degenerate boxes."""
    out = form.enclose(Y[:, SHAPE], Y[:, SHAPE])
    G, Pi, extra = out["G"], out["Pi"], out["eta_term"]
    mid = lambda x: 0.5 * (x.lo + x.hi)  # noqa: E731
    return (np.einsum("ni,nij,nj->n", Y, mid(G), Y),
            0.5 * np.einsum("ni,nij,nj->n", Y, mid(Pi), Y) + mid(extra))


@pytest.mark.parametrize("name", ["GA", "GB"])
def test_the_form_on_M_is_the_physical_rate_and_value(name):
    form = _form(name)
    rng = np.random.default_rng(4)
    Y = rng.normal(size=(40, form.dimension)) * np.array([0.5] * 6 + [0.2] * 3 + [0.05] * 3 + [0.5] * 3)
    rate, value = _point_form(form, Y)
    V, Vdot = physical_value_rate(form, Y)
    np.testing.assert_allclose(rate, Vdot, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(value, V, rtol=1e-9, atol=1e-12)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10**6), st.floats(1e-4, 0.3))
def test_a_box_enclosure_holds_the_matrices_of_every_point_in_it(seed, size):
    form = _form("GA")
    rng = np.random.default_rng(seed)
    centre = rng.normal(size=6) * 0.1
    half = size * rng.uniform(0.1, 1.0, 6)
    lo, hi = centre - half, centre + half
    box = form.enclose(lo[None], hi[None])
    points = lo + (hi - lo) * rng.uniform(size=(16, 6))
    at = form.enclose(points, points)
    for key in ("G", "Pi"):
        assert np.all(box[key].lo <= at[key].lo) and np.all(at[key].hi <= box[key].hi)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10**6), st.integers(1, 6), st.integers(1, 6), st.integers(1, 6))
def test_the_interval_product_encloses_every_product_of_members(seed, m, k, n):
    rng = np.random.default_rng(seed)
    scale = 10.0 ** rng.integers(-8, 8)
    a_lo = rng.normal(size=(3, m, k)) * scale
    a_hi = a_lo + rng.uniform(0, 1, (3, m, k)) * scale * rng.choice([0.0, 1e-12, 1.0])
    b_lo = rng.normal(size=(k, n))
    b_hi = b_lo + rng.uniform(0, 1, (k, n)) * rng.choice([0.0, 1e-9, 1.0])
    product = im.matmul(Interval(a_lo, a_hi), Interval(b_lo, b_hi))
    for _ in range(8):
        A = a_lo + (a_hi - a_lo) * rng.uniform(size=a_lo.shape)
        B = b_lo + (b_hi - b_lo) * rng.uniform(size=b_lo.shape)
        exact = np.einsum("nik,kj->nij", A.astype(np.longdouble), B.astype(np.longdouble))
        assert np.all(product.lo <= exact) and np.all(exact <= product.hi)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10**6), st.integers(2, 8), st.floats(1e-6, 1.0))
def test_negative_definiteness_is_never_claimed_for_a_member_with_a_nonnegative_eigenvalue(seed, n, radius):
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    eigenvalues = -rng.uniform(0.1, 10, n)
    eigenvalues[0] = rng.uniform(-radius, radius)  # near 0: some member may reach λ ≥ 0
    C = Q @ np.diag(eigenvalues) @ Q.T
    C = 0.5 * (C + C.T)
    R = np.abs(rng.normal(size=(n, n))) * radius
    R = 0.5 * (R + R.T)
    claimed = im.certainly_negative_definite(Interval((C - R)[None], (C + R)[None]))[0]
    # the member C + t·vvᵀ-like corner: the entrywise-signed corner in the direction of the top eigenvector
    v = Q[:, 0]
    corner = C + R * np.sign(np.outer(v, v))
    if np.linalg.eigvalsh(corner)[-1] >= 0 or eigenvalues[0] >= 0:
        assert not claimed
    clearly = Q @ np.diag(-np.abs(eigenvalues) - 1) @ Q.T
    assert im.certainly_negative_definite(Interval(clearly[None], clearly[None]))[0]


def test_a_level_is_certified_and_the_sampled_rate_is_negative_inside_it():
    form = _form("GB")
    out = certify_sublevel(form, max_cells=1500, relative_step=0.2, witness_directions=20)
    assert out.status == "proved" and out.level > 0
    half = np.array(out.half_widths)
    rng = np.random.default_rng(7)
    Y = rng.normal(size=(4000, form.dimension)) * np.array([1.0] * 6 + [0.1] * 3 + [1.0] * 6)
    V, _ = physical_value_rate(form, Y)
    Y *= np.sqrt(float(out.level) * rng.uniform(0.01, 1.0, len(Y)) / V)[:, None]
    inside = np.all(np.abs(Y[:, SHAPE]) < half, axis=1)
    V, Vdot = physical_value_rate(form, Y[inside])
    assert inside.sum() > 1000
    assert np.all(V < float(out.level) * (1 + 1e-9)) and np.all(Vdot < 0)
    # every state of the level's component lies in W: rays leave W only above the level
    for y in Y[:50]:
        t = np.max(np.abs(y[SHAPE]) / half)
        edge = y / t  # on ∂W
        assert physical_value_rate(form, edge[None])[0][0] >= float(out.level)


def test_no_level_is_certified_where_the_certificate_does_not_hold():
    """GA's certificate on the loop with k_IP = 40 (A_r not Hurwitz): V̇_c is positive in some direction at 0."""
    form = _form("GA", "k_IP=40")
    out = certify_sublevel(form, max_cells=300, witness_directions=0)
    assert out.level is None and out.status != "proved"


def test_a_witness_is_confirmed_only_where_the_rate_is_nonnegative():
    form = _form("GA", "k_IP=40")
    G0 = form.enclose(np.zeros((1, 6)), np.zeros((1, 6)))["G"]
    w, v = np.linalg.eigh(0.5 * (G0.lo + G0.hi)[0])
    assert w[-1] > 0
    up = confirm_rate(form, 1e-3 * v[:, -1])
    assert up is not None and up["V̇_c (60 digits)"] > 0
    assert confirm_rate(form, 1e-3 * v[:, 0]) is None  # V̇_c < 0 along the most negative direction


def _lyapcert(*args):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "lyapcert", *args], capture_output=True, text=True)


def test_roa_of_the_candidate_reports_its_obligation_and_refuses_what_it_cannot_take(tmp_path):
    from lyapcert.registry import gains_dir

    out = tmp_path / "r.json"
    unstable = str(gains_dir() / "pfp-candidate.ga-kip40.toml")
    done = _lyapcert("roa", "--proof", "pfp-candidate", "--gains", unstable, "--json", str(out))
    assert done.returncode == 3, done.stdout + done.stderr  # no region: A_r is not Hurwitz
    import json

    body = json.loads(out.read_text())
    assert body["mode"] == "obligation" and body["obligation"] == "O22-sublevel"
    assert body["status"] == "inconclusive" and body["level_lower"] is None
    bad = _lyapcert("roa", "--proof", "pfp-candidate", "--gains", unstable, "--runs", "5")
    assert bad.returncode == 2 and "--runs" in bad.stderr and "Traceback" not in bad.stderr


@pytest.mark.slow
def test_roa_of_the_candidate_brackets_the_shipped_level(tmp_path):
    import json

    from lyapcert.registry import gains_dir

    out = tmp_path / "r.json"
    done = _lyapcert("roa", "--proof", "pfp-candidate", "--gains", str(gains_dir() / "pfp-candidate.synthesized.toml"),
                     "--json", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    body = json.loads(out.read_text())
    assert body["status"] == "bracketed" and body["level_lower"] > 0 and body["inner_ball_radius"] > 0
    assert body["monte_carlo"]["all_inside_converged"] and body["monte_carlo"]["runs_inside"] == 12


def test_where_the_quadratic_part_is_indefinite_no_level_is_proved_and_a_witness_bounds_it():
    """G_B's certificate on the loop with k_IP = 5: Π0 ≻ 0 but V̇_c's quadratic part has a positive direction."""
    form = _form("GB", "k_IP=5")
    out = certify_sublevel(form, max_cells=200, witness_directions=10)
    assert out.level is None
    assert out.witness is not None and out.witness["V̇_c (60 digits)"] >= 0 and out.witness["η̃"] > 0
    assert 0 < out.level_upper < 1e-3
    y = np.array(list(out.witness["y"].values()))
    assert physical_value_rate(form, y[None])[1][0] >= 0  # the physical loop agrees, independently
