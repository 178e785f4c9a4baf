"""Krawczyk root enclosure, exact identities and the LMI layer."""

from fractions import Fraction

import pytest
import sympy

from lyapcert.exact.identities import check_zero
from lyapcert.certify.lmi import AffineMatrix, LmiProblem, solve_lmi
from lyapcert.certify.region import Box
from lyapcert.certify.roots import enclose_roots

x, y = sympy.symbols("x y", real=True)


def test_every_root_is_certified_and_tight():
    outcome = enclose_roots(sympy.Matrix([x**2 + y**2 - 1, x - y]), Box.of({x: (-3, 3), y: (-3, 3)}))
    assert outcome.status == "complete" and len(outcome.roots) == 2
    for root in outcome.roots:
        assert abs(abs(root.midpoint[0]) - 2**-0.5) < 1e-12
        assert all(hi - lo < 1e-10 for lo, hi in zip(root.lower, root.upper))


def test_root_on_a_symmetric_box_centre_is_found():
    outcome = enclose_roots(sympy.Matrix([3 * x + 5 * sympy.sin(x + y), 2 * y + 5 * sympy.sin(x + y)]),
                            Box.of({x: (-8, 8), y: (-8, 8)}))
    assert outcome.status == "complete"
    assert len(outcome.roots) == 1 and outcome.roots[0].contains([0.0, 0.0])


def test_true_trig_identity_is_proved_and_a_false_one_refuted_with_a_witness():
    q = sympy.symbols("q", real=True)
    assert check_zero(sympy.sin(q) ** 2 + sympy.cos(q) ** 2 - 1).status == "proved"
    assert check_zero(sympy.sin(x + y) - sympy.sin(x) * sympy.cos(y) - sympy.cos(x) * sympy.sin(y)).status == "proved"
    wrong = check_zero(sympy.sin(x + y) - sympy.sin(x) * sympy.cos(y))
    assert wrong.status == "refuted"
    point = {sympy.Symbol(k, real=True): sympy.Rational(v) for k, v in wrong.witness["point"].items()}
    value = (sympy.sin(x + y) - sympy.sin(x) * sympy.cos(y)).evalf(50, subs=point)
    assert abs(value) > 1e-30


def test_a_derivative_of_an_undefined_function_is_one_value_however_sympy_writes_it():
    # G'(x + y) appears as Subs(∂G(q)/∂q, q, x + y) (a model's τg moved to error coordinates) and as the Subs
    # sympy writes for ∂G(x + y)/∂x: the probes give both one value, so a false identity is refuted at a number
    # and a true one is never refuted
    x, y, q = sympy.symbols("x y q", real=True)
    G = sympy.Function("G")
    moved = sympy.Derivative(G(q), q).subs(q, x + y)
    chain = sympy.diff(G(x + y), x)
    assert isinstance(moved, sympy.Subs) and isinstance(chain, sympy.Subs)
    assert check_zero(moved - chain).status != "refuted"
    wrong = check_zero(moved - 2 * chain + x * G(y))
    assert wrong.status == "refuted" and wrong.witness["point"]
    # the same derivative at another point is another value: G'(x + y) − G'(y) is not an identity
    assert check_zero(moved - sympy.Derivative(G(y), y)).status == "refuted"


def test_lmi_margin_is_certified_exactly():
    a = sympy.Symbol("a")
    F = AffineMatrix.from_sympy("F", sympy.Matrix([[a, 1], [1, 2]]), [a])
    solution = solve_lmi(LmiProblem((a,), (F,), margin=Fraction(1), objective={"a": 1}))
    assert solution.success and solution.status == "optimal"
    assert all(c["type"] == "ldl-positive-definite" for c in solution.certificates)
    # the optimum a = 2 makes F - I singular; the backed-off certificate is strictly inside
    assert solution.values["a"] > 2


def test_infeasible_lmi_is_not_success():
    a = sympy.Symbol("a")
    F = AffineMatrix.from_sympy("F", sympy.Matrix([[a, 0], [0, -1]]), [a])
    solution = solve_lmi(LmiProblem((a,), (F,), margin=Fraction(0)))
    assert not solution.success and solution.status == "infeasible"
    # the solver's dual ray becomes an exact Farkas certificate that re-checks without the solver
    from lyapcert.exact.rational import verify_infeasibility_certificate

    (cert,) = solution.certificates
    assert cert["type"] == "lmi-infeasibility" and verify_infeasibility_certificate(cert)
    cert["blocks"][0]["Z"][1][1] = "-1/1"
    assert not verify_infeasibility_certificate(cert)


def test_exact_semidefiniteness_handles_singular_matrices():
    from lyapcert.exact.rational import positive_semidefinite

    assert positive_semidefinite([[Fraction(0), 0], [0, Fraction(1)]])
    assert positive_semidefinite([[Fraction(1), 1], [1, Fraction(1)]])
    assert not positive_semidefinite([[Fraction(0), 1], [1, Fraction(1)]])
    assert not positive_semidefinite([[Fraction(1), 2], [2, Fraction(1)]])


def test_a_non_optimal_solver_status_is_never_success(monkeypatch):
    import cvxpy as cp

    original = cp.Problem.solve

    def capped(self, *args, **kwargs):
        original(self, *args, **kwargs)
        self._status = cp.USER_LIMIT
        return self.value

    monkeypatch.setattr(cp.Problem, "solve", capped)
    a = sympy.Symbol("a")
    F = AffineMatrix.from_sympy("F", sympy.Matrix([[a, 1], [1, 2]]), [a])
    solution = solve_lmi(LmiProblem((a,), (F,), margin=Fraction(1), objective={"a": 1}))
    assert solution.status == cp.USER_LIMIT and not solution.success and solution.verdict_strength == "inconclusive"


def test_non_affine_lmi_data_is_refused():
    a = sympy.Symbol("a")
    with pytest.raises(ValueError, match="not affine"):
        AffineMatrix.from_sympy("F", sympy.Matrix([[a**2, 0], [0, 1]]), [a])
