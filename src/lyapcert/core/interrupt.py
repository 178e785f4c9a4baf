"""A Ctrl-C that cannot be lost: the CLI's SIGINT handler records the request before it raises
KeyboardInterrupt, and the runner asks again between obligations. A KeyboardInterrupt raised while a
finalizer or a library's bare ``except:`` runs is swallowed there; the recorded request is not, so the run
still stops at the next obligation.

Work whose partial results hold (an arm's brackets: every end is proved as it is found) runs inside
:func:`keep_what_holds` instead. There the first Ctrl-C or SIGTERM (as CI stops a job), or the time limit, only
asks the work to stop: :func:`stop_reason` says why, and the work ends at its next safe point with what it has,
which the command then writes. A second signal stops at once, as outside.
"""

from __future__ import annotations

import signal
import sys
import time
from contextlib import contextmanager

__all__ = ["install", "keep_what_holds", "raise_if_requested", "requested", "stop_reason", "stop_signal"]

_REQUESTED = False
#: inside keep_what_holds: why the work was asked to stop (None: it was not), the signal that asked, the deadline
_STOP: str | None = None
_STOP_SIGNAL: int | None = None
_DEADLINE: tuple[float, float] | None = None  # (time.monotonic() it falls at, the limit in seconds)
_SIGNAL_WORDS = {signal.SIGINT: "interrupted (Ctrl-C)", signal.SIGTERM: "stopped by SIGTERM"}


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


def _ask_to_stop(signum, frame):
    global _STOP, _STOP_SIGNAL
    if _STOP_SIGNAL is not None:  # the second signal: stop now, as outside
        _on_sigint(signum, frame)
    _STOP, _STOP_SIGNAL = _SIGNAL_WORDS.get(signum, f"signal {signum}"), signum


@contextmanager
def keep_what_holds(time_limit: float | None = None):
    """Within: the first SIGINT or SIGTERM, or ``time_limit`` seconds passing, asks the work to stop at its next
    safe point (``stop_reason``); a second signal raises KeyboardInterrupt at once. In a thread other than the
    main one the signals are left as they are and only the time limit applies."""
    global _STOP, _STOP_SIGNAL, _DEADLINE
    _STOP, _STOP_SIGNAL = None, None
    _DEADLINE = None if time_limit is None else (time.monotonic() + time_limit, time_limit)
    previous = {}
    try:
        for signum in (signal.SIGINT, signal.SIGTERM):
            previous[signum] = signal.signal(signum, _ask_to_stop)
    except ValueError:  # not the main thread
        pass
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        _STOP, _DEADLINE = None, None


def stop_reason() -> str | None:
    """Why the enclosing keep_what_holds asks its work to stop ("interrupted (Ctrl-C)", "stopped by SIGTERM",
    "the time limit of 30 s"), or None: go on. Always None outside keep_what_holds."""
    if _STOP is not None:
        return _STOP
    if _DEADLINE is not None and time.monotonic() >= _DEADLINE[0]:
        return f"the time limit of {_DEADLINE[1]:g} s"
    return None


def stop_signal() -> int | None:
    """The signal that asked the last keep_what_holds block to stop (kept after it ends), or None."""
    return _STOP_SIGNAL
