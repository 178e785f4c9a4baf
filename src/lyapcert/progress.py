"""Progress of a long command: a live display on a terminal, plain lines in a log.

Off a terminal (CI logs, ``lyapcert check > log``) every line is written and flushed as it happens: one when a
gain set starts, one when it ends (time, verdict, whether as expected), and one for every obligation slower
than a few seconds. On a terminal, rich draws a bar with the running sets and prints the same end lines.
Progress goes to stderr; stdout keeps the command's result. StepProgress does the same for one long computation
(``lyapcert arm``): its steps as lines in a log, redrawn in place on a terminal.
"""

from __future__ import annotations

import sys
import threading
import time

from lyapcert.core.text import visible

__all__ = ["CheckProgress", "StepProgress"]


class CheckProgress:
    def __init__(self, total: int, *, stream=None, live: bool | None = None, where: str = ""):
        self.stream = stream or sys.stderr
        self.total, self.done = total, 0
        self.started = time.perf_counter()
        self.running: dict[str, float] = {}
        self.lock = threading.Lock()
        self.live = self.stream.isatty() if live is None else live
        self._rich = None
        if self.live:
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self._rich = Progress(TextColumn("[bold]check"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                                  TextColumn("{task.description}"), console=Console(file=self.stream),
                                  transient=True)
            self._task = self._rich.add_task("", total=total)
            self._rich.start()
        self._line(f"checking {total} gain set(s) ({where})" if where else f"checking {total} gain set(s)")

    def _stamp(self) -> str:
        return f"[{time.perf_counter() - self.started:7.1f} s]"

    def _line(self, text: str) -> None:
        text = visible(text)  # a unit's name is a gain set's, from its file
        with self.lock:
            if self._rich is not None:
                self._rich.console.print(f"{self._stamp()} {text}", highlight=False, markup=False)
            else:
                self.stream.write(f"{self._stamp()} {text}\n")
                self.stream.flush()

    def _refresh(self) -> None:
        if self._rich is not None:
            names = visible(", ".join(self.running))
            self._rich.update(self._task, completed=self.done, description=names[:80])

    def event(self, event: dict) -> None:
        """A unit's progress event (see lyapcert.gainset_check)."""
        kind, unit = event.get("event"), event.get("unit", "?")
        if kind == "start":
            self.running[unit] = time.perf_counter()
            self._line(f"start {unit}")
        elif kind == "obligation":
            self._line(f"      {unit} {event['id']}: {event['verdict']} after {event['seconds']:.1f} s")
        elif kind == "done":
            self.finished(event)
            return
        self._refresh()

    def finished(self, outcome: dict) -> None:
        """A set has ended (its outcome, or the 'done' event carrying unit, seconds, verdict, failures)."""
        unit = outcome["unit"]
        self.running.pop(unit, None)
        self.done += 1
        state = "as expected" if outcome["failures"] == 0 else f"{outcome['failures']} NOT AS EXPECTED"
        source = " (from the cache: this gain file and this code were checked before)" if outcome.get("from_cache") else ""
        self._line(f"done  {unit} in {outcome['seconds']:.1f} s: {outcome['verdict']}, {state} "
                   f"({self.done}/{self.total}){source}")
        self._refresh()

    def close(self) -> None:
        if self._rich is not None:
            self._rich.stop()
            self._rich = None


class StepProgress:
    """A long computation's steps (``progress(message)`` callbacks): on a terminal one line redrawn in place; in a
    log a line per step, timed, and a repeat of the same step (a cover's next level) at most every ``every``
    seconds, so a CI log shows the run is alive without a line per cell level."""

    def __init__(self, *, stream=None, live: bool | None = None, every: float = 10.0):
        self.stream = stream or sys.stderr
        self.live = self.stream.isatty() if live is None else live
        self.every = every
        self.started = time.perf_counter()
        self._last_kind, self._last_time = None, float("-inf")

    def __call__(self, message: str) -> None:
        message = visible(message)
        now = time.perf_counter()
        stamp = f"[{now - self.started:6.1f} s]"
        if self.live:
            self.stream.write(f"\r\033[K{stamp} {message[:100]}")
        else:
            kind = "".join(c for c in message if not (c.isdigit() or c in ".,[]()e+-"))
            if kind == self._last_kind and now - self._last_time < self.every:
                return
            self._last_kind, self._last_time = kind, now
            self.stream.write(f"{stamp} {message}\n")
        self.stream.flush()

    def line(self, message: str) -> None:
        """A line that stays (a result as it is found), on a terminal too."""
        message = visible(message)
        if self.live:
            self.stream.write("\r\033[K")
        self.stream.write(f"[{time.perf_counter() - self.started:6.1f} s] {message}\n")
        self.stream.flush()

    def clear(self) -> None:
        if self.live:
            self.stream.write("\r\033[K")
            self.stream.flush()
