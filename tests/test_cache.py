"""The on-disk cache changes how long a run takes, never what it returns."""

import pickle

import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from lyapcert.core import cache
from lyapcert.core.gainfile import load_gain_file
from lyapcert.exact.identities import check_zero
from lyapcert.registry import get_proof, shipped_gain_files
from lyapcert.engine.runner import verify


@pytest.fixture
def fresh_cache(tmp_path):
    yield cache.configure(True, tmp_path / "cache")
    cache.configure(True)  # back to the session's directory (from the environment)


def _verdicts(proof_id, name):
    proof = get_proof(proof_id)
    path = next(p for p in shipped_gain_files(proof_id) if p.stem.endswith("." + name))
    body = verify(proof, load_gain_file(path, proof.schema, proof.id)).to_dict()
    return [(o["id"], o["verdict"], o["margin"], o["message"], o["witness"], o["certificates"])
            for o in body["obligations"]]


def test_verdicts_and_margins_identical_cold_warm_and_bypassed(fresh_cache, tmp_path):
    cold = _verdicts("ecf-transform", "bounded-reference")
    assert fresh_cache.stats.written > 0 and fresh_cache.stats.rejected == 0
    remembered = _verdicts("ecf-transform", "bounded-reference")  # the identities decided in this process
    cache.forget_memos()
    warm_cache = cache.configure(True, tmp_path / "cache")
    warm = _verdicts("ecf-transform", "bounded-reference")
    assert warm_cache.stats.hits > 0 and warm_cache.stats.written == 0
    cache.configure(False)
    bypassed = _verdicts("ecf-transform", "bounded-reference")
    assert cold == remembered == warm == bypassed


def test_identity_decisions_remembered_in_process_are_the_decisions_and_are_forgotten_with_the_cache(fresh_cache):
    x, y = sympy.symbols("x y")
    true = sympy.sin(x + y) - sympy.sin(x) * sympy.cos(y) - sympy.cos(x) * sympy.sin(y)
    false = sympy.sin(x + y) - sympy.sin(x) * sympy.cos(y)
    first = [check_zero(e) for e in (true, false, sympy.Matrix([[true, 0], [0, false]]))]
    written = fresh_cache.stats.written
    again = [check_zero(e) for e in (sympy.sin(x + y) - sympy.sin(x) * sympy.cos(y) - sympy.cos(x) * sympy.sin(y),
                                     false, sympy.Matrix([[true, 0], [0, false]]))]
    assert [o.status for o in first] == [o.status for o in again] == ["proved", "refuted", "refuted"]
    assert [vars(o) for o in first] == [vars(o) for o in again]
    assert fresh_cache.stats.hits == 0 and fresh_cache.stats.written == written  # not even the disk was asked
    again[1].witness["point"].clear()  # a caller's copy: the remembered outcome is not changed through it
    assert check_zero(false).witness["point"]
    cache.configure(False)  # another cache (none): nothing remembered from before is used
    with_none = check_zero(false)
    assert vars(with_none) == vars(first[1])


def test_corrupted_entries_are_detected_and_recomputed(fresh_cache, tmp_path):
    cold = _verdicts("ecf-transform", "paper")
    entries = [p for p in (tmp_path / "cache" / "entries").rglob("*") if p.is_file()]
    assert entries
    for i, path in enumerate(entries):
        data = bytearray(path.read_bytes())
        if i % 2:
            data[-1] ^= 0xFF  # one flipped bit of the payload
        else:
            data = data[: len(data) // 2]  # truncated
        path.write_bytes(bytes(data))
    cache.forget_memos()
    again = cache.configure(True, tmp_path / "cache")
    assert _verdicts("ecf-transform", "paper") == cold
    assert again.stats.rejected == len(entries)  # every damaged entry was refused, then rewritten


def test_a_forged_entry_with_a_valid_layout_is_not_trusted(fresh_cache):
    expr = sympy.sin(sympy.Symbol("x")) ** 2 + sympy.cos(sympy.Symbol("x")) ** 2 - 1
    assert check_zero(expr).status == "proved"
    (path,) = [p for p in fresh_cache.directory.rglob("*") if p.is_file() and p.parent.parent.name == "entries"]
    data = path.read_bytes()
    forged = pickle.loads(data[len(b"lyapcert-cache/1\n") + 32:])
    forged.status = "refuted"
    path.write_bytes(data[: len(b"lyapcert-cache/1\n") + 32] + pickle.dumps(forged))  # old tag, new payload
    cache.forget_memos()  # the disk entry, not this process's memory, is what is tested here
    assert check_zero(expr).status == "proved"
    assert fresh_cache.stats.rejected == 1


def test_stale_code_makes_entries_unreachable(fresh_cache, monkeypatch):
    fresh_cache.put("ns", b"k", 1)
    assert fresh_cache.get("ns", b"k") == (True, 1)
    monkeypatch.setattr(cache, "code_fingerprint", lambda: "another version of lyapcert")
    assert fresh_cache.get("ns", b"k") == (False, None)


@settings(max_examples=60, deadline=None)
@given(key=st.binary(max_size=64), value=st.recursive(
    st.none() | st.booleans() | st.integers() | st.text(max_size=20) | st.floats(allow_nan=False),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=5), inner, max_size=4), max_leaves=12),
    flip=st.integers(min_value=0))
