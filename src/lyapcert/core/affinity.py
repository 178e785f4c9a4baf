"""Which obligations share work in one process: the hints that keep them together when a set is split.

While an obligation is checked it is the *running* one (:func:`running`). A process memo notes who made each
entry and how long it took (:func:`note_made`), and who reads it again (:func:`note_reused`). An obligation that
reads an entry another obligation of the same proof made has shared that work with it. A split over workers that
separates the two does the work twice, so the planner keeps them in one unit when the work is costly. The links
only group obligations: where an obligation runs never changes its result (``engine.obligation_units`` returns
the serial result whatever the split), so a missing or stale link costs time, never a verdict.
"""

from __future__ import annotations

import functools
import time
from contextlib import contextmanager
from contextvars import ContextVar

__all__ = ["running", "current", "note_missed", "note_made", "note_reused", "take_links", "shared_memo"]

_RUNNING: ContextVar[tuple[str, str] | None] = ContextVar("lyapcert_running_obligation", default=None)
#: memo entry (hashed) -> ((proof id, obligation id) of the obligation that made it, the seconds it took)
_MAKERS: dict[int, tuple[tuple[str, str], float]] = {}
#: memo entry (hashed) -> when a memo lookup missed it (its computation starts)
_MISSED: dict[int, float] = {}
#: proof id -> obligation id -> obligation whose work it reused -> the seconds that work took
_LINKS: dict[str, dict[str, dict[str, float]]] = {}


@contextmanager
def running(proof_id: str, obligation_id: str):
    token = _RUNNING.set((proof_id, obligation_id))
    try:
        yield
    finally:
        _RUNNING.reset(token)


def current() -> tuple[str, str] | None:
    """(proof id, obligation id) of the obligation being checked, or None outside a check."""
    return _RUNNING.get()


def note_missed(entry) -> None:
    """A memo had no ``entry`` (hashable: the memo and its key): the running obligation computes it now."""
    if _RUNNING.get() is not None:
        _MISSED[hash(entry)] = time.perf_counter()


def note_made(entry, seconds: float | None = None) -> None:
    """``entry`` was computed by the running obligation, in ``seconds`` (default: since its miss was noted)."""
    who = _RUNNING.get()
    if who is None:
        return
    key = hash(entry)
    missed = _MISSED.pop(key, None)
    if seconds is None:
        seconds = time.perf_counter() - missed if missed is not None else 0.0
    _MAKERS.setdefault(key, (who, seconds))


def note_reused(entry) -> None:
    """``entry`` was read from a memo by the running obligation."""
    who = _RUNNING.get()
    if who is None:
        return
    made = _MAKERS.get(hash(entry))
    if made is None or made[0] == who or made[0][0] != who[0]:
        return
    reused = _LINKS.setdefault(who[0], {}).setdefault(who[1], {})
    reused[made[0][1]] = max(reused.get(made[0][1], 0.0), made[1])


def take_links(proof_id: str) -> dict[str, dict[str, float]]:
    """For a proof's obligations: whose work each reused, and the seconds that work took, since the last call
    (then forgotten)."""
    return _LINKS.pop(proof_id, {})


def shared_memo(maxsize: int | None = 128):
    """functools.lru_cache that also notes which obligation made each entry, in what time, and which reused it."""
    def wrap(function):
        cached = functools.lru_cache(maxsize=maxsize)(function)
        name = f"{function.__module__}.{function.__qualname__}"

        @functools.wraps(function)
        def noted(*args, **kwargs):
            if _RUNNING.get() is None:
                return cached(*args, **kwargs)
            misses, began = cached.cache_info().misses, time.perf_counter()
            value = cached(*args, **kwargs)
            entry = (name, args, tuple(sorted(kwargs.items())))
            if cached.cache_info().misses != misses:
                note_made(entry, time.perf_counter() - began)
            else:
                note_reused(entry)
            return value

        noted.cache_clear = cached.cache_clear
        noted.cache_info = cached.cache_info
        return noted

    return wrap
