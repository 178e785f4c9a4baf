"""Malformed gain files for every proof's schema: each is read or refused with a GainFileError naming a
field, never another exception."""

import copy
import tomllib

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lyapcert.core.errors import GainFileError
from lyapcert.core.gainfile import parse_gain_document
from lyapcert.registry import get_proof, proof_ids, shipped_gain_files

DOCUMENTS = {proof_id: tomllib.loads(shipped_gain_files(proof_id)[0].read_text(encoding="utf-8"))
             for proof_id in proof_ids()}

junk = st.recursive(
    st.none().map(lambda _: "") | st.booleans() | st.integers(-10**30, 10**30)
    | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=30)
    | st.sampled_from(["pi/0", "1e400", "2**99999", "((((2**64)**64)**64)**64)", "x", "__import__('os')", "[1, 2]",
                       "nan", "-oo", "1/3", "sqrt(2)", "\x00", "é"]),
    lambda children: st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=5), children, max_size=3),
    max_leaves=8)


def _paths(document, prefix=()):
    for key, value in document.items():
        yield prefix + (key,)
        if isinstance(value, dict):
            yield from _paths(value, prefix + (key,))


@pytest.mark.parametrize("proof_id", sorted(DOCUMENTS))
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_a_mutated_gain_file_is_read_or_refused_by_field(proof_id, data):
    proof = get_proof(proof_id)
    document = copy.deepcopy(DOCUMENTS[proof_id])
    paths = list(_paths(document))
    for _ in range(data.draw(st.integers(1, 3))):
        path = data.draw(st.sampled_from(paths))
        target = document
        for key in path[:-1]:
            target = target.get(key) if isinstance(target, dict) else None
            if not isinstance(target, dict):
                break
        else:
            if data.draw(st.booleans()):
                target[path[-1]] = data.draw(junk)
            else:
                target.pop(path[-1], None)
    if data.draw(st.booleans()):
        document[data.draw(st.text(min_size=1, max_size=8))] = data.draw(junk)
    try:
        parse_gain_document(document, proof.schema, proof.id, "fuzz.toml")
    except GainFileError as exc:
        assert "fuzz.toml" in str(exc) and "expected" in str(exc)