def test_round_trip_and_any_damaged_byte_is_rejected(tmp_path_factory, key, value, flip):
    store = cache.DiskCache(tmp_path_factory.mktemp("c"))
    store.put("prop", key, value)
    assert store.get("prop", key) == (True, value)
    path = store._entry("prop", key)
    data = bytearray(path.read_bytes())
    data[flip % len(data)] ^= 1 << (flip % 8)
    path.write_bytes(bytes(data))
    assert store.get("prop", key) == (False, None)
    assert store.stats.rejected == 1


def test_bypass_reads_and_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv("LYAPCERT_CACHE_DIR", str(tmp_path / "never"))
    cache.configure(False)
    try:
        assert cache.cached("ns", b"k", lambda: 7) == 7
        assert not (tmp_path / "never").exists()
    finally:
        cache.configure(True)


def test_an_unchanged_gain_file_reuses_its_outcome_and_a_changed_one_is_checked_again(fresh_cache, tmp_path):
    from lyapcert.gainset_check import check_gain_set

    source = next(p for p in shipped_gain_files("ecf-transform") if p.stem.endswith(".bounded-reference"))
    copy = tmp_path / source.name
    copy.write_bytes(source.read_bytes() + f"\n# {tmp_path}\n".encode())  # bytes no earlier test checked
    cold = check_gain_set("ecf-transform", str(copy))
    warm = check_gain_set("ecf-transform", str(copy))
    assert not cold.get("from_cache") and warm["from_cache"] is True
    assert warm["body"] == cold["body"] and warm["rows"] == cold["rows"]
    copy.write_bytes(source.read_bytes() + b"\n# an edit: the file is no longer the one checked\n")
    assert not check_gain_set("ecf-transform", str(copy)).get("from_cache")
    assert not check_gain_set("ecf-transform", str(copy), cache_enabled=False).get("from_cache")


def test_the_christoffel_derivation_is_shared_but_each_caller_gets_its_own_matrix():
    from lyapcert.models.mechanics import christoffel_coriolis, planar_two_link

    arm = planar_two_link()
    first = christoffel_coriolis(arm.D, arm.q, arm.qdot)
    first[0, 0] = sympy.Symbol("scribbled")
    second = christoffel_coriolis(sympy.Matrix(arm.D), list(arm.q), list(arm.qdot))
    assert second[0, 0] != sympy.Symbol("scribbled") and isinstance(second, sympy.MutableDenseMatrix)
    skew = arm.D_dot - 2 * second
    assert (skew + skew.T).applyfunc(sympy.simplify) == sympy.zeros(2, 2)


def test_a_model_constant_is_computed_once_per_model_and_is_the_same_result(fresh_cache):
    """R3 (γ = sup‖∂τg/∂q‖₂) depends on the model alone: the second gain set of the same arm reuses it, gets the
    same value and evidence, and a scribble on one report's copy reaches neither the memo nor the next report."""
    from lyapcert.checks import generic
    from lyapcert.core.gainfile import parse_gain_text
    from lyapcert.registry import gains_dir

    proof = get_proof("rigid-position-feedback")
    text = (gains_dir() / "rigid-position-feedback.refuted.toml").read_text(encoding="utf-8")
    assert "Kp = [10, 10]" in text

    def r3(kp, tolerances=None):
        gains = parse_gain_text(text.replace("Kp = [10, 10]", f"Kp = [{kp}, {kp}]"), proof.schema, proof.id)
        options = {} if tolerances is None else {"tolerances": tolerances}
        return verify(proof, gains, only={"R3", "R4"}, **options).results

    generic._MODEL_CONSTANTS.clear()
    first = r3(10)
    assert len(generic._MODEL_CONSTANTS) == 1
    first["R3"].value["argmax"].append("scribbled")
    second = r3(50)
    assert len(generic._MODEL_CONSTANTS) == 1  # the same model: no second entry
    assert second["R3"].value["argmax"] and "scribbled" not in second["R3"].value["argmax"]
    cache.forget_memos()
    recomputed = r3(50)
    for result in (recomputed["R3"], second["R3"]):
        result.details["interval_cross_check"]["stats"].pop("seconds")  # the one timing inside the evidence
    for key in ("verdict", "value", "details", "certificates", "message"):
        assert getattr(recomputed["R3"], key) == getattr(second["R3"], key)
    assert (first["R4"].verdict.value, second["R4"].verdict.value) == ("refuted", "proved")
