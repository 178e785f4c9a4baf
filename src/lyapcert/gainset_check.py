"""One unit of ``lyapcert check``: verify one gain file against the verdicts it records.

The unit takes and returns plain data, so it runs the same in this process or on a Dask worker; the
caller assembles the table, the JSON files and the JUnit report from what it returns.
"""

from __future__ import annotations

import hashlib
import time
import tomllib
from pathlib import Path

from lyapcert.engine.execution import emit
from lyapcert.core.tolerances import DEFAULT_TOLERANCES
from lyapcert.core import cache
from lyapcert.core.hints import hints_path, read_hints, record_hints
from lyapcert.core.errors import GainFileError, InputError
from lyapcert.core.gainfile import load_gain_file, read_gain_text
from lyapcert.engine.obligation_units import verify_on
from lyapcert.registry import gains_dir, get_proof, proof_ids

__all__ = ["check_gain_set", "check_gain_sets", "user_gain_units", "SLOW_OBLIGATION_SECONDS"]

#: the seconds per gain set: shipped beside the gain files, and this machine's own in the cache directory
SET_HINTS = "set-seconds.json"
#: obligations that take longer than this are announced in the progress log
SLOW_OBLIGATION_SECONDS = 5.0


def check_gain_set(proof_id: str, path: str, cache_enabled: bool = True, html: bool = False) -> dict:
    """Verify the gain file ``path`` of ``proof_id``; returns the result document and the table rows (and, with
    ``html``, the set's HTML page, its figures drawn here from this process's runs)."""

    cache.configure(cache_enabled)
    started = time.perf_counter()
    proof = get_proof(proof_id)
    gains = load_gain_file(path, proof.schema, proof.id)
    unit = f"{proof.id}.{gains.name}"
    emit({"event": "start", "unit": unit})
    # the whole outcome of an unchanged gain file under unchanged code (the cache key holds the code
    # fingerprint): a re-run recomputes only the sets that changed
    key = hashlib.sha256("\0".join([proof.id, gains.sha256, str(path), repr(DEFAULT_TOLERANCES)]).encode()).digest()
    active = cache.active_cache()
    found, stored = active.get("gain-set-outcome", key) if active is not None else (False, None)
    if found:
        outcome = {**stored, "from_cache": True, "seconds": time.perf_counter() - started}
        if html:  # the cached outcome holds no runs: the figures need the simulations made again
            outcome["html"] = _page(proof, gains, outcome["body"], {}, "the check's outcome came from the cache, so "
                                    "the figures come from runs made again for them")
        emit({"event": "done", "unit": unit, "seconds": outcome["seconds"], "verdict": outcome["verdict"],
              "failures": outcome["failures"], "from_cache": True})
        return outcome

    def announce(obligation, result):
        if result.seconds >= SLOW_OBLIGATION_SECONDS:
            emit({"event": "obligation", "unit": unit, "id": obligation.id, "seconds": result.seconds,
                  "verdict": result.verdict.value})

    # in this process (the check spreads whole sets over the workers); it keeps the timings and links a verify's split reads
    report = verify_on(None, proof, gains, on_result=announce, load_proof=get_proof)
    mismatches = {m[0] for m in report.expectation_mismatches()}
    rows = []
    for obligation in proof.obligations:
        result = report.results[obligation.id]
        expected = gains.expected.get(obligation.id)
        expected_text = expected.value if expected else f">= {obligation.required.value}"
        ok = obligation.id not in mismatches
        rows.append((proof.id, gains.name, obligation.id, expected_text, result.verdict.value, result.margin, ok))
    outcome = {"unit": unit, "proof": proof.id, "gain_set": gains.name, "body": report.to_dict(), "rows": rows,
               "failures": len(mismatches), "verdict": report.verdict.value,
               "seconds": time.perf_counter() - started, "cache": active.stats.to_dict() if active else None}
    if active is not None:
        active.put("gain-set-outcome", key, {k: v for k, v in outcome.items() if k != "cache"})
    if html:
        outcome["html"] = _page(proof, gains, outcome["body"], report.results, "")
    emit({"event": "done", "unit": unit, "seconds": outcome["seconds"], "verdict": outcome["verdict"],
          "failures": outcome["failures"]})
    return outcome


def _page(proof, gains, body: dict, results: dict, remark: str) -> str:
    from lyapcert.html_report import report_figures, report_html

    figures, note = report_figures(proof, gains, results)
    return report_html(body, figures, f"{note}; {remark}" if remark else note)


def check_gain_sets(sets: list, cache_enabled: bool = True, html: bool = False) -> list[dict]:
    """check_gain_set for each (proof id, path), in order, in one process (their proofs share results)."""
    return [check_gain_set(proof_id, path, cache_enabled, html) for proof_id, path in sets]


def cost_hints() -> dict:
    """Seconds each gain set took last time (unit -> seconds): the order in which sets are handed to the
    workers (longest first). This machine's last run (in the cache directory) over the times shipped with the
    gain sets. A scheduling hint only: it never changes a result."""

    return read_hints(gains_dir() / SET_HINTS) | read_hints(hints_path(SET_HINTS))


def record_costs(outcomes: list[dict]) -> None:
    record_hints(SET_HINTS, {o["unit"]: o["seconds"] for o in outcomes if not o.get("from_cache")}, base=cost_hints())


def _declared_proof(path: Path, named: bool) -> str | None:
    """The ``proof = "..."`` of a gain file; None for a TOML file without one found in a directory."""
    try:
        document = tomllib.loads(read_gain_text(path))
    except tomllib.TOMLDecodeError as exc:
        raise GainFileError(path, "(syntax)", "valid TOML", str(exc)) from None
    proof_id = document.get("proof")
    if proof_id is None and not named:
        return None
    if not isinstance(proof_id, str) or proof_id not in proof_ids():
        raise GainFileError(path, "proof", f"one of {', '.join(proof_ids())}",
                            "no proof key" if proof_id is None else repr(proof_id))
    return proof_id


def user_gain_units(paths: list[str]) -> list[tuple[str, str]]:
    """(proof id, path) for ``check --gains``: each named file, and every TOML file with a ``proof =`` key under
    each named directory (sorted). Every file is read and validated against its proof's schema here, before any
    work starts, so a bad file is refused at once."""
    units, named = [], {}
    for given in paths:
        path = Path(given)
        if path.is_dir():
            found = [(f, _declared_proof(f, named=False)) for f in sorted(path.rglob("*.toml")) if f.is_file()]
            found = [(f, proof_id) for f, proof_id in found if proof_id is not None]
            if not found:
                raise InputError(f"--gains: {given}: no TOML file with a proof = key under this directory")
        elif path.is_file():
            found = [(path, _declared_proof(path, named=True))]
        else:
            raise InputError(f"--gains: {given}: no such file or directory")
        for file, proof_id in found:
            proof = get_proof(proof_id)
            gains = load_gain_file(file, proof.schema, proof.id)  # raises GainFileError naming the file and field
            unit = (proof_id, str(file.resolve()))
            if unit in units:
                continue
            name = f"{proof_id}.{gains.name}"
            if name in named:  # the reports and JSON files are named PROOF.SET: two files must not share one
                raise InputError(f"--gains: {named[name]} and {file} both name gain set '{gains.name}' of "
                                 f"{proof_id}; give one of them another name = \"...\"")
            named[name] = file
            units.append(unit)
    return units
