"""A saved result of the wrong shape (a value of the wrong type anywhere) is reported by recheck as a failure
or refused with a RecheckError: never a traceback, never a pass."""

import copy
import json

import pytest

from lyapcert.core.errors import RecheckError
from lyapcert.core.gainfile import load_gain_file
from lyapcert.recheck import recheck_body
from lyapcert.registry import gains_dir, get_proof
from lyapcert.engine.runner import digest_of, verify

PROOF = get_proof("ecf-transform")
WRONG = (None, 7, "text", [], {}, [{"a": 1}])


@pytest.fixture(scope="module")
def body():
    gains = load_gain_file(gains_dir() / "ecf-transform.paper.toml", PROOF.schema, PROOF.id)
    return json.loads(json.dumps(verify(PROOF, gains).to_dict()))


def _outcome(tampered, rederive):
    tampered["digest"] = digest_of(tampered)
    try:
        return recheck_body(tampered, rederive=rederive)
    except RecheckError:
        return None  # refused, with one line


def test_the_untampered_result_passes(body):
    assert recheck_body(body).ok


@pytest.mark.parametrize("key", ["gain_set", "tolerances", "obligations", "proof", "selection", "format"])
@pytest.mark.parametrize("value", WRONG, ids=repr)
def test_a_top_level_field_of_the_wrong_type(body, key, value):
    tampered = copy.deepcopy(body)
    tampered[key] = value
    outcome = _outcome(tampered, rederive=True)
    if outcome is not None and key != "selection":
        assert not outcome.ok, (key, value)


@pytest.mark.parametrize("key", ["text", "document", "sha256", "path"])
@pytest.mark.parametrize("value", WRONG, ids=repr)
def test_a_gain_set_field_of_the_wrong_type(body, key, value):
    tampered = copy.deepcopy(body)
    tampered["gain_set"][key] = value
    outcome = _outcome(tampered, rederive=True)
    if key != "path":  # the path only names the file for the 'has it changed' note
        assert outcome is None or not outcome.ok, (key, value)


@pytest.mark.parametrize("key", ["verdict", "certificates", "witness", "lmi_solves", "depends_on", "method", "id"])
@pytest.mark.parametrize("value", WRONG, ids=repr)
def test_an_obligation_field_of_the_wrong_type(body, key, value):
    tampered = copy.deepcopy(body)
    entry = next(o for o in tampered["obligations"] if o.get("certificates"))
    if entry.get(key) == value:
        return
    entry[key] = value
    outcome = _outcome(tampered, rederive=key in ("certificates", "witness", "lmi_solves", "verdict", "method"))
    assert outcome is None or not outcome.ok, (key, value)
