"""Scheduling hints: the seconds units of work took last time on this machine, kept in the cache directory.

A hint orders a queue or balances a split; it never changes a result. Unreadable hints read as none, and a
hint that cannot be written is dropped: either way the run is only slower.

They live in ``$LYAPCERT_HINTS_DIR`` when it is set, else in the cache directory; with the cache bypassed there
are none. The test suite gives every test a directory of its own, so that no test reads a figure another
recorded.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from lyapcert.core.cache import active_cache
from lyapcert.core.outputs import write_atomic

__all__ = ["HINTS_DIR_ENV", "hints_path", "read_hints", "record_hints", "read_links", "record_links", "ship_hints_from",
           "shipped_hints", "shipped_links"]

HINTS_DIR_ENV = "LYAPCERT_HINTS_DIR"

#: directories of hint files shipped with the code (the shipped gain sets' timings on a reference machine):
#: the estimates until this machine has its own
_SHIPPED: list[Path] = []


def ship_hints_from(directory: Path) -> None:
    if directory not in _SHIPPED:
        _SHIPPED.append(directory)


def shipped_hints(name: str) -> dict:
    out: dict = {}
    for directory in _SHIPPED:
        out |= read_hints(directory / name)
    return out


def shipped_links(name: str) -> dict:
    out: dict = {}
    for directory in _SHIPPED:
        out |= read_links(directory / name)
    return out


def hints_path(name: str) -> Path | None:
    """The hint file ``name``: in ``$LYAPCERT_HINTS_DIR``, else in the active cache (None when it is bypassed)."""
    cache = active_cache()
    if cache is None:
        return None
    directory = os.environ.get(HINTS_DIR_ENV)
    return Path(directory) / name if directory else cache.directory / name


def read_hints(path: Path | None) -> dict:
    """key -> seconds from a hint file; {} when there is none or it is damaged."""
    try:
        hints = json.loads(path.read_text(encoding="utf-8")) if path else {}
    except (OSError, ValueError):
        return {}
    return {k: float(v) for k, v in hints.items() if isinstance(v, (int, float))} if isinstance(hints, dict) else {}


def record_hints(name: str, new: dict, base: dict | None = None) -> None:
    """Write ``base`` (by default the file's own hints) updated with ``new`` to the hint file ``name``."""
    path = hints_path(name)
    if path is None:
        return
    hints = (read_hints(path) if base is None else base) | {k: round(float(v), 2) for k, v in new.items()}
    try:
        write_atomic(path, json.dumps(hints, indent=1, sort_keys=True) + "\n")
    except OSError:
        pass


def read_links(path: Path | None) -> dict[str, dict[str, float]]:
    """key -> {name: seconds} from a link file; {} when there is none or it is damaged."""
    try:
        links = json.loads(path.read_text(encoding="utf-8")) if path else {}
    except (OSError, ValueError):
        return {}
    if not isinstance(links, dict):
        return {}
    return {k: {n: float(x) for n, x in v.items() if isinstance(n, str) and isinstance(x, (int, float))}
            for k, v in links.items() if isinstance(v, dict)}


def record_links(name: str, new: dict[str, dict[str, float]]) -> None:
    """Merge ``new`` (key -> {name: seconds}) into the link file ``name``, keeping each link's largest seconds:
    links only ever group work, so they accumulate."""
    path = hints_path(name)
    if path is None or not any(new.values()):
        return
    links = read_links(path)
    before = {k: dict(v) for k, v in links.items()}
    for key, names in new.items():
        kept = links.setdefault(key, {})
        for n, seconds in names.items():
            kept[n] = round(max(kept.get(n, 0.0), float(seconds)), 2)
    if links == before:
        return
    try:
        write_atomic(path, json.dumps(links, indent=1, sort_keys=True) + "\n")
    except OSError:
        pass
