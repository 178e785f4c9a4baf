"""Progress of a long command: a live display on a terminal, plain lines in a log.

Off a terminal (CI logs, ``lyapcert check > log``) every line is written and flushed as it happens: one when a
gain set starts, one when it ends (time, verdict, whether as expected), and one for every obligation slower
than a few seconds. On a terminal, rich draws a bar with the running sets and prints the same end lines.
Progress goes to stderr; stdout keeps the command's result.
"""

from __future__ import annotations

import sys
import threading
import time

__all__ = ["CheckProgress"]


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
        with self.lock:
            if self._rich is not None:
                self._rich.console.print(f"{self._stamp()} {text}", highlight=False, markup=False)
            else:
                self.stream.write(f"{self._stamp()} {text}\n")
                self.stream.flush()

    def _refresh(self) -> None:
        if self._rich is not None:
            names = ", ".join(self.running)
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
