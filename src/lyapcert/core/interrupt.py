"""A Ctrl-C that cannot be lost: the CLI's SIGINT handler records the request before it raises
KeyboardInterrupt, and the runner asks again between obligations. A KeyboardInterrupt raised while a
finalizer or a library's bare ``except:`` runs is swallowed there; the recorded request is not, so the run
still stops at the next obligation."""

from __future__ import annotations

import signal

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
        pass


def requested() -> bool:
    return _REQUESTED


def raise_if_requested() -> None:
    if _REQUESTED:
        raise KeyboardInterrupt
