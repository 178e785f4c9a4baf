"""Paper 001's physical loop as one compiled, batched vector field, for the long 6-DOF runs.

The expressions are assembled from the model's own sympy faces (``sym_rotation``, ``sym_qmul``,
``Environment.sym_wrench``, the body's inertias) in the order ``pfp_loop.physical_rhs`` uses, with
the loop's numbers as per-run parameters, so one kernel serves every loop of an environment and body.
``numpy_agreement`` holds the kernel to ``pfp_loop.physical_rhs`` (the function pfp-model O3 checks
against F(z)z) at given states; ``simulate_batch`` calls it on every batch before integrating.
"""

from __future__ import annotations

from lyapcert.core.affinity import shared_memo

import numpy as np
import sympy

from lyapcert.engine.compiled import BatchFunction, batch_source, compile_source
from lyapcert.models.contact_env import Environment
from lyapcert.papers.pfp.loop import physical_rhs
from lyapcert.models.quaternion import sym_qmul, sym_rotation
from lyapcert.models.rigid_body import RigidBody

__all__ = ["PARAMETER_LAYOUT", "freezing_field", "bounded", "parameter_rows", "numpy_agreement"]

#: per-run parameters, in kernel order: the keys of ``PfpLoop.arrays()`` and their lengths
PARAMETER_LAYOUT = (("KD", 6), ("KP", 6), ("KF", 6), ("KI", 6), ("w_d", 6), ("q_d", 4), ("p_d", 3))
AGREEMENT_TOLERANCE = 1e-9  # relative to the largest |Ẋ| entry of the state


def _symbolic(body: RigidBody, env: Environment, qsign: str):
    n = 25 if env.has_state else 19
    X = sympy.symbols(f"X0:{n}", real=True)
    params = {}
    for name, size in PARAMETER_LAYOUT:
        params[name] = sympy.Matrix(sympy.symbols(f"{name}_0:{size}", real=True))
    raw = sympy.Matrix(X[0:4])
    q = raw / sympy.sqrt((raw.T * raw)[0])  # split_state normalises q
    p, nu, I_w = sympy.Matrix(X[4:7]), sympy.Matrix(X[7:13]), sympy.Matrix(X[13:19])
    delta = sympy.Matrix(X[19:25]) if env.has_state else None
    R = sym_rotation(list(q), expand=False)
    w = env.sym_wrench(R, p, delta)
    q_d = params["q_d"]
    q_t = sympy.Matrix(sym_qmul(list(q), [q_d[0], -q_d[1], -q_d[2], -q_d[3]]))
    if qsign == "shortest":  # η̃ ≥ 0, as quaternion.shortest (np.where(η < 0, −q, q))
        q_t = q_t.applyfunc(lambda c: sympy.Piecewise((-c, q_t[0] < 0), (c, True)))
    d_T = sympy.Matrix.vstack(-q_t[1:, 0], params["p_d"] - p)
    hadamard = sympy.matrix_multiply_elementwise
    u = (-hadamard(params["KD"], nu) + hadamard(params["KP"], d_T) + params["w_d"]
         + hadamard(params["KF"], params["w_d"] - w) + hadamard(params["KI"], I_w))
    omega = nu[:3, 0]
    J_b = sympy.diag(*[sympy.Rational(j) for j in body.J_b])
    Js = R * J_b * R.T
    force = u - w - sympy.Matrix.vstack(omega.cross(Js * omega), sympy.zeros(3, 1))  # accelerate: force − Cν
    torque_body = R.T * force[:3, 0]
    alpha = R * sympy.Matrix([torque_body[i] / J_b[i, i] for i in range(3)])
    eta, eps = q[0], q[1:, 0]
    q_rate = sympy.Matrix.vstack(sympy.Matrix([-(eps.T * omega)[0] / 2]), (eta * omega - eps.cross(omega)) / 2)
    parts = [q_rate, nu[3:, 0], alpha, force[3:, 0] / sympy.Rational(body.m), params["w_d"] - w]
    if env.has_state:
        parts.append(nu)
    rhs = sympy.Matrix.vstack(*parts)
    parameter_symbols = [s for name, _ in PARAMETER_LAYOUT for s in params[name]]
    return X, parameter_symbols, list(rhs)


#: the kernel that freezes a diverging member: the physical field, then a zero derivative for every row whose twist
#: or integrator leaves the bound in the row's last parameter (max |X[7:19]| > bound, NaN never frozen, as numpy's
#: np.abs(X[:, 7:19]).max(axis=1) > bound decides it)
_FREEZING = """
def kernel(t, X, P, out):
    physical(t, X, P, out)
    last = P.shape[1] - 1
    for i in range(X.shape[0]):
        largest = 0.0
        undefined = False
        for j in range(7, 19):
            value = abs(X[i, j])
            if value != value:
                undefined = True
            elif value > largest:
                largest = value
        if not undefined and largest > P[i, last]:
            for j in range(out.shape[1]):
                out[i, j] = 0.0
"""


@shared_memo(maxsize=16)
def freezing_field(body: RigidBody, env: Environment, qsign: str) -> BatchFunction:
    """The physical loop as one compiled batched ``kernel(t, X, P, out)``, P being the rows of
    :func:`parameter_rows` with the divergence bound appended (:func:`bounded`): a member whose twist or integrator
    leaves the bound gets a zero derivative, so it cannot force tiny steps on the others; it is reported as
    diverged. An infinite bound gives the field itself."""
    states, parameters, rhs = _symbolic(body, env, qsign)
    physical = batch_source(sympy.Symbol("t", real=True), states, parameters, rhs).replace("def kernel(", "def physical(", 1)
    source = physical + _FREEZING
    kernel, seconds = compile_source(source, "kernel", "(float64, float64[:, ::1], float64[:, ::1], float64[:, ::1])")
    return BatchFunction(kernel, len(rhs), source, seconds)


def bounded(rows: np.ndarray, bound: float) -> np.ndarray:
    """Parameter rows with the divergence bound of :func:`freezing_field` as their last column."""
    return np.ascontiguousarray(np.concatenate([rows, np.full((rows.shape[0], 1), float(bound))], axis=1))


def parameter_rows(arrays: dict) -> np.ndarray:
    """(N, 37) kernel parameters from stacked ``PfpLoop.arrays()`` (each (N, size))."""
    return np.ascontiguousarray(np.concatenate([np.atleast_2d(arrays[name]) for name, _ in PARAMETER_LAYOUT], -1))


def numpy_agreement(body: RigidBody, env: Environment, arrays: dict, X: np.ndarray, qsign: str,
                    perturbations: int = 3, seed: int = 20261217) -> float:
    """max |kernel − physical_rhs| at the rows of X and at ``perturbations`` seeded perturbations of them
    (a run's initial twist is often zero, which would leave the Coriolis terms untested), relative to the
    largest |Ẋ| entry of each row."""
    X = np.ascontiguousarray(np.atleast_2d(X), dtype=float)
    rng = np.random.default_rng(seed)
    field, rows = freezing_field(body, env, qsign), bounded(parameter_rows(arrays), np.inf)
    worst = 0.0
    for k in range(perturbations + 1):
        probe = X if k == 0 else np.ascontiguousarray(X + rng.normal(scale=0.5, size=X.shape))
        reference = physical_rhs(body, env, arrays, probe, qsign)
        scale = np.maximum(np.abs(reference).max(axis=-1, keepdims=True), 1.0)
        worst = max(worst, float(np.max(np.abs(field(0.0, probe, rows) - reference) / scale)))
    return worst
