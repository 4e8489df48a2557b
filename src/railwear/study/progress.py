"""A small progress bar for long sweeps: done / total, failed, rate and time left."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO


def format_duration(seconds: float) -> str:
    """``h:mm:ss`` (or ``--:--`` when unknown)."""
    if seconds != seconds or seconds < 0 or seconds == float("inf"):
        return "--:--"
    s = int(round(seconds))
    return f"{s // 3600}:{(s // 60) % 60:02d}:{s % 60:02d}"


class Progress:
    """Progress of a sweep of ``total`` cases, ``already`` of which were in the store.

    On a terminal the bar is redrawn in place (at most every ``min_interval`` s); otherwise one
    line is printed at most every ``log_interval`` s. The rate counts only cases computed by this
    run; time left = pending / rate.
    """

    def __init__(self, total: int, already: int = 0, *, stream: TextIO | None = None,
                 width: int = 30, min_interval: float = 0.2, log_interval: float = 10.0,
                 enabled: bool = True,
                 callback: Callable[[int, int, int], None] | None = None) -> None:
        self.total = total
        self.already = already
        self.computed = 0
        self.failed = 0
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.interval = min_interval if self.tty else log_interval
        self.enabled = enabled and total > 0
        self.t0 = time.perf_counter()
        self._last = -1e9
        #: called as ``callback(done, total, failed)`` after every case (``run_study`` from
        #: Python: a notebook's own bar, a log); the bar itself still follows ``enabled``
        self.callback = callback

    def start(self, note: str = "") -> None:
        """Show the bar before the first case finishes (the first cases of a run also build
        the contact tables and compile the kernels: a minute or more on a fresh machine),
        with ``note`` after it."""
        if self.enabled and self.already < self.total:
            self.stream.write(self.line() + (f"  {note}" if note else "")
                              + ("\r" if self.tty else "\n"))
            self.stream.flush()
            self._last = time.perf_counter()
        if self.callback is not None:
            self.callback(self.already, self.total, 0)

    def line(self) -> str:
        done = self.already + self.computed
        frac = done / self.total if self.total else 1.0
        n = int(round(frac * self.width))
        el = time.perf_counter() - self.t0
        rate = self.computed / el if el > 0 else 0.0
        left = (self.total - done) / rate if rate > 0 else float("nan")
        return (f"[{'#' * n}{'.' * (self.width - n)}] {done}/{self.total} cases"
                f" ({self.failed} failed) {rate:.2f} cases/s, elapsed {format_duration(el)},"
                f" left {format_duration(left) if done < self.total else '0:00:00'}")

    def update(self, failed: bool = False) -> None:
        self.computed += 1
        self.failed += int(failed)
        if self.callback is not None:
            self.callback(self.already + self.computed, self.total, self.failed)
        now = time.perf_counter()
        if self.enabled and (now - self._last >= self.interval
                             or self.already + self.computed >= self.total):
            self._last = now
            self._emit()

    def _emit(self) -> None:
        if self.tty:
            self.stream.write("\r" + self.line())
        else:
            self.stream.write(self.line() + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()
