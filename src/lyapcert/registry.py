"""Discovery of the shipped proofs and their gain sets.

Every module of the ``lyapcert.proofs`` package (the repository's ``proofs/``
directory) that defines ``PROOF`` is a proof; its gain sets are the files
``proofs/gains/<proof id>.<name>.toml``.
"""

from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path

from lyapcert.core.errors import InputError
from lyapcert.core.obligation import Proof
from lyapcert.core.cache import cached

__all__ = ["all_proofs", "get_proof", "proof_ids", "proof_listing", "gains_dir", "shipped_gain_files"]


def _proofs_package():
    return importlib.import_module("lyapcert.proofs")


def _module_names() -> list[str]:
    return sorted(info.name for info in pkgutil.iter_modules(_proofs_package().__path__))


def proof_ids() -> list[str]:
    """The ids of the shipped proofs, without importing them: module ``a_b`` declares proof ``a-b``
    (get_proof checks that it does)."""
    return [name.replace("_", "-") for name in _module_names()]


def all_proofs() -> dict[str, Proof]:
    package = _proofs_package()
    proofs: dict[str, Proof] = {}
    for name in _module_names():
        module = importlib.import_module(f"{package.__name__}.{name}")
        proof = getattr(module, "PROOF", None)
        if isinstance(proof, Proof):
            proofs[proof.id] = proof
    return proofs


def get_proof(proof_id: str, *, option: str | None = None) -> Proof:
    """The proof ``proof_id``; imports only its own module (and what that module needs)."""
    module_name = proof_id.replace("-", "_")
    if module_name.isidentifier() and module_name in _module_names():
        proof = getattr(importlib.import_module(f"{_proofs_package().__name__}.{module_name}"), "PROOF", None)
        if isinstance(proof, Proof) and proof.id == proof_id:
            return proof
    proofs = all_proofs()
    if proof_id not in proofs:
        known = ", ".join(sorted(proofs)) or "(none)"
        prefix = f"{option}: " if option else ""
        raise InputError(f"{prefix}unknown proof '{proof_id}'; known proofs: {known}")
    return proofs[proof_id]


def proof_listing() -> list[dict]:
    """What ``lyapcert list`` prints, as plain data; kept in the on-disk cache under the code's fingerprint,
    so a listing costs the imports of every proof only once per code version."""

    def compute():
        return [{"id": proof.id, "title": proof.title, "obligations": [o.id for o in proof.obligations],
                 "objectives": list(proof.synthesis.objectives) if proof.synthesis else [],
                 "share_group": proof.share_group}
                for proof in all_proofs().values()]

    return cached("proof-listing", b"", compute)


def gains_dir() -> Path:
    return Path(list(_proofs_package().__path__)[0]) / "gains"


def shipped_gain_files(proof_id: str) -> list[Path]:
    return sorted(gains_dir().glob(f"{proof_id}.*.toml"))
