"""Certified regions of attraction: brackets that hold the known supremum, a sound lower end, confirmed
witnesses, and the command's inputs, outputs and exit statuses."""

import json
import subprocess
import sys

import mpmath
import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.attraction import region_of_attraction
from lyapcert.certify.pointwise import rigorous_enclosure
from lyapcert.certify.roa import _cell_enclosures, _Shifted
from lyapcert.core.errors import InputError

VDP_F = "[-x2, x1 + (x1**2 - 1)*x2]"
VDP_V = "3/2*x1**2 - x1*x2 + x2**2"
#: ẋ = −x(1 − ‖x‖²), V = ‖x‖²: V̇ = −2V(1 − V) < 0 exactly for 0 < V < 1, so c* = 1
RING_F = "[-x1 + x1*(x1**2 + x2**2), -x2 + x2*(x1**2 + x2**2)]"
RING_V = "x1**2 + x2**2"


@pytest.fixture(scope="module")
def vdp():
    return region_of_attraction(VDP_F, VDP_V, ["x1", "x2"], relative_width=1e-9, runs=100)


def test_the_bracket_holds_the_known_supremum_of_a_degenerate_touching():
    bracket = region_of_attraction(RING_F, RING_V, ["x1", "x2"], relative_width=1e-6, runs=0)
    assert bracket.status == "met"
    assert bracket.level_lower <= 1 <= bracket.level_upper
    assert bracket.relative_width <= 1e-6
    # the ball ‖x‖ <= sqrt(c_lo) is the certified set itself: the certified radius is within 1e-3 of it
    assert bracket.inner_ball_radius == pytest.approx(np.sqrt(bracket.level_lower), rel=2e-3)
    assert bracket.inner_ball_radius <= np.sqrt(bracket.level_lower)


def test_reversed_van_der_pol_to_1e_9_with_a_confirmed_witness(vdp):
    assert vdp.status == "met" and vdp.relative_width <= 1e-9
    x1, x2 = sympy.symbols("x1 x2", real=True)
    V = sympy.Rational(3, 2) * x1**2 - x1 * x2 + x2**2
    Vdot = sympy.diff(V, x1) * (-x2) + sympy.diff(V, x2) * (x1 + (x1**2 - 1) * x2)
    point = [vdp.witness["x1"], vdp.witness["x2"]]
    # re-evaluated here from the original expressions, not the engine's shifted ones
    lower, _ = rigorous_enclosure(Vdot, [x1, x2], point)
    _, v_upper = rigorous_enclosure(V, [x1, x2], point)
    assert lower >= 0
    assert v_upper <= mpmath.mpf(vdp.level_upper) * (1 + 1e-15)
    mc = vdp.monte_carlo
    assert mc["all_inside_converged"] and mc["runs_inside"] == 100
    assert 0 < mc["fraction_converged_outside"] < 1  # the true region is larger than an ellipse, not the plane


@settings(max_examples=300, deadline=None)
@given(st.floats(-3, 3), st.floats(-3, 3))
def test_every_point_of_the_certified_van_der_pol_set_decreases_V(vdp, a, b):
    V = 1.5 * a * a - a * b + b * b
    if V > vdp.level_lower or (a == 0 and b == 0):
        return
    Vdot = (3 * a - b) * (-b) + (2 * b - a) * (a + (a * a - 1) * b)
    assert Vdot < 1e-12 * max(1.0, V)


_X1, _X2 = sympy.symbols("x1 x2", real=True)
_VDP_MODEL = _Shifted([-_X2, _X1 + (_X1**2 - 1) * _X2], sympy.Rational(3, 2) * _X1**2 - _X1 * _X2 + _X2**2,
                      [_X1, _X2], [0, 0])


@settings(max_examples=200, deadline=None)
@given(st.floats(-2, 2), st.floats(-2, 2), st.floats(1e-6, 1), st.floats(1e-6, 1), st.floats(0, 1),
       st.floats(0, 1), st.floats(0, 3))
def test_cell_enclosures_hold_every_point_of_the_cell(x, y, wx, wy, s, t, level):
    model = _VDP_MODEL
    lo, hi = np.array([[x, y]]), np.array([[x + wx, y + wy]])
    W, D, h, _ = _cell_enclosures(model, lo, hi, level)
    point = np.array([[x + s * wx, y + t * wy]])
    w_value, d_value = model.values(point)
    tolerance = 1e-9
    assert W.lo[0] - tolerance <= w_value[0] <= W.hi[0] + tolerance
    assert D.lo[0] - tolerance <= d_value[0] <= D.hi[0] + tolerance
    # the multiplier form bounds D wherever W <= level, whatever μ the cell chose
    if w_value[0] <= level:
        assert d_value[0] <= h.hi[0] + tolerance


