"""One unit of ``lyapcert check``: verify one gain file against the verdicts it records.

The unit takes and returns plain data, so it runs the same in this process or on a Dask worker; the
caller assembles the table, the JSON files and the JUnit report from what it returns.
"""

from __future__ import annotations

import hashlib
import time
import json

from lyapcert.engine.execution import emit
from lyapcert.core.tolerances import DEFAULT_TOLERANCES
from lyapcert.core import cache
from lyapcert.core.cache import active_cache
from lyapcert.core.gainfile import load_gain_file
from lyapcert.core.outputs import write_atomic
from lyapcert.engine.runner import verify
from lyapcert.registry import gains_dir, get_proof

__all__ = ["check_gain_set", "check_gain_sets", "SLOW_OBLIGATION_SECONDS"]

#: obligations that take longer than this are announced in the progress log
SLOW_OBLIGATION_SECONDS = 5.0


def check_gain_set(proof_id: str, path: str, cache_enabled: bool = True) -> dict:
    """Verify the gain file ``path`` of ``proof_id``; returns the result document and the table rows."""

    cache.configure(cache_enabled)
    started = time.perf_counter()
    proof = get_proof(proof_id)
    gains = load_gain_file(path, proof.schema, proof.id)
    unit = f"{proof.id}.{gains.name}"
    emit({"event": "start", "unit": unit})
    # the whole outcome of an unchanged gain file under unchanged code (the cache key holds the code
    # fingerprint): a re-run recomputes only the sets that changed
    key = hashlib.sha256("\0".join([proof.id, gains.sha256, repr(DEFAULT_TOLERANCES)]).encode()).digest()
    active = cache.active_cache()
    found, stored = active.get("gain-set-outcome", key) if active is not None else (False, None)
    if found:
        outcome = {**stored, "from_cache": True, "seconds": time.perf_counter() - started}
        emit({"event": "done", "unit": unit, "seconds": outcome["seconds"], "verdict": outcome["verdict"],
              "failures": outcome["failures"], "from_cache": True})
        return outcome

    def announce(obligation, result):
        if result.seconds >= SLOW_OBLIGATION_SECONDS:
            emit({"event": "obligation", "unit": unit, "id": obligation.id, "seconds": result.seconds,
                  "verdict": result.verdict.value})

    report = verify(proof, gains, on_result=announce)
    mismatches = {m[0] for m in report.expectation_mismatches()}
    rows, cases = [], []
    for obligation in proof.obligations:
        result = report.results[obligation.id]
        expected = gains.expected.get(obligation.id)
        expected_text = expected.value if expected else f">= {obligation.required.value}"
        ok = obligation.id not in mismatches
        rows.append((proof.id, gains.name, obligation.id, expected_text, result.verdict.value, result.margin, ok))
        cases.append((unit, obligation.id, ok, f"expected {expected_text}, got {result.verdict.value}: {result.message}",
                      result.seconds))
    outcome = {"unit": unit, "proof": proof.id, "gain_set": gains.name, "body": report.to_dict(), "rows": rows,
               "cases": cases, "failures": len(mismatches), "verdict": report.verdict.value,
               "seconds": time.perf_counter() - started, "cache": active.stats.to_dict() if active else None}
    if active is not None:
        active.put("gain-set-outcome", key, {k: v for k, v in outcome.items() if k != "cache"})
    emit({"event": "done", "unit": unit, "seconds": outcome["seconds"], "verdict": outcome["verdict"],
          "failures": outcome["failures"]})
    return outcome


def check_gain_sets(sets: list, cache_enabled: bool = True) -> list[dict]:
    """check_gain_set for each (proof id, path), in order, in one process (their proofs share results)."""
    return [check_gain_set(proof_id, path, cache_enabled) for proof_id, path in sets]


def _hints_path():

    cache = active_cache()
    return None if cache is None else cache.directory / "set-seconds.json"


def _read_hints(path) -> dict:
    try:
        hints = json.loads(path.read_text(encoding="utf-8")) if path else {}
    except (OSError, ValueError):
        return {}
    return {k: float(v) for k, v in hints.items() if isinstance(v, (int, float))} if isinstance(hints, dict) else {}


def cost_hints() -> dict:
    """Seconds each gain set took last time (unit -> seconds): the order in which sets are handed to the
    workers (longest first). This machine's last run (in the cache directory) over the times shipped with the
    gain sets. A scheduling hint only: it never changes a result."""

    return _read_hints(gains_dir() / "set-seconds.json") | _read_hints(_hints_path())


def record_costs(outcomes: list[dict]) -> None:

    path = _hints_path()
    if path is None:
        return
    hints = cost_hints() | {o["unit"]: round(o["seconds"], 2) for o in outcomes if not o.get("from_cache")}
    try:
        write_atomic(path, json.dumps(hints, indent=1, sort_keys=True) + "\n")
    except OSError:
        pass
