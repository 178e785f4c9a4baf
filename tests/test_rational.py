"""Exact LDLᵀ certificates: agree with eigenvalues, verify, and break when edited."""

from fractions import Fraction

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.exact.eigen import lambda_min_bracket, spectral_norm_bracket
from lyapcert.exact.rational import positive_definite_certificate, quadratic_form, verify_psd_certificate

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
