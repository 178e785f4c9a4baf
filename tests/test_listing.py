"""The shipped proof listing: what `lyapcert list` prints on a fresh install without importing a proof."""

import json

from lyapcert import registry
from lyapcert.core import cache


def test_shipped_listing_is_current():
    shipped = registry.shipped_listing()
    assert shipped is not None, ("proofs/listing.json is stale or missing: "
                                 "run `python -m lyapcert.registry --write-listing`")
    assert shipped == registry.computed_listing(), (
        "proofs/listing.json differs from the imported proofs: run `python -m lyapcert.registry --write-listing`")


def _shipped_copy(tmp_path, monkeypatch, edit):
    document = json.loads((registry._proofs_directory() / registry.LISTING_FILE).read_text(encoding="utf-8"))
    edit(document)
    fake = tmp_path / "proofs"
    fake.mkdir()
    for module in registry._proofs_directory().glob("*.py"):
        (fake / module.name).write_bytes(module.read_bytes())
    (fake / registry.LISTING_FILE).write_text(json.dumps(document), encoding="utf-8")
    monkeypatch.setattr(registry, "_proofs_directory", lambda: fake)
    return fake


def test_listing_from_other_modules_is_not_trusted(tmp_path, monkeypatch):
    fake = _shipped_copy(tmp_path, monkeypatch, lambda d: None)
    assert registry.shipped_listing() is not None
    (fake / "extra_proof.py").write_text("# a proof module the listing was not made from\n")
    assert registry.shipped_listing() is None


def test_malformed_listing_is_not_trusted(tmp_path, monkeypatch):
    def corrupt(document):
        document["proofs"][0]["obligations"] = "O1, O2"

    _shipped_copy(tmp_path, monkeypatch, corrupt)
    assert registry.shipped_listing() is None


def test_untrusted_listing_falls_back_to_the_imports(tmp_path, monkeypatch):
    def rename(document):
        document["proofs"][0]["title"] = "forged"

    fake = _shipped_copy(tmp_path, monkeypatch, rename)
    (fake / "extra_proof.py").write_text("# changes the digest\n")
    with cache.bypassed():
        listing = registry.proof_listing()
    assert "forged" not in [p["title"] for p in listing]
    assert [p["id"] for p in listing] == [p["id"] for p in registry.computed_listing()]
