"""Solver faults on the LMI path: wrong statuses, exceptions, and garbage, perturbed or NaN solutions.
No "proved" may rest on the faulty solver: success needs the optimal status and an exact re-check."""

from fractions import Fraction

import cvxpy as cp
import numpy as np
import pytest
import sympy

from lyapcert.core.gainfile import load_gain_file
from lyapcert.certify.lmi import AffineMatrix, LmiProblem, solve_lmi
from lyapcert.exact.rational import verify_psd_certificate
from lyapcert.registry import gains_dir, get_proof
from lyapcert.core.results import Verdict
from lyapcert.engine.runner import verify

a = sympy.Symbol("a")
ORIGINAL_SOLVE = cp.Problem.solve


def _status(status):
    def solve(self, *args, **kwargs):
        ORIGINAL_SOLVE(self, *args, **kwargs)
        self._status = status
        return self.value
    return solve


def _raises(exc):
    def solve(self, *args, **kwargs):
        raise exc
    return solve


def _values(transform):
    def solve(self, *args, **kwargs):
        ORIGINAL_SOLVE(self, *args, **kwargs)
        for v in self.variables():
            v.value = transform(np.asarray(v.value if v.value is not None else 0.0, dtype=float))
        self._status = cp.OPTIMAL
        return self.value
    return solve


FAULTS = {
    "optimal_inaccurate": _status(cp.OPTIMAL_INACCURATE),
    "infeasible_inaccurate": _status(cp.INFEASIBLE_INACCURATE),
    "user_limit": _status(cp.USER_LIMIT),
    "unbounded": _status(cp.UNBOUNDED),
    "infeasible on a feasible problem": _status(cp.INFEASIBLE),
    "solver error": _raises(cp.error.SolverError("injected")),
    "NaN solution": _values(lambda v: np.full_like(v, np.nan)),
    "zero solution": _values(np.zeros_like),
    "perturbed solution": _values(lambda v: v + 0.37),
    "huge solution": _values(lambda v: v * 1e12 + 1e12),
}


def _problem(feasible: bool):
    corner = 2 if feasible else -1  # [[a, 1], [1, -1]] is never ⪰ I, whatever a is
    F = AffineMatrix.from_sympy("F", sympy.Matrix([[a, 1], [1, corner]]), [a])
    return LmiProblem((a,), (F,), margin=Fraction(1), objective={"a": 1})


def _solved_under(monkeypatch, fault, feasible):
    """The solution under the fault, or None when the fault surfaces as an exception (which the runner
    turns into an inconclusive verdict)."""
    monkeypatch.setattr(cp.Problem, "solve", FAULTS[fault])
    try:
        return solve_lmi(_problem(feasible))
    except (cp.error.SolverError, RuntimeError, ValueError):
        return None


@pytest.mark.parametrize("fault", FAULTS)
def test_no_fault_makes_an_infeasible_lmi_succeed(monkeypatch, fault):
    solution = _solved_under(monkeypatch, fault, feasible=False)
    assert solution is None or (not solution.success and solution.verdict_strength != "proved")


@pytest.mark.parametrize("fault", FAULTS)
def test_a_success_under_a_fault_is_one_the_exact_recheck_confirms(monkeypatch, fault):
    solution = _solved_under(monkeypatch, fault, feasible=True)
    if solution is None:
        return
    if solution.success:
        assert solution.status == cp.OPTIMAL and solution.certificates
        assert all(verify_psd_certificate(c) for c in solution.certificates)
        assert all(np.isfinite(float(v)) for v in solution.values.values())
    else:
        assert solution.verdict_strength != "proved"


@pytest.mark.parametrize("fault", ["optimal_inaccurate", "NaN solution", "huge solution", "solver error"])
def test_a_refuted_obligation_stays_refuted_or_inconclusive_under_a_fault(monkeypatch, fault):
    """rigid R5 on the refuted set (Kp = 10 I: Kp + ∂τg/∂q ⪰ εI fails): the LMI path never proves it."""
    proof = get_proof("rigid-position-feedback")
    gains = load_gain_file(gains_dir() / "rigid-position-feedback.refuted.toml", proof.schema, proof.id)
    monkeypatch.setattr(cp.Problem, "solve", FAULTS[fault])
    result = verify(proof, gains, only={"R5"}).results["R5"]
    assert result.verdict in (Verdict.REFUTED, Verdict.INCONCLUSIVE)
