"""An identity's certificate text and cache key do not depend on sympy's random Dummy numbering."""

import subprocess
import sys

import sympy
from hypothesis import given, settings, strategies as st

from lyapcert.core.expression_reader import read_srepr
from lyapcert.exact.identities import canonical_srepr

x, y = sympy.symbols("x y", real=True)
G = sympy.Function("G")


def chain_rule_expression():
    """d/dx G(x² + y) is 2x·Subs(Derivative(G(ξ), ξ), ξ, x² + y), with a fresh Dummy ξ each time."""
    return sympy.diff(G(x**2 + y), x) * y - x


def test_the_same_expression_around_another_dummy_has_one_text():
    a = chain_rule_expression()
    # another process builds the same expression around a Dummy of another number
    b = a.xreplace({d: sympy.Dummy(d.name) for d in a.atoms(sympy.Dummy)})
    assert a.atoms(sympy.Dummy)
    assert sympy.srepr(a) != sympy.srepr(b)
    assert canonical_srepr(a) == canonical_srepr(b)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10**6), st.integers(0, 10**6))
def test_distinct_dummies_stay_distinct_whatever_their_numbers(i, j):
    d1, d2 = sympy.Dummy("xi", dummy_index=i), sympy.Dummy("xi", dummy_index=j + 10**6 + 1)
    expr = d1 - d2  # not identically zero: merging the two would make it so
    text = canonical_srepr(expr)
    assert text == canonical_srepr(sympy.Dummy("xi") - sympy.Dummy("xi"))
    back = read_srepr(text)  # the one reader of saved text
    assert len(back.free_symbols) == 2 and back != 0


def test_text_is_the_same_in_two_processes_with_different_hash_seeds():
    code = ("import sympy; from lyapcert.exact.identities import canonical_srepr; x, y = sympy.symbols('x y', real=True); "
            "print(canonical_srepr(sympy.diff(sympy.Function('G')(x**2 + y), x) * y - x))")
    texts = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                            env={"PYTHONHASHSEED": seed, "PATH": ""}).stdout for seed in ("1", "2")}
    assert len(texts) == 1