def test_a_trigonometric_loop_at_a_shifted_equilibrium():
    # the pendulum upright is unstable; the hanging one, written about x1 = pi in shifted coordinates
    bracket = region_of_attraction("[x2, sin(x1) - x2]", "2*(1 + cos(x1)) + x2**2/2 + (x1 - pi + x2)**2/2",
                                   ["x1", "x2"], at="pi, 0", relative_width=1e-6, runs=50)
    assert bracket.status == "met"
    assert 0 < bracket.level_lower <= bracket.level_upper
    assert bracket.monte_carlo["all_inside_converged"]
    assert abs(bracket.witness["x1"] - np.pi) > bracket.local["radius"]


def test_no_local_decrease_gives_no_level():
    bracket = region_of_attraction("[x2, -x1]", "x1**2 + x2**2", ["x1", "x2"], runs=0)  # V̇ ≡ 0
    assert bracket.status == "no local certificate" and bracket.level_lower is None


@pytest.mark.parametrize("f, V, names, at, message", [
    ("[-x1]", "x1**2 + x2**2", ["x1", "x2"], None, "expected 2 entries"),
    ("[-x1, -y]", "x1**2", ["x1", "x2"], None, "unknown symbol"),
    ("[-x1 + 1, -x2]", "x1**2 + x2**2", ["x1", "x2"], None, "not an equilibrium"),
    ("[-x1, -x2]", "x1**2 + x2**2", ["x1", "x1"], None, "declared twice"),
    ("[-x1, -x2]", "__import__('os')", ["x1", "x2"], None, "--V"),
    ("-x1", "x1**2", ["x1"], None, "expected a list"),
    ("[-x1, -x2]", "x1**2 + x2**2", ["x1", "x2"], "0", "expected 2 comma-separated"),
])
def test_bad_input_is_refused_naming_the_field(f, V, names, at, message):
    with pytest.raises(InputError, match=message):
        region_of_attraction(f, V, names, at=at, runs=0)


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "lyapcert", "roa", *args], capture_output=True, text=True, cwd=cwd)


