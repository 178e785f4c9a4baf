"""Offline re-derivation mode: the state ``recheck`` runs a proof's checks in.

Inside :func:`offline`, an LMI is not handed to a solver: ``solve_lmi`` replays the solution a saved result
recorded for the identical problem (every solve of a check is logged, by a fingerprint of the problem's exact
data, while the check runs: see :func:`recording`), and it re-checks that solution exactly against the matrices
rebuilt from the model, as a live solve would. A simulation cannot be replayed; it raises
:class:`NeedsOnline`, and recheck lists that obligation as not re-checkable offline.
"""

from __future__ import annotations

import functools
import time
from contextlib import contextmanager
from contextvars import ContextVar

from lyapcert.core.affinity import note_made, note_reused

__all__ = ["NOT_RUN_OFFLINE", "NeedsOnline", "has_solve_log", "is_offline", "logged_cache", "unreplayed", "note_unrecorded", "offline", "record_solve", "recorded_certificates",
           "recorded_solve", "recording", "require_online", "unrecorded"]

#: the ``details["simulation"]`` of a refutation re-derived offline without the runs that only confirm it: recheck
#: then compares the part of the recorded message and details the runs did not add
NOT_RUN_OFFLINE = "not run: offline, and the refutation rests on no run"

_RECORDED: ContextVar[list | None] = ContextVar("lyapcert_offline_certificates", default=None)
_MISSES: ContextVar[list | None] = ContextVar("lyapcert_offline_misses", default=None)
_SOLVES: ContextVar[list | None] = ContextVar("lyapcert_offline_solves", default=None)  # recorded, not yet replayed
_LOG: ContextVar[list | None] = ContextVar("lyapcert_solve_log", default=None)  # a live check's solves


class NeedsOnline(BaseException):
    """Raised inside an offline re-derivation by work that cannot be re-derived offline (a simulation).

    A BaseException on purpose: no check's error handling may turn it into a verdict."""

    def __init__(self, what: str):
        super().__init__(what)
        self.what = what


@contextmanager
def offline(certificates: list, solves: list | None = None):
    """Re-derive with what a result recorded as the only source of LMI solutions: its solve log (``solves``)
    or, for a result without one, its certificates (JSON, as saved)."""
    token, misses = _RECORDED.set(list(certificates)), _MISSES.set([])
    log = _SOLVES.set(list(solves) if solves else None)
    try:
        yield
    finally:
        _RECORDED.reset(token)
        _MISSES.reset(misses)
        _SOLVES.reset(log)


def recorded_solve(fingerprint: str) -> dict | None:
    """The next recorded solve of the problem with this fingerprint (each is replayed once), else None."""
    solves = _SOLVES.get()
    for k, entry in enumerate(solves or []):
        if isinstance(entry, dict) and entry.get("problem") == fingerprint:
            del solves[k]
            return entry
    return None


def unreplayed() -> int:
    """How many recorded solves no problem of the re-derivation asked for (their problems were not posed)."""
    return len(_SOLVES.get() or [])


def has_solve_log() -> bool:
    return _SOLVES.get() is not None


@contextmanager
def recording():
    """Log every LMI solve of the enclosed (live) check; yields the log, a list of JSON entries."""
    log: list = []
    token = _LOG.set(log)
    try:
        yield log
    finally:
        _LOG.reset(token)


def record_solve(entry: dict) -> None:
    log = _LOG.get()
    if log is not None:
        log.append(entry)


def note_unrecorded(label: str) -> None:
    """An LMI solve that the result records no solution for (a search's intermediate step): replayed as failed."""
    misses = _MISSES.get()
    if misses is not None:
        misses.append(label)


def unrecorded() -> list:
    """The LMI solves of this offline block that had no recorded solution."""
    return list(_MISSES.get() or [])


def recorded_certificates() -> list | None:
    """The recorded certificates when re-deriving offline, else None (a normal run)."""
    return _RECORDED.get()


def is_offline() -> bool:
    """Is this an offline re-derivation? A check whose refutation rests on no run returns it without the runs,
    which only confirm it (and cannot run offline)."""
    return _RECORDED.get() is not None


def require_online(what: str) -> None:
    """Called by work that cannot be re-derived offline."""
    if _RECORDED.get() is not None:
        raise NeedsOnline(what)


def logged_cache(maxsize: int | None = 128):
    """functools.lru_cache for a function that solves LMIs: the solves of the first call are kept with its
    value and logged again on every later call (offline, taken from the record again), so a result's solve
    log never depends on what its process had cached before."""
    def wrap(function):
        @functools.lru_cache(maxsize=maxsize)
        def computed(*args, **kwargs):
            with recording() as log:
                value = function(*args, **kwargs)
            return value, tuple(log)

        @functools.wraps(function)
        def cached(*args, **kwargs):
            misses, began = computed.cache_info().misses, time.perf_counter()
            value, log = computed(*args, **kwargs)
            hit = computed.cache_info().misses == misses
            entry = (id(computed), args, tuple(sorted(kwargs.items())))
            note_reused(entry) if hit else note_made(entry, time.perf_counter() - began)
            if hit and _RECORDED.get() is not None:
                for entry in log:  # a hit while re-deriving: these solves are this obligation's too
                    recorded_solve(entry["problem"])
            for entry in log:
                record_solve(entry)
            return value

        cached.cache_clear = computed.cache_clear
        return cached

    return wrap
