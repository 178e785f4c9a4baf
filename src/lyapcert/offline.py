"""Offline re-derivation mode: the state ``recheck`` runs a proof's checks in.

Inside :func:`offline`, an LMI is not handed to a solver: ``solve_lmi`` replays the solution a saved result
recorded, and only after rebuilding every matrix exactly from the model and re-checking its LDLᵀ factors. A
simulation cannot be replayed; it raises :class:`NeedsOnline`, and recheck lists that obligation as not
re-checkable offline.
"""

from __future__ import annotations

from contextlib import contextmanager
from contextvars import ContextVar

__all__ = ["NeedsOnline", "note_unrecorded", "offline", "recorded_certificates", "require_online", "unrecorded"]

_RECORDED: ContextVar[list | None] = ContextVar("lyapcert_offline_certificates", default=None)
_MISSES: ContextVar[list | None] = ContextVar("lyapcert_offline_misses", default=None)


class NeedsOnline(BaseException):
    """Raised inside an offline re-derivation by work that cannot be re-derived offline (a simulation).

    A BaseException on purpose: no check's error handling may turn it into a verdict."""

    def __init__(self, what: str):
        super().__init__(what)
        self.what = what


@contextmanager
def offline(certificates: list):
    """Re-derive with these recorded certificates (JSON, as saved) as the only source of LMI solutions."""
    token, misses = _RECORDED.set(list(certificates)), _MISSES.set([])
    try:
        yield
    finally:
        _RECORDED.reset(token)
        _MISSES.reset(misses)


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


def require_online(what: str) -> None:
    """Called by work that cannot be re-derived offline."""
    if _RECORDED.get() is not None:
        raise NeedsOnline(what)
