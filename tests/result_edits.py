"""Edits of a saved result as a forger makes them: the change, then the digest recomputed."""

import copy
import json

from lyapcert.core.gainfile import load_gain_file
from lyapcert.engine.runner import digest_of, verify
from lyapcert.registry import gains_dir


def saved_result(proof, gain_set: str) -> dict:
    """The JSON a user would save for a shipped gain set (``gain_set``: the name after the proof id)."""
    gains = load_gain_file(gains_dir() / f"{proof.id}.{gain_set}.toml", proof.schema, proof.id)
    return json.loads(json.dumps(verify(proof, gains).to_dict()))


def resealed(body: dict, edit) -> dict:
    tampered = copy.deepcopy(body)
    edit(tampered)
    tampered["digest"] = digest_of(tampered)
    return tampered


def by_id(body: dict, obligation_id: str) -> dict:
    return next(o for o in body["obligations"] if o["id"] == obligation_id)
