"""A Ctrl-C that cannot be lost: the CLI's SIGINT handler records the request before it raises
KeyboardInterrupt, and the runner asks again between obligations. A KeyboardInterrupt raised while a
finalizer or a library's bare ``except:`` runs is swallowed there; the recorded request is not, so the run
still stops at the next obligation."""

from __future__ import annotations

import signal
import sys

__all__ = ["install", "raise_if_requested", "requested"]

_REQUESTED = False


def _on_sigint(signum, frame):
    global _REQUESTED
    _REQUESTED = True
    raise KeyboardInterrupt


def install() -> None:
    """Route SIGINT through the recording handler (the CLI does this once, in the main thread)."""
    global _REQUESTED
    _REQUESTED = False
    try:
        signal.signal(signal.SIGINT, _on_sigint)
    except ValueError:  # not the main thread (lyapcert's main() called from a worker thread): leave SIGINT be
        return
    if sys.unraisablehook is not _quiet_interrupt:
        _quiet_interrupt.default = sys.unraisablehook
        sys.unraisablehook = _quiet_interrupt


def _quiet_interrupt(unraisable) -> None:
    """A Ctrl-C that lands in a finaliser (numba's compiler frees LLVM objects in __del__) cannot propagate from
    there: Python would print it as an ignored exception with its traceback. The request is recorded all the
    same and stops the run at the next check (``raise_if_requested``), so it is dropped here quietly."""
    if _REQUESTED and isinstance(unraisable.exc_value, KeyboardInterrupt):
        return
    _quiet_interrupt.default(unraisable)


def requested() -> bool:
    return _REQUESTED


def raise_if_requested() -> None:
    if _REQUESTED:
        raise KeyboardInterrupt
