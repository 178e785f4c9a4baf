"""How recheck compares a recorded field with its re-derivation: numbers within a stated relative tolerance, text
word for word with its numbers so compared, JSON trees leaf by leaf."""

import math

from hypothesis import assume, given, strategies as st

from lyapcert.agreement import (PRINTED_RELATIVE_TOLERANCE, STORED_RELATIVE_TOLERANCE, disagreements, numbers_agree,
                                text_agrees, text_begins_with)

MAGNITUDES = st.floats(min_value=1e-100, max_value=1e100)
SIGNED = st.one_of(MAGNITUDES, MAGNITUDES.map(lambda x: -x))
WORDS = st.text(alphabet="abc λ≥(),:;=", max_size=12)
JSON = st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=8),
                    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=4), inner, max_size=3),
                    max_leaves=12)


@given(SIGNED, st.floats(min_value=-1e-4, max_value=1e-4))
def test_a_number_printed_after_a_tiny_drift_agrees(x, drift):
    assert text_agrees(f"violated by {x:.6g} at q", f"violated by {x * (1 + drift):.6g} at q")


@given(SIGNED)
def test_a_number_of_the_other_sign_never_agrees(x):
    assert not numbers_agree(x, -x, PRINTED_RELATIVE_TOLERANCE)
    assert not text_agrees(f"margin {x:.6g}", f"margin {-x:.6g}")


@given(SIGNED, st.floats(min_value=2, max_value=1e6))
def test_a_number_beyond_the_tolerance_does_not_agree(x, factor):
    assert not numbers_agree(x, x * (1 + factor * STORED_RELATIVE_TOLERANCE), STORED_RELATIVE_TOLERANCE)
    assert not text_agrees(f"λ = {x:.6g}", f"λ = {x * (1 + factor * PRINTED_RELATIVE_TOLERANCE):.6g}")


@given(st.floats(allow_nan=True, allow_infinity=True), st.floats(allow_nan=True, allow_infinity=True))
def test_agreement_is_symmetric_and_zero_agrees_only_with_zero(a, b):
    assert numbers_agree(a, b, 1e-3) == numbers_agree(b, a, 1e-3)
    if a == 0 and not (b == 0):
        assert not numbers_agree(a, b, 1e-3)


@given(WORDS, WORDS, SIGNED)
def test_other_words_never_agree(before, after, x):
    assume(before != after)
    assert not text_agrees(f"{before} {x:.4g}", f"{after} {x:.4g}")


@given(st.text(max_size=40), st.text(max_size=20))
def test_a_text_agrees_with_itself_and_begins_itself_followed_by_a_clause(text, clause):
    assert text_agrees(text, text)
    assert text_begins_with(f"{text}; {clause}", text)


@given(JSON)
def test_a_json_tree_agrees_with_itself(tree):
    assert disagreements(tree, tree) == []


@given(SIGNED, st.floats(min_value=2, max_value=1e6))
def test_a_leaf_moved_beyond_the_tolerance_is_named_by_its_path(x, factor):
    recorded = {"cover": {"bound": [1, x], "seconds": 0.5}, "solver": {"status": "optimal", "iterations": 9}}
    again = {"cover": {"bound": [1, x * (1 + factor * STORED_RELATIVE_TOLERANCE)], "seconds": 7.0},
             "solver": {"status": "optimal"}}
    assert disagreements(recorded, again, "details") == ["details.cover.bound[1]"]  # timing and solver particulars aside


def test_an_exact_pair_is_compared_on_both_parts_and_a_count_exactly():
    pair = {"float": 0.5, "exact": "1/2"}
    assert disagreements(pair, {"float": 0.5, "exact": "1/2"}) == []
    assert disagreements({"float": 0.5, "exact": "3/2"}, pair, "margin") == ["margin.exact"]
    assert disagreements({"float": 5.0, "exact": "1/2"}, pair, "margin") == ["margin.float"]
    assert disagreements(5, pair, "margin") == ["margin"]
    assert disagreements({"cells": 125}, {"cells": 126}) == ["cells"]
    assert disagreements({"ok": True}, {"ok": 1}) == ["ok"]
    assert disagreements({"x": math.nan}, {"x": math.nan}) == []
