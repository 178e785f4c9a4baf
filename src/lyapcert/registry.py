"""Discovery of the shipped proofs and their gain sets.

Every module of the ``lyapcert.proofs`` package (the repository's ``proofs/``
directory) that defines ``PROOF`` is a proof; its gain sets are the files
``proofs/gains/<proof id>.<name>.toml``.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import pkgutil
import sys
from importlib import util
from pathlib import Path

from lyapcert.core.errors import InputError
from lyapcert.core.obligation import Proof
from lyapcert.core.cache import cached
from lyapcert.core.hints import ship_hints_from

__all__ = ["all_proofs", "get_proof", "proof_ids", "proof_listing", "computed_listing", "shipped_listing",
           "write_shipped_listing", "proofs_digest", "gains_dir", "shipped_gain_files", "LISTING_FILE"]

#: the listing shipped beside the proof modules, so a fresh install lists the proofs without importing them
LISTING_FILE = "listing.json"
_LISTING_FORMAT = "lyapcert-listing/1"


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
    ship_hints_from(gains_dir())  # the shipped sets' timings: how to split work until this machine has its own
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


def _proofs_directory() -> Path:
    spec = util.find_spec("lyapcert.proofs")  # located, not imported
    return Path(list(spec.submodule_search_locations)[0])


def proofs_digest() -> str:
    """SHA-256 over the names and bytes of the proof modules: what the shipped listing was made from."""
    digest = hashlib.sha256()
    for path in sorted(_proofs_directory().glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def computed_listing() -> list[dict]:
    """The listing read from the imported proofs (every proof module, and sympy, scipy, ... with them)."""
    return [{"id": proof.id, "title": proof.title, "obligations": [o.id for o in proof.obligations],
             "objectives": list(proof.synthesis.objectives) if proof.synthesis else [],
             "share_group": proof.share_group}
            for proof in all_proofs().values()]


def _well_formed(entry) -> bool:
    return (isinstance(entry, dict) and isinstance(entry.get("id"), str) and isinstance(entry.get("title"), str)
            and all(isinstance(entry.get(k), list) and all(isinstance(x, str) for x in entry[k])
                    for k in ("obligations", "objectives"))
            and (entry.get("share_group") is None or isinstance(entry["share_group"], str)))


def shipped_listing() -> list[dict] | None:
    """The shipped listing when it was made from these very proof modules (and is well formed), else None."""
    try:
        document = json.loads((_proofs_directory() / LISTING_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(document, dict) or document.get("format") != _LISTING_FORMAT:
        return None
    proofs = document.get("proofs")
    if document.get("proofs_digest") != proofs_digest() or not isinstance(proofs, list):
        return None
    if not all(_well_formed(entry) for entry in proofs):
        return None
    return proofs


def write_shipped_listing() -> Path:
    """Write the listing of the imported proofs beside them (``python -m lyapcert.registry --write-listing``)."""
    path = _proofs_directory() / LISTING_FILE
    document = {"format": _LISTING_FORMAT, "proofs_digest": proofs_digest(), "proofs": computed_listing()}
    path.write_text(json.dumps(document, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    return path


def proof_listing() -> list[dict]:
    """What ``lyapcert list`` prints, as plain data, without importing a proof where that can be avoided:
    the shipped listing when it matches the proof modules, then the on-disk cache (under the code's
    fingerprint), and only then the imports of every proof. A test keeps the shipped listing equal to
    the imported one."""
    shipped = shipped_listing()
    if shipped is not None:
        return shipped
    return cached("proof-listing", b"", computed_listing)


def gains_dir() -> Path:
    return _proofs_directory() / "gains"


def shipped_gain_files(proof_id: str) -> list[Path]:
    return sorted(gains_dir().glob(f"{proof_id}.*.toml"))


if __name__ == "__main__":
    if sys.argv[1:] != ["--write-listing"]:
        sys.exit("usage: python -m lyapcert.registry --write-listing   (rewrite proofs/listing.json)")
    print(f"wrote {write_shipped_listing()}")
