"""Edits of a saved result as a forger makes them: the change, then the digest recomputed."""

import copy

from lyapcert.engine.runner import digest_of


def resealed(body: dict, edit) -> dict:
    tampered = copy.deepcopy(body)
    edit(tampered)
    tampered["digest"] = digest_of(tampered)
    return tampered


def by_id(body: dict, obligation_id: str) -> dict:
    return next(o for o in body["obligations"] if o["id"] == obligation_id)
