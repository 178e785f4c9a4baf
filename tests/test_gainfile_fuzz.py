"""Malformed gain files for every proof's schema: each is read or refused with a GainFileError naming a
field, never another exception."""

import copy
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lyapcert.core.errors import GainFileError
from lyapcert.core.gainfile import Choice, Matrix, Scalar, Text, Vector, dump_gain_document, parse_gain_document
from lyapcert.registry import get_proof, proof_ids, shipped_gain_files

ROOT = Path(__file__).resolve().parent.parent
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


# the writer (core.gainfile.dump_gain_document, which synthesize uses): every field a gain file may hold reads back
# as written, [model] lock and limits, DH rows, text with quotes, control characters and non-ASCII keys included
toml_scalar = (st.integers(-2**63, 2**63 - 1) | st.floats(allow_nan=False, allow_infinity=False) | st.booleans()
               | st.text(max_size=12))
toml_value = st.recursive(toml_scalar, lambda children: st.lists(children, max_size=3)
                          | st.dictionaries(st.text(max_size=6), children, max_size=3), max_leaves=10)
number = st.integers(-10**6, 10**6) | st.floats(-1e6, 1e6) | st.sampled_from(["pi/2", "-981/100", "1/3"])


def _field_value(spec):
    """A value of the shape a field spec reads (whether it also validates is not the writer's business)."""
    if isinstance(spec, Scalar):
        return number
    if isinstance(spec, Vector):
        return st.lists(number, min_size=1, max_size=4)
    if isinstance(spec, Matrix):
        return st.integers(1, 3).flatmap(lambda n: st.lists(st.lists(number, min_size=n, max_size=n), min_size=n,
                                                            max_size=n))
    if isinstance(spec, Choice):
        return st.sampled_from(spec.values)
    if isinstance(spec, Text):
        return st.text(max_size=20)
    if spec.kind is list:  # a DH table: rows of inline tables
        return st.lists(st.dictionaries(st.text(max_size=6), toml_value, max_size=4), max_size=3)
    return st.dictionaries(st.text(max_size=8), toml_value, max_size=4)  # lock = { joint = value }, limits, …


@st.composite
def gain_documents(draw):
    proof = get_proof(draw(st.sampled_from(sorted(proof_ids()))))
    document = {"proof": proof.id, "name": draw(st.text(max_size=10)), "description": draw(st.text(max_size=40))}
    for section, fields in proof.schema.sections.items():
        chosen = draw(st.lists(st.sampled_from(sorted(fields)), unique=True, max_size=len(fields)))
        document[section] = {name: draw(_field_value(fields[name])) for name in chosen}
    document["expected"] = {o.id: draw(st.sampled_from(["proved", "refuted", "inconclusive", "holds-numerically"]))
                            for o in draw(st.lists(st.sampled_from(proof.obligations), unique_by=lambda o: o.id,
                                                   max_size=3))}
    return document


@settings(max_examples=300, deadline=None)
@given(document=gain_documents())
def test_a_written_gain_document_reads_back_as_it_was(document):
    assert tomllib.loads(dump_gain_document(document, header="written\nby a test")) == document


@pytest.mark.parametrize("path", [p for proof_id in proof_ids() for p in shipped_gain_files(proof_id)]
                         + sorted((ROOT / "examples").rglob("*.toml")), ids=lambda p: p.name)
def test_every_shipped_and_example_gain_file_round_trips_through_the_writer(path):
    document = tomllib.loads(path.read_text(encoding="utf-8"))
    if "proof" not in document:  # a [model] table of its own (examples/arm3/arm3.toml)
        document = {"proof": "vobcde-known-robot", "model": document["model"]}
    proof = get_proof(document["proof"])
    again = tomllib.loads(dump_gain_document(document))
    assert again == document
    if "gains" in document:  # and it reads to the same exact values
        assert parse_gain_document(again, proof.schema, proof.id, str(path)).values == \
            parse_gain_document(document, proof.schema, proof.id, str(path)).values
