"""The design rule "never invert M(q)": the passivity proofs' structural identities and loops, on the two-link
arm with symbolic parameters, are built without a symbolic inverse or solve of any state-dependent matrix."""

import pytest
import sympy

from lyapcert.models.mechanics import planar_two_link
from lyapcert.papers.passivity.elastic_feedback import LinkFeedback, motor_feedback, two_link_elastic
from lyapcert.papers.passivity.rigid import setpoint_objects


@pytest.fixture
def inversions(monkeypatch):
    """Every matrix sympy is asked to invert or solve with while the test runs."""
    seen = []
    for name in ("inv", "LUsolve", "solve", "inverse_LU", "inverse_GE", "inverse_ADJ"):
        original = getattr(sympy.MatrixBase, name)

        def spy(self, *args, _original=original, **kwargs):
            seen.append(sympy.Matrix(self))
            return _original(self, *args, **kwargs)

        monkeypatch.setattr(sympy.MatrixBase, name, spy)
    return seen


def _state_dependent(matrices, symbols):
    return [M for M in matrices if M.free_symbols & set(symbols)]


def test_the_elastic_proofs_never_invert_the_link_inertia(inversions):
    ej = two_link_elastic()
    kp = sympy.diag(*sympy.symbols("kp1:3", positive=True))
    kd = sympy.diag(*sympy.symbols("kd1:3", positive=True))
    lam, k = sympy.symbols("lambda k", positive=True)
    injection = motor_feedback(ej, kp, lam, k)
    injection.closed_loop.derivative(injection.lyapunov)
    injection.storage_rate(sympy.Matrix(ej.u))
    injection.lgv()
    ej.plant.force(ej.u) - ej.printed_premultiplied()
    for eta in ("sec44", "derived"):
        link = LinkFeedback(ej, kp, kd, lam, eta)
        link.closed_loop.derivative(link.lyapunov)
        link.rate(link.V_OI, sympy.zeros(2, 1), link.v_OI)
    assert inversions, "the spy saw nothing: the constant motor inertia D2 is inverted in η"
    assert not _state_dependent(inversions, ej.states)


def test_the_rigid_proof_never_inverts_the_inertia(inversions):
    model = planar_two_link()
    qd = sympy.Matrix(sympy.symbols("qd1:3", real=True))
    objects = setpoint_objects(model, {}, qd, sympy.diag(*sympy.symbols("kp1:3", positive=True)),
                               *sympy.symbols("lambda k", positive=True))
    injection = objects["injection"]
    injection.closed_loop.derivative(injection.lyapunov)
    injection.storage_rate(objects["setpoint"].u)
    assert not _state_dependent(inversions, objects["setpoint"].states)


def test_the_observer_tracking_proof_never_inverts_the_nominal_inertia(inversions):
    """Paper 002's loop on the two-link arm with symbolic parameters: rates hold q̈ and u = Mn⁻¹KpE as unknowns,
    Mn-premultiplied rates and H's momentum form replace Mn⁻¹, and the simulator solves for both numerically."""
    from lyapcert.papers.vobcde.simulation import TrackingSimulator
    from lyapcert.papers.vobcde.tracking import PDOT_READINGS, ObserverGains, ObserverTracking
    from lyapcert.models.trajectory import paper_two_link_trajectory
    from lyapcert.proofs.vobcde import _hdot_with_free_rates

    model = planar_two_link()
    gains = ObserverGains(*(sympy.diag(v, v) for v in (9000, 10, 2500, 10, 10, 100)))
    for reading in PDOT_READINGS:
        o = ObserverTracking(model, gains, reading)
        o.Hdot_along_loop()
        o.error_rates()
        o.inertia_rate(o.w), o.inertia_rate(o.ed)
    _hdot_with_free_rates(o)
    nominal = model.with_values({"m1": 1, "m2": 1, "l1": 1, "l2": 1, "g": sympy.Rational(981, 100)})
    TrackingSimulator(ObserverTracking(nominal, gains, "p26-Minv"), model, paper_two_link_trajectory(1),
                      {"c1": [0, 0], "c2": [0, 0], "mu_f": sympy.Rational(1, 100)})
    assert not _state_dependent(inversions, list(model.q))
