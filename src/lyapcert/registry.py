"""Discovery of the shipped proofs and their gain sets.

Every module of the ``lyapcert.proofs`` package (the repository's ``proofs/``
directory) that defines ``PROOF`` is a proof; its gain sets are the files
``proofs/gains/<proof id>.<name>.toml``. Adding a paper touches no library code.
"""

from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path

from .errors import InputError
from .obligation import Proof

__all__ = ["all_proofs", "get_proof", "gains_dir", "shipped_gain_files"]


def _proofs_package():
    return importlib.import_module("lyapcert.proofs")


def all_proofs() -> dict[str, Proof]:
    package = _proofs_package()
    proofs: dict[str, Proof] = {}
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda i: i.name):
        module = importlib.import_module(f"{package.__name__}.{info.name}")
        proof = getattr(module, "PROOF", None)
        if isinstance(proof, Proof):
            proofs[proof.id] = proof
    return proofs


def get_proof(proof_id: str) -> Proof:
    proofs = all_proofs()
    if proof_id not in proofs:
        known = ", ".join(sorted(proofs)) or "(none)"
        raise InputError(f"unknown proof '{proof_id}'; known proofs: {known}")
    return proofs[proof_id]


def gains_dir() -> Path:
    return Path(list(_proofs_package().__path__)[0]) / "gains"


def shipped_gain_files(proof_id: str) -> list[Path]:
    return sorted(gains_dir().glob(f"{proof_id}.*.toml"))
