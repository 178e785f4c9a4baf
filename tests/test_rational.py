"""Exact LDLᵀ certificates: agree with eigenvalues, verify, and break when edited."""

from fractions import Fraction

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.exact.eigen import lambda_min_bracket, spectral_norm_bracket
from lyapcert.exact.rational import ldl, positive_definite_certificate, quadratic_form, verify_psd_certificate

entries = st.integers(min_value=-20, max_value=20)


@st.composite
def symmetric(draw, n=3):
    raw = [[Fraction(draw(entries), draw(st.integers(1, 5))) for _ in range(n)] for _ in range(n)]
    return [[(raw[i][j] + raw[j][i]) / 2 for j in range(n)] for i in range(n)]


@settings(max_examples=200, deadline=None)
@given(symmetric(), st.integers(-5, 5))
def test_ldl_decision_matches_eigenvalues_and_certificates_verify(Q, shift):
    holds, cert = positive_definite_certificate(Q, Fraction(shift))
    smallest = np.linalg.eigvalsh(np.array(Q, dtype=float))[0] - shift
    if abs(smallest) > 1e-9:
        assert holds == (smallest > 0)
    assert verify_psd_certificate(cert)
    if not holds:
        x = [Fraction(v) for v in cert["x"]]
        shifted = [[Q[i][j] - (shift if i == j else 0) for j in range(3)] for i in range(3)]
        assert quadratic_form(shifted, x) <= 0


def test_editing_one_number_breaks_the_certificate():
    Q = [[Fraction(4), Fraction(1)], [Fraction(1), Fraction(3)]]
    holds, cert = positive_definite_certificate(Q, Fraction(1))
    assert holds and verify_psd_certificate(cert)
    edited = dict(cert, matrix=[["4/1", "1/1"], ["1/1", "5/1"]])
    assert not verify_psd_certificate(edited)
    edited = dict(cert, D=["3/1", "1/1"])
    assert not verify_psd_certificate(edited)


@settings(max_examples=100, deadline=None)
@given(symmetric())
def test_eigenvalue_brackets_contain_the_eigenvalues(Q):
    A = np.array(Q, dtype=float)
    lo_eig = np.linalg.eigvalsh(A)[0]
    bracket = lambda_min_bracket(Q)
    assert float(bracket.lower) <= lo_eig + 1e-9 and lo_eig - 1e-9 <= float(bracket.upper)
    assert bracket.lower <= bracket.upper
    norm = np.linalg.norm(A, 2)
    nb = spectral_norm_bracket(Q)
    assert float(nb.lower) <= norm + 1e-9 <= float(nb.upper) + 2e-9


def textbook_ldl(Q):
    """The recurrence as printed, every term computed (the reference for the sparse factorisation)."""
    n = len(Q)
    L = [[Fraction(int(i == j)) for j in range(n)] for i in range(n)]
    D = []
    for k in range(n):
        pivot = Q[k][k] - sum(L[k][m] * L[k][m] * D[m] for m in range(k))
        D.append(pivot)
        if pivot <= 0:
            x = [Fraction(0)] * n
            x[k] = Fraction(1)
            for i in range(k - 1, -1, -1):
                x[i] = -sum(L[m][i] * x[m] for m in range(i + 1, k + 1))
            return L, D, x
        for i in range(k + 1, n):
            L[i][k] = (Q[i][k] - sum(L[i][m] * L[k][m] * D[m] for m in range(k))) / pivot
    return L, D, None


@st.composite
def sparse_symmetric(draw):
    n = draw(st.integers(1, 7))
    raw = [[Fraction(draw(entries), draw(st.integers(1, 5))) if draw(st.booleans()) else Fraction(0)
            for _ in range(n)] for _ in range(n)]
    Q = [[(raw[i][j] + raw[j][i]) / 2 for j in range(n)] for i in range(n)]
    for i in range(n):  # dominant diagonals often, so that long factorisations (not only early stops) are drawn
        Q[i][i] += draw(st.sampled_from([0, 0, 40]))
    return Q


@settings(max_examples=300, deadline=None)
@given(sparse_symmetric())
def test_sparse_ldl_gives_the_textbook_factors(Q):
    L, D, x = textbook_ldl(Q)
    out = ldl(Q)
    assert out.D == D
    assert out.positive_definite == (x is None)
    assert out.witness == x
    k = len(D) if x is None else len(D) - 1
    assert [row[:k] for row in out.L] == [row[:k] for row in L]
