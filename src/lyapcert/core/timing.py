"""The one decorator that stamps a check's wall time into its Result."""

from __future__ import annotations

import functools
import time

__all__ = ["timed"]


def timed(check):
    """Wrap a check ``Context -> Result`` so that the Result carries the seconds the check took."""

    @functools.wraps(check)
    def wrapper(*args, **kwargs):
        started = time.perf_counter()
        result = check(*args, **kwargs)
        result.seconds = time.perf_counter() - started
        return result

    return wrapper