def test_the_command_writes_the_documented_json_and_exits_0(tmp_path):
    out = tmp_path / "out.json"
    run = _cli("--f", VDP_F, "--V", VDP_V, "--var", "x1", "--var", "x2", "--width", "1e-9", "--runs", "20",
               "--json", str(out), "--plot", str(tmp_path / "roa.png"), cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    body = json.loads(out.read_text())
    for key in ("level_lower", "level_upper", "relative_width", "witness", "inner_ball_radius", "seconds"):
        assert key in body
    assert set(body["witness"]) == {"x1", "x2"}
    assert body["relative_width"] <= 1e-9
    assert (tmp_path / "roa.png").stat().st_size > 10_000


def test_the_command_exits_3_on_budget_and_2_on_bad_input(tmp_path):
    run = _cli("--f", RING_F, "--V", RING_V, "--var", "x1", "--var", "x2", "--width", "1e-12", "--max-cells", "2000",
               "--runs", "0", cwd=tmp_path)
    assert run.returncode == 3, run.stdout + run.stderr
    assert "status:    budget" in run.stdout
    out = tmp_path / "bad.json"
    run = _cli("--f", "[-x1, -x2]", "--V", "x1**2 + z", "--var", "x1", "--var", "x2", "--json", str(out),
               cwd=tmp_path)
    assert run.returncode == 2 and "unknown symbol" in run.stderr and "Traceback" not in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_an_unstable_equilibrium_with_negative_definite_vdot_gets_no_level():
    # V̇ = −2x1² − 2x2² < 0, but V = x1² − x2² has unbounded sublevel sets and x* is a saddle of the flow
    bracket = region_of_attraction("[-x1, x2]", "x1**2 - x2**2", ["x1", "x2"], runs=0)
    assert bracket.level_lower is None and bracket.level_upper is None
    assert {a["outcome"] for a in bracket.attempts} == {"domain"}


def test_a_global_decrease_proves_every_level_tried_and_witnesses_none():
    # V̇ = −2x1² − 2x2² − 2x2⁴ < 0 everywhere but at 0
    bracket = region_of_attraction("[-x1 + x2, -x1 - x2 - x2**3]", "x1**2 + x2**2", ["x1", "x2"], runs=20)
    assert bracket.status == "no witness" and bracket.level_upper is None
    assert bracket.level_lower is not None and bracket.level_lower >= 1e-2
    assert bracket.monte_carlo["all_inside_converged"]


def _cyclic(n):
    names = [f"x{i + 1}" for i in range(n)]
    f = "[" + ", ".join(f"-{names[i]} + {names[(i + 1) % n]}*{names[(i + 2) % n]}" for i in range(n)) + "]"
    return f, " + ".join(f"{v}**2" for v in names), names


@pytest.mark.parametrize("n", [3, 4])
def test_the_polynomial_cover_of_the_sublevel_set_brackets_the_known_supremum(n, monkeypatch):
    """ẋᵢ = −xᵢ + xᵢ₊₁xᵢ₊₂ with V = ‖x‖² has c* = n. The Bernstein cover proves the lower end, and the interval
    cover, given the same problem with the polynomial forms withheld, brackets the same c*."""
    from lyapcert.certify import roa

    f, V, names = _cyclic(n)
    fast = region_of_attraction(f, V, names, relative_width=1e-6, runs=0)
    assert fast.status == "met" and fast.level_lower <= n <= fast.level_upper * (1 + 1e-14)
    assert {a["cover"] for a in fast.attempts if a["outcome"] == "proved"} == {"bernstein"}
    monkeypatch.setattr(roa, "polynomial_degrees", lambda *args: None)
    slow = region_of_attraction(f, V, names, relative_width=1e-6, runs=0)
    assert {a["cover"] for a in slow.attempts if a["outcome"] == "proved"} == {"interval"}
    assert slow.level_lower <= n <= slow.level_upper * (1 + 1e-14)
    # the polynomial cover needs fewer cells for the same level
    assert sum(a["cells"] for a in fast.attempts) < sum(a["cells"] for a in slow.attempts)


@pytest.mark.parametrize("level, expected", [(2.9, {"proved"}), (3.2, {"refuted", "domain", "inconclusive"})])
def test_the_polynomial_cover_proves_a_level_below_the_supremum_and_never_one_above(level, expected):
    from lyapcert.certify.local import local_negativity
    from lyapcert.certify.roa import prove_level

    x = sympy.symbols("x1:4", real=True)
    f = [-x[i] + x[(i + 1) % 3] * x[(i + 2) % 3] for i in range(3)]
    model = _Shifted(f, sum(v**2 for v in x), list(x), [0, 0, 0])
    assert model.degrees == (2, 2, 2)
    radius = local_negativity(model.D, list(x), 1.0).radius
    outcome = prove_level(model, level, 4.0, radius, 200_000)
    assert outcome.status in expected
    if outcome.status == "refuted":
        point = outcome.witness
        assert float(rigorous_enclosure(model.D, list(x), point)[0]) >= 0


def test_a_trigonometric_system_keeps_the_interval_cover():
    # ẋ1 = −sin x1, ẋ2 = −x2 with V = ‖x‖²: V̇ = −2x1 sin x1 − 2x2² < 0 for 0 < |x1| < π
    bracket = region_of_attraction("[-sin(x1), -x2]", "x1**2 + x2**2", ["x1", "x2"], relative_width=1e-3, runs=0)
    assert bracket.attempts and {a["cover"] for a in bracket.attempts} == {"interval"}


def test_the_enclosure_of_v_alone_holds_v_and_is_as_tight_as_the_full_cell_enclosure():
    x1, x2 = sympy.symbols("x1 x2", real=True)
    f = [x2, -sympy.sin(x1) - x2]
    model = _Shifted(f, 2 * (1 - sympy.cos(x1)) + x2**2 / 2 + (x1 + x2) ** 2 / 2, [x1, x2], [0, 0])
    rng = np.random.default_rng(3)
    lo = rng.uniform(-2, 1, (50, 2))
    hi = lo + rng.uniform(0, 1, (50, 2))
    W = model.W_enclosure(lo, hi)
    W_full, _, _, _ = _cell_enclosures(model, lo, hi, 1.0)
    # the same forms, compiled as a smaller program: equal up to the rounding of another evaluation order
    assert np.allclose(W.lo, W_full.lo, rtol=1e-12, atol=1e-14) and np.allclose(W.hi, W_full.hi, rtol=1e-12, atol=1e-14)
    points = lo + rng.uniform(0, 1, lo.shape) * (hi - lo)
    values = np.array([float(rigorous_enclosure(model.W, model.symbols, p)[0]) for p in points])
    assert np.all(W.lo <= values) and np.all(values <= W.hi)
