import numpy as np
import pytest
import sympy

from lyapcert.engine.compiled import compile_batch

t, x, y, a = sympy.symbols("t x y a", real=True)
EXPRESSIONS = [a * sympy.sin(x) * sympy.exp(-t) + sympy.Rational(20601, 2000) * y ** 2,
               sympy.Max(sympy.Rational(-27, 50), sympy.Min(sympy.Rational(27, 50), x - a * y)),
               sympy.sign(y) + sympy.cos(x + y) ** 2 / (1 + x ** 2),
               sympy.pi * sympy.sqrt(1 + y ** 2) - sympy.atan2(y, x + 3)]


def test_every_row_matches_the_sympy_expression_evaluated_exactly():
    f = compile_batch(t, (x, y), (a,), EXPRESSIONS)
    rng = np.random.default_rng(7)
    X = np.vstack([rng.normal(size=(40, 2)), [[0.3, 0.0], [0.0, 0.0]]])  # sign(0) = 0 included
    P = rng.uniform(-2, 2, size=(42, 1))
    out = f(0.25, X, P)
    assert out.shape == (42, 4)
    for row, (xv, yv), (av,) in zip(out, X, P):
        subs = {t: sympy.Rational(1, 4), x: sympy.Float(xv, 30), y: sympy.Float(yv, 30), a: sympy.Float(av, 30)}
        exact = [float(e.xreplace(subs).evalf(30)) for e in EXPRESSIONS]
        assert np.allclose(row, exact, rtol=1e-13, atol=1e-14)


def test_a_symbol_outside_the_argument_lists_is_named():
    with pytest.raises(ValueError, match="b"):
        compile_batch(t, (x,), (), [x + sympy.Symbol("b")])


def test_division_by_zero_gives_inf_as_numpy_would_not_an_exception():
    f = compile_batch(t, (x,), (), [1 / x])
    assert np.isinf(f(0.0, np.zeros((1, 1)), np.zeros((1, 0)))[0, 0])


@pytest.mark.parametrize("env_name", ["E1", "E2", "E3"])
@pytest.mark.parametrize("qsign", ["shortest", "product"])
def test_the_compiled_6dof_field_is_the_numpy_loop(env_name, qsign):
    from fractions import Fraction

    from lyapcert.models.contact_env import make_environment
    from lyapcert.papers.pfp.compiled import bounded, freezing_field, parameter_rows
    from lyapcert.papers.pfp.loop import physical_rhs
    from lyapcert.models.rigid_body import RigidBody

    body = RigidBody((Fraction(3, 10), Fraction(2, 5), Fraction(1, 2)), Fraction(7, 2))
    env = make_environment(env_name, 500, 20, (100, 110, 120, 130, 140, 150))
    rng = np.random.default_rng(11)
    N, n = 25, 25 if env.has_state else 19
    arrays = {"KD": rng.uniform(1, 50, (N, 6)), "KP": rng.uniform(1, 50, (N, 6)), "KF": rng.uniform(0, 2, (N, 6)),
              "KI": rng.uniform(0, 9, (N, 6)), "w_d": rng.normal(size=(N, 6)), "q_d": rng.normal(size=(N, 4)),
              "p_d": rng.normal(size=(N, 3))}
    arrays["q_d"] /= np.linalg.norm(arrays["q_d"], axis=1, keepdims=True)
    X = rng.normal(size=(N, n))  # unnormalised q on purpose: both sides normalise it
    reference = physical_rhs(body, env, arrays, X, qsign)
    field = freezing_field(body, env, qsign)
    compiled = field(0.0, X, bounded(parameter_rows(arrays), np.inf))
    assert np.allclose(compiled, reference, rtol=1e-12, atol=1e-12 * np.abs(reference).max())
    # a member whose twist or integrator leaves the bound is frozen: zero derivative, the others untouched
    bound = float(np.median(np.abs(X[:, 7:19]).max(axis=1)))
    X[0, 9] = np.nan  # NaN never freezes, as numpy's max(...) > bound decides it
    frozen = (np.abs(X[:, 7:19]).max(axis=1) > bound)
    held = field(0.0, X, bounded(parameter_rows(arrays), bound))
    free = field(0.0, X, bounded(parameter_rows(arrays), np.inf))
    assert frozen.any() and (~frozen).any() and not frozen[0]
    assert np.all(held[frozen] == 0) and np.array_equal(held[~frozen], free[~frozen], equal_nan=True)


def test_an_undefined_function_is_refused_before_any_source_is_generated():
    with pytest.raises(ValueError, match="undefined function"):
        compile_batch(t, (x,), (), [sympy.Function("system")(x)])


def test_a_linear_solve_in_the_kernel_is_numpy_solve_and_never_an_inverse():
    """q̈ from M(q)q̈ = b(q, q̇) solved in every row (pivoting included: M[0, 0] can vanish), then used by the rows."""
    from lyapcert.engine.compiled import LinearSolve

    q1, q2, v1, v2, m = sympy.symbols("q1 q2 v1 v2 m", real=True)
    a1, a2 = sympy.symbols("a1 a2", real=True)
    M = sympy.Matrix([[sympy.sin(q1), 1 + m * sympy.cos(q2)], [1 + m * sympy.cos(q2), 3 + q2 ** 2]])
    b = sympy.Matrix([v1 * v2 - sympy.cos(q1), m * sympy.sin(q2) + t])
    rows = [v1, v2, a1, a2 * sympy.exp(-q1 ** 2), a1 * v2 + M[0, 1]]
    f = compile_batch(t, (q1, q2, v1, v2), (m,), rows, solve=LinearSolve((a1, a2), M, b))
    assert ".inv" not in f.source and "solve" not in f.source
    rng = np.random.default_rng(3)
    X = np.vstack([rng.normal(size=(30, 4)), [[0.0, 0.4, 1.0, -1.0]]])  # sin(q1) = 0: a pivot swap
    P = rng.uniform(-0.5, 0.5, size=(31, 1))
    out = f(0.7, X, P)
    for row, (x1, x2, w1, w2), (mv,) in zip(out, X, P):
        Mv = np.array([[np.sin(x1), 1 + mv * np.cos(x2)], [1 + mv * np.cos(x2), 3 + x2 ** 2]])
        acc = np.linalg.solve(Mv, [w1 * w2 - np.cos(x1), mv * np.sin(x2) + 0.7])
        expected = [w1, w2, acc[0], acc[1] * np.exp(-x1 ** 2), acc[0] * w2 + Mv[0, 1]]
        assert np.allclose(row, expected, rtol=1e-12, atol=1e-13)


def test_a_singular_matrix_gives_non_finite_rows_not_an_exception():
    from lyapcert.engine.compiled import LinearSolve

    a = sympy.Symbol("a", real=True)
    f = compile_batch(t, (x,), (), [a], solve=LinearSolve((a,), sympy.Matrix([[x]]), sympy.Matrix([1])))
    assert not np.isfinite(f(0.0, np.zeros((1, 1)), np.zeros((1, 0)))[0, 0])
    with pytest.raises(ValueError, match="must not use the unknowns"):
        LinearSolve((a,), sympy.Matrix([[a]]), sympy.Matrix([1]))
